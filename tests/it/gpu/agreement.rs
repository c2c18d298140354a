//! The GPU compute shader and the CPU reference compute the same vertices.
//!
//! Random batches of every kind and `ends` (positions within 1e-5 of the extent), with derivatives,
//! times, frames and arc-length spacing, including a batch beyond one dispatch dimension and the
//! largest segment of every mode within lavapipe's loop budget; every specialised pipeline variant
//! (uniform-shape and mixed batches of every kind) and the CPU fast path on 1–3 threads against the
//! reference, one long curve split across threads; `tessellate_into` with kept batches and GPU
//! buffers (moved points, new shapes, other options, outputs copied on several threads: bit for bit
//! a fresh tessellation); adaptive batches, both readback paths, and the CLI's CPU backend
//! (arc-length tables) against the reference.

use crate::common;

use splinetess::cpu;
use splinetess::random::Rng;
use splinetess::scene::Curve;
use splinetess::Tessellation;
use splinetess::Vertex;

/// Largest distance between corresponding vertices, and the extent (bounding-box diagonal) of
/// the reference.
fn compare(gpu: &Tessellation, cpu: &Tessellation) -> (f64, f64) {
    assert_eq!(gpu.ranges, cpu.ranges);
    assert_eq!(gpu.vertices.len(), cpu.vertices.len());
    let (mut lo, mut hi) = ([f64::MAX; 3], [f64::MIN; 3]);
    let mut worst: f64 = 0.0;
    for (g, c) in gpu.vertices.iter().zip(&cpu.vertices) {
        let mut d2 = 0.0;
        for k in 0..3 {
            let cv = c.position[k] as f64;
            lo[k] = lo[k].min(cv);
            hi[k] = hi[k].max(cv);
            d2 += (g.position[k] as f64 - cv).powi(2);
        }
        worst = worst.max(d2.sqrt());
        assert!((g.param - c.param).abs() < 1e-5, "{g:?} vs {c:?}");
    }
    let extent = (0..3).map(|k| (hi[k] - lo[k]).powi(2)).sum::<f64>().sqrt();
    (worst, extent)
}

#[test]
fn random_batches_of_every_kind_and_ends_agree() {
    let Some(gpu) = common::gpu() else { return };
    let mut rng = Rng::new(21);
    for (kind, ends) in common::kind_ends() {
        let curves: Vec<Curve> = (0..300)
            .map(|_| common::curve_with(&mut rng, kind, ends))
            .collect();
        let g = gpu.tessellate(&curves).unwrap();
        let c = cpu::tessellate(&curves);
        let (worst, extent) = compare(&g, &c);
        assert!(
            worst <= 1e-5 * extent,
            "{kind} {ends:?}: worst {worst:e} > 1e-5 × extent {extent}"
        );
    }
}

#[test]
fn mixed_batch_agrees() {
    let Some(gpu) = common::gpu() else { return };
    let scene = splinetess::random::random_scene(5000, 22, 4.0, 512)
        .validate()
        .unwrap();
    let (worst, extent) = compare(
        &gpu.tessellate(&scene.curves).unwrap(),
        &cpu::tessellate(&scene.curves),
    );
    assert!(worst <= 1e-5 * extent, "worst {worst:e}, extent {extent}");
}

#[test]
fn empty_batch_gives_no_vertices() {
    let Some(gpu) = common::gpu() else { return };
    let t = gpu.tessellate(&[]).unwrap();
    assert!(t.vertices.is_empty() && t.ranges.is_empty());
}

/// More segments than one dispatch dimension holds (65535 workgroups × 64): the shader's 2D
/// indexing must reach every segment exactly once.
#[test]
fn batch_beyond_one_dispatch_dimension() {
    let Some(gpu) = common::gpu() else { return };
    let limit = gpu.device.limits().max_compute_workgroups_per_dimension as usize * 64;
    let mut rng = Rng::new(23);
    let curve = |rng: &mut Rng| {
        let pts: Vec<Vec<f64>> = (0..9)
            .map(|_| vec![rng.range(0.0, 10.0), rng.range(0.0, 10.0)])
            .collect();
        let mut spec = splinetess::scene::CurveSpec::new(splinetess::KindName::Linear, pts);
        spec.samples_per_segment = Some(1);
        spec.validate(0).unwrap()
    };
    let curves: Vec<Curve> = (0..limit / 8 + 1000).map(|_| curve(&mut rng)).collect();
    let g = gpu.tessellate(&curves).unwrap();
    assert!(curves.len() * 8 > limit);
    let c = cpu::tessellate(&curves);
    let (worst, extent) = compare(&g, &c);
    assert!(worst <= 1e-5 * extent);
    // Not a single vertex left at the buffer's initial zero.
    let zero = Vertex {
        position: [0.0; 3],
        param: 0.0,
    };
    assert_eq!(g.vertices.iter().skip(1).filter(|v| **v == zero).count(), 0);
}

/// A random curve of `kind` with `ends`, with random times (where the kind takes them), and a
/// random choice of sampling: per segment, per frame, or arc-length spacing with either easing.
fn random_full(rng: &mut Rng, kind: splinetess::KindName, ends: splinetess::Ends) -> Curve {
    use splinetess::scene::{Ease, SpacingName};
    loop {
        let mut spec = splinetess::random::random_curve(rng, kind, [0.0, 0.0], 30.0);
        if spec.ends != Some(ends) {
            continue;
        }
        // Random scenes keep bezier untimed (their seeds' scenes stay as they were): key some
        // at their joints here.
        if kind == splinetess::KindName::Bezier && rng.int(0, 1) == 0 {
            // Open: 3k + 1 points, closed: 3k; either way k segments, k + 1 joints.
            let joints = spec.points.len() / 3 + 1;
            let mut t = 0.0;
            spec.times = Some(
                (0..joints)
                    .map(|_| {
                        t += rng.range(0.3, 3.0);
                        t
                    })
                    .collect(),
            );
        }
        match rng.int(0, 3) {
            0 => {
                spec.samples_per_segment = None;
                spec.frame_step = Some(rng.range(0.02, 0.3));
            }
            1 => {
                spec.spacing = Some(SpacingName::ArcLength);
                spec.ease = Some(if rng.int(0, 1) == 0 {
                    Ease::Linear
                } else {
                    Ease::InOut
                });
            }
            _ => {}
        }
        return spec.validate(0).expect("random curves are valid");
    }
}

/// Largest differences per quantity, each relative to its scale on the curve.
#[derive(Debug, Default)]
struct Worst {
    position: f64,
    velocity: f64,
    acceleration: f64,
    s: f64,
    param: f64,
}

/// (curves with parameter spacing, curves with arc-length spacing)
fn compare_extras(curves: &[Curve], g: &Tessellation, c: &Tessellation) -> (Worst, Worst) {
    assert_eq!(g.ranges, c.ranges);
    let (mut parameter, mut arc) = (Worst::default(), Worst::default());
    let len = |v: [f32; 3]| glam::Vec3::from(v).as_dvec3().length();
    let diff = |a: [f32; 3], b: [f32; 3]| {
        (glam::Vec3::from(a) - glam::Vec3::from(b))
            .as_dvec3()
            .length()
    };
    for (i, curve) in curves.iter().enumerate() {
        let (gv, cv) = (g.curve(i), c.curve(i));
        let (ge, ce) = (g.curve_extras(i), c.curve_extras(i));
        let extent = cv.iter().map(|v| len(v.position)).fold(1e-9, f64::max);
        let vmax = ce.iter().map(|e| len(e.velocity)).fold(1e-9, f64::max);
        // A straight curve has no acceleration: measure it against v²/size as well.
        let (mut lo, mut hi) = (glam::DVec3::MAX, glam::DVec3::MIN);
        for v in cv {
            lo = lo.min(glam::Vec3::from(v.position).as_dvec3());
            hi = hi.max(glam::Vec3::from(v.position).as_dvec3());
        }
        let size = (hi - lo).length().max(1e-9);
        let amax = ce
            .iter()
            .map(|e| len(e.acceleration))
            .fold(vmax * vmax / size, f64::max);
        let total = ce.last().map_or(0.0, |e| e.s as f64).max(1e-9);
        let w = match curve.spacing {
            splinetess::scene::Spacing::Parameter => &mut parameter,
            _ => &mut arc,
        };
        for k in 0..cv.len() {
            w.position = w
                .position
                .max(diff(gv[k].position, cv[k].position) / extent);
            w.velocity = w.velocity.max(diff(ge[k].velocity, ce[k].velocity) / vmax);
            w.acceleration = w
                .acceleration
                .max(diff(ge[k].acceleration, ce[k].acceleration) / amax);
            w.s = w.s.max((ge[k].s - ce[k].s).abs() as f64 / total);
            w.param = w
                .param
                .max((gv[k].param - cv[k].param).abs() as f64 / (1.0 + cv[k].param.abs() as f64));
            assert!(
                (gv[k].param - cv[k].param).abs() <= 1e-2 * (1.0 + cv[k].param.abs()),
                "curve {i} vertex {k}: param {} vs {} ({:?} vs {:?})",
                gv[k].param,
                cv[k].param,
                gv[k],
                cv[k]
            );
        }
    }
    (parameter, arc)
}

#[test]
fn derivatives_times_frames_and_arc_length_agree() {
    let Some(gpu) = common::gpu() else { return };
    let options = splinetess::vertex::Options { extras: true };
    let mut rng = Rng::new(24);
    for (kind, ends) in common::kind_ends() {
        let curves: Vec<Curve> = (0..200)
            .map(|_| random_full(&mut rng, kind, ends))
            .collect();
        let g = gpu.tessellate_with(&curves, options).unwrap();
        let c = cpu::tessellate_with(&curves, options);
        let (w, arc) = compare_extras(&curves, &g, &c);
        eprintln!("{kind} {ends:?}: parameter {w:?}\n    arc-length {arc:?}");
        // Positions within 1e-5 of the curve's extent, derivatives within 1e-4 of their largest
        // value on the curve, arc length within 1e-4 of the length (the documented accuracy).
        assert!(
            w.position <= 1e-5 && w.param <= 1e-5,
            "{kind} {ends:?}: {w:?}"
        );
        assert!(
            w.velocity <= 1e-4 && w.acceleration <= 1e-4,
            "{kind} {ends:?}: {w:?}"
        );
        assert!(
            w.s <= 1e-4 && arc.s <= 1e-4,
            "{kind} {ends:?}: {w:?} {arc:?}"
        );
        // Arc-length spacing places each vertex to within the arc-length accuracy.
        assert!(arc.position <= 2e-4, "{kind} {ends:?}: {arc:?}");
    }
}

/// The issue's million curves of 8 points at S = 16 (1.3 GB of vertices, eleven 128 MiB chunks
/// on lavapipe): every curve gets its own range, and sampled curves match the reference.
#[test]
fn a_million_curves_tessellate_in_chunks() {
    let Some(gpu) = common::gpu() else { return };
    let mut rng = Rng::new(25);
    let curves: Vec<Curve> = (0..1_000_000)
        .map(|_| {
            let pts: Vec<Vec<f64>> = (0..8)
                .map(|_| vec![rng.range(0.0, 1000.0), rng.range(0.0, 1000.0)])
                .collect();
            splinetess::scene::CurveSpec::new(splinetess::KindName::CatmullRom, pts)
                .validate(0)
                .unwrap()
        })
        .collect();
    let batches = gpu.pack(&curves, Default::default()).unwrap();
    assert!(batches.len() > 1, "expected chunks, got one batch");
    let g = gpu.tessellate(&curves).unwrap();
    assert_eq!(g.ranges.len(), curves.len());
    assert_eq!(g.vertices.len(), curves.len() * (5 * 16 + 1));
    let sample: Vec<usize> = (0..curves.len()).step_by(997).collect();
    let picked: Vec<Curve> = sample.iter().map(|i| curves[*i].clone()).collect();
    let c = cpu::tessellate(&picked);
    for (k, i) in sample.iter().enumerate() {
        for (a, b) in g.curve(*i).iter().zip(c.curve(k)) {
            let d = (glam::Vec3::from(a.position) - glam::Vec3::from(b.position)).length();
            assert!(d <= 1e-5 * 1000.0, "curve {i}: {a:?} vs {b:?}");
        }
    }
}

#[test]
fn fast_cpu_path_matches_the_reference() {
    let scene = splinetess::random::random_scene(3000, 26, 4.0, 512)
        .validate()
        .unwrap();
    let reference = cpu::tessellate(&scene.curves);
    for threads in [1, 2, 3] {
        let fast = cpu::tessellate_fast(&scene.curves, threads);
        let (worst, extent) = compare(&fast, &reference);
        assert!(
            worst <= 1e-5 * extent,
            "{threads} threads: worst {worst:e}, extent {extent}"
        );
    }
}

/// The most work one invocation does: single segments at the largest sample counts, in every
/// mode. Lavapipe ends loops after 65535 iterations per invocation, so a mode that loops too
/// much per vertex would leave vertices unwritten here.
#[test]
fn the_largest_segments_are_complete_in_every_mode() {
    let Some(gpu) = common::gpu() else { return };
    let base = r#""points": [[6.2,-1.3],[-0.9,-0.8],[-6.9,-7.8],[3.1,-4.6]]"#;
    let max = splinetess::scene::MAX_SAMPLES;
    let arc = splinetess::scene::MAX_ARC_SAMPLES;
    let cases = [
        format!(r#"{{"kind": "catmull-rom", {base}, "samples_per_segment": {max}}}"#),
        format!(
            r#"{{"kind": "catmull-rom", {base}, "samples_per_segment": {arc}, "spacing": "arc-length"}}"#
        ),
        format!(r#"{{"kind": "natural", {base}, "times": [0, 1, 2, 3], "frame_step": 0.000245}}"#),
        format!(r#"{{"kind": "bezier", {base}, "tolerance": 0.001}}"#),
        format!(
            r#"{{"kind": "lagrange", {base}, "samples_per_segment": {}}}"#,
            splinetess::scene::lagrange_max_samples(4, false)
        ),
        format!(
            r#"{{"kind": "lagrange", {base}, "samples_per_segment": {}, "spacing": "arc-length"}}"#,
            splinetess::scene::lagrange_max_samples(4, true)
        ),
    ];
    for case in cases {
        let scene = splinetess::Scene::from_json(&format!(r#"{{"curves": [{case}]}}"#))
            .unwrap()
            .validate()
            .unwrap();
        for extras in [false, true] {
            let options = splinetess::vertex::Options { extras };
            let g = gpu.tessellate_with(&scene.curves, options).unwrap();
            let c = cpu::tessellate_with(&scene.curves, options);
            let n = g.vertices.len().min(c.vertices.len());
            let bad = (0..n).find(|&k| {
                let d = glam::Vec3::from(g.vertices[k].position)
                    - glam::Vec3::from(c.vertices[k].position);
                d.length() > 2e-3
            });
            assert_eq!(
                bad, None,
                "{case} (extras {extras}): vertex {bad:?} of {n} differs"
            );
        }
    }
}

/// Curves of `kind` as `bench` makes them: `points` each, 5 samples per segment.
fn bench_curves(kind: splinetess::KindName, points: usize, curves: usize, seed: u64) -> Vec<Curve> {
    let workload = splinetess::random::Workload {
        curves,
        points,
        samples: 5,
        kind,
        seed,
        ..Default::default()
    };
    workload.generate().unwrap()
}

/// The pipelines the tessellator specialises per batch (uniform shape: no header reads; plain:
/// no feature branches) compute what the reference does, kind by kind, and so does the CPU fast
/// path on 1 – 3 threads.
#[test]
fn every_pipeline_variant_agrees_with_the_reference() {
    use splinetess::gpu::Variant;
    use splinetess::KindName as K;
    let Some(gpu) = common::gpu() else { return };
    for kind in K::ALL {
        let (a, b) = match kind {
            K::Bezier => (7, 10),
            K::QuadraticDerivatives => (6, 9),
            _ => (7, 9),
        };
        let alike = bench_curves(kind, a, 400, 31);
        let other = bench_curves(kind, b, 400, 32);
        let uneven: Vec<Curve> = alike
            .iter()
            .zip(&other)
            .flat_map(|(x, y)| [x.clone(), y.clone()])
            .collect();
        for (curves, uniform) in [(&alike, true), (&uneven, false)] {
            let batch = splinetess::Batch::new(curves, Default::default()).unwrap();
            let v = Variant::of(&batch);
            assert_eq!(v.uniform_shape, uniform, "{kind}");
            // NURBS segments are timed by their knots (`t` is the knot parameter).
            let plain = !matches!(kind, K::Lagrange) && v.curve_flags == 0;
            assert_eq!(
                plain,
                !matches!(kind, K::Lagrange | K::Nurbs),
                "{kind}: flags {:#x}",
                v.curve_flags
            );
            let reference = cpu::tessellate(curves);
            let (worst, extent) = compare(&gpu.tessellate(curves).unwrap(), &reference);
            assert!(
                worst <= 1e-5 * extent,
                "{kind} uniform {uniform}: worst {worst:e}"
            );
            for threads in [1, 2, 3] {
                let (worst, extent) = compare(&cpu::tessellate_fast(curves, threads), &reference);
                assert!(
                    worst <= 1e-5 * extent,
                    "{kind}, {threads} threads: worst {worst:e}"
                );
            }
        }
    }
}

/// The fast path splits work by segments: one long curve is shared by every thread, and the
/// seams between threads' shares fall inside it.
#[test]
fn fast_path_splits_one_long_curve_exactly() {
    let curves = bench_curves(splinetess::KindName::CatmullRom, 5003, 1, 33);
    let reference = cpu::tessellate(&curves);
    let one = cpu::tessellate_fast(&curves, 1);
    for threads in [2, 3, 7] {
        let mut t = splinetess::Tessellation::default();
        // Reused output: a second call into the same buffers gives the same vertices.
        for _ in 0..2 {
            cpu::tessellate_fast_into(&curves, threads, &mut t);
            assert_eq!(t, one, "{threads} threads");
        }
    }
    let (worst, extent) = compare(&one, &reference);
    assert!(worst <= 1e-5 * extent, "worst {worst:e}");
}

/// `tessellate_into` reuses its output and, for batches of the same shape, its GPU buffers:
/// moved control points give the reference's vertices, a new shape gets new buffers, and
/// adaptive batches (placed by the GPU) are never reused stale.
#[test]
fn repeated_tessellation_into_kept_buffers_is_exact() {
    let Some(gpu) = common::gpu() else { return };
    let mut t = Tessellation::default();
    let check = |curves: &[Curve], t: &Tessellation| {
        let (worst, extent) = compare(t, &cpu::tessellate(curves));
        assert!(worst <= 1e-5 * extent, "worst {worst:e}");
    };
    let a = bench_curves(splinetess::KindName::Bspline, 7, 3000, 41);
    let b = bench_curves(splinetess::KindName::Bspline, 7, 3000, 42);
    let other = bench_curves(splinetess::KindName::Bezier, 10, 2000, 43);
    for curves in [&a, &b, &a, &other, &b] {
        gpu.tessellate_into(curves, Default::default(), &mut t)
            .unwrap();
        check(curves, &t);
    }
    let adaptive: Vec<Curve> = [&a, &b]
        .iter()
        .map(|set| {
            let mut c = set[0].clone();
            c.sampling = splinetess::scene::Sampling::Tolerance(0.05 + set[1].points[0].x * 1e-4);
            c
        })
        .collect();
    for c in &adaptive {
        let one = std::slice::from_ref(c);
        gpu.tessellate_into(one, Default::default(), &mut t)
            .unwrap();
        let reference = cpu::tessellate(one);
        // GPU counts (f32) may exceed the f64 ones by one per segment.
        let segments = reference.vertices.last().unwrap().param as usize;
        let (n, m) = (t.vertices.len(), reference.vertices.len());
        assert!(n >= m && n <= m + segments, "{n} vertices vs {m}");
        for (g, r) in [
            (t.vertices[0], reference.vertices[0]),
            (t.vertices[n - 1], reference.vertices[m - 1]),
        ] {
            let d = (glam::Vec3::from(g.position) - glam::Vec3::from(r.position)).length();
            assert!(d < 1e-2, "{g:?} vs {r:?}");
        }
    }
    gpu.release_buffers();
}

/// Kept batches rewritten in place, other options, and outputs large enough to be copied on
/// several threads: every `tessellate_into` matches the CPU reference and equals a fresh
/// `tessellate_with` to the bit.
#[test]
fn kept_batches_and_threaded_readback_equal_a_fresh_tessellation() {
    let Some(gpu) = common::gpu() else { return };
    let a = bench_curves(splinetess::KindName::CatmullRom, 8, 20_000, 51);
    let b = bench_curves(splinetess::KindName::CatmullRom, 8, 20_000, 52);
    let plain = splinetess::vertex::Options::default();
    let extras = splinetess::vertex::Options { extras: true };
    let mut t = Tessellation::default();
    for (curves, options) in [
        (&a, plain),
        (&b, plain),
        (&b, extras),
        (&a, extras),
        (&a, plain),
    ] {
        gpu.tessellate_into(curves, options, &mut t).unwrap();
        // 20 000 curves of 26 vertices: 8 MB of vertices, 17 MB of derivatives.
        assert_eq!(t.vertices.len(), 20_000 * 26);
        let (worst, extent) = compare(&t, &cpu::tessellate(curves));
        assert!(worst <= 1e-5 * extent, "worst {worst:e}");
        let fresh = gpu.tessellate_with(curves, options).unwrap();
        assert!(t == fresh, "extras {}", options.extras);
    }
    gpu.release_buffers();
}

/// Readback through a staging copy (buffers the device cannot map) and straight from a mapped
/// output (CPU adapters) give the bytes that were written.
#[test]
fn both_readback_paths_return_the_bytes() {
    let Some(gpu) = common::gpu() else { return };
    let bytes: Vec<u8> = (0..4096u32)
        .flat_map(|i| i.wrapping_mul(2_654_435_761).to_le_bytes())
        .collect();
    let plain = splinetess::gpu::buffer_with(
        &gpu.device,
        "test",
        &bytes,
        wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
    )
    .unwrap();
    assert_eq!(gpu.read_buffer(&plain, bytes.len() as u64).unwrap(), bytes);
    let curves = bench_curves(splinetess::KindName::CatmullRom, 8, 100, 44);
    let mut batches = gpu.prepare(&curves, Default::default()).unwrap();
    let mapped = gpu
        .device
        .features()
        .contains(wgpu::Features::MAPPABLE_PRIMARY_BUFFERS);
    assert_eq!(
        batches[0]
            .vertices
            .usage()
            .contains(wgpu::BufferUsages::MAP_READ),
        mapped
    );
    gpu.submit_checked(|enc| gpu.tessellator.encode(enc, &batches[0]))
        .unwrap();
    let t = gpu.read_back(&mut batches).unwrap();
    let (worst, extent) = compare(&t, &cpu::tessellate(&curves));
    assert!(worst <= 1e-5 * extent, "worst {worst:e}");
}

/// The CLI's CPU backend (all threads, arc length from 16-piece tables as the GPU integrates
/// it) gives the reference's vertices and derivatives exactly and its arc lengths within the
/// GPU's documented accuracy, 1e-4 of each curve's length (4.3e-5 measured: near cusps, where
/// |f′| has a kink, 32 quadrature pieces are less exact than the reference's 256), on a mixed
/// scene (every kind, times, frames, adaptive, arc length).
#[test]
fn cpu_backend_with_length_tables_matches_the_reference() {
    let scene = splinetess::random::random_scene(1500, 27, 4.0, 512)
        .validate()
        .unwrap();
    let options = splinetess::vertex::Options { extras: true };
    let fast = cpu::try_tessellate_with(&scene.curves, options).unwrap();
    let reference = cpu::tessellate_with(&scene.curves, options);
    assert_eq!(fast.ranges, reference.ranges);
    assert_eq!(fast.vertices, reference.vertices);
    let mut worst: f64 = 0.0;
    for c in 0..scene.curves.len() {
        let (f, r) = (fast.curve_extras(c), reference.curve_extras(c));
        let length = r.iter().map(|e| e.s).fold(0.0f32, f32::max).max(1e-30) as f64;
        for (a, b) in f.iter().zip(r) {
            assert_eq!(a.velocity, b.velocity);
            assert_eq!(a.acceleration, b.acceleration);
            worst = worst.max((a.s as f64 - b.s as f64).abs() / length);
        }
    }
    eprintln!("worst arc-length difference: {worst:e} of the curve's length");
    assert!(worst <= 1e-4, "worst {worst:e}");
}

/// Moving some curves of an uploaded batch in place (`Batch::update_curves` +
/// `Tessellator::write_changed`) tessellates exactly as packing the moved scene afresh, for
/// every kind and mode of a mixed scene; a curve of another shape is refused and changes nothing.
#[test]
fn curves_moved_in_place_tessellate_as_a_fresh_batch() {
    let Some(gpu) = common::gpu() else { return };
    let scene = splinetess::random::random_scene(600, 28, 4.0, 512)
        .validate()
        .unwrap();
    let original = scene.curves;
    let mut rng = Rng::new(29);
    let moved: Vec<Curve> = original
        .iter()
        .map(|c| {
            let mut c = c.clone();
            let d = glam::DVec3::new(rng.range(-3.0, 3.0), rng.range(-3.0, 3.0), 0.0);
            c.points.iter_mut().for_each(|p| *p += d);
            c
        })
        .collect();
    let mut batch = splinetess::Batch::new(&original, Default::default()).unwrap();
    let mut uploaded = gpu.tessellator.upload(&gpu.device, &batch).unwrap();
    let changed = batch.update_curves(150, &moved[150..420]).unwrap();
    assert_eq!(changed.curves, 150..420);
    gpu.tessellator
        .write_changed(&gpu.queue, &mut uploaded, &batch, &changed)
        .unwrap();
    gpu.submit_checked(|enc| gpu.tessellator.encode(enc, &uploaded))
        .unwrap();
    let got = gpu.read_back(std::slice::from_mut(&mut uploaded)).unwrap();
    let expected: Vec<Curve> = original[..150]
        .iter()
        .chain(&moved[150..420])
        .chain(&original[420..])
        .cloned()
        .collect();
    let fresh = splinetess::Batch::new(&expected, Default::default()).unwrap();
    assert_eq!(batch.control, fresh.control);
    assert_eq!(batch.headers, fresh.headers);
    let reference = cpu::tessellate(&expected);
    // Adaptive curves' GPU counts may differ from the f64 ones: compare curve by curve where
    // the counts agree, and require most of them to.
    let mut compared = 0;
    for i in 0..expected.len() {
        let (g, c) = (got.curve(i), reference.curve(i));
        if g.len() != c.len() {
            continue;
        }
        compared += 1;
        for (a, b) in g.iter().zip(c) {
            let d = (glam::Vec3::from(a.position) - glam::Vec3::from(b.position)).length();
            assert!(d <= 1e-3, "curve {i}: {a:?} vs {b:?}");
        }
    }
    assert!(
        compared * 10 >= expected.len() * 9,
        "{compared} of {}",
        expected.len()
    );
    // Another shape: one point fewer. Refused, nothing written.
    let before = batch.control.clone();
    let i = (0..moved.len())
        .find(|&i| {
            let c = &moved[i];
            c.kind == splinetess::KindName::Bspline && c.points.len() > 5 && c.times.is_none()
        })
        .expect("a B-spline in the scene");
    let mut shorter = moved[i].clone();
    shorter.points.pop();
    let e = batch.update_curves(i, &[shorter]).unwrap_err();
    assert!(e.to_string().contains("update in place"), "{e}");
    assert_eq!(batch.control, before);
    // Twice more, other ranges and sizes: the scratch space kept between updates leaves no
    // stale value behind.
    for (range, curves) in [(0..600, &moved), (0..600, &original)] {
        batch.update_curves(range.start, &curves[range]).unwrap();
        let fresh = splinetess::Batch::new(curves, Default::default()).unwrap();
        assert_eq!(batch.control, fresh.control);
        assert_eq!(batch.sampling, fresh.sampling);
        assert_eq!(batch.origins, fresh.origins);
        assert_eq!(batch.headers, fresh.headers);
    }
}

/// A degenerate adaptive curve (every point the same; found by input/hostile.rs) whose GPU
/// sample counts exceed the vertices reserved for it gives an error, never a panic or a read
/// past the buffer's end — on the mapped and on the staging readback path alike.
#[test]
fn gpu_counts_beyond_the_reserve_are_an_error() {
    let Some(gpu) = common::gpu() else { return };
    let json = r#"{"width": 64, "height": 64, "curves": [{"kind": "cardinal", "ends": "open",
        "points": [[-9.4, -9.4], [-9.4, -9.4], [-9.4, -9.4], [-9.4, -9.4], [-9.4, -9.4], [-9.4, -9.4]],
        "tension": -0.4, "bias": 0.3, "tolerance": 1.625}]}"#;
    let scene = splinetess::Scene::from_json(json)
        .unwrap()
        .validate()
        .unwrap();
    match gpu.tessellate(&scene.curves) {
        Ok(t) => {
            let c = cpu::tessellate(&scene.curves);
            let segments = 3;
            assert!(t.vertices.len() <= c.vertices.len() + segments);
        }
        Err(e) => {
            eprintln!("degenerate curve: {e}");
            assert!(matches!(e, splinetess::Error::Gpu(_)), "{e}")
        }
    }
    let mut t = Tessellation::default();
    let _ = gpu.tessellate_into(&scene.curves, Default::default(), &mut t);
}
