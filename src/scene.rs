//! The scene format (JSON) and its validation into [`Curve`]s.
//!
//! Every field but `curves`, `kind` and `points` is optional; the defaults are the `DEFAULT_*`
//! constants below. Unknown fields are rejected so that a typo never passes silently.

use crate::check::Problem;
use crate::error::SceneError;
use crate::kind::{Ends, KindName, Tcb};
use crate::style::{self, Camera, Cap, Colormap, Join, Markers, Paint, Style};
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// Image width when the scene gives none.
pub const DEFAULT_WIDTH: u32 = 512;
/// Image height when the scene gives none.
pub const DEFAULT_HEIGHT: u32 = 512;
/// Background when the scene gives none.
pub const DEFAULT_BACKGROUND: [f32; 4] = [16.0 / 255.0, 16.0 / 255.0, 24.0 / 255.0, 1.0];
/// Samples per segment when a curve gives no sampling and no image is known (`Curve::new`,
/// `CurveSpec::validate`), and in a scene for Lagrange curves and arc-length spacing.
pub const DEFAULT_SAMPLES: u32 = 16;
/// Tolerance in pixels of a scene's curves that give no sampling (and support `tolerance`):
/// adaptive sampling within a tenth of a pixel of the curve, smooth at any image size; a
/// straight segment (every `linear` one) gets one sample. (At 0.25 px a polyline's direction
/// turns by up to `8·tol/L` between pieces `L` pixels long, which shows as corners on long
/// gentle curves: 7° every 15 px on the `quadratic` golden.)
pub const DEFAULT_TOLERANCE_PX: f64 = 0.1;
/// Largest accepted `samples_per_segment`.
pub const MAX_SAMPLES: u32 = 4096;
/// Loop iterations one GPU invocation may spend: lavapipe and llvmpipe (Mesa 22) end a shader's
/// loops after 65535 iterations in all, silently; the limits below keep every mode inside it.
pub const LOOP_BUDGET: u64 = 60_000;
/// Largest `samples_per_segment` with arc-length spacing (each vertex inverts the length table).
pub const MAX_ARC_SAMPLES: u32 = 256;

/// Largest `samples_per_segment` of a Lagrange curve of `n` points: a dozen evaluations per
/// vertex when arc length is computed, seventy with arc-length spacing, each counted as three
/// loops over `n` values (the barycentric form's; the Chebyshev spans evaluated since loop
/// once, so the limit is conservative and unchanged).
pub fn lagrange_max_samples(n: usize, arc_length: bool) -> u32 {
    let per_vertex = if arc_length { 70 } else { 12 } * (3 * n as u64 + 2);
    ((LOOP_BUDGET / per_vertex).saturating_sub(1)).clamp(1, MAX_SAMPLES as u64) as u32
}
/// Most points of a Lagrange curve: equispaced interpolation of higher degree is hopelessly
/// ill-conditioned (the Lebesgue constant grows like 2ⁿ), in f32 on the GPU above all.
pub const MAX_LAGRANGE_POINTS: usize = 24;
/// Most vertices one curve may produce with `frame_step`.
pub const MAX_FRAMES: f64 = (1u64 << 24) as f64;
/// Smallest accepted `tolerance`, in pixels: below it no image would show a difference, and the
/// sample counts would only hit their clamp.
pub const MIN_TOLERANCE_PX: f64 = 0.001;
/// Largest accepted magnitude of a tangent, parameter or time, and of a point's offset from its
/// curve's origin ([`crate::origin`]): the GPU computes in f32, whose range ends near 3.4e38,
/// and squared lengths (speeds, arc lengths) of values up to a few times this bound must stay
/// inside it: (6·10¹⁸)²·3 ≈ 1.1e38.
pub const MAX_COORDINATE: f64 = 1e18;
/// Largest accepted magnitude of a point's coordinate: anywhere in f64's range with room for
/// the differences and box centres taken in f64. Curves are evaluated relative to their own
/// origin, so only their extent meets [`MAX_COORDINATE`].
pub const MAX_WORLD_COORDINATE: f64 = 1e300;
/// Largest accepted image side in pixels (the device may allow less; the renderer checks that too).
pub const MAX_IMAGE_SIDE: u32 = 16384;
/// Margin around the points' bounding box of the default view, as a fraction of its size.
pub const VIEW_MARGIN: f64 = 0.05;

/// Colours of curves that give none, in order (cycled).
pub const PALETTE: [[f32; 4]; 8] = [
    [1.0, 0.533, 0.0, 1.0],
    [0.259, 0.647, 0.961, 1.0],
    [0.4, 0.733, 0.416, 1.0],
    [0.937, 0.325, 0.314, 1.0],
    [0.671, 0.278, 0.737, 1.0],
    [1.0, 0.933, 0.345, 1.0],
    [0.149, 0.776, 0.855, 1.0],
    [0.925, 0.251, 0.478, 1.0],
];

/// A colour: `"#rrggbb"`, `"#rrggbbaa"` or `[r, g, b]` / `[r, g, b, a]` floats in `[0, 1]`.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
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
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ViewSpec {
    /// Lower-left corner `[x, y]`.
    pub min: [f64; 2],
    /// Upper-right corner `[x, y]`.
    pub max: [f64; 2],
}

/// Vertex spacing along a curve.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "kebab-case")]
pub enum SpacingName {
    /// Equal steps of the curve parameter (the default).
    #[default]
    Parameter,
    /// Equal steps of arc length.
    ArcLength,
}

/// Easing of arc-length spacing over the whole curve.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema,
)]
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

/// A point or vector as a scene file writes it: `[x, y]` or `[x, y, z]`. Up to three
/// coordinates are held inline, so that a scene of a million points parses without a million
/// allocations; a longer list is kept whole, for validation to report its length.
#[derive(Clone)]
pub struct Coords(CoordsRepr);

#[derive(Clone)]
enum CoordsRepr {
    Inline { len: u8, values: [f64; 3] },
    Long(Vec<f64>),
}

impl Coords {
    /// The coordinates as written.
    pub fn as_slice(&self) -> &[f64] {
        match &self.0 {
            CoordsRepr::Inline { len, values } => &values[..usize::from(*len)],
            CoordsRepr::Long(v) => v,
        }
    }

    /// The coordinates, to change in place.
    pub fn as_mut_slice(&mut self) -> &mut [f64] {
        match &mut self.0 {
            CoordsRepr::Inline { len, values } => &mut values[..usize::from(*len)],
            CoordsRepr::Long(v) => v,
        }
    }
}

/// A `Coords` reads and writes as the slice of its coordinates, as the `Vec<f64>` it replaces.
impl std::ops::Deref for Coords {
    type Target = [f64];
    fn deref(&self) -> &[f64] {
        self.as_slice()
    }
}

impl std::ops::DerefMut for Coords {
    fn deref_mut(&mut self) -> &mut [f64] {
        self.as_mut_slice()
    }
}

impl From<&[f64]> for Coords {
    fn from(v: &[f64]) -> Coords {
        if v.len() > 3 {
            return Coords(CoordsRepr::Long(v.to_vec()));
        }
        let mut values = [0.0; 3];
        values[..v.len()].copy_from_slice(v);
        Coords(CoordsRepr::Inline {
            len: v.len() as u8,
            values,
        })
    }
}

impl From<Vec<f64>> for Coords {
    fn from(v: Vec<f64>) -> Coords {
        Coords::from(v.as_slice())
    }
}

impl<const N: usize> From<[f64; N]> for Coords {
    fn from(v: [f64; N]) -> Coords {
        Coords::from(v.as_slice())
    }
}

impl PartialEq for Coords {
    fn eq(&self, other: &Coords) -> bool {
        self.as_slice() == other.as_slice()
    }
}

impl std::fmt::Debug for Coords {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.as_slice().fmt(f)
    }
}

impl Serialize for Coords {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        self.as_slice().serialize(s)
    }
}

impl<'de> Deserialize<'de> for Coords {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Coords, D::Error> {
        struct Visit;
        impl<'de> serde::de::Visitor<'de> for Visit {
            type Value = Coords;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                // The words of `Vec<f64>`'s visitor, which error messages rewrite.
                f.write_str("a sequence")
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> Result<Coords, A::Error> {
                let (mut values, mut len) = ([0.0; 3], 0);
                while let Some(x) = seq.next_element::<f64>()? {
                    if len == 3 {
                        // A fourth coordinate: the list is kept whole, allocated only now.
                        let mut long = values.to_vec();
                        long.push(x);
                        while let Some(x) = seq.next_element::<f64>()? {
                            long.push(x);
                        }
                        return Ok(Coords(CoordsRepr::Long(long)));
                    }
                    values[len] = x;
                    len += 1;
                }
                Ok(Coords(CoordsRepr::Inline {
                    len: len as u8,
                    values,
                }))
            }
        }
        d.deserialize_seq(Visit)
    }
}

impl schemars::JsonSchema for Coords {
    fn inline_schema() -> bool {
        true
    }

    fn schema_name() -> std::borrow::Cow<'static, str> {
        "Coords".into()
    }

    fn json_schema(generator: &mut schemars::SchemaGenerator) -> schemars::Schema {
        <Vec<f64>>::json_schema(generator)
    }
}

/// One curve as written in a scene file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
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
    /// Natural with `ends: clamped`: the tangent at the first point.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start_tangent: Option<Coords>,
    /// Natural with `ends: clamped`: the tangent at the last point.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub end_tangent: Option<Coords>,
    /// Keyframe time of each point, strictly increasing (closed curves: one more, the return to
    /// the first point). Hermite, cardinal family and natural only.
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
}

/// Mover size in pixels when the scene gives none.
pub const DEFAULT_MOVER_SIZE: f64 = 12.0;
/// Mover colour when the scene gives none.
pub const DEFAULT_MOVER_COLOR: [f32; 4] = [1.0, 1.0, 1.0, 1.0];

/// What a mover looks like.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema,
)]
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
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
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
}

/// A validated mover.
#[derive(Debug, Clone, Copy, PartialEq)]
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
}

impl MoverSpec {
    /// Validates the mover of curve `curve`.
    pub fn validate(&self, curve: usize) -> Result<Mover, SceneError> {
        let range = |field: &'static str, value: f64, range: &str| SceneError::StyleRange {
            curve,
            field,
            range: range.into(),
            value,
        };
        let size = self.size.unwrap_or(DEFAULT_MOVER_SIZE);
        if !(size > 0.0 && size <= style::MAX_MARKER_SIZE) {
            let max = style::MAX_MARKER_SIZE;
            return Err(range("mover.size", size, &format!("in (0, {max}] pixels")));
        }
        let trail = self.trail.unwrap_or(0.0);
        if !(0.0..=MAX_COORDINATE).contains(&trail) {
            let why = format!("a finite time span in [0, {MAX_COORDINATE:e}]");
            return Err(range("mover.trail", trail, &why));
        }
        let color = match &self.color {
            Some(c) => parse_color(c).map_err(|why| SceneError::Color {
                place: format!("curve {curve} mover"),
                why,
            })?,
            None => DEFAULT_MOVER_COLOR,
        };
        Ok(Mover {
            curve,
            shape: self.shape.unwrap_or_default(),
            size,
            color,
            trail,
            ghosts: self.ghosts.unwrap_or(false),
        })
    }
}

/// What `color_by` colours a curve by.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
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
        }
    }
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
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// The JSON Schema of the format, for editors (`splinetess schema` writes it); not read.
    #[serde(rename = "$schema", default, skip_serializing_if = "Option::is_none")]
    pub schema: Option<String>,
    /// Image width in pixels, 1 to 16384 (default 512).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(range(min = 1, max = 16384))]
    pub width: Option<u32>,
    /// Image height in pixels, 1 to 16384 (default 512).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(range(min = 1, max = 16384))]
    pub height: Option<u32>,
    /// Background colour (default `#101018`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub background: Option<ColorSpec>,
    /// View rectangle (default: bounding box of all points plus 5 %, aspect kept).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub view: Option<ViewSpec>,
    /// A perspective camera for 3D trajectories (default: the orthographic `view` of x and y).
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
            end_tangents: None,
            times: None,
            sampling: Sampling::PerSegment(DEFAULT_SAMPLES),
            spacing: Spacing::Parameter,
            color: PALETTE[0],
            style: Style::default(),
        }
    }
}

/// A validated scene.
#[derive(Debug, Clone, PartialEq)]
pub struct ValidScene {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Background RGBA.
    pub background: [f32; 4],
    /// View rectangle `(min, max)` in scene units, aspect matched to the image.
    pub view: ([f64; 2], [f64; 2]),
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
    /// The title drawn at the top, if any ([`crate::text`]).
    pub title: Option<String>,
    /// Each curve's legend label, if any (same order as `curves`).
    pub labels: Vec<Option<String>>,
}

/// The JSON Schema (draft 2020-12) of the scene format, generated from [`Scene`]'s types: what
/// `splinetess schema` prints and `scene.schema.json` holds.
pub fn json_schema() -> String {
    let mut schema = schemars::schema_for!(Scene);
    schema.insert("title".into(), "splinetess scene".into());
    let mut value = schema.to_value();
    strip_examples(&mut value);
    let mut text = serde_json::to_string_pretty(&value).unwrap_or_default();
    text.push('\n');
    text
}

/// Descriptions come from doc comments: without their Rust examples, which mean nothing to an
/// editor's user.
fn strip_examples(v: &mut serde_json::Value) {
    match v {
        serde_json::Value::Object(map) => {
            if let Some(serde_json::Value::String(d)) = map.get_mut("description") {
                if let Some(i) = d.find("\n\n```") {
                    d.truncate(i);
                }
            }
            map.values_mut().for_each(strip_examples);
        }
        serde_json::Value::Array(list) => list.iter_mut().for_each(strip_examples),
        _ => {}
    }
}

/// Fewest curves a validating thread takes: below that a thread costs more than it saves.
const VALIDATE_RUN: usize = 4096;

impl Scene {
    /// Parses a scene from JSON text; errors carry line and column.
    pub fn from_json(text: &str) -> Result<Scene, SceneError> {
        crate::check::parse(text).map_err(|partial| {
            partial
                .problems
                .into_iter()
                .next()
                .map(|p| p.error)
                .or_else(|| crate::error::parse_scene_json::<Scene>(text).err())
                .unwrap_or(SceneError::NotAnObject { found: "invalid" })
        })
    }

    /// Checks every field and returns the curves in the form the tessellators take; the error
    /// is the first of [`Scene::validate_all`]'s.
    pub fn validate(&self) -> Result<ValidScene, SceneError> {
        self.validate_all()
            .map_err(|mut problems| problems.swap_remove(0).error)
    }

    /// [`Scene::validate`], with every problem: each scene field's, and each curve's first
    /// error of its geometry, its colour and its style (see [`crate::check`]).
    pub fn validate_all(&self) -> Result<ValidScene, Vec<Problem>> {
        let indices: Vec<usize> = (0..self.curves.len()).collect();
        self.validate_indexed(&indices)
    }

    /// Validation of a scene whose curve `k` is curve `indices[k]` of the file (the curves that
    /// parsed of one with errors).
    pub(crate) fn validate_indexed(&self, indices: &[usize]) -> Result<ValidScene, Vec<Problem>> {
        let mut errors: Vec<SceneError> = Vec::new();
        let width = self.width.unwrap_or(DEFAULT_WIDTH);
        let height = self.height.unwrap_or(DEFAULT_HEIGHT);
        for (name, v) in [("width", width), ("height", height)] {
            if v == 0 || v > MAX_IMAGE_SIDE {
                errors.push(SceneError::ImageSize {
                    name,
                    value: v,
                    max: MAX_IMAGE_SIDE,
                });
            }
        }
        let background = match &self.background {
            Some(c) => parse_color(c).unwrap_or_else(|why| {
                errors.push(SceneError::Color {
                    place: "background".into(),
                    why,
                });
                DEFAULT_BACKGROUND
            }),
            None => DEFAULT_BACKGROUND,
        };
        if let Some(t) = &self.title {
            if let Err(why) = check_text(t) {
                errors.push(SceneError::Text {
                    place: "title".into(),
                    why,
                });
            }
        }
        // Runs of curves checked on every thread, their results joined in order.
        let check = |(specs, indices): (&[CurveSpec], &[usize])| {
            let (mut curves, mut errors) = (Vec::with_capacity(specs.len()), Vec::new());
            for (c, &i) in specs.iter().zip(indices) {
                match c.validate_all(i) {
                    Ok(curve) => curves.push(curve),
                    Err(e) => errors.extend(e),
                }
                if let Some(why) = c.label.as_deref().and_then(|l| check_text(l).err()) {
                    errors.push(SceneError::Text {
                        place: format!("curves[{i}].label"),
                        why,
                    });
                }
            }
            (curves, errors)
        };
        let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
        let per = self.curves.len().div_ceil(threads).max(VALIDATE_RUN);
        let runs = self.curves.chunks(per).zip(indices.chunks(per)).collect();
        let mut curves = Vec::with_capacity(self.curves.len());
        for (run, run_errors) in crate::batch::run_jobs(runs, check) {
            curves.extend(run);
            errors.extend(run_errors);
        }
        let msaa = self.msaa.unwrap_or(1);
        if msaa != 1 && msaa != 4 {
            errors.push(SceneError::Msaa(msaa));
        }
        if let Some(cam) = &self.camera {
            if let Err(e) = check_camera(cam, self.view.is_some()) {
                errors.push(e);
            }
        }
        if let Some(v) = self.view {
            let ok = v.min.iter().chain(&v.max).all(|x| x.is_finite())
                && v.max[0] > v.min[0]
                && v.max[1] > v.min[1];
            if !ok {
                errors.push(SceneError::View {
                    min: v.min,
                    max: v.max,
                });
            }
        }
        let mut movers = Vec::new();
        for (c, &i) in self.curves.iter().zip(indices) {
            match c.mover.as_ref().map(|m| m.validate(i)) {
                Some(Ok(m)) => movers.push(m),
                Some(Err(e)) => errors.push(e),
                None => {}
            }
        }
        if !errors.is_empty() {
            return Err(errors
                .into_iter()
                .map(|error| Problem {
                    path: crate::check::path_of(&error),
                    error,
                })
                .collect());
        }
        let view = match self.view {
            Some(v) => (v.min, v.max),
            None => {
                // Movers reach half their size beyond the curve.
                let movers = self.curves.iter().filter_map(|c| c.mover.as_ref());
                let size = movers.map(|m| m.size.unwrap_or(DEFAULT_MOVER_SIZE) / 2.0);
                let reach = size.fold(0.0, f64::max);
                // The title and legend take a band at the top: the curves fit below it.
                let labels: Vec<&str> = self
                    .curves
                    .iter()
                    .filter_map(|c| c.label.as_deref())
                    .collect();
                let band = crate::text::top_band(self.title.as_deref(), &labels, width) as f64;
                let rest = (height as f64 - band).round() as u32;
                if band > 0.0 && rest >= height / 2 {
                    let (min, mut max) = view_around(&curves, reach, width, rest);
                    max[1] += band * (max[1] - min[1]) / rest as f64;
                    (min, max)
                } else {
                    view_around(&curves, reach, width, height)
                }
            }
        };
        // Tolerances are given in pixels: convert with the view's larger scene-units-per-pixel,
        // or, through a camera, with the pixel size at the nearest control point.
        let units_per_pixel = match &self.camera {
            None => ((view.1[0] - view.0[0]) / width as f64)
                .max((view.1[1] - view.0[1]) / height as f64),
            Some(cam) => {
                let eye = DVec3::from(cam.eye);
                let nearest = curves
                    .iter()
                    .flat_map(|c| &c.points)
                    .map(|p| (*p - eye).length())
                    .fold(f64::INFINITY, f64::min);
                let (centre, radius) = bounding_sphere(&curves);
                let near = ((centre - eye).length() + radius) * 1e-4;
                cam.units_per_pixel(nearest.max(near), height)
            }
        };
        for (c, spec) in curves.iter_mut().zip(&self.curves) {
            if spec.default_sampling() {
                c.sampling = Sampling::Tolerance(DEFAULT_TOLERANCE_PX);
            }
            if let Sampling::Tolerance(px) = c.sampling {
                c.sampling = Sampling::Tolerance(px * units_per_pixel);
            }
        }
        Ok(ValidScene {
            width,
            height,
            background,
            view,
            curves,
            camera: self.camera,
            msaa,
            antialias: self.antialias.unwrap_or(true),
            movers,
            title: self.title.clone(),
            labels: self.curves.iter().map(|c| c.label.clone()).collect(),
        })
    }
}

/// Most characters of a title or label (one line of the image).
pub const MAX_TEXT: usize = 200;

/// A title or label is one line of at most [`MAX_TEXT`] characters.
fn check_text(t: &str) -> Result<(), String> {
    if t.chars().any(char::is_control) {
        Err("must be one line without control characters".into())
    } else if t.chars().count() > MAX_TEXT {
        Err(format!(
            "must be at most {MAX_TEXT} characters, got {}",
            t.chars().count()
        ))
    } else {
        Ok(())
    }
}

/// A camera needs finite vectors, an eye away from its target, an up direction not along the
/// view direction, a field of view in `(0°, 180°)`, and no `view` beside it.
fn check_camera(cam: &Camera, has_view: bool) -> Result<(), SceneError> {
    let err = |why: &str| Err(SceneError::Camera(why.into()));
    if has_view {
        return err("`view` and `camera` exclude each other (the camera frames the image)");
    }
    let all = cam.eye.iter().chain(&cam.target).chain(&cam.up);
    if !all.clone().all(|x| x.is_finite()) || !cam.fov_y.is_finite() {
        return err("eye, target, up and fov_y must be finite");
    }
    if all.clone().any(|x| x.abs() > MAX_COORDINATE) {
        return err(&format!("coordinates must be within ±{MAX_COORDINATE:e}"));
    }
    let dir = DVec3::from(cam.target) - DVec3::from(cam.eye);
    let up = DVec3::from(cam.up);
    if dir.length() == 0.0 {
        return err("eye and target are the same point");
    }
    if up.length() == 0.0 {
        return err("up must not be zero or parallel to the view direction; it is zero");
    }
    if dir.normalize().cross(up.normalize()).length() < 1e-6 {
        let given = if cam.up == style::DEFAULT_UP {
            " (`up` defaults to [0, 0, 1], so a camera looking straight along z needs one)"
        } else {
            ""
        };
        return err(&format!(
            "up must not be zero or parallel to the view direction; up [{}, {}, {}] is parallel to it{given}: give an `up` across the view, e.g. [0, 1, 0]",
            cam.up[0], cam.up[1], cam.up[2]
        ));
    }
    if !(cam.fov_y > 0.0 && cam.fov_y < 180.0) {
        return err(&format!(
            "fov_y must be in (0, 180) degrees, got {}",
            cam.fov_y
        ));
    }
    Ok(())
}

/// Centre and radius of a sphere around every control point (the box's circumsphere).
pub fn bounding_sphere(curves: &[Curve]) -> (DVec3, f64) {
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    for p in curves.iter().flat_map(|c| &c.points) {
        lo = lo.min(*p);
        hi = hi.max(*p);
    }
    if !lo.is_finite() {
        return (DVec3::ZERO, 1.0);
    }
    ((lo + hi) * 0.5, ((hi - lo) * 0.5).length().max(1e-9))
}

/// serde_json appends " at line L column C"; the error type carries those separately.
fn vec3(curve: usize, what: &'static str, index: usize, v: &[f64]) -> Result<DVec3, SceneError> {
    let p = match v {
        [x, y] => DVec3::new(*x, *y, 0.0),
        [x, y, z] => DVec3::new(*x, *y, *z),
        _ => {
            return Err(SceneError::Dimension {
                curve,
                what,
                index,
                len: v.len(),
            })
        }
    };
    for x in p.to_array() {
        if what == "point" {
            // World coordinates: only the curve's extent is bounded (see `MAX_COORDINATE`).
            within(curve, what, index, x, MAX_WORLD_COORDINATE)?;
        } else {
            finite(curve, what, index, x)?;
        }
    }
    Ok(p)
}

fn finite(curve: usize, what: &'static str, index: usize, x: f64) -> Result<f64, SceneError> {
    within(curve, what, index, x, MAX_COORDINATE)
}

fn within(
    curve: usize,
    what: &'static str,
    index: usize,
    x: f64,
    max: f64,
) -> Result<f64, SceneError> {
    if !x.is_finite() {
        Err(SceneError::NotFinite { curve, what, index })
    } else if x.abs() > max {
        Err(SceneError::OutOfRange {
            curve,
            what,
            index,
            max,
        })
    } else {
        Ok(x)
    }
}

impl CurveSpec {
    /// Whether a scene samples this curve adaptively at [`DEFAULT_TOLERANCE_PX`]: it gives none
    /// of `samples_per_segment`, `frame_step` and `tolerance`, its kind supports a tolerance
    /// (all but Lagrange) and its spacing is by parameter.
    pub fn default_sampling(&self) -> bool {
        self.samples_per_segment.is_none()
            && self.frame_step.is_none()
            && self.tolerance.is_none()
            && self.kind != KindName::Lagrange
            && self.spacing.unwrap_or_default() == SpacingName::Parameter
    }

    /// Validates curve number `index` of a scene: the first of [`CurveSpec::validate_all`]'s
    /// errors.
    pub fn validate(&self, index: usize) -> Result<Curve, SceneError> {
        self.validate_all(index)
            .map_err(|mut errors| errors.swap_remove(0))
    }

    /// Validates curve number `index` of a scene, with the first error of each independent
    /// part: the geometry (points, ends, parameters, sampling), the colour and the style.
    pub fn validate_all(&self, index: usize) -> Result<Curve, Vec<SceneError>> {
        let color = match &self.color {
            Some(c) => parse_color(c).map_err(|why| SceneError::Color {
                place: format!("curve {index}"),
                why,
            }),
            None => Ok(PALETTE[index % PALETTE.len()]),
        };
        match (self.geometry(index), color, self.style(index)) {
            (Ok(curve), Ok(color), Ok(style)) => Ok(Curve {
                color,
                style,
                ..curve
            }),
            (g, c, s) => Err([g.err(), c.err(), s.err()].into_iter().flatten().collect()),
        }
    }

    /// Everything of a curve but its colour and style (left at their defaults).
    fn geometry(&self, index: usize) -> Result<Curve, SceneError> {
        let curve = index;
        let kind = self.kind;
        let not_for = |field: &'static str| SceneError::FieldNotForKind { curve, field, kind };
        let points = self
            .points
            .iter()
            .enumerate()
            .map(|(i, p)| vec3(curve, "point", i, p))
            .collect::<Result<Vec<_>, _>>()?;
        let step = crate::origin::position_step(kind);
        let positions = || points.iter().step_by(step);
        let origin = crate::origin::origin_of_every(&points, step);
        let extent = positions()
            .map(|p| (*p - origin).abs().max_element())
            .fold(0.0, f64::max);
        if extent > MAX_COORDINATE {
            return Err(SceneError::TooWide {
                curve,
                extent,
                max: MAX_COORDINATE,
            });
        }
        let n = points.len();
        let ends = self.ends.unwrap_or(kind.ends()[0]);
        if !kind.ends().contains(&ends) {
            return Err(SceneError::EndsNotForKind {
                curve,
                ends,
                kind,
                valid: kind
                    .ends()
                    .iter()
                    .map(|e| e.as_str())
                    .collect::<Vec<_>>()
                    .join(", "),
            });
        }
        let need = kind.min_points(ends);
        if n < need {
            return Err(SceneError::TooFewPoints {
                curve,
                kind,
                ends,
                points: n,
                need,
            });
        }
        let closed = ends == Ends::Closed;
        let pattern = match kind {
            KindName::Bezier if closed => Some((3, 0, "3k")),
            KindName::Bezier => Some((3, 1, "3k+1")),
            KindName::Quadratic if closed => Some((2, 0, "2k")),
            KindName::Quadratic => Some((2, 1, "2k+1")),
            KindName::QuadraticDerivatives => Some((
                3,
                0,
                "3k (position, first and second derivative per segment)",
            )),
            _ => None,
        };
        if let Some((m, r, form)) = pattern {
            if n % m != r {
                return Err(SceneError::PointPattern {
                    curve,
                    kind,
                    points: n,
                    form,
                });
            }
        }
        if kind == KindName::Lagrange && n > MAX_LAGRANGE_POINTS {
            return Err(SceneError::TooManyPoints {
                curve,
                kind,
                points: n,
                max: MAX_LAGRANGE_POINTS,
            });
        }
        let tangents = match (&self.tangents, kind) {
            (Some(t), KindName::Hermite) => {
                if t.len() != n {
                    return Err(SceneError::TangentCount {
                        curve,
                        tangents: t.len(),
                        points: n,
                    });
                }
                t.iter()
                    .enumerate()
                    .map(|(i, m)| vec3(curve, "tangent", i, m))
                    .collect::<Result<Vec<_>, _>>()?
            }
            (None, KindName::Hermite) => return Err(SceneError::MissingTangents { curve }),
            (Some(_), _) => return Err(not_for("tangents")),
            (None, _) => Vec::new(),
        };
        let cardinal = matches!(kind, KindName::Cardinal | KindName::KochanekBartels);
        let kb = kind == KindName::KochanekBartels;
        for (field, given, ok) in [
            ("tension", self.tension.is_some(), cardinal),
            ("bias", self.bias.is_some(), cardinal),
            ("continuity", self.continuity.is_some(), kb),
            ("tcb", self.tcb.is_some(), kb),
        ] {
            if given && !ok {
                return Err(not_for(field));
            }
        }
        let tcb = if let Some(per_point) = &self.tcb {
            if self.tension.is_some() || self.bias.is_some() || self.continuity.is_some() {
                return Err(SceneError::Conflict {
                    curve,
                    a: "tcb",
                    b: "tension/bias/continuity",
                });
            }
            if per_point.len() != n {
                return Err(SceneError::Count {
                    curve,
                    field: "tcb",
                    given: per_point.len(),
                    need: n,
                });
            }
            per_point
                .iter()
                .enumerate()
                .map(|(i, [t, b, c])| {
                    Ok(Tcb {
                        tension: finite(curve, "tcb", i, *t)?,
                        bias: finite(curve, "tcb", i, *b)?,
                        continuity: finite(curve, "tcb", i, *c)?,
                    })
                })
                .collect::<Result<Vec<_>, SceneError>>()?
        } else if cardinal || kind == KindName::CatmullRom {
            vec![Tcb {
                tension: finite(curve, "tension", 0, self.tension.unwrap_or(0.0))?,
                bias: finite(curve, "bias", 0, self.bias.unwrap_or(0.0))?,
                continuity: finite(curve, "continuity", 0, self.continuity.unwrap_or(0.0))?,
            }]
        } else {
            vec![]
        };
        let end_tangents = match (&self.start_tangent, &self.end_tangent) {
            (None, None) if ends == Ends::Clamped => {
                return Err(SceneError::MissingEndTangents { curve })
            }
            (None, None) => None,
            (Some(a), Some(b)) if ends == Ends::Clamped => Some([
                vec3(curve, "start_tangent", 0, a)?,
                vec3(curve, "end_tangent", 0, b)?,
            ]),
            (Some(_), Some(_)) | (Some(_), None) | (None, Some(_)) if ends != Ends::Clamped => {
                return Err(SceneError::EndTangentsNeedClamped { curve })
            }
            _ => return Err(SceneError::MissingEndTangents { curve }),
        };
        let times = match &self.times {
            None => None,
            Some(_) if !kind.takes_times() => return Err(not_for("times")),
            Some(t) => {
                let need = if closed { n + 1 } else { n };
                if t.len() != need {
                    return Err(SceneError::Count {
                        curve,
                        field: "times",
                        given: t.len(),
                        need,
                    });
                }
                for (i, x) in t.iter().enumerate() {
                    finite(curve, "time", i, *x)?;
                    if i > 0 && *x <= t[i - 1] {
                        return Err(SceneError::TimesNotIncreasing {
                            curve,
                            index: i,
                            value: *x,
                            previous: t[i - 1],
                        });
                    }
                }
                Some(t.clone())
            }
        };
        let given = [
            ("samples_per_segment", self.samples_per_segment.is_some()),
            ("frame_step", self.frame_step.is_some()),
            ("tolerance", self.tolerance.is_some()),
        ];
        let chosen: Vec<&'static str> = given.iter().filter(|g| g.1).map(|g| g.0).collect();
        if chosen.len() > 1 {
            return Err(SceneError::Conflict {
                curve,
                a: chosen[0],
                b: chosen[1],
            });
        }
        if let Some(tol) = self.tolerance {
            if !(tol.is_finite() && tol >= MIN_TOLERANCE_PX) {
                return Err(SceneError::Tolerance {
                    curve,
                    value: tol,
                    min: MIN_TOLERANCE_PX,
                });
            }
            if kind == KindName::Lagrange {
                return Err(not_for("tolerance"));
            }
        }
        let sampling = match (self.samples_per_segment, self.frame_step) {
            _ if self.tolerance.is_some() => {
                // In pixels here; `Scene::validate` converts to scene units once the view is known.
                Sampling::Tolerance(self.tolerance.unwrap_or(1.0))
            }
            (Some(_), Some(_)) => {
                return Err(SceneError::Conflict {
                    curve,
                    a: "samples_per_segment",
                    b: "frame_step",
                })
            }
            (_, Some(step)) => {
                if !(step.is_finite() && step > 0.0) {
                    return Err(SceneError::FrameStep { curve, value: step });
                }
                let span = match &times {
                    Some(t) => t[t.len() - 1] - t[0],
                    None => crate::plan::segment_count(kind, ends, n) as f64,
                };
                let frames = span / step + 1.0;
                if frames > MAX_FRAMES {
                    return Err(SceneError::TooManyFrames {
                        curve,
                        frames,
                        max: MAX_FRAMES,
                        per: "curve",
                    });
                }
                Sampling::FrameStep(step)
            }
            (s, None) => {
                let samples = s.unwrap_or(DEFAULT_SAMPLES);
                if samples == 0 || samples > MAX_SAMPLES {
                    return Err(SceneError::Samples {
                        curve,
                        value: samples,
                        max: MAX_SAMPLES,
                    });
                }
                Sampling::PerSegment(samples)
            }
        };
        let spacing = match (self.spacing.unwrap_or_default(), self.ease) {
            (SpacingName::Parameter, Some(_)) => {
                return Err(SceneError::Conflict {
                    curve,
                    a: "ease",
                    b: "spacing \"parameter\" (ease needs spacing \"arc-length\")",
                })
            }
            (SpacingName::Parameter, None) => Spacing::Parameter,
            (SpacingName::ArcLength, _) if matches!(sampling, Sampling::Tolerance(_)) => {
                return Err(SceneError::Conflict {
                    curve,
                    a: "spacing \"arc-length\"",
                    b: "tolerance",
                })
            }
            (SpacingName::ArcLength, e) => Spacing::ArcLength(e.unwrap_or_default()),
        };
        // Limits that keep one GPU invocation inside lavapipe's loop budget (LOOP_BUDGET).
        let arc = matches!(spacing, Spacing::ArcLength(_));
        if let Sampling::PerSegment(samples) = sampling {
            let max = match (kind, arc) {
                (KindName::Lagrange, _) => lagrange_max_samples(n, arc),
                (_, true) => MAX_ARC_SAMPLES,
                _ => MAX_SAMPLES,
            };
            if samples > max {
                return Err(SceneError::SamplesForMode {
                    curve,
                    value: samples,
                    max,
                    mode: if kind == KindName::Lagrange {
                        "this lagrange curve"
                    } else {
                        "arc-length spacing"
                    },
                });
            }
        }
        if let Sampling::FrameStep(step) = sampling {
            let longest = match &times {
                Some(t) => t.windows(2).map(|w| w[1] - w[0]).fold(0.0, f64::max),
                None => 1.0,
            };
            let per_segment = longest / step + 1.0;
            if per_segment > MAX_SAMPLES as f64 {
                return Err(SceneError::TooManyFrames {
                    curve,
                    frames: per_segment,
                    max: MAX_SAMPLES as f64,
                    per: "segment",
                });
            }
            if arc {
                // The frames are shared out among the segments, each inverting the length.
                let segments = crate::plan::segment_count(kind, ends, n).max(1);
                let span = match &times {
                    Some(t) => t[t.len() - 1] - t[0],
                    None => segments as f64,
                };
                let per_segment = ((span / step).floor() + 1.0) / segments as f64;
                if per_segment.ceil() > MAX_ARC_SAMPLES as f64 {
                    return Err(SceneError::TooManyFrames {
                        curve,
                        frames: per_segment.ceil(),
                        max: MAX_ARC_SAMPLES as f64,
                        per: "segment with arc-length spacing",
                    });
                }
            }
        }
        Ok(Curve {
            kind,
            ends,
            points,
            tangents,
            tcb,
            end_tangents,
            times,
            sampling,
            spacing,
            color: PALETTE[0],
            style: Style::default(),
        })
    }

    /// Width, joins, caps, paint and markers, each checked against its range.
    fn style(&self, curve: usize) -> Result<Style, SceneError> {
        let check = |field: &'static str, value: f64, ok: bool, range: String| {
            if ok {
                Ok(value)
            } else {
                Err(SceneError::StyleRange {
                    curve,
                    field,
                    range,
                    value,
                })
            }
        };
        let width = self.width.unwrap_or(style::DEFAULT_WIDTH);
        let width = check(
            "width",
            width,
            width > 0.0 && width <= style::MAX_WIDTH,
            format!("in (0, {}] pixels", style::MAX_WIDTH),
        )?;
        let miter_limit = self.miter_limit.unwrap_or(style::DEFAULT_MITER_LIMIT);
        let miter_limit = check(
            "miter_limit",
            miter_limit,
            (1.0..=style::MAX_MITER_LIMIT).contains(&miter_limit),
            format!("in [1, {}]", style::MAX_MITER_LIMIT),
        )?;
        let marker_size = self.marker_size.unwrap_or(style::DEFAULT_MARKER_SIZE);
        let marker_size = check(
            "marker_size",
            marker_size,
            marker_size > 0.0 && marker_size <= style::MAX_MARKER_SIZE,
            format!("in (0, {}] pixels", style::MAX_MARKER_SIZE),
        )?;
        let paint = match (&self.gradient, self.color_by) {
            (Some(_), Some(_)) => {
                return Err(SceneError::Conflict {
                    curve,
                    a: "gradient",
                    b: "`color_by`",
                })
            }
            (Some(_), None) | (None, Some(_)) if self.color.is_some() => {
                return Err(SceneError::Conflict {
                    curve,
                    a: "color",
                    b: if self.gradient.is_some() {
                        "`gradient`"
                    } else {
                        "`color_by`"
                    },
                })
            }
            (Some(stops), None) => {
                if stops.len() != 2 {
                    return Err(SceneError::Count {
                        curve,
                        field: "gradient",
                        need: 2,
                        given: stops.len(),
                    });
                }
                let parse = |c: &ColorSpec| {
                    parse_color(c).map_err(|why| SceneError::Color {
                        place: format!("curve {curve} gradient"),
                        why,
                    })
                };
                Paint::Gradient {
                    from: parse(&stops[0])?,
                    to: parse(&stops[1])?,
                }
            }
            (None, Some(ColorBy::Speed)) => {
                if let Some([lo, hi]) = self.speed_range {
                    if !(lo.is_finite() && hi.is_finite() && lo >= 0.0 && hi > lo) {
                        return Err(SceneError::StyleRange {
                            curve,
                            field: "speed_range",
                            range: "two finite speeds with 0 <= low < high".into(),
                            value: hi,
                        });
                    }
                }
                Paint::Speed {
                    map: self.colormap.unwrap_or_default(),
                    range: self.speed_range,
                }
            }
            (None, None) => Paint::Solid,
        };
        if !matches!(paint, Paint::Speed { .. }) {
            let stray = if self.colormap.is_some() {
                Some("colormap")
            } else if self.speed_range.is_some() {
                Some("speed_range")
            } else {
                None
            };
            if let Some(a) = stray {
                return Err(SceneError::Conflict {
                    curve,
                    a,
                    b: "a curve without `color_by: speed`",
                });
            }
        }
        Ok(Style {
            width,
            join: self.join.unwrap_or_default(),
            cap: self.cap.unwrap_or_default(),
            miter_limit,
            paint,
            markers: self.markers.unwrap_or_default(),
            marker_size,
            control_polygon: self.control_polygon.unwrap_or(false),
        })
    }
}

/// Parses `#rrggbb`, `#rrggbbaa` or 3/4 floats in `[0, 1]`.
pub fn parse_color(c: &ColorSpec) -> Result<[f32; 4], String> {
    match c {
        ColorSpec::Hex(s) => {
            let hex = s
                .strip_prefix('#')
                .ok_or_else(|| format!("{s:?} does not start with '#'"))?;
            if !(hex.len() == 6 || hex.len() == 8) || !hex.bytes().all(|b| b.is_ascii_hexdigit()) {
                return Err(format!("{s:?} is not #rrggbb or #rrggbbaa"));
            }
            let mut out = [1.0f32; 4];
            for (i, o) in out.iter_mut().enumerate().take(hex.len() / 2) {
                let byte = u8::from_str_radix(&hex[2 * i..2 * i + 2], 16)
                    .map_err(|_| format!("{s:?} is not hexadecimal"))?;
                *o = byte as f32 / 255.0;
            }
            Ok(out)
        }
        ColorSpec::Floats(v) => {
            if !(v.len() == 3 || v.len() == 4) {
                return Err(format!("{} numbers given; expected 3 or 4", v.len()));
            }
            if let Some(x) = v.iter().find(|x| !(0.0..=1.0).contains(*x)) {
                return Err(format!("component {x} is outside [0, 1]"));
            }
            let mut out = [1.0f32; 4];
            for (o, x) in out.iter_mut().zip(v) {
                *o = *x as f32;
            }
            Ok(out)
        }
    }
}

/// The view that fits what is drawn: the bounding box of the curves themselves (each cubic
/// segment's exact extremes, where `f′(u) = 0` per axis; Lagrange spans sampled 64 times),
/// and of the control points where rings or the control polygon show them, plus
/// [`VIEW_MARGIN`] of its size and the pixels that strokes and markers reach beyond it, widened
/// to the image's aspect ratio. Degenerate boxes (no points, one point, a vertical line) get a
/// unit extent.
pub fn default_view(curves: &[Curve], width: u32, height: u32) -> ([f64; 2], [f64; 2]) {
    view_around(curves, 0.0, width, height)
}

/// [`default_view`] with at least `min_reach` pixels around the curves (movers).
fn view_around(curves: &[Curve], min_reach: f64, width: u32, height: u32) -> ([f64; 2], [f64; 2]) {
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    // Pixels drawn beyond the box, on every side.
    let mut reach = if min_reach > 0.0 {
        min_reach + 1.0
    } else {
        0.0
    };
    // The curves' boxes in runs on all threads (min and max do not depend on the order).
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let per = curves.len().div_ceil(threads).max(BOUNDS_RUN);
    let boxes = crate::batch::run_jobs(curves.chunks(per).collect(), |run: &[Curve]| {
        run.iter().map(curve_bounds).fold(EMPTY_BOX, join_boxes)
    });
    (lo, hi) = boxes.into_iter().fold((lo, hi), join_boxes);
    for c in curves {
        let st = &c.style;
        let hw = st.width.max(1.0) / 2.0;
        let mut r = match (st.join, st.cap) {
            (Join::Miter, _) => hw * st.miter_limit,
            (_, Cap::Square) => hw * std::f64::consts::SQRT_2,
            _ => hw,
        };
        if st.markers != Markers::None {
            r = r.max(st.marker_size / 2.0);
        }
        if st.markers.points() || st.control_polygon {
            for p in control_positions(c) {
                lo = lo.min(*p);
                hi = hi.max(*p);
            }
        }
        // Anti-aliasing adds a pixel.
        reach = reach.max(r + 1.0);
    }
    if !lo.is_finite() {
        lo = DVec3::splat(-1.0);
        hi = DVec3::splat(1.0);
    }
    let centre = (lo + hi) * 0.5;
    let mut size = (hi - lo) * (1.0 + 2.0 * VIEW_MARGIN);
    let aspect = width as f64 / height as f64;
    if size.x <= 0.0 && size.y <= 0.0 {
        size.x = 1.0;
        size.y = 1.0;
    }
    // `reach` pixels on both sides of the content: size / (1 − 2·reach/pixels), at most ×10
    // (strokes wider than the image stay cut).
    size.x /= (1.0 - 2.0 * reach / width as f64).max(0.1);
    size.y /= (1.0 - 2.0 * reach / height as f64).max(0.1);
    if size.x < size.y * aspect {
        size.x = size.y * aspect;
    } else {
        size.y = size.x / aspect;
    }
    (
        [centre.x - size.x / 2.0, centre.y - size.y / 2.0],
        [centre.x + size.x / 2.0, centre.y + size.y / 2.0],
    )
}

/// The control points that are positions (the derivative entries of `quadratic-derivatives`
/// are vectors).
pub fn control_positions(c: &Curve) -> impl Iterator<Item = &DVec3> {
    let step = if c.kind == KindName::QuadraticDerivatives {
        3
    } else {
        1
    };
    c.points.iter().step_by(step)
}

/// Corners of the box around the curve itself.
/// Curves (or segments of one curve) per run of [`view_around`]'s threads: below that a thread
/// costs more than it saves.
const BOUNDS_RUN: usize = 4096;

/// The box that contains nothing.
const EMPTY_BOX: (DVec3, DVec3) = (DVec3::INFINITY, DVec3::NEG_INFINITY);

fn join_boxes(a: (DVec3, DVec3), b: (DVec3, DVec3)) -> (DVec3, DVec3) {
    (a.0.min(b.0), a.1.max(b.1))
}

/// The bounding box of curve `c`, its segments in runs on all threads when it has many.
fn curve_bounds(c: &Curve) -> (DVec3, DVec3) {
    if c.points.is_empty() {
        return EMPTY_BOX;
    }
    let plan = crate::plan::Plan::new(c);
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let runs = crate::batch::runs(plan.segments, threads, BOUNDS_RUN);
    let boxes = crate::batch::run_jobs(runs, |r| segment_bounds(&plan, r));
    let (lo, hi) = boxes.into_iter().fold(EMPTY_BOX, join_boxes);
    // The plan is relative to the curve's origin.
    (lo + plan.origin, hi + plan.origin)
}

/// The bounding box of segments `range` of `plan`, relative to its origin.
fn segment_bounds(plan: &crate::plan::Plan, range: std::ops::Range<usize>) -> (DVec3, DVec3) {
    use crate::plan::{coefficients, Form};
    let (mut lo, mut hi) = EMPTY_BOX;
    match &plan.form {
        Form::Cubic { basis, stride } => {
            for seg in range {
                let a = coefficients(basis, *stride, &plan.control, seg);
                // The segment lies in the hull of its Bézier points: when that is inside the
                // box with a margin far above any rounding, the box cannot grow here.
                let bezier = [
                    a[0],
                    a[0] + a[1] / 3.0,
                    a[0] + (2.0 * a[1] + a[2]) / 3.0,
                    a[0] + a[1] + a[2] + a[3],
                ];
                let margin = 1e-9 * (a[0].abs() + a[1].abs() + a[2].abs() + a[3].abs());
                let (hull_lo, hull_hi) = bezier
                    .iter()
                    .fold(EMPTY_BOX, |(l, h), b| (l.min(*b), h.max(*b)));
                if (hull_lo - margin).cmpge(lo).all() && (hull_hi + margin).cmple(hi).all() {
                    continue;
                }
                let at = |u: f64| a[0] + u * (a[1] + u * (a[2] + u * a[3]));
                let mut add = |u: f64| {
                    let p = at(u);
                    lo = lo.min(p);
                    hi = hi.max(p);
                };
                add(0.0);
                add(1.0);
                // Roots of f′(u) = a₁ + 2a₂u + 3a₃u² in (0, 1), axis by axis.
                let (a1, a2, a3) = (a[1].to_array(), a[2].to_array(), a[3].to_array());
                for ((c0, l), q) in a1.iter().zip(&a2).zip(&a3) {
                    let (q, l, c0) = (3.0 * q, 2.0 * l, *c0);
                    let roots: [f64; 2] = if q.abs() < 1e-12 * (l.abs() + c0.abs()).max(1e-300) {
                        [if l != 0.0 { -c0 / l } else { -1.0 }, -1.0]
                    } else {
                        let disc = l * l - 4.0 * q * c0;
                        if disc < 0.0 {
                            [-1.0, -1.0]
                        } else {
                            let r = disc.sqrt();
                            [(-l - r) / (2.0 * q), (-l + r) / (2.0 * q)]
                        }
                    };
                    for u in roots {
                        if u > 0.0 && u < 1.0 {
                            add(u);
                        }
                    }
                }
            }
        }
        Form::Lagrange { .. } => {
            let eval = crate::cpu::Evaluator::new(plan);
            for seg in range {
                for k in 0..=64 {
                    let p = eval.eval(seg, k as f64 / 64.0).p;
                    lo = lo.min(p);
                    hi = hi.max(p);
                }
            }
        }
    }
    (lo, hi)
}

/// SplitMix64: a tiny deterministic generator for random scenes and tests (not cryptographic).
#[derive(Debug, Clone)]
pub struct Rng(u64);

impl Rng {
    /// A generator from a seed.
    pub fn new(seed: u64) -> Rng {
        Rng(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in `[lo, hi)`.
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform integer in `lo..=hi`.
    pub fn int(&mut self, lo: usize, hi: usize) -> usize {
        lo + (self.next_u64() % (hi - lo + 1) as u64) as usize
    }
}

/// Rounds to one decimal so that random scenes stay compact as JSON.
fn r1(x: f64) -> f64 {
    (x * 10.0).round() / 10.0
}

/// A random curve of `kind` around `centre` with the given spread, valid for that kind: random
/// `ends`, point count, parameters, sampling and colour.
pub fn random_curve(rng: &mut Rng, kind: KindName, centre: [f64; 2], spread: f64) -> CurveSpec {
    let choices = kind.ends();
    let ends = choices[rng.int(0, choices.len() - 1)];
    let closed = ends == Ends::Closed;
    let n = match kind {
        KindName::Bezier if closed => 3 * rng.int(1, 3),
        KindName::Bezier => 3 * rng.int(1, 3) + 1,
        KindName::Quadratic if closed => 2 * rng.int(2, 4),
        KindName::Quadratic => 2 * rng.int(1, 4) + 1,
        KindName::QuadraticDerivatives => 3 * rng.int(1, 3),
        KindName::Lagrange => rng.int(2, 9),
        _ => {
            let min = kind.min_points(ends);
            rng.int(min, min + 4)
        }
    };
    let vector =
        |rng: &mut Rng, scale: f64| [r1(rng.range(-scale, scale)), r1(rng.range(-scale, scale))];
    let points: Vec<Coords> = (0..n)
        .map(|i| {
            if kind == KindName::QuadraticDerivatives && i % 3 != 0 {
                // First and second derivatives, not positions.
                vector(rng, 2.0 * spread).into()
            } else {
                let v = vector(rng, spread);
                [r1(centre[0] + v[0]), r1(centre[1] + v[1])].into()
            }
        })
        .collect();
    let mut spec = CurveSpec::new(kind, points);
    spec.ends = Some(ends);
    if kind == KindName::Hermite {
        spec.tangents = Some((0..n).map(|_| vector(rng, 2.0 * spread).into()).collect());
    }
    if matches!(kind, KindName::Cardinal | KindName::KochanekBartels) {
        spec.tension = Some(r1(rng.range(-0.5, 0.95)));
        spec.bias = Some(r1(rng.range(-0.5, 0.5)));
    }
    if kind == KindName::KochanekBartels {
        if rng.int(0, 1) == 0 {
            spec.continuity = Some(r1(rng.range(-0.5, 0.5)));
        } else {
            spec.tension = None;
            spec.bias = None;
            spec.tcb = Some(
                (0..n)
                    .map(|_| {
                        [
                            r1(rng.range(-0.5, 0.9)),
                            r1(rng.range(-0.5, 0.5)),
                            r1(rng.range(-0.5, 0.5)),
                        ]
                    })
                    .collect(),
            );
        }
    }
    if ends == Ends::Clamped {
        spec.start_tangent = Some(vector(rng, 2.0 * spread).into());
        spec.end_tangent = Some(vector(rng, 2.0 * spread).into());
    }
    if kind.takes_times() && rng.int(0, 2) == 0 {
        let mut t = 0.0;
        let count = if closed { n + 1 } else { n };
        spec.times = Some(
            (0..count)
                .map(|_| {
                    t += r1(rng.range(0.3, 3.0)).max(0.1);
                    t
                })
                .collect(),
        );
    }
    spec.samples_per_segment = Some(rng.int(2, 16) as u32);
    spec.color = Some(ColorSpec::Hex(format!(
        "#{:02x}{:02x}{:02x}",
        rng.int(64, 255),
        rng.int(64, 255),
        rng.int(64, 255)
    )));
    spec
}

/// `n` random curves of mixed kinds and ends scattered over `[0, 100]²`, each at most
/// `2 · max_spread` units wide, in an image of `size × size` pixels.
pub fn random_scene(n: usize, seed: u64, max_spread: f64, size: u32) -> Scene {
    let mut rng = Rng::new(seed);
    let curves = (0..n)
        .map(|_| {
            let kind = KindName::ALL[rng.int(0, KindName::ALL.len() - 1)];
            let centre = [rng.range(0.0, 100.0), rng.range(0.0, 100.0)];
            let spread = rng.range(0.2 * max_spread, max_spread);
            random_curve(&mut rng, kind, centre, spread)
        })
        .collect();
    Scene {
        width: Some(size),
        height: Some(size),
        background: None,
        view: Some(ViewSpec {
            min: [-5.0, -5.0],
            max: [105.0, 105.0],
        }),
        curves,
        ..Default::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Coordinates of every count parse to what was written and serialise back to it; only two
    /// or three validate, and the error names the count that was given.
    #[test]
    fn coordinates_of_any_count_round_trip() {
        for n in 0..=5 {
            let values: Vec<f64> = (0..n).map(|i| 0.5 + i as f64).collect();
            let json = serde_json::to_string(&values).unwrap();
            let c: Coords = serde_json::from_str(&json).unwrap();
            assert_eq!(c.as_slice(), values.as_slice());
            assert_eq!(c, Coords::from(values.clone()));
            assert_eq!(serde_json::to_string(&c).unwrap(), json);
            assert_eq!(format!("{c:?}"), format!("{values:?}"));
            let spec = CurveSpec::new(KindName::Linear, [c.clone(), [9.0, 9.0].into()]);
            match (n, spec.validate(0)) {
                (2 | 3, Ok(curve)) => assert_eq!(curve.points[0].x, 0.5),
                (_, Err(SceneError::Dimension { len, .. })) => assert_eq!(len, n),
                (_, other) => panic!("{n} coordinates: {other:?}"),
            }
        }
        assert!(serde_json::from_str::<Coords>("[1, \"a\"]").is_err());
    }
}
