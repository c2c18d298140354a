//! One plan's vertices: its samples placed by parameter, adaptive counts or frames, or by arc
//! length through per-segment length tables (the reference's fine pieces, or the compute
//! shader's 16).

use super::reference::Evaluator;
use crate::layout::{Extra, Vertex};
use crate::lower::{Plan, Samples};
use crate::scene::Spacing;
use crate::vertex::{Options, Tessellation};
use std::ops::Range;

/// Writes one vertex (and its derivatives) of segment `seg` at `u`.
pub(super) fn push(
    plan: &Plan,
    e: &Evaluator,
    seg: usize,
    u: f64,
    s: f64,
    out: &mut Tessellation,
    opt: Options,
) {
    let pt = e.eval(seg, u);
    let [start, duration] = plan.segment_time(seg);
    let (d1, d2) = match plan.timing {
        Some(_) => (pt.d1 / duration, pt.d2 / (duration * duration)),
        None => (pt.d1, pt.d2),
    };
    out.vertices.push(Vertex {
        position: pt.p.as_vec3().into(),
        param: (start + u * duration) as f32,
    });
    if opt.extras {
        out.extras.push(Extra {
            velocity: d1.as_vec3().into(),
            s: s as f32,
            acceleration: d2.as_vec3().into(),
            _pad: 0.0,
        });
    }
}

/// Tessellates one plan, appending to `out`.
pub fn tessellate_plan(plan: &Plan, out: &mut Tessellation, opt: Options) {
    tessellate_plan_by(plan, out, opt, ArcRule::Reference);
}

/// How the `s` column is integrated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum ArcRule {
    /// 5-point Gauss-Legendre on pieces of at most 1/256 of a segment (the reference).
    Reference,
    /// The compute shader's rule in f64: per segment a table of 16 pieces, each two 5-point
    /// Gauss-Legendre halves; `s(u)` = the table at the piece below `u` plus the quadrature
    /// from there (none at the table's nodes).
    Tables,
}

pub(super) const TABLE_PIECES: usize = crate::lower::LENGTH_PIECES as usize;

pub(super) fn tessellate_plan_by(plan: &Plan, out: &mut Tessellation, opt: Options, rule: ArcRule) {
    let e = Evaluator::new(plan);
    let lengths = Lengths::of(plan, &e, opt, rule, 1);
    tessellate_units(plan, &e, &lengths, opt, 0..units(plan), out);
}

/// A curve's arc length by segment: with the tables rule, each segment's table of the length
/// at the end of each of its pieces; and the length at each segment's start (one more: the
/// curve's length). Empty when neither the `s` column nor arc-length spacing asks for it.
#[derive(Debug, Default)]
pub(super) struct Lengths {
    tables: Vec<[f64; TABLE_PIECES]>,
    starts: Vec<f64>,
}

impl Lengths {
    /// The tables of `plan`'s segments on `threads` threads (in runs of consecutive segments,
    /// the same values as on one), then their running sum.
    pub(super) fn of(
        plan: &Plan,
        e: &Evaluator,
        opt: Options,
        rule: ArcRule,
        threads: usize,
    ) -> Lengths {
        let want_lengths = opt.extras || matches!(plan.spacing, Spacing::ArcLength(_));
        if !want_lengths {
            return Lengths::default();
        }
        let table = |seg: usize| {
            let velocity = e.velocity(seg);
            let mut t = [0.0; TABLE_PIECES];
            let mut acc = 0.0;
            for (q, v) in t.iter_mut().enumerate() {
                let n = TABLE_PIECES as f64;
                acc += velocity.halves(q as f64 / n, (q + 1) as f64 / n);
                *v = acc;
            }
            t
        };
        let tables: Vec<[f64; TABLE_PIECES]> = match (rule, threads) {
            (ArcRule::Tables, 0 | 1) => (0..plan.segments).map(table).collect(),
            (ArcRule::Tables, _) => {
                let runs = crate::parallel::runs(plan.segments, threads, 1);
                crate::parallel::run_jobs(runs, |r| r.map(table).collect::<Vec<_>>()).concat()
            }
            (ArcRule::Reference, _) => Vec::new(),
        };
        let mut starts = Vec::with_capacity(plan.segments + 1);
        let mut s = 0.0;
        for seg in 0..plan.segments {
            starts.push(s);
            s += match tables.get(seg) {
                Some(t) => t[TABLE_PIECES - 1],
                None => e.length_to(seg, 1.0),
            };
        }
        starts.push(s);
        Lengths { tables, starts }
    }
}

/// The units a curve's vertices are written by: its vertices one by one with arc-length
/// spacing (each placed at its share of the whole length), else its segments.
pub(super) fn units(plan: &Plan) -> usize {
    match (&plan.samples, plan.spacing) {
        (Samples::Uniform(_) | Samples::Frames(_), Spacing::ArcLength(_)) => plan.vertex_count,
        _ => plan.segments,
    }
}

/// Vertices that unit `i` of [`units`] writes.
pub(super) fn unit_vertices(plan: &Plan, i: usize) -> usize {
    let last = usize::from(i + 1 == plan.segments);
    match (&plan.samples, plan.spacing) {
        (Samples::Uniform(_) | Samples::Frames(_), Spacing::ArcLength(_)) => 1,
        (Samples::Uniform(s), _) => *s as usize + last,
        (Samples::Adaptive { counts, .. }, _) => counts[i] as usize + last,
        (Samples::Frames(f), _) => f[i].count as usize,
    }
}

/// Writes the vertices of units `range` ([`units`]) of `plan` to `out`: the whole curve's
/// vertices when the range covers every unit, and the same vertices, cut at unit boundaries,
/// when consecutive ranges do.
pub(super) fn tessellate_units(
    plan: &Plan,
    e: &Evaluator,
    lengths: &Lengths,
    opt: Options,
    range: Range<usize>,
    out: &mut Tessellation,
) {
    let (tables, starts) = (&lengths.tables, &lengths.starts);
    // Reference rule: samples come in order along each segment, so each one's arc length extends
    // the previous one's by the quadrature over the gap.
    let mut last = (usize::MAX, 0.0f64, 0.0f64);
    // The last segment's velocity, formed once for its vertices.
    let mut velocity = (usize::MAX, e.velocity(0));
    let mut arc = |seg: usize, u: f64| {
        if !opt.extras {
            return 0.0;
        }
        if let Some(t) = tables.get(seg) {
            if u >= 1.0 {
                return starts[seg] + t[TABLE_PIECES - 1];
            }
            let q = ((u * TABLE_PIECES as f64) as usize).min(TABLE_PIECES - 1);
            let node = q as f64 / TABLE_PIECES as f64;
            let below = if q > 0 { t[q - 1] } else { 0.0 };
            let rest = if u > node {
                if velocity.0 != seg {
                    velocity = (seg, e.velocity(seg));
                }
                velocity.1.halves(node, u)
            } else {
                0.0
            };
            return starts[seg] + below + rest;
        }
        let (from, s0) = match last {
            (s, lu, ls) if s == seg && u >= lu => (lu, ls),
            _ => (0.0, 0.0),
        };
        let s = s0 + e.length_between(seg, from, u);
        last = (seg, u, s);
        starts[seg] + s
    };
    match (&plan.samples, plan.spacing) {
        (Samples::Uniform(_) | Samples::Frames(_), Spacing::ArcLength(ease)) => {
            let total = starts[plan.segments];
            let n = plan.vertex_count;
            // Vertex j's fraction of the (eased) length: j/(n−1), or with frames j·Δ/T.
            let fractions: Vec<f64> = match &plan.samples {
                Samples::Frames(f) => {
                    // The frames' records before the range are skipped whole.
                    let mut x = Vec::with_capacity(range.len());
                    let mut j = 0;
                    for r in f {
                        let count = r.count as usize;
                        if j >= range.end {
                            break;
                        }
                        if j + count > range.start {
                            for k in 0..count {
                                if range.contains(&(j + k)) {
                                    x.push((r.u0 + k as f64 * r.du).min(1.0));
                                }
                            }
                        }
                        j += count;
                    }
                    x
                }
                _ => range.map(|j| j as f64 / (n - 1) as f64).collect(),
            };
            for x in fractions {
                let target = total * ease.apply(x);
                let (seg, u) = if x <= 0.0 {
                    (0, 0.0)
                } else if x >= 1.0 {
                    (plan.segments - 1, 1.0)
                } else {
                    // The segment holding `target`: the last whose start is at or below it.
                    let seg = starts[1..plan.segments].partition_point(|x| *x <= target);
                    let r = target - starts[seg];
                    let u = match tables.get(seg) {
                        // The table piece holding r, then Newton on that piece alone.
                        Some(t) => {
                            let q = t.partition_point(|x| *x < r).min(TABLE_PIECES - 1);
                            let n = TABLE_PIECES as f64;
                            let (u0, s0) = (q as f64 / n, if q > 0 { t[q - 1] } else { 0.0 });
                            let velocity = e.velocity(seg);
                            e.solve_between(seg, r, (u0, s0), (q + 1) as f64 / n, |u| {
                                velocity.halves(u0, u)
                            })
                        }
                        None => e.solve_u(seg, r),
                    };
                    (seg, u)
                };
                push(plan, e, seg, u, target, out, opt);
            }
        }
        (Samples::Uniform(samples), Spacing::Parameter) => {
            let s = *samples as usize;
            for seg in range {
                let last = seg + 1 == plan.segments;
                for k in 0..s + usize::from(last) {
                    let u = k as f64 / s as f64;
                    push(plan, e, seg, u, arc(seg, u), out, opt);
                }
            }
        }
        (Samples::Adaptive { counts, .. }, _) => {
            for seg in range {
                let n = counts[seg];
                let last = seg + 1 == plan.segments;
                for k in 0..n as usize + usize::from(last) {
                    let u = k as f64 / n as f64;
                    push(plan, e, seg, u, arc(seg, u), out, opt);
                }
            }
        }
        (Samples::Frames(frames), _) => {
            for seg in range {
                let f = &frames[seg];
                for k in 0..f.count {
                    let u = f.u0 + k as f64 * f.du;
                    push(plan, e, seg, u, arc(seg, u), out, opt);
                }
            }
        }
    }
}
