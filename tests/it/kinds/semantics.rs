//! The semantics of the spine issue, checked on the CPU reference path with expectations written
//! independently of the code (formulas from the lecture, not values printed by the library).
//!
//! Vertex counts per kind and `ends`, closed-form checks of the basis matrices and the cardinal
//! tangents, and the quadratic forms' constraints.

use crate::common;

use glam::DVec3;
use splinetess::cpu;
use splinetess::kind::{self, Ends, Kind, KindName, Tcb};
use splinetess::random::Rng;
use splinetess::scene::Curve;
use splinetess::Tessellation;

fn v(p: [f32; 3]) -> DVec3 {
    DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64)
}

fn close(a: DVec3, b: DVec3, tol: f64) -> bool {
    (a - b).length() <= tol
}

/// Segment count of `kind` with `ends` and `n` points, from the issues' tables.
fn expected_segments(kind: KindName, ends: Ends, n: usize, degree: usize) -> usize {
    use KindName::*;
    match (kind, ends) {
        // Default knots: clamped uniform (n − degree spans) or periodic uniform (n).
        (Nurbs, Ends::Open) => n - degree,
        (Nurbs, Ends::Closed) => n,
        (Linear | Hermite | Natural | Lagrange, Ends::Open | Ends::Natural | Ends::Clamped) => {
            n - 1
        }
        (Linear | Hermite | Natural, Ends::Closed) => n,
        (Cardinal | CatmullRom | KochanekBartels | Bspline, Ends::Open) => n - 3,
        (Cardinal | CatmullRom | KochanekBartels | Bspline, Ends::Extend) => n - 1,
        (Cardinal | CatmullRom | KochanekBartels | Bspline, Ends::Closed) => n,
        (Bezier, Ends::Open) => (n - 1) / 3,
        (Bezier, Ends::Closed) => n / 3,
        (Quadratic, Ends::Open) => (n - 1) / 2,
        (Quadratic, Ends::Closed) => n / 2,
        (QuadraticDerivatives, Ends::Open) => n / 3,
        _ => unreachable!("{kind} {ends:?}"),
    }
}

#[test]
fn vertex_counts_per_kind_and_ends() {
    let mut rng = Rng::new(11);
    for (kind, ends) in common::kind_ends() {
        for _ in 0..20 {
            let c = common::curve_with(&mut rng, kind, ends);
            let t = cpu::tessellate(std::slice::from_ref(&c));
            let degree = c.nurbs.as_ref().map_or(0, |nu| nu.degree);
            let nseg = expected_segments(kind, ends, c.points.len(), degree);
            assert_eq!(
                t.vertices.len(),
                nseg * common::samples(&c) + 1,
                "{kind} {ends:?} n={} S={}",
                c.points.len(),
                common::samples(&c)
            );
            // The curve parameter runs 0 ..= nseg in steps of 1/S.
            let last = t.vertices.last().unwrap();
            assert_eq!(last.param, nseg as f32);
        }
    }
}

/// Vertex at the joint that starts segment `i` (u = 0), or the final vertex for `i = nseg`.
fn joint(t: &Tessellation, c: &Curve, i: usize) -> DVec3 {
    v(t.vertices[i * common::samples(c)].position)
}

#[test]
fn interpolating_kinds_pass_through_their_points() {
    let mut rng = Rng::new(12);
    for (kind, ends) in common::kind_ends() {
        for _ in 0..10 {
            let c = common::curve_with(&mut rng, kind, ends);
            let t = cpu::tessellate(std::slice::from_ref(&c));
            let n = c.points.len();
            let nseg = expected_segments(kind, ends, n, c.nurbs.as_ref().map_or(0, |nu| nu.degree));
            let p = &c.points;
            // (joint index, point it must equal)
            let expect: Vec<(usize, DVec3)> = match (kind, ends) {
                (KindName::Linear | KindName::Hermite, Ends::Open) => {
                    (0..n).map(|i| (i, p[i])).collect()
                }
                (KindName::Linear | KindName::Hermite, _) => {
                    (0..=n).map(|i| (i, p[i % n])).collect()
                }
                (
                    KindName::Cardinal | KindName::CatmullRom | KindName::KochanekBartels,
                    Ends::Open,
                ) => (1..n - 1).map(|i| (i - 1, p[i])).collect(),
                (
                    KindName::Cardinal | KindName::CatmullRom | KindName::KochanekBartels,
                    Ends::Extend,
                )
                | (KindName::Lagrange, _)
                | (KindName::Natural, Ends::Natural | Ends::Clamped) => {
                    (0..n).map(|i| (i, p[i])).collect()
                }
                (
                    KindName::Cardinal
                    | KindName::CatmullRom
                    | KindName::KochanekBartels
                    | KindName::Natural,
                    _,
                ) => (0..=n).map(|i| (i, p[i % n])).collect(),
                (KindName::Quadratic, _) => (0..=nseg).map(|j| (j, p[(2 * j) % n])).collect(),
                // Its points are (position, derivative, derivative) triples: the position is
                // met at u = ½, checked in `quadratic_forms_meet_their_constraints`.
                (KindName::QuadraticDerivatives, _) => vec![],
                (KindName::Bezier, _) => (0..=nseg).map(|j| (j, p[(3 * j) % n])).collect(),
                // Only the end points, and only with phantom points.
                (KindName::Bspline, Ends::Extend) => vec![(0, p[0]), (nseg, p[n - 1])],
                (KindName::Bspline, _) => vec![],
                // Clamped knots: the end points.
                (KindName::Nurbs, Ends::Open) => vec![(0, p[0]), (nseg, p[n - 1])],
                (KindName::Nurbs, _) => vec![],
            };
            for (j, q) in expect {
                assert!(
                    close(joint(&t, &c, j), q, 1e-4),
                    "{kind} {ends:?}: joint {j} is {:?}, expected {q:?}",
                    joint(&t, &c, j)
                );
            }
        }
    }
}

#[test]
fn bspline_open_approximates() {
    // The uniform B-spline does not pass through its control points: joint i is
    // (p_i + 4 p_{i+1} + p_{i+2}) / 6.
    let p: Vec<DVec3> = [[0.0, 0.0], [1.0, 3.0], [2.0, -1.0], [4.0, 2.0], [5.0, 0.0]]
        .iter()
        .map(|q| DVec3::new(q[0], q[1], 0.0))
        .collect();
    let mut c = Curve::new(KindName::Bspline, Ends::Open, p.clone(), vec![]);
    c.sampling = splinetess::scene::Sampling::PerSegment(4);
    let t = cpu::tessellate(std::slice::from_ref(&c));
    for i in 0..=2 {
        let expect = (p[i] + 4.0 * p[i + 1] + p[i + 2]) / 6.0;
        assert!(close(joint(&t, &c, i), expect, 1e-6));
        assert!(!close(joint(&t, &c, i), p[i + 1], 0.1));
    }
    // Mid-segment: (p0 + 23 p1 + 23 p2 + p3) / 48 at u = 1/2.
    let mid = v(t.vertices[2].position);
    assert!(close(
        mid,
        (p[0] + 23.0 * p[1] + 23.0 * p[2] + p[3]) / 48.0,
        1e-6
    ));
}

fn random_points(rng: &mut Rng, n: usize) -> Vec<DVec3> {
    (0..n)
        .map(|_| {
            DVec3::new(
                rng.range(-5.0, 5.0),
                rng.range(-5.0, 5.0),
                rng.range(-5.0, 5.0),
            )
        })
        .collect()
}

fn eval(kind: Kind, g: &[DVec3], u: f64) -> DVec3 {
    let b = kind::blend(&kind.basis(), u);
    (0..4)
        .map(|j| b[j] * g.get(j).copied().unwrap_or(DVec3::ZERO))
        .sum()
}

#[test]
fn basis_matrices_match_closed_forms() {
    let mut rng = Rng::new(13);
    for _ in 0..100 {
        let g = random_points(&mut rng, 4);
        let u = rng.range(0.0, 1.0);
        let s = 1.0 - u;
        // Bézier: Bernstein polynomials; midpoint (p0 + 3p1 + 3p2 + p3) / 8.
        let bern =
            s * s * s * g[0] + 3.0 * s * s * u * g[1] + 3.0 * s * u * u * g[2] + u * u * u * g[3];
        assert!(close(eval(Kind::Bezier, &g, u), bern, 1e-9));
        assert!(close(
            eval(Kind::Bezier, &g, 0.5),
            (g[0] + 3.0 * g[1] + 3.0 * g[2] + g[3]) / 8.0,
            1e-9
        ));
        // Hermite on (p0, m0, p1, m1).
        let h = (2.0 * u * u * u - 3.0 * u * u + 1.0) * g[0]
            + (u * u * u - 2.0 * u * u + u) * g[1]
            + (-2.0 * u * u * u + 3.0 * u * u) * g[2]
            + (u * u * u - u * u) * g[3];
        assert!(close(eval(Kind::Hermite, &g, u), h, 1e-9));
        // Catmull-Rom midpoint: (−p0 + 9p1 + 9p2 − p3) / 16.
        let cr = Kind::Cardinal(Tcb {
            tension: 0.0,
            bias: 0.0,
            continuity: 0.0,
        });
        assert!(close(
            eval(cr, &g, 0.5),
            (9.0 * (g[1] + g[2]) - g[0] - g[3]) / 16.0,
            1e-9
        ));
        // Linear.
        assert!(close(
            eval(Kind::Linear, &g[..2], u),
            s * g[0] + u * g[1],
            1e-9
        ));
        // B-spline at u = 0 and u = 1.
        assert!(close(
            eval(Kind::Bspline, &g, 0.0),
            (g[0] + 4.0 * g[1] + g[2]) / 6.0,
            1e-9
        ));
        assert!(close(
            eval(Kind::Bspline, &g, 1.0),
            (g[1] + 4.0 * g[2] + g[3]) / 6.0,
            1e-9
        ));
    }
}

#[test]
fn cardinal_tangents_follow_tension_and_bias() {
    let mut rng = Rng::new(14);
    for _ in 0..200 {
        let g = random_points(&mut rng, 4);
        let (t, b) = (rng.range(-1.0, 1.0), rng.range(-1.0, 1.0));
        let kind = Kind::Cardinal(Tcb {
            tension: t,
            bias: b,
            continuity: 0.0,
        });
        let m = |prev: DVec3, at: DVec3, next: DVec3| {
            (1.0 - t) * (1.0 - b) / 2.0 * (next - at) + (1.0 - t) * (1.0 + b) / 2.0 * (at - prev)
        };
        let (m1, m2) = (m(g[0], g[1], g[2]), m(g[1], g[2], g[3]));
        // Central differences of f at the segment ends.
        let h = 1e-5;
        let d0 = (eval(kind, &g, h) - eval(kind, &g, -h)) / (2.0 * h);
        let d1 = (eval(kind, &g, 1.0 + h) - eval(kind, &g, 1.0 - h)) / (2.0 * h);
        assert!(close(eval(kind, &g, 0.0), g[1], 1e-9));
        assert!(close(eval(kind, &g, 1.0), g[2], 1e-9));
        assert!(close(d0, m1, 1e-5), "{d0:?} vs {m1:?}");
        assert!(close(d1, m2, 1e-5), "{d1:?} vs {m2:?}");
    }
    // Tension 1: zero tangents, so the midpoint is the chord's midpoint.
    let g = random_points(&mut rng, 4);
    let taut = Kind::Cardinal(Tcb {
        tension: 1.0,
        bias: 0.3,
        continuity: 0.0,
    });
    assert!(close(eval(taut, &g, 0.5), (g[1] + g[2]) / 2.0, 1e-9));
}

#[test]
fn blending_functions_sum_to_one_for_point_kinds() {
    for kind in [
        Kind::Linear,
        Kind::Bezier,
        Kind::Bspline,
        Kind::Cardinal(Tcb {
            tension: 0.3,
            bias: -0.4,
            continuity: 0.0,
        }),
    ] {
        for i in 0..=20 {
            let b = kind::blend(&kind.basis(), i as f64 / 20.0);
            assert!((b.iter().sum::<f64>() - 1.0).abs() < 1e-12, "{kind:?}");
        }
    }
}

#[test]
fn closed_curves_repeat_their_first_vertex() {
    let mut rng = Rng::new(15);
    for (kind, ends) in common::kind_ends() {
        if ends != Ends::Closed {
            continue;
        }
        let c = common::curve_with(&mut rng, kind, ends);
        let t = cpu::tessellate(std::slice::from_ref(&c));
        let (a, b) = (t.vertices[0].position, t.vertices.last().unwrap().position);
        assert!(close(v(a), v(b), 1e-4), "{kind}: {a:?} vs {b:?}");
    }
}

#[test]
fn two_dimensional_points_get_z_zero() {
    let scene = splinetess::Scene::from_json(
        r#"{"curves":[{"kind":"catmull-rom","points":[[0,0],[1,1],[2,0,3],[3,1]]}]}"#,
    )
    .unwrap()
    .validate()
    .unwrap();
    assert_eq!(scene.curves[0].points[0].z, 0.0);
    assert_eq!(scene.curves[0].points[2].z, 3.0);
}

#[test]
fn quadratic_forms_meet_their_constraints() {
    let mut rng = Rng::new(16);
    for _ in 0..50 {
        // Quadratic chain: the middle point at u = ½.
        let mut c = common::curve_with(&mut rng, KindName::Quadratic, Ends::Open);
        c.sampling = splinetess::scene::Sampling::PerSegment(2);
        let t = cpu::tessellate(std::slice::from_ref(&c));
        for j in 0..(c.points.len() - 1) / 2 {
            assert!(close(
                v(t.vertices[2 * j + 1].position),
                c.points[2 * j + 1],
                1e-4
            ));
        }
        // Derivative form: f(½), f′(½), f″(½) as given.
        let mut c = common::curve_with(&mut rng, KindName::QuadraticDerivatives, Ends::Open);
        c.sampling = splinetess::scene::Sampling::PerSegment(2);
        let plan = splinetess::lower::Plan::new(&c);
        let e = cpu::Evaluator::new(&plan);
        for j in 0..c.points.len() / 3 {
            let at = e.eval(j, 0.5);
            // Positions are relative to the plan's origin.
            assert!(close(plan.origin + at.p, c.points[3 * j], 1e-9));
            assert!(close(at.d1, c.points[3 * j + 1], 1e-9));
            assert!(close(at.d2, c.points[3 * j + 2], 1e-9));
        }
    }
}

/// A scene's curves that give no sampling are adaptive at a tenth of a pixel (one sample per
/// straight segment); Lagrange curves and arc-length spacing keep 16 samples per segment, as
/// does a curve validated without an image.
#[test]
fn default_sampling_is_adaptive_at_a_tenth_of_a_pixel() {
    use splinetess::scene::Sampling;
    let scene = splinetess::Scene::from_json(
        r#"{"width": 200, "height": 100, "view": {"min": [0, 0], "max": [20, 10]}, "curves": [
            {"kind": "linear", "points": [[1, 1], [5, 8], [9, 1], [13, 8]]},
            {"kind": "catmull-rom", "points": [[1, 1], [5, 8], [9, 1], [13, 8]]},
            {"kind": "lagrange", "points": [[1, 1], [5, 8], [9, 1]]},
            {"kind": "bspline", "points": [[1, 1], [5, 8], [9, 1], [13, 8]], "spacing": "arc-length"},
            {"kind": "bezier", "points": [[1, 1], [5, 8], [9, 1], [13, 8]], "samples_per_segment": 3}]}"#,
    )
    .unwrap()
    .validate()
    .unwrap();
    let s: Vec<Sampling> = scene.curves.iter().map(|c| c.sampling).collect();
    // 0.1 px at 0.1 scene units per pixel.
    assert_eq!(s[0], Sampling::Tolerance(0.1 * 0.1));
    assert_eq!(s[1], Sampling::Tolerance(0.1 * 0.1));
    assert_eq!(s[2], Sampling::PerSegment(16));
    assert_eq!(s[3], Sampling::PerSegment(16));
    assert_eq!(s[4], Sampling::PerSegment(3));
    let t = cpu::tessellate(&scene.curves[..2]);
    // Linear: one sample per segment, so a translucent polyline has no inner vertices.
    assert_eq!(t.curve(0).len(), 4);
    // Catmull-Rom: Wang's count for 0.01 units on each segment, more than 16 on this image.
    assert!(t.curve(1).len() > 16, "{}", t.curve(1).len());
    let spec = splinetess::scene::CurveSpec::new(KindName::CatmullRom, vec![vec![0.0, 0.0]; 4]);
    assert_eq!(spec.validate(0).unwrap().sampling, Sampling::PerSegment(16));
}

/// Numbers in a scene file are read to the nearest f64: every coordinate written by Rust's
/// shortest round-trip formatting (as `import` writes them) reads back bit for bit.
#[test]
fn scene_numbers_read_back_bit_for_bit() {
    let mut rng = Rng::new(99);
    let values: Vec<f64> = (0..20_000)
        .map(|_| rng.range(-1.0, 1.0) * 10f64.powi(rng.int(0, 12) as i32 - 6))
        .collect();
    let points: Vec<String> = values
        .chunks(2)
        .map(|p| format!("[{:?}, {:?}]", p[0], p[1]))
        .collect();
    let text = format!(
        r#"{{"curves": [{{"kind": "linear", "points": [{}]}}]}}"#,
        points.join(", ")
    );
    let scene = splinetess::Scene::from_json(&text).unwrap();
    let read: Vec<f64> = scene.curves[0]
        .points
        .iter()
        .flat_map(|p| p.as_slice().to_vec())
        .collect();
    let off = values
        .iter()
        .zip(&read)
        .filter(|(a, b)| a.to_bits() != b.to_bits())
        .count();
    assert_eq!(read.len(), values.len());
    assert_eq!(
        off,
        0,
        "{off} of {} numbers read 1 ulp or more off",
        values.len()
    );
}
