//! Lowering a validated [`Curve`] to what an evaluator needs: a [`Form`] (basis matrix and window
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

use crate::kind::{control_array, window_points, Basis, Ends, KindName, HERMITE};
pub use crate::kind::{knot_segment, knot_spacings, MIN_CHORD};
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

/// Chebyshev coefficients of every span of a Lagrange curve (`points` at `x_j = j/(n−1)`,
/// barycentric `weights`), written into `out`, `2n − 1` per span: first the span's polynomial
/// `q(u) = p((span + u)/(n−1))`, of degree `n − 1`, as
/// `q(u) = Σ_{k<n} c_k T_k(2u − 1)` with `c_k = (2 − δ_k0)/n · Σ_j q(u_j) cos(k θ_j)`, where
/// `θ_j = π(j + ½)/n` and `u_j = (1 + cos θ_j)/2` are the n Chebyshev points of the span
/// (exact for a polynomial of this degree); then its derivative `dq/du = Σ_{k<n−1} c′_k T_k`,
/// from `c′_{k−1} = c′_{k+1} + 2k·c_k` (halved at `k = 0`, doubled for `d/du = 2·d/dt`).
/// Computed in f64 from the barycentric form, whose conditioning f64 absorbs; the GPU then
/// evaluates the short, well-conditioned series by Clenshaw's recurrence, with no division
/// and one pass over the coefficients.
pub fn lagrange_chebyshev(points: &[DVec3], weights: &[f64], out: &mut [DVec3]) {
    let n = points.len();
    let m = (n - 1) as f64;
    let theta = |j: usize| std::f64::consts::PI * (j as f64 + 0.5) / n as f64;
    // cos(k θ_j), row k.
    let cosines: Vec<f64> = (0..n * n)
        .map(|i| ((i / n) as f64 * theta(i % n)).cos())
        .collect();
    let nodes: Vec<f64> = (0..n).map(|j| 0.5 * (1.0 + theta(j).cos())).collect();
    let mut values = vec![DVec3::ZERO; n];
    for (span, out) in out.chunks_mut(2 * n - 1).enumerate().take(n - 1) {
        for (v, u) in values.iter_mut().zip(&nodes) {
            // x − x_i = (span − i + u)/(n − 1), never zero: 0 < u < 1.
            let (mut num, mut den) = (DVec3::ZERO, 0.0);
            for (i, (p, w)) in points.iter().zip(weights).enumerate() {
                let c = w * m / (span as f64 - i as f64 + u);
                num += c * *p;
                den += c;
            }
            *v = num / den;
        }
        let (c, d) = out.split_at_mut(n);
        for (k, (c, row)) in c.iter_mut().zip(cosines.chunks(n)).enumerate() {
            let sum: DVec3 = values.iter().zip(row).map(|(v, cos)| *cos * *v).sum();
            *c = sum * if k == 0 { 1.0 } else { 2.0 } / n as f64;
        }
        // c′_{k−1} = c′_{k+1} + 2k·c_k, from the top (c′_{n−1} = c′_n = 0).
        let d = &mut d[..n - 1];
        let (mut above, mut top) = (DVec3::ZERO, DVec3::ZERO);
        for k in (1..n).rev() {
            let next = top + 2.0 * k as f64 * c[k];
            d[k - 1] = next;
            (top, above) = (above, next);
        }
        d[0] *= 0.5;
        d.iter_mut().for_each(|v| *v *= 2.0);
    }
}

/// Control values the GPU holds for `plan`: its control array, or for a Lagrange curve each
/// span's Chebyshev coefficients and those of its derivative ([`lagrange_chebyshev`]).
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

/// Solves the tridiagonal system `sub_i x_{i−1} + diag_i x_i + sup_i x_{i+1} = rhs_i` (Thomas).
fn solve_tridiagonal(sub: &[f64], diag: &[f64], sup: &[f64], rhs: &[DVec3]) -> Vec<DVec3> {
    let n = diag.len();
    let mut c = vec![0.0; n];
    let mut d = vec![DVec3::ZERO; n];
    for i in 0..n {
        let denom = diag[i] - if i > 0 { sub[i] * c[i - 1] } else { 0.0 };
        c[i] = sup[i] / denom;
        d[i] = (rhs[i]
            - if i > 0 {
                sub[i] * d[i - 1]
            } else {
                DVec3::ZERO
            })
            / denom;
    }
    for i in (0..n.saturating_sub(1)).rev() {
        d[i] = d[i] - c[i] * d[i + 1];
    }
    d
}

/// Solves the cyclic tridiagonal system (corners `sub_0` at column n−1, `sup_{n−1}` at column 0)
/// by Sherman–Morrison on top of [`solve_tridiagonal`].
fn solve_cyclic(sub: &[f64], diag: &[f64], sup: &[f64], rhs: &[DVec3]) -> Vec<DVec3> {
    let n = diag.len();
    let (beta, alpha) = (sub[0], sup[n - 1]);
    let gamma = -diag[0];
    let mut bb = diag.to_vec();
    bb[0] -= gamma;
    bb[n - 1] -= alpha * beta / gamma;
    let x = solve_tridiagonal(sub, &bb, sup, rhs);
    let mut u = vec![DVec3::ZERO; n];
    u[0] = DVec3::splat(gamma);
    u[n - 1] = DVec3::splat(alpha);
    let z = solve_tridiagonal(sub, &bb, sup, &u);
    // Every component of z is the same scalar solve.
    let fact = (x[0] + beta * x[n - 1] / gamma) / (1.0 + z[0].x + beta * z[n - 1].x / gamma);
    x.iter().zip(&z).map(|(xi, zi)| *xi - fact * zi.x).collect()
}

/// Velocities `v_i = f′(τ_i)` of the C² cubic spline through `p` at knots `tau`.
///
/// Interior rows: `h_i v_{i−1} + 2(h_{i−1}+h_i) v_i + h_{i−1} v_{i+1} =
/// 3[h_{i−1}(p_{i+1}−p_i)/h_i + h_i(p_i−p_{i−1})/h_{i−1}]` with `h_i = τ_{i+1} − τ_i`
/// (continuity of f″ at each joint). Ends: natural `2v_0 + v_1 = 3(p_1−p_0)/h_0` (f″ = 0),
/// clamped `v_0`, `v_{n−1}` given, closed: the rows wrap (`tau` has n+1 knots).
pub fn natural_velocities(p: &[DVec3], tau: &[f64], ends: Ends, clamp: [DVec3; 2]) -> Vec<DVec3> {
    let n = p.len();
    let closed = ends == Ends::Closed;
    let h: Vec<f64> = tau.windows(2).map(|w| w[1] - w[0]).collect();
    let (mut sub, mut diag, mut sup, mut rhs) = (
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
        vec![DVec3::ZERO; n],
    );
    for i in 0..n {
        let interior = closed || (i > 0 && i + 1 < n);
        if interior {
            let (im, ip) = ((i + n - 1) % n, (i + 1) % n);
            let (h0, h1) = (h[(i + h.len() - 1) % h.len()], h[i % h.len()]);
            sub[i] = h1;
            diag[i] = 2.0 * (h0 + h1);
            sup[i] = h0;
            rhs[i] = 3.0 * (h0 * (p[ip] - p[i]) / h1 + h1 * (p[i] - p[im]) / h0);
            continue;
        }
        match (ends, i == 0) {
            (Ends::Clamped, first) => {
                diag[i] = 1.0;
                rhs[i] = if first { clamp[0] } else { clamp[1] };
            }
            (_, true) => {
                diag[0] = 2.0;
                sup[0] = 1.0;
                rhs[0] = 3.0 * (p[1] - p[0]) / h[0];
            }
            (_, false) => {
                sub[i] = 1.0;
                diag[i] = 2.0;
                rhs[i] = 3.0 * (p[i] - p[i - 1]) / h[i - 1];
            }
        }
    }
    if closed {
        solve_cyclic(&sub, &diag, &sup, &rhs)
    } else {
        solve_tridiagonal(&sub, &diag, &sup, &rhs)
    }
}

/// Barycentric weights `(−1)^j C(n−1, j)`, divided by the largest so that they stay near 1.
pub fn lagrange_weights(n: usize) -> Vec<f64> {
    let mut w = Vec::with_capacity(n);
    let mut c = 1.0f64;
    for j in 0..n {
        w.push(if j % 2 == 0 { c } else { -c });
        c = c * (n - 1 - j) as f64 / (j + 1) as f64;
    }
    let max = w.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    w.iter().map(|x| x / max).collect()
}

/// The per-segment `(first vertex, count, u0, du)` of frame sampling every `step` from the first
/// segment's start to the last segment's end (inclusive when it falls on a frame).
fn frames(timing: &[[f64; 2]], step: f64) -> (Vec<SegmentSamples>, usize) {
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
fn arc_frames(timing: &[[f64; 2]], step: f64) -> (Vec<SegmentSamples>, usize) {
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
