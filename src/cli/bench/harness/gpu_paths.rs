//! The GPU rows of `splinetess bench`: the kernel timed by timestamps, its floors, and the
//! library end to end.

use super::*;

/// Measures the GPU path on `curves`, with the pipelines specialised for the batch.
pub fn bench_gpu(gpu: &Gpu, curves: &[Curve], cfg: &BenchConfig) -> Result<Measurement, Error> {
    bench_gpu_as(gpu, curves, cfg, None)
}

/// [`bench_gpu`] with the pipelines of `variant` instead (`gpu-general` for
/// [`Variant::GENERAL`](splinetess::gpu::Variant::GENERAL)).
pub fn bench_gpu_as(
    gpu: &Gpu,
    curves: &[Curve],
    cfg: &BenchConfig,
    variant: Option<splinetess::gpu::Variant>,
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
        source: wgpu::ShaderSource::Wgsl(
            concat!(
                include_str!("../../../../shaders/prelude.wgsl"),
                include_str!("../../../../shaders/floor.wgsl")
            )
            .into(),
        ),
    });
    // With derivatives: as many 16-byte records as the vertices' bytes (per_vertex only).
    let records = vertices * (cfg.vertex_bytes() / 16) as u32;
    let segment_count = (cfg.workload.curves as u32).saturating_mul(segments_per_curve);
    let params: [u32; 4] = [
        records,
        segment_count,
        segments_per_curve.max(1),
        cfg.workload.samples,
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
        let uniform = splinetess::gpu::buffer_with(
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
pub(super) fn time_runs(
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
