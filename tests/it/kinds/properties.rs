//! The lecture's table of properties, measured numerically on random control points for every
//! kind, on the CPU reference and on the GPU: interpolation, local control, continuity at joints,
//! affine invariance, convex hull, blending functions summing to one. The last test perturbs a
//! basis matrix and shows that these checks catch it.
//!
//! Interpolation as each kind claims it (all points, all but the ends, only the ends, none); local
//! control as moving one point changing exactly the segments whose window holds it (every segment
//! for natural and Lagrange); continuity at joints C⁰/C¹/C² as claimed and broken where not
//! claimed; velocity continuous in time with uneven keys; the convex hull of Bézier and B-spline
//! windows.

use crate::common;

use glam::{DMat3, DVec3, Vec3};
use splinetess::cpu::{self, Evaluator};
use splinetess::kind::{self, Ends, Kind, KindName, Tcb};
use splinetess::lower::{Form, Plan};
use splinetess::random::Rng;
use splinetess::scene::{Curve, Sampling};
use splinetess::vertex::Options;
use splinetess::Tessellation;

type Tessellate = Box<dyn Fn(&[Curve], Options) -> Tessellation>;

/// The CPU reference, and the GPU when there is one.
fn paths() -> Vec<(&'static str, Tessellate)> {
    let mut v: Vec<(&'static str, Tessellate)> = vec![(
        "cpu",
        Box::new(|c: &[Curve], o: Options| cpu::tessellate_with(c, o)),
    )];
    if let Some(gpu) = common::gpu() {
        v.push((
            "gpu",
            Box::new(move |c: &[Curve], o: Options| gpu.tessellate_with(c, o).unwrap()),
        ));
    }
    v
}

fn pos(v: &splinetess::Vertex) -> DVec3 {
    Vec3::from(v.position).as_dvec3()
}

/// Bounding-box diagonal of a curve's vertices.
fn extent(vs: &[splinetess::Vertex]) -> f64 {
    let (mut lo, mut hi) = (DVec3::MAX, DVec3::MIN);
    for v in vs {
        lo = lo.min(pos(v));
        hi = hi.max(pos(v));
    }
    (hi - lo).length().max(1e-9)
}

fn with_samples(mut c: Curve, s: u32) -> Curve {
    c.sampling = Sampling::PerSegment(s);
    c
}

/// Which points each kind passes through, as the lecture's table says: (joint index, point).
fn interpolated(c: &Curve, nseg: usize) -> Vec<(usize, DVec3)> {
    use KindName::*;
    let (p, n) = (&c.points, c.points.len());
    match (c.kind, c.ends) {
        // All points.
        (Linear | Hermite | Lagrange, Ends::Open)
        | (Natural, Ends::Natural | Ends::Clamped)
        | (Cardinal | CatmullRom | KochanekBartels, Ends::Extend) => {
            (0..n).map(|i| (i, p[i])).collect()
        }
        (Linear | Hermite | Natural | Cardinal | CatmullRom | KochanekBartels, Ends::Closed) => {
            (0..=n).map(|i| (i, p[i % n])).collect()
        }
        // All but the ends.
        (Cardinal | CatmullRom | KochanekBartels, Ends::Open) => {
            (1..n - 1).map(|i| (i - 1, p[i])).collect()
        }
        // Only the ends of each segment.
        (Bezier, _) => (0..=nseg).map(|j| (j, p[(3 * j) % n])).collect(),
        (Quadratic, _) => (0..=nseg).map(|j| (j, p[(2 * j) % n])).collect(),
        // The chain's ends only with phantom points; none otherwise.
        (Bspline, Ends::Extend) => vec![(0, p[0]), (nseg, p[n - 1])],
        _ => vec![],
    }
}

#[test]
fn interpolation_as_the_table_claims() {
    for (path, tess) in paths() {
        let mut rng = Rng::new(31);
        for (kind, ends) in common::kind_ends() {
            let curves: Vec<Curve> = (0..30)
                .map(|_| common::curve_with(&mut rng, kind, ends))
                .collect();
            let t = tess(&curves, Options::default());
            for (i, c) in curves.iter().enumerate() {
                let vs = t.curve(i);
                let s = common::samples(c);
                let nseg = (vs.len() - 1) / s;
                let tol = 1e-5 * extent(vs);
                for (j, q) in interpolated(c, nseg) {
                    let d = (pos(&vs[j * s]) - q).length();
                    assert!(
                        d <= tol,
                        "{path} {kind} {ends:?}: joint {j} misses its point by {d}"
                    );
                }
                // The approximating B-spline misses its interior points.
                if kind == KindName::Bspline && ends == Ends::Open {
                    let d = (1..c.points.len() - 1)
                        .map(|j| (pos(&vs[(j - 1) * s]) - c.points[j]).length())
                        .fold(0.0, f64::max);
                    assert!(d > 100.0 * tol, "{path}: B-spline interpolates?");
                }
            }
        }
    }
}

/// Real point indices that segment `i` depends on, from the kind's window rule (NURBS: with
/// the default knots, span `i` on points `i … i + degree`).
fn window(kind: KindName, ends: Ends, n: usize, i: usize, degree: usize) -> Vec<usize> {
    use KindName::*;
    let wrap = |v: Vec<usize>| v.into_iter().map(|j| j % n).collect();
    match kind {
        Linear | Hermite => wrap(vec![i, i + 1]),
        Quadratic => wrap(vec![2 * i, 2 * i + 1, 2 * i + 2]),
        QuadraticDerivatives => vec![3 * i, 3 * i + 1, 3 * i + 2],
        Bezier => wrap((3 * i..=3 * i + 3).collect()),
        Natural | Lagrange => (0..n).collect(),
        Nurbs => wrap((i..=i + degree).collect()),
        Cardinal | CatmullRom | KochanekBartels | Bspline => match ends {
            Ends::Open => (i..i + 4).collect(),
            Ends::Closed => (i..i + 4).map(|e| (e + n - 1) % n).collect(),
            _ => (i..i + 4)
                .flat_map(|e| match e {
                    // Phantom points 2p_0 − p_1 and 2p_{n−1} − p_{n−2}.
                    0 => vec![0, 1],
                    e if e == n + 1 => vec![n - 1, n - 2],
                    e => vec![e - 1],
                })
                .collect(),
        },
    }
}

#[test]
fn local_control_moves_only_the_windows_of_a_point() {
    for (path, tess) in paths() {
        let mut rng = Rng::new(32);
        for (kind, ends) in common::kind_ends() {
            for _ in 0..8 {
                let c = with_samples(common::curve_with(&mut rng, kind, ends), 4);
                let n = c.points.len();
                let j = rng.int(0, n - 1);
                let mut moved = c.clone();
                moved.points[j] += DVec3::new(rng.range(5.0, 10.0), rng.range(5.0, 10.0), 3.0);
                let t = tess(&[c.clone(), moved], Options::default());
                let a = t.curve(0);
                let tol = 1e-5 * extent(a);
                let nseg = (a.len() - 1) / 4;
                for i in 0..nseg {
                    // The segment's own vertices: u ∈ [0, 1), and u = 1 on the last.
                    let own = 4 * i..4 * i + 4 + usize::from(i + 1 == nseg);
                    // In scene coordinates: moving a point may move the curve's origin.
                    let changed = own
                        .into_iter()
                        .any(|k| (t.position(0, k) - t.position(1, k)).length() > tol);
                    let degree = c.nurbs.as_ref().map_or(0, |nu| nu.degree);
                    let expected = window(kind, ends, n, i, degree).contains(&j);
                    assert_eq!(
                        changed,
                        expected,
                        "{path} {kind} {ends:?}: moving point {j} of {n} {} segment {i}",
                        if changed { "changed" } else { "left alone" }
                    );
                }
            }
        }
    }
}

/// Position and derivatives on both sides of a joint.
#[derive(Debug, Clone, Copy)]
struct Side {
    p: DVec3,
    d1: DVec3,
    d2: DVec3,
}

/// Left and right sides of every joint of curve `i` from a tessellation with derivatives
/// (uniform S ≥ 3): the right side is the joint's vertex; the left side is extrapolated from the
/// two samples before it, exactly for cubics (d₂ is linear, d₁ quadratic, p cubic in the step).
fn joints_from_output(t: &Tessellation, i: usize, s: usize, closed: bool) -> Vec<(Side, Side)> {
    let (v, e) = (t.curve(i), t.curve_extras(i));
    let side = |k: usize| Side {
        p: pos(&v[k]),
        d1: Vec3::from(e[k].velocity).as_dvec3(),
        d2: Vec3::from(e[k].acceleration).as_dvec3(),
    };
    let nseg = (v.len() - 1) / s;
    let mut out = Vec::new();
    for j in 1..nseg {
        let k = j * s;
        let (a, b) = (side(k - 1), side(k - 2));
        let h = (v[k].param - v[k - 1].param) as f64;
        let d3 = (a.d2 - b.d2) / (v[k - 1].param - v[k - 2].param) as f64;
        let left = Side {
            p: a.p + a.d1 * h + a.d2 * h * h / 2.0 + d3 * h * h * h / 6.0,
            d1: a.d1 + a.d2 * h + d3 * h * h / 2.0,
            d2: a.d2 + d3 * h,
        };
        out.push((left, side(k)));
    }
    if closed {
        out.push((side(v.len() - 1), side(0)));
    }
    out
}

/// Left and right sides of every joint straight from the f64 evaluator (time derivatives when
/// the plan is timed).
fn joints_from_plan(plan: &Plan) -> Vec<(Side, Side)> {
    let e = Evaluator::new(plan);
    let side = |seg: usize, u: f64| {
        let p = e.eval(seg, u);
        let d = plan.segment_time(seg)[1];
        let (k1, k2) = if plan.timing.is_some() {
            (1.0 / d, 1.0 / (d * d))
        } else {
            (1.0, 1.0)
        };
        Side {
            p: p.p,
            d1: p.d1 * k1,
            d2: p.d2 * k2,
        }
    };
    let n = plan.segments;
    let mut out: Vec<(Side, Side)> = (1..n).map(|j| (side(j - 1, 1.0), side(j, 0.0))).collect();
    if matches!(plan.form, Form::Cubic { .. }) && closed_plan(plan) {
        out.push((side(n - 1, 1.0), side(0, 0.0)));
    }
    out
}

/// A closed curve ends where it starts.
fn closed_plan(plan: &Plan) -> bool {
    let e = Evaluator::new(plan);
    (e.eval(plan.segments - 1, 1.0).p - e.eval(0, 0.0).p).length() < 1e-9
}

/// Largest relative jump a claimed continuity may show: f64 evaluation on the CPU; on the GPU,
/// f32 output and the extrapolation across the joint.
fn holds(path: &str) -> f64 {
    if path == "cpu" {
        1e-6
    } else {
        1e-3
    }
}

/// Largest jump of position, velocity and acceleration over the joints, each relative to the
/// largest magnitude of that quantity at the joints.
fn jumps(joints: &[(Side, Side)]) -> [f64; 3] {
    let mut scale = [1e-12f64; 3];
    let mut jump = [0.0f64; 3];
    for (l, r) in joints {
        for (k, (a, b)) in [(l.p, r.p), (l.d1, r.d1), (l.d2, r.d2)]
            .into_iter()
            .enumerate()
        {
            scale[k] = scale[k].max(a.length()).max(b.length());
            jump[k] = jump[k].max((a - b).length());
        }
    }
    [jump[0] / scale[0], jump[1] / scale[1], jump[2] / scale[2]]
}

/// The continuity the lecture claims: 0 (C⁰), 1 (C¹) or 2 (C²); −1 for disjoint pieces.
fn claimed_continuity(c: &Curve) -> i32 {
    use KindName::*;
    let c_is_zero = c.tcb.iter().all(|p| p.continuity == 0.0);
    match c.kind {
        QuadraticDerivatives => -1,
        Linear | Quadratic | Bezier => 0,
        KochanekBartels if !c_is_zero => 0,
        Hermite | Cardinal | CatmullRom | KochanekBartels => 1,
        Bspline | Natural | Lagrange => 2,
        // With the default knots (no repeated interior knot): C^(k−1).
        Nurbs => c.nurbs.as_ref().map_or(2, |n| n.degree as i32 - 1),
    }
}

#[test]
fn continuity_at_joints_as_claimed() {
    const BREAKS: f64 = 1e-2;
    let options = Options { extras: true };
    for (path, tess) in paths() {
        let mut rng = Rng::new(33);
        for (kind, ends) in common::kind_ends() {
            let curves: Vec<Curve> = (0..40)
                .map(|_| with_samples(common::curve_with(&mut rng, kind, ends), 8))
                .collect();
            let t = tess(&curves, options);
            // Largest jump seen per derivative order, over curves claiming less than it.
            let mut broken = [0.0f64; 3];
            for (i, c) in curves.iter().enumerate() {
                let joints = if path == "cpu" {
                    joints_from_plan(&Plan::new(c))
                } else if kind == KindName::Lagrange
                    || c.nurbs.as_ref().is_some_and(|n| n.weights.is_some())
                {
                    // One polynomial, or rational segments: no joint to extrapolate across
                    // with cubic rules.
                    continue;
                } else {
                    joints_from_output(&t, i, 8, ends == Ends::Closed)
                };
                if joints.is_empty() {
                    continue;
                }
                let j = jumps(&joints);
                let claim = claimed_continuity(c);
                for order in 0..3 {
                    if order as i32 <= claim {
                        assert!(
                            j[order] <= holds(path),
                            "{path} {kind} {ends:?}: C{order} claimed, jump {:e} ({c:?})",
                            j[order]
                        );
                    } else {
                        broken[order] = broken[order].max(j[order]);
                    }
                }
            }
            // "C¹ only" means the second derivative does jump for generic data.
            let claim = claimed_continuity(&curves[0]);
            for (order, b) in broken.iter().enumerate() {
                let generic_claim = curves.iter().all(|c| claimed_continuity(c) == claim);
                if (order as i32) > claim && claim >= 0 && generic_claim && kind != KindName::Linear
                {
                    assert!(
                        *b > BREAKS,
                        "{path} {kind} {ends:?}: C{order} not claimed but jumps only {b:e}"
                    );
                }
            }
        }
    }
}

#[test]
fn timed_keys_keep_velocity_continuous_in_time() {
    // Uneven keyframe times: the tangent scaling must keep d/dt continuous (c = 0 kinds).
    let options = Options { extras: true };
    for (path, tess) in paths() {
        let mut rng = Rng::new(34);
        for kind in [
            KindName::CatmullRom,
            KindName::Cardinal,
            KindName::KochanekBartels,
            KindName::Natural,
            KindName::Hermite,
        ] {
            for &ends in kind.ends() {
                let curves: Vec<Curve> = (0..20)
                    .map(|_| {
                        let mut c = with_samples(common::curve_with(&mut rng, kind, ends), 8);
                        c.tcb.iter_mut().for_each(|p| p.continuity = 0.0);
                        let count = c.points.len() + usize::from(ends == Ends::Closed);
                        let mut t = 0.0;
                        c.times = Some(
                            (0..count)
                                .map(|_| {
                                    t += rng.range(0.2, 5.0);
                                    t
                                })
                                .collect(),
                        );
                        c
                    })
                    .collect();
                let t = tess(&curves, options);
                for (i, c) in curves.iter().enumerate() {
                    let joints = if path == "cpu" {
                        joints_from_plan(&Plan::new(c))
                    } else {
                        joints_from_output(&t, i, 8, ends == Ends::Closed)
                    };
                    let j = jumps(&joints);
                    let tol = holds(path);
                    assert!(
                        j[0] <= tol && j[1] <= tol,
                        "{path} {kind} {ends:?}: jumps {j:?}"
                    );
                    // The vertex parameter is the keyframe time at every joint.
                    let s = 8;
                    let times = c.times.as_ref().unwrap();
                    let first = match (kind, ends) {
                        (KindName::Natural | KindName::Hermite, _)
                        | (_, Ends::Extend | Ends::Closed) => 0,
                        _ => 1,
                    };
                    for (k, v) in t.curve(i).iter().step_by(s).enumerate() {
                        let want = times[k + first];
                        assert!(
                            (v.param as f64 - want).abs() <= 1e-4 * want.abs().max(1.0),
                            "{path} {kind}: joint {k} at t = {}, key {want}",
                            v.param
                        );
                    }
                }
            }
        }
    }
}

/// A random affine map: a well-conditioned linear part and a translation.
fn random_affine(rng: &mut Rng) -> (DMat3, DVec3) {
    loop {
        let m = DMat3::from_cols_array(&std::array::from_fn(|_| rng.range(-2.0, 2.0)));
        if m.determinant().abs() > 0.5 {
            return (
                m,
                DVec3::new(
                    rng.range(-50.0, 50.0),
                    rng.range(-50.0, 50.0),
                    rng.range(-5.0, 5.0),
                ),
            );
        }
    }
}

fn transform(c: &Curve, m: DMat3, t: DVec3) -> Curve {
    let mut out = c.clone();
    for (i, p) in out.points.iter_mut().enumerate() {
        // The derivative entries of the quadratic-derivatives form are vectors, not points.
        let vector = c.kind == KindName::QuadraticDerivatives && i % 3 != 0;
        *p = m * *p + if vector { DVec3::ZERO } else { t };
    }
    for v in &mut out.tangents {
        *v = m * *v;
    }
    if let Some([a, b]) = &mut out.end_tangents {
        *a = m * *a;
        *b = m * *b;
    }
    out
}

#[test]
fn affine_invariance() {
    for (path, tess) in paths() {
        let mut rng = Rng::new(35);
        for (kind, ends) in common::kind_ends() {
            let curves: Vec<Curve> = (0..20)
                .map(|_| common::curve_with(&mut rng, kind, ends))
                .collect();
            let (m, t) = random_affine(&mut rng);
            let moved: Vec<Curve> = curves.iter().map(|c| transform(c, m, t)).collect();
            let a = tess(&curves, Options::default());
            let b = tess(&moved, Options::default());
            for i in 0..curves.len() {
                let tol = 1e-5 * (extent(b.curve(i)) + t.length());
                // In scene coordinates: the moved curve may have another origin.
                for k in 0..a.curve(i).len() {
                    let d = (m * a.position(i, k) + t - b.position(i, k)).length();
                    assert!(d <= tol, "{path} {kind} {ends:?}: off by {d:e}");
                }
            }
        }
    }
}

/// Whether 2D point `q` lies in the convex hull of `pts` (within `tol`).
fn in_hull(pts: &[DVec3], q: DVec3, tol: f64) -> bool {
    // Andrew's monotone chain, then q against every edge.
    let mut p: Vec<(f64, f64)> = pts.iter().map(|v| (v.x, v.y)).collect();
    p.sort_by(|a, b| a.partial_cmp(b).unwrap());
    p.dedup();
    if p.len() < 3 {
        // A segment or a point: distance to the segment.
        let (a, b) = (p[0], *p.last().unwrap());
        let (ab, aq) = ((b.0 - a.0, b.1 - a.1), (q.x - a.0, q.y - a.1));
        let l2 = ab.0 * ab.0 + ab.1 * ab.1;
        let t = if l2 > 0.0 {
            ((aq.0 * ab.0 + aq.1 * ab.1) / l2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        return ((aq.0 - t * ab.0).powi(2) + (aq.1 - t * ab.1).powi(2)).sqrt() <= tol;
    }
    let cross = |o: (f64, f64), a: (f64, f64), b: (f64, f64)| {
        (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0)
    };
    let mut hull: Vec<(f64, f64)> = Vec::new();
    for pass in 0..2 {
        let start = hull.len();
        let iter: Vec<(f64, f64)> = if pass == 0 {
            p.clone()
        } else {
            p.iter().rev().copied().collect()
        };
        for pt in iter {
            while hull.len() >= start + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], pt) <= 0.0
            {
                hull.pop();
            }
            hull.push(pt);
        }
        hull.pop();
    }
    (0..hull.len()).all(|i| {
        let (a, b) = (hull[i], hull[(i + 1) % hull.len()]);
        let len = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2))
            .sqrt()
            .max(1e-300);
        cross(a, b, (q.x, q.y)) / len >= -tol
    })
}

#[test]
fn bezier_and_bspline_stay_in_the_convex_hull_of_their_window() {
    for (path, tess) in paths() {
        let mut rng = Rng::new(36);
        for kind in [KindName::Bezier, KindName::Bspline] {
            for &ends in kind.ends() {
                let curves: Vec<Curve> = (0..40)
                    .map(|_| with_samples(common::curve_with(&mut rng, kind, ends), 16))
                    .collect();
                let t = tess(&curves, Options::default());
                for (i, c) in curves.iter().enumerate() {
                    let vs = t.curve(i);
                    let n = c.points.len();
                    let ext: Vec<DVec3> = kind::window_points(&c.points, ends);
                    let tol = 1e-5 * extent(vs);
                    for seg in 0..(vs.len() - 1) / 16 {
                        let hull: Vec<DVec3> = match kind {
                            KindName::Bezier => {
                                (3 * seg..=3 * seg + 3).map(|j| c.points[j % n]).collect()
                            }
                            _ => ext[seg..seg + 4].to_vec(),
                        };
                        for v in &vs[16 * seg..=16 * seg + 16] {
                            assert!(
                                in_hull(&hull, pos(v), tol),
                                "{path} {kind} {ends:?}: {:?} outside {hull:?}",
                                v.position
                            );
                        }
                    }
                }
            }
        }
    }
}

/// `Σ_j b_j(u) − 1` at its largest over `u`, for a basis whose control values are all points.
fn blend_sum_error(basis: &kind::Basis) -> f64 {
    (0..=64)
        .map(|i| (kind::blend(basis, i as f64 / 64.0).iter().sum::<f64>() - 1.0).abs())
        .fold(0.0, f64::max)
}

#[test]
fn blending_functions_of_point_kinds_sum_to_one() {
    let mut rng = Rng::new(37);
    let mut kinds = vec![
        Kind::Linear,
        Kind::Quadratic,
        Kind::Bezier,
        Kind::Bspline,
        Kind::Cardinal(Tcb::default()),
    ];
    for _ in 0..20 {
        let mut tcb = || Tcb {
            tension: rng.range(-1.0, 1.0),
            bias: rng.range(-1.0, 1.0),
            continuity: rng.range(-1.0, 1.0),
        };
        let (a, b) = (tcb(), tcb());
        assert!(blend_sum_error(&kind::kochanek_bartels_basis(a, b)) < 1e-12);
        kinds.push(Kind::Cardinal(a));
    }
    for k in kinds {
        assert!(blend_sum_error(&k.basis()) < 1e-12, "{k:?}");
    }
    // Lagrange and natural have no fixed matrix: reproducing constants is the same statement.
    for kind in [KindName::Lagrange, KindName::Natural] {
        for &ends in kind.ends() {
            let mut c = common::curve_with(&mut rng, kind, ends);
            let q = DVec3::new(3.0, -2.0, 1.0);
            c.points.iter_mut().for_each(|p| *p = q);
            if let Some(t) = &mut c.end_tangents {
                *t = [DVec3::ZERO; 2];
            }
            // (All points at q: q is the curve's origin, and positions are relative to it.)
            let t = cpu::tessellate(&[c]);
            for v in 0..t.vertices.len() {
                let p = t.position(0, v);
                assert!((p - q).length() < 1e-6, "{kind} {ends:?}: {p}");
            }
        }
    }
}

#[test]
fn a_perturbed_basis_matrix_fails_the_checks() {
    let mut rng = Rng::new(38);
    let c = with_samples(
        common::curve_with(&mut rng, KindName::Bspline, Ends::Open),
        8,
    );
    let good = Plan::new(&c);
    let mut bad = good.clone();
    let mut basis = kind::BSPLINE;
    basis[3][0] += 1e-3;
    bad.form = Form::Cubic { basis, stride: 1 };
    // The true matrix passes, the perturbed one fails: partition of unity and C² continuity.
    assert!(blend_sum_error(&kind::BSPLINE) < 1e-12);
    assert!(blend_sum_error(&basis) > 1e-4);
    let (g, b) = (
        jumps(&joints_from_plan(&good)),
        jumps(&joints_from_plan(&bad)),
    );
    assert!(g.iter().all(|j| *j < 1e-9), "{g:?}");
    assert!(b[0] > 1e-5, "{b:?}");
}
