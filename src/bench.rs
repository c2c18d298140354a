//! `splinetess bench`: batched tessellation throughput of the GPU and CPU paths.
//!
//! GPU figures are steady state: the batch is packed and uploaded once, then the compute pass
//! runs `warmup` times unmeasured and `runs` times measured; the median is reported. The compute
//! time comes from timestamp queries around each compute pass when the adapter has them, else
//! from wall time around submit + wait (the `timer` field says which).

use crate::cpu;
use crate::vertex::{Options, Tessellation, Vertex};
use crate::error::Error;
use crate::gpu::Gpu;
use crate::kind::{Ends, KindName};
use crate::random::Rng;
use crate::scene::{Coords, Curve, CurveSpec};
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
    /// Derivatives and arc length too (48 bytes per vertex instead of 16).
    pub extras: bool,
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

/// Measures the GPU path on `curves`, with the pipelines specialised for the batch.
pub fn bench_gpu(gpu: &Gpu, curves: &[Curve], cfg: &BenchConfig) -> Result<Measurement, Error> {
    bench_gpu_as(gpu, curves, cfg, None)
}

/// [`bench_gpu`] with the pipelines of `variant` instead (`gpu-general` for
/// [`Variant::GENERAL`](crate::gpu::Variant::GENERAL)).
pub fn bench_gpu_as(
    gpu: &Gpu,
    curves: &[Curve],
    cfg: &BenchConfig,
    variant: Option<crate::gpu::Variant>,
) -> Result<Measurement, Error> {
    let t = Instant::now();
    let packed = gpu.pack(curves, cfg.options())?;
    let pack_ms = ms(t.elapsed());
    let upload = || match variant {
        None => gpu.upload(&packed),
        Some(v) => packed
            .iter()
            .map(|b| gpu.tessellator.upload_as(&gpu.device, b, v))
            .collect::<Result<Vec<_>, _>>(),
    };
    // A first, unmeasured upload compiles the batch's pipelines (once per process).
    drop(upload()?);
    gpu.wait()?;
    let t = Instant::now();
    let mut batches = upload()?;
    gpu.wait()?;
    let upload_ms = ms(t.elapsed());
    drop(packed);
    let vertices: usize = batches.iter().map(|b| b.vertex_count as usize).sum();
    let (times, timer) = time_runs(gpu, cfg, batches.len(), |enc, queries| {
        for (i, b) in batches.iter().enumerate() {
            let writes = queries.map(|q| (q, 2 * i as u32));
            gpu.tessellator.encode_timed(enc, b, writes);
        }
    })?;
    // Readback into an output already sized, as `gpu-e2e` does after its first run.
    let mut out = Tessellation {
        vertices: vec![<Vertex as bytemuck::Zeroable>::zeroed(); vertices],
        ..Default::default()
    };
    let t = Instant::now();
    gpu.read_back_into(&mut batches, &mut out)?;
    let readback_ms = ms(t.elapsed());
    debug_assert_eq!(out.vertices.len(), vertices);
    let name = if variant.is_some() {
        "gpu-general"
    } else {
        "gpu"
    };
    let mut m = finish(name.into(), cfg, vertices, median(times));
    m.pack_ms = Some(pack_ms);
    m.upload_ms = Some(upload_ms);
    m.readback_ms = Some(readback_ms);
    m.timer = timer.into();
    m.device = gpu.describe();
    m.chunks = batches.len();
    Ok(m)
}

/// Measures the CPU reference path (`fast = false`, f64) or the fast f32 path with `threads`
/// threads. The fast path writes into one output reused between runs, as an engine or a
/// benchmark loop would; its first (cold) run, which allocates and first-touches the output, is
/// returned as a second measurement, `cpu-fast-N-cold`.
pub fn bench_cpu(
    curves: &[Curve],
    threads: usize,
    fast: bool,
    cfg: &BenchConfig,
) -> Vec<Measurement> {
    let mut times = Vec::with_capacity(cfg.runs);
    let mut vertices = 0;
    let mut progress = Progress::new();
    let mut out = Tessellation::default();
    let mut cold = None;
    for run in 0..1 + cfg.runs {
        progress.tick(&format!("cpu x{threads} run"), run + 1, cfg.runs + 1);
        let t = Instant::now();
        if fast {
            cpu::tessellate_fast_into(curves, threads, &mut out);
        } else {
            out = cpu::tessellate_parallel(curves, cfg.options(), threads);
        }
        let elapsed = ms(t.elapsed());
        vertices = out.vertices.len();
        if run == 0 {
            cold = Some(elapsed);
        } else {
            times.push(elapsed);
        }
    }
    progress.done();
    let name = if fast { "cpu-fast" } else { "cpu-ref" };
    let device = format!(
        "{threads} thread(s), {}",
        if fast { "f32 Horner" } else { "f64 reference" }
    );
    let mut m = finish(format!("{name}-{threads}"), cfg, vertices, median(times));
    m.device.clone_from(&device);
    let mut rows = vec![m];
    if let (true, Some(cold)) = (fast, cold) {
        let mut c = finish(format!("{name}-{threads}-cold"), cfg, vertices, cold);
        c.device = format!("{device}, first run: new output");
        rows.push(c);
    }
    rows
}

/// `cpu-tables-N`: the CLI's CPU backend ([`cpu::tessellate_tables`]) with derivatives and arc
/// length, on `threads` threads, median of `cfg.runs` after one unmeasured run.
pub fn bench_cpu_tables(curves: &[Curve], threads: usize, cfg: &BenchConfig) -> Measurement {
    let mut times = Vec::with_capacity(cfg.runs);
    let mut vertices = 0;
    for run in 0..1 + cfg.runs {
        let t = Instant::now();
        let out = cpu::tessellate_tables(curves, cfg.options(), threads);
        vertices = out.vertices.len();
        if run > 0 {
            times.push(ms(t.elapsed()));
        }
    }
    let mut m = finish(
        format!("cpu-tables-{threads}"),
        cfg,
        vertices,
        median(times),
    );
    m.device = format!("{threads} thread(s), f64, arc length by 16-piece tables");
    m
}

/// The CPU write floor: filling an output of `vertices` 16-byte vertices, reused between runs,
/// on `threads` threads (`cpu-fill-N`).
pub fn bench_fill(vertices: usize, threads: usize, cfg: &BenchConfig) -> Measurement {
    // As many 16-byte records as the vertices' bytes.
    let records = vertices * cfg.vertex_bytes() / 16;
    let mut out = vec![<Vertex as bytemuck::Zeroable>::zeroed(); records];
    let threads = threads.clamp(1, records.max(1));
    let mut times = Vec::with_capacity(cfg.runs);
    for run in 0..1 + cfg.runs {
        let v = Vertex {
            position: [run as f32, 1.0, 2.0],
            param: 3.0,
        };
        let t = Instant::now();
        let chunk = records.div_ceil(threads).max(1);
        std::thread::scope(|scope| {
            let mut parts = out.chunks_mut(chunk);
            let first = parts.next();
            for part in parts {
                scope.spawn(move || part.fill(v));
            }
            if let Some(part) = first {
                part.fill(v);
            }
        });
        std::hint::black_box(&out);
        if run > 0 {
            times.push(ms(t.elapsed()));
        }
    }
    let mut m = finish(format!("cpu-fill-{threads}"), cfg, vertices, median(times));
    m.device = format!("{threads} thread(s), fill of the same bytes");
    m
}

/// The GPU write floors: `gpu-floor` (one invocation per vertex, consecutive lanes on
/// consecutive vertices) and `gpu-floor-segment` (one invocation per segment, the tessellator's
/// store pattern; only when the output fits one binding), storing as many bytes as the
/// batch's tessellation into buffers of its size,
/// timed like [`bench_gpu`]. Curves are assumed alike (`cfg`'s shape).
pub fn bench_gpu_floor(
    gpu: &Gpu,
    vertices: u32,
    segments_per_curve: u32,
    cfg: &BenchConfig,
) -> Result<Vec<Measurement>, Error> {
    let device = &gpu.device;
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("floor.wgsl"),
        source: wgpu::ShaderSource::Wgsl(include_str!("../shaders/floor.wgsl").into()),
    });
    // With derivatives: as many 16-byte records as the vertices' bytes (per_vertex only).
    let records = vertices * (cfg.vertex_bytes() / 16) as u32;
    let segment_count = (cfg.curves as u32).saturating_mul(segments_per_curve);
    let params: [u32; 4] = [
        records,
        segment_count,
        segments_per_curve.max(1),
        cfg.samples,
    ];
    // Buffers of at most one binding's size, one dispatch each (as the tessellator chunks).
    let limits = device.limits();
    let max_records = (limits
        .max_storage_buffer_binding_size
        .min(limits.max_buffer_size)
        / 16) as u32;
    let mut parts = Vec::new();
    let mut left = records;
    while left > 0 || parts.is_empty() {
        let n = left.min(max_records);
        left -= n;
        let count: [u32; 4] = [n, params[1], params[2], params[3]];
        let uniform = crate::gpu::buffer_with(
            device,
            "floor params",
            bytemuck::cast_slice(&count),
            wgpu::BufferUsages::UNIFORM,
        )?;
        let output = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("floor output"),
            size: (n as u64 * 16).max(16),
            usage: wgpu::BufferUsages::STORAGE,
            mapped_at_creation: false,
        });
        parts.push((n, uniform, output));
    }
    let mut rows = Vec::new();
    // The per-segment pattern writes 16-byte vertices only, into one buffer.
    let patterns: &[(&str, &str)] = if cfg.extras || parts.len() > 1 {
        &[("per_vertex", "gpu-floor")]
    } else {
        &[
            ("per_vertex", "gpu-floor"),
            ("per_segment", "gpu-floor-segment"),
        ]
    };
    for &(entry, path) in patterns {
        let pipeline = gpu.checked(|| {
            device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(entry),
                layout: None,
                module: &module,
                entry_point: Some(entry),
                compilation_options: Default::default(),
                cache: None,
            })
        })?;
        let dispatches: Vec<(wgpu::BindGroup, (u32, u32))> = parts
            .iter()
            .map(|(n, uniform, output)| {
                let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("floor"),
                    layout: &pipeline.get_bind_group_layout(0),
                    entries: &[
                        wgpu::BindGroupEntry {
                            binding: 0,
                            resource: uniform.as_entire_binding(),
                        },
                        wgpu::BindGroupEntry {
                            binding: 1,
                            resource: output.as_entire_binding(),
                        },
                    ],
                });
                let items = if entry == "per_vertex" {
                    *n
                } else {
                    segment_count
                };
                (bind_group, gpu.tessellator.grid(items))
            })
            .collect();
        let times = time_runs(gpu, cfg, 1, |enc, queries| {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("floor"),
                timestamp_writes: queries.map(|q| wgpu::ComputePassTimestampWrites {
                    query_set: q,
                    beginning_of_pass_write_index: Some(0),
                    end_of_pass_write_index: Some(1),
                }),
            });
            pass.set_pipeline(&pipeline);
            for (bind_group, (gx, gy)) in &dispatches {
                pass.set_bind_group(0, bind_group, &[]);
                pass.dispatch_workgroups(*gx, *gy, 1);
            }
        })?;
        let mut m = finish(path.into(), cfg, vertices as usize, median(times.0));
        m.timer = times.1.into();
        m.device = format!("{} ({entry} stores only)", gpu.describe());
        rows.push(m);
    }
    Ok(rows)
}

/// Runs `record` `warmup + runs` times, each in one submission, and returns the measured
/// milliseconds of each run and the timer's name: with timestamp queries (`record` gets the
/// query set and writes indices `2i`, `2i + 1` around its pass `i` of `passes`) the sum of the
/// passes' GPU times, else the wall time of submit and wait.
fn time_runs(
    gpu: &Gpu,
    cfg: &BenchConfig,
    passes: usize,
    mut record: impl FnMut(&mut wgpu::CommandEncoder, Option<&wgpu::QuerySet>),
) -> Result<(Vec<f64>, &'static str), Error> {
    let timestamps = gpu
        .device
        .features()
        .contains(wgpu::Features::TIMESTAMP_QUERY);
    let count = 2 * passes as u32;
    let queries = timestamps.then(|| {
        gpu.device.create_query_set(&wgpu::QuerySetDescriptor {
            label: Some("bench"),
            ty: wgpu::QueryType::Timestamp,
            count,
        })
    });
    let resolve = queries.as_ref().map(|_| {
        gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("timestamps"),
            size: 8 * count as u64,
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
            record(enc, queries.as_ref());
            if let (Some(q), Some(r)) = (&queries, &resolve) {
                enc.resolve_query_set(q, 0..count, r, 0);
            }
        })?;
        let wall = ms(t.elapsed());
        let measured = match &resolve {
            Some(r) => {
                let raw = gpu.read_buffer(r, 8 * count as u64)?;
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
    Ok((times, if timestamps { "timestamp" } else { "wall" }))
}

/// `Gpu::tessellate_into` end to end, as a caller sees it (`gpu-e2e`): pack, upload, compute
/// and readback of `curves` into an output reused between runs, wall time, median of
/// `cfg.runs` after one unmeasured run.
pub fn bench_gpu_e2e(gpu: &Gpu, curves: &[Curve], cfg: &BenchConfig) -> Result<Measurement, Error> {
    let mut times = Vec::with_capacity(cfg.runs);
    let mut vertices = 0;
    let mut out = Tessellation::default();
    for run in 0..1 + cfg.runs {
        let t = Instant::now();
        gpu.tessellate_into(curves, cfg.options(), &mut out)?;
        vertices = out.vertices.len();
        if run > 0 {
            times.push(ms(t.elapsed()));
        }
    }
    // A repeated call's pack stage: the kept batches rewritten in place.
    let mut batches = gpu.pack(curves, cfg.options())?;
    let mut repack = Vec::with_capacity(cfg.runs);
    for _ in 0..cfg.runs.max(1) {
        let t = Instant::now();
        let mut first = 0;
        for b in &mut batches {
            let n = b.headers.len();
            b.update_curves(0, &curves[first..first + n])?;
            first += n;
        }
        repack.push(ms(t.elapsed()));
    }
    let mut m = finish("gpu-e2e".into(), cfg, vertices, median(times));
    m.pack_ms = Some(median(repack));
    m.device = format!(
        "{} (pack + upload + compute + readback; pack: the kept batch rewritten in place)",
        gpu.describe()
    );
    Ok(m)
}

/// Sets `floor_fraction` of every row from the floors among them.
pub fn set_floor_fractions(rows: &mut [Measurement]) {
    let rate = |path: &str| rows.iter().find(|m| m.path == path).map(|m| m.mverts_per_s);
    let gpu = rate("gpu-floor");
    let fills: Vec<(String, f64)> = rows
        .iter()
        .filter(|m| m.path.starts_with("cpu-fill-"))
        .map(|m| (m.path["cpu-fill-".len()..].to_string(), m.mverts_per_s))
        .collect();
    for m in rows.iter_mut() {
        let floor = if m.path.starts_with("gpu") {
            gpu
        } else {
            // cpu-fast-2, cpu-fast-2-cold, cpu-ref-2 -> cpu-fill-2
            let threads = m.path.split('-').nth(2).unwrap_or("");
            fills.iter().find(|(t, _)| t == threads).map(|(_, r)| *r)
        };
        m.floor_fraction = floor.map(|f| m.mverts_per_s / f);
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
            KindName::Bezier => n >= 4 && (n - 1) % 3 == 0,
            KindName::Quadratic => n >= 3 && (n - 1) % 2 == 0,
            KindName::QuadraticDerivatives => n >= 3 && n % 3 == 0,
            KindName::Lagrange => (2..=crate::scene::MAX_LAGRANGE_POINTS).contains(&n),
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
                k => format!("at least {} points", k.min_points(k.ends()[0])),
            };
            return usage(format!(
                "bench: --kind {} needs {rule}, not --points {n}",
                self.kind
            ));
        }
        Ok(BenchConfig {
            curves: self.curves.unwrap_or(BenchConfig::default().curves),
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
    let segments = crate::kind::segment_count(cfg.kind, cfg.kind.ends()[0], set[0].points.len());
    let mut rows = bench_gpu_floor(gpu, kernel.vertices as u32, segments as u32, cfg)?;
    rows.push(kernel);
    // The same batch through the unspecialised kernel: what specialisation gains, same run.
    rows.push(bench_gpu_as(
        gpu,
        &set,
        cfg,
        Some(crate::gpu::Variant::GENERAL),
    )?);
    rows.push(bench_gpu_e2e(
        gpu,
        &set,
        &BenchConfig {
            runs: cpu_runs,
            ..cfg.clone()
        },
    )?);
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
        }
    }
    set_floor_fractions(&mut rows);
    Ok(rows)
}

/// Image size of `bench --frames`.
pub const FRAME_SIZE: [u32; 2] = [1920, 1080];

/// `bench --frames`: an animation as an engine runs it, on `cfg.curves` curves moving every
/// frame. Rows (`ms` per frame, the median of `cfg.runs` frames):
/// - `frame-host-update`: host time to move every curve in place ([`crate::Batch::update_curves`]
///   and [`crate::gpu::Tessellator::write_changed`]);
/// - `frame-host-repack`: the same by packing a new batch and [`crate::gpu::Tessellator::update`];
/// - `frame-lines`, `frame-strokes`, `frame-strokes-msaa4`: a whole frame at [`FRAME_SIZE`]
///   (update, compute pass, render pass, submit, wait for the GPU).
pub fn bench_frames(gpu: &Gpu, cfg: &BenchConfig) -> Result<Vec<Measurement>, Error> {
    use crate::gpu::{speed_ranges, style_records, FrameUniform, COLOR_FORMAT};
    // Curves of about 40 × 40 units of the [0, 1000]² field (~40 px): each the benchmark's
    // random curve shrunk about its first point.
    let mut base = random_curves(cfg)?;
    for c in base.iter_mut() {
        let p0 = c.points[0];
        c.points.iter_mut().for_each(|p| *p = p0 + (*p - p0) * 0.04);
        c.tangents.iter_mut().for_each(|t| *t *= 0.04);
    }
    // Frame k: every curve shifted along a circle of radius 5 (the caller's own work, untimed).
    let frame_curves = |k: usize, out: &mut Vec<Curve>| {
        out.clone_from(&base);
        let a = k as f64 * 0.1;
        let d = glam::DVec3::new(5.0 * a.cos(), 5.0 * a.sin(), 0.0);
        for c in out.iter_mut() {
            c.points.iter_mut().for_each(|p| *p += d);
        }
    };
    let mut batch = crate::Batch::new(&base, Options::default())?;
    let mut uploaded = gpu.checked(|| gpu.tessellator.upload(&gpu.device, &batch))??;
    let vertices = batch.vertex_count as usize;
    let mut moved = Vec::new();
    let mut rows = Vec::new();
    let frames = cfg.warmup + cfg.runs;
    for path in ["frame-host-update", "frame-host-repack"] {
        let mut times = Vec::new();
        for k in 0..frames {
            frame_curves(k, &mut moved);
            let t = Instant::now();
            if path == "frame-host-update" {
                let changed = batch.update_curves(0, &moved)?;
                gpu.tessellator
                    .write_changed(&gpu.queue, &mut uploaded, &batch, &changed)?;
            } else {
                let fresh = crate::Batch::new(&moved, Options::default())?;
                gpu.tessellator.update(&gpu.queue, &mut uploaded, &fresh)?;
            }
            if k >= cfg.warmup {
                times.push(ms(t.elapsed()));
            }
            // The end of an engine's frame (untimed): the writes are submitted, so their staging
            // memory is recycled rather than piling up over the frames.
            gpu.queue.submit([]);
            gpu.wait()?;
        }
        let mut m = finish(path.into(), cfg, vertices, median(times));
        m.device = "host time per frame".into();
        rows.push(m);
    }
    let [w, h] = FRAME_SIZE;
    let target = |samples: u32| {
        gpu.device
            .create_texture(&wgpu::TextureDescriptor {
                label: Some("bench frame"),
                size: wgpu::Extent3d {
                    width: w,
                    height: h,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: samples,
                dimension: wgpu::TextureDimension::D2,
                format: COLOR_FORMAT,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
                view_formats: &[],
            })
            .create_view(&Default::default())
    };
    let single = target(1);
    let multi = target(4);
    let speeds = speed_ranges(&base);
    let uniform = FrameUniform::orthographic([0.0, 0.0], [1000.0, 1000.0], FRAME_SIZE, true);
    let lines = gpu.renderer(COLOR_FORMAT);
    let view = lines.view_bind_group(
        &gpu.device,
        &crate::gpu::view_transform([0.0, 0.0], [1000.0, 1000.0]),
    )?;
    for (path, samples) in [
        ("frame-lines", 0u32),
        ("frame-strokes", 1),
        ("frame-strokes-msaa4", 4),
    ] {
        let renderer = gpu.stroke_renderer(COLOR_FORMAT, samples.max(1), None)?;
        let frame = renderer.frame(&gpu.device, &uniform)?;
        let strokes = renderer.strokes(
            &gpu.device,
            &uploaded,
            &style_records(&base, &speeds, &uploaded),
        )?;
        // Whole frames are slow on a CPU adapter: one warm-up frame and at most five measured.
        let (warmup, measured) = (1, cfg.runs.min(5));
        let mut times = Vec::new();
        for k in 0..warmup + measured {
            frame_curves(k, &mut moved);
            let t = Instant::now();
            let changed = batch.update_curves(0, &moved)?;
            gpu.tessellator
                .write_changed(&gpu.queue, &mut uploaded, &batch, &changed)?;
            gpu.submit_checked(|enc| {
                gpu.tessellator.encode(enc, &uploaded);
                let (view_target, resolve) = match samples {
                    4 => (&multi, Some(&single)),
                    _ => (&single, None),
                };
                let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some("bench frame"),
                    color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                        view: view_target,
                        depth_slice: None,
                        resolve_target: resolve,
                        ops: wgpu::Operations {
                            load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                            store: wgpu::StoreOp::Store,
                        },
                    })],
                    depth_stencil_attachment: None,
                    timestamp_writes: None,
                    occlusion_query_set: None,
                    multiview_mask: None,
                });
                if samples == 0 {
                    lines.draw(&mut pass, &uploaded, &view);
                } else {
                    renderer.draw(&mut pass, &frame, &strokes);
                }
            })?;
            if k >= warmup {
                times.push(ms(t.elapsed()));
            }
        }
        let mut m = finish(path.into(), cfg, vertices, median(times));
        m.timer = "wall".into();
        m.device = format!("{}, {w}x{h}, {:.1} frames/s", gpu.describe(), 1e3 / m.ms);
        rows.push(m);
    }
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
            print_header();
        }
        for m in &rows {
            print_row(m, args.json);
        }
        return Ok(rows);
    }
    let sizes: Vec<usize> = if args.sweep {
        (2..=6).map(|e| 10usize.pow(e)).collect()
    } else {
        vec![cfg.curves]
    };
    if !args.json {
        print_header();
    }
    let mut all = Vec::new();
    for n in sizes {
        let cfg = BenchConfig {
            curves: n,
            ..cfg.clone()
        };
        let rows = measure_all(gpu, &cfg, args.cpu_runs, args.no_cpu)?;
        for m in &rows {
            print_row(m, args.json);
        }
        all.extend(rows);
    }
    Ok(all)
}

fn print_header() {
    println!(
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
    );
}

/// One row of the table, or one JSON line.
fn print_row(m: &Measurement, json: bool) {
    if json {
        println!("{}", serde_json::to_string(m).unwrap_or_default());
        return;
    }
    let opt = |v: Option<f64>| v.map_or("-".to_string(), |x| format!("{x:.2}"));
    println!(
        "{:>19} {:>8} {:>9} {:>9.3} {:>9.1} {:>6.2} {:>6} {:>8} {:>7} {:>8}  {} {}",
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
    );
}
