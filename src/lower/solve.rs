//! The natural spline's linear systems: the joint velocities of the C² cubic through the
//! points, a tridiagonal system (Thomas's algorithm), cyclic for a closed curve
//! (Sherman–Morrison).

use crate::kind::Ends;
use glam::DVec3;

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
