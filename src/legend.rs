//! A scene's title and legend drawn over its render: the title centred at the top, the curves'
//! `label`s in rows below it, each beside a swatch of its curve's paint (a solid colour, or the
//! gradient or speed colour map along the swatch), in the band that [`top_band`] reserves and
//! the default view leaves free of curves.

use crate::gpu::Gpu;
use crate::scene::Curve;
use crate::srgb::{linear_to_srgb, srgb_to_linear};
use crate::style::Paint;
use crate::text::*;
use crate::view::ValidScene;
use crate::Error;
use image::RgbaImage;

/// A scene's title (centred at the top) and legend (below it: a swatch of each labelled curve's
/// colour and its label, in centred rows over a panel of the background, at most
/// [`MAX_LEGEND_ROWS`] of them, the last ending in `… and K more` where labels are left out:
/// [`legend_layout`]), as labels; empty when the scene has neither. They fill [`top_band`].
pub fn scene_labels(scene: &ValidScene) -> Vec<Label> {
    let ink = ink(scene.background);
    let w = scene.width as f32;
    let mut out = Vec::new();
    let mut top = PAD;
    if let Some(t) = scene.title.as_deref().filter(|t| !t.trim().is_empty()) {
        let layout = title_layout(t, scene.width);
        for line in &layout.lines {
            out.push(Label::text(
                line,
                w / 2.0,
                top + layout.size / 2.0,
                layout.size,
                ink,
                Align::Center,
            ));
            top += layout.size * 1.2;
        }
        top -= layout.size * 0.2;
    }
    let (names, curves) = legend_entries(scene);
    if names.is_empty() {
        return out;
    }
    top += PAD;
    let LegendLayout {
        place, more, rows, ..
    } = legend_layout(&names, w);
    let mut panel = scene.background;
    panel[3] = 0.8;
    out.push(Label::rect(
        0.0,
        top + rows as f32 * ROW / 2.0,
        w,
        rows as f32 * ROW,
        panel,
    ));
    for ((name, curve), (x, row)) in names.iter().zip(curves).zip(place) {
        let y = top + ROW * (row as f32 + 0.5);
        out.extend(swatch(curve, x, y));
        out.push(Label::text(
            name,
            x + SWATCH + PAD,
            y,
            TEXT_SIZE,
            ink,
            Align::Left,
        ));
    }
    if let Some((text, x, row)) = more {
        let y = top + ROW * (row as f32 + 0.5);
        out.push(Label::text(&text, x, y, TEXT_SIZE, ink, Align::Left));
    }
    out
}

/// The labelled curves' labels and curves.
fn legend_entries(scene: &ValidScene) -> (Vec<&str>, Vec<&Curve>) {
    scene
        .curves
        .iter()
        .zip(&scene.labels)
        .filter_map(|(c, l)| l.as_deref().map(|l| (l, c)))
        .unzip()
}

/// A curve's swatch, [`SWATCH`] pixels wide with its left edge at `x`: one rectangle of a solid
/// colour, or one a pixel wide per column for a paint that varies, sampled at the column's
/// centre `f = (i + ½) / SWATCH` of the paint's range: a gradient from `from` to `to` in linear
/// light (as the curve is drawn), a speed map from its slow end to its fast end.
pub fn swatch(curve: &Curve, x: f32, y: f32) -> Vec<Label> {
    let columns = SWATCH as usize;
    let at = |f: f32| -> [f32; 4] {
        match curve.style.paint {
            Paint::Solid => curve.color,
            Paint::Gradient { from, to } => std::array::from_fn(|k| {
                if k == 3 {
                    from[3] + (to[3] - from[3]) * f
                } else {
                    let (a, b) = (srgb_to_linear(from[k]), srgb_to_linear(to[k]));
                    linear_to_srgb(a + (b - a) * f)
                }
            }),
            Paint::Speed { map, .. } => {
                let rgb = map.sample(f as f64);
                [rgb[0], rgb[1], rgb[2], curve.color[3]]
            }
        }
    };
    match curve.style.paint {
        Paint::Solid => vec![Label::rect(x, y, SWATCH, 3.0, curve.color)],
        _ => (0..columns)
            .map(|i| {
                let f = (i as f32 + 0.5) / columns as f32;
                Label::rect(x + i as f32, y, 1.0, 3.0, at(f))
            })
            .collect(),
    }
}

/// Pixel coordinates of the scene point `(x, y)` in a 2D scene's image (`view` onto the image,
/// y up).
pub fn to_pixels(scene: &ValidScene, x: f64, y: f64) -> (f32, f32) {
    let (min, max) = scene.view;
    let px = (x - min[0]) / (max[0] - min[0]) * scene.width as f64;
    let py = (max[1] - y) / (max[1] - min[1]) * scene.height as f64;
    (px as f32, py as f32)
}

/// [`Gpu::render_rows`] with the scene's title and legend and `extra` labels blended in,
/// band by band (the image is never held whole).
pub fn render_rows(
    gpu: &Gpu,
    scene: &ValidScene,
    extra: &[Label],
    sink: &mut dyn FnMut(&[u8]) -> Result<(), Error>,
) -> Result<(), Error> {
    let mut labels = extra.to_vec();
    labels.extend(scene_labels(scene));
    let overlay = Overlay::new(&labels, scene.width, scene.height);
    if overlay.is_empty() {
        return gpu.render_rows(scene, sink);
    }
    let stride = scene.width as usize * 4;
    let mut row = 0u32;
    let mut band = Vec::new();
    gpu.render_rows(scene, &mut |rows| {
        band.clear();
        band.extend_from_slice(rows);
        overlay.apply_rows(&mut band, scene.width, row);
        row += (rows.len() / stride.max(1)) as u32;
        sink(&band)
    })
}

/// [`Gpu::render`] with the scene's title and legend and `extra` labels.
pub fn render(gpu: &Gpu, scene: &ValidScene, extra: &[Label]) -> Result<RgbaImage, Error> {
    let mut image = gpu.render(scene)?;
    let mut labels = extra.to_vec();
    labels.extend(scene_labels(scene));
    Overlay::new(&labels, scene.width, scene.height).apply(&mut image);
    Ok(image)
}
