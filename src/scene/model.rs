//! What validation yields: curves in the form the evaluators take, and the scene around them.

use super::*;
use crate::camera::Camera;
use crate::kind::{Ends, KindName, Tcb};
use crate::style::Style;
use glam::{DQuat, DVec3};
use serde::{Deserialize, Serialize};

/// Easing of arc-length spacing over the whole curve.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(rename_all = "kebab-case")]
pub enum Ease {
    /// Constant speed: `s = L·x`.
    #[default]
    Linear,
    /// Smoothstep: `s = L·x²(3 − 2x)`, accelerating then decelerating.
    InOut,
}

impl Ease {
    /// The eased fraction of the length at fraction `x ∈ [0, 1]` of the vertices.
    pub fn apply(self, x: f64) -> f64 {
        match self {
            Ease::Linear => x,
            Ease::InOut => x * x * (3.0 - 2.0 * x),
        }
    }
}

/// A validated facing: keyed unit rotations of a mover's arrow.
#[derive(Debug, Clone, PartialEq)]
pub struct Facing {
    /// Key times, strictly increasing.
    pub times: Vec<f64>,
    /// Per key the rotation (`cubic`: in-tangent, rotation, out-tangent); rotations normalised.
    pub rotations: Vec<DQuat>,
    /// Interpolation between keys.
    pub interpolation: FacingInterpolation,
    /// The arrow's unit direction before the rotation.
    pub axis: DVec3,
}

impl Facing {
    /// The rotation at time `t`, held at the ends (NaN is taken as the start):
    /// `slerp(q_k, q_{k+1}, u)`, `q_k`, or the normalised cubic Hermite of the components, on
    /// `[t_k, t_{k+1}]` with `u = (t − t_k)/Δt` (see [`FacingInterpolation`]).
    pub fn rotation(&self, t: f64) -> DQuat {
        let n = self.times.len();
        let cubic = self.interpolation == FacingInterpolation::Cubic;
        let q = |k: usize| self.rotations[if cubic { 3 * k + 1 } else { k }];
        if n == 1 || t.is_nan() || t <= self.times[0] {
            return q(0);
        }
        if t >= self.times[n - 1] {
            return q(n - 1);
        }
        let k = self.times[1..].partition_point(|x| *x <= t);
        let dt = self.times[k + 1] - self.times[k];
        let u = (t - self.times[k]) / dt;
        match self.interpolation {
            FacingInterpolation::Linear => q(k).slerp(q(k + 1), u),
            FacingInterpolation::Step => q(k),
            FacingInterpolation::Cubic => {
                let (u2, u3) = (u * u, u * u * u);
                let (b, a) = (self.rotations[3 * k + 2], self.rotations[3 * (k + 1)]);
                let v = q(k) * (2.0 * u3 - 3.0 * u2 + 1.0)
                    + b * (dt * (u3 - 2.0 * u2 + u))
                    + q(k + 1) * (-2.0 * u3 + 3.0 * u2)
                    + a * (dt * (u3 - u2));
                // A Hermite through unit keys may pass near zero only with wild tangents.
                if v.length() > 1e-12 {
                    v.normalize()
                } else {
                    q(k)
                }
            }
        }
    }

    /// The arrow's direction at time `t`: the rotated axis.
    pub fn direction(&self, t: f64) -> DVec3 {
        self.rotation(t) * self.axis
    }
}

/// A validated mover.
#[derive(Debug, Clone, PartialEq)]
pub struct Mover {
    /// Index of its curve in the scene.
    pub curve: usize,
    /// Shape.
    pub shape: MoverShape,
    /// Size in pixels.
    pub size: f64,
    /// Straight RGBA.
    pub color: [f32; 4],
    /// Trail length in time units; 0 for none.
    pub trail: f64,
    /// Faded copies at the key times.
    pub ghosts: bool,
    /// Keyed rotations of the arrow, shared (`None`: it points along the velocity).
    pub facing: Option<std::sync::Arc<Facing>>,
}

/// Where a curve's vertices are placed along its parameter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Sampling {
    /// `S` samples per segment.
    PerSegment(u32),
    /// One vertex per frame of this length.
    FrameStep(f64),
    /// Per segment, as many samples as Wang's formula needs for this tolerance in scene units:
    /// `n = ⌈√(0.75·M / tol)⌉`, clamped to `1 ..= MAX_SAMPLES`.
    Tolerance(f64),
}

/// Parameter or arc-length spacing of the vertices.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Spacing {
    /// Equal parameter steps.
    #[default]
    Parameter,
    /// Equal (eased) arc-length steps.
    ArcLength(Ease),
}

/// A validated curve: what both tessellation paths consume.
///
/// ```
/// use splinetess::{Curve, Ends, KindName};
/// use glam::DVec3;
/// // A Hermite segment from (0, 0) to (4, 0) leaving upwards and arriving downwards.
/// let c = Curve::new(
///     KindName::Hermite,
///     Ends::Open,
///     vec![DVec3::ZERO, DVec3::new(4.0, 0.0, 0.0)],
///     vec![DVec3::new(4.0, 4.0, 0.0), DVec3::new(4.0, -4.0, 0.0)],
/// );
/// let t = splinetess::cpu::tessellate(&[c]);
/// let mid = t.vertices[8].position; // u = 1/2
/// assert!((mid[0] - 2.0).abs() < 1e-6 && (mid[1] - 1.0).abs() < 1e-6);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    /// Kind.
    pub kind: KindName,
    /// End condition, supported by the kind.
    pub ends: Ends,
    /// Control points (z = 0 for 2D input), all finite.
    pub points: Vec<DVec3>,
    /// Hermite tangents (same length as `points`), empty for other kinds.
    pub tangents: Vec<DVec3>,
    /// Cardinal family: one entry for the whole curve, or one per point; empty otherwise.
    pub tcb: Vec<Tcb>,
    /// Cardinal family: the knot-spacing exponent `α ∈ [0, 1]` (knot intervals
    /// `Δ_j = |p_{j+1} − p_j|^α`, see [`crate::kind::knot_spacings`]): 0 uniform (the lecture's,
    /// the default), ½ centripetal, 1 chordal. 0 for every other kind.
    pub alpha: f64,
    /// NURBS: degree, knots and weights; `None` for every other kind.
    pub nurbs: Option<crate::nurbs::Nurbs>,
    /// Natural with clamped ends: start and end tangents.
    pub end_tangents: Option<[DVec3; 2]>,
    /// Keyframe times (n entries, n+1 for closed curves), strictly increasing.
    pub times: Option<Vec<f64>>,
    /// Sample placement.
    pub sampling: Sampling,
    /// Spacing.
    pub spacing: Spacing,
    /// Straight (non-premultiplied) RGBA colour.
    pub color: [f32; 4],
    /// Width, joins, caps, paint and markers.
    pub style: Style,
}

impl Curve {
    /// A curve with default sampling (16 per segment), parameter spacing and the first palette
    /// colour; tangents only for Hermite, tcb `(0, 0, 0)` for the cardinal family.
    pub fn new(kind: KindName, ends: Ends, points: Vec<DVec3>, tangents: Vec<DVec3>) -> Curve {
        let cardinal = matches!(
            kind,
            KindName::Cardinal | KindName::CatmullRom | KindName::KochanekBartels
        );
        let n = points.len();
        Curve {
            kind,
            ends,
            points,
            tangents,
            tcb: if cardinal {
                vec![Tcb::default()]
            } else {
                vec![]
            },
            alpha: 0.0,
            nurbs: (kind == KindName::Nurbs).then(|| crate::nurbs::Nurbs::clamped(n)),
            end_tangents: None,
            times: None,
            sampling: Sampling::PerSegment(DEFAULT_SAMPLES),
            spacing: Spacing::Parameter,
            color: PALETTE[0],
            style: Style::default(),
        }
    }
}

impl Curve {
    /// The curve's origin ([`crate::origin::origin_of`] its positions, not its derivative
    /// entries): control values are evaluated relative to it.
    pub fn origin(&self) -> DVec3 {
        crate::origin::origin_of_every(&self.points, crate::origin::position_step(self.kind))
    }

    /// The curve's points with its positions moved by `−origin` into `out` (cleared first).
    pub fn relative_into(&self, origin: DVec3, out: &mut Vec<DVec3>) {
        let step = crate::origin::position_step(self.kind);
        crate::origin::relative_into(&self.points, step, origin, out);
    }
}

/// A scene whose every field is checked: the curves in the form the evaluators take, with
/// tolerances still in pixels, and the view only if the scene gives one. `Scene::validate`
/// (`crate::view`) frames it into a `ValidScene`.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Background RGBA.
    pub background: [f32; 4],
    /// The view rectangle `(min, max)` the scene gives, in scene units.
    pub view: Option<([f64; 2], [f64; 2])>,
    /// The curves.
    pub curves: Vec<Curve>,
    /// The perspective camera, if any (then `view` is unused).
    pub camera: Option<Camera>,
    /// Samples per pixel: 1 or 4.
    pub msaa: u32,
    /// Analytic anti-aliasing.
    pub antialias: bool,
    /// The movers of the curves that have one, in curve order (`splinetess animate`).
    pub movers: Vec<Mover>,
    /// The title drawn at the top, if any (drawn by `crate::text`).
    pub title: Option<String>,
    /// Each curve's legend label, if any (same order as `curves`).
    pub labels: Vec<Option<String>>,
}
