//! How curves look: stroke width, joins, caps, paint (solid, gradient over u, colour by speed),
//! markers, and the 3D camera.
//!
//! Strokes are drawn as one screen-space quad per line segment of the tessellated polyline,
//! expanded in the vertex shader from the compute output (`shaders/stroke.wgsl`). The fragment
//! shader computes the signed distance `d` (pixels, negative inside) to the stroke near its
//! segment and turns it into coverage `clamp(½ − d, 0, 1)` (a one-pixel box filter across the
//! edge), or `d ≤ 0 ? 1 : 0` without anti-aliasing. Each pixel is drawn by one segment only: the
//! nearest of its two neighbours and the segments where the polyline bends back towards it, so
//! translucent curves do not darken at their joints, tight bends or a closed curve's seam.

use glam::{DMat4, DVec3};
use serde::{Deserialize, Serialize};

/// Stroke width when a curve gives none, in pixels.
pub const DEFAULT_WIDTH: f64 = 1.5;
/// Largest accepted stroke width, in pixels.
pub const MAX_WIDTH: f64 = 512.0;
/// Miter limit when a curve gives none (SVG's default): the ratio of the miter's length to the
/// stroke width, `1 / sin(α/2)` for an interior angle `α`, above which a miter becomes a bevel.
pub const DEFAULT_MITER_LIMIT: f64 = 4.0;
/// Largest accepted miter limit (the quads grow with it).
pub const MAX_MITER_LIMIT: f64 = 32.0;
/// Marker diameter when a curve gives none, in pixels.
pub const DEFAULT_MARKER_SIZE: f64 = 7.0;
/// Largest accepted marker diameter, in pixels.
pub const MAX_MARKER_SIZE: f64 = 256.0;

/// How two segments meet at a joint of the polyline.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(rename_all = "kebab-case")]
pub enum Join {
    /// The outer edges extended until they meet, up to the miter limit, else a bevel.
    Miter,
    /// The outer corners joined by a straight edge.
    Bevel,
    /// A disc of the stroke's width at the joint (the default).
    #[default]
    Round,
}

/// How a stroke ends at the first and last vertex of a curve.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(rename_all = "kebab-case")]
pub enum Cap {
    /// Square, at the end vertex.
    Butt,
    /// Square, half a width beyond the end vertex.
    Square,
    /// A half disc beyond the end vertex (the default).
    #[default]
    Round,
}

/// Which windings of a fill's contours are inside.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(rename_all = "kebab-case")]
pub enum FillRule {
    /// Any winding but zero (the default; strokes always use it).
    #[default]
    Nonzero,
    /// Odd windings: contours inside contours make holes whichever way they run.
    Evenodd,
}

/// The fill of a curve: the inside of its polyline (closed by a straight line from its last
/// vertex to its first), drawn under its stroke.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fill {
    /// Straight sRGB RGBA.
    pub color: [f32; 4],
    /// The rule.
    pub rule: FillRule,
}

/// A named colour map for colour by speed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(rename_all = "kebab-case")]
pub enum Colormap {
    /// The default: blue, teal, green, amber, orange, crimson. Every colour of it has a contrast
    /// ratio of at least 3:1 against both the default dark background and white, so neither end
    /// disappears on either.
    #[default]
    Balanced,
    /// Matplotlib's viridis (perceptually uniform; its dark end is hard to see on dark
    /// backgrounds).
    Viridis,
    /// Matplotlib's magma (its dark end is hard to see on dark backgrounds).
    Magma,
    /// Google's turbo (a rainbow with dark ends).
    Turbo,
}

impl Colormap {
    /// The map's stops, equally spaced over `[0, 1]`, as sRGB bytes.
    pub fn stops(self) -> &'static [[u8; 3]; 9] {
        match self {
            Colormap::Balanced => &[
                [0x40, 0x63, 0xd8],
                [0x2f, 0x80, 0xcc],
                [0x1f, 0x96, 0xa8],
                [0x2e, 0x9e, 0x6a],
                [0x7a, 0x9a, 0x1c],
                [0xb8, 0x8a, 0x10],
                [0xd8, 0x6c, 0x1c],
                [0xe0, 0x4c, 0x3a],
                [0xd4, 0x3a, 0x6c],
            ],
            Colormap::Viridis => &[
                [0x44, 0x01, 0x54],
                [0x47, 0x2c, 0x7a],
                [0x3b, 0x51, 0x8b],
                [0x2c, 0x71, 0x8e],
                [0x21, 0x90, 0x8d],
                [0x27, 0xad, 0x81],
                [0x5c, 0xc8, 0x63],
                [0xaa, 0xdc, 0x32],
                [0xfd, 0xe7, 0x25],
            ],
            Colormap::Magma => &[
                [0x00, 0x00, 0x04],
                [0x1c, 0x10, 0x44],
                [0x4f, 0x12, 0x7b],
                [0x81, 0x25, 0x81],
                [0xb5, 0x36, 0x7a],
                [0xe5, 0x59, 0x64],
                [0xfb, 0x87, 0x61],
                [0xfe, 0xc2, 0x87],
                [0xfc, 0xfd, 0xbf],
            ],
            Colormap::Turbo => &[
                [0x30, 0x12, 0x3b],
                [0x46, 0x62, 0xd7],
                [0x36, 0xaa, 0xf9],
                [0x1a, 0xe4, 0xb6],
                [0x72, 0xfe, 0x5e],
                [0xc8, 0xef, 0x34],
                [0xfa, 0xba, 0x39],
                [0xf6, 0x6b, 0x19],
                [0x7a, 0x04, 0x03],
            ],
        }
    }

    /// Every map, in the order of the shader's table ([`Colormap::index`]).
    pub const ALL: [Colormap; 4] = [
        Colormap::Balanced,
        Colormap::Viridis,
        Colormap::Magma,
        Colormap::Turbo,
    ];

    /// Index of the map in the shader's table.
    pub fn index(self) -> u32 {
        self as u32
    }

    /// The colour at `x ∈ [0, 1]` (clamped), sRGB-encoded: interpolated between neighbouring
    /// stops in linear light, as the shader does it.
    pub fn sample(self, x: f64) -> [f32; 3] {
        let stops = self.stops();
        let f = x.clamp(0.0, 1.0) * 8.0;
        let i = (f.floor() as usize).min(7);
        let t = (f - i as f64) as f32;
        let (a, b) = (stops[i], stops[i + 1]);
        std::array::from_fn(|c| {
            let (a, b) = (
                srgb_to_linear(a[c] as f32 / 255.0),
                srgb_to_linear(b[c] as f32 / 255.0),
            );
            linear_to_srgb(a + (b - a) * t)
        })
    }
}

/// What colours a stroke.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Paint {
    /// The curve's colour.
    Solid,
    /// From `from` at the curve's first vertex to `to` at its last, linear in the curve
    /// parameter (straight RGBA).
    Gradient {
        /// Colour at the start.
        from: [f32; 4],
        /// Colour at the end.
        to: [f32; 4],
    },
    /// `|f′|` at each vertex through a colour map, from `range[0]` (map start) to `range[1]`
    /// (map end); `None`: from 0 to the curve's fastest vertex, so that a colour means the
    /// same speed along the whole curve and small variations do not span the whole map.
    Speed {
        /// The map.
        map: Colormap,
        /// Speeds at the two ends of the map.
        range: Option<[f64; 2]>,
    },
}

/// Which markers a curve shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(rename_all = "kebab-case")]
pub enum Markers {
    /// None (the default).
    #[default]
    None,
    /// A ring at every control point.
    Points,
    /// A dot at every segment joint (and the curve's ends).
    Joints,
    /// Both.
    Both,
}

impl Markers {
    /// Whether control points get rings.
    pub fn points(self) -> bool {
        matches!(self, Markers::Points | Markers::Both)
    }
    /// Whether joints get dots.
    pub fn joints(self) -> bool {
        matches!(self, Markers::Joints | Markers::Both)
    }
}

/// The look of one curve.
///
/// ```
/// use splinetess::style::{Cap, Join, Paint, Style};
/// let style = Style {
///     width: 6.0,
///     join: Join::Miter,
///     cap: Cap::Butt,
///     paint: Paint::Gradient { from: [1.0, 0.0, 0.0, 1.0], to: [0.0, 0.0, 1.0, 1.0] },
///     ..Style::default()
/// };
/// assert_eq!(style.miter_limit, 4.0);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Style {
    /// Stroke width in pixels, `(0, MAX_WIDTH]`; below one pixel the stroke is drawn one pixel
    /// wide with its alpha scaled by the width.
    pub width: f64,
    /// Joins.
    pub join: Join,
    /// Caps.
    pub cap: Cap,
    /// Miter limit, `[1, MAX_MITER_LIMIT]`.
    pub miter_limit: f64,
    /// Paint.
    pub paint: Paint,
    /// Markers.
    pub markers: Markers,
    /// Marker diameter in pixels.
    pub marker_size: f64,
    /// Draw the control polygon (a 1-px line through the control points, beneath the curve).
    pub control_polygon: bool,
    /// The fill, if any.
    pub fill: Option<Fill>,
    /// Curves with the same group are filled as one shape (their contours together, by the
    /// rule): the group's fill, rule and place in the painting order are those of its first
    /// curve with a fill.
    pub fill_group: Option<i64>,
    /// Draw the stroke (false: `stroke: "none"`, a fill alone).
    pub stroke: bool,
}

/// Colour of control polygons.
pub const CONTROL_POLYGON_COLOR: [f32; 4] = [
    0x5c as f32 / 255.0,
    0x5c as f32 / 255.0,
    0x70 as f32 / 255.0,
    1.0,
];

impl Default for Style {
    fn default() -> Style {
        Style {
            width: DEFAULT_WIDTH,
            join: Join::default(),
            cap: Cap::default(),
            miter_limit: DEFAULT_MITER_LIMIT,
            paint: Paint::Solid,
            markers: Markers::None,
            marker_size: DEFAULT_MARKER_SIZE,
            control_polygon: false,
            fill: None,
            fill_group: None,
            stroke: true,
        }
    }
}

/// How a camera maps the scene onto the image.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(rename_all = "kebab-case")]
pub enum CameraProjection {
    /// Farther is smaller: a vertical field of view `fov_y` (the default).
    #[default]
    Perspective,
    /// Parallel projection: the image shows `height` scene units from top to bottom, and the
    /// width the image's aspect gives, at every depth.
    Orthographic,
}

impl CameraProjection {
    fn is_perspective(&self) -> bool {
        *self == CameraProjection::Perspective
    }
}

/// A perspective or orthographic camera as written in a scene file.
///
/// ```
/// use glam::{DVec3, DVec4};
/// let cam = splinetess::style::Camera::perspective([0.0, -10.0, 0.0], [0.0; 3],
///     [0.0, 0.0, 1.0], 45.0);
/// let m = cam.view_projection(1.0, DVec3::ZERO, 1.0);
/// let c = m * DVec4::new(0.0, 0.0, 0.0, 1.0);
/// // The target lands in the image centre, between the near and far planes.
/// assert!(c.x.abs() < 1e-12 && c.y.abs() < 1e-12 && (0.0..1.0).contains(&(c.z / c.w)));
/// ```
// Serialize and Deserialize call the derived code through `scene::format`'s objects-only
// visitor, as for every object of the scene format.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(remote = "Self", deny_unknown_fields)]
pub struct Camera {
    /// Eye position (orthographic: any point on the view axis; what lies behind it is shown
    /// too).
    pub eye: [f64; 3],
    /// A point on the view axis: the centre of the image.
    pub target: [f64; 3],
    /// Up direction (need not be orthogonal to the view direction, only not parallel).
    #[serde(default = "default_up")]
    pub up: [f64; 3],
    /// `perspective` (default) or `orthographic`.
    #[serde(default, skip_serializing_if = "CameraProjection::is_perspective")]
    #[cfg_attr(feature = "schema", schemars(extend("default" = "perspective")))]
    pub projection: CameraProjection,
    /// Perspective only: vertical field of view in degrees, `(0, 180)` (default 45).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "schema", schemars(extend("default" = 45.0)))]
    pub fov_y: Option<f64>,
    /// Orthographic only (and required there): the height of the view in scene units, `> 0`;
    /// its width is `height · width_px / height_px`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub height: Option<f64>,
}

/// The camera's `up` when a scene gives none.
pub const DEFAULT_UP: [f64; 3] = [0.0, 0.0, 1.0];
/// A perspective camera's `fov_y` when a scene gives none, in degrees.
pub const DEFAULT_FOV_Y: f64 = 45.0;

fn default_up() -> [f64; 3] {
    DEFAULT_UP
}

impl Camera {
    /// A perspective camera with a vertical field of view of `fov_y` degrees.
    pub fn perspective(eye: [f64; 3], target: [f64; 3], up: [f64; 3], fov_y: f64) -> Camera {
        Camera {
            eye,
            target,
            up,
            projection: CameraProjection::Perspective,
            fov_y: Some(fov_y),
            height: None,
        }
    }

    /// An orthographic camera showing `height` scene units from the image's top to its bottom.
    pub fn orthographic(eye: [f64; 3], target: [f64; 3], up: [f64; 3], height: f64) -> Camera {
        Camera {
            eye,
            target,
            up,
            projection: CameraProjection::Orthographic,
            fov_y: None,
            height: Some(height),
        }
    }

    /// Whether the projection is orthographic.
    pub fn is_orthographic(&self) -> bool {
        self.projection == CameraProjection::Orthographic
    }

    /// The vertical field of view in degrees (perspective; [`DEFAULT_FOV_Y`] when not given).
    pub fn fov_y(&self) -> f64 {
        self.fov_y.unwrap_or(DEFAULT_FOV_Y)
    }

    /// `P·V`: right-handed look-at view and a projection onto wgpu's clip space (depth in
    /// `[0, 1]`), with the near and far planes fitted to the sphere `(centre, radius)` around
    /// everything drawn. Perspective: `perspective_rh(fov_y, aspect, near, far)` with
    /// `near, far = d ∓ 1.01·r` (`d` the eye's distance to the centre; near at least
    /// `10⁻⁴·far`). Orthographic: `x_ndc = 2x/(h·aspect)`, `y_ndc = 2y/h` in view space, and
    /// depth over `[s − 1.01·r, s + 1.01·r]` along the view direction (`s` the centre's
    /// depth), which may reach behind the eye: everything in the sphere is inside.
    pub fn view_projection(&self, aspect: f64, centre: DVec3, radius: f64) -> DMat4 {
        let eye = DVec3::from(self.eye);
        let target = DVec3::from(self.target);
        let view = DMat4::look_at_rh(eye, target, DVec3::from(self.up));
        match self.projection {
            CameraProjection::Perspective => {
                let distance = (centre - eye).length();
                let far = (distance + radius * 1.01).max(1e-6);
                let near = (distance - radius * 1.01).max(far * 1e-4);
                DMat4::perspective_rh(self.fov_y().to_radians(), aspect, near, far) * view
            }
            CameraProjection::Orthographic => {
                let h = self.height.unwrap_or(1.0);
                let w = h * aspect;
                let depth = (centre - eye).dot((target - eye).normalize_or_zero());
                let reach = (radius * 1.01).max(1e-6 * (1.0 + depth.abs()));
                let (near, far) = (depth - reach, depth + reach);
                DMat4::orthographic_rh(-w / 2.0, w / 2.0, -h / 2.0, h / 2.0, near, far) * view
            }
        }
    }

    /// Scene units per pixel at distance `d` from the eye, for an image `height` pixels high:
    /// `2·d·tan(fov_y/2)/height` in perspective, `h/height` (any `d`) orthographic.
    pub fn units_per_pixel(&self, d: f64, height: u32) -> f64 {
        match self.projection {
            CameraProjection::Perspective => {
                2.0 * d * (self.fov_y().to_radians() * 0.5).tan() / height as f64
            }
            CameraProjection::Orthographic => self.height.unwrap_or(1.0) / height as f64,
        }
    }
}

/// Per-curve record of the stroke pipeline (`Style` in WGSL, 64 bytes).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct StyleRecord {
    /// First vertex of the curve in the batch's vertex buffer.
    pub first: u32,
    /// Its vertex count.
    pub count: u32,
    /// Join (bits 0–1: miter, bevel, round), cap (bits 2–3: butt, square, round), paint
    /// (bits 4–5: solid, gradient, speed), colour map (bits 6–7), closed (bit 10: the seam is
    /// a join, no caps).
    pub flags: u32,
    /// Width in pixels.
    pub width: f32,
    /// Miter limit.
    pub miter_limit: f32,
    /// Speed at the start of the colour map.
    pub speed_lo: f32,
    /// Speed at its end.
    pub speed_hi: f32,
    /// Padding.
    pub _pad: f32,
    /// Colour (gradient: at the start), straight RGBA.
    pub color0: [f32; 4],
    /// Gradient: colour at the end.
    pub color1: [f32; 4],
}

/// Paint code of colour by speed in [`StyleRecord::flags`] (`PAINT_SPEED` in WGSL).
const PAINT_SPEED: u32 = 2;
/// Flag of a closed curve in [`StyleRecord::flags`] (`CLOSED` in WGSL).
const CLOSED: u32 = 1 << 10;

impl StyleRecord {
    /// Whether the record colours by speed (and so reads the batch's derivatives).
    pub fn paints_speed(&self) -> bool {
        (self.flags >> 4) & 3 == PAINT_SPEED
    }

    /// The record of a curve drawn from `range` of its batch; `closed` for a curve with
    /// `ends: closed` (its seam is then joined like every other joint).
    pub fn new(
        style: &Style,
        color: [f32; 4],
        range: &std::ops::Range<u32>,
        speeds: [f64; 2],
        closed: bool,
    ) -> StyleRecord {
        let (paint, map, color1, color0) = match style.paint {
            Paint::Solid => (0, 0, color, color),
            Paint::Gradient { from, to } => (1, 0, to, from),
            Paint::Speed { map, .. } => (PAINT_SPEED, map.index(), color, color),
        };
        StyleRecord {
            first: range.start,
            count: range.end - range.start,
            flags: style.join as u32
                | (style.cap as u32) << 2
                | paint << 4
                | map << 6
                | if closed { CLOSED } else { 0 },
            width: style.width as f32,
            miter_limit: style.miter_limit as f32,
            speed_lo: speeds[0] as f32,
            speed_hi: speeds[1] as f32,
            _pad: 0.0,
            color0,
            color1,
        }
    }
}

/// A marker instance (`Marker` in WGSL, 48 bytes).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Marker {
    /// Centre in scene units.
    pub position: [f32; 3],
    /// Outer radius in pixels.
    pub radius: f32,
    /// Straight RGBA.
    pub color: [f32; 4],
    /// Ring thickness in pixels; 0 for a filled dot.
    pub ring: f32,
    /// Padding.
    pub _pad: [f32; 3],
}

/// The default speed range of these vertices: `[0, fastest]`, `None` for no vertices.
pub fn speed_extent(extras: &[crate::vertex::Extra]) -> Option<[f64; 2]> {
    let hi = extras
        .iter()
        .map(|e| e.speed() as f64)
        .fold(None, |hi: Option<f64>, s| Some(hi.map_or(s, |h| h.max(s))))?;
    Some([0.0, hi])
}

/// An sRGB-encoded value in `[0, 1]` to linear light (the sRGB transfer function).
pub fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.040_45 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// Linear light in `[0, 1]` to its sRGB encoding.
pub fn linear_to_srgb(l: f32) -> f32 {
    let l = l.clamp(0.0, 1.0);
    if l <= 0.003_130_8 {
        l * 12.92
    } else {
        1.055 * l.powf(1.0 / 2.4) - 0.055
    }
}

/// WCAG relative luminance of an sRGB colour.
pub fn luminance(rgb: [f32; 3]) -> f64 {
    let lin = |c: f32| srgb_to_linear(c) as f64;
    0.2126 * lin(rgb[0]) + 0.7152 * lin(rgb[1]) + 0.0722 * lin(rgb[2])
}

/// WCAG contrast ratio `(L₁ + 0.05) / (L₂ + 0.05)` of two colours, lighter over darker.
pub fn contrast(a: [f32; 3], b: [f32; 3]) -> f64 {
    let (la, lb) = (luminance(a), luminance(b));
    (la.max(lb) + 0.05) / (la.min(lb) + 0.05)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_map_reads_on_dark_and_light_backgrounds() {
        let dark = [16.0 / 255.0, 16.0 / 255.0, 24.0 / 255.0];
        for i in 0..=256 {
            let c = Colormap::Balanced.sample(i as f64 / 256.0);
            let (on_dark, on_white) = (contrast(c, dark), contrast(c, [1.0; 3]));
            assert!(
                on_dark >= 3.0 && on_white >= 3.0,
                "{i}: {c:?} {on_dark} {on_white}"
            );
        }
        // The claim is not vacuous: viridis' dark end fails it.
        assert!(contrast(Colormap::Viridis.sample(0.0), dark) < 3.0);
    }

    #[test]
    fn sampling_hits_the_stops() {
        for map in [Colormap::Balanced, Colormap::Turbo] {
            for (i, s) in map.stops().iter().enumerate() {
                let c = map.sample(i as f64 / 8.0);
                for k in 0..3 {
                    assert!((c[k] * 255.0 - s[k] as f32).abs() < 1e-3);
                }
            }
        }
    }
}
