//! Output files: CSV of vertices, PNG images, both written atomically.

use crate::cpu::Tessellation;
use crate::error::Error;
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::Path;

/// CSV with header `curve,vertex,t,x,y,z` and, when the tessellation has derivatives,
/// `dx,dy,dz,ddx,ddy,ddz,s`: one row per vertex, curves in scene order. `t` is the curve parameter
/// (segment index + u, or the time when the curve has `times`); derivatives are with respect to
/// `u`, or to time with `times`; `s` is the arc length from the curve's start.
pub fn csv(t: &Tessellation) -> String {
    let extras = !t.extras.is_empty();
    let mut s = String::with_capacity(t.vertices.len() * if extras { 120 } else { 48 } + 64);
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
        }
    }
    s
}

/// Writes `bytes` to a temporary file beside `path`, then renames it over `path`: an interrupted
/// or failed run never leaves a truncated file, and an existing file survives a failure.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), Error> {
    let err = |source| Error::Write {
        path: path.display().to_string(),
        source,
    };
    let name = path
        .file_name()
        .ok_or_else(|| err(std::io::Error::other("not a file name")))?;
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(name);
    tmp_name.push(format!(".{}.tmp", std::process::id()));
    let tmp = path.with_file_name(tmp_name);
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(err)
}

/// Encodes `image` as PNG and writes it atomically.
pub fn write_png(path: &Path, image: &image::RgbaImage) -> Result<(), Error> {
    let mut bytes = Vec::new();
    image
        .write_to(
            &mut std::io::Cursor::new(&mut bytes),
            image::ImageFormat::Png,
        )
        .map_err(|e| Error::Image(e.to_string()))?;
    write_atomic(path, &bytes)
}
