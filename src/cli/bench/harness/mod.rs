//! The measurements of `splinetess bench` (and of `cargo bench --bench peers`, which includes
//! this folder): batched tessellation throughput of the GPU and CPU paths.
//!
//! GPU figures are steady state: the batch is packed and uploaded once, then the compute pass
//! runs `warmup` times unmeasured and `runs` times measured; the median is reported. The compute
//! time comes from timestamp queries around each compute pass when the adapter has them, else
//! from wall time around submit + wait (the `timer` field says which).

use splinetess::cpu;
use splinetess::error::Error;
use splinetess::gpu::Gpu;
use splinetess::kind::{Ends, KindName};
use splinetess::layout::Vertex;
use splinetess::random::Workload;
use splinetess::scene::Curve;
use splinetess::vertex::{Options, Tessellation};
use std::time::{Duration, Instant};

mod cpu_paths;
mod frames;
mod gpu_paths;

pub use cpu_paths::*;
pub use frames::*;
pub use gpu_paths::*;
/// What to measure: a workload and how often.
#[derive(Debug, Clone)]
pub struct BenchConfig {
    /// The curves measured.
    pub workload: Workload,
    /// Measured repetitions (the median is reported).
    pub runs: usize,
    /// Unmeasured repetitions first.
    pub warmup: usize,
    /// Derivatives and arc length too (48 bytes per vertex instead of 16).
    pub extras: bool,
}

impl Default for BenchConfig {
    fn default() -> Self {
        BenchConfig {
            workload: Workload::default(),
            runs: 10,
            warmup: 3,
            extras: false,
        }
    }
}

impl BenchConfig {
    /// Bytes written per vertex.
    pub fn vertex_bytes(&self) -> usize {
        if self.extras {
            48
        } else {
            16
        }
    }

    fn options(&self) -> Options {
        Options {
            extras: self.extras,
        }
    }
}

/// One measured path.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Measurement {
    /// `gpu`, `cpu-ref-N` (f64 reference on N threads) or `cpu-fast-N` (f32 on N threads).
    pub path: String,
    /// Kind measured.
    pub kind: String,
    /// Its knot-spacing exponent (`--alpha`; 0 uniform).
    pub alpha: f64,
    /// Curves.
    pub curves: usize,
    /// Vertices produced per run.
    pub vertices: usize,
    /// Median milliseconds of the compute (GPU) or evaluation (CPU) step.
    pub ms: f64,
    /// Millions of vertices per second at the median.
    pub mverts_per_s: f64,
    /// Output bytes per second (16 bytes per vertex, 48 with derivatives), in GB/s.
    pub gbytes_per_s: f64,
    /// Packing curves into buffers on the CPU (GPU path), ms.
    pub pack_ms: Option<f64>,
    /// Creating and filling the GPU buffers, ms.
    pub upload_ms: Option<f64>,
    /// Copying the vertices back to the CPU, ms.
    pub readback_ms: Option<f64>,
    /// `timestamp` or `wall`.
    pub timer: String,
    /// Adapter or CPU description.
    pub device: String,
    /// Chunks the batch was split into (GPU).
    pub chunks: usize,
    /// Throughput as a fraction of the write floor measured in the same run on the same
    /// side: `gpu-floor` for GPU paths, `cpu-fill-N` (same thread count) for CPU paths.
    pub floor_fraction: Option<f64>,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    if v.is_empty() {
        return f64::NAN;
    }
    v[v.len() / 2]
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

/// Prints a progress line on stderr once a measurement has run for more than a second.
struct Progress {
    start: Instant,
    shown: bool,
    /// Progress goes to terminals only: in pipes and CI logs the carriage returns are litter.
    terminal: bool,
}

impl Progress {
    fn new() -> Progress {
        use std::io::IsTerminal;
        Progress {
            start: Instant::now(),
            shown: false,
            terminal: std::io::stderr().is_terminal(),
        }
    }

    fn tick(&mut self, what: &str, i: usize, n: usize) {
        if self.terminal && self.start.elapsed() > Duration::from_secs(1) {
            eprint!("\rbench: {what} {i}/{n}   ");
            self.shown = true;
        }
    }

    fn done(&self) {
        if self.shown {
            eprintln!();
        }
    }
}

fn finish(path: String, cfg: &BenchConfig, vertices: usize, ms: f64) -> Measurement {
    let per_s = vertices as f64 / (ms / 1e3);
    Measurement {
        path,
        kind: cfg.workload.kind.to_string(),
        alpha: cfg.workload.alpha,
        curves: cfg.workload.curves,
        vertices,
        ms,
        mverts_per_s: per_s / 1e6,
        gbytes_per_s: per_s * cfg.vertex_bytes() as f64 / 1e9,
        pack_ms: None,
        upload_ms: None,
        readback_ms: None,
        timer: "wall".into(),
        device: String::new(),
        chunks: 0,
        floor_fraction: None,
    }
}

/// Every row of one `bench` size: the GPU floors, the GPU kernel, `Gpu::tessellate` end to end,
/// and (unless `no_cpu`) the CPU fill floors, the reference and the fast path on one and on all
/// threads; with `floor_fraction` set.
pub fn measure_all(
    gpu: &Gpu,
    cfg: &BenchConfig,
    cpu_runs: usize,
    no_cpu: bool,
) -> Result<Vec<Measurement>, Error> {
    let set = cfg.workload.generate()?;
    let kernel = bench_gpu(gpu, &set, cfg)?;
    let segments = splinetess::lower::segments(&set[0]);
    let mut rows = bench_gpu_floor(gpu, kernel.vertices as u32, segments as u32, cfg)?;
    rows.push(kernel);
    // The same batch through the unspecialised kernel: what specialisation gains, same run.
    rows.push(bench_gpu_as(
        gpu,
        &set,
        cfg,
        Some(splinetess::gpu::Variant::GENERAL),
    )?);
    let e2e = BenchConfig {
        runs: cpu_runs,
        ..cfg.clone()
    };
    rows.push(bench_gpu_e2e(gpu, &set, &e2e)?);
    // With `--alpha`, the same points with uniform knots beside the kernel and end to end;
    // with `--kind nurbs`, the same points as uniform Catmull-Rom curves.
    let nurbs = cfg.workload.kind == KindName::Nurbs;
    let uniform: Vec<Curve> = set
        .iter()
        .map(|c| {
            if nurbs {
                Curve {
                    sampling: c.sampling,
                    ..Curve::new(KindName::CatmullRom, Ends::Open, c.points.clone(), vec![])
                }
            } else {
                Curve {
                    alpha: 0.0,
                    ..c.clone()
                }
            }
        })
        .collect();
    let flat = |c: &BenchConfig| BenchConfig {
        workload: Workload {
            alpha: 0.0,
            kind: if nurbs {
                KindName::CatmullRom
            } else {
                c.workload.kind
            },
            ..c.workload.clone()
        },
        ..c.clone()
    };
    let renamed = |mut m: Measurement| {
        m.path.push_str("-uniform");
        m
    };
    let beside = cfg.workload.alpha != 0.0 || nurbs;
    if beside {
        rows.push(renamed(bench_gpu(gpu, &uniform, &flat(cfg))?));
        rows.push(renamed(bench_gpu_e2e(gpu, &uniform, &flat(&e2e))?));
    }
    if !no_cpu {
        let threads = splinetess::parallel::threads();
        let cpu_cfg = BenchConfig {
            runs: cpu_runs,
            ..cfg.clone()
        };
        let counts: Vec<usize> = if threads > 1 {
            vec![1, threads]
        } else {
            vec![1]
        };
        for &t in &counts {
            rows.push(bench_fill(rows[0].vertices, t, &cpu_cfg));
        }
        if cfg.extras {
            // The fast path computes positions only; with derivatives the CPU rows are the
            // f64 evaluator with the GPU's arc-length tables (the CLI's CPU backend).
            for &t in &counts {
                rows.push(bench_cpu_tables(&set, t, &cpu_cfg));
            }
        } else {
            for fast in [false, true] {
                for &t in &counts {
                    rows.extend(bench_cpu(&set, t, fast, &cpu_cfg));
                }
            }
            if beside {
                for &t in &counts {
                    let m = bench_cpu(&uniform, t, true, &flat(&cpu_cfg));
                    rows.extend(m.into_iter().map(renamed));
                }
            }
        }
    }
    set_floor_fractions(&mut rows);
    Ok(rows)
}
