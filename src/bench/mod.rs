//! `splinetess bench`: batched tessellation throughput of the GPU and CPU paths.
//!
//! GPU figures are steady state: the batch is packed and uploaded once, then the compute pass
//! runs `warmup` times unmeasured and `runs` times measured; the median is reported. The compute
//! time comes from timestamp queries around each compute pass when the adapter has them, else
//! from wall time around submit + wait (the `timer` field says which).

use crate::cpu;
use crate::error::Error;
use crate::gpu::Gpu;
use crate::kind::{Ends, KindName};
use crate::layout::Vertex;
use crate::random::Rng;
use crate::scene::{Coords, Curve, CurveSpec};
use crate::vertex::{Options, Tessellation};
use std::time::{Duration, Instant};

mod cpu_paths;
mod frames;
mod gpu_paths;

pub use cpu_paths::*;
pub use frames::*;
pub use gpu_paths::*;
/// What to measure.
#[derive(Debug, Clone)]
pub struct BenchConfig {
    /// Curves in the batch.
    pub curves: usize,
    /// Control points per curve (adjusted to the kind's chain rule: 3k+1 for Bézier…).
    pub points: usize,
    /// Samples per segment.
    pub samples: u32,
    /// Curve kind.
    pub kind: KindName,
    /// 2 or 3 dimensions.
    pub dims: u8,
    /// Measured repetitions (the median is reported).
    pub runs: usize,
    /// Unmeasured repetitions first.
    pub warmup: usize,
    /// Seed of the random control points.
    pub seed: u64,
    /// Derivatives and arc length too (48 bytes per vertex instead of 16).
    pub extras: bool,
    /// Knot-spacing exponent of cardinal-family curves (0: uniform).
    pub alpha: f64,
}

impl Default for BenchConfig {
    fn default() -> Self {
        BenchConfig {
            curves: 100_000,
            points: 8,
            samples: 16,
            kind: KindName::CatmullRom,
            dims: 2,
            runs: 10,
            warmup: 3,
            seed: 1,
            extras: false,
            alpha: 0.0,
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

/// Random curves for the benchmark: control points uniform in `[0, 1000]^dims`.
pub fn random_curves(cfg: &BenchConfig) -> Result<Vec<Curve>, Error> {
    let mut rng = Rng::new(cfg.seed);
    let n = match cfg.kind {
        KindName::Bezier => (cfg.points.max(4) - 1) / 3 * 3 + 1,
        KindName::Quadratic => (cfg.points.max(3) - 1) / 2 * 2 + 1,
        KindName::QuadraticDerivatives => cfg.points.max(3) / 3 * 3,
        KindName::Lagrange => cfg.points.clamp(2, crate::scene::MAX_LAGRANGE_POINTS),
        KindName::Nurbs => cfg.points.max(4),
        k => cfg.points.max(k.min_points(k.ends()[0])),
    };
    let point = |rng: &mut Rng| {
        let (x, y) = (rng.range(0.0, 1000.0), rng.range(0.0, 1000.0));
        match cfg.dims {
            3 => Coords::from([x, y, rng.range(0.0, 1000.0)]),
            _ => Coords::from([x, y]),
        }
    };
    (0..cfg.curves)
        .map(|i| {
            let mut spec = CurveSpec::new(cfg.kind, (0..n).map(|_| point(&mut rng)));
            if cfg.kind == KindName::Hermite {
                spec.tangents = Some((0..n).map(|_| point(&mut rng)).collect());
            }
            if cfg.kind == KindName::Natural {
                spec.ends = Some(Ends::Natural);
            }
            if cfg.kind == KindName::Nurbs {
                // Cubic, clamped uniform knots, weights in [0.5, 2]: the rational path.
                spec.weights = Some((0..n).map(|_| rng.range(0.5, 2.0)).collect());
            }
            spec.samples_per_segment = Some(cfg.samples);
            if cfg.alpha != 0.0 {
                spec.alpha = Some(cfg.alpha);
            }
            Ok(spec.validate(i)?)
        })
        .collect()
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
        kind: cfg.kind.to_string(),
        alpha: cfg.alpha,
        curves: cfg.curves,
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

/// `splinetess bench`'s options.
#[derive(Debug, Clone, clap::Args)]
pub struct BenchArgs {
    /// Curves in the batch (not with --sweep, which runs 10², 10³ … 10⁶).
    #[arg(long, conflicts_with = "sweep")]
    pub curves: Option<usize>,
    /// Control points per curve (must fit the kind: 3k+1 for Bézier, 2k+1 for quadratic, 3k for
    /// quadratic-derivatives, 2 to 24 for Lagrange).
    #[arg(long, default_value_t = 8)]
    pub points: usize,
    /// Samples per segment.
    #[arg(long, default_value_t = 16)]
    pub samples: u32,
    /// Curve kind.
    #[arg(long, default_value = "catmull-rom")]
    pub kind: KindName,
    /// 2 or 3 dimensions.
    #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u8).range(2..=3))]
    pub dims: u8,
    /// Measured GPU runs (median reported).
    #[arg(long, default_value_t = 10)]
    pub runs: usize,
    /// Measured CPU runs per thread count.
    #[arg(long, default_value_t = 3)]
    pub cpu_runs: usize,
    /// Skip the CPU paths.
    #[arg(long)]
    pub no_cpu: bool,
    /// Also compute derivatives and arc length (48 bytes per vertex).
    #[arg(long)]
    pub derivatives: bool,
    /// One JSON object per line instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Run N = 10², 10³ … 10⁶ and print a table of throughput against N.
    #[arg(long)]
    pub sweep: bool,
    /// With --sweep: draw throughput against N into this PNG.
    #[arg(long, requires = "sweep")]
    pub plot: Option<std::path::PathBuf>,
    /// Animate instead: move every curve each frame (default 10 000 curves) and report the host
    /// time per frame and the frame time at 1920 × 1080 (line strips, strokes, strokes + MSAA 4).
    #[arg(long, conflicts_with_all = ["sweep", "derivatives"])]
    pub frames: bool,
    /// Knot spacing of catmull-rom, cardinal and kochanek-bartels curves (0.5 centripetal, 1
    /// chordal); the same points with uniform knots are measured in the same run beside them
    /// (rows ending in `-uniform`).
    #[arg(long, conflicts_with = "frames")]
    pub alpha: Option<f64>,
}

impl BenchArgs {
    /// The configuration these options ask for, or why they cannot be honoured.
    pub fn config(&self) -> Result<BenchConfig, Error> {
        let usage = |m: String| Err(Error::Usage(m));
        if self.curves == Some(0) {
            return usage("bench: --curves must be at least 1".into());
        }
        if self.runs == 0 || self.cpu_runs == 0 {
            return usage("bench: --runs and --cpu-runs must be at least 1".into());
        }
        if self.samples == 0 || self.samples > crate::scene::MAX_SAMPLES {
            return usage(format!(
                "bench: --samples must be 1 to {}",
                crate::scene::MAX_SAMPLES
            ));
        }
        let n = self.points;
        let fits = match self.kind {
            KindName::Bezier => n >= 4 && (n - 1).is_multiple_of(3),
            KindName::Quadratic => n >= 3 && (n - 1).is_multiple_of(2),
            KindName::QuadraticDerivatives => n >= 3 && n.is_multiple_of(3),
            KindName::Lagrange => (2..=crate::scene::MAX_LAGRANGE_POINTS).contains(&n),
            KindName::Nurbs => n >= 4,
            k => n >= k.min_points(k.ends()[0]),
        };
        if !fits {
            let rule = match self.kind {
                KindName::Bezier => "3k+1 points (4, 7, 10, …)".to_string(),
                KindName::Quadratic => "2k+1 points (3, 5, 7, …)".to_string(),
                KindName::QuadraticDerivatives => "3k points (3, 6, 9, …)".to_string(),
                KindName::Lagrange => {
                    format!("2 to {} points", crate::scene::MAX_LAGRANGE_POINTS)
                }
                KindName::Nurbs => "at least 4 points (a cubic)".to_string(),
                k => format!("at least {} points", k.min_points(k.ends()[0])),
            };
            return usage(format!(
                "bench: --kind {} needs {rule}, not --points {n}",
                self.kind
            ));
        }
        let cardinal = matches!(
            self.kind,
            KindName::CatmullRom | KindName::Cardinal | KindName::KochanekBartels
        );
        let alpha = match self.alpha {
            Some(_) if !cardinal => {
                return usage(format!(
                    "bench: --alpha applies to catmull-rom, cardinal and kochanek-bartels, not --kind {}",
                    self.kind
                ))
            }
            Some(a) if !(0.0..=1.0).contains(&a) => {
                return usage(format!("bench: --alpha must be in [0, 1], not {a}"))
            }
            a => a.unwrap_or(0.0),
        };
        let curves = self.curves.unwrap_or(BenchConfig::default().curves);
        // Checked before any curve exists: at most (points − 1) segments of samples + 1
        // vertices each, against the output budget both backends keep.
        let per_vertex: u128 = if self.derivatives { 48 } else { 16 };
        let vertices = curves as u128 * (n.max(2) - 1) as u128 * (u128::from(self.samples) + 1);
        let budget = crate::lower::MAX_OUTPUT_BYTES;
        if vertices * per_vertex > u128::from(budget) {
            return usage(format!(
                "bench: {curves} curves of {n} points at {} samples per segment make up to \
                 {vertices} vertices ({} bytes), above the output budget of {budget} bytes: \
                 fewer --curves, --points or --samples",
                self.samples,
                vertices * per_vertex
            ));
        }
        Ok(BenchConfig {
            alpha,
            curves,
            points: n,
            samples: self.samples,
            kind: self.kind,
            dims: self.dims,
            runs: self.runs,
            extras: self.derivatives,
            ..Default::default()
        })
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
    let set = random_curves(cfg)?;
    let kernel = bench_gpu(gpu, &set, cfg)?;
    let segments = crate::lower::segments(&set[0]);
    let mut rows = bench_gpu_floor(gpu, kernel.vertices as u32, segments as u32, cfg)?;
    rows.push(kernel);
    // The same batch through the unspecialised kernel: what specialisation gains, same run.
    rows.push(bench_gpu_as(
        gpu,
        &set,
        cfg,
        Some(crate::gpu::Variant::GENERAL),
    )?);
    let e2e = BenchConfig {
        runs: cpu_runs,
        ..cfg.clone()
    };
    rows.push(bench_gpu_e2e(gpu, &set, &e2e)?);
    // With `--alpha`, the same points with uniform knots beside the kernel and end to end;
    // with `--kind nurbs`, the same points as uniform Catmull-Rom curves.
    let nurbs = cfg.kind == KindName::Nurbs;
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
        alpha: 0.0,
        kind: if nurbs { KindName::CatmullRom } else { c.kind },
        ..c.clone()
    };
    let renamed = |mut m: Measurement| {
        m.path.push_str("-uniform");
        m
    };
    let beside = cfg.alpha != 0.0 || nurbs;
    if beside {
        rows.push(renamed(bench_gpu(gpu, &uniform, &flat(cfg))?));
        rows.push(renamed(bench_gpu_e2e(gpu, &uniform, &flat(&e2e))?));
    }
    if !no_cpu {
        let threads = crate::parallel::threads();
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

/// Runs `bench` as the command line asks: prints the table (or JSON lines) and returns every
/// row (for `--plot`).
pub fn run(gpu: &Gpu, args: &BenchArgs) -> Result<Vec<Measurement>, Error> {
    let mut cfg = args.config()?;
    if args.frames {
        cfg.curves = args.curves.unwrap_or(10_000);
        let rows = bench_frames(gpu, &cfg)?;
        if !args.json {
            print_header()?;
        }
        for m in &rows {
            print_row(m, args.json)?;
        }
        return Ok(rows);
    }
    let sizes: Vec<usize> = if args.sweep {
        (2..=6).map(|e| 10usize.pow(e)).collect()
    } else {
        vec![cfg.curves]
    };
    if !args.json {
        print_header()?;
    }
    let mut all = Vec::new();
    for n in sizes {
        let cfg = BenchConfig {
            curves: n,
            ..cfg.clone()
        };
        let rows = measure_all(gpu, &cfg, args.cpu_runs, args.no_cpu)?;
        for m in &rows {
            print_row(m, args.json)?;
        }
        all.extend(rows);
    }
    Ok(all)
}

fn print_header() -> Result<(), Error> {
    crate::output::print(&format!(
        "{}\n",
        format_args!(
            "{:>19} {:>8} {:>9} {:>9} {:>9} {:>6} {:>6} {:>8} {:>7} {:>8}  timer/device",
            "path",
            "curves",
            "vertices",
            "ms",
            "Mverts/s",
            "GB/s",
            "floor",
            "pack ms",
            "upload",
            "readback",
        )
    ))
}

/// One row of the table, or one JSON line.
fn print_row(m: &Measurement, json: bool) -> Result<(), Error> {
    if json {
        let line = serde_json::to_string(m).unwrap_or_default();
        return crate::output::print(&format!("{line}\n"));
    }
    let opt = |v: Option<f64>| v.map_or("-".to_string(), |x| format!("{x:.2}"));
    crate::output::print(&format!(
        "{:>19} {:>8} {:>9} {:>9.3} {:>9.1} {:>6.2} {:>6} {:>8} {:>7} {:>8}  {} {}\n",
        m.path,
        m.curves,
        m.vertices,
        m.ms,
        m.mverts_per_s,
        m.gbytes_per_s,
        opt(m.floor_fraction),
        opt(m.pack_ms),
        opt(m.upload_ms),
        opt(m.readback_ms),
        m.timer,
        m.device
    ))
}
