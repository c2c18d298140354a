//! Lagrange curves: the barycentric weights of equispaced interpolation, and per span the
//! Chebyshev series that the GPU evaluates instead of the ill-conditioned barycentric form.

use glam::DVec3;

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
