//! Adaptive tessellation by tolerance: Wang's formula per segment, outputs placed by the GPU
//! prefix scan. The polyline stays within the tolerance of the dense true curve for every kind,
//! on the CPU and on each GPU backend present (lavapipe, llvmpipe-GL), and the vertex count is the
//! formula's.
//!
//! The prefix scan places a 400 000-segment mixed batch.

use crate::common;

use glam::{DVec3, Vec3};
use splinetess::cpu::{self, Evaluator};
use splinetess::kind::KindName;
use splinetess::lower::Plan;
use splinetess::random::Rng;
use splinetess::scene::{Curve, Sampling};
use splinetess::Tessellation;

use common::serial_gpus;

/// Samples the formula asks for, from the curve's own derivatives: `a₂ = f″(0)/2`,
/// `a₃ = (f″(1) − f″(0))/6`, `M = max(|a₂|/3, |a₂/3 + a₃|)`, `n = ⌈√(0.75·M/tol)⌉`.
fn formula(e: &Evaluator, seg: usize, tol: f64) -> u32 {
    let (d0, d1) = (e.eval(seg, 0.0).d2, e.eval(seg, 1.0).d2);
    let (a2, a3) = (d0 / 2.0, (d1 - d0) / 6.0);
    let m = (a2 / 3.0).length().max((a2 / 3.0 + a3).length());
    ((0.75 * m / tol).sqrt().ceil()).clamp(1.0, 4096.0) as u32
}

fn random_adaptive(rng: &mut Rng, kind: KindName) -> Curve {
    let ends = kind.ends()[rng.int(0, kind.ends().len() - 1)];
    let mut c = common::curve_with(rng, kind, ends);
    c.sampling = Sampling::Tolerance(rng.range(0.01, 1.0));
    c
}

/// Largest distance from the true curve (64 points between consecutive vertices) to the
/// polyline, per curve; and the number of vertices per segment the output used.
fn check_curve(c: &Curve, vs: &[splinetess::Vertex], tol: f64, path: &str) {
    let plan = Plan::new(c);
    let e = Evaluator::new(&plan);
    let p = |v: &splinetess::Vertex| Vec3::from(v.position).as_dvec3();
    let extent = vs.iter().map(|v| p(v).length()).fold(1.0, f64::max);
    let slack = 1e-5 * extent;
    // Vertex count: the formula's, within one per segment (f32 on the GPU).
    let want: u32 = (0..plan.segments).map(|s| formula(&e, s, tol)).sum::<u32>() + 1;
    let got = vs.len() as u32;
    let spread = if path == "cpu" {
        0
    } else {
        plan.segments as u32
    };
    // Wang's formula is for polynomial segments; rational ones (NURBS with weights) take the
    // README's quotient-rule bound, and are held to the distance below (and in kinds/nurbs.rs).
    let rational = matches!(plan.form, splinetess::lower::Form::Rational { .. });
    assert!(
        rational || got.abs_diff(want) <= spread,
        "{path} {}: {got} vertices, formula gives {want}",
        c.kind
    );
    for w in vs.windows(2) {
        let (t0, t1) = (w[0].param as f64, w[1].param as f64);
        // The pieces of the derivative form are separate: the strip's step from one piece to
        // the next is not part of the curve.
        if c.kind == KindName::QuadraticDerivatives
            && t1.fract() == 0.0
            && t1 < plan.segments as f64
        {
            continue;
        }
        let (a, b) = (p(&w[0]), p(&w[1]));
        for i in 1..64 {
            let t = t0 + (t1 - t0) * i as f64 / 64.0;
            let seg = (t.floor() as usize).min(plan.segments - 1);
            let q = e.eval(seg, t - seg as f64).p;
            // Distance from q to the chord [a, b].
            let ab = b - a;
            let s = if ab.length_squared() > 0.0 {
                ((q - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let d = (a + ab * s - q).length();
            assert!(
                d <= tol + slack,
                "{path} {}: curve is {d} from its polyline, tolerance {tol}",
                c.kind
            );
        }
    }
}

#[test]
fn polylines_stay_within_the_tolerance() {
    let mut rng = Rng::new(51);
    for kind in KindName::ALL {
        if kind == KindName::Lagrange {
            continue; // not a cubic: tolerance is rejected for it
        }
        let curves: Vec<Curve> = (0..40).map(|_| random_adaptive(&mut rng, kind)).collect();
        let mut outputs: Vec<(&str, Tessellation)> = vec![("cpu", cpu::tessellate(&curves))];
        let (_gl, all) = serial_gpus();
        for (name, g) in all {
            outputs.push((name, g.tessellate(&curves).unwrap()));
        }
        for (path, t) in &outputs {
            assert_eq!(t.ranges.len(), curves.len());
            for (i, c) in curves.iter().enumerate() {
                let Sampling::Tolerance(tol) = c.sampling else {
                    unreachable!()
                };
                check_curve(c, t.curve(i), tol, path);
            }
        }
    }
}

#[test]
fn the_scan_places_a_large_mixed_batch() {
    // 400 000 segments: 391 scan blocks, more than one pass of the block scan.
    let mut rng = Rng::new(52);
    let curves: Vec<Curve> = (0..80_000)
        .map(|i| {
            let pts = (0..8)
                .map(|_| DVec3::new(rng.range(0.0, 100.0), rng.range(0.0, 100.0), 0.0))
                .collect();
            let mut c = Curve::new(KindName::CatmullRom, splinetess::Ends::Open, pts, vec![]);
            c.sampling = if i % 3 == 0 {
                Sampling::PerSegment(4)
            } else {
                Sampling::Tolerance(0.05)
            };
            c
        })
        .collect();
    let reference = cpu::tessellate(&curves);
    let (_gl, all) = serial_gpus();
    for (path, g) in all {
        let t = g.tessellate(&curves).unwrap();
        // Ranges tile the output in curve order.
        assert_eq!(t.ranges[0].start, 0);
        for w in t.ranges.windows(2) {
            assert_eq!(w[0].end, w[1].start, "{path}");
        }
        assert_eq!(t.ranges.last().unwrap().end as usize, t.vertices.len());
        for (i, c) in curves.iter().enumerate() {
            let (a, b) = (t.curve(i), reference.curve(i));
            match c.sampling {
                Sampling::PerSegment(_) => {
                    assert_eq!(a.len(), b.len(), "{path} curve {i}");
                    for (x, y) in a.iter().zip(b) {
                        let d = (Vec3::from(x.position) - Vec3::from(y.position)).length();
                        assert!(d < 1e-3, "{path} curve {i}: {x:?} vs {y:?}");
                    }
                }
                _ => assert!(
                    a.len().abs_diff(b.len()) <= 5,
                    "{path} curve {i}: {} vs {}",
                    a.len(),
                    b.len()
                ),
            }
            // Each curve starts and ends at its own end points.
            let d0 = (Vec3::from(a[0].position) - Vec3::from(b[0].position)).length();
            let d1 = (Vec3::from(a[a.len() - 1].position) - Vec3::from(b[b.len() - 1].position))
                .length();
            assert!(d0 < 1e-3 && d1 < 1e-3, "{path} curve {i}");
        }
    }
}
