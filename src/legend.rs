//! A scene's title and legend drawn over its render: the title centred at the top, the curves'
//! `label`s in rows below it, each beside a swatch of its curve's colour, in the band that
//! [`top_band`] reserves and the default view leaves free of curves.

use crate::gpu::Gpu;
use crate::style::Paint;
use crate::text::*;
use crate::view::ValidScene;
use crate::Error;
use image::RgbaImage;

/// A scene's title (centred at the top) and legend (below it: a swatch of each labelled curve's
/// colour and its label, in centred rows over a panel of the background), as labels; empty when
/// the scene has neither. They fill [`top_band`].
pub fn scene_labels(scene: &ValidScene) -> Vec<Label> {
    let ink = ink(scene.background);
    let w = scene.width as f32;
    let mut out = Vec::new();
    let mut top = PAD;
    if let Some(t) = scene.title.as_deref().filter(|t| !t.is_empty()) {
        out.push(Label::text(
            t,
            w / 2.0,
            top + TITLE_SIZE / 2.0,
            TITLE_SIZE,
            ink,
            Align::Center,
        ));
        top += TITLE_SIZE;
    }
    let (names, colours) = legend_entries(scene);
    if names.is_empty() {
        return out;
    }
    top += PAD;
    let (place, rows) = legend_rows(&names, w);
    let mut panel = scene.background;
    panel[3] = 0.8;
    out.push(Label::rect(
        0.0,
        top + rows as f32 * ROW / 2.0,
        w,
        rows as f32 * ROW,
        panel,
    ));
    for ((name, colour), (x, row)) in names.iter().zip(colours).zip(place) {
        let y = top + ROW * (row as f32 + 0.5);
        out.push(Label::rect(x, y, SWATCH, 3.0, colour));
        out.push(Label::text(
            name,
            x + SWATCH + PAD,
            y,
            TEXT_SIZE,
            ink,
            Align::Left,
        ));
    }
    out
}

/// The labelled curves' labels and swatch colours (a gradient's first colour).
fn legend_entries(scene: &ValidScene) -> (Vec<&str>, Vec<[f32; 4]>) {
    scene
        .curves
        .iter()
        .zip(&scene.labels)
        .filter_map(|(c, l)| {
            let colour = match c.style.paint {
                Paint::Gradient { from, .. } => from,
                Paint::Solid | Paint::Speed { .. } => c.color,
            };
            l.as_deref().map(|l| (l, colour))
        })
        .unzip()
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
