//! A curve's plan: a validated [`Curve`] lowered to what an evaluator needs: a [`Form`] (basis matrix and window
//! stride, or Lagrange weights), a control array, per-segment timing and the sample positions.
//! Both the compute shader and the CPU reference evaluate plans, so they agree by construction on
//! everything but the arithmetic, which the agreement tests compare.
//!
//! Kinds with a global solve (natural) or per-joint parameters (Kochanek-Bartels `tcb` per point,
//! any `times`, a non-uniform knot spacing `alpha`) are lowered to *per-segment Hermite data*:
//! four control values `(p_i, v_i, p_{i+1}, w_{i+1})` per segment with the Hermite basis,
//! tangents in units of the segment parameter `u` (knot spacing alone is a matrix kind's window
//! rule, [`crate::kind::Kind::Knotted`], so such curves need no plan). NURBS curves become one
//! cubic Bézier segment per knot span, rational ([`Form::Rational`]) when their weights differ.

use super::lagrange::lagrange_weights;
use super::sampling::{
    arc_frames, coefficients, frames, rational_samples, wang_samples, weight_coefficients, Samples,
};
use super::solve::natural_velocities;
use crate::kind::{
    control_array, knot_segment, knot_spacings, window_points, Basis, Ends, KindName, HERMITE,
};
use crate::scene::{Curve, Sampling, Spacing};
use glam::DVec3;

/// How a plan's segments are evaluated.
#[derive(Debug, Clone, PartialEq)]
pub enum Form {
    /// `f(u) = [1 u u² u³] · B · G_i` with `G_i = control[i·stride .. i·stride+4]`.
    Cubic {
        /// Basis matrix, rows = powers of `u`.
        basis: Basis,
        /// Window step per segment.
        stride: usize,
    },
    /// The degree-(n−1) polynomial through `control[j]` at `x_j = j/(n−1)`, in barycentric form
    /// `p(x) = Σ w_j p_j/(x−x_j) / Σ w_j/(x−x_j)` with `w_j = (−1)^j C(n−1, j)` (scaled);
    /// span `i` is `x ∈ [i/(n−1), (i+1)/(n−1)]`, `u = (n−1)x − i`.
    Lagrange {
        /// Barycentric weights.
        weights: Vec<f64>,
    },
    /// A rational cubic per segment (NURBS spans with unequal weights, [`crate::nurbs`]):
    /// `f(u) = N(u)/w(u)` with `N(u) = [1 u u² u³]·B·G_i` over the weighted points `w_j·P_j`
    /// held in `control`, and `w(u) = [1 u u² u³]·B·W_i` over `weights`, both windows at
    /// `i·stride`. Derivatives by the quotient rule: `f′ = (N′ − w′f)/w`,
    /// `f″ = (N″ − 2w′f′ − w″f)/w`.
    Rational {
        /// Basis matrix, rows = powers of `u`.
        basis: Basis,
        /// Window step per segment.
        stride: usize,
        /// The homogeneous weight of each control value.
        weights: Vec<f64>,
    },
}

/// Window step of a rational form's segments: four Bézier points and one slot the GPU uses for
/// the segment's (start, duration).
pub const RATIONAL_STRIDE: usize = 5;

/// Control values the GPU holds for `plan`: its control array, or for a Lagrange curve each
/// span's Chebyshev coefficients and those of its derivative
/// ([`lagrange_chebyshev`](super::lagrange_chebyshev)).
pub fn gpu_control_len(plan: &Plan) -> usize {
    match plan.form {
        Form::Lagrange { .. } => plan.segments * (2 * plan.control.len() - 1),
        Form::Cubic { .. } | Form::Rational { .. } => plan.control.len(),
    }
}

/// A curve lowered for evaluation.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// Evaluation rule.
    pub form: Form,
    /// Control values (points, tangents, phantoms…) whose windows are the geometry vectors.
    pub control: Vec<DVec3>,
    /// Number of segments (Lagrange: spans).
    pub segments: usize,
    /// Per-segment `(start time, duration)` when the curve has `times`; derivatives are then
    /// taken with respect to time, `d/dt = (d/du) / duration`.
    pub timing: Option<Vec<[f64; 2]>>,
    /// Sample positions.
    pub samples: Samples,
    /// Parameter or arc-length spacing.
    pub spacing: Spacing,
    /// Vertices the curve produces.
    pub vertex_count: usize,
    /// The curve's origin ([`crate::origin::origin_of`]): control values are relative to it, and
    /// so is every evaluated position.
    pub origin: DVec3,
}

impl Plan {
    /// `(start, duration)` of segment `i`: the keyframe times, or `(i, 1)` without times.
    pub fn segment_time(&self, i: usize) -> [f64; 2] {
        match &self.timing {
            Some(t) => t[i],
            None => [i as f64, 1.0],
        }
    }
}

/// Keyframe times of the window chain, extended like [`window_points`]: phantom times
/// `2t_0 − t_1`, `2t_{n−1} − t_{n−2}` for `extend`; for `closed`, `times` has n+1 entries (the
/// last is the return to `p_0`) and the period `P = t_n − t_0` wraps the neighbours.
fn window_times(times: &[f64], ends: Ends) -> Vec<f64> {
    let n = times.len();
    match ends {
        Ends::Extend => {
            let mut t = vec![2.0 * times[0] - times[1]];
            t.extend_from_slice(times);
            t.push(2.0 * times[n - 1] - times[n - 2]);
            t
        }
        Ends::Closed => {
            let period = times[n - 1] - times[0];
            let mut t = vec![times[n - 2] - period];
            t.extend_from_slice(times);
            t.push(times[1] + period);
            t
        }
        _ => times.to_vec(),
    }
}

/// Per-segment Hermite control array `(p_i, v_i, p_{i+1}, w_{i+1})`, stride 4.
fn hermite_segments(segs: &[[DVec3; 4]]) -> (Form, Vec<DVec3>) {
    (
        Form::Cubic {
            basis: HERMITE,
            stride: 4,
        },
        segs.iter().flatten().copied().collect(),
    )
}

impl Plan {
    /// Lowers a validated curve, relative to its origin.
    pub fn new(c: &Curve) -> Plan {
        let origin = c.origin();
        if origin == DVec3::ZERO {
            return Plan::relative(c, origin);
        }
        // Every kind is translation-invariant: plan the curve moved to its origin.
        let mut moved = c.clone();
        c.relative_into(origin, &mut moved.points);
        Plan::relative(&moved, origin)
    }

    /// Lowers a curve whose points are already relative to `origin`.
    fn relative(c: &Curve, origin: DVec3) -> Plan {
        let n = c.points.len();
        let times = c.times.as_deref();
        let (form, control, segments, timing) = match c.kind {
            KindName::Lagrange => (
                Form::Lagrange {
                    weights: lagrange_weights(n),
                },
                c.points.clone(),
                n - 1,
                None,
            ),
            KindName::Natural => {
                let segments = if c.ends == Ends::Closed { n } else { n - 1 };
                let tau: Vec<f64> = match times {
                    Some(t) => t.to_vec(),
                    None => (0..=segments).map(|i| i as f64).collect(),
                };
                let clamp = c.end_tangents.unwrap_or([DVec3::ZERO; 2]);
                let v = natural_velocities(&c.points, &tau, c.ends, clamp);
                let segs: Vec<[DVec3; 4]> = (0..segments)
                    .map(|i| {
                        let j = (i + 1) % n;
                        let h = tau[i + 1] - tau[i];
                        [c.points[i], v[i] * h, c.points[j], v[j] * h]
                    })
                    .collect();
                let (form, control) = hermite_segments(&segs);
                let timing = times.map(|_| {
                    (0..segments)
                        .map(|i| [tau[i], tau[i + 1] - tau[i]])
                        .collect()
                });
                (form, control, segments, timing)
            }
            KindName::Linear if times.is_some() => {
                // Each segment `p_i → p_{i+1}` as the Hermite cubic whose tangents (in u) are
                // both the chord: `p(u) = p_i + u·(p_{i+1} − p_i)` exactly, `u = (t − t_i)/h_i`.
                let t = times.unwrap_or_default();
                let segments = if c.ends == Ends::Closed { n } else { n - 1 };
                let segs: Vec<[DVec3; 4]> = (0..segments)
                    .map(|i| {
                        let (a, b) = (c.points[i], c.points[(i + 1) % n]);
                        [a, b - a, b, b - a]
                    })
                    .collect();
                let (form, control) = hermite_segments(&segs);
                let timing: Vec<[f64; 2]> =
                    (0..segments).map(|i| [t[i], t[i + 1] - t[i]]).collect();
                (form, control, segments, Some(timing))
            }
            KindName::Hermite if times.is_some() => {
                let t = times.unwrap_or_default();
                let segments = if c.ends == Ends::Closed { n } else { n - 1 };
                let segs: Vec<[DVec3; 4]> = (0..segments)
                    .map(|i| {
                        let j = (i + 1) % n;
                        let h = t[i + 1] - t[i];
                        [
                            c.points[i],
                            c.tangents[i] * h,
                            c.points[j],
                            c.tangents[j] * h,
                        ]
                    })
                    .collect();
                let (form, control) = hermite_segments(&segs);
                let timing: Vec<[f64; 2]> =
                    (0..segments).map(|i| [t[i], t[i + 1] - t[i]]).collect();
                (form, control, segments, Some(timing))
            }
            // Knot spacing alone (`alpha`, one tcb) is a matrix kind's window rule
            // (`Kind::Knotted`), below.
            KindName::Cardinal | KindName::CatmullRom | KindName::KochanekBartels
                if times.is_some() || c.tcb.len() > 1 =>
            {
                let w = window_points(&c.points, c.ends);
                let segments = w.len() - 3;
                let knots = knot_spacings(&w, c.alpha);
                let tau = times.map(|t| window_times(t, c.ends));
                // Intervals that the tangents are scaled to: the keys', else the knots'.
                let spans: Vec<f64> = match &tau {
                    Some(t) => t.windows(2).map(|t| t[1] - t[0]).collect(),
                    None => knots.clone(),
                };
                // Segment i runs from point j0 = i (+1 when open) to the next point.
                let offset = usize::from(c.ends == Ends::Open);
                let tcb = |j: usize| c.tcb[if c.tcb.len() > 1 { j % n } else { 0 }];
                let segs: Vec<[DVec3; 4]> = (0..segments)
                    .map(|i| {
                        let g = [w[i], w[i + 1], w[i + 2], w[i + 3]];
                        let k = [knots[i], knots[i + 1], knots[i + 2]];
                        let h = [spans[i], spans[i + 1], spans[i + 2]];
                        knot_segment(g, k, h, tcb(i + offset), tcb(i + offset + 1))
                    })
                    .collect();
                let (form, control) = hermite_segments(&segs);
                let timing = tau.map(|tau| {
                    (0..segments)
                        .map(|i| [tau[i + 1], tau[i + 2] - tau[i + 1]])
                        .collect()
                });
                (form, control, segments, timing)
            }
            KindName::Nurbs => nurbs_form(c),
            _ => {
                let kind = crate::kind::matrix_kind(c.kind, &c.tcb, c.alpha);
                let segments = kind.segments(n, c.ends);
                // Only `bezier` reaches here with times: segment i from joint time t_i to
                // t_{i+1}.
                let timing =
                    times.map(|t| (0..segments).map(|i| [t[i], t[i + 1] - t[i]]).collect());
                (
                    Form::Cubic {
                        basis: kind.basis(),
                        stride: kind.stride(),
                    },
                    control_array(&kind, c.ends, &c.points, &c.tangents),
                    segments,
                    timing,
                )
            }
        };
        let (samples, vertex_count) = match c.sampling {
            Sampling::PerSegment(s) => (Samples::Uniform(s), segments * s as usize + 1),
            Sampling::Tolerance(tolerance) => {
                let counts: Vec<u32> = match &form {
                    Form::Cubic { basis, stride } => (0..segments)
                        .map(|i| wang_samples(coefficients(basis, *stride, &control, i), tolerance))
                        .collect(),
                    Form::Rational {
                        basis,
                        stride,
                        weights,
                    } => (0..segments)
                        .map(|i| {
                            let a = coefficients(basis, *stride, &control, i);
                            let w = weight_coefficients(basis, *stride, weights, i);
                            rational_samples(a, w, tolerance)
                        })
                        .collect(),
                    // Rejected by validation; sample densely rather than fail.
                    Form::Lagrange { .. } => vec![crate::scene::DEFAULT_SAMPLES; segments],
                };
                let total = counts.iter().map(|n| *n as usize).sum::<usize>() + 1;
                (Samples::Adaptive { tolerance, counts }, total)
            }
            Sampling::FrameStep(step) => {
                let timing: Vec<[f64; 2]> = match &timing {
                    Some(t) => t.clone(),
                    None => (0..segments).map(|i| [i as f64, 1.0]).collect(),
                };
                let (f, count) = match c.spacing {
                    Spacing::ArcLength(_) => arc_frames(&timing, step),
                    Spacing::Parameter => frames(&timing, step),
                };
                (Samples::Frames(f), count)
            }
        };
        Plan {
            form,
            control,
            segments,
            timing,
            samples,
            spacing: c.spacing,
            vertex_count,
            origin,
        }
    }
}

/// A NURBS curve lowered: each non-empty knot span a cubic Bézier segment
/// ([`crate::nurbs::spans`]) timed by its knots, so that `t` is the knot parameter and
/// derivatives are taken with respect to it. Equal weights give the polynomial form (Bézier
/// basis, stride 4); unequal ones the rational form (stride [`RATIONAL_STRIDE`], the fifth
/// slot unused on the CPU).
fn nurbs_form(c: &Curve) -> (Form, Vec<DVec3>, usize, Option<Vec<[f64; 2]>>) {
    let closed = c.ends == Ends::Closed;
    let fallback;
    let nurbs = match &c.nurbs {
        Some(n) => n,
        None => {
            fallback = crate::nurbs::Nurbs::clamped(c.points.len());
            &fallback
        }
    };
    let spans = crate::nurbs::spans(nurbs, &c.points, closed);
    let timing = Some(spans.iter().map(|s| [s.start, s.duration]).collect());
    let rational = (nurbs.weights.as_ref()).is_some_and(|w| w.iter().any(|x| *x != w[0]));
    if !rational {
        let control = spans
            .iter()
            .flat_map(|s| s.bezier.map(|b| b.truncate() / b.w))
            .collect();
        let form = Form::Cubic {
            basis: crate::kind::BEZIER,
            stride: 4,
        };
        return (form, control, spans.len(), timing);
    }
    let mut control = Vec::with_capacity(RATIONAL_STRIDE * spans.len());
    let mut weights = Vec::with_capacity(RATIONAL_STRIDE * spans.len());
    for s in &spans {
        for b in s.bezier {
            control.push(b.truncate());
            weights.push(b.w);
        }
        control.push(DVec3::ZERO);
        weights.push(0.0);
    }
    let form = Form::Rational {
        basis: crate::kind::BEZIER,
        stride: RATIONAL_STRIDE,
        weights,
    };
    (form, control, spans.len(), timing)
}

/// Segments of curve `c` without building its plan: its kind's count
/// ([`crate::kind::segment_count`]), or for NURBS its non-empty knot spans.
pub fn segments(c: &Curve) -> usize {
    let n = c.points.len();
    match (&c.nurbs, c.kind) {
        (Some(nurbs), _) => nurbs.span_count(n, c.ends == Ends::Closed),
        (None, KindName::Nurbs) => {
            crate::nurbs::Nurbs::clamped(n).span_count(n, c.ends == Ends::Closed)
        }
        _ => crate::kind::segment_count(c.kind, c.ends, n),
    }
}

/// Vertices curve `c` produces, cheaply for uniform sampling (no plan built).
pub fn vertex_count(c: &Curve) -> usize {
    match c.sampling {
        Sampling::PerSegment(s) => segments(c) * s as usize + 1,
        Sampling::FrameStep(_) | Sampling::Tolerance(_) => Plan::new(c).vertex_count,
    }
}
