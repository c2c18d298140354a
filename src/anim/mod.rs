//! Keyframe animation: where an object moving along a curve is at time `t`, and (the `anim`
//! feature) the animated images of scenes whose curves carry movers.
//!
//! The mover's rule, the one `tessellate` samples:
//! - **parameter spacing**: with `times`, `t` is the keyframe time, segment `i` running from
//!   `t_i` to `t_{i+1}` with `u = (t − t_i)/(t_{i+1} − t_i)`; without, `t` is the curve
//!   parameter, segment index + `u`. Velocity and acceleration are `f′/Δ_i`, `f″/Δ_i²` with
//!   times, `f′`, `f″` (with respect to `u`) without, as in the CSV.
//! - **arc-length spacing**: constant speed along the path over the curve's time span
//!   `[t_0, t_1]` (its keys, or `[0, segments]`): the arc length travelled is
//!   `s(t) = L · ease((t − t_0)/T)`, `T = t_1 − t_0`; with `r(u)` the curve, `T̂ = r′/|r′|`,
//!   velocity `ṡ·T̂` and acceleration `s̈·T̂ + ṡ²·(r″ − T̂(T̂·r″))/|r′|²` (curvature term).
//! - outside `[t_0, t_1]` the mover holds still at the end it passed: velocity and
//!   acceleration zero, the heading that of the end.

mod crowd;
#[cfg(feature = "anim")]
mod encode;
mod frames;

pub use crowd::{eval_records, EvalRecords, GpuMotions};
#[cfg(feature = "anim")]
pub use encode::{
    frame_times, gif_delay, write_animation, Container, Palette, Request, MAX_FPS, MAX_FRAMES,
};
pub use frames::{render_frames, render_over, Movers, GHOST_ALPHA, TRAIL_ALPHA, TRAIL_PIECES};

use crate::cpu::Evaluator;
use crate::lower::Plan;
use crate::scene::{Curve, Ease, Spacing};
use glam::DVec3;

/// Where a mover is, how it moves, and where it points.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct State {
    /// Position in scene coordinates (the curve's origin plus the evaluated offset, in f64).
    pub position: DVec3,
    /// First derivative with respect to the animation's time (see the module's rule).
    pub velocity: DVec3,
    /// Second derivative with respect to the animation's time.
    pub acceleration: DVec3,
    /// Unit direction of travel (of the nearest end outside the time span; zero where the
    /// curve has no direction there).
    pub heading: DVec3,
}

/// A curve prepared for evaluation at arbitrary times.
///
/// ```
/// use splinetess::{anim::Motion, Curve, Ends, KindName};
/// use glam::DVec3;
/// let mut c = Curve::new(KindName::CatmullRom, Ends::Extend,
///     vec![DVec3::ZERO, DVec3::new(1.0, 2.0, 0.0), DVec3::new(3.0, 2.0, 0.0)], vec![]);
/// c.times = Some(vec![0.0, 1.0, 3.0]);
/// let m = Motion::new(&c);
/// assert_eq!(m.span(), [0.0, 3.0]);
/// assert!((m.at(1.0).position - DVec3::new(1.0, 2.0, 0.0)).length() < 1e-12);
/// assert_eq!(m.at(5.0).velocity, DVec3::ZERO); // after the last key: holds still
/// ```
#[derive(Debug, Clone)]
pub struct Motion {
    plan: Plan,
    /// Start time of each segment and the end of the last.
    times: Vec<f64>,
    /// Arc length at the start of each segment and the total (arc-length spacing only).
    lengths: Vec<f64>,
    /// Per segment, the arc length from its start at `u = q/PIECES`, `q = 0 … PIECES`.
    pieces: Vec<[f64; PIECES + 1]>,
}

/// Pieces of a segment's arc-length table: inverting `s(u)` then integrates at most 1/64 of a
/// segment per Newton step (the reference's quadrature, pieces of ≤ 1/256 of a segment).
const PIECES: usize = 64;

impl Motion {
    /// Lowers `curve` and, for arc-length spacing, measures its segments (the f64 reference's
    /// quadrature).
    pub fn new(curve: &Curve) -> Motion {
        let plan = Plan::new(curve);
        let mut times: Vec<f64> = (0..plan.segments)
            .map(|i| plan.segment_time(i)[0])
            .collect();
        times.push(match plan.segments {
            0 => 0.0,
            n => {
                let [start, duration] = plan.segment_time(n - 1);
                start + duration
            }
        });
        let (mut lengths, mut pieces) = (Vec::new(), Vec::new());
        if matches!(plan.spacing, Spacing::ArcLength(_)) {
            let e = Evaluator::new(&plan);
            let mut s = 0.0;
            lengths.push(0.0);
            for seg in 0..plan.segments {
                let mut table = [0.0; PIECES + 1];
                for q in 0..PIECES {
                    let (a, b) = (q as f64 / PIECES as f64, (q + 1) as f64 / PIECES as f64);
                    table[q + 1] = table[q] + e.length_between(seg, a, b);
                }
                s += table[PIECES];
                lengths.push(s);
                pieces.push(table);
            }
        }
        Motion {
            plan,
            times,
            lengths,
            pieces,
        }
    }

    /// The time span `[t_0, t_1]`: first and last key, or `[0, segments]` without times.
    pub fn span(&self) -> [f64; 2] {
        [self.times[0], self.times[self.times.len() - 1]]
    }

    /// The segment's start times and the last one's end: the keys of the curve as drawn (for
    /// `ends: open` cardinal curves, the inner keys).
    pub fn keys(&self) -> &[f64] {
        &self.times
    }

    /// The arc length of the whole curve (arc-length spacing only; else `None`).
    pub fn length(&self) -> Option<f64> {
        self.lengths.last().copied()
    }

    /// The state at time `t` (see the module's rule; NaN is taken as the start).
    pub fn at(&self, t: f64) -> State {
        let n = self.plan.segments;
        let e = Evaluator::new(&self.plan);
        if n == 0 {
            let p = self.plan.control.first().copied().unwrap_or(DVec3::ZERO);
            return still(self.plan.origin + p, DVec3::ZERO);
        }
        let [t0, t1] = self.span();
        let inside = t >= t0 && t <= t1;
        let tc = if t > t1 {
            t1
        } else if t >= t0 {
            t
        } else {
            t0
        };
        let state = match self.plan.spacing {
            Spacing::Parameter => {
                // The segment holding tc: the last whose start is at or below it.
                let seg = self.times[1..n].partition_point(|x| *x <= tc);
                let [start, duration] = self.plan.segment_time(seg);
                let u = ((tc - start) / duration).clamp(0.0, 1.0);
                let pt = e.eval(seg, u);
                let (v, a) = match self.plan.timing {
                    Some(_) => (pt.d1 / duration, pt.d2 / (duration * duration)),
                    None => (pt.d1, pt.d2),
                };
                State {
                    position: self.plan.origin + pt.p,
                    velocity: v,
                    acceleration: a,
                    heading: v.normalize_or_zero(),
                }
            }
            Spacing::ArcLength(ease) => {
                let total = self.lengths[n];
                let span = t1 - t0;
                let x = (tc - t0) / span;
                let (f, df, ddf) = eased(ease, x);
                let target = total * f;
                let (seg, u) = if x <= 0.0 {
                    (0, 0.0)
                } else if x >= 1.0 {
                    (n - 1, 1.0)
                } else {
                    let seg = self.lengths[1..n].partition_point(|s| *s <= target);
                    (seg, self.solve_u(&e, seg, target - self.lengths[seg]))
                };
                let pt = e.eval(seg, u);
                let speed2 = pt.d1.length_squared();
                let tangent = pt.d1.normalize_or_zero();
                // ṡ and s̈ with respect to time.
                let (ds, dds) = (total * df / span, total * ddf / (span * span));
                let bend = if speed2 > 0.0 {
                    (pt.d2 - tangent * tangent.dot(pt.d2)) / speed2
                } else {
                    DVec3::ZERO
                };
                State {
                    position: self.plan.origin + pt.p,
                    velocity: tangent * ds,
                    acceleration: tangent * dds + bend * ds * ds,
                    heading: tangent,
                }
            }
        };
        if inside {
            state
        } else {
            still(state.position, state.heading)
        }
    }
}

impl Motion {
    /// `u` on segment `seg` where the arc length from the segment's start is `r`: the table's
    /// piece holding `r`, then the reference's safeguarded Newton within the piece.
    fn solve_u(&self, e: &Evaluator, seg: usize, r: f64) -> f64 {
        let table = &self.pieces[seg];
        let q = table[1..PIECES].partition_point(|s| *s <= r);
        let [u0, u1] = [q as f64, (q + 1) as f64].map(|x| x / PIECES as f64);
        e.solve_between(seg, r, (u0, table[q]), u1, |u| e.length_between(seg, u0, u))
    }
}

/// A mover at rest at `p`, facing `heading`.
fn still(p: DVec3, heading: DVec3) -> State {
    State {
        position: p,
        velocity: DVec3::ZERO,
        acceleration: DVec3::ZERO,
        heading,
    }
}

/// `ease(x)` and its first two derivatives.
fn eased(ease: Ease, x: f64) -> (f64, f64, f64) {
    match ease {
        Ease::Linear => (x, 1.0, 0.0),
        Ease::InOut => (ease.apply(x), 6.0 * x * (1.0 - x), 6.0 - 12.0 * x),
    }
}

/// The state of `curve` at time `t` (builds a [`Motion`]; keep one to evaluate many times).
pub fn at(curve: &Curve, t: f64) -> State {
    Motion::new(curve).at(t)
}
