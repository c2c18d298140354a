//! `splinetess bench`: batched tessellation throughput of the GPU and CPU paths.
//!
//! GPU figures are steady state: the batch is packed and uploaded once, then the compute pass
//! runs `warmup` times unmeasured and `runs` times measured; the median is reported. The compute
//! time comes from timestamp queries around each compute pass when the adapter has them, else
//! from wall time around submit + wait (the `timer` field says which).

use crate::batch::Options;
use crate::cpu::{self, Tessellation};
use crate::error::Error;
use crate::gpu::Gpu;
use crate::kind::{Ends, KindName};
use crate::scene::{Curve, CurveSpec, Rng};
use std::time::{Duration, Instant};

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
    /// Curves.
    pub curves: usize,
    /// Vertices produced per run.
    pub vertices: usize,
    /// Median milliseconds of the compute (GPU) or evaluation (CPU) step.
    pub ms: f64,
    /// Millions of vertices per second at the median.
    pub mverts_per_s: f64,
    /// Output bytes per second (16-byte vertices), in GB/s.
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
}

/// Random curves for the benchmark: control points uniform in `[0, 1000]^dims`.
pub fn random_curves(cfg: &BenchConfig) -> Result<Vec<Curve>, Error> {
    let mut rng = Rng::new(cfg.seed);
    let n = match cfg.kind {
        KindName::Bezier => (cfg.points.max(4) - 1) / 3 * 3 + 1,
        KindName::Quadratic => (cfg.points.max(3) - 1) / 2 * 2 + 1,
        KindName::QuadraticDerivatives => cfg.points.max(3) / 3 * 3,
        KindName::Lagrange => cfg.points.clamp(2, crate::scene::MAX_LAGRANGE_POINTS),
        k => cfg.points.max(k.min_points(k.ends()[0])),
    };
    let point = |rng: &mut Rng| {
        let mut p = vec![rng.range(0.0, 1000.0), rng.range(0.0, 1000.0)];
        if cfg.dims == 3 {
            p.push(rng.range(0.0, 1000.0));
        }
        p
    };
    (0..cfg.curves)
        .map(|i| {
            let mut spec = CurveSpec::new(cfg.kind, (0..n).map(|_| point(&mut rng)).collect());
            if cfg.kind == KindName::Hermite {
                spec.tangents = Some((0..n).map(|_| point(&mut rng)).collect());
            }
            if cfg.kind == KindName::Natural {
                spec.ends = Some(Ends::Natural);
            }
            spec.samples_per_segment = Some(cfg.samples);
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
}

impl Progress {
    fn new() -> Progress {
        Progress {
            start: Instant::now(),
            shown: false,
        }
    }

    fn tick(&mut self, what: &str, i: usize, n: usize) {
        if self.start.elapsed() > Duration::from_secs(1) {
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
        curves: cfg.curves,
        vertices,
        ms,
        mverts_per_s: per_s / 1e6,
        gbytes_per_s: per_s * 16.0 / 1e9,
        pack_ms: None,
        upload_ms: None,
        readback_ms: None,
        timer: "wall".into(),
        device: String::new(),
        chunks: 0,
    }
}

/// Measures the GPU path on `curves`.
pub fn bench_gpu(gpu: &Gpu, curves: &[Curve], cfg: &BenchConfig) -> Result<Measurement, Error> {
    let t = Instant::now();
    let packed = gpu.pack(curves, Options::default())?;
    let pack_ms = ms(t.elapsed());
    let t = Instant::now();
    let mut batches = gpu.upload(&packed)?;
    gpu.wait()?;
    let upload_ms = ms(t.elapsed());
    drop(packed);
    let vertices: usize = batches.iter().map(|b| b.vertex_count as usize).sum();
    let timestamps = gpu
        .device
        .features()
        .contains(wgpu::Features::TIMESTAMP_QUERY);
    let queries = timestamps.then(|| {
        gpu.device.create_query_set(&wgpu::QuerySetDescriptor {
            label: Some("bench"),
            ty: wgpu::QueryType::Timestamp,
            count: 2 * batches.len() as u32,
        })
    });
    let resolve = queries.as_ref().map(|_| {
        gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("timestamps"),
            size: 16 * batches.len() as u64,
            usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        })
    });
    let period_ns = gpu.queue.get_timestamp_period() as f64;
    let mut times = Vec::with_capacity(cfg.runs);
    let mut progress = Progress::new();
    for run in 0..cfg.warmup + cfg.runs {
        progress.tick("gpu run", run + 1, cfg.warmup + cfg.runs);
        let t = Instant::now();
        gpu.submit_checked(|enc| {
            for (i, b) in batches.iter().enumerate() {
                let writes = queries.as_ref().map(|q| (q, 2 * i as u32));
                gpu.tessellator.encode_timed(enc, b, writes);
            }
            if let (Some(q), Some(r)) = (&queries, &resolve) {
                enc.resolve_query_set(q, 0..2 * batches.len() as u32, r, 0);
            }
        })?;
        let wall = ms(t.elapsed());
        let measured = match &resolve {
            Some(r) => {
                let raw = gpu.read_buffer(r, 16 * batches.len() as u64)?;
                let ticks: &[u64] = bytemuck::cast_slice(&raw);
                ticks
                    .chunks(2)
                    .map(|p| p[1].saturating_sub(p[0]) as f64 * period_ns / 1e6)
                    .sum()
            }
            None => wall,
        };
        if run >= cfg.warmup {
            times.push(measured);
        }
    }
    progress.done();
    let t = Instant::now();
    let out: Tessellation = gpu.read_back(&mut batches)?;
    let readback_ms = ms(t.elapsed());
    debug_assert_eq!(out.vertices.len(), vertices);
    let mut m = finish("gpu".into(), cfg, vertices, median(times));
    m.pack_ms = Some(pack_ms);
    m.upload_ms = Some(upload_ms);
    m.readback_ms = Some(readback_ms);
    m.timer = if timestamps { "timestamp" } else { "wall" }.into();
    m.device = gpu.describe();
    m.chunks = batches.len();
    Ok(m)
}

/// Measures the CPU reference path (`fast = false`, f64) or the fast f32 path with `threads`
/// threads.
pub fn bench_cpu(curves: &[Curve], threads: usize, fast: bool, cfg: &BenchConfig) -> Measurement {
    let mut times = Vec::with_capacity(cfg.runs);
    let mut vertices = 0;
    let mut progress = Progress::new();
    for run in 0..cfg.warmup.min(1) + cfg.runs {
        progress.tick(&format!("cpu x{threads} run"), run + 1, cfg.runs + 1);
        let t = Instant::now();
        let out = if fast {
            cpu::tessellate_fast(curves, threads)
        } else {
            cpu::tessellate_parallel(curves, Options::default(), threads)
        };
        let elapsed = ms(t.elapsed());
        vertices = out.vertices.len();
        if run >= cfg.warmup.min(1) {
            times.push(elapsed);
        }
    }
    progress.done();
    let name = if fast { "cpu-fast" } else { "cpu-ref" };
    let mut m = finish(format!("{name}-{threads}"), cfg, vertices, median(times));
    m.device = format!(
        "{threads} thread(s), {}",
        if fast { "f32 Horner" } else { "f64 reference" }
    );
    m
}
