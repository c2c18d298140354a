//! Point tables (the `csv` crate): one curve per id, in the order the ids first appear, through
//! the rows of that id in table order.
//!
//! Columns are found by the flags (`--id --x --y --z --t`), else by the first header name (any
//! case) of [`DEFAULT_NAMES`]; x and y are required. When x and y are found as longitude and
//! latitude names (`lon`, `lat`, …), or with `--geo`, they are degrees through the same local
//! east-north-up frame as GPX (tangent at the first row, or `--origin`), z a height in metres.
//! `t` is seconds as written, or ISO 8601 date-times (then seconds since the earliest); an
//! empty `t` cell is interpolated by distance between the timed rows around it,
//! `t_j = t_a + (t_b − t_a)·s_j/s_b` (`s` the chord length from row a). Fields are separated
//! by `--delimiter`, else by the most frequent of `,` `;` and tab in the header line (a comma
//! where none is). Where fields are not separated by commas (`;`, tab), a number may be written
//! with a decimal comma, as European spreadsheets export it (`47,1` is 47.1). A UTF-8 byte
//! order mark is skipped.
//!
//! Rows that repeat the point of the row before them in their curve without a time of their
//! own (or with the same time) are dropped and counted in the warning: they add no geometry,
//! and their time by distance would equal their neighbour's. An id of one row is left out (one
//! point is not a curve), named in the warning, as are the columns not used.
//!
//! **Memory.** The file is read twice, row by row, never held: the first pass counts each
//! id's rows, the second fills vectors reserved to those counts, so that nothing grows by
//! doubling. What is held is the scene's own data, at most [`BYTES_PER_ROW`] (40) bytes a row
//! and about [`BYTES_PER_ID`] an id; a table whose estimate passes [`MAX_BYTES`] is refused
//! after the first pass, before its points are read, with the estimate.

use super::geo::{check_degrees, Frame};
use super::{at, distance, Labels, Options};
use crate::display::shown;
use crate::error::{Error, ImportError};
use crate::scene::{Coords, CurveSpec, Scene};
use std::collections::HashMap;
use std::io::{Read, Seek, SeekFrom};
use time::format_description::well_known::Iso8601;

/// Header names each column is looked for by, in order, when no flag names it.
pub const DEFAULT_NAMES: [(&str, &[&str]); 5] = [
    ("id", &["id", "track", "curve", "track_id", "name"]),
    ("x", &["x", "lon", "longitude", "lng"]),
    ("y", &["y", "lat", "latitude"]),
    ("z", &["z", "ele", "elevation", "alt", "altitude", "height"]),
    ("t", &["t", "time", "timestamp", "seconds"]),
];

/// Most bytes a row costs in the scene: its point (held inline, 2 or 3 coordinates) and its
/// time.
pub const BYTES_PER_ROW: usize = std::mem::size_of::<Coords>() + std::mem::size_of::<f64>();

/// About the bytes an id (a curve) costs beyond its rows, its name's bytes counted twice on
/// top (the curve's label and the table of ids).
pub const BYTES_PER_ID: usize =
    std::mem::size_of::<CurveSpec>() + std::mem::size_of::<Track>() + 2 * ID_ENTRY;

/// What an id costs in the table of ids: its name's box and the entry, with the table's spare
/// room.
const ID_ENTRY: usize = 2 * (std::mem::size_of::<Box<str>>() + std::mem::size_of::<Count>());

/// The most memory a table's points may take (4 GiB, the budget of a tessellation's output:
/// a scene larger than that could not be tessellated anyway).
pub const MAX_BYTES: u64 = 4 << 30;

/// How the `t` column reads: seconds, or date-times (seconds since the first one read, shifted
/// to the earliest at the end).
#[derive(Clone, Copy, PartialEq)]
enum Clock {
    Unknown,
    Seconds,
    Dates { first: i128 },
}

/// An id's rows by the first pass, and its curve once the second pass meets it.
struct Count {
    rows: usize,
    track: Option<usize>,
}

/// The last row of a curve with a time: where it is, and the time as written.
struct Timed {
    index: usize,
    line: u64,
    t: f64,
    cell: String,
}

/// One curve being gathered.
struct Track {
    id: String,
    points: Vec<Coords>,
    /// One a point (NaN: none yet) where the table has times; else empty.
    times: Vec<f64>,
    last_timed: Option<Timed>,
    /// Rows without a time since the last timed one (or the start), and the first one's line.
    pending: usize,
    pending_line: u64,
    repeated: usize,
}

/// Reads a table from `reader` (`path` names it in errors and the warning), with its warning
/// line: columns not used, ids of one row, repeated rows.
pub fn read(
    reader: impl Read + Seek,
    path: &str,
    options: &Options,
) -> Result<(Scene, Option<String>), Error> {
    read_within(reader, path, options, MAX_BYTES)
}

/// [`read`], refusing a table whose points would take more than `max_bytes` (estimated after
/// the first pass, before they are read).
pub fn read_within(
    mut reader: impl Read + Seek,
    path: &str,
    options: &Options,
    max_bytes: u64,
) -> Result<(Scene, Option<String>), Error> {
    let io = |source| Error::Read {
        path: path.to_string(),
        source,
    };
    let delimiter = match options.delimiter {
        Some(d) => d,
        None => sniff(&mut reader).map_err(io)?,
    };
    let syntax = |e: ::csv::Error| {
        Error::Import(ImportError::Syntax {
            path: path.to_string(),
            format: "CSV",
            why: e.to_string(),
        })
    };
    let mut builder = ::csv::ReaderBuilder::new();
    builder.delimiter(delimiter).trim(::csv::Trim::All);
    reader.seek(SeekFrom::Start(0)).map_err(io)?;
    let mut rdr = builder.from_reader(&mut reader);
    let header: Vec<String> = rdr
        .headers()
        .map_err(syntax)?
        .iter()
        .map(String::from)
        .collect();
    let c = &options.columns;
    let given = [&c.id, &c.x, &c.y, &c.z, &c.t];
    let mut index = [None; 5];
    for (k, (role, names)) in DEFAULT_NAMES.iter().enumerate() {
        let find = |name: &str| header.iter().position(|h| h.eq_ignore_ascii_case(name));
        index[k] = match given[k] {
            Some(name) => Some(find(name).ok_or_else(|| missing(path, role, name, &header))?),
            None => names.iter().find_map(|n| find(n)),
        };
    }
    let [id, x, y, z, t] = index;
    let (Some(x), Some(y)) = (x, y) else {
        let role = if x.is_none() { "x" } else { "y" };
        let names = DEFAULT_NAMES[if x.is_none() { 1 } else { 2 }].1.join("`/`");
        return Err(missing(path, role, &names, &header));
    };
    let used = |col: usize| index.contains(&Some(col));
    // Without an id column, a column named like one (`vehicle_id`, `trackID`) is suggested.
    let hint = match id {
        None => header
            .iter()
            .enumerate()
            .find(|&(k, h)| !used(k) && names_an_id(h))
            .map(|(_, h)| h.as_str()),
        Some(_) => None,
    };
    let geographic = options.geographic
        || (c.x.is_none()
            && c.y.is_none()
            && !header[x].eq_ignore_ascii_case("x")
            && !header[y].eq_ignore_ascii_case("y"));
    if options.origin.is_some() && !geographic {
        return Err(Error::Usage(format!(
            "{path}: --origin places the frame of longitudes and latitudes, and this table's \
             x and y (`{}`, `{}`) are not degrees (--geo says they are)",
            shown(&header[x]),
            shown(&header[y])
        )));
    }

    // First pass: each id's rows, so that the second reserves exactly.
    let mut record = ::csv::StringRecord::new();
    let mut counts: HashMap<Box<str>, Count> = HashMap::new();
    let mut rows = 0u64;
    while rdr.read_record(&mut record).map_err(syntax)? {
        rows += 1;
        let key = id.map_or("", |col| record.get(col).unwrap_or(""));
        match counts.get_mut(key) {
            Some(n) => n.rows += 1,
            None => {
                counts.insert(
                    key.into(),
                    Count {
                        rows: 1,
                        track: None,
                    },
                );
                let table = counts.len() as u64 * ID_ENTRY as u64;
                if table > max_bytes {
                    return Err(too_large(path, rows, counts.len() as u64, table, max_bytes));
                }
            }
        }
    }
    if rows == 0 {
        return Err(ImportError::Empty {
            path: path.to_string(),
            what: "no rows below the header".into(),
        }
        .into());
    }
    let timed = t.is_some() && !options.no_times;
    let per_row = if timed {
        BYTES_PER_ROW
    } else {
        std::mem::size_of::<Coords>()
    } as u64;
    let (mut curves_rows, mut curves, mut names) = (0u64, 0u64, 0u64);
    for (key, n) in counts.iter().filter(|(_, n)| n.rows > 1) {
        curves_rows += n.rows as u64;
        curves += 1;
        names += key.len() as u64;
    }
    let estimate = curves_rows * per_row
        + curves * BYTES_PER_ID as u64
        + 2 * names
        + counts.len() as u64 * ID_ENTRY as u64;
    if estimate > max_bytes {
        return Err(too_large(path, rows, curves, estimate, max_bytes));
    }

    // Second pass: the points.
    reader.seek(SeekFrom::Start(0)).map_err(io)?;
    let mut rdr = builder.from_reader(&mut reader);
    rdr.headers().map_err(syntax)?;
    let mut tracks: Vec<Track> = Vec::new();
    let mut one_row: Vec<String> = Vec::new();
    let mut one_rows = 0usize;
    let mut frame = options.origin.map(|[lat, lon]| Frame::at(lat, lon, 0.0));
    let mut clock = Clock::Unknown;
    let hinted = |e: Error| with_hint(e, hint);
    while rdr.read_record(&mut record).map_err(syntax)? {
        let line = record.position().map_or(0, |p| p.line());
        let place = |col: usize| format!("line {line}, column `{}`", shown(&header[col]));
        let number = |col: usize| -> Result<f64, Error> {
            let cell = record.get(col).unwrap_or("");
            match decimal(cell, delimiter) {
                Ok(v) if v.is_finite() => Ok(v),
                _ => Err(at(
                    path,
                    place(col),
                    format!("`{}` is not a finite number", shown(cell)),
                )),
            }
        };
        let (vx, vy) = (number(x)?, number(y)?);
        let vz = z.map(number).transpose()?;
        if geographic {
            check_degrees(vy, vx).map_err(|(what, value, max)| ImportError::Degrees {
                path: path.to_string(),
                place: format!("line {line}"),
                what,
                value,
                min: -max,
                max,
            })?;
        }
        let time = match t.filter(|_| timed) {
            Some(col) => {
                let cell = record.get(col).unwrap_or("");
                read_time(cell, delimiter, &mut clock)
                    .map_err(|why| at(path, place(col), why))?
                    .map(|v| (v, cell))
            }
            None => None,
        };
        let key = id.map_or("", |col| record.get(col).unwrap_or(""));
        // Every key was counted by the first pass.
        let Some(count) = counts.get_mut(key) else {
            continue;
        };
        if count.rows < 2 {
            one_rows += 1;
            if one_row.len() < SHOWN_IDS {
                one_row.push(format!("`{}`", shown(key)));
            }
            continue;
        }
        let point = if geographic {
            let (lat, lon) = (vy, vx);
            let f = *frame.get_or_insert_with(|| Frame::at(lat, lon, vz.unwrap_or(0.0)));
            let [e, n, u] = f.enu(lat, lon, vz.unwrap_or(0.0));
            super::geo::metres(e, n, u, vz.is_some() && !options.flat)
        } else {
            match (vz, options.flat) {
                (Some(vz), false) => Coords::from(&[vx, vy, vz][..]),
                _ => Coords::from(&[vx, vy][..]),
            }
        };
        let g = match count.track {
            Some(g) => g,
            None => {
                count.track = Some(tracks.len());
                tracks.push(Track {
                    id: key.to_string(),
                    points: Vec::with_capacity(count.rows),
                    times: Vec::with_capacity(if timed { count.rows } else { 0 }),
                    last_timed: None,
                    pending: 0,
                    pending_line: 0,
                    repeated: 0,
                });
                tracks.len() - 1
            }
        };
        let track = &mut tracks[g];
        track.push(point, time, line, timed).map_err(|(l, why)| {
            hinted(at(path, time_place(l, t, &header), track.whose(why, id)))
        })?;
    }
    if tracks.is_empty() {
        let what = match id {
            Some(_) => format!(
                "every id has one row, and a curve needs at least 2 points (ids: {})",
                listed(&one_row, one_rows)
            ),
            None => "one row below the header, and a curve needs at least 2 points".into(),
        };
        return Err(ImportError::Empty {
            path: path.to_string(),
            what,
        }
        .into());
    }
    // Date-times: seconds since the earliest.
    let shift = match clock {
        Clock::Dates { .. } => tracks
            .iter()
            .flat_map(|g| g.times.iter().filter(|t| !t.is_nan()))
            .fold(f64::INFINITY, |a, b| a.min(*b)),
        _ => 0.0,
    };
    let repeated: usize = tracks.iter().map(|g| g.repeated).sum();
    let mut scene_curves = Vec::with_capacity(tracks.len());
    let mut labels = Labels::default();
    for mut g in tracks {
        let times = match g.last_timed.take() {
            None => None,
            Some(_) if g.pending > 0 => {
                let why = g.whose(
                    "has no time, and no row after it has one to interpolate from (where \
                     any row of a curve has a time, its first and last rows need one; \
                     --no-times imports the geometry alone)"
                        .into(),
                    id,
                );
                return Err(hinted(at(
                    path,
                    time_place(g.pending_line, t, &header),
                    why,
                )));
            }
            Some(_) => {
                let mut times = std::mem::take(&mut g.times);
                times.iter_mut().for_each(|x| *x -= shift);
                Some(times)
            }
        };
        let label = id.and_then(|_| labels.label(|| format!("id `{}`", shown(&g.id)), &g.id));
        scene_curves.push(options.curve(g.points, times, label));
    }
    let mut notes: Vec<String> = labels.note().into_iter().collect();
    let unused: Vec<String> = (0..header.len())
        .filter(|&k| !used(k))
        .map(|k| match header[k].as_str() {
            "" => format!("column {} (no name)", k + 1),
            h => format!("`{}`", shown(h)),
        })
        .collect();
    if !unused.is_empty() {
        let s = if unused.len() == 1 { "" } else { "s" };
        let hint = hint.map_or(String::new(), |h| {
            format!(" (if `{h}` names the curves: --id {h})", h = shown(h))
        });
        notes.push(format!("column{s} {}{hint}", unused.join(", ")));
    }
    if one_rows > 0 {
        let s = if one_rows == 1 { "" } else { "s" };
        notes.push(format!(
            "{one_rows} id{s} of one row (one point is not a curve): {}",
            listed(&one_row, one_rows)
        ));
    }
    if repeated > 0 {
        let s = if repeated == 1 { "" } else { "s" };
        notes.push(format!(
            "{repeated} row{s} repeating the point before in its curve without a time of \
             its own"
        ));
    }
    let warning =
        (!notes.is_empty()).then(|| format!("{path}: not imported: {}", notes.join("; ")));
    Ok((
        Scene {
            curves: scene_curves,
            ..Scene::default()
        },
        warning,
    ))
}

/// Ids of one row a warning names before `and N more`.
const SHOWN_IDS: usize = 5;

/// `a, b, c and 4 more`.
fn listed(shown: &[String], all: usize) -> String {
    match all - shown.len() {
        0 => shown.join(", "),
        more => format!("{} and {more} more", shown.join(", ")),
    }
}

/// `line 5, column `t``.
fn time_place(line: u64, t: Option<usize>, header: &[String]) -> String {
    match t {
        Some(col) => format!("line {line}, column `{}`", shown(&header[col])),
        None => format!("line {line}"),
    }
}

impl Track {
    /// `why`, saying which curve where the table has ids.
    fn whose(&self, why: String, id: Option<usize>) -> String {
        match id {
            Some(_) => format!("in id `{}`: {why}", shown(&self.id)),
            None => why,
        }
    }

    /// Adds a row at file line `line`, with its time and the cell as written: a repeated
    /// point without a time of its own is counted, not added (the one before it takes a time
    /// the repeat has); an untimed run gets times by distance when the next timed row comes.
    /// `Err((line, why))` for times that do not increase or cannot be interpolated.
    fn push(
        &mut self,
        point: Coords,
        time: Option<(f64, &str)>,
        line: u64,
        timed: bool,
    ) -> Result<(), (u64, String)> {
        if self.points.last() == Some(&point) {
            let before = self.times.last().copied().filter(|t| !t.is_nan());
            match (time, before) {
                (None, _) => {
                    self.repeated += 1;
                    return Ok(());
                }
                (Some((t, _)), Some(b)) if t == b => {
                    self.repeated += 1;
                    return Ok(());
                }
                (Some(_), None) => {
                    // The untimed row before is this place; this row gives it its time.
                    self.points.pop();
                    self.times.pop();
                    self.pending -= 1;
                    self.repeated += 1;
                }
                // The same place at a later time: the track waits there.
                (Some(_), Some(_)) => {}
            }
        }
        self.points.push(point);
        if !timed {
            return Ok(());
        }
        let Some((t, cell)) = time else {
            self.times.push(f64::NAN);
            if self.pending == 0 {
                self.pending_line = line;
            }
            self.pending += 1;
            return Ok(());
        };
        self.times.push(t);
        let b = self.points.len() - 1;
        match &self.last_timed {
            None if self.pending > 0 => {
                return Err((
                    self.pending_line,
                    "has no time, and no row before it has one to interpolate from (where \
                     any row of a curve has a time, its first and last rows need one; \
                     --no-times imports the geometry alone)"
                        .into(),
                ));
            }
            None => {}
            Some(a) if t <= a.t => {
                return Err((
                    line,
                    format!(
                        "`{}` is not after `{}` at line {} (times must increase along a \
                         curve; --no-times imports the geometry alone)",
                        shown(cell),
                        shown(&a.cell),
                        a.line
                    ),
                ));
            }
            Some(a) if self.pending > 0 => {
                // `t_j = t_a + (t_b − t_a)·s_j/s_b`, `s` the chord length from row a.
                let (ia, ta) = (a.index, a.t);
                let run = &self.points[ia..=b];
                let total: f64 = run.windows(2).map(|w| distance(&w[0], &w[1])).sum();
                let mut s = 0.0;
                for j in ia + 1..b {
                    s += distance(&self.points[j - 1], &self.points[j]);
                    let f = match total > 0.0 {
                        true => s / total,
                        false => (j - ia) as f64 / (b - ia) as f64,
                    };
                    self.times[j] = ta + (t - ta) * f;
                }
                if (ia + 1..=b).any(|j| self.times[j] <= self.times[j - 1]) {
                    return Err((
                        line,
                        format!(
                            "the {} rows without a time between `{}` at line {} and `{}` here \
                             lie too close together to get increasing times by distance \
                             (--no-times imports the geometry alone)",
                            self.pending,
                            shown(&a.cell),
                            a.line,
                            shown(cell)
                        ),
                    ));
                }
            }
            Some(_) => {}
        }
        self.pending = 0;
        let last = self.last_timed.get_or_insert_with(|| Timed {
            index: 0,
            line: 0,
            t: 0.0,
            cell: String::new(),
        });
        last.index = b;
        last.line = line;
        last.t = t;
        last.cell.clear();
        last.cell.push_str(cell);
        Ok(())
    }
}

/// Whether a header name reads as an id: `id` at its end after `_`, `-` or a space (any
/// case), or `ID`/`Id` after a lowercase letter (`vehicleID`, `trackId`).
fn names_an_id(h: &str) -> bool {
    let lower = h.to_ascii_lowercase();
    if ["_id", "-id", " id"].iter().any(|s| lower.ends_with(s)) {
        return true;
    }
    let b = h.as_bytes();
    b.len() > 2 && (h.ends_with("ID") || h.ends_with("Id")) && b[b.len() - 3].is_ascii_lowercase()
}

/// `e` with the suggestion of `--id` where a column looks like the id (an error of times
/// going back is what one curve through several tracks' rows meets).
fn with_hint(e: Error, hint: Option<&str>) -> Error {
    match (e, hint) {
        (Error::Import(ImportError::At { path, place, why }), Some(h)) => {
            Error::Import(ImportError::At {
                path,
                place,
                why: format!(
                    "{why}; the table has no id column, so all its rows are one curve: if \
                     `{h}` names the curves, --id {h}",
                    h = shown(h)
                ),
            })
        }
        (e, _) => e,
    }
}

/// The field delimiter by the header line: the most frequent of `,` `;` and tab outside
/// quotes, a comma where none is (and on ties).
fn sniff(reader: &mut impl Read) -> std::io::Result<u8> {
    const MAX_LINE: usize = 1 << 20;
    let mut line = Vec::new();
    let mut buf = [0u8; 8192];
    while line.len() < MAX_LINE && !line.contains(&b'\n') {
        let n = reader.read(&mut buf)?;
        if n == 0 {
            break;
        }
        line.extend_from_slice(&buf[..n]);
    }
    let mut counts = [0usize; 3];
    let mut quoted = false;
    for &b in line.iter().take_while(|&&b| b != b'\n') {
        match b {
            b'"' => quoted = !quoted,
            b',' if !quoted => counts[0] += 1,
            b';' if !quoted => counts[1] += 1,
            b'\t' if !quoted => counts[2] += 1,
            _ => {}
        }
    }
    let best = (0..3).fold(0, |m, k| if counts[k] > counts[m] { k } else { m });
    Ok([b',', b';', b'\t'][best])
}

/// A number cell: Rust's (and C's) decimal point, or, in a table whose fields are not separated
/// by commas, one decimal comma in place of the point (`-8,25e3`).
fn decimal(cell: &str, delimiter: u8) -> Result<f64, std::num::ParseFloatError> {
    match cell.parse::<f64>() {
        Err(e) if delimiter != b',' && cell.matches(',').count() == 1 && !cell.contains('.') => {
            cell.replacen(',', ".", 1).parse().map_err(|_| e)
        }
        parsed => parsed,
    }
}

/// A `t` cell: seconds, a date-time, or empty (`None`); the first value decides the column's
/// clock.
fn read_time(cell: &str, delimiter: u8, clock: &mut Clock) -> Result<Option<f64>, String> {
    if cell.is_empty() {
        return Ok(None);
    }
    let cell_shown = shown(cell);
    match (*clock, decimal(cell, delimiter)) {
        (Clock::Dates { .. }, Ok(_)) => {
            return Err(format!(
                "`{cell_shown}` is a number in a column of date-times"
            ))
        }
        (Clock::Seconds, Err(_)) => {
            return Err(format!("`{cell_shown}` is not a number of seconds"))
        }
        (_, Ok(v)) if v.is_finite() => {
            *clock = Clock::Seconds;
            return Ok(Some(v));
        }
        (_, Ok(_)) => return Err(format!("`{cell_shown}` is not a finite number of seconds")),
        (_, Err(_)) => {}
    }
    let parsed = time::OffsetDateTime::parse(cell, &Iso8601::PARSING)
        .or_else(|_| {
            time::PrimitiveDateTime::parse(cell, &Iso8601::PARSING).map(|d| d.assume_utc())
        })
        .map_err(|_| format!("`{cell_shown}` is neither seconds nor an ISO 8601 date-time"))?;
    let ns = parsed.unix_timestamp_nanos();
    let first = match *clock {
        Clock::Dates { first } => first,
        _ => {
            *clock = Clock::Dates { first: ns };
            ns
        }
    };
    Ok(Some((ns - first) as f64 * 1e-9))
}

fn too_large(path: &str, rows: u64, curves: u64, bytes: u64, max: u64) -> Error {
    ImportError::TooLarge {
        path: path.to_string(),
        rows,
        curves,
        bytes,
        max,
    }
    .into()
}

fn missing(path: &str, role: &'static str, name: &str, header: &[String]) -> Error {
    let flag = match role {
        "id" => "id",
        "x" => "x",
        "y" => "y",
        "z" => "z",
        _ => "t",
    };
    ImportError::MissingColumn {
        path: path.to_string(),
        role,
        name: name.to_string(),
        found: header.join(", "),
        flag,
    }
    .into()
}
