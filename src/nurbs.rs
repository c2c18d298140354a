//! Non-uniform rational B-splines: a knot vector, a degree and (optionally) weights, and each
//! non-empty knot span of the curve as one rational cubic Bézier segment.
//!
//! A NURBS curve of degree `k` with control points `P_i`, weights `w_i > 0` and knots `τ_j` is
//!
//! ```text
//! f(t) = Σ_i w_i N_{i,k}(t) P_i / Σ_i w_i N_{i,k}(t),   t ∈ [τ_k, τ_m]   (m control points)
//! ```
//!
//! with the B-spline blending functions of Cox–de Boor,
//! `N_{i,0} = [τ_i ≤ t < τ_{i+1}]`,
//! `N_{i,r} = (t − τ_i)/(τ_{i+r} − τ_i)·N_{i,r−1} + (τ_{i+r+1} − t)/(τ_{i+r+1} − τ_{i+1})·N_{i+1,r−1}`.
//! On a span `[τ_j, τ_{j+1})` it is one rational polynomial of degree `k`. Its Bézier points
//! in homogeneous coordinates `(w·P, w)` are the blossom values
//! `b_r = F(τ_j, …, τ_j, τ_{j+1}, …, τ_{j+1})` (`k − r` and `r` copies), computed by de Boor's
//! algorithm with a different argument at each level ([`spans`]); degrees 1 and 2 are then
//! raised to cubics, so that every span is the segment `f(u) = N(u)/w(u)`,
//! `[N; w](u) = [1 u u² u³]·B_Bézier·G` with `u = (t − τ_j)/(τ_{j+1} − τ_j)`.
//! Degrees above 3 would need wider geometry vectors than the cubic segments have.

use glam::{DVec3, DVec4};

/// The highest degree: every segment is a cubic.
pub const MAX_DEGREE: usize = 3;

/// Largest ratio of the largest weight to the smallest: the GPU divides by `w(u)` in f32.
pub const MAX_WEIGHT_RATIO: f64 = 1e6;

/// The knots and weights of a validated NURBS curve (its points are the curve's `points`,
/// unweighted).
#[derive(Debug, Clone, PartialEq)]
pub struct Nurbs {
    /// Degree `k`, 1 to [`MAX_DEGREE`].
    pub degree: usize,
    /// Open curves: the full knot vector, `n + k + 1` values (scipy's convention). Closed
    /// curves: the `n + 1` knots `t_0 ≤ … ≤ t_n` of one period `t_n − t_0`.
    pub knots: Vec<f64>,
    /// One weight per point, or `None` for a non-rational B-spline.
    pub weights: Option<Vec<f64>>,
}

/// One non-empty knot span as a rational cubic Bézier segment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Span {
    /// `τ_j`, the knot at the span's start.
    pub start: f64,
    /// `τ_{j+1} − τ_j > 0`.
    pub duration: f64,
    /// Homogeneous Bézier points `(w·P, w)`, scaled so that the largest `w` is 1.
    pub bezier: [DVec4; 4],
}

impl Nurbs {
    /// The clamped uniform B-spline of `n` points (degree `min(n − 1, 3)`, no weights): what
    /// [`crate::Curve::new`] gives a `nurbs` curve.
    pub fn clamped(n: usize) -> Nurbs {
        let degree = n.saturating_sub(1).clamp(1, MAX_DEGREE);
        Nurbs {
            degree,
            knots: clamped_uniform(n.max(degree + 1), degree),
            weights: None,
        }
    }

    /// The knot vector the spans are taken from and the number of control points `m` it
    /// serves: open curves their knots and `n`; closed ones the periodic extension
    /// `τ_{k+i} = t_{i mod n} + P·⌊i/n⌋` for `i = −k … n + k`, over the `m = n + k` points
    /// `P_0 … P_{n−1}, P_0 … P_{k−1}`.
    pub fn full_knots(&self, n: usize, closed: bool) -> Vec<f64> {
        if !closed {
            return self.knots.clone();
        }
        let k = self.degree as i64;
        let period = self.knots[n] - self.knots[0];
        let n = n as i64;
        (-k..=n + k)
            .map(|i| {
                let wraps = i.div_euclid(n);
                self.knots[i.rem_euclid(n) as usize] + period * wraps as f64
            })
            .collect()
    }

    /// The curve's domain `[τ_k, τ_m]` as (start, length).
    pub fn domain(&self, n: usize, closed: bool) -> (f64, f64) {
        let t = self.full_knots(n, closed);
        let m = if closed { n + self.degree } else { n };
        (t[self.degree], t[m] - t[self.degree])
    }

    /// The longest span of the domain.
    pub fn longest_span(&self, n: usize, closed: bool) -> f64 {
        let t = self.full_knots(n, closed);
        let m = if closed { n + self.degree } else { n };
        t[self.degree..=m]
            .windows(2)
            .map(|w| w[1] - w[0])
            .fold(0.0, f64::max)
    }

    /// Number of non-empty spans of the curve's domain `[τ_k, τ_m]`: its segments.
    pub fn span_count(&self, n: usize, closed: bool) -> usize {
        let t = self.full_knots(n, closed);
        let m = if closed { n + self.degree } else { n };
        (self.degree..m).filter(|&j| t[j + 1] > t[j]).count()
    }
}

/// The homogeneous control values `(w_i·P_i, w_i)` of a curve (wrapped for closed curves).
fn homogeneous(nurbs: &Nurbs, points: &[DVec3], closed: bool) -> Vec<DVec4> {
    let n = points.len();
    let m = if closed { n + nurbs.degree } else { n };
    (0..m)
        .map(|i| {
            let w = nurbs.weights.as_ref().map_or(1.0, |w| w[i % n]);
            (points[i % n] * w).extend(w)
        })
        .collect()
}

/// The blossom `F(x_1, …, x_k)` of span `j` (`τ_j < τ_{j+1}`): de Boor's algorithm on the
/// control values `q_{j−k} … q_j`, level `r` interpolating at `x_r`:
/// `d_i ← (1 − α) d_{i−1} + α d_i`, `α = (x_r − τ_i)/(τ_{i+k+1−r} − τ_i)`, `i = j … j−k+r`.
fn blossom(q: &[DVec4], t: &[f64], k: usize, j: usize, x: &[f64]) -> DVec4 {
    let mut d = [DVec4::ZERO; MAX_DEGREE + 1];
    d[..=k].copy_from_slice(&q[j - k..=j]);
    for (r, &xr) in x.iter().enumerate().map(|(r, x)| (r + 1, x)) {
        for s in (r..=k).rev() {
            let i = j - k + s;
            let alpha = (xr - t[i]) / (t[i + k + 1 - r] - t[i]);
            d[s] = (1.0 - alpha) * d[s - 1] + alpha * d[s];
        }
    }
    d[k]
}

/// Bézier points of degree `k` raised to a cubic's: `(b_0, (2b_0 + b_1)/3, (b_0 + 2b_1)/3, b_1)`
/// for a line, `(b_0, (b_0 + 2b_1)/3, (2b_1 + b_2)/3, b_2)` for a parabola.
fn to_cubic(b: &[DVec4]) -> [DVec4; 4] {
    match b.len() {
        2 => [
            b[0],
            (2.0 * b[0] + b[1]) / 3.0,
            (b[0] + 2.0 * b[1]) / 3.0,
            b[1],
        ],
        3 => [
            b[0],
            (b[0] + 2.0 * b[1]) / 3.0,
            (2.0 * b[1] + b[2]) / 3.0,
            b[2],
        ],
        _ => [b[0], b[1], b[2], b[3]],
    }
}

/// The curve's non-empty spans, in order, each as a homogeneous cubic Bézier segment whose
/// largest weight is 1 (the same curve: `N/w` is unchanged by scaling both).
pub fn spans(nurbs: &Nurbs, points: &[DVec3], closed: bool) -> Vec<Span> {
    let n = points.len();
    let k = nurbs.degree;
    let t = nurbs.full_knots(n, closed);
    let q = homogeneous(nurbs, points, closed);
    let m = q.len();
    let mut out = Vec::with_capacity(m - k);
    let mut x = [0.0; MAX_DEGREE];
    for j in k..m {
        let (a, b) = (t[j], t[j + 1]);
        if b <= a {
            continue;
        }
        let mut pts = [DVec4::ZERO; MAX_DEGREE + 1];
        for (r, p) in pts.iter_mut().enumerate().take(k + 1) {
            for (s, xs) in x.iter_mut().enumerate().take(k) {
                *xs = if s < k - r { a } else { b };
            }
            *p = blossom(&q, &t, k, j, &x[..k]);
        }
        let bezier = to_cubic(&pts[..=k]);
        let top = bezier.iter().fold(0.0f64, |m, p| m.max(p.w));
        out.push(Span {
            start: a,
            duration: b - a,
            bezier: bezier.map(|p| p / top),
        });
    }
    out
}

/// The values `N_{i,k}(x)` of every blending function of a knot vector `t` (Cox–de Boor, with
/// `0/0 = 0`), also outside the domain: the degree-0 function of the span holding `x`
/// (`τ_j ≤ x < τ_{j+1}`; at the domain's end `τ_m` its last span, beyond the last knot the last
/// non-empty one) raised `k` times.
pub fn basis_functions(t: &[f64], k: usize, x: f64) -> Vec<f64> {
    let count = t.len() - k - 1;
    let non_empty = |j: &usize| t[j + 1] > t[*j];
    let last = (0..t.len() - 1).rev().find(non_empty).unwrap_or(0);
    let j = if x == t[count] {
        // The domain's end: its last span (the left limit), so that they sum to one there.
        (k..count).rev().find(non_empty).unwrap_or(last)
    } else {
        (0..t.len() - 1)
            .find(|&j| t[j] <= x && x < t[j + 1])
            .unwrap_or(last)
    };
    let mut n = vec![0.0; t.len() - 1];
    n[j] = 1.0;
    for r in 1..=k {
        for i in 0..t.len() - 1 - r {
            let left = if t[i + r] > t[i] {
                (x - t[i]) / (t[i + r] - t[i]) * n[i]
            } else {
                0.0
            };
            let right = if t[i + r + 1] > t[i + 1] {
                (t[i + r + 1] - x) / (t[i + r + 1] - t[i + 1]) * n[i + 1]
            } else {
                0.0
            };
            n[i] = left + right;
        }
    }
    n.truncate(count);
    n
}

/// The clamped uniform knot vector of `n` points of degree `k` (the default of open curves):
/// `k + 1` zeros, `1 … n − k − 1`, `k + 1` copies of `n − k`.
pub fn clamped_uniform(n: usize, k: usize) -> Vec<f64> {
    (0..n + k + 1)
        .map(|i| i.saturating_sub(k).min(n - k) as f64)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The blending functions sum to one inside the domain (partition of unity), on clamped,
    /// unclamped and repeated knots.
    #[test]
    fn blending_functions_sum_to_one() {
        for (t, k) in [
            (clamped_uniform(6, 3), 3),
            (vec![0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0], 2),
            (vec![0.0, 0.0, 0.5, 0.5, 0.5, 1.0, 1.0], 1),
        ] {
            let (a, b) = (t[k], t[t.len() - k - 1]);
            for i in 0..=20 {
                let x = a + (b - a) * i as f64 / 20.0;
                let s: f64 = basis_functions(&t, k, x).iter().sum();
                assert!((s - 1.0).abs() < 1e-12, "{t:?} {x}: {s}");
            }
        }
    }

    /// A closed curve's knots repeat with the period on both sides.
    #[test]
    fn periodic_knots_extend_by_the_period() {
        let n = Nurbs {
            degree: 2,
            knots: vec![0.0, 1.0, 3.0, 4.0],
            weights: None,
        };
        assert_eq!(
            n.full_knots(3, true),
            vec![-3.0, -1.0, 0.0, 1.0, 3.0, 4.0, 5.0, 7.0]
        );
        assert_eq!(n.span_count(3, true), 3);
    }
}
