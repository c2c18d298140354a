//! The CPU rows of `splinetess bench`: the reference, its tables, the fast path and the write
//! floor.

use super::*;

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
