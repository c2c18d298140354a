//! `cargo bench --bench peers`: the default workload of `splinetess bench` (100 000 Catmull-Rom
//! curves of 8 random 2D points, 5 segments each, S = 16) through splinetess's paths and through
//! peers on the same machine in the same run, one JSON line each and a table of ratios.
//!
//! - `kurbo-eval-1`: kurbo's `CubicBez::eval` (f64) at `u = k/16`, one thread; the Catmull-Rom
//!   segments are converted to Bézier form before timing (the peer gets its native input).
//! - `lyon-flatten-1`: lyon_geom's `for_each_flattened` (Wang's formula) at tolerance `TOL`, one
//!   thread, its own vertex count; beside it splinetess's adaptive `tolerance` path at `TOL`.
//! - `cpu-fill-N`: filling the same bytes, the CPU write floor.
//!
//! Outputs are reused between runs; medians of `RUNS` after one unmeasured run.
//! `SPLINETESS_PEERS_CURVES` sets the curve count.

// The measurements of `splinetess bench`, shared with the binary (peers uses a few of them).
#[allow(dead_code, unused_imports)]
#[path = "../src/cli/bench/harness/mod.rs"]
mod bench;

use bench::{BenchConfig, Measurement};
use splinetess::random::Workload;
use splinetess::scene::{Curve, Sampling};
use std::time::Instant;

const RUNS: usize = 7;
/// Flattening tolerance of the adaptive rows, in scene units: points lie in [0, 1000]², so
/// drawn at 1000 px this is a quarter pixel.
const TOL: f64 = 0.25;

fn median_ms(mut f: impl FnMut() -> usize) -> (f64, usize) {
    let mut n = f();
    let mut times: Vec<f64> = (0..RUNS)
        .map(|_| {
            let t = Instant::now();
            n = f();
            t.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    times.sort_by(f64::total_cmp);
    (times[RUNS / 2], n)
}

fn row(path: &str, cfg: &BenchConfig, vertices: usize, ms: f64, device: &str) -> Measurement {
    Measurement {
        path: path.into(),
        kind: cfg.workload.kind.to_string(),
        alpha: cfg.workload.alpha,
        curves: cfg.workload.curves,
        vertices,
        ms,
        mverts_per_s: vertices as f64 / ms / 1e3,
        gbytes_per_s: vertices as f64 * 16.0 / ms / 1e6,
        pack_ms: None,
        upload_ms: None,
        readback_ms: None,
        timer: "wall".into(),
        device: device.into(),
        chunks: 0,
        floor_fraction: None,
    }
}

/// Bézier control points of every Catmull-Rom segment: `b₁ = p₁ + (p₂ − p₀)/6`,
/// `b₂ = p₂ − (p₃ − p₁)/6`.
fn beziers(curves: &[Curve]) -> Vec<[[f64; 2]; 4]> {
    let mut out = Vec::new();
    for c in curves {
        for w in c.points.windows(4) {
            let p = |i: usize| [w[i].x, w[i].y];
            let (p0, p1, p2, p3) = (p(0), p(1), p(2), p(3));
            let b1 = [p1[0] + (p2[0] - p0[0]) / 6.0, p1[1] + (p2[1] - p0[1]) / 6.0];
            let b2 = [p2[0] - (p3[0] - p1[0]) / 6.0, p2[1] - (p3[1] - p1[1]) / 6.0];
            out.push([p1, b1, b2, p2]);
        }
    }
    out
}

fn main() {
    let curves = std::env::var("SPLINETESS_PEERS_CURVES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(100_000);
    let cfg = BenchConfig {
        workload: Workload {
            curves,
            ..Default::default()
        },
        runs: RUNS,
        ..Default::default()
    };
    let set = cfg.workload.generate().expect("random curves");
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let s = cfg.workload.samples as usize;
    let segs = beziers(&set);
    let mut rows = Vec::new();

    // kurbo: uniform evaluation, f64.
    {
        use kurbo::{CubicBez, ParamCurve, Point};
        let cubics: Vec<CubicBez> = segs
            .iter()
            .map(|b| {
                let p = |i: usize| Point::new(b[i][0], b[i][1]);
                CubicBez::new(p(0), p(1), p(2), p(3))
            })
            .collect();
        let mut out: Vec<Point> = Vec::with_capacity(cubics.len() * s + curves);
        let (ms, n) = median_ms(|| {
            out.clear();
            for (i, c) in cubics.iter().enumerate() {
                for k in 0..s {
                    out.push(c.eval(k as f64 / s as f64));
                }
                if (i + 1) % 5 == 0 {
                    out.push(c.eval(1.0));
                }
            }
            std::hint::black_box(&out);
            out.len()
        });
        rows.push(row(
            "kurbo-eval-1",
            &cfg,
            n,
            ms,
            "kurbo 0.13 CubicBez::eval, f64, 1 thread",
        ));
    }
    // lyon_geom: adaptive flattening, f32.
    {
        use lyon_geom::{point, CubicBezierSegment};
        let cubics: Vec<CubicBezierSegment<f32>> = segs
            .iter()
            .map(|b| {
                let p = |i: usize| point(b[i][0] as f32, b[i][1] as f32);
                CubicBezierSegment {
                    from: p(0),
                    ctrl1: p(1),
                    ctrl2: p(2),
                    to: p(3),
                }
            })
            .collect();
        let mut out: Vec<[f32; 2]> = Vec::with_capacity(cubics.len() * 64);
        let (ms, n) = median_ms(|| {
            out.clear();
            for c in &cubics {
                out.push([c.from.x, c.from.y]);
                c.for_each_flattened(TOL as f32, &mut |l| out.push([l.to.x, l.to.y]));
            }
            std::hint::black_box(&out);
            out.len()
        });
        rows.push(row(
            "lyon-flatten-1",
            &cfg,
            n,
            ms,
            &format!("lyon_geom 1 for_each_flattened, tolerance {TOL}, f32, 1 thread"),
        ));
    }
    // splinetess: CPU fast path (uniform), its floors, and the GPU.
    for t in [1, threads] {
        rows.extend(bench::bench_cpu(&set, t, true, &cfg));
        rows.push(bench::bench_fill(rows[0].vertices, t, &cfg));
        if threads == 1 {
            break;
        }
    }
    let adaptive: Vec<Curve> = set
        .iter()
        .map(|c| Curve {
            sampling: Sampling::Tolerance(TOL),
            ..c.clone()
        })
        .collect();
    let (ms, n) = median_ms(|| splinetess::cpu::tessellate(&adaptive).vertices.len());
    rows.push(row(
        "cpu-ref-adaptive-1",
        &cfg,
        n,
        ms,
        &format!("splinetess f64 reference, tolerance {TOL} (Wang's formula), 1 thread"),
    ));
    match splinetess::Gpu::new() {
        Ok(gpu) => {
            rows.push(bench::bench_gpu(&gpu, &set, &cfg).expect("gpu bench"));
            let mut out = splinetess::Tessellation::default();
            let (ms, n) = median_ms(|| {
                gpu.tessellate_into(&adaptive, Default::default(), &mut out)
                    .expect("adaptive tessellation");
                out.vertices.len()
            });
            rows.push(row(
                "gpu-adaptive-e2e",
                &cfg,
                n,
                ms,
                &format!("{}, tolerance {TOL}, pack to readback", gpu.describe()),
            ));
        }
        Err(e) => eprintln!("peers: no GPU adapter ({e}): GPU rows left out"),
    }
    bench::set_floor_fractions(&mut rows);
    let kurbo = rows[0].mverts_per_s;
    println!(
        "{:>20} {:>10} {:>9} {:>9} {:>8} {:>6}  device",
        "path", "vertices", "ms", "Mverts/s", "×kurbo", "floor"
    );
    for m in &rows {
        println!(
            "{:>20} {:>10} {:>9.2} {:>9.1} {:>8.2} {:>6}  {}",
            m.path,
            m.vertices,
            m.ms,
            m.mverts_per_s,
            m.mverts_per_s / kurbo,
            m.floor_fraction.map_or("-".into(), |f| format!("{f:.2}")),
            m.device
        );
    }
    for m in &rows {
        println!("{}", serde_json::to_string(m).unwrap_or_default());
    }
}
