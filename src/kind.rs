//! The curve kinds: one basis matrix and one window rule each (the one table that the GPU and the
//! CPU reference path both read).
//!
//! Segment `i` of every curve is
//!
//! ```text
//! f(u) = [1 u u² u³] · B · G_i,   u ∈ [0, 1]
//! ```
//!
//! where `B` is the kind's basis matrix (the inverse of its constraint matrix; row `k` holds the
//! coefficients of `u^k`) and `G_i` is the segment's geometry vector: four consecutive control
//! values starting at `i · stride` in the curve's *control array*. The control array is built from
//! the user's points by [`control_array`]: it adds the phantom points of `ends: extend`, the
//! wrapped points of `ends: closed`, and interleaves Hermite points with their tangents. So the
//! GPU only ever needs `B`, `stride` and the control array.
//!
//! Column `j` of `B`, read as a polynomial in `u`, is the blending function `b_j(u)`.

use glam::DVec3;
use serde::{Deserialize, Serialize};
use std::fmt;

/// A 4×4 basis matrix; `m[k][j]` is the coefficient of `u^k` in blending function `b_j`.
pub type Basis = [[f64; 4]; 4];

/// The curve representations of the spline lecture.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum KindName {
    /// Straight segments `p_i → p_{i+1}`.
    Linear,
    /// Cubic Hermite: points plus one tangent per point.
    Hermite,
    /// Cardinal spline with tension and bias.
    Cardinal,
    /// Cardinal spline with tension 0 and bias 0.
    CatmullRom,
    /// Chain of cubic Béziers sharing end points (3k+1 points).
    Bezier,
    /// Uniform cubic B-spline.
    Bspline,
}

impl KindName {
    /// Every kind, in the order the documentation lists them.
    pub const ALL: [KindName; 6] = [
        KindName::Linear,
        KindName::Hermite,
        KindName::Cardinal,
        KindName::CatmullRom,
        KindName::Bezier,
        KindName::Bspline,
    ];

    /// The name used in scene files and on the command line.
    pub fn as_str(self) -> &'static str {
        match self {
            KindName::Linear => "linear",
            KindName::Hermite => "hermite",
            KindName::Cardinal => "cardinal",
            KindName::CatmullRom => "catmull-rom",
            KindName::Bezier => "bezier",
            KindName::Bspline => "bspline",
        }
    }
}

impl fmt::Display for KindName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// How a curve treats its first and last points.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Ends {
    /// The classic chain: for windowed kinds the first and last points only steer.
    #[default]
    Open,
    /// Phantom points `p_{-1} = 2p_0 − p_1`, `p_n = 2p_{n−1} − p_{n−2}`: the curve reaches both ends.
    Extend,
    /// Indices wrap around: a closed loop.
    Closed,
}

impl Ends {
    /// The name used in scene files.
    pub fn as_str(self) -> &'static str {
        match self {
            Ends::Open => "open",
            Ends::Extend => "extend",
            Ends::Closed => "closed",
        }
    }
}

/// A curve kind with its parameters: what selects the basis matrix.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Kind {
    /// See [`KindName::Linear`].
    Linear,
    /// See [`KindName::Hermite`].
    Hermite,
    /// Cardinal spline; Catmull-Rom is `tension = 0, bias = 0`.
    Cardinal {
        /// Tension `t`: 0 gives Catmull-Rom, 1 gives zero tangents.
        tension: f64,
        /// Bias `b`: positive leans the tangent towards the incoming chord.
        bias: f64,
    },
    /// See [`KindName::Bezier`].
    Bezier,
    /// See [`KindName::Bspline`].
    Bspline,
}

/// Cubic Hermite basis for the geometry vector `(p_i, m_i, p_{i+1}, m_{i+1})`:
/// `f(u) = (2u³−3u²+1)p_i + (u³−2u²+u)m_i + (−2u³+3u²)p_{i+1} + (u³−u²)m_{i+1}`.
pub const HERMITE: Basis = [
    [1.0, 0.0, 0.0, 0.0],
    [0.0, 1.0, 0.0, 0.0],
    [-3.0, -2.0, 3.0, -1.0],
    [2.0, 1.0, -2.0, 1.0],
];

/// Cubic Bézier (Bernstein) basis: `b_j(u) = C(3, j) u^j (1−u)^{3−j}`.
pub const BEZIER: Basis = [
    [1.0, 0.0, 0.0, 0.0],
    [-3.0, 3.0, 0.0, 0.0],
    [3.0, -6.0, 3.0, 0.0],
    [-1.0, 3.0, -3.0, 1.0],
];

/// Uniform cubic B-spline basis: `1/6 · [[1,4,1,0],[−3,0,3,0],[3,−6,3,0],[−1,3,−3,1]]`.
pub const BSPLINE: Basis = [
    [1.0 / 6.0, 4.0 / 6.0, 1.0 / 6.0, 0.0],
    [-3.0 / 6.0, 0.0, 3.0 / 6.0, 0.0],
    [3.0 / 6.0, -6.0 / 6.0, 3.0 / 6.0, 0.0],
    [-1.0 / 6.0, 3.0 / 6.0, -3.0 / 6.0, 1.0 / 6.0],
];

/// Linear basis on `(p_i, p_{i+1}, ·, ·)`: `f(u) = (1−u)p_i + u p_{i+1}`.
pub const LINEAR: Basis = [
    [1.0, 0.0, 0.0, 0.0],
    [-1.0, 1.0, 0.0, 0.0],
    [0.0, 0.0, 0.0, 0.0],
    [0.0, 0.0, 0.0, 0.0],
];

/// `a · b` for 4×4 matrices.
pub fn mat_mul(a: &Basis, b: &Basis) -> Basis {
    let mut m = [[0.0; 4]; 4];
    for (i, row) in m.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            *v = (0..4).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    m
}

/// Cardinal basis on the window `(p_{i−1}, p_i, p_{i+1}, p_{i+2})`.
///
/// The tangents are linear in the window,
/// `m_i = (1−t)(1−b)/2·(p_{i+1}−p_i) + (1−t)(1+b)/2·(p_i−p_{i−1})`,
/// so with `α = (1−t)(1+b)/2`, `β = (1−t)(1−b)/2` the Hermite geometry vector is `T·G` with
/// `T = [[0,1,0,0], [−α, α−β, β, 0], [0,0,1,0], [0, −α, α−β, β]]`, and `B = H·T`.
pub fn cardinal_basis(tension: f64, bias: f64) -> Basis {
    let alpha = (1.0 - tension) * (1.0 + bias) / 2.0;
    let beta = (1.0 - tension) * (1.0 - bias) / 2.0;
    let t = [
        [0.0, 1.0, 0.0, 0.0],
        [-alpha, alpha - beta, beta, 0.0],
        [0.0, 0.0, 1.0, 0.0],
        [0.0, -alpha, alpha - beta, beta],
    ];
    mat_mul(&HERMITE, &t)
}

impl Kind {
    /// The kind's name.
    pub fn name(&self) -> KindName {
        match self {
            Kind::Linear => KindName::Linear,
            Kind::Hermite => KindName::Hermite,
            Kind::Cardinal { tension, bias } if *tension == 0.0 && *bias == 0.0 => {
                KindName::CatmullRom
            }
            Kind::Cardinal { .. } => KindName::Cardinal,
            Kind::Bezier => KindName::Bezier,
            Kind::Bspline => KindName::Bspline,
        }
    }

    /// The basis matrix `B` (rows = powers of `u`, columns = geometry vector entries).
    pub fn basis(&self) -> Basis {
        match *self {
            Kind::Linear => LINEAR,
            Kind::Hermite => HERMITE,
            Kind::Cardinal { tension, bias } => cardinal_basis(tension, bias),
            Kind::Bezier => BEZIER,
            Kind::Bspline => BSPLINE,
        }
    }

    /// Window rule: how far the geometry vector moves in the control array per segment.
    pub fn stride(&self) -> usize {
        match self {
            Kind::Hermite => 2,
            Kind::Bezier => 3,
            _ => 1,
        }
    }

    /// Whether the kind accepts these `ends`.
    pub fn supports(&self, ends: Ends) -> bool {
        match self {
            Kind::Cardinal { .. } | Kind::Bspline => true,
            Kind::Linear | Kind::Hermite | Kind::Bezier => ends != Ends::Extend,
        }
    }

    /// The fewest points that give at least one segment with these `ends`.
    pub fn min_points(&self, ends: Ends) -> usize {
        match (self, ends) {
            (_, Ends::Closed) => 3,
            (Kind::Cardinal { .. } | Kind::Bspline, Ends::Open) => 4,
            (Kind::Bezier, _) => 4,
            _ => 2,
        }
    }

    /// Number of segments of a curve of `n` points (assumes `n` passed validation).
    ///
    /// linear, hermite: `n−1` (closed: `n`); cardinal, B-spline: open `n−3`, extend `n−1`,
    /// closed `n`; Bézier: `(n−1)/3` (closed: `n/3`).
    pub fn segments(&self, n: usize, ends: Ends) -> usize {
        match (self, ends) {
            (Kind::Bezier, Ends::Closed) => n / 3,
            (Kind::Bezier, _) => n.saturating_sub(1) / 3,
            (_, Ends::Closed) => n,
            (Kind::Cardinal { .. } | Kind::Bspline, Ends::Open) => n.saturating_sub(3),
            _ => n.saturating_sub(1),
        }
    }
}

/// Builds the control array whose windows `[i·stride, i·stride + 4)` are the geometry vectors.
///
/// `tangents` is used by Hermite only. The array can be shorter than the last window for kinds
/// whose basis has zero columns there (linear): readers treat missing entries as zero.
pub fn control_array(kind: &Kind, ends: Ends, points: &[DVec3], tangents: &[DVec3]) -> Vec<DVec3> {
    let n = points.len();
    let mut c = Vec::with_capacity(2 * n + 4);
    match kind {
        Kind::Hermite => {
            for (p, m) in points.iter().zip(tangents) {
                c.push(*p);
                c.push(*m);
            }
            if ends == Ends::Closed && n > 0 {
                c.push(points[0]);
                c.push(tangents[0]);
            }
        }
        Kind::Cardinal { .. } | Kind::Bspline => match ends {
            Ends::Open => c.extend_from_slice(points),
            Ends::Extend if n >= 2 => {
                c.push(2.0 * points[0] - points[1]);
                c.extend_from_slice(points);
                c.push(2.0 * points[n - 1] - points[n - 2]);
            }
            Ends::Closed if n >= 2 => {
                c.push(points[n - 1]);
                c.extend_from_slice(points);
                c.push(points[0]);
                c.push(points[1]);
            }
            _ => c.extend_from_slice(points),
        },
        Kind::Linear | Kind::Bezier => {
            c.extend_from_slice(points);
            if ends == Ends::Closed && n > 0 {
                c.push(points[0]);
            }
        }
    }
    c
}

/// The blending functions `b_j(u) = Σ_k B[k][j] u^k` at `u`.
pub fn blend(basis: &Basis, u: f64) -> [f64; 4] {
    let powers = [1.0, u, u * u, u * u * u];
    let mut b = [0.0; 4];
    for (j, bj) in b.iter_mut().enumerate() {
        *bj = (0..4).map(|k| powers[k] * basis[k][j]).sum();
    }
    b
}
