//! Lowering: each curve as the evaluators take it, either straight from its points by its kind's
//! basis matrix (no plan: the control values are the points' windows) or as a [`Plan`] (natural
//! splines, per-point tension/bias, times, Lagrange, adaptive or frame sampling, arc-length
//! spacing); with the vertex bounds and the output budget that both backends check before they
//! allocate.
//!
//! - this module: [`Lowered`], the direct path ([`direct`]), vertex bounds and the budget;
//! - `plan`: [`Plan`] and its [`Form`], built from a curve;
//! - `sampling`: where the vertices lie ([`Samples`], Wang's formula, frame sampling);
//! - `solve`: the natural spline's tridiagonal and cyclic systems;
//! - `lagrange`: barycentric weights and Chebyshev series of Lagrange curves.

mod lagrange;
mod plan;
mod sampling;
mod solve;

pub use lagrange::{lagrange_chebyshev, lagrange_weights};
pub use plan::{gpu_control_len, segments, vertex_count, Form, Plan, RATIONAL_STRIDE};
pub use sampling::{
    bezier_of, coefficients, rational_samples, wang_samples, weight_coefficients, Samples,
    SegmentSamples,
};
pub use solve::natural_velocities;

use crate::error::SceneError;
use crate::kind::Kind;
use crate::layout::{Extra, Vertex};
use crate::parallel::run_jobs;
use crate::scene::{Curve, Sampling, Spacing};
use crate::vertex::Options;

/// Pieces of the per-segment arc-length table (`PIECES` in WGSL), on both backends.
pub const LENGTH_PIECES: u32 = 16;

/// Upper bound of the output of one batch (vertices plus derivatives), in bytes (4 GiB): larger
/// batches are rejected up front rather than failing in the driver. Batches beyond the device's
/// binding limits are split into chunks ([`chunks`](crate::batch::chunks)).
pub const MAX_OUTPUT_BYTES: u64 = 4 << 30;

/// The matrix kind and samples per segment of a curve the fast loop evaluates directly (kinds
/// whose control values follow from the points, uniform samples, parameter spacing, no times;
/// knot-spaced cardinal curves too, [`crate::kind::Kind::Knotted`]); `None` for curves that need
/// a lowering first (natural, NURBS, per-point tcb, times,
/// Lagrange, adaptive or frame sampling, arc-length spacing).
pub fn direct(c: &Curve) -> Option<(Kind, u32)> {
    use crate::kind::KindName as K;
    let Sampling::PerSegment(s) = c.sampling else {
        return None;
    };
    let lowered = matches!(c.kind, K::Lagrange | K::Natural | K::Nurbs) || c.tcb.len() > 1;
    if lowered || c.times.is_some() || c.spacing != Spacing::Parameter || s == 0 {
        return None;
    }
    Some((crate::kind::matrix_kind(c.kind, &c.tcb, c.alpha), s))
}

/// A curve as packing sees it: evaluated by its kind's own basis matrix straight from its points
/// (no plan built: the control array is written in place), or lowered to a [`Plan`] first
/// (natural, per-point tcb, times, Lagrange, adaptive or frame sampling, arc-length spacing).
#[derive(Debug, Clone)]
pub enum Lowered {
    /// A matrix kind with uniform samples and parameter spacing.
    Direct {
        /// The kind's matrix and window rule.
        kind: crate::kind::Kind,
        /// Samples per segment.
        samples: u32,
        /// Segments.
        segments: usize,
        /// Length of the control array.
        control: usize,
    },
    /// Anything else.
    Plan(Box<Plan>),
}

impl Lowered {
    /// Lowers `c` (cheaply when it is direct).
    pub fn new(c: &Curve) -> Lowered {
        Lowered::direct(c).unwrap_or_else(|| Lowered::Plan(Box::new(Plan::new(c))))
    }

    /// `c` lowered when it is direct (no plan needed), else `None`.
    pub fn direct(c: &Curve) -> Option<Lowered> {
        direct(c).map(|(kind, samples)| Lowered::Direct {
            samples,
            segments: kind.segments(c.points.len(), c.ends),
            control: crate::kind::control_len(&kind, c.ends, c.points.len()),
            kind,
        })
    }

    /// Vertices to reserve ([`vertex_bound`]).
    pub fn vertex_bound(&self) -> usize {
        match self {
            Lowered::Direct {
                samples, segments, ..
            } => segments * *samples as usize + 1,
            Lowered::Plan(p) => vertex_bound(p),
        }
    }

    /// Segments of the curve.
    pub fn segments(&self) -> usize {
        match self {
            Lowered::Direct { segments, .. } => *segments,
            Lowered::Plan(p) => p.segments,
        }
    }
}

/// Lowers curves on `threads` threads, each writing its run straight into the result.
pub fn lower(curves: &[Curve], threads: usize) -> Vec<Lowered> {
    let n = curves.len();
    let threads = threads.clamp(1, n.max(1));
    let per = n.div_ceil(threads).max(1);
    let mut out = Vec::with_capacity(n);
    let slots = &mut out.spare_capacity_mut()[..n];
    run_jobs(
        slots.chunks_mut(per).zip(curves.chunks(per)).collect(),
        |(to, from)| {
            for (slot, c) in to.iter_mut().zip(from) {
                slot.write(Lowered::new(c));
            }
        },
    );
    // SAFETY: the first `n` slots are written: `run_jobs` returns once every job has finished
    // (a panic in one is resumed above, and the written values then leak, never read).
    unsafe { out.set_len(n) };
    out
}

/// Vertices to reserve for a plan: exact, except adaptive plans, whose f32 counts on the GPU may
/// exceed the f64 ones by one per segment.
pub fn vertex_bound(plan: &Plan) -> usize {
    match plan.samples {
        Samples::Adaptive { .. } => plan.vertex_count + plan.segments,
        _ => plan.vertex_count,
    }
}

/// Checks a whole batch against [`MAX_OUTPUT_BYTES`] before anything is allocated.
pub fn check_budget(plans: &[Plan], options: Options) -> Result<(), SceneError> {
    budget(plans.iter().map(|p| vertex_bound(p) as u64).sum(), options)
}

/// Checks `vertices` vertices against [`MAX_OUTPUT_BYTES`].
pub fn budget(vertices: u64, options: Options) -> Result<(), SceneError> {
    let per_vertex = std::mem::size_of::<Vertex>() as u64
        + if options.extras {
            std::mem::size_of::<Extra>() as u64
        } else {
            0
        };
    let bytes = vertices * per_vertex;
    if bytes > MAX_OUTPUT_BYTES {
        return Err(SceneError::TooLarge {
            vertices,
            bytes,
            budget: MAX_OUTPUT_BYTES,
        });
    }
    Ok(())
}
