//! Where a plan's vertices lie: uniform `u = k/S`, one vertex per frame of `frame_step`
//! (spread over the segments by their times, or over arc length), or adaptive, each segment's
//! count from Wang's formula (and its rational bound), with the power and Bézier coefficients
//! it reads.

use crate::kind::Basis;
use glam::DVec3;

/// Sample positions of one segment when they are not `k/S` (frame sampling). With arc-length
/// spacing `u0` and `du` are fractions of the curve's time span instead (the planner shares the
/// frames out among the segments).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SegmentSamples {
    /// Index of the segment's first vertex within the curve.
    pub first: u32,
    /// Number of vertices on this segment.
    pub count: u32,
    /// `u` of the first vertex.
    pub u0: f64,
    /// Step of `u` between vertices.
    pub du: f64,
}

/// Where a plan's vertices lie.
#[derive(Debug, Clone, PartialEq)]
pub enum Samples {
    /// `u = k/S` on every segment, `k = 0 … S−1`, plus `u = 1` on the last.
    Uniform(u32),
    /// Explicit per-segment sample positions (one vertex per frame of `frame_step`).
    Frames(Vec<SegmentSamples>),
    /// `u = k/n_i` with `n_i` from Wang's formula for this tolerance (scene units); the counts as
    /// computed in f64 (the GPU computes its own in f32, which may differ by one).
    Adaptive {
        /// Tolerance in scene units.
        tolerance: f64,
        /// Samples of each segment.
        counts: Vec<u32>,
    },
}

/// Samples Wang's formula asks of a cubic segment with power coefficients `a` for distance
/// `tol`: its Bézier points have second differences `a₂/3` and `a₂/3 + a₃`, so with
/// `M = max(|a₂|/3, |a₂/3 + a₃|)`, `n = ⌈√(3·2/8 · M / tol)⌉ = ⌈√(0.75·M/tol)⌉`, clamped to
/// `1 ..= MAX_SAMPLES`. Polylines through `u = k/n` then stay within `tol` of the curve.
pub fn wang_samples(a: [DVec3; 4], tol: f64) -> u32 {
    let m = (a[2] / 3.0).length().max((a[2] / 3.0 + a[3]).length());
    let n = (0.75 * m / tol).sqrt().ceil();
    if n.is_nan() {
        return 1;
    }
    n.clamp(1.0, crate::scene::MAX_SAMPLES as f64) as u32
}

/// Samples a rational cubic segment asks for distance `tol`, with `a` the power coefficients
/// of its numerator `N` and `w` those of its denominator.
///
/// The segment's Bézier points `(b_j, ω_j)` (homogeneous, `ω_j > 0`) give, with `c = b_0/ω_0`,
/// `R = max_j |b_j/ω_j − c|` (the curve stays in the hull, so `|f − c| ≤ R`), `ω = min_j ω_j`
/// (`w ≥ ω`) and the Bézier derivative bounds `|Ñ′| ≤ 3·max|Δ(b_j − ω_j c)|`,
/// `|Ñ″| ≤ 6·max|Δ²(b_j − ω_j c)|`, `|w′| ≤ 3·max|Δω_j|`, `|w″| ≤ 6·max|Δ²ω_j|` (`Ñ` the
/// numerator of `f − c`): by the quotient rule `|f′| ≤ D₁ = (|Ñ′| + |w′|R)/ω` and
/// `|f″| ≤ D₂ = (|Ñ″| + 2|w′|D₁ + |w″|R)/ω`. A polyline through `u = k/n` is within
/// `|f″|/(8n²)` of the curve, so `n = ⌈√(D₂/(8·tol))⌉`, clamped to `1 ..= MAX_SAMPLES`.
/// With equal weights this is Wang's formula ([`wang_samples`]).
pub fn rational_samples(a: [DVec3; 4], w: [f64; 4], tol: f64) -> u32 {
    let b = bezier_of(a);
    let o = bezier_of(w.map(DVec3::splat)).map(|v| v.x);
    let c = b[0] / o[0];
    let n: [DVec3; 4] = std::array::from_fn(|j| b[j] - o[j] * c);
    let r = (0..4)
        .map(|j| (b[j] / o[j] - c).length())
        .fold(0.0, f64::max);
    let low = o.iter().fold(f64::MAX, |m, x| m.min(*x));
    let n1 = 3.0
        * (0..3)
            .map(|j| (n[j + 1] - n[j]).length())
            .fold(0.0, f64::max);
    let n2 = 6.0
        * (0..2)
            .map(|j| (n[j + 2] - 2.0 * n[j + 1] + n[j]).length())
            .fold(0.0, f64::max);
    let w1 = 3.0 * (0..3).map(|j| (o[j + 1] - o[j]).abs()).fold(0.0, f64::max);
    let w2 = 6.0
        * (0..2)
            .map(|j| (o[j + 2] - 2.0 * o[j + 1] + o[j]).abs())
            .fold(0.0, f64::max);
    let d1 = (n1 + w1 * r) / low;
    let d2 = (n2 + 2.0 * w1 * d1 + w2 * r) / low;
    let n = (d2 / (8.0 * tol)).sqrt().ceil();
    if n.is_nan() {
        return 1;
    }
    n.clamp(1.0, crate::scene::MAX_SAMPLES as f64) as u32
}

/// Bézier points of the cubic with power coefficients `a`:
/// `(a₀, a₀ + a₁/3, a₀ + (2a₁ + a₂)/3, a₀ + a₁ + a₂ + a₃)`.
pub fn bezier_of(a: [DVec3; 4]) -> [DVec3; 4] {
    [
        a[0],
        a[0] + a[1] / 3.0,
        a[0] + (2.0 * a[1] + a[2]) / 3.0,
        a[0] + a[1] + a[2] + a[3],
    ]
}

/// Power-basis coefficients `a_k = Σ_j B[k][j] w_j` of the denominator of segment `seg` of a
/// rational form.
pub fn weight_coefficients(basis: &Basis, stride: usize, weights: &[f64], seg: usize) -> [f64; 4] {
    let g = |j: usize| weights.get(seg * stride + j).copied().unwrap_or(0.0);
    std::array::from_fn(|k| (0..4).map(|j| basis[k][j] * g(j)).sum())
}

/// Power-basis coefficients `a_k = Σ_j B[k][j] G_j` of segment `seg` of a cubic form.
pub fn coefficients(basis: &Basis, stride: usize, control: &[DVec3], seg: usize) -> [DVec3; 4] {
    let g = |j: usize| {
        control
            .get(seg * stride + j)
            .copied()
            .unwrap_or(DVec3::ZERO)
    };
    std::array::from_fn(|k| (0..4).map(|j| basis[k][j] * g(j)).sum())
}

/// The per-segment `(first vertex, count, u0, du)` of frame sampling every `step` from the first
/// segment's start to the last segment's end (inclusive when it falls on a frame).
pub(super) fn frames(timing: &[[f64; 2]], step: f64) -> (Vec<SegmentSamples>, usize) {
    let t0 = timing[0][0];
    let last = timing[timing.len() - 1];
    let t_end = last[0] + last[1];
    // Relative slack so that an end exactly on a frame counts despite rounding.
    let frames_total = ((t_end - t0) / step * (1.0 + 1e-12)).floor() as usize + 1;
    let mut out = Vec::with_capacity(timing.len());
    let mut k = 0usize;
    for (i, [start, dur]) in timing.iter().enumerate() {
        let first = k;
        let end = start + dur;
        let is_last = i + 1 == timing.len();
        while k < frames_total {
            let t = t0 + k as f64 * step;
            if t < end || is_last {
                k += 1;
            } else {
                break;
            }
        }
        let t_first = t0 + first as f64 * step;
        out.push(SegmentSamples {
            first: first as u32,
            count: (k - first) as u32,
            u0: ((t_first - start) / dur).max(0.0),
            du: step / dur,
        });
    }
    (out, frames_total)
}

/// Frame sampling with arc-length spacing: the `F = ⌊T/Δ⌋ + 1` frames of the time span `T`,
/// vertex `j` at the fraction `x_j = j·Δ/T` of the span (so at arc length `L·ease(x_j)`, where
/// the mover is at frame `j`), shared out evenly among the segments' records (each vertex
/// finds its own segment): record `i` holds vertices `⌊F·i/n⌋ …` with `u0 = x` of the first and
/// `du = Δ/T`.
pub(super) fn arc_frames(timing: &[[f64; 2]], step: f64) -> (Vec<SegmentSamples>, usize) {
    let (_, total) = frames(timing, step);
    let last = timing[timing.len() - 1];
    let span = last[0] + last[1] - timing[0][0];
    let n = timing.len();
    let records = (0..n)
        .map(|i| {
            let (first, end) = (total * i / n, total * (i + 1) / n);
            SegmentSamples {
                first: first as u32,
                count: (end - first) as u32,
                u0: first as f64 * step / span,
                du: step / span,
            }
        })
        .collect();
    (records, total)
}
