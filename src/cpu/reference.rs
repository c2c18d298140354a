//! The reference evaluator of one plan: positions and derivatives by the blending functions, arc
//! length by composite Gauss-Legendre quadrature, and its inversion for arc-length spacing.

use crate::lower::{Form, Plan};
use glam::DVec3;

/// Position and its first two derivatives with respect to the segment parameter `u`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Point {
    /// `f(u)`.
    pub p: DVec3,
    /// `f′(u)`.
    pub d1: DVec3,
    /// `f″(u)`.
    pub d2: DVec3,
}

/// Evaluates one plan in f64.
pub struct Evaluator<'a> {
    plan: &'a Plan,
    /// Newton coefficients of the Lagrange polynomial (empty for cubic forms).
    newton: Vec<DVec3>,
}

/// `f′` of one segment ([`Evaluator::velocity`]): the derivative's power coefficients
/// `[a₁, 2a₂, 3a₃]` of a cubic, or the Newton coefficients of a Lagrange curve (non-empty).
#[derive(Clone, Copy)]
pub(super) struct Velocity<'e> {
    pub(super) a: [DVec3; 3],
    pub(super) newton: &'e [DVec3],
    pub(super) seg: f64,
    /// Rational segments: the power coefficients of the numerator `N` and the denominator `w`
    /// (then `a` is unused).
    pub(super) rational: Option<([DVec3; 4], [f64; 4])>,
}

/// `N, N′, w, w′` of a rational segment at `u` (Horner), and `f′ = (N′ − w′f)/w`, `f = N/w`.
#[inline(always)]
fn rational_velocity(n: &[DVec3; 4], w: &[f64; 4], u: f64) -> DVec3 {
    let p = n[0] + u * (n[1] + u * (n[2] + u * n[3]));
    let dp = n[1] + u * (2.0 * n[2] + 3.0 * u * n[3]);
    let q = w[0] + u * (w[1] + u * (w[2] + u * w[3]));
    let dq = w[1] + u * (2.0 * w[2] + 3.0 * u * w[3]);
    (dp - dq * (p / q)) / q
}

impl Velocity<'_> {
    /// `f′(u)`.
    fn at(&self, u: f64) -> DVec3 {
        if let Some((n, w)) = &self.rational {
            return rational_velocity(n, w, u);
        }
        if self.newton.is_empty() {
            return self.a[0] + u * (self.a[1] + u * self.a[2]);
        }
        let n = self.newton.len();
        let m = (n - 1) as f64;
        let x = (self.seg + u) / m;
        let (mut p, mut d1) = (self.newton[n - 1], DVec3::ZERO);
        for k in (0..n - 1).rev() {
            let dx = x - k as f64 / m;
            d1 = d1 * dx + p;
            p = p * dx + self.newton[k];
        }
        d1 / m
    }

    /// `∫_a^b |f′(u)| du` by 5-point Gauss-Legendre.
    pub(super) fn gauss(&self, a: f64, b: f64) -> f64 {
        let (mid, half) = (0.5 * (a + b), 0.5 * (b - a));
        GL5.iter()
            .map(|(x, w)| w * self.at(mid + half * x).length())
            .sum::<f64>()
            * half
    }

    /// The compute shader's rule for `∫_a^b |f′|`: two 5-point halves. The ten nodes are
    /// evaluated side by side in arrays of lanes, which the compiler vectorises: four lanes at
    /// a time where the CPU has AVX2 (the same operations in the same order, so the same bits).
    pub(super) fn halves(&self, a: f64, b: f64) -> f64 {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2, checked just above.
            return unsafe { self.halves_avx2(a, b) };
        }
        self.halves_lanes(a, b)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    pub(super) fn halves_avx2(&self, a: f64, b: f64) -> f64 {
        self.halves_lanes(a, b)
    }

    #[inline(always)]
    pub(super) fn halves_lanes(&self, a: f64, b: f64) -> f64 {
        let m = 0.5 * (a + b);
        let half = 0.5 * (m - a);
        let (ca, cb) = (0.5 * (a + m), 0.5 * (m + b));
        let mut u = [0.0; 10];
        for (k, (x, _)) in GL5.iter().enumerate() {
            u[k] = ca + half * x;
            u[k + 5] = cb + half * x;
        }
        let mut speed = self.speeds_squared(u);
        for (s, w) in speed.iter_mut().zip(GL10_WEIGHTS) {
            *s = w * s.sqrt();
        }
        let sum: f64 = speed.iter().sum();
        sum * half
    }

    /// `|f′(u)|²` at ten values of `u`.
    #[inline(always)]
    fn speeds_squared(&self, u: [f64; 10]) -> [f64; 10] {
        let n = self.newton.len();
        // Explicit lane loops, not `array::map`: its closure is not inlined into the AVX2
        // function and would run two lanes wide. Same operations in the same order as
        // `(c0 + u·(c1 + u·c2)).length_squared()` (0 + x² is x² exactly).
        let mut s = [0.0; 10];
        if let Some((num, w)) = &self.rational {
            for l in 0..10 {
                s[l] = rational_velocity(num, w, u[l]).length_squared();
            }
            return s;
        }
        if n == 0 {
            let (c0, c1, c2) = (self.a[0], self.a[1], self.a[2]);
            for i in 0..3 {
                for l in 0..10 {
                    let v = c0[i] + u[l] * (c1[i] + u[l] * c2[i]);
                    s[l] += v * v;
                }
            }
            return s;
        }
        // Horner on the Newton form, carrying p and p′, one lane per node.
        let m = (n - 1) as f64;
        let mut x = [0.0; 10];
        for l in 0..10 {
            x[l] = (self.seg + u[l]) / m;
        }
        let top = self.newton[n - 1];
        let (mut p, mut d) = ([[0.0; 10]; 3], [[0.0; 10]; 3]);
        for (i, p) in p.iter_mut().enumerate() {
            *p = [top[i]; 10];
        }
        for k in (0..n - 1).rev() {
            let node = k as f64 / m;
            let c = self.newton[k];
            for i in 0..3 {
                for l in 0..10 {
                    let dx = x[l] - node;
                    d[i][l] = d[i][l] * dx + p[i][l];
                    p[i][l] = p[i][l] * dx + c[i];
                }
            }
        }
        let scale = 1.0 / (m * m);
        for l in 0..10 {
            s[l] = (d[0][l] * d[0][l] + d[1][l] * d[1][l] + d[2][l] * d[2][l]) * scale;
        }
        s
    }
}

/// `b_j(u) = Σ_k B[k][j] u^k` and its first two derivatives.
#[inline(always)]
fn blending(basis: &crate::kind::Basis, j: usize, u: f64) -> [f64; 3] {
    let b = |k: usize| basis[k][j];
    [
        b(0) + u * b(1) + u * u * b(2) + u * u * u * b(3),
        b(1) + 2.0 * u * b(2) + 3.0 * u * u * b(3),
        2.0 * b(2) + 6.0 * u * b(3),
    ]
}

/// Gauss-Legendre nodes and weights on [−1, 1], 5 points.
const GL5: [(f64, f64); 5] = [
    (0.0, 0.568_888_888_888_888_9),
    (0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
    (-0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
    (0.906_179_845_938_664, 0.236_926_885_056_189_1),
    (-0.906_179_845_938_664, 0.236_926_885_056_189_1),
];
/// The weights of [`GL5`] twice: the two halves of [`Velocity::halves`].
const GL10_WEIGHTS: [f64; 10] = {
    let mut w = [0.0; 10];
    let mut k = 0;
    while k < 10 {
        w[k] = GL5[k % 5].1;
        k += 1;
    }
    w
};
/// Pieces per segment of the reference arc-length quadrature.
const PIECES: usize = 256;

impl<'a> Evaluator<'a> {
    /// Prepares `plan` for evaluation.
    pub fn new(plan: &'a Plan) -> Evaluator<'a> {
        let newton = match plan.form {
            Form::Lagrange { .. } => {
                // Divided differences at x_j = j/(n−1).
                let n = plan.control.len();
                let x = |j: usize| j as f64 / (n - 1) as f64;
                let mut c = plan.control.clone();
                for k in 1..n {
                    for j in (k..n).rev() {
                        c[j] = (c[j] - c[j - 1]) / (x(j) - x(j - k));
                    }
                }
                c
            }
            Form::Cubic { .. } | Form::Rational { .. } => Vec::new(),
        };
        Evaluator { plan, newton }
    }

    /// `f`, `f′`, `f″` of segment `seg` at `u` (derivatives with respect to `u`).
    pub fn eval(&self, seg: usize, u: f64) -> Point {
        match &self.plan.form {
            #[allow(clippy::needless_range_loop)] // j indexes a column of the basis and the window
            Form::Cubic { basis, stride } => {
                let (mut p, mut d1, mut d2) = (DVec3::ZERO, DVec3::ZERO, DVec3::ZERO);
                for j in 0..4 {
                    let g = self
                        .plan
                        .control
                        .get(seg * stride + j)
                        .copied()
                        .unwrap_or(DVec3::ZERO);
                    let [bj, dbj, ddbj] = blending(basis, j, u);
                    p += bj * g;
                    d1 += dbj * g;
                    d2 += ddbj * g;
                }
                Point { p, d1, d2 }
            }
            #[allow(clippy::needless_range_loop)] // j indexes a column of the basis and the window
            Form::Rational {
                basis,
                stride,
                weights,
            } => {
                let (mut n, mut dn, mut ddn) = (DVec3::ZERO, DVec3::ZERO, DVec3::ZERO);
                let (mut w, mut dw, mut ddw) = (0.0, 0.0, 0.0);
                for j in 0..4 {
                    let at = seg * stride + j;
                    let g = self.plan.control.get(at).copied().unwrap_or(DVec3::ZERO);
                    let gw = weights.get(at).copied().unwrap_or(0.0);
                    let [bj, dbj, ddbj] = blending(basis, j, u);
                    n += bj * g;
                    dn += dbj * g;
                    ddn += ddbj * g;
                    w += bj * gw;
                    dw += dbj * gw;
                    ddw += ddbj * gw;
                }
                // The quotient rule on f = N/w.
                let p = n / w;
                let d1 = (dn - dw * p) / w;
                let d2 = (ddn - 2.0 * dw * d1 - ddw * p) / w;
                Point { p, d1, d2 }
            }
            Form::Lagrange { .. } => {
                let n = self.newton.len();
                let m = (n - 1) as f64;
                let x = (seg as f64 + u) / m;
                // Horner on the Newton form, carrying the first two derivatives.
                let (mut p, mut d1, mut d2) = (self.newton[n - 1], DVec3::ZERO, DVec3::ZERO);
                for k in (0..n - 1).rev() {
                    let dx = x - k as f64 / m;
                    d2 = d2 * dx + 2.0 * d1;
                    d1 = d1 * dx + p;
                    p = p * dx + self.newton[k];
                }
                Point {
                    p,
                    d1: d1 / m,
                    d2: d2 / (m * m),
                }
            }
        }
    }

    /// `f′` of segment `seg` as a function of `u`, formed once for many evaluations: for a
    /// cubic `f′(u) = a₁ + 2a₂u + 3a₃u²` with `a_k = Σ_j B[k][j]·G_j`; for a Lagrange span
    /// Horner's rule on the Newton form carrying `p` and `p′` only.
    pub(super) fn velocity(&self, seg: usize) -> Velocity<'_> {
        let mut a = [DVec3::ZERO; 4];
        let mut rational = None;
        if let Form::Rational {
            basis,
            stride,
            weights,
        } = &self.plan.form
        {
            let n = crate::lower::coefficients(basis, *stride, &self.plan.control, seg);
            let w = crate::lower::weight_coefficients(basis, *stride, weights, seg);
            rational = Some((n, w));
        }
        if let Form::Cubic { basis, stride } = &self.plan.form {
            for (j, g) in self
                .plan
                .control
                .iter()
                .skip(seg * stride)
                .take(4)
                .enumerate()
            {
                for (k, a) in a.iter_mut().enumerate() {
                    *a += basis[k][j] * *g;
                }
            }
        }
        Velocity {
            a: [a[1], 2.0 * a[2], 3.0 * a[3]],
            newton: &self.newton,
            seg: seg as f64,
            rational,
        }
    }

    /// `∫_a^b |f′(u)| du` on segment `seg` by 5-point Gauss-Legendre.
    pub(super) fn gauss(&self, seg: usize, a: f64, b: f64) -> f64 {
        self.velocity(seg).gauss(a, b)
    }

    /// Arc length of segment `seg` from `u = 0` to `u`.
    pub fn length_to(&self, seg: usize, u: f64) -> f64 {
        self.length_between(seg, 0.0, u)
    }

    /// Arc length of segment `seg` from `a` to `b`: 5-point Gauss-Legendre on
    /// `⌈256·(b − a)⌉` equal pieces.
    pub fn length_between(&self, seg: usize, a: f64, b: f64) -> f64 {
        let pieces = (((b - a) * PIECES as f64).ceil() as usize).max(1);
        let h = (b - a) / pieces as f64;
        (0..pieces)
            .map(|i| self.gauss(seg, a + h * i as f64, a + h * (i + 1) as f64))
            .sum()
    }

    /// `u` on segment `seg` where the arc length from the segment's start is `r`
    /// (bisection safeguarding Newton, to 1e-13 in `u`).
    pub(super) fn solve_u(&self, seg: usize, r: f64) -> f64 {
        self.solve_between(seg, r, (0.0, 0.0), 1.0, |u| self.length_to(seg, u))
    }

    /// As [`Evaluator::solve_u`] within `[u0, u1]`, where the length from the segment's start is
    /// `s0` at `u0` and `length(u)` at `u`.
    pub(crate) fn solve_between(
        &self,
        seg: usize,
        r: f64,
        (u0, s0): (f64, f64),
        u1: f64,
        length: impl Fn(f64) -> f64,
    ) -> f64 {
        let (mut lo, mut hi) = (u0, u1);
        let mut u = 0.5 * (u0 + u1);
        for _ in 0..100 {
            let f = s0 + length(u) - r;
            // Relative: coordinates may be as small as 1e-30.
            if f.abs() <= 1e-14 * r {
                break;
            }
            if f > 0.0 {
                hi = u;
            } else {
                lo = u;
            }
            let v = self.eval(seg, u).d1.length();
            let newton = if v > 0.0 { u - f / v } else { f64::NAN };
            u = if newton > lo && newton < hi {
                newton
            } else {
                0.5 * (lo + hi)
            };
            if hi - lo < 1e-13 {
                break;
            }
        }
        u
    }
}
