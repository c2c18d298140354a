//! Knot-spaced cardinal curves (`alpha`, issue 25 item 1): centripetal and chordal segments
//! against an independent f64 Barry–Goldman evaluation, on the CPU reference, the CPU fast path
//! and the GPU; no cusps with α = ½; `alpha: 0` unchanged to the byte; `check`'s messages.
//!
//! On random uneven points with near-coincident ones (every `ends`), positions and first
//! derivatives: the plan in f64 (1e-9), the CPU reference, the fast path and the GPU within the
//! agreement tests' tolerances (measured 1.3e-6, 2.0e-6 and 7.0e-6 of the extent; derivatives 5e-8
//! and 1.0e-5 of the largest speed); no interior speed minimum of a centripetal segment near zero
//! (slowest 1.1e-2 of its chord; a uniform cusp on the same test stops at 3e-12); the
//! coincident-point rule; times (velocity continuous in time, knot-spaced keys give the pyramid);
//! arc-length, frame and adaptive sampling, GPU against CPU; movers; `alpha: 0` byte-identical on
//! both backends and in the render; Bézier curves keyed at their joints (`times`) against the
//! Bernstein form and `dB/du/Δ_k` in f64, open and closed, the mover, GPU against CPU.

use crate::common;

use common::{assert_error, run, stderr, stdout, tmp};
use glam::DVec3;
use splinetess::cpu::{self, Evaluator};
use splinetess::kind::{window_points, Ends, KindName};
use splinetess::lower::{Plan, Samples};
use splinetess::random::Rng;
use splinetess::scene::{Curve, CurveSpec};
use splinetess::vertex::Options;
use splinetess::Tessellation;

/// `(value, d/dt)` of `((tb − t)·a + (t − ta)·b)/(tb − ta)`, a step of the pyramid.
fn lerp(a: (DVec3, DVec3), b: (DVec3, DVec3), ta: f64, tb: f64, t: f64) -> (DVec3, DVec3) {
    let h = tb - ta;
    (
        ((tb - t) * a.0 + (t - ta) * b.0) / h,
        ((tb - t) * a.1 + (t - ta) * b.1 + (b.0 - a.0)) / h,
    )
}

/// The Catmull-Rom segment `p1 → p2` by Barry and Goldman's pyramid on the knots
/// `t_{j+1} = t_j + knot[j]`, at `u ∈ [0, 1]` (`t = t1 + u·(t2 − t1)`): position and `d/du`.
fn barry_goldman_knots(p: [DVec3; 4], knot: [f64; 3], u: f64) -> (DVec3, DVec3) {
    let t0 = 0.0;
    let t1 = t0 + knot[0];
    let t2 = t1 + knot[1];
    let t3 = t2 + knot[2];
    let t = t1 + u * (t2 - t1);
    let pt = |q: DVec3| (q, DVec3::ZERO);
    let a1 = lerp(pt(p[0]), pt(p[1]), t0, t1, t);
    let a2 = lerp(pt(p[1]), pt(p[2]), t1, t2, t);
    let a3 = lerp(pt(p[2]), pt(p[3]), t2, t3, t);
    let b1 = lerp(a1, a2, t0, t2, t);
    let b2 = lerp(a2, a3, t1, t3, t);
    let c = lerp(b1, b2, t1, t2, t);
    (c.0, c.1 * (t2 - t1))
}

/// [`barry_goldman_knots`] with the knots `|p_{j+1} − p_j|^α`.
fn barry_goldman(p: [DVec3; 4], alpha: f64, u: f64) -> (DVec3, DVec3) {
    let knot = std::array::from_fn(|j| (p[j + 1] - p[j]).length().powf(alpha));
    barry_goldman_knots(p, knot, u)
}

/// Random uneven points: a walk whose steps vary by up to 300× in length, some in 3D, and
/// (`near`) now and then a point within 10⁻⁴ of a step of its predecessor.
fn uneven_points(rng: &mut Rng, n: usize, near: bool) -> Vec<[f64; 3]> {
    let z = rng.range(0.0, 1.0) < 0.3;
    let mut p = [rng.range(-5.0, 5.0), rng.range(-5.0, 5.0), 0.0];
    let mut out = vec![p];
    while out.len() < n {
        let len = if near && rng.range(0.0, 1.0) < 0.25 {
            1e-4 * rng.range(0.5, 2.0)
        } else {
            10f64.powf(rng.range(-1.5, 1.0))
        };
        let a = rng.range(0.0, std::f64::consts::TAU);
        let dz = if z { rng.range(-1.0, 1.0) } else { 0.0 };
        let d = DVec3::new(a.cos(), a.sin(), dz).normalize() * len;
        p = [p[0] + d.x, p[1] + d.y, p[2] + d.z];
        out.push(p);
    }
    out
}

/// A validated cardinal-family curve with `alpha` (and `extra` fields as JSON).
fn knot_curve(kind: KindName, points: &[[f64; 3]], ends: Ends, alpha: f64, s: u32) -> Curve {
    let mut spec = CurveSpec::new(kind, points.iter().copied());
    spec.ends = Some(ends);
    spec.alpha = Some(alpha);
    spec.samples_per_segment = Some(s);
    spec.validate(0).unwrap()
}

/// Every segment of `c` (Catmull-Rom) at `u = k/S` by the pyramid: positions and `d/du`, in
/// the tessellation's vertex order (the last segment also at `u = 1`).
fn pyramid_vertices(c: &Curve, s: usize) -> Vec<(DVec3, DVec3)> {
    let w = window_points(&c.points, c.ends);
    let segments = w.len() - 3;
    let mut out = Vec::new();
    for i in 0..segments {
        let g = [w[i], w[i + 1], w[i + 2], w[i + 3]];
        let last = usize::from(i + 1 == segments);
        for k in 0..s + last {
            out.push(barry_goldman(g, c.alpha, k as f64 / s as f64));
        }
    }
    out
}

/// Bounding-box diagonal and largest speed of reference vertices.
fn extent_and_speed(v: &[(DVec3, DVec3)]) -> (f64, f64) {
    let lo = v.iter().fold(DVec3::MAX, |m, (p, _)| m.min(*p));
    let hi = v.iter().fold(DVec3::MIN, |m, (p, _)| m.max(*p));
    let vmax = v.iter().map(|(_, d)| d.length()).fold(1e-12, f64::max);
    ((hi - lo).length(), vmax)
}

/// Worst position error over the extent and velocity error over the largest speed of curve `i`
/// of `t` against the reference vertices `r` (velocity only when `t` has extras).
///
/// f32 holds a vertex within its rounding of the curve's coordinates, which the points bound,
/// not the drawn part (a segment between two nearly coincident points is tiny): both errors
/// are measured against the larger of the drawn extent and the points' (velocities in `u`
/// are lengths too).
fn worst(t: &Tessellation, c: &Curve, i: usize, r: &[(DVec3, DVec3)]) -> (f64, f64) {
    let (drawn, vmax) = extent_and_speed(r);
    let lo = c.points.iter().fold(DVec3::MAX, |m, p| m.min(*p));
    let hi = c.points.iter().fold(DVec3::MIN, |m, p| m.max(*p));
    let extent = drawn.max((hi - lo).length());
    let vmax = vmax.max(extent);
    let range = t.ranges[i].clone();
    assert_eq!(range.len(), r.len(), "vertex count of curve {i}");
    let (mut wp, mut wv) = (0.0f64, 0.0f64);
    for (k, (p, d)) in r.iter().enumerate() {
        wp = wp.max((t.position(i, k) - *p).length() / extent);
        if !t.extras.is_empty() {
            let e = t.curve_extras(i)[k].velocity;
            let e = DVec3::new(e[0] as f64, e[1] as f64, e[2] as f64);
            wv = wv.max((e - *d).length() / vmax);
        }
    }
    (wp, wv)
}

/// Random centripetal (α = ½), chordal (1) and in-between Catmull-Rom curves of every `ends`,
/// with near-coincident points.
fn random_knot_curves(seed: u64, count: usize) -> Vec<Curve> {
    let mut rng = Rng::new(seed);
    let ends = [Ends::Open, Ends::Extend, Ends::Closed];
    let alphas = [0.5, 1.0, 0.25, 0.75];
    (0..count)
        .map(|i| {
            let n = rng.int(4, 10);
            let points = uneven_points(&mut rng, n, i % 2 == 0);
            knot_curve(KindName::CatmullRom, &points, ends[i % 3], alphas[i % 4], 8)
        })
        .collect()
}

#[test]
fn plans_equal_the_barry_goldman_pyramid_in_f64() {
    for c in random_knot_curves(1, 400) {
        let plan = Plan::new(&c);
        let e = Evaluator::new(&plan);
        let r = pyramid_vertices(&c, 8);
        let (extent, vmax) = extent_and_speed(&r);
        for (k, (p, d)) in r.iter().enumerate() {
            let (seg, u) = ((k / 8).min(plan.segments - 1), k as f64 / 8.0);
            let q = e.eval(seg, u - seg as f64);
            let dp = (q.p + plan.origin - *p).length() / extent;
            let dv = (q.d1 - *d).length() / vmax;
            assert!(dp < 1e-9 && dv < 1e-9, "α {}: {dp:e} {dv:e}", c.alpha);
        }
    }
}

#[test]
fn cpu_reference_and_fast_path_equal_the_pyramid() {
    let curves = random_knot_curves(2, 300);
    let refs: Vec<_> = curves.iter().map(|c| pyramid_vertices(c, 8)).collect();
    let reference = cpu::tessellate_with(&curves, Options { extras: true });
    let fast = cpu::tessellate_fast(&curves, 2);
    let (mut r, mut f) = ((0.0f64, 0.0f64), 0.0f64);
    for (i, v) in refs.iter().enumerate() {
        let (p, d) = worst(&reference, &curves[i], i, v);
        r = (r.0.max(p), r.1.max(d));
        f = f.max(worst(&fast, &curves[i], i, v).0);
    }
    eprintln!(
        "reference: position {:e}, velocity {:e}; fast: {f:e}",
        r.0, r.1
    );
    // The agreement tests' tolerances: 1e-5 of the extent, 1e-4 of the largest speed.
    assert!(r.0 <= 1e-5 && r.1 <= 1e-4, "reference {r:?}");
    assert!(f <= 1e-5, "fast {f:e}");
}

#[test]
fn gpu_equals_the_pyramid() {
    let Some(gpu) = common::gpu() else { return };
    let curves = random_knot_curves(3, 600);
    let t = gpu
        .tessellate_with(&curves, Options { extras: true })
        .unwrap();
    let mut w = (0.0f64, 0.0f64);
    for (i, c) in curves.iter().enumerate() {
        let (p, d) = worst(&t, c, i, &pyramid_vertices(c, 8));
        w = (w.0.max(p), w.1.max(d));
    }
    eprintln!("gpu: position {:e}, velocity {:e}", w.0, w.1);
    // The agreement tests' tolerances: 1e-5 of the extent, 1e-4 of the largest speed.
    assert!(w.0 <= 1e-5 && w.1 <= 1e-4, "{w:?}");
}

/// Slowest speed at an interior local minimum of a segment's speed (where a cusp would be),
/// over its chord, sampled at 4000 points; `f64::MAX` when the speed has none (its slowest
/// points are its ends, which a short neighbouring chord may make slow without a cusp).
fn slowest(e: &Evaluator, plan: &Plan, seg: usize) -> f64 {
    let chord = (plan.control[4 * seg + 2] - plan.control[4 * seg]).length();
    let speed: Vec<f64> = (0..=4000)
        .map(|k| e.eval(seg, k as f64 / 4000.0).d1.length())
        .collect();
    speed
        .windows(3)
        .filter(|w| w[1] <= w[0] && w[1] <= w[2])
        .map(|w| w[1] / chord)
        .fold(f64::MAX, f64::min)
}

#[test]
fn centripetal_segments_have_no_cusps() {
    let mut rng = Rng::new(4);
    let (mut centripetal, mut uniform) = (f64::MAX, f64::MAX);
    for _ in 0..300 {
        let n = rng.int(4, 9);
        let points = uneven_points(&mut rng, n, false);
        for (alpha, worst) in [(0.5, &mut centripetal), (1e-9, &mut uniform)] {
            let c = knot_curve(KindName::CatmullRom, &points, Ends::Extend, alpha, 8);
            let plan = Plan::new(&c);
            let e = Evaluator::new(&plan);
            for seg in 0..plan.segments {
                *worst = worst.min(slowest(&e, &plan, seg));
            }
        }
    }
    eprintln!("slowest speed / chord: centripetal {centripetal:e}, (nearly) uniform {uniform:e}");
    assert!(centripetal > 5e-3, "centripetal {centripetal:e}");
    // Tangents 3× the chord at both ends: uniform Catmull-Rom stops dead at u = ½, a cusp.
    let cusp = [
        [-5.0, 0.0, 0.0],
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [6.0, 0.0, 0.0],
    ];
    let at = |alpha: f64| {
        let c = knot_curve(KindName::CatmullRom, &cusp, Ends::Open, alpha, 8);
        let plan = Plan::new(&c);
        slowest(&Evaluator::new(&plan), &plan, 0)
    };
    let (uniform, centripetal) = (at(1e-12), at(0.5));
    eprintln!("the cusp: uniform {uniform:e}, centripetal {centripetal:e}");
    assert!(
        uniform < 1e-9 && centripetal > 0.1,
        "{uniform:e} {centripetal:e}"
    );
}

#[test]
fn coincident_points_follow_the_floor_rule() {
    // p2 = p1 exactly: that chord counts as 1e-6 of the mean chord.
    let points = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [2.0, 1.0, 0.0],
        [4.0, 0.0, 0.0],
    ];
    for alpha in [0.5, 1.0] {
        for ends in [Ends::Open, Ends::Extend, Ends::Closed] {
            let c = knot_curve(KindName::CatmullRom, &points, ends, alpha, 16);
            let plan = Plan::new(&c);
            assert!(plan.control.iter().all(|v| v.is_finite()), "{ends:?}");
            let w = window_points(&c.points, ends);
            let chords: Vec<f64> = w.windows(2).map(|p| (p[1] - p[0]).length()).collect();
            let floor = 1e-6 * chords.iter().sum::<f64>() / chords.len() as f64;
            let e = Evaluator::new(&plan);
            for i in 0..plan.segments {
                let g = [w[i], w[i + 1], w[i + 2], w[i + 3]];
                let knot = std::array::from_fn(|j| chords[i + j].max(floor).powf(alpha));
                for k in 0..=16 {
                    let u = k as f64 / 16.0;
                    let (p, _) = barry_goldman_knots(g, knot, u);
                    let q = e.eval(i, u);
                    assert!((q.p - p).length() < 1e-9, "{ends:?} {i} {u}: {q:?} {p}");
                }
            }
            let t = cpu::tessellate_with(std::slice::from_ref(&c), Options { extras: true });
            assert!(t
                .vertices
                .iter()
                .all(|v| v.position.iter().all(|x| x.is_finite())));
            assert!(t
                .extras
                .iter()
                .all(|e| e.velocity.iter().all(|x| x.is_finite()) && e.s.is_finite()));
            if let Some(gpu) = common::gpu() {
                let g = gpu.tessellate(&[c]).unwrap();
                assert!(g
                    .vertices
                    .iter()
                    .all(|v| v.position.iter().all(|x| x.is_finite())));
            }
        }
    }
    // Every point the same: uniform knots, a curve standing still.
    let same = [[3.0, 1.0, 0.0]; 4];
    let c = knot_curve(KindName::CatmullRom, &same, Ends::Open, 0.5, 4);
    let t = cpu::tessellate(&[c]);
    assert!((0..t.vertices.len()).all(|k| t.position(0, k) == DVec3::new(3.0, 1.0, 0.0)));
}

/// With `times`, the velocity in time is the same on both sides of each joint (c = 0), and
/// keys spaced as the knots give the Barry–Goldman curve.
#[test]
fn times_keep_velocity_continuous_and_knot_keys_give_the_pyramid() {
    let mut rng = Rng::new(5);
    for _ in 0..100 {
        let n = rng.int(4, 8);
        let points = uneven_points(&mut rng, n, false);
        let mut spec = CurveSpec::new(KindName::Cardinal, points.iter().copied());
        spec.alpha = Some(0.5);
        spec.tension = Some(0.3);
        spec.bias = Some(-0.2);
        let mut t = 0.0;
        spec.times = Some(
            (0..n)
                .map(|_| {
                    t += rng.range(0.2, 3.0);
                    t
                })
                .collect(),
        );
        let c = spec.validate(0).unwrap();
        let plan = Plan::new(&c);
        let e = Evaluator::new(&plan);
        for i in 1..plan.segments {
            let (d0, d1) = (plan.segment_time(i - 1)[1], plan.segment_time(i)[1]);
            let (a, b) = (e.eval(i - 1, 1.0).d1 / d0, e.eval(i, 0.0).d1 / d1);
            assert!((a - b).length() <= 1e-9 * a.length().max(1.0), "{a} {b}");
        }
    }
    let points = uneven_points(&mut rng, 6, true);
    let mut spec = CurveSpec::new(KindName::CatmullRom, points.iter().copied());
    spec.alpha = Some(0.5);
    spec.ends = Some(Ends::Extend);
    spec.samples_per_segment = Some(8);
    let mut t = 0.0;
    let mut times = vec![0.0];
    for w in points.windows(2) {
        t += (DVec3::from(w[1]) - DVec3::from(w[0])).length().sqrt();
        times.push(t);
    }
    spec.times = Some(times);
    let c = spec.validate(0).unwrap();
    let t = cpu::tessellate(std::slice::from_ref(&c));
    for (k, (p, _)) in pyramid_vertices(&c, 8).iter().enumerate() {
        assert!((t.position(0, k) - *p).length() < 1e-5, "{k}");
    }
}

/// Arc-length spacing, frame sampling and adaptive sampling take knot-spaced curves as any
/// other: GPU and CPU agree, vertices equally far apart, the polyline within the tolerance.
#[test]
fn spacing_frames_and_adaptive_sampling() {
    let mut rng = Rng::new(6);
    let kinds = [
        KindName::CatmullRom,
        KindName::Cardinal,
        KindName::KochanekBartels,
    ];
    let ends = [Ends::Open, Ends::Extend, Ends::Closed];
    let mut arc = Vec::new();
    let mut frames = Vec::new();
    let mut adaptive = Vec::new();
    for i in 0..60 {
        let n = rng.int(4, 9);
        let points = uneven_points(&mut rng, n, false);
        let mut spec = CurveSpec::new(kinds[i % 3], points.iter().copied());
        spec.ends = Some(ends[(i / 3) % 3]);
        spec.alpha = Some([0.5, 1.0, 0.3][i % 3]);
        if kinds[i % 3] != KindName::CatmullRom {
            spec.tension = Some(0.2);
        }
        if kinds[i % 3] == KindName::KochanekBartels {
            spec.continuity = Some(0.3);
        }
        let mut a = spec.clone();
        a.spacing = Some(splinetess::scene::SpacingName::ArcLength);
        a.samples_per_segment = Some(16);
        arc.push(a.validate(0).unwrap());
        let mut f = spec.clone();
        f.frame_step = Some(0.1);
        frames.push(f.validate(0).unwrap());
        let mut t = spec;
        t.tolerance = Some(0.01);
        adaptive.push(t.validate(0).unwrap());
    }
    // Arc-length spacing: consecutive `s` equal steps of the length (documented 1e-4).
    let options = Options { extras: true };
    let c = cpu::tessellate_with(&arc, options);
    for i in 0..arc.len() {
        let e = c.curve_extras(i);
        let length = e[e.len() - 1].s as f64;
        for (k, x) in e.iter().enumerate() {
            let want = length * k as f64 / (e.len() - 1) as f64;
            assert!((x.s as f64 - want).abs() <= 1e-4 * length, "{i} {k}");
        }
    }
    // Frames: one vertex per 0.1 of the parameter.
    let f = cpu::tessellate(&frames);
    for i in 0..frames.len() {
        for (k, v) in f.curve(i).iter().enumerate() {
            assert!((v.param as f64 - 0.1 * k as f64).abs() < 1e-5, "{i} {k}");
        }
    }
    // Adaptive: every polyline piece within the tolerance of the f64 curve.
    for c in &adaptive {
        let plan = Plan::new(c);
        let (Samples::Adaptive { tolerance, counts }, e) = (&plan.samples, Evaluator::new(&plan))
        else {
            panic!("not adaptive")
        };
        for (seg, n) in counts.iter().enumerate() {
            for k in 0..*n {
                let (u0, u1) = (k as f64 / *n as f64, (k + 1) as f64 / *n as f64);
                let (a, b) = (e.eval(seg, u0).p, e.eval(seg, u1).p);
                for q in 1..16 {
                    let p = e.eval(seg, u0 + (u1 - u0) * q as f64 / 16.0).p;
                    let x =
                        ((p - a).dot(b - a) / (b - a).length_squared().max(1e-300)).clamp(0.0, 1.0);
                    let d = (p - (a + x * (b - a))).length();
                    assert!(d <= tolerance * (1.0 + 1e-9), "{d} > {tolerance}");
                }
            }
        }
    }
    let Some(gpu) = common::gpu() else { return };
    for set in [&arc, &frames] {
        let g = gpu.tessellate_with(set, options).unwrap();
        let c = cpu::tessellate_with(set, options);
        assert_eq!(g.ranges, c.ranges);
        for i in 0..set.len() {
            let r: Vec<(DVec3, DVec3)> = (0..c.ranges[i].len())
                .map(|k| (c.position(i, k), DVec3::ZERO))
                .collect();
            let (extent, _) = extent_and_speed(&r);
            for (k, (p, _)) in r.iter().enumerate() {
                let d = (g.position(i, k) - *p).length();
                // Arc-length spacing: 1e-5 of the extent is the documented agreement (world.rs).
                assert!(d <= 1e-5 * extent, "{i} {k}: {d:e} of {extent}");
            }
        }
    }
    let g = gpu.tessellate(&adaptive).unwrap();
    let c = cpu::tessellate(&adaptive);
    for (i, curve) in adaptive.iter().enumerate() {
        let segments = Plan::new(curve).segments;
        let (a, b) = (g.ranges[i].len(), c.ranges[i].len());
        assert!(a.abs_diff(b) <= segments, "{i}: gpu {a}, cpu {b}");
    }
}

#[test]
fn movers_sit_on_the_knot_spaced_curve() {
    let mut rng = Rng::new(7);
    let points = uneven_points(&mut rng, 7, true);
    let c = knot_curve(KindName::CatmullRom, &points, Ends::Closed, 0.5, 16);
    let plan = Plan::new(&c);
    let e = Evaluator::new(&plan);
    for k in 0..70 {
        let t = k as f64 * 0.1;
        let seg = (t.floor() as usize).min(plan.segments - 1);
        let u = t - seg as f64;
        let s = splinetess::anim::at(&c, t);
        let q = e.eval(seg, u);
        assert!((s.position - (q.p + plan.origin)).length() < 1e-9, "{t}");
        assert!((s.velocity - q.d1).length() < 1e-9, "{t}");
    }
}

/// A scene of every cardinal-family kind with every `ends`, times, per-point tcb, arc length and
/// default sampling, each curve carrying `alpha_field` (or no alpha when empty).
fn cardinal_scene(alpha_field: &str) -> String {
    let p = "[[0, 0], [1, 3], [1.2, 3.1], [4, 0], [6, 2], [9, 1]]";
    let mut curves = Vec::new();
    for kind in ["catmull-rom", "cardinal", "kochanek-bartels"] {
        let params = match kind {
            "cardinal" => r#", "tension": 0.4, "bias": 0.1"#,
            "kochanek-bartels" => r#", "tension": 0.1, "continuity": 0.3"#,
            _ => "",
        };
        for ends in ["open", "extend", "closed"] {
            curves.push(format!(
                r#"{{"kind": "{kind}", "points": {p}, "ends": "{ends}"{params}{alpha_field}}}"#
            ));
            curves.push(format!(
                r#"{{"kind": "{kind}", "points": {p}, "ends": "{ends}", "spacing": "arc-length"{params}{alpha_field}}}"#
            ));
        }
        curves.push(format!(
            r#"{{"kind": "{kind}", "points": {p}, "times": [0, 1, 1.5, 4, 5, 7], "samples_per_segment": 9{params}{alpha_field}}}"#
        ));
    }
    curves.push(format!(
        r#"{{"kind": "kochanek-bartels", "points": {p}, "tcb": [[0,0,0],[0.5,0,0],[0,0.5,0],[0,0,0.5],[0,0,0],[0,0,0]]{alpha_field}}}"#
    ));
    format!(r#"{{"curves": [{}]}}"#, curves.join(",\n"))
}

#[test]
fn alpha_zero_gives_the_same_bytes() {
    let plain = tmp("plain.json");
    let zero = tmp("zero.json");
    std::fs::write(&plain, cardinal_scene("")).unwrap();
    std::fs::write(&zero, cardinal_scene(r#", "alpha": 0"#)).unwrap();
    for backend in common::backends() {
        let mut files = Vec::new();
        for (name, scene) in [("plain", &plain), ("zero", &zero)] {
            let out = tmp(&format!("{name}-{backend}.csv"));
            let o = run([
                "tessellate",
                scene.to_str().unwrap(),
                "-o",
                out.to_str().unwrap(),
                "--backend",
                backend,
            ]);
            assert!(o.status.success(), "{}", stderr(&o));
            files.push(std::fs::read(&out).unwrap());
        }
        assert!(
            files[0] == files[1],
            "{backend}: alpha 0 changed the output"
        );
    }
    // And the render.
    if common::gpu().is_some() {
        let mut images = Vec::new();
        for scene in [&plain, &zero] {
            let out = tmp("render.png");
            common::run_to("render", scene, &out);
            images.push(std::fs::read(&out).unwrap());
        }
        assert!(images[0] == images[1]);
    }
}

#[test]
fn check_names_alpha_mistakes() {
    let scene = tmp("bad-alpha.json");
    let p = "[[0, 0], [1, 3], [4, 0], [6, 2]]";
    std::fs::write(
        &scene,
        format!(
            r#"{{"curves": [
  {{"kind": "catmull-rom", "points": {p}, "alpha": 1.5}},
  {{"kind": "cardinal", "points": {p}, "alpha": -0.1}},
  {{"kind": "kochanek-bartels", "points": {p}, "alpha": "centripetal"}},
  {{"kind": "bspline", "points": {p}, "alpha": 0.5}},
  {{"kind": "hermite", "points": {p}, "tangents": {p}, "alpha": 0}},
  {{"kind": "catmull-rom", "points": {p}, "alpha": 0.5}}
]}}"#
        ),
    )
    .unwrap();
    let o = run(["check", scene.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let text = stdout(&o);
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 5, "{text}");
    let name = scene.display().to_string();
    // Parse errors come first (with their line and column), then the curves' own.
    let want = [
        "curves[2].alpha: invalid type: string \"centripetal\", expected a number (line 4",
        "curves[0].alpha: alpha must be a number in [0, 1] (0 uniform, 0.5 centripetal, 1 chordal), got 1.5",
        "curves[1].alpha: alpha must be a number in [0, 1] (0 uniform, 0.5 centripetal, 1 chordal), got -0.1",
        "curves[3].alpha: `alpha` does not apply to kind bspline, which has no knot spacing",
        "curves[4].alpha: `alpha` does not apply to kind hermite, which has no knot spacing",
    ];
    for (line, want) in lines.iter().zip(want) {
        assert!(
            line.starts_with(&format!("{name}: {want}")),
            "{line}\n  wanted {want}"
        );
    }
    // The library refuses NaN the same way, and render stops at the first problem.
    let points = [[0.0, 0.0], [1.0, 1.0], [2.0, 0.0], [3.0, 1.0]];
    let mut spec = CurveSpec::new(KindName::CatmullRom, points);
    spec.alpha = Some(f64::NAN);
    let e = spec.validate(0).unwrap_err().to_string();
    assert!(
        e.contains("alpha must be a number in [0, 1]") && e.contains("NaN"),
        "{e}"
    );
    let one = tmp("bad-alpha-one.json");
    std::fs::write(
        &one,
        format!(r#"{{"curves": [{{"kind": "cardinal", "points": {p}, "alpha": 2}}]}}"#),
    )
    .unwrap();
    let o = run(["render", one.to_str().unwrap(), "-o", "-"]);
    assert_error(&o, 2, "curve 0: alpha must be a number in [0, 1]");
}

/// A Bézier keyed at its joints: segment k runs from `t_k` to `t_{k+1}`, `u = (t − t_k)/Δ_k`,
/// position the Bernstein form `Σ B_i³(u)·P_{3k+i}`, velocity `dB/du / Δ_k`; the count of times
/// is the joints', and the GPU computes the same.
#[test]
fn bezier_times_key_the_joints() {
    let mut rng = Rng::new(77);
    let bern = |p: &[DVec3], u: f64| {
        let v = 1.0 - u;
        let pos =
            p[0] * v * v * v + p[1] * 3.0 * v * v * u + p[2] * 3.0 * v * u * u + p[3] * u * u * u;
        let d =
            (p[1] - p[0]) * 3.0 * v * v + (p[2] - p[1]) * 6.0 * v * u + (p[3] - p[2]) * 3.0 * u * u;
        (pos, d)
    };
    let mut curves = Vec::new();
    for closed in [false, true] {
        for _ in 0..20 {
            let segs = rng.int(1, 5);
            let n = if closed { 3 * segs } else { 3 * segs + 1 };
            let points = uneven_points(&mut rng, n, false);
            let mut spec = CurveSpec::new(KindName::Bezier, points.iter().copied());
            spec.ends = Some(if closed { Ends::Closed } else { Ends::Open });
            spec.samples_per_segment = Some(8);
            let mut t = rng.range(-2.0, 2.0);
            let times: Vec<f64> = (0..=segs)
                .map(|_| {
                    t += rng.range(0.1, 4.0);
                    t
                })
                .collect();
            // One time per point is refused with the joints' count.
            let mut wrong = spec.clone();
            wrong.times = Some((0..n).map(|i| i as f64).collect());
            let e = wrong.validate(0).unwrap_err().to_string();
            assert!(e.contains(&format!("needs {} entries", segs + 1)), "{e}");
            spec.times = Some(times.clone());
            let c = spec.validate(0).unwrap();
            let tess = cpu::tessellate_with(std::slice::from_ref(&c), Options { extras: true });
            let p: Vec<DVec3> = (0..=3 * segs).map(|i| DVec3::from(points[i % n])).collect();
            let size = p.iter().map(|q| q.length()).fold(1.0, f64::max);
            for k in 0..segs {
                let dt = times[k + 1] - times[k];
                // A joint's vertex starts the next segment (a Bézier's velocity may jump there).
                let last = if k + 1 == segs { 8 } else { 7 };
                for j in 0..=last {
                    let u = j as f64 / 8.0;
                    let (want, d) = bern(&p[3 * k..3 * k + 4], u);
                    let v = k * 8 + j;
                    assert!(
                        (tess.position(0, v) - want).length() < 1e-5 * size,
                        "{k} {j}"
                    );
                    let got = DVec3::from(tess.curve_extras(0)[v].velocity.map(f64::from));
                    let want_v = d / dt;
                    assert!(
                        (got - want_v).length() < 1e-4 * want_v.length().max(1.0),
                        "{got} vs {want_v}"
                    );
                    // The mover at the time of this vertex is there.
                    let m = splinetess::anim::at(&c, times[k] + u * dt);
                    assert!((m.position - want).length() < 1e-9 * size);
                }
            }
            curves.push(c);
        }
    }
    if let Some(gpu) = common::gpu() {
        let g = gpu
            .tessellate_with(&curves, Options { extras: true })
            .unwrap();
        let c = cpu::tessellate_with(&curves, Options { extras: true });
        assert_eq!(g.ranges, c.ranges);
        for i in 0..curves.len() {
            for k in 0..c.curve(i).len() {
                assert!((g.position(i, k) - c.position(i, k)).length() < 1e-5 * 30.0);
            }
            for (a, b) in g.curve_extras(i).iter().zip(c.curve_extras(i)) {
                let (a, b) = (
                    DVec3::from(a.velocity.map(f64::from)),
                    DVec3::from(b.velocity.map(f64::from)),
                );
                assert!((a - b).length() < 1e-4 * b.length().max(1.0), "{a} vs {b}");
            }
        }
    }
}
