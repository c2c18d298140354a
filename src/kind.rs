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
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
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
    /// Non-uniform rational B-spline: `degree` 1–3, `knots`, optional `weights`.
    Nurbs,
}

impl KindName {
    /// Every kind, in the order the documentation lists them.
    pub const ALL: [KindName; 12] = [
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
        KindName::Nurbs,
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
            KindName::Nurbs => "nurbs",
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
            KindName::Linear
            | KindName::Quadratic
            | KindName::Hermite
            | KindName::Bezier
            | KindName::Nurbs => &[Open, Closed],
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

    /// Whether `times` (non-uniform keyframe times) apply: the interpolating cubic kinds,
    /// `linear` (a polyline keyed in time, each segment at constant velocity) and `bezier` (one
    /// time per joint: the keyed Bézier paths of animation tools).
    pub fn takes_times(self) -> bool {
        matches!(
            self,
            KindName::Linear
                | KindName::Bezier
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
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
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
    /// The cardinal family with knot spacing `alpha ≠ 0` (one tcb for the curve): per segment
    /// the Hermite data of [`knot_segment`] on the knots [`knot_spacings`] (stride 4, the
    /// Hermite basis), written from the points like any window.
    Knotted(Tcb, f64),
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
            Kind::Knotted(..) => HERMITE,
        }
    }

    /// Window rule: how far the geometry vector moves in the control array per segment.
    pub fn stride(&self) -> usize {
        match self {
            Kind::Hermite | Kind::Quadratic => 2,
            Kind::Bezier | Kind::QuadraticDerivatives => 3,
            Kind::Knotted(..) => 4,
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
            Kind::Cardinal(_) | Kind::Bspline | Kind::Knotted(..) if ends == Ends::Open => {
                n.saturating_sub(3)
            }
            _ => n.saturating_sub(1),
        }
    }
}

/// Share of the mean chord below which a chord counts as this long in [`knot_spacings`].
pub const MIN_CHORD: f64 = 1e-6;

/// Knot intervals `Δ_j` of a window chain `w` (the points with `extend`'s phantoms or `closed`'s
/// wrapped neighbours) for the exponent `alpha`: `Δ_j = max(|w_{j+1} − w_j|, ε·L̄)^α` with
/// `L̄` the mean chord of the chain and `ε` = [`MIN_CHORD`]. `α = 0` gives the uniform
/// `Δ_j = 1`, `½` centripetal, `1` chordal. The floor is the rule for coincident points: a
/// zero chord counts as `ε·L̄` long, so no interval is zero and no tangent NaN (the curve stands
/// still across such a segment). Where the floor is zero (every point the same, or a chain so
/// small that `ε·L̄` underflows), the intervals are uniform.
pub fn knot_spacings(w: &[DVec3], alpha: f64) -> Vec<f64> {
    let chords: Vec<f64> = w.windows(2).map(|p| (p[1] - p[0]).length()).collect();
    let mean = chords.iter().sum::<f64>() / chords.len().max(1) as f64;
    let floor = MIN_CHORD * mean;
    if alpha == 0.0 || floor.powf(alpha) <= 0.0 {
        return vec![1.0; chords.len()];
    }
    chords.iter().map(|c| c.max(floor).powf(alpha)).collect()
}

/// Hermite data `(p_1, v_1, p_2, w_2)` of the cardinal-family segment `p_1 → p_2` of the window
/// `g = (p_0, p_1, p_2, p_3)`, with knot intervals `k = (Δ_0, Δ_1, Δ_2)` ([`knot_spacings`]),
/// the intervals `h` the tangents are scaled to (the keys' `t_{j+1} − t_j` with `times`, else
/// `h = k`), and the tension, bias and continuity of the joints at `p_1` (`start`) and `p_2`
/// (`end`), whose weights `A, B` and `C, D` are [`tcb_weights`]':
///
/// ```text
/// v_1 = (A·(Δ_1/Δ_0)·(p_1 − p_0) + B·(Δ_0/Δ_1)·(p_2 − p_1)) · 2h_1/(h_0 + h_1)
/// w_2 = (C·(Δ_2/Δ_1)·(p_2 − p_1) + D·(Δ_1/Δ_2)·(p_3 − p_2)) · 2h_1/(h_1 + h_2)
/// ```
///
/// Uniform knots (`Δ = 1`, α = 0) give the lecture's tangents `A(p_1 − p_0) + B(p_2 − p_1)`,
/// scaled by Kochanek–Bartels' adjustment for uneven keys. With `h = Δ` and `t = b = c = 0`,
/// `v_1 = Δ_1·m_1` where `m_1 = (Δ_1·s_0 + Δ_0·s_1)/(Δ_0 + Δ_1)`, `s_j = (p_{j+1} − p_j)/Δ_j`, is
/// the derivative at `t_1` of the Barry–Goldman cubic on the knots `t_{j+1} = t_j + Δ_j` (so
/// the segment is that cubic, reparametrised to `u = (t − t_1)/Δ_1`); tension, bias and
/// continuity weight the two chord slopes as in the uniform case (the non-uniform
/// Kochanek–Bartels tangent `(1−t)((1+b)(1∓c)·Δ_1·s_0 + (1−b)(1±c)·Δ_0·s_1)/(Δ_0 + Δ_1)`),
/// and each tangent is scaled by its own segment's interval `Δ_1`. With `times` the velocity
/// `dp/dt` at a joint is the same from both sides (C¹ in time when `c = 0`), and keys spaced as
/// the knots give the Barry–Goldman curve in time.
pub fn knot_segment(g: [DVec3; 4], k: [f64; 3], h: [f64; 3], start: Tcb, end: Tcb) -> [DVec3; 4] {
    let [a, b, _, _] = tcb_weights(start);
    let [_, _, c, d] = tcb_weights(end);
    let [k0, k1, k2] = k;
    let out = a * (k1 / k0) * (g[1] - g[0]) + b * (k0 / k1) * (g[2] - g[1]);
    let inc = c * (k2 / k1) * (g[2] - g[1]) + d * (k1 / k2) * (g[3] - g[2]);
    let [h0, h1, h2] = h;
    [
        g[1],
        out * (2.0 * h1 / (h0 + h1)),
        g[2],
        inc * (2.0 * h1 / (h1 + h2)),
    ]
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
        Kind::Knotted(..) => 4 * knotted_chain(n, ends).saturating_sub(3),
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
        Kind::Knotted(tcb, alpha) => knotted_into(points, ends, *tcb, *alpha, c),
        _ => {
            c.extend_from_slice(points);
            if ends == Ends::Closed && n > 0 {
                c.push(points[0]);
            }
        }
    }
}

/// Length of the window chain of `n` points ([`window_points`]), 0 below two points.
fn knotted_chain(n: usize, ends: Ends) -> usize {
    match ends {
        _ if n < 2 => 0,
        Ends::Extend => n + 2,
        Ends::Closed => n + 3,
        _ => n,
    }
}

/// The per-segment Hermite data of a knot-spaced cardinal curve ([`Kind::Knotted`]) into `c`:
/// the values [`knot_spacings`] and [`knot_segment`] give, computed from the window chain
/// without building it (no allocation beyond `c`).
fn knotted_into(points: &[DVec3], ends: Ends, tcb: Tcb, alpha: f64, c: &mut Vec<DVec3>) {
    let n = points.len();
    let len = knotted_chain(n, ends);
    if len < 4 {
        return;
    }
    // Point j of the window chain (`window_points`).
    let w = |j: usize| -> DVec3 {
        match ends {
            Ends::Extend if j == 0 => 2.0 * points[0] - points[1],
            Ends::Extend if j == n + 1 => 2.0 * points[n - 1] - points[n - 2],
            Ends::Extend => points[j - 1],
            Ends::Closed => points[(j + n - 1) % n],
            _ => points[j],
        }
    };
    let chord = |j: usize| (w(j + 1) - w(j)).length();
    let mean = (0..len - 1).map(chord).sum::<f64>() / (len - 1) as f64;
    let floor = MIN_CHORD * mean;
    let uniform = alpha == 0.0 || floor.powf(alpha) <= 0.0;
    let knot = |j: usize| {
        if uniform {
            1.0
        } else {
            chord(j).max(floor).powf(alpha)
        }
    };
    let (mut k0, mut k1) = (knot(0), knot(1));
    for i in 0..len - 3 {
        let k2 = knot(i + 2);
        let k = [k0, k1, k2];
        c.extend(knot_segment(
            [w(i), w(i + 1), w(i + 2), w(i + 3)],
            k,
            k,
            tcb,
            tcb,
        ));
        (k0, k1) = (k1, k2);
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

/// The basis-matrix kind of a curve evaluated by its own matrix (no lowering); the cardinal
/// family with knot spacing `alpha ≠ 0` is [`Kind::Knotted`].
pub fn matrix_kind(kind: KindName, tcb: &[Tcb], alpha: f64) -> Kind {
    match kind {
        KindName::Linear => Kind::Linear,
        KindName::Quadratic => Kind::Quadratic,
        KindName::QuadraticDerivatives => Kind::QuadraticDerivatives,
        KindName::Hermite => Kind::Hermite,
        KindName::Bezier => Kind::Bezier,
        KindName::Bspline => Kind::Bspline,
        _ if alpha != 0.0 => Kind::Knotted(tcb.first().copied().unwrap_or_default(), alpha),
        _ => Kind::Cardinal(tcb.first().copied().unwrap_or_default()),
    }
}

/// Segments of a curve of `kind` with `ends` and `n` points (assumes `n` passed validation):
/// Lagrange `n−1` spans, natural `n−1` (closed `n`), the matrix kinds as [`Kind::segments`];
/// NURBS as the clamped uniform cubic of `n` points, `n − 3` (closed `n`): a curve's own knots
/// decide its count (`crate::lower::segments`).
pub fn segment_count(kind: KindName, ends: Ends, n: usize) -> usize {
    match kind {
        KindName::Nurbs if ends == Ends::Closed => n,
        KindName::Nurbs => n.saturating_sub(3),
        KindName::Lagrange => n.saturating_sub(1),
        KindName::Natural if ends == Ends::Closed => n,
        KindName::Natural => n.saturating_sub(1),
        _ => matrix_kind(kind, &[], 0.0).segments(n, ends),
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
            Kind::Knotted(Tcb::default(), 0.5),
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
