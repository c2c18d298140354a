//! NURBS curves (issue 25 items 2–4): positions and derivatives against scipy's `BSpline`
//! (values committed in `tests/data/nurbs/`, with the script that wrote them) and against an
//! independent Cox–de Boor evaluation in f64, on the CPU reference and the GPU; the NURBS
//! circle; arc length, adaptive sampling, frames and movers; `check`'s messages.
//!
//! Degrees 1–3, clamped, unclamped, repeated interior knots and periodic, also on the CPU fast
//! path; the circle's radius and length; adaptive polylines within their tolerance (the rational
//! bound); movers at knot parameters; OpenNURBS knots and pre-weighted points.

use crate::common;

use common::{assert_error, run, stdout, tmp};
use glam::DVec3;
use splinetess::cpu::{self, Evaluator};
use splinetess::kind::Ends;
use splinetess::lower::Plan;
use splinetess::random::Rng;
use splinetess::scene::{Curve, CurveSpec, Sampling};
use splinetess::vertex::Options;
use splinetess::Tessellation;

/// Cox–de Boor's recursion, `N_{i,r}(x)` on knots `t`, half-open spans; at the domain's end
/// (the end of span `last`, the last non-empty one) the left limit: only span `last` is 1.
fn cox_de_boor(t: &[f64], i: usize, r: usize, x: f64, last: usize) -> f64 {
    if r == 0 {
        let inside = if x == t[last + 1] {
            i == last
        } else {
            t[i] <= x && x < t[i + 1]
        };
        return f64::from(u8::from(inside));
    }
    let a = if t[i + r] > t[i] {
        (x - t[i]) / (t[i + r] - t[i]) * cox_de_boor(t, i, r - 1, x, last)
    } else {
        0.0
    };
    let b = if t[i + r + 1] > t[i + 1] {
        (t[i + r + 1] - x) / (t[i + r + 1] - t[i + 1]) * cox_de_boor(t, i + 1, r - 1, x, last)
    } else {
        0.0
    };
    a + b
}

/// `d/dx N_{i,k}(x) = k·(N_{i,k−1}/(t_{i+k} − t_i) − N_{i+1,k−1}/(t_{i+k+1} − t_{i+1}))`.
fn cox_de_boor_d(t: &[f64], i: usize, k: usize, x: f64, last: usize) -> f64 {
    if k == 0 {
        return 0.0;
    }
    let kf = k as f64;
    let a = if t[i + k] > t[i] {
        cox_de_boor(t, i, k - 1, x, last) / (t[i + k] - t[i])
    } else {
        0.0
    };
    let b = if t[i + k + 1] > t[i + 1] {
        cox_de_boor(t, i + 1, k - 1, x, last) / (t[i + k + 1] - t[i + 1])
    } else {
        0.0
    };
    kf * (a - b)
}

/// A curve by the rational formula `f = Σ wᵢNᵢPᵢ / Σ wᵢNᵢ` with the knots `t` and control
/// points `p` (already wrapped for closed curves): position and `d/dt` (quotient rule).
fn rational(t: &[f64], k: usize, p: &[DVec3], w: &[f64], x: f64) -> (DVec3, DVec3) {
    let m = p.len();
    let last = (k..m).rev().find(|&j| t[j + 1] > t[j]).unwrap();
    let (mut num, mut dnum, mut den, mut dden) = (DVec3::ZERO, DVec3::ZERO, 0.0, 0.0);
    for i in 0..m {
        let n = cox_de_boor(t, i, k, x, last);
        let d = cox_de_boor_d(t, i, k, x, last);
        num += w[i] * n * p[i];
        dnum += w[i] * d * p[i];
        den += w[i] * n;
        dden += w[i] * d;
    }
    let f = num / den;
    (f, (dnum - dden * f) / den)
}

/// The knots, control points and weights the formula takes for curve `c`: open curves as
/// given; closed curves the periodic extension `τ_{k+i} = t_{i mod n} + P·⌊i/n⌋` over
/// `P_0 … P_{n−1}, P_0 … P_{k−1}` (written here again, from the README's rule).
fn formula_input(c: &Curve) -> (Vec<f64>, usize, Vec<DVec3>, Vec<f64>) {
    let nu = c.nurbs.as_ref().unwrap();
    let n = c.points.len();
    let k = nu.degree;
    let w = nu.weights.clone().unwrap_or(vec![1.0; n]);
    if c.ends != Ends::Closed {
        return (nu.knots.clone(), k, c.points.clone(), w);
    }
    let period = nu.knots[n] - nu.knots[0];
    let t = (0..n + 2 * k + 1)
        .map(|j| {
            let i = j as i64 - k as i64;
            nu.knots[i.rem_euclid(n as i64) as usize] + period * i.div_euclid(n as i64) as f64
        })
        .collect();
    let idx = (0..n + k).map(|i| i % n);
    (
        t,
        k,
        idx.clone().map(|i| c.points[i]).collect(),
        idx.map(|i| w[i]).collect(),
    )
}

/// The parameters of curve `c`'s vertices with `S` samples per span, in f64: per non-empty
/// span `[a, b]` of the domain, `a + (j/S)·(b − a)`, and the domain's end.
fn vertex_params(t: &[f64], k: usize, m: usize, s: usize) -> Vec<f64> {
    let mut out = Vec::new();
    for j in k..m {
        let (a, b) = (t[j], t[j + 1]);
        if b > a {
            out.extend((0..s).map(|q| a + (q as f64 / s as f64) * (b - a)));
        }
    }
    out.push(t[m]);
    out
}

/// Reference positions and velocities of curve `c` at its vertices, by the formula.
fn formula_vertices(c: &Curve) -> Vec<(DVec3, DVec3)> {
    let (t, k, p, w) = formula_input(c);
    let s = common::samples(c);
    vertex_params(&t, k, p.len(), s)
        .into_iter()
        .map(|x| rational(&t, k, &p, &w, x))
        .collect()
}

/// Worst position error over the extent and velocity error over the largest speed of curve
/// `i` of `t` against `r`.
fn worst(t: &Tessellation, c: &Curve, i: usize, r: &[(DVec3, DVec3)]) -> (f64, f64) {
    let lo = c.points.iter().fold(DVec3::MAX, |m, p| m.min(*p));
    let hi = c.points.iter().fold(DVec3::MIN, |m, p| m.max(*p));
    let extent = (hi - lo).length().max(1e-12);
    let vmax = r.iter().map(|(_, d)| d.length()).fold(extent, f64::max);
    assert_eq!(t.ranges[i].len(), r.len(), "vertex count of curve {i}");
    let (mut wp, mut wv) = (0.0f64, 0.0f64);
    for (k, (p, d)) in r.iter().enumerate() {
        wp = wp.max((t.position(i, k) - *p).length() / extent);
        if !t.extras.is_empty() {
            let e = t.curve_extras(i)[k].velocity.map(f64::from);
            wv = wv.max((DVec3::from(e) - *d).length() / vmax);
        }
    }
    (wp, wv)
}

/// Random NURBS curves of every degree, open (clamped and unclamped, repeated interior knots)
/// and closed, with and without weights.
fn random_curves(seed: u64, count: usize) -> Vec<Curve> {
    let mut rng = Rng::new(seed);
    let mut out = Vec::with_capacity(count);
    while out.len() < count {
        let mut spec = splinetess::random::random_nurbs(&mut rng, [0.0, 0.0], 20.0);
        spec.samples_per_segment = Some(8);
        if let Ok(c) = spec.validate(0) {
            out.push(c);
        }
    }
    out
}

/// The knot-vector shapes the random curves cover (so that a test cannot pass on one shape).
fn shapes(curves: &[Curve]) -> [usize; 6] {
    let mut seen = [0; 6];
    for c in curves {
        let nu = c.nurbs.as_ref().unwrap();
        let t = &nu.knots;
        seen[nu.degree - 1] += 1;
        if c.ends == Ends::Closed {
            seen[3] += 1;
        } else if t[0] != t[nu.degree] {
            seen[4] += 1;
        }
        let interior = &t[1..t.len() - 1];
        if interior
            .windows(2)
            .any(|w| w[0] == w[1] && w[0] != t[0] && w[0] != t[t.len() - 1])
        {
            seen[5] += 1;
        }
    }
    seen
}

#[test]
fn plans_equal_the_rational_formula_in_f64() {
    let curves = random_curves(1, 400);
    let seen = shapes(&curves);
    assert!(seen.iter().all(|n| *n >= 20), "shapes {seen:?}");
    for (i, c) in curves.iter().enumerate() {
        let plan = Plan::new(c);
        let e = Evaluator::new(&plan);
        let r = formula_vertices(c);
        let scale = r
            .iter()
            .map(|(p, d)| p.length().max(d.length()))
            .fold(1.0, f64::max);
        for (v, (p, d)) in r.iter().enumerate() {
            let seg = (v / 8).min(plan.segments - 1);
            let u = (v - seg * 8) as f64 / 8.0;
            let q = e.eval(seg, u);
            let [_, duration] = plan.segment_time(seg);
            let dp = (q.p + plan.origin - *p).length() / scale;
            let dv = (q.d1 / duration - *d).length() / scale;
            assert!(
                dp < 1e-10 && dv < 1e-9,
                "curve {i} vertex {v}: {dp:e} {dv:e}"
            );
        }
    }
}

#[test]
fn cpu_reference_and_fast_path_equal_the_formula() {
    let curves = random_curves(2, 300);
    let reference = cpu::tessellate_with(&curves, Options { extras: true });
    let fast = cpu::tessellate_fast(&curves, 2);
    let (mut r, mut f) = ((0.0f64, 0.0f64), 0.0f64);
    for (i, c) in curves.iter().enumerate() {
        let want = formula_vertices(c);
        let (p, d) = worst(&reference, c, i, &want);
        r = (r.0.max(p), r.1.max(d));
        f = f.max(worst(&fast, c, i, &want).0);
        // The `t` column is the knot parameter.
        let (t, k, pts, _) = formula_input(c);
        for (v, x) in vertex_params(&t, k, pts.len(), 8).iter().enumerate() {
            let got = reference.curve(i)[v].param as f64;
            assert!((got - x).abs() <= 1e-6 * x.abs().max(1.0), "{got} vs {x}");
        }
    }
    eprintln!(
        "reference: position {:e}, velocity {:e}; fast {f:e}",
        r.0, r.1
    );
    // The agreement tests' tolerances: 1e-5 of the extent, 1e-4 of the largest speed.
    assert!(r.0 <= 1e-5 && r.1 <= 1e-4, "reference {r:?}");
    assert!(f <= 1e-5, "fast {f:e}");
}

#[test]
fn gpu_equals_the_formula() {
    let Some(gpu) = common::gpu() else { return };
    let curves = random_curves(3, 600);
    let t = gpu
        .tessellate_with(&curves, Options { extras: true })
        .unwrap();
    let positions = gpu.tessellate(&curves).unwrap();
    let mut w = (0.0f64, 0.0f64);
    for (i, c) in curves.iter().enumerate() {
        let want = formula_vertices(c);
        let (p, d) = worst(&t, c, i, &want);
        w = (w.0.max(p), w.1.max(d));
        w.0 = w.0.max(worst(&positions, c, i, &want).0);
    }
    eprintln!("gpu: position {:e}, velocity {:e}", w.0, w.1);
    assert!(w.0 <= 1e-5 && w.1 <= 1e-4, "{w:?}");
}

/// One case of `tests/data/nurbs/scipy_bspline.json`.
#[derive(serde::Deserialize)]
struct Case {
    name: String,
    degree: u32,
    points: Vec<Vec<f64>>,
    knots: Vec<f64>,
    weights: Option<Vec<f64>>,
    closed: bool,
    samples: u32,
    t: Vec<f64>,
    position: Vec<[f64; 3]>,
    velocity: Vec<[f64; 3]>,
}

fn scipy_cases() -> Vec<(Case, Curve)> {
    #[derive(serde::Deserialize)]
    struct File {
        cases: Vec<Case>,
    }
    let path = common::repo_file("tests/data/nurbs/scipy_bspline.json");
    let file: File = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    assert!(file.cases.len() >= 12);
    file.cases
        .into_iter()
        .map(|case| {
            let json = serde_json::json!({
                "kind": "nurbs",
                "points": case.points,
                "degree": case.degree,
                "knots": case.knots,
                "weights": case.weights,
                "ends": if case.closed { "closed" } else { "open" },
                "samples_per_segment": case.samples,
            });
            let spec: CurveSpec = serde_json::from_value(json).unwrap();
            let curve = spec.validate(0).unwrap();
            (case, curve)
        })
        .collect()
}

/// The committed scipy values, against the CPU reference (f64 evaluator) within 1e-12 and the
/// CPU and GPU tessellations within the f32 rules.
#[test]
fn scipy_bspline_values_match() {
    let cases = scipy_cases();
    let curves: Vec<Curve> = cases.iter().map(|(_, c)| c.clone()).collect();
    let cpu = cpu::tessellate_with(&curves, Options { extras: true });
    let gpu = common::gpu().map(|g| {
        g.tessellate_with(&curves, Options { extras: true })
            .unwrap()
    });
    for (i, (case, c)) in cases.iter().enumerate() {
        let plan = Plan::new(c);
        let e = Evaluator::new(&plan);
        let s = case.samples as usize;
        let want: Vec<(DVec3, DVec3)> = (case.position.iter().zip(&case.velocity))
            .map(|(p, v)| (DVec3::from(*p), DVec3::from(*v)))
            .collect();
        assert_eq!(want.len(), plan.segments * s + 1, "{}", case.name);
        for (v, ((p, d), t)) in want.iter().zip(&case.t).enumerate() {
            let seg = (v / s).min(plan.segments - 1);
            let u = (v - seg * s) as f64 / s as f64;
            let [start, duration] = plan.segment_time(seg);
            assert!(
                (start + u * duration - t).abs() < 1e-12,
                "{}: t {t}",
                case.name
            );
            let q = e.eval(seg, u);
            let dp = (q.p + plan.origin - *p).length();
            let dv = (q.d1 / duration - *d).length();
            assert!(
                dp < 1e-12 && dv < 1e-10,
                "{} vertex {v}: {dp:e} {dv:e}",
                case.name
            );
        }
        let (p, d) = worst(&cpu, c, i, &want);
        assert!(p <= 1e-6 && d <= 1e-6, "{} cpu: {p:e} {d:e}", case.name);
        if let Some(g) = &gpu {
            let (p, d) = worst(g, c, i, &want);
            assert!(p <= 1e-5 && d <= 1e-4, "{} gpu: {p:e} {d:e}", case.name);
        }
    }
}

/// The rational quadratic circle: 9 points on the unit square, weights 1 and √2/2, knots at
/// quarters (each doubled).
fn circle(samples: u32) -> Curve {
    let h = std::f64::consts::FRAC_1_SQRT_2;
    let json = serde_json::json!({
        "kind": "nurbs",
        "degree": 2,
        "points": [[1, 0], [1, 1], [0, 1], [-1, 1], [-1, 0], [-1, -1], [0, -1], [1, -1], [1, 0]],
        "knots": [0, 0, 0, 0.25, 0.25, 0.5, 0.5, 0.75, 0.75, 1, 1, 1],
        "weights": [1, h, 1, h, 1, h, 1, h, 1],
        "samples_per_segment": samples,
    });
    serde_json::from_value::<CurveSpec>(json)
        .unwrap()
        .validate(0)
        .unwrap()
}

#[test]
fn the_nurbs_circle_is_round() {
    let c = circle(64);
    let plan = Plan::new(&c);
    assert_eq!(plan.segments, 4);
    let e = Evaluator::new(&plan);
    let mut worst = 0.0f64;
    for seg in 0..4 {
        for k in 0..=1000 {
            let q = e.eval(seg, k as f64 / 1000.0);
            worst = worst.max(((q.p + plan.origin).length() - 1.0).abs());
            // The velocity is tangent: perpendicular to the radius.
            let radial = (q.p + plan.origin).normalize().dot(q.d1) / q.d1.length();
            assert!(radial.abs() < 1e-9, "radial velocity {radial:e}");
        }
    }
    eprintln!("f64 circle: |r − 1| ≤ {worst:e}");
    assert!(worst <= 1e-6, "{worst:e}");
    // Its length is 2π (the `s` column at the end).
    let t = cpu::tessellate_with(std::slice::from_ref(&c), Options { extras: true });
    let s = t.extras.last().unwrap().s as f64;
    assert!((s - std::f64::consts::TAU).abs() < 1e-5, "length {s}");
    let Some(gpu) = common::gpu() else { return };
    let g = gpu
        .tessellate_with(std::slice::from_ref(&c), Options { extras: true })
        .unwrap();
    let mut worst = 0.0f64;
    for v in &g.vertices {
        let p = DVec3::from(v.position.map(f64::from));
        worst = worst.max((p.length() - 1.0).abs());
    }
    eprintln!("gpu circle: |r − 1| ≤ {worst:e}");
    // The f32 rule of the agreement tests: 1e-5 of the extent (2).
    assert!(worst <= 2e-5, "{worst:e}");
    let s = g.extras.last().unwrap().s as f64;
    assert!((s - std::f64::consts::TAU).abs() < 1e-4, "gpu length {s}");
}

/// Adaptive sampling keeps every polyline within its tolerance of the rational curve (the
/// stated bound), on the CPU; the GPU's counts are within one of the CPU's.
#[test]
fn adaptive_polylines_stay_within_the_tolerance() {
    let mut curves = random_curves(4, 200);
    curves.push(circle(8));
    let tol = 0.01;
    for c in curves.iter_mut() {
        c.sampling = Sampling::Tolerance(tol);
    }
    let t = cpu::tessellate(&curves);
    for (i, c) in curves.iter().enumerate() {
        let plan = Plan::new(c);
        let e = Evaluator::new(&plan);
        let v: Vec<DVec3> = (0..t.ranges[i].len()).map(|k| t.position(i, k)).collect();
        // Each vertex lies on the curve; between two, dense points lie near the chord.
        let mut at = 0;
        let splinetess::lower::Samples::Adaptive { counts, .. } = &plan.samples else {
            panic!("not adaptive")
        };
        for (seg, n) in counts.iter().enumerate() {
            for j in 0..*n as usize {
                let (a, b) = (v[at + j], v[at + j + 1]);
                for q in 1..16 {
                    let u = (j as f64 + q as f64 / 16.0) / *n as f64;
                    let p = e.eval(seg, u).p + plan.origin;
                    let ab = b - a;
                    let x = ((p - a).dot(ab) / ab.length_squared().max(1e-300)).clamp(0.0, 1.0);
                    let d = (p - (a + x * ab)).length();
                    assert!(d <= tol * 1.0001, "curve {i} seg {seg}: {d} > {tol}");
                }
            }
            at += *n as usize;
        }
    }
    let Some(gpu) = common::gpu() else { return };
    let g = gpu.tessellate(&curves).unwrap();
    for (i, c) in curves.iter().enumerate() {
        let (a, b) = (g.ranges[i].len() as i64, t.ranges[i].len() as i64);
        let segments = Plan::new(c).segments as i64;
        assert!((a - b).abs() <= segments, "curve {i}: gpu {a} cpu {b}");
    }
}

/// Arc-length spacing and frame sampling: vertices at equal steps of length on the circle, and
/// frames at multiples of `frame_step` of the knot parameter.
#[test]
fn spacing_and_frames_follow_the_knots() {
    let mut c = circle(16);
    c.spacing = splinetess::scene::Spacing::ArcLength(Default::default());
    let t = cpu::tessellate_with(std::slice::from_ref(&c), Options { extras: true });
    let step = std::f64::consts::TAU / (t.vertices.len() - 1) as f64;
    for (k, x) in t.extras.iter().enumerate() {
        assert!(
            (x.s as f64 - k as f64 * step).abs() < 1e-4,
            "vertex {k}: s {}",
            x.s
        );
    }
    let mut f = circle(16);
    f.sampling = Sampling::FrameStep(0.1);
    let t = cpu::tessellate(std::slice::from_ref(&f));
    assert_eq!(t.vertices.len(), 11);
    for (k, v) in t.vertices.iter().enumerate() {
        assert!((v.param as f64 - 0.1 * k as f64).abs() < 1e-6, "{v:?}");
        let p = DVec3::from(v.position.map(f64::from));
        let a = std::f64::consts::TAU * 0.1 * k as f64;
        // The circle's parameter is not its angle, but each quarter starts on an axis.
        if k % 5 == 0 && k < 10 {
            assert!(
                (p - DVec3::new(a.cos(), a.sin(), 0.0)).length() < 1e-6,
                "{p}"
            );
        }
        assert!((p.length() - 1.0).abs() < 1e-6);
    }
    if let Some(gpu) = common::gpu() {
        let g = gpu.tessellate(std::slice::from_ref(&f)).unwrap();
        for (a, b) in g.vertices.iter().zip(&t.vertices) {
            assert!(
                (a.param - b.param).abs() < 1e-5 && (a.position[0] - b.position[0]).abs() < 1e-5
            );
        }
    }
}

/// A mover on a NURBS curve is where the formula puts the knot parameter.
#[test]
fn movers_follow_the_knot_parameter() {
    let c = random_curves(5, 40);
    for c in &c {
        let m = splinetess::anim::Motion::new(c);
        let (t, k, p, w) = formula_input(c);
        let (a, b) = (t[k], t[p.len()]);
        for q in 0..=10 {
            let x = if q == 10 {
                b
            } else {
                a + (b - a) * q as f64 / 10.0
            };
            let got = m.at(x);
            let (want, v) = rational(&t, k, &p, &w, x);
            let scale = 1.0 + want.length() + v.length();
            assert!(
                (got.position - want).length() < 1e-9 * scale,
                "t {x}: {} vs {want}, {c:?}",
                got.position
            );
        }
    }
}

#[test]
fn check_names_the_mistake() {
    let cases = [
        (
            r#"{"kind": "nurbs", "degree": 2, "points": [[0,0],[1,1],[2,0],[3,1]], "knots": [0,0,0,2,1,3,3]}"#,
            "knots must not decrease, but knots[4] = 1 is below knots[3] = 2",
            "curves[0].knots[4]",
        ),
        (
            r#"{"kind": "nurbs", "degree": 3, "points": [[0,0],[1,1],[2,0],[3,1],[4,0]], "knots": [0,0,0,0,1,1,1,1]}"#,
            "a degree-3 nurbs curve of 5 points takes 9 knots (n + degree + 1, scipy's convention) or 7 (n + degree − 1, OpenNURBS's, without the end knots), got 8 knots",
            "curves[0].knots",
        ),
        (
            r#"{"kind": "nurbs", "points": [[0,0],[1,1],[2,0],[3,1]], "weights": [1, 0, 1, 1]}"#,
            "weights must be finite and > 0, but weights[1] = 0",
            "curves[0].weights[1]",
        ),
        (
            r#"{"kind": "nurbs", "points": [[0,0],[1,1],[2,0],[3,1]], "weights": [1, -2, 1, 1]}"#,
            "weights[1] = -2",
            "curves[0].weights[1]",
        ),
        (
            r#"{"kind": "nurbs", "degree": 4, "points": [[0,0],[1,1],[2,0],[3,1],[4,4]]}"#,
            "degree must be 1, 2 or 3",
            "curves[0].degree",
        ),
        (
            r#"{"kind": "nurbs", "degree": 3, "points": [[0,0],[1,1],[2,0]]}"#,
            "a degree-3 nurbs curve needs at least 4 points",
            "curves[0].points",
        ),
        (
            r#"{"kind": "nurbs", "degree": 1, "points": [[0,0],[1,1],[2,0],[3,3]], "knots": [0,0,1,1,2,2]}"#,
            "knot 1 appears 2 times from knots[2]; a degree-1 curve allows a multiplicity of at most 1",
            "curves[0].knots[2]",
        ),
        (
            r#"{"kind": "nurbs", "ends": "closed", "points": [[0,0],[1,1],[2,0],[3,1]], "knots": [0,1,2,3]}"#,
            "takes 5 knots (n + 1: one period), got 4 knots",
            "curves[0].knots",
        ),
        (
            r#"{"kind": "bspline", "points": [[0,0],[1,1],[2,0],[3,1]], "knots": [0,1,2,3]}"#,
            "knots",
            "curves[0].knots",
        ),
    ];
    for (i, (curve, message, path)) in cases.iter().enumerate() {
        let file = tmp(&format!("nurbs_check_{i}.json"));
        std::fs::write(&file, format!(r#"{{"curves": [{curve}]}}"#)).unwrap();
        let o = run(["check".as_ref(), file.as_os_str()]);
        assert_error(&o, 2, "1 problem in 1 of 1 file");
        let text = stdout(&o);
        let want = format!("{}: {path}: ", file.display());
        assert!(
            text.starts_with(&want) && text.contains(message) && text.lines().count() == 1,
            "{text}"
        );
    }
}

/// OpenNURBS-style knots (no end knots) mean the same curve as scipy's with the first and last
/// knot repeated; pre-weighted points divided by their weights mean the unweighted curve.
#[test]
fn knot_and_point_conventions() {
    let base = r#""kind": "nurbs", "degree": 3, "points": [[0,0],[1,2],[3,3],[4,0],[6,1]]"#;
    let parse = |extra: &str| {
        serde_json::from_str::<CurveSpec>(&format!("{{{base}, {extra}}}"))
            .unwrap()
            .validate(0)
            .unwrap()
    };
    let scipy = parse(r#""knots": [0, 0, 0, 0, 1.5, 3, 3, 3, 3]"#);
    let open_nurbs = parse(r#""knots": [0, 0, 0, 1.5, 3, 3, 3]"#);
    assert_eq!(scipy.nurbs, open_nurbs.nurbs);
    // Clamped ends on a domain whose start + length rounds past its end (2.57 + 4.79 >
    // 7.36 in f64): the end knot may still repeat degree + 1 times.
    let shifted = parse(r#""knots": [2.57, 2.57, 2.57, 2.57, 5, 7.36, 7.36, 7.36, 7.36]"#);
    assert_eq!(shifted.nurbs.unwrap().knots[8], 7.36);
    let w = [1.0, 2.0, 0.5, 1.0, 3.0];
    let plain = parse(r#""weights": [1, 2, 0.5, 1, 3]"#);
    let mut spec: CurveSpec = serde_json::from_str(&format!("{{{base}}}")).unwrap();
    for (p, w) in spec.points.iter_mut().zip(w) {
        p.iter_mut().for_each(|x| *x *= w);
    }
    spec.weights = Some(w.to_vec());
    spec.weighted_points = Some(true);
    let pre = spec.validate(0).unwrap();
    for (a, b) in pre.points.iter().zip(&plain.points) {
        assert!((*a - *b).length() < 1e-12);
    }
    // Equal weights are the non-rational curve.
    let equal = parse(r#""weights": [2, 2, 2, 2, 2]"#);
    let none = parse(r#""knots": [0, 0, 0, 0, 1, 2, 2, 2, 2]"#);
    let a = cpu::tessellate(&[equal, none]);
    assert_eq!(a.curve(0).len(), a.curve(1).len());
    for (x, y) in a.curve(0).iter().zip(a.curve(1)) {
        assert!((x.position[0] - y.position[0]).abs() < 1e-6);
    }
}
