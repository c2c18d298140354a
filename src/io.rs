//! Output encodings: CSV of vertices and PNG images, streamed into any writer (the CLI's writers
//! come from [`crate::output`], which decides how a destination is replaced).

use crate::cpu::Tessellation;
use crate::error::Error;
use crate::output::{self, Destination};
use std::fmt::Write as _;
use std::io::Write;
use std::path::Path;

/// CSV with header `curve,vertex,t,x,y,z` and, when the tessellation has derivatives,
/// `dx,dy,dz,ddx,ddy,ddz,s`: one row per vertex, curves in scene order. `t` is the curve parameter
/// (segment index + u, or the time when the curve has `times`); derivatives are with respect to
/// `u`, or to time with `times`; `s` is the arc length from the curve's start.
pub fn csv(t: &Tessellation) -> String {
    let mut out = Vec::new();
    // Writing to a Vec cannot fail.
    let _ = write_csv(&mut out, t);
    String::from_utf8(out).unwrap_or_default()
}

/// Writes [`csv`]'s text to `w`, a few thousand rows at a time.
pub fn write_csv(w: &mut dyn Write, t: &Tessellation) -> std::io::Result<()> {
    let extras = !t.extras.is_empty();
    let mut s = String::with_capacity(1 << 17);
    s.push_str("curve,vertex,t,x,y,z");
    if extras {
        s.push_str(",dx,dy,dz,ddx,ddy,ddz,s");
    }
    s.push('\n');
    for c in 0..t.ranges.len() {
        let e = t.curve_extras(c);
        for (i, v) in t.curve(c).iter().enumerate() {
            let [x, y, z] = v.position;
            // `{}` prints the shortest text that reads back to the same f32.
            let _ = write!(s, "{c},{i},{},{x},{y},{z}", v.param);
            if let Some(d) = e.get(i) {
                let [dx, dy, dz] = d.velocity;
                let [ax, ay, az] = d.acceleration;
                let _ = write!(s, ",{dx},{dy},{dz},{ax},{ay},{az},{}", d.s);
            }
            s.push('\n');
            if s.len() >= 1 << 16 {
                w.write_all(s.as_bytes())?;
                s.clear();
            }
        }
    }
    w.write_all(s.as_bytes())
}

/// Encodes a `width × height` straight-alpha RGBA8 PNG into `w` from the rows `rows` writes
/// (whole rows, top to bottom, as they come; the image crate's settings: balanced compression,
/// adaptive filters).
pub fn write_png_rows(
    w: &mut dyn Write,
    width: u32,
    height: u32,
    rows: impl FnOnce(&mut dyn Write) -> Result<(), Error>,
) -> Result<(), Error> {
    let mut encoder = png::Encoder::new(w, width, height);
    encoder.set_color(png::ColorType::Rgba);
    encoder.set_depth(png::BitDepth::Eight);
    encoder.set_compression(png::Compression::Fast);
    encoder.set_filter(png::Filter::Adaptive);
    let mut writer = encoder.write_header().map_err(png_error)?;
    let mut stream = writer.stream_writer_with_size(1 << 16).map_err(png_error)?;
    rows(&mut stream)?;
    stream.finish().map_err(png_error)?;
    writer.finish().map_err(png_error)
}

/// A PNG encoder's error as ours (I/O errors stay write errors).
pub fn png_error(e: png::EncodingError) -> Error {
    match e {
        png::EncodingError::IoError(e) => output::failed(e),
        other => Error::Image(other.to_string()),
    }
}

/// Encodes `image` as PNG into `path` (`-`: standard output) by [`output::write`]'s rules.
pub fn write_png(path: &Path, image: &image::RgbaImage) -> Result<(), Error> {
    output::write(&Destination::new(path), |w| {
        write_png_rows(w, image.width(), image.height(), |png| {
            png.write_all(image.as_raw()).map_err(output::failed)
        })
    })
}

/// Writes `bytes` to `path` (`-`: standard output) by [`output::write`]'s rules.
pub fn write_bytes(path: &Path, bytes: &[u8]) -> Result<(), Error> {
    output::write(&Destination::new(path), |w| {
        w.write_all(bytes).map_err(output::failed)
    })
}
