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
///
/// ```
/// use splinetess::KindName;
/// let k: KindName = "catmull-rom".parse().unwrap();
/// assert_eq!(k.min_points(splinetess::Ends::Open), 4);
/// assert!("spiral".parse::<KindName>().is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum KindName {
    /// Straight segments `p_i → p_{i+1}`.
    Linear,
    /// Chain of parabolas through `p_{2j}`, `p_{2j+1}`, `p_{2j+2}` at `u = 0, ½, 1` (2k+1 points).
    Quadratic,
    /// Parabolas from (position, first, second derivative) triples at `u = ½`.
    QuadraticDerivatives,
    /// Cubic Hermite: points plus one tangent per point.
    Hermite,
    /// Cardinal spline with tension and bias.
    Cardinal,
    /// Cardinal spline with tension 0 and bias 0.
    CatmullRom,
    /// Kochanek-Bartels: tension, bias and continuity, per curve or per point.
    KochanekBartels,
    /// Chain of cubic Béziers sharing end points (3k+1 points).
    Bezier,
    /// Uniform cubic B-spline.
    Bspline,
    /// C² interpolating cubic through all points (a tridiagonal solve per curve).
    Natural,
    /// One polynomial of degree n−1 through all n points.
    Lagrange,
}

impl KindName {
    /// Every kind, in the order the documentation lists them.
    pub const ALL: [KindName; 11] = [
        KindName::Linear,
        KindName::Quadratic,
        KindName::QuadraticDerivatives,
        KindName::Hermite,
        KindName::Cardinal,
        KindName::CatmullRom,
        KindName::KochanekBartels,
        KindName::Bezier,
        KindName::Bspline,
        KindName::Natural,
        KindName::Lagrange,
    ];

    /// The name used in scene files and on the command line.
    pub fn as_str(self) -> &'static str {
        match self {
            KindName::Linear => "linear",
            KindName::Quadratic => "quadratic",
            KindName::QuadraticDerivatives => "quadratic-derivatives",
            KindName::Hermite => "hermite",
            KindName::Cardinal => "cardinal",
            KindName::CatmullRom => "catmull-rom",
            KindName::KochanekBartels => "kochanek-bartels",
            KindName::Bezier => "bezier",
            KindName::Bspline => "bspline",
            KindName::Natural => "natural",
            KindName::Lagrange => "lagrange",
        }
    }

    /// Parses a name as written in scene files.
    pub fn parse(name: &str) -> Option<KindName> {
        KindName::ALL.into_iter().find(|k| k.as_str() == name)
    }

    /// End conditions this kind accepts; the first is its default.
    pub fn ends(self) -> &'static [Ends] {
        use Ends::*;
        match self {
            KindName::Cardinal
            | KindName::CatmullRom
            | KindName::KochanekBartels
            | KindName::Bspline => &[Open, Extend, Closed],
            KindName::Linear | KindName::Quadratic | KindName::Hermite | KindName::Bezier => {
                &[Open, Closed]
            }
            KindName::Natural => &[Natural, Clamped, Closed],
            KindName::QuadraticDerivatives | KindName::Lagrange => &[Open],
        }
    }

    /// The fewest points that give at least one segment with these `ends`.
    pub fn min_points(self, ends: Ends) -> usize {
        use KindName::*;
        match (self, ends) {
            (Quadratic, Ends::Closed) | (Bezier, Ends::Open) => 4,
            (Cardinal | CatmullRom | KochanekBartels | Bspline, Ends::Open) => 4,
            (QuadraticDerivatives, _) | (_, Ends::Closed) | (Quadratic, _) => 3,
            _ => 2,
        }
    }

    /// Whether `times` (non-uniform keyframe times) apply: the interpolating cubic kinds and
    /// `linear` (a polyline keyed in time, each segment at constant velocity).
    pub fn takes_times(self) -> bool {
        matches!(
            self,
            KindName::Linear
                | KindName::Hermite
                | KindName::Cardinal
                | KindName::CatmullRom
                | KindName::KochanekBartels
                | KindName::Natural
        )
    }
}

impl std::str::FromStr for KindName {
    type Err = String;

    fn from_str(s: &str) -> Result<KindName, String> {
        KindName::parse(s).ok_or_else(|| {
            let names: Vec<&str> = KindName::ALL.iter().map(|k| k.as_str()).collect();
            format!("unknown kind {s:?}; valid kinds: {}", names.join(", "))
        })
    }
}

impl fmt::Display for KindName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// How a curve treats its first and last points.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum Ends {
    /// The classic chain: for windowed kinds the first and last points only steer.
    Open,
    /// Phantom points `p_{-1} = 2p_0 − p_1`, `p_n = 2p_{n−1} − p_{n−2}`: the curve reaches both ends.
    Extend,
    /// Indices wrap around: a closed loop.
    Closed,
    /// Natural spline: zero second derivative at both ends.
    Natural,
    /// Natural spline with given end tangents (`start_tangent`, `end_tangent`).
    Clamped,
}

impl Ends {
    /// The name used in scene files.
    pub fn as_str(self) -> &'static str {
        match self {
            Ends::Open => "open",
            Ends::Extend => "extend",
            Ends::Closed => "closed",
            Ends::Natural => "natural",
            Ends::Clamped => "clamped",
        }
    }
}

/// Tension, bias and continuity of a Kochanek-Bartels joint.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Tcb {
    /// Tension `t`: 0 gives Catmull-Rom, 1 gives zero tangents.
    pub tension: f64,
    /// Bias `b`: positive leans the tangent towards the incoming chord.
    pub bias: f64,
    /// Continuity `c`: 0 keeps C¹; other values give different incoming and outgoing tangents.
    pub continuity: f64,
}

/// A curve kind with the parameters that select its basis matrix.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Kind {
    /// See [`KindName::Linear`].
    Linear,
    /// See [`KindName::Quadratic`].
    Quadratic,
    /// See [`KindName::QuadraticDerivatives`].
    QuadraticDerivatives,
    /// See [`KindName::Hermite`].
    Hermite,
    /// Cardinal family: cardinal (c = 0), Catmull-Rom (all 0) and Kochanek-Bartels.
    Cardinal(Tcb),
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

/// Quadratic through `(p_{2j}, p_{2j+1}, p_{2j+2})` at `u = 0, ½, 1`: the inverse of the constraint
/// matrix `C = [[1,0,0],[1,½,¼],[1,1,1]]`, i.e. `b_0 = 2u²−3u+1`, `b_1 = 4u−4u²`, `b_2 = 2u²−u`.
pub const QUADRATIC: Basis = [
    [1.0, 0.0, 0.0, 0.0],
    [-3.0, 4.0, -1.0, 0.0],
    [2.0, -4.0, 2.0, 0.0],
    [0.0, 0.0, 0.0, 0.0],
];

/// Quadratic from `(f(½), f′(½), f″(½))`: `B = C⁻¹ = [[1, −½, ⅛], [0, 1, −½], [0, 0, ½]]`.
pub const QUADRATIC_DERIVATIVES: Basis = [
    [1.0, -0.5, 0.125, 0.0],
    [0.0, 1.0, -0.5, 0.0],
    [0.0, 0.0, 0.5, 0.0],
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

/// Kochanek-Bartels tangent weights of a joint: outgoing `d_i = A(p_i−p_{i−1}) + B(p_{i+1}−p_i)`,
/// incoming `s_i = C(p_i−p_{i−1}) + D(p_{i+1}−p_i)` with `A = (1−t)(1+b)(1−c)/2`,
/// `B = (1−t)(1−b)(1+c)/2`, `C = (1−t)(1+b)(1+c)/2`, `D = (1−t)(1−b)(1−c)/2`.
pub fn tcb_weights(p: Tcb) -> [f64; 4] {
    let Tcb {
        tension: t,
        bias: b,
        continuity: c,
    } = p;
    [
        (1.0 - t) * (1.0 + b) * (1.0 - c) / 2.0,
        (1.0 - t) * (1.0 - b) * (1.0 + c) / 2.0,
        (1.0 - t) * (1.0 + b) * (1.0 + c) / 2.0,
        (1.0 - t) * (1.0 - b) * (1.0 - c) / 2.0,
    ]
}

/// Cardinal-family basis on the window `(p_{i−1}, p_i, p_{i+1}, p_{i+2})`, the outgoing tangent
/// at `p_i` from `start` and the incoming one at `p_{i+1}` from `end`.
///
/// The tangents are linear in the window, `d_i = −A p_{i−1} + (A−B) p_i + B p_{i+1}` and
/// `s_{i+1} = −C p_i + (C−D) p_{i+1} + D p_{i+2}` ([`tcb_weights`]), so the Hermite geometry vector
/// is `T·G` with `T = [[0,1,0,0], [−A, A−B, B, 0], [0,0,1,0], [0, −C, C−D, D]]` and `B = H·T`.
/// With `c = 0` this is the cardinal spline, `m_i = (1−t)(1−b)/2·(p_{i+1}−p_i) +
/// (1−t)(1+b)/2·(p_i−p_{i−1})`.
pub fn kochanek_bartels_basis(start: Tcb, end: Tcb) -> Basis {
    let [a, b, _, _] = tcb_weights(start);
    let [_, _, c, d] = tcb_weights(end);
    let t = [
        [0.0, 1.0, 0.0, 0.0],
        [-a, a - b, b, 0.0],
        [0.0, 0.0, 1.0, 0.0],
        [0.0, -c, c - d, d],
    ];
    mat_mul(&HERMITE, &t)
}

/// Cardinal basis (Kochanek-Bartels with continuity 0).
pub fn cardinal_basis(tension: f64, bias: f64) -> Basis {
    let p = Tcb {
        tension,
        bias,
        continuity: 0.0,
    };
    kochanek_bartels_basis(p, p)
}

impl Kind {
    /// The basis matrix `B` (rows = powers of `u`, columns = geometry vector entries).
    pub fn basis(&self) -> Basis {
        match *self {
            Kind::Linear => LINEAR,
            Kind::Quadratic => QUADRATIC,
            Kind::QuadraticDerivatives => QUADRATIC_DERIVATIVES,
            Kind::Hermite => HERMITE,
            Kind::Cardinal(p) => kochanek_bartels_basis(p, p),
            Kind::Bezier => BEZIER,
            Kind::Bspline => BSPLINE,
        }
    }

    /// Window rule: how far the geometry vector moves in the control array per segment.
    pub fn stride(&self) -> usize {
        match self {
            Kind::Hermite | Kind::Quadratic => 2,
            Kind::Bezier | Kind::QuadraticDerivatives => 3,
            _ => 1,
        }
    }

    /// Number of segments of a curve of `n` points (assumes `n` passed validation).
    ///
    /// linear, hermite: `n−1` (closed: `n`); cardinal family, B-spline: open `n−3`, extend
    /// `n−1`, closed `n`; Bézier: `(n−1)/3` (closed: `n/3`); quadratic: `(n−1)/2` (closed:
    /// `n/2`); quadratic-derivatives: `n/3`.
    pub fn segments(&self, n: usize, ends: Ends) -> usize {
        let closed = ends == Ends::Closed;
        match self {
            Kind::Bezier if closed => n / 3,
            Kind::Bezier => n.saturating_sub(1) / 3,
            Kind::Quadratic if closed => n / 2,
            Kind::Quadratic => n.saturating_sub(1) / 2,
            Kind::QuadraticDerivatives => n / 3,
            _ if closed => n,
            Kind::Cardinal(_) | Kind::Bspline if ends == Ends::Open => n.saturating_sub(3),
            _ => n.saturating_sub(1),
        }
    }
}

/// Builds the control array whose windows `[i·stride, i·stride + 4)` are the geometry vectors.
///
/// `tangents` is used by Hermite only. The array can be shorter than the last window for kinds
/// whose basis has zero columns there (linear, quadratic): readers treat missing entries as zero.
pub fn control_array(kind: &Kind, ends: Ends, points: &[DVec3], tangents: &[DVec3]) -> Vec<DVec3> {
    let mut c = Vec::with_capacity(2 * points.len() + 4);
    control_array_into(kind, ends, points, tangents, &mut c);
    c
}

/// Length of [`control_array`] for `n` points, without building it.
pub fn control_len(kind: &Kind, ends: Ends, n: usize) -> usize {
    let closed = usize::from(ends == Ends::Closed && n > 0);
    match kind {
        Kind::Hermite => 2 * n + 2 * closed,
        Kind::Cardinal(_) | Kind::Bspline => match ends {
            Ends::Extend if n >= 2 => n + 2,
            Ends::Closed if n >= 2 => n + 3,
            _ => n,
        },
        _ => n + closed,
    }
}

/// [`control_array`] into `c` (cleared first), so that a caller tessellating many curves reuses
/// one allocation.
pub fn control_array_into(
    kind: &Kind,
    ends: Ends,
    points: &[DVec3],
    tangents: &[DVec3],
    c: &mut Vec<DVec3>,
) {
    let n = points.len();
    c.clear();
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
        Kind::Cardinal(_) | Kind::Bspline => window_points_into(points, ends, c),
        _ => {
            c.extend_from_slice(points);
            if ends == Ends::Closed && n > 0 {
                c.push(points[0]);
            }
        }
    }
}

/// The points of a four-wide window chain: phantom end points for `extend`, wrapped neighbours
/// for `closed`, the points themselves for `open`. Window `i` is `[i, i+4)` of the result.
pub fn window_points(points: &[DVec3], ends: Ends) -> Vec<DVec3> {
    let mut c = Vec::with_capacity(points.len() + 3);
    window_points_into(points, ends, &mut c);
    c
}

/// Appends [`window_points`] to `c`.
fn window_points_into(points: &[DVec3], ends: Ends, c: &mut Vec<DVec3>) {
    let n = points.len();
    match ends {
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
    }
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

/// The basis-matrix kind of a curve evaluated by its own matrix (no lowering).
pub fn matrix_kind(kind: KindName, tcb: &[Tcb]) -> Kind {
    match kind {
        KindName::Linear => Kind::Linear,
        KindName::Quadratic => Kind::Quadratic,
        KindName::QuadraticDerivatives => Kind::QuadraticDerivatives,
        KindName::Hermite => Kind::Hermite,
        KindName::Bezier => Kind::Bezier,
        KindName::Bspline => Kind::Bspline,
        _ => Kind::Cardinal(tcb.first().copied().unwrap_or_default()),
    }
}

/// Segments of a curve of `kind` with `ends` and `n` points (assumes `n` passed validation):
/// Lagrange `n−1` spans, natural `n−1` (closed `n`), the matrix kinds as [`Kind::segments`].
pub fn segment_count(kind: KindName, ends: Ends, n: usize) -> usize {
    match kind {
        KindName::Lagrange => n.saturating_sub(1),
        KindName::Natural if ends == Ends::Closed => n,
        KindName::Natural => n.saturating_sub(1),
        _ => matrix_kind(kind, &[]).segments(n, ends),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn control_len_is_the_length_of_the_control_array() {
        let points: Vec<DVec3> = (0..9).map(|i| DVec3::new(i as f64, 1.0, 0.0)).collect();
        let kinds = [
            Kind::Linear,
            Kind::Quadratic,
            Kind::QuadraticDerivatives,
            Kind::Hermite,
            Kind::Cardinal(Tcb::default()),
            Kind::Bezier,
            Kind::Bspline,
        ];
        for kind in kinds {
            for ends in [Ends::Open, Ends::Extend, Ends::Closed, Ends::Natural] {
                for n in [2, 4, 7, 9] {
                    let c = control_array(&kind, ends, &points[..n], &points[..n]);
                    assert_eq!(
                        control_len(&kind, ends, n),
                        c.len(),
                        "{kind:?} {ends:?} {n}"
                    );
                }
            }
        }
    }
}
