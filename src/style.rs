//! How curves look, as a scene says it: stroke width, joins, caps, the fill and its rule, paint
//! (solid, gradient over `u`, colour by speed, with its colour maps), markers, and the limits of
//! each.
//!
//! This is vocabulary only: the picture is drawn from it by the fill rule, each stroke expanded
//! into outline edges and scan-converted ([`crate::raster`], [`crate::picture`]); the engine's
//! stroke pass (`gpu::stroke`) encodes the same style into its per-curve records.

use crate::srgb::{linear_to_srgb, srgb_to_linear};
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

/// The default speed range of these vertices: `[0, fastest]`, `None` for no vertices.
pub fn speed_extent(extras: &[crate::layout::Extra]) -> Option<[f64; 2]> {
    let hi = extras
        .iter()
        .map(|e| e.speed() as f64)
        .fold(None, |hi: Option<f64>, s| Some(hi.map_or(s, |h| h.max(s))))?;
    Some([0.0, hi])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::srgb::contrast;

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
