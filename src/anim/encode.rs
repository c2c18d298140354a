//! Animated images: the frame times of a scene, GIF (one global palette chosen for the scene's
//! colours) and APNG (full colour) encoders, and `splinetess animate`'s pipeline, which renders
//! on the calling thread while another encodes.

use super::frames::{render_over, Movers};
use crate::error::Error;
use crate::gpu::Gpu;
use crate::legend::scene_labels;
use crate::output::{self, Destination};
use crate::text::Overlay;
use crate::view::ValidScene;
use std::collections::HashMap;
use std::io::Write;
use std::path::PathBuf;

/// Most frames of one animation.
pub const MAX_FRAMES: usize = 100_000;
/// Largest frame rate.
pub const MAX_FPS: u32 = 240;

/// The container of an animation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Container {
    /// Animated GIF: one palette of 256 colours, delays in hundredths of a second.
    Gif,
    /// Animated PNG: RGBA, delays of exactly `1/fps`.
    Apng,
}

/// Frame `k`'s time `t_0 + k/fps`, `k = 0 … ⌊(t_1 − t_0)·fps⌋`, with `t_0`, `t_1` the earliest
/// first key and the latest last key of the curves with movers; `duration` replaces
/// `t_1 − t_0`.
pub fn frame_times(scene: &ValidScene, fps: u32, duration: Option<f64>) -> Result<Vec<f64>, Error> {
    if fps == 0 || fps > MAX_FPS {
        return Err(Error::Usage(format!(
            "--fps must be in 1..={MAX_FPS}, got {fps}"
        )));
    }
    let Some([t0, t1]) = Movers::new(scene).span() else {
        return Err(Error::Usage(
            "no curve of the scene has a `mover`: nothing would move (give a curve \
             `\"mover\": {\"shape\": \"dot\"}`)"
                .into(),
        ));
    };
    let span = match duration {
        Some(d) if !(d.is_finite() && d > 0.0) => {
            return Err(Error::Usage(format!(
                "--duration must be a positive number of seconds, got {d}"
            )))
        }
        Some(d) => d,
        None => t1 - t0,
    };
    // Relative slack so that an end exactly on a frame counts despite rounding.
    let frames = (span * fps as f64 * (1.0 + 1e-12)).floor() + 1.0;
    if frames > MAX_FRAMES as f64 {
        return Err(Error::Usage(format!(
            "{frames} frames ({span} s at {fps} fps); at most {MAX_FRAMES}: lower --fps or --duration"
        )));
    }
    Ok((0..frames as usize)
        .map(|k| t0 + k as f64 / fps as f64)
        .collect())
}

/// Delay of GIF frame `k` in hundredths of a second: the rounded frame boundaries, so that the
/// delays add up to the animation's length (30 fps: 3, 4, 3, 3, 4, 3, …).
pub fn gif_delay(k: usize, fps: u32) -> u16 {
    let at = |k: usize| (k as f64 * 100.0 / fps as f64).round() as u64;
    (at(k + 1) - at(k)).min(u16::MAX as u64) as u16
}

/// Frames rendered ahead, beside the paths' picture, to choose a GIF's palette from.
const PALETTE_FRAMES: usize = 8;
/// At most this many bytes of them.
const PALETTE_SAMPLE_BYTES: usize = 256 << 20;

/// A GIF palette and the nearest-colour lookup into it.
pub struct Palette {
    colors: Vec<[u8; 3]>,
    nearest: HashMap<[u8; 3], u8>,
}

impl Palette {
    /// 256 colours for a scene whose paths and some frames look like `background` (RGBA rows,
    /// one picture or several after each other): the background
    /// colour and each mover colour exactly; each mover colour over the background at the
    /// ghosts' opacity and at `levels` opacities evenly spaced up to 1 (anti-aliased rims and
    /// the trails' fading ramp, which would otherwise snap to the nearest path colour and
    /// tint), `levels` = 120 / movers within 4 … 24 so that these take at most half the
    /// palette; and the rest chosen from the pictures by NeuQuant.
    pub fn for_scene(scene: &ValidScene, background: &[u8]) -> Palette {
        let byte = |c: f32| (c.clamp(0.0, 1.0) * 255.0).round() as u8;
        let bg = scene.background.map(byte);
        let mut exact: Vec<[u8; 3]> = vec![[bg[0], bg[1], bg[2]]];
        let levels = (120 / scene.movers.len().max(1)).clamp(4, 24);
        let opacities: Vec<f32> = (1..=levels)
            .rev()
            .map(|k| k as f32 / levels as f32)
            .chain([super::frames::GHOST_ALPHA])
            .collect();
        for m in &scene.movers {
            for &f in &opacities {
                let c: [u8; 3] = std::array::from_fn(|i| {
                    let f = f as f64;
                    let v = m.color[i] as f64 * f + scene.background[i] as f64 * (1.0 - f);
                    (v.clamp(0.0, 1.0) * 255.0).round() as u8
                });
                if !exact.contains(&c) && exact.len() < 128 {
                    exact.push(c);
                }
            }
        }
        let mut colors = exact;
        let rest = 256 - colors.len();
        if background.len() >= 4 && rest > 0 {
            let quant = color_quant::NeuQuant::new(10, rest, background);
            for c in quant.color_map_rgb().chunks_exact(3) {
                colors.push([c[0], c[1], c[2]]);
            }
        }
        colors.resize(256, colors[0]);
        Palette {
            colors,
            nearest: HashMap::new(),
        }
    }

    /// The palette as GIF wants it: `r, g, b` × 256.
    pub fn rgb(&self) -> Vec<u8> {
        self.colors.iter().flatten().copied().collect()
    }

    /// Index of the nearest colour (squared distance in sRGB values; ties to the lower index).
    pub fn index(&mut self, c: [u8; 3]) -> u8 {
        if let Some(i) = self.nearest.get(&c) {
            return *i;
        }
        let d = |p: &[u8; 3]| {
            (0..3)
                .map(|i| (p[i] as i32 - c[i] as i32).pow(2))
                .sum::<i32>()
        };
        let (i, _) = self
            .colors
            .iter()
            .enumerate()
            .min_by_key(|(_, p)| d(p))
            .unwrap_or((0, &[0; 3]));
        self.nearest.insert(c, i as u8);
        i as u8
    }
}

fn gif_error(e: gif::EncodingError) -> Error {
    match e {
        gif::EncodingError::Io(e) => output::failed(e),
        other => Error::Image(other.to_string()),
    }
}

/// What `animate` writes.
pub struct Request {
    /// Frames per second.
    pub fps: u32,
    /// The frame times ([`frame_times`]).
    pub times: Vec<f64>,
    /// The animated image.
    pub output: Destination,
    /// Its container.
    pub container: Container,
    /// A folder for `frame_00000.png` … as well.
    pub frames_dir: Option<PathBuf>,
}

/// Renders the animation of `scene` and writes it as `request` says: frames rendered on this
/// thread, encoded on another as they come; every file by [`output::write`]'s rules, so a failed
/// run leaves no partial file behind. Reruns on one adapter write the same bytes.
pub fn write_animation(gpu: &Gpu, scene: &ValidScene, request: &Request) -> Result<(), Error> {
    let (width, height) = (scene.width, scene.height);
    if request.container == Container::Gif && (width > 65535 || height > 65535) {
        return Err(Error::Usage(
            "GIF images are at most 65535 pixels a side".into(),
        ));
    }
    if let Some(dir) = &request.frames_dir {
        std::fs::create_dir_all(dir).map_err(|source| Error::Write {
            path: dir.display().to_string(),
            source,
        })?;
    }
    let background = gpu.render_target(scene)?;
    // The title and legend, drawn over every frame as `render` draws them over the picture.
    let overlay = Overlay::new(&scene_labels(scene), width, height);
    let palette = match request.container {
        Container::Gif => {
            let mut pixels = Vec::with_capacity(width as usize * height as usize * 4);
            gpu.read_rows(&background, &mut |rows| {
                pixels.extend_from_slice(rows);
                Ok(())
            })?;
            overlay.apply_rows(&mut pixels, width, 0);
            // A few frames beside the paths, so that the colours movers, ghosts and trails
            // make over the paths are in the sample the palette is chosen from.
            let frame = pixels.len().max(1);
            let count = (PALETTE_SAMPLE_BYTES / frame).clamp(1, PALETTE_FRAMES);
            let n = request.times.len();
            let picks: Vec<f64> = (0..count.min(n))
                .map(|i| request.times[(2 * i + 1) * n / (2 * count.min(n))])
                .collect();
            render_over(gpu, scene, &background, &picks, &mut |mut f| {
                overlay.apply_rows(&mut f, width, 0);
                pixels.extend_from_slice(&f);
                Ok(())
            })?;
            Some(Palette::for_scene(scene, &pixels))
        }
        Container::Apng => None,
    };
    // Two frames queued at most: rendering waits for a slow encoder rather than piling up.
    let (tx, rx) = std::sync::mpsc::sync_channel::<Vec<u8>>(2);
    std::thread::scope(|scope| {
        let encoder = scope.spawn(move || {
            let mut received = 0usize;
            let mut frames = rx.iter().inspect(|_| received += 1);
            let result = output::write(&request.output, |w| match palette {
                Some(p) => write_gif(w, width, height, request, p, &mut frames),
                None => write_apng(w, width, height, request, &mut frames),
            });
            // Drain, so that the renderer never blocks on a failed encoder.
            drop(frames);
            result
        });
        let mut stopped = false;
        let mut send = |mut pixels: Vec<u8>| {
            overlay.apply_rows(&mut pixels, width, 0);
            tx.send(pixels).map_err(|_| {
                stopped = true;
                Error::Gpu("the encoder stopped".into())
            })
        };
        let rendered = render_over(gpu, scene, &background, &request.times, &mut send);
        drop(tx);
        let encoded = encoder
            .join()
            .unwrap_or_else(|_| Err(Error::Gpu("the encoder thread panicked".into())));
        match rendered {
            Ok(()) => encoded,
            // The encoder's own error (a full disk…) when it stopped first.
            Err(_) if stopped && encoded.is_err() => encoded,
            Err(e) => Err(e),
        }
    })
}

/// Takes frame `k` from `frames`, or says that the animation ended early.
fn next(frames: &mut dyn Iterator<Item = Vec<u8>>, k: usize, n: usize) -> Result<Vec<u8>, Error> {
    frames
        .next()
        .ok_or_else(|| Error::Gpu(format!("animation ended after {k} of {n} frames")))
}

/// Writes `frame_KKKKK.png` into the request's folder, if any.
fn write_frame_file(
    request: &Request,
    k: usize,
    width: u32,
    height: u32,
    rgba: &[u8],
) -> Result<(), Error> {
    let Some(dir) = &request.frames_dir else {
        return Ok(());
    };
    let dest = Destination::Path(dir.join(format!("frame_{k:05}.png")));
    output::write(&dest, |w| {
        crate::io::write_png_rows(w, width, height, |png| {
            png.write_all(rgba).map_err(output::failed)
        })
    })
}

/// An animated GIF of the frames, looping forever.
fn write_gif(
    w: &mut dyn Write,
    width: u32,
    height: u32,
    request: &Request,
    mut palette: Palette,
    frames: &mut dyn Iterator<Item = Vec<u8>>,
) -> Result<(), Error> {
    let n = request.times.len();
    let mut encoder =
        gif::Encoder::new(w, width as u16, height as u16, &palette.rgb()).map_err(gif_error)?;
    encoder
        .set_repeat(gif::Repeat::Infinite)
        .map_err(gif_error)?;
    let mut indices = vec![0u8; width as usize * height as usize];
    let mut previous = indices.clone();
    let mut part = Vec::new();
    for k in 0..n {
        let rgba = next(frames, k, n)?;
        // Runs of one colour (the background above all) skip the lookup.
        let mut last = None;
        for (i, p) in indices.iter_mut().zip(rgba.chunks_exact(4)) {
            let c = [p[0], p[1], p[2]];
            *i = match last {
                Some((l, index)) if l == c => index,
                _ => palette.index(c),
            };
            last = Some((c, *i));
        }
        // After the first frame only the rectangle that changed is written, over the frame
        // before (kept): a mover over still paths costs its own box, not the image.
        let [left, top, w, h] = match k {
            0 => [0, 0, width, height],
            _ => changed(&previous, &indices, width).unwrap_or([0, 0, 1, 1]),
        };
        part.clear();
        for y in top..top + h {
            let row = (y * width + left) as usize;
            part.extend_from_slice(&indices[row..row + w as usize]);
        }
        let frame = gif::Frame {
            left: left as u16,
            top: top as u16,
            width: w as u16,
            height: h as u16,
            delay: gif_delay(k, request.fps),
            dispose: gif::DisposalMethod::Keep,
            buffer: std::borrow::Cow::Borrowed(&part),
            ..Default::default()
        };
        encoder.write_frame(&frame).map_err(gif_error)?;
        std::mem::swap(&mut previous, &mut indices);
        write_frame_file(request, k, width, height, &rgba)?;
    }
    encoder.into_inner().map_err(gif_error)?;
    Ok(())
}

/// The smallest rectangle `[left, top, width, height]` holding every pixel where the two
/// frames of `width` columns differ; `None` where they are equal.
fn changed(a: &[u8], b: &[u8], width: u32) -> Option<[u32; 4]> {
    let w = width as usize;
    let rows: Vec<usize> = (0..a.len() / w)
        .filter(|&y| a[y * w..(y + 1) * w] != b[y * w..(y + 1) * w])
        .collect();
    let (&top, &bottom) = (rows.first()?, rows.last()?);
    let (mut lo, mut hi) = (w, 0);
    for &y in &rows {
        let (ra, rb) = (&a[y * w..(y + 1) * w], &b[y * w..(y + 1) * w]);
        if let Some(x) = (0..lo).find(|&x| ra[x] != rb[x]) {
            lo = x;
        }
        if let Some(x) = (hi..w).rev().find(|&x| ra[x] != rb[x]) {
            hi = x;
        }
    }
    let hi = hi.max(lo);
    Some([
        lo as u32,
        top as u32,
        (hi - lo + 1) as u32,
        (bottom - top + 1) as u32,
    ])
}

/// An animated PNG of the frames, looping forever, each shown for `1/fps` s.
fn write_apng(
    w: &mut dyn Write,
    width: u32,
    height: u32,
    request: &Request,
    frames: &mut dyn Iterator<Item = Vec<u8>>,
) -> Result<(), Error> {
    let n = request.times.len();
    let mut encoder = png::Encoder::new(w, width, height);
    encoder.set_color(png::ColorType::Rgba);
    encoder.set_depth(png::BitDepth::Eight);
    encoder.set_compression(png::Compression::Fast);
    encoder.set_filter(png::Filter::Adaptive);
    let png = crate::io::png_error;
    encoder.set_animated(n as u32, 0).map_err(png)?;
    encoder
        .set_frame_delay(1, request.fps as u16)
        .map_err(png)?;
    let mut writer = encoder.write_header().map_err(png)?;
    for k in 0..n {
        let rgba = next(frames, k, n)?;
        writer.write_image_data(&rgba).map_err(png)?;
        write_frame_file(request, k, width, height, &rgba)?;
    }
    writer.finish().map_err(png)
}

#[cfg(test)]
mod tests {
    use super::changed;

    #[test]
    fn the_changed_rectangle_holds_every_difference_and_no_more() {
        let (w, h) = (7usize, 5usize);
        let a = vec![0u8; w * h];
        assert_eq!(changed(&a, &a, w as u32), None);
        for (points, want) in [
            (vec![(3, 2)], [3, 2, 1, 1]),
            (vec![(0, 0), (6, 4)], [0, 0, 7, 5]),
            (vec![(5, 1), (2, 3), (4, 2)], [2, 1, 4, 3]),
        ] {
            let mut b = a.clone();
            for (x, y) in points {
                b[y * w + x] = 9;
            }
            assert_eq!(changed(&a, &b, w as u32), Some(want));
        }
    }
}
