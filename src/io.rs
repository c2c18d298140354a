//! Output encodings: vertices as CSV or NumPy `.npy`, and PNG images, streamed into any writer
//! (the CLI's writers come from [`crate::output`], which decides how a destination is replaced).

use crate::error::Error;
use crate::layout::{Extra, Vertex};
use crate::output::{self, Destination};
use crate::vertex::{Rows, Tessellation};
use std::io::Write;
use std::path::Path;

/// One column of the vertex files (CSV and `.npy`), named as in their headers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Column {
    /// The curve's 0-based index in the scene (u4).
    Curve,
    /// The vertex's index within its curve (u4).
    Vertex,
    /// The curve parameter: segment index + u, or the time when the curve has `times`.
    T,
    /// Position x.
    X,
    /// Position y.
    Y,
    /// Position z.
    Z,
    /// Velocity x (derivative with respect to u, or to time with `times`).
    Dx,
    /// Velocity y.
    Dy,
    /// Velocity z.
    Dz,
    /// Acceleration x.
    Ddx,
    /// Acceleration y.
    Ddy,
    /// Acceleration z.
    Ddz,
    /// Arc length from the curve's start.
    S,
}

impl Column {
    /// Every column, in the default order.
    pub const ALL: [Column; 13] = [
        Column::Curve,
        Column::Vertex,
        Column::T,
        Column::X,
        Column::Y,
        Column::Z,
        Column::Dx,
        Column::Dy,
        Column::Dz,
        Column::Ddx,
        Column::Ddy,
        Column::Ddz,
        Column::S,
    ];

    /// The header name.
    pub fn name(self) -> &'static str {
        [
            "curve", "vertex", "t", "x", "y", "z", "dx", "dy", "dz", "ddx", "ddy", "ddz", "s",
        ][self as usize]
    }

    /// Whether the column needs the derivatives and arc length.
    pub fn is_extra(self) -> bool {
        self as usize >= Column::Dx as usize
    }

    /// Parses a comma-separated list such as `x,y,s` (each name once, in the order written).
    pub fn parse_list(list: &str) -> Result<Vec<Column>, Error> {
        let mut out: Vec<Column> = Vec::new();
        for name in list.split(',').map(str::trim) {
            let c = Column::ALL
                .into_iter()
                .find(|c| c.name() == name)
                .ok_or_else(|| {
                    let known = Column::ALL.map(Column::name).join(",");
                    Error::Usage(format!(
                        "--columns: unknown column `{name}` (known: {known})"
                    ))
                })?;
            if out.contains(&c) {
                return Err(Error::Usage(format!("--columns: `{name}` given twice")));
            }
            out.push(c);
        }
        Ok(out)
    }

    /// The columns a tessellation has: all 13 with derivatives, else the first 6.
    pub fn of(t: &Tessellation) -> &'static [Column] {
        if t.extras.is_empty() {
            &Column::ALL[..6]
        } else {
            &Column::ALL
        }
    }

    /// Bytes of the column in an `.npy` record.
    fn npy_size(self) -> usize {
        if self.is_position() {
            8
        } else {
            4
        }
    }

    /// Whether the column is a coordinate of the position (f64 in `.npy`: origin + relative).
    pub fn is_position(self) -> bool {
        matches!(self, Column::X | Column::Y | Column::Z)
    }

    /// The column of one vertex: an index, a coordinate, or an f32 value.
    fn get(self, row: &Row<'_>) -> Cell {
        let e = row.extra;
        Cell::Value(match self {
            Column::Curve => return Cell::Index(row.curve),
            Column::Vertex => return Cell::Index(row.vertex),
            Column::T => row.v.param,
            Column::X | Column::Y | Column::Z => {
                let k = self as usize - Column::X as usize;
                return Cell::Position(row.v.position[k], row.origin[k]);
            }
            Column::Dx => e.velocity[0],
            Column::Dy => e.velocity[1],
            Column::Dz => e.velocity[2],
            Column::Ddx => e.acceleration[0],
            Column::Ddy => e.acceleration[1],
            Column::Ddz => e.acceleration[2],
            Column::S => e.s,
        })
    }
}

enum Cell {
    Index(u32),
    Value(f32),
    /// A coordinate relative to the curve's origin, and the origin's coordinate.
    Position(f32, f64),
}

impl Cell {
    /// A coordinate in scene units: `origin + relative`, added in f64.
    fn coordinate(relative: f32, origin: f64) -> f64 {
        origin + f64::from(relative)
    }
}

/// One vertex with its place.
struct Row<'a> {
    curve: u32,
    vertex: u32,
    origin: [f64; 3],
    v: &'a Vertex,
    extra: &'a Extra,
}

/// Calls `f` for the vertices `rows` (indices into `t.vertices`), in order; curve numbers start
/// at `first_curve`.
fn for_rows(
    t: Rows<'_>,
    first_curve: u32,
    rows: std::ops::Range<usize>,
    mut f: impl FnMut(&Row<'_>),
) {
    let zero = <Extra as bytemuck::Zeroable>::zeroed();
    let mut c = t.ranges.partition_point(|r| (r.end as usize) <= rows.start);
    let mut k = rows.start;
    while k < rows.end && c < t.ranges.len() {
        let r = &t.ranges[c];
        let end = (r.end as usize).min(rows.end);
        let origin = t.origins.get(c).copied().unwrap_or_default().to_array();
        let first = if c == 0 { t.first_vertex } else { 0 };
        for row in k.max(r.start as usize)..end {
            f(&Row {
                curve: first_curve + c as u32,
                vertex: first + (row - r.start as usize) as u32,
                origin,
                v: &t.vertices[row],
                extra: t.extras.get(row).unwrap_or(&zero),
            });
        }
        k = end;
        c += 1;
    }
}

/// Rows per chunk of the parallel encoders.
const CHUNK_ROWS: usize = 1 << 15;

/// How rows become a vertex file's bytes: the columns and the format. It is `Sync`, so threads
/// can encode consecutive parts side by side while one [`VertexWriter`] writes them in order
/// ([`VertexWriter::write_encoded`]).
#[derive(Debug, Clone)]
pub struct Encoder {
    columns: Vec<Column>,
    npy: bool,
}

impl Encoder {
    /// The encoding of `columns` as `.npy` records (`npy`) or CSV lines, as a [`VertexWriter`]
    /// of the same columns and format writes them.
    pub fn new(columns: &[Column], npy: bool) -> Encoder {
        Encoder {
            columns: columns.to_vec(),
            npy,
        }
    }

    /// Appends the rows of `part` to `out`; its curves are numbered from `first_curve`.
    pub fn encode(
        &self,
        part: Rows<'_>,
        first_curve: u32,
        out: &mut Vec<u8>,
    ) -> std::io::Result<()> {
        self.encode_rows(part, first_curve, 0..part.vertices.len(), out)
    }

    fn encode_rows(
        &self,
        part: Rows<'_>,
        first_curve: u32,
        rows: std::ops::Range<usize>,
        out: &mut Vec<u8>,
    ) -> std::io::Result<()> {
        if self.columns.iter().any(|c| c.is_extra()) && part.extras.len() != part.vertices.len() {
            return Err(std::io::Error::other(
                "derivative columns asked of a tessellation without derivatives",
            ));
        }
        let columns = &self.columns[..];
        // Exact for .npy; CSV rows of these scenes take about 9 bytes a value.
        let row_bytes: usize = if self.npy {
            columns.iter().map(|c| c.npy_size()).sum()
        } else {
            9 * columns.len()
        };
        out.reserve(rows.len() * row_bytes);
        if self.npy && columns == Column::ALL && cfg!(target_endian = "little") {
            // The default columns: one fixed record per row, no per-column dispatch.
            for_rows(part, first_curve, rows, |row| {
                out.extend_from_slice(bytemuck::bytes_of(&FullRecord::of(row)))
            });
        } else if self.npy {
            for_rows(part, first_curve, rows, |row| npy_record(columns, row, out));
        } else {
            for_rows(part, first_curve, rows, |row| csv_line(columns, row, out));
        }
        Ok(())
    }
}

/// Encodes `t`'s vertices chunk by chunk on all threads and writes the chunks to `w` in order;
/// each group of chunks is written while the next one is encoded (two groups of at most
/// `CHUNK_ROWS` rows per thread are held at a time).
fn write_chunked(
    w: &mut dyn Write,
    t: Rows<'_>,
    first_curve: u32,
    encoder: &Encoder,
) -> std::io::Result<()> {
    let threads = crate::parallel::threads().min(16);
    let n = t.vertices.len();
    let (mut encoded, mut next) = (vec![Vec::new(); threads], vec![Vec::new(); threads]);
    for group in (0..n).step_by(CHUNK_ROWS * threads) {
        std::thread::scope(|s| {
            // Each thread encodes into a buffer it owns: the Vec headers side by side in one
            // array would share a cache line, and every byte pushed would bounce it between
            // the cores (2.5× slower CSV).
            let jobs: Vec<_> = next
                .iter_mut()
                .enumerate()
                .map(|(k, buf)| {
                    let start = (group + k * CHUNK_ROWS).min(n);
                    let end = (start + CHUNK_ROWS).min(n);
                    let mut own = std::mem::take(buf);
                    own.clear();
                    s.spawn(move || {
                        encoder.encode_rows(t, first_curve, start..end, &mut own)?;
                        Ok::<_, std::io::Error>(own)
                    })
                })
                .collect();
            encoded.iter().try_for_each(|buf| w.write_all(buf))?;
            for (buf, job) in next.iter_mut().zip(jobs) {
                *buf = job
                    .join()
                    .unwrap_or_else(|e| std::panic::resume_unwind(e))?;
            }
            Ok::<_, std::io::Error>(())
        })?;
        std::mem::swap(&mut encoded, &mut next);
    }
    encoded.iter().try_for_each(|buf| w.write_all(buf))
}

/// CSV with the header line `curve,vertex,t,x,y,z` and, when the tessellation has derivatives,
/// `dx,dy,dz,ddx,ddy,ddz,s`: one row per vertex, curves in scene order. `t` is the curve parameter
/// (segment index + u, or the time when the curve has `times`); derivatives are with respect to
/// `u`, or to time with `times`; `s` is the arc length from the curve's start.
pub fn csv(t: &Tessellation) -> String {
    let mut out = Vec::new();
    // Writing to a Vec cannot fail.
    let _ = write_csv(&mut out, t, Column::of(t));
    String::from_utf8(out).unwrap_or_default()
}

/// Writes `columns` of `t` as CSV: a header line of the column names, then one line per vertex.
/// Values are the shortest decimal text that reads back to the same f32 (zmij); coordinates of
/// curves with an origin ([`crate::origin`]) are `origin + relative` in f64, written as the
/// shortest text that reads back to the same f64.
pub fn write_csv(w: &mut dyn Write, t: &Tessellation, columns: &[Column]) -> std::io::Result<()> {
    let mut out = VertexWriter::csv(w, columns)?;
    out.write(t.into())?;
    out.finish()
}

/// Writes `columns` of `t` as a NumPy `.npy` file (format version 1.0, little-endian): a
/// one-dimensional structured array of one record per vertex, `curve` and `vertex` as `<u4`, the
/// coordinates `x`, `y`, `z` as `<f8` (origin + relative, so world coordinates keep their
/// precision), every other column as `<f4`, so `np.load(path)["x"]` is the x column.
pub fn write_npy(w: &mut dyn Write, t: &Tessellation, columns: &[Column]) -> std::io::Result<()> {
    let rows = Rows::from(t).len();
    let mut out = VertexWriter::npy(w, columns, rows)?;
    out.write(t.into())?;
    out.finish()
}

/// A vertex file written part by part ([`Rows`] of consecutive curves, in scene order), as
/// [`write_csv`] and [`write_npy`] write a whole tessellation: an engine or the CLI can write
/// each GPU batch from where it was read back, holding no copy of the vertices.
pub struct VertexWriter<'w> {
    w: &'w mut dyn Write,
    encoder: Encoder,
    curves: u32,
    rows: usize,
    /// Rows an `.npy` header announced.
    declared: Option<usize>,
}

impl<'w> VertexWriter<'w> {
    /// A CSV file: writes the header line.
    pub fn csv(w: &'w mut dyn Write, columns: &[Column]) -> std::io::Result<VertexWriter<'w>> {
        let header = columns.iter().map(|c| c.name()).collect::<Vec<_>>();
        writeln!(w, "{}", header.join(","))?;
        Ok(VertexWriter::new(w, columns, false, None))
    }

    /// An `.npy` file of `rows` records (the header states the shape): writes the header.
    pub fn npy(
        w: &'w mut dyn Write,
        columns: &[Column],
        rows: usize,
    ) -> std::io::Result<VertexWriter<'w>> {
        w.write_all(&npy_header(columns, rows))?;
        Ok(VertexWriter::new(w, columns, true, Some(rows)))
    }

    /// The `rows` records of an `.npy` file of `columns` without its header ([`npy_header`]
    /// describes them): the body of an array in memory, such as the Python package's.
    pub fn npy_records(w: &'w mut dyn Write, columns: &[Column], rows: usize) -> VertexWriter<'w> {
        VertexWriter::new(w, columns, true, Some(rows))
    }

    fn new(
        w: &'w mut dyn Write,
        columns: &[Column],
        npy: bool,
        declared: Option<usize>,
    ) -> VertexWriter<'w> {
        VertexWriter {
            w,
            encoder: Encoder::new(columns, npy),
            curves: 0,
            rows: 0,
            declared,
        }
    }

    /// Writes the rows of the next curves.
    pub fn write(&mut self, part: Rows<'_>) -> std::io::Result<()> {
        let rows = part.len();
        self.admit(rows)?;
        write_chunked(self.w, part, self.curves, &self.encoder)?;
        self.rows += rows;
        self.curves += part.ranges.len() as u32;
        Ok(())
    }

    /// The encoding of this file, for threads that encode parts themselves.
    pub fn encoder(&self) -> &Encoder {
        &self.encoder
    }

    /// Writes `bytes`, which [`Encoder::encode`] made of the `rows` rows of the next `curves`
    /// curves (numbered from this writer's count of curves so far).
    pub fn write_encoded(&mut self, bytes: &[u8], rows: usize, curves: u32) -> std::io::Result<()> {
        self.admit(rows)?;
        self.w.write_all(bytes)?;
        self.rows += rows;
        self.curves += curves;
        Ok(())
    }

    /// Writes the vertices of the curves `prepared` holds (the CPU backend): chunks encoded on
    /// every thread by [`crate::cpu::Prepared::stream`], written here in scene order as they
    /// come, so the tessellation is never held whole.
    pub fn write_prepared(&mut self, prepared: &crate::cpu::Prepared<'_>) -> std::io::Result<()> {
        let encoder = self.encoder.clone();
        // Written chunks' buffers go back to the threads: no fresh pages each.
        let spare = std::sync::Mutex::new(Vec::<Vec<u8>>::new());
        let spare = || {
            spare
                .lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner)
        };
        prepared.stream(
            |part| {
                let mut bytes = spare().pop().unwrap_or_default();
                let rows = part.rows();
                encoder.encode(rows, part.first_curve as u32, &mut bytes)?;
                Ok((bytes, rows.len(), part.curves_ended))
            },
            |(mut bytes, rows, curves)| {
                self.write_encoded(&bytes, rows, curves)?;
                bytes.clear();
                spare().push(bytes);
                Ok(())
            },
        )
    }

    /// Curves written so far: the number the next part's first curve gets.
    pub fn curves(&self) -> u32 {
        self.curves
    }

    /// Refuses rows beyond what an `.npy` header announced.
    fn admit(&self, rows: usize) -> std::io::Result<()> {
        match self.declared {
            Some(d) if self.rows + rows > d => Err(std::io::Error::other(format!(
                "{} rows for an .npy file of {d}",
                self.rows + rows
            ))),
            _ => Ok(()),
        }
    }

    /// Checks that an `.npy` file got the rows its header announced.
    pub fn finish(self) -> std::io::Result<()> {
        match self.declared {
            Some(d) if d != self.rows => Err(std::io::Error::other(format!(
                "{} rows written of an .npy file of {d}",
                self.rows
            ))),
            _ => Ok(()),
        }
    }
}

fn csv_line(columns: &[Column], row: &Row<'_>, out: &mut Vec<u8>) {
    let mut ints = itoa::Buffer::new();
    let mut floats = zmij::Buffer::new();
    for (k, c) in columns.iter().enumerate() {
        if k > 0 {
            out.push(b',');
        }
        let text = match c.get(row) {
            Cell::Index(i) => ints.format(i),
            Cell::Value(v) if v.is_finite() => trim_zero(floats.format_finite(v)),
            Cell::Value(v) => floats.format(v),
            Cell::Position(v, 0.0) if v.is_finite() => trim_zero(floats.format_finite(v)),
            Cell::Position(v, o) => {
                let x = Cell::coordinate(v, o);
                if x.is_finite() {
                    trim_zero(floats.format_finite(x))
                } else {
                    floats.format(x)
                }
            }
        };
        out.extend_from_slice(text.as_bytes());
    }
    out.push(b'\n');
}

/// `1.0` as `1`, as Rust's and NumPy's shortest forms print whole numbers.
fn trim_zero(s: &str) -> &str {
    s.strip_suffix(".0").unwrap_or(s)
}

/// An `.npy` record of every column ([`Column::ALL`]), laid out as the header describes it
/// (on little-endian machines, whose native order is the file's).
#[repr(C, packed)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct FullRecord {
    curve: u32,
    vertex: u32,
    t: f32,
    position: [f64; 3],
    velocity: [f32; 3],
    acceleration: [f32; 3],
    s: f32,
}

impl FullRecord {
    fn of(row: &Row<'_>) -> FullRecord {
        let (v, e) = (row.v, row.extra);
        FullRecord {
            curve: row.curve,
            vertex: row.vertex,
            t: v.param,
            position: std::array::from_fn(|k| Cell::coordinate(v.position[k], row.origin[k])),
            velocity: e.velocity,
            acceleration: e.acceleration,
            s: e.s,
        }
    }
}

fn npy_record(columns: &[Column], row: &Row<'_>, out: &mut Vec<u8>) {
    for c in columns {
        match c.get(row) {
            Cell::Index(i) => out.extend_from_slice(&i.to_le_bytes()),
            Cell::Value(v) => out.extend_from_slice(&v.to_le_bytes()),
            Cell::Position(v, o) => out.extend_from_slice(&Cell::coordinate(v, o).to_le_bytes()),
        }
    }
}

/// The `.npy` 1.0 header of `rows` records of `columns`: magic, version, header length, and the
/// dictionary padded with spaces to a multiple of 64 bytes and ended by a newline.
pub fn npy_header(columns: &[Column], rows: usize) -> Vec<u8> {
    let descr = columns
        .iter()
        .map(|c| {
            let ty = match c {
                Column::Curve | Column::Vertex => "<u4",
                Column::X | Column::Y | Column::Z => "<f8",
                _ => "<f4",
            };
            format!("('{}', '{ty}')", c.name())
        })
        .collect::<Vec<_>>()
        .join(", ");
    let mut dict = format!("{{'descr': [{descr}], 'fortran_order': False, 'shape': ({rows},), }}");
    let unpadded = 10 + dict.len() + 1;
    dict.push_str(&" ".repeat(unpadded.next_multiple_of(64) - unpadded));
    dict.push('\n');
    let mut out = b"\x93NUMPY\x01\x00".to_vec();
    out.extend_from_slice(&(dict.len() as u16).to_le_bytes());
    out.extend_from_slice(dict.as_bytes());
    out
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Parts written one after another give the bytes of the whole, curve numbers continuing
    /// from part to part; an `.npy` file that gets other rows than its header says is an error.
    #[test]
    fn parts_write_the_file_of_the_whole() {
        let scene = crate::random::random_scene(300, 5, 4.0, 256)
            .validate()
            .unwrap();
        let options = crate::vertex::Options { extras: true };
        let parts = crate::cpu::tessellate_parts_on(&scene.curves, options, 3);
        assert_eq!(parts.len(), 3);
        let whole = crate::cpu::try_tessellate_with(&scene.curves, options).unwrap();
        let rows = Rows::from(&whole).len();
        assert_eq!(rows, whole.vertices.len());
        for npy in [false, true] {
            let mut expected = Vec::new();
            let mut got = Vec::new();
            if npy {
                write_npy(&mut expected, &whole, &Column::ALL).unwrap();
            } else {
                write_csv(&mut expected, &whole, &Column::ALL).unwrap();
            }
            let mut w = if npy {
                VertexWriter::npy(&mut got, &Column::ALL, rows).unwrap()
            } else {
                VertexWriter::csv(&mut got, &Column::ALL).unwrap()
            };
            for p in &parts {
                w.write(p.into()).unwrap();
            }
            w.finish().unwrap();
            assert!(expected == got, "npy {npy}");
            // The same parts encoded apart (as threads do) and written in order.
            let mut apart = Vec::new();
            let mut w = if npy {
                VertexWriter::npy(&mut apart, &Column::ALL, rows).unwrap()
            } else {
                VertexWriter::csv(&mut apart, &Column::ALL).unwrap()
            };
            let encoder = w.encoder().clone();
            for p in &parts {
                let mut bytes = Vec::new();
                encoder.encode(p.into(), w.curves(), &mut bytes).unwrap();
                let part = Rows::from(p);
                w.write_encoded(&bytes, part.len(), p.ranges.len() as u32)
                    .unwrap();
            }
            w.finish().unwrap();
            assert!(expected == apart, "npy {npy}, encoded apart");
        }
        let mut sink = Vec::new();
        let mut w = VertexWriter::npy(&mut sink, &Column::ALL, rows).unwrap();
        w.write((&parts[0]).into()).unwrap();
        assert!(w.finish().is_err());
        let mut w = VertexWriter::npy(&mut sink, &Column::ALL, 1).unwrap();
        assert!(w.write((&parts[0]).into()).is_err());
    }
}
