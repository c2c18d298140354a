//! The serde types of a scene file, as written, and the JSON Schema derived from them.

use super::*;
use crate::camera::Camera;
use crate::kind::{Ends, KindName};
use crate::style::{Cap, Colormap, Join, Markers};
use serde::{Deserialize, Serialize};

/// A colour: `"#rrggbb"`, `"#rrggbbaa"` or `[r, g, b]` / `[r, g, b, a]` floats in `[0, 1]`.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(untagged)]
pub enum ColorSpec {
    /// `#rrggbb` or `#rrggbbaa`.
    Hex(String),
    /// Floats in `[0, 1]`.
    Floats(Vec<f64>),
}

/// By the JSON type, without serde's buffering of untagged enums (which copies every value
/// before trying each variant).
impl<'de> Deserialize<'de> for ColorSpec {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<ColorSpec, D::Error> {
        struct Visit;
        impl<'de> serde::de::Visitor<'de> for Visit {
            type Value = ColorSpec;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("a colour (\"#rrggbb\", \"#rrggbbaa\" or an array of 3 or 4 numbers)")
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<ColorSpec, E> {
                Ok(ColorSpec::Hex(v.to_owned()))
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> Result<ColorSpec, A::Error> {
                let mut v = Vec::with_capacity(4);
                while let Some(x) = seq.next_element::<f64>()? {
                    v.push(x);
                }
                Ok(ColorSpec::Floats(v))
            }
        }
        d.deserialize_any(Visit)
    }
}

/// The 2D view rectangle in scene units.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(remote = "Self", deny_unknown_fields)]
pub struct ViewSpec {
    /// Lower-left corner `[x, y]`.
    pub min: [f64; 2],
    /// Upper-right corner `[x, y]`.
    pub max: [f64; 2],
}

/// Vertex spacing along a curve.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(rename_all = "kebab-case")]
pub enum SpacingName {
    /// Equal steps of the curve parameter (the default).
    #[default]
    Parameter,
    /// Equal steps of arc length.
    ArcLength,
}

/// One curve as written in a scene file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(remote = "Self", deny_unknown_fields)]
pub struct CurveSpec {
    /// The curve kind.
    pub kind: KindName,
    /// Control points, `[x, y]` or `[x, y, z]`.
    pub points: Vec<Coords>,
    /// Hermite only: one tangent per point.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tangents: Option<Vec<Coords>>,
    /// Cardinal and Kochanek-Bartels: tension `t` (default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tension: Option<f64>,
    /// Cardinal and Kochanek-Bartels: bias `b` (default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bias: Option<f64>,
    /// Kochanek-Bartels: continuity `c` (default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub continuity: Option<f64>,
    /// Kochanek-Bartels: `[t, b, c]` per point, replacing the per-curve values.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tcb: Option<Vec<[f64; 3]>>,
    /// Catmull-Rom, cardinal and Kochanek-Bartels: the knot-spacing exponent α in [0, 1], knot
    /// intervals `|p_{j+1} − p_j|^α`: 0 uniform (default), 0.5 centripetal (no cusps or
    /// self-intersections within a segment), 1 chordal.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "schema", schemars(range(min = 0, max = 1)))]
    pub alpha: Option<f64>,
    /// NURBS: the degree `k`, 1, 2 or 3 (default 3).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "schema", schemars(range(min = 1, max = 3)))]
    pub degree: Option<u32>,
    /// NURBS: the knot vector, non-decreasing, a knot at most `k + 1` times at the ends of the
    /// domain and `k` times inside it. Open curves:
    /// `n + k + 1` knots (scipy's `BSpline` convention), or `n + k − 1` as OpenNURBS writes them
    /// (without the first and last knot, which are then taken equal to their neighbours);
    /// default clamped uniform. Closed (periodic) curves: the `n + 1` knots of one period, the
    /// last the return to the first point; default `0, 1, …, n`. The curve parameter `t` is the
    /// knot value.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub knots: Option<Vec<f64>>,
    /// NURBS: one weight per point, each > 0 (default: all 1, a non-rational B-spline).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub weights: Option<Vec<f64>>,
    /// NURBS: the points are given pre-weighted, `(w·x, w·y, w·z)`, as some CAD files store
    /// them; default false (the points are the positions themselves).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub weighted_points: Option<bool>,
    /// Natural with `ends: clamped`: the tangent at the first point.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start_tangent: Option<Coords>,
    /// Natural with `ends: clamped`: the tangent at the last point.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub end_tangent: Option<Coords>,
    /// Keyframe time of each point, strictly increasing (closed curves: one more, the return to
    /// the first point); `bezier`: of each joint (segment ends: `p_0, p_3, p_6, …`). Linear,
    /// hermite, cardinal family, natural and bezier only.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub times: Option<Vec<f64>>,
    /// End condition (default: `open`; natural: `natural`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ends: Option<Ends>,
    /// Samples per segment `S` (default in a scene: adaptive at [`DEFAULT_TOLERANCE_PX`], or 16
    /// for Lagrange and arc-length spacing).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub samples_per_segment: Option<u32>,
    /// One vertex per frame of this length (in `times` units, or segments without times),
    /// instead of `samples_per_segment`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frame_step: Option<f64>,
    /// Adaptive sampling instead of `samples_per_segment`: the largest distance between the curve
    /// and its polyline, in pixels of the output image (Wang's formula per segment).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tolerance: Option<f64>,
    /// `parameter` (default) or `arc-length`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spacing: Option<SpacingName>,
    /// Easing of arc-length spacing: `linear` (default) or `in-out`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ease: Option<Ease>,
    /// Line colour (default: the palette, by curve index).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub color: Option<ColorSpec>,
    /// Stroke width in pixels (default 1.5).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub width: Option<f64>,
    /// `miter`, `bevel` or `round` (default).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub join: Option<Join>,
    /// `butt`, `square` or `round` (default).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cap: Option<Cap>,
    /// Miter limit (default 4): longer miters become bevels.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub miter_limit: Option<f64>,
    /// Two colours: from the first vertex to the last, linear in the curve parameter.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gradient: Option<Vec<ColorSpec>>,
    /// `speed`: colour by `|f′|` through `colormap`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub color_by: Option<ColorBy>,
    /// Colour map for `color_by` (default `balanced`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub colormap: Option<Colormap>,
    /// Speeds at the two ends of the colour map (default: 0 and the curve's fastest vertex).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed_range: Option<[f64; 2]>,
    /// `none` (default), `points` (rings at control points), `joints` (dots at segment joints)
    /// or `both`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub markers: Option<Markers>,
    /// Marker diameter in pixels (default 7).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub marker_size: Option<f64>,
    /// Draw the control polygon beneath the curve (default false).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub control_polygon: Option<bool>,
    /// An object moving along the curve in `splinetess animate` (ignored by `render`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mover: Option<MoverSpec>,
    /// The curve's name in the legend (below the title, beside a swatch of its colour).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub label: Option<String>,
    /// Fill colour: the inside of the curve (an open curve is closed by a straight line from
    /// its last vertex to its first), drawn under its stroke (default: no fill).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fill: Option<ColorSpec>,
    /// `nonzero` (default) or `evenodd`: which windings of the fill's contours are inside.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fill_rule: Option<crate::style::FillRule>,
    /// Curves with the same group (any integer) are filled together as one shape, so that a
    /// glyph's contours or an SVG path's subpaths make holes by the rule; the group's fill,
    /// rule and place in the painting order are its first curve's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fill_group: Option<i64>,
    /// `none`: no stroke (a fill alone).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stroke: Option<StrokeSpec>,
}

/// Mover size in pixels when the scene gives none.
pub const DEFAULT_MOVER_SIZE: f64 = 12.0;
/// Mover colour when the scene gives none.
pub const DEFAULT_MOVER_COLOR: [f32; 4] = [1.0, 1.0, 1.0, 1.0];

/// What a mover looks like.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(rename_all = "kebab-case")]
pub enum MoverShape {
    /// A filled disc `size` pixels across.
    #[default]
    Dot,
    /// A triangle `size` pixels long pointing along the velocity, centred on its centroid.
    Arrow,
}

/// A mover as written in a scene file: `{"shape": "arrow", "size": 12, "color": "#ffffff",
/// "trail": 0.5, "ghosts": true}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(remote = "Self", deny_unknown_fields)]
pub struct MoverSpec {
    /// `dot` (default) or `arrow`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shape: Option<MoverShape>,
    /// Size in pixels (default 12): the dot's diameter, the arrow's length.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub size: Option<f64>,
    /// Colour (default white).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub color: Option<ColorSpec>,
    /// Seconds (time units) of recent path drawn behind the mover, fading out.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub trail: Option<f64>,
    /// Draw the mover, faded, at every key time (default false).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ghosts: Option<bool>,
    /// Keyed rotations that turn an arrow (glTF rotation channels): it points along `axis`
    /// turned by the rotation at the frame's time instead of along the velocity.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub facing: Option<FacingSpec>,
}

/// How a facing's rotations are interpolated between keys (glTF's sampler modes).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(rename_all = "kebab-case")]
pub enum FacingInterpolation {
    /// Spherical linear interpolation along the shorter arc: `slerp(q_k, q_{k+1}, u)`.
    #[default]
    Linear,
    /// `q_k` held until `t_{k+1}`.
    Step,
    /// Per component the cubic Hermite `h00·q_k + h10·Δt·b_k + h01·q_{k+1} + h11·Δt·a_{k+1}`,
    /// normalised (glTF's `CUBICSPLINE`: `rotations` holds in-tangent `a_k`, value `q_k`,
    /// out-tangent `b_k` per key).
    Cubic,
}

/// A mover's keyed rotations: `{"times": [0, 1], "rotations": [[0, 0, 0, 1], [0, 0, 0.7071,
/// 0.7071]], "axis": [1, 0, 0]}`. Before the first key and after the last the end's rotation
/// holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(remote = "Self", deny_unknown_fields)]
pub struct FacingSpec {
    /// Key times, strictly increasing, in the curve's time units (at least one).
    pub times: Vec<f64>,
    /// Unit quaternions `[x, y, z, w]` (glTF's order), one per key (`cubic`: three).
    pub rotations: Vec<[f64; 4]>,
    /// `linear` (default), `step` or `cubic`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub interpolation: Option<FacingInterpolation>,
    /// The arrow's direction in the mover's own frame, before the rotation (default `[1, 0,
    /// 0]`; glTF import writes `[0, 0, 1]`, glTF's forward).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub axis: Option<[f64; 3]>,
}

/// What `color_by` colours a curve by.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(rename_all = "kebab-case")]
pub enum ColorBy {
    /// `|f′|`: with respect to u, or time when the curve has `times`.
    Speed,
}

impl CurveSpec {
    /// A curve of `kind` through `points` with every optional field unset.
    pub fn new<P: Into<Coords>>(kind: KindName, points: impl IntoIterator<Item = P>) -> CurveSpec {
        CurveSpec {
            kind,
            points: points.into_iter().map(Into::into).collect(),
            tangents: None,
            tension: None,
            bias: None,
            continuity: None,
            tcb: None,
            alpha: None,
            degree: None,
            knots: None,
            weights: None,
            weighted_points: None,
            start_tangent: None,
            end_tangent: None,
            times: None,
            ends: None,
            samples_per_segment: None,
            frame_step: None,
            tolerance: None,
            spacing: None,
            ease: None,
            color: None,
            width: None,
            join: None,
            cap: None,
            miter_limit: None,
            gradient: None,
            color_by: None,
            colormap: None,
            speed_range: None,
            markers: None,
            marker_size: None,
            control_polygon: None,
            mover: None,
            label: None,
            fill: None,
            fill_rule: None,
            fill_group: None,
            stroke: None,
        }
    }
}

/// A curve's `stroke`: only `none` (a fill alone) for now.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(rename_all = "kebab-case")]
pub enum StrokeSpec {
    /// No stroke.
    None,
}

/// A scene as written in a JSON file.
///
/// ```
/// let scene = splinetess::Scene::from_json(
///     r##"{"width": 256, "height": 128, "curves": [
///         {"kind": "catmull-rom", "points": [[0, 0], [1, 2], [3, 2], [4, 0]], "width": 3}]}"##,
/// )?;
/// let valid = scene.validate()?;
/// assert_eq!((valid.width, valid.curves[0].style.width), (256, 3.0));
/// assert!(splinetess::Scene::from_json(r#"{"curves": [], "widht": 1}"#).is_err());
/// # Ok::<(), splinetess::SceneError>(())
/// ```
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(remote = "Self", deny_unknown_fields)]
pub struct Scene {
    /// The JSON Schema of the format, for editors (`splinetess schema` writes it); not read.
    #[serde(rename = "$schema", default, skip_serializing_if = "Option::is_none")]
    pub schema: Option<String>,
    /// Image width in pixels, 1 to 16384 (default 512).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "schema", schemars(range(min = 1, max = 16384)))]
    pub width: Option<u32>,
    /// Image height in pixels, 1 to 16384 (default 512).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "schema", schemars(range(min = 1, max = 16384)))]
    pub height: Option<u32>,
    /// Background colour (default `#101018`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub background: Option<ColorSpec>,
    /// View rectangle (default: bounding box of all points plus 5 %, aspect kept).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub view: Option<ViewSpec>,
    /// A perspective or orthographic camera for 3D trajectories (default: the 2D `view` of x
    /// and y).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub camera: Option<Camera>,
    /// Multisample anti-aliasing: 1 (default) or 4 samples per pixel, resolved before readback.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub msaa: Option<u32>,
    /// Analytic anti-aliasing from the distance to the centre line (default true).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub antialias: Option<bool>,
    /// A title drawn centred at the top of the image.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub title: Option<String>,
    /// The curves, drawn in order.
    pub curves: Vec<CurveSpec>,
}

/// The objects of the format as JSON objects only, as the schema has them: serde's derived
/// `Deserialize` of a struct also takes an array of its fields in order (`"view": [[0, 0], [2,
/// 2]]`), a second language no schema describes. Each type derives its serde code as inherent
/// functions (`#[serde(remote = "Self")]`); the traits here call them, through a visitor that
/// accepts a map alone.
macro_rules! objects_only {
    ($($t:ty),*) => {$(
        impl Serialize for $t {
            fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                <$t>::serialize(self, s)
            }
        }

        impl<'de> Deserialize<'de> for $t {
            fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<$t, D::Error> {
                struct Object;
                impl<'de> serde::de::Visitor<'de> for Object {
                    type Value = $t;
                    fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                        f.write_str("an object")
                    }
                    fn visit_map<A: serde::de::MapAccess<'de>>(self, map: A) -> Result<$t, A::Error> {
                        <$t>::deserialize(serde::de::value::MapAccessDeserializer::new(map))
                    }
                }
                d.deserialize_map(Object)
            }
        }
    )*};
}

objects_only!(Scene, CurveSpec, ViewSpec, MoverSpec, FacingSpec, Camera);
