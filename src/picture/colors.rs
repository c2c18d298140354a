//! Colours along a curve: a paint that varies (a gradient over `u`, colour by speed) as one
//! colour per vertex in linear light, and the colour between two vertices, interpolated there
//! and encoded.

use crate::scene::Curve;
use crate::srgb::{linear_to_srgb, srgb_to_linear};
use crate::style::{speed_extent, Paint};

/// The straight sRGB RGBA at `t` vertices along a polyline with per-vertex colours in linear
/// light: interpolated in linear light, then encoded.
pub(super) fn paint_along(colors: &[[f32; 4]], t: f32) -> [f32; 4] {
    let last = colors.len().saturating_sub(1);
    let t = t.clamp(0.0, last as f32);
    let i = (t.floor() as usize).min(last);
    let f = t - i as f32;
    let (a, b) = (colors[i], colors[(i + 1).min(last)]);
    let l = |c: usize| a[c] + (b[c] - a[c]) * f;
    [
        linear_to_srgb(l(0)),
        linear_to_srgb(l(1)),
        linear_to_srgb(l(2)),
        l(3),
    ]
}

/// Per-vertex colours (linear light, straight alpha) of curve `i` of `t`, `c`: its paint at
/// each vertex's parameter or speed (speeds from 0, or the paint's range, to the fastest).
pub fn curve_colors(c: &Curve, t: &crate::vertex::Tessellation, i: usize) -> Vec<[f32; 4]> {
    let params: Vec<f32> = t.curve(i).iter().map(|v| v.param).collect();
    let ex = t.curve_extras(i);
    let speeds: Vec<f32> = ex.iter().map(|e| e.speed()).collect();
    let range = match c.style.paint {
        Paint::Speed { range: Some(r), .. } => r,
        _ => speed_extent(ex).unwrap_or([0.0, 1.0]),
    };
    vertex_colors(c, &params, &speeds, range)
}

/// Per-vertex colours (linear light, straight alpha) of a curve with a paint that varies.
fn vertex_colors(c: &Curve, params: &[f32], speeds: &[f32], range: [f64; 2]) -> Vec<[f32; 4]> {
    let lin = |c: [f32; 4]| {
        [
            srgb_to_linear(c[0]),
            srgb_to_linear(c[1]),
            srgb_to_linear(c[2]),
            c[3],
        ]
    };
    match c.style.paint {
        Paint::Gradient { from, to } => {
            let (a, b) = (lin(from), lin(to));
            let (p0, p1) = (
                params.first().copied().unwrap_or(0.0),
                params.last().copied().unwrap_or(0.0),
            );
            params
                .iter()
                .map(|&p| {
                    let f = if p1 != p0 {
                        ((p - p0) / (p1 - p0)).clamp(0.0, 1.0)
                    } else {
                        0.0
                    };
                    std::array::from_fn(|k| a[k] + (b[k] - a[k]) * f)
                })
                .collect()
        }
        Paint::Speed { map, .. } => speeds
            .iter()
            .map(|&s| {
                let f = (s as f64 - range[0]) / (range[1] - range[0]).max(1e-30);
                let rgb = map.sample(f);
                lin([rgb[0], rgb[1], rgb[2], c.color[3]])
            })
            .collect(),
        Paint::Solid => vec![lin(c.color); params.len()],
    }
}
