//! Point tables (the `csv` crate): one curve per id, in the order the ids first appear, through
//! the rows of that id in table order.
//!
//! Columns are found by the flags (`--id --x --y --z --t`), else by the first header name (any
//! case) of [`DEFAULT_NAMES`]; x and y are required. When x and y are found as longitude and
//! latitude names (`lon`, `lat`, …), or with `--geo`, they are degrees through the same local
//! east-north-up frame as GPX (tangent at the first row, or `--origin`), z a height in metres.
//! `t` is seconds as written, or ISO 8601 date-times (then seconds since the earliest); an
//! empty `t` cell is interpolated by distance as in GPX. The file is read row by row: what is
//! held is the points (about 48 bytes a row), never the text.

use super::geo::{check_degrees, Frame};
use super::{at, fill_times, not_increasing, Options};
use crate::error::{Error, ImportError};
use crate::scene::{Coords, Scene};
use std::collections::HashMap;
use std::io::Read;
use time::format_description::well_known::Iso8601;

/// Header names each column is looked for by, in order, when no flag names it.
pub const DEFAULT_NAMES: [(&str, &[&str]); 5] = [
    ("id", &["id", "track", "curve", "track_id", "name"]),
    ("x", &["x", "lon", "longitude", "lng"]),
    ("y", &["y", "lat", "latitude"]),
    ("z", &["z", "ele", "elevation", "alt", "altitude", "height"]),
    ("t", &["t", "time", "timestamp", "seconds"]),
];

/// One curve being gathered.
struct Group {
    id: String,
    points: Vec<Coords>,
    times: Vec<Option<f64>>,
}

/// How the `t` column reads: seconds, or date-times (seconds since the first one read, shifted
/// to the earliest at the end).
#[derive(Clone, Copy, PartialEq)]
enum Clock {
    Unknown,
    Seconds,
    Dates { first: i128 },
}

/// Reads a table from `reader` (`path` names it in errors).
pub fn read(reader: impl Read, path: &str, options: &Options) -> Result<Scene, Error> {
    let mut rdr = ::csv::ReaderBuilder::new()
        .trim(::csv::Trim::All)
        .from_reader(reader);
    let syntax = |e: ::csv::Error| {
        Error::Import(ImportError::Syntax {
            path: path.to_string(),
            format: "CSV",
            why: e.to_string(),
        })
    };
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
    let geographic = options.geographic
        || (c.x.is_none()
            && c.y.is_none()
            && !header[x].eq_ignore_ascii_case("x")
            && !header[y].eq_ignore_ascii_case("y"));
    let mut groups: Vec<Group> = Vec::new();
    let mut by_id: HashMap<String, usize> = HashMap::new();
    let mut frame = options.origin.map(|[lat, lon]| Frame::at(lat, lon, 0.0));
    let mut clock = Clock::Unknown;
    let mut record = ::csv::StringRecord::new();
    while rdr.read_record(&mut record).map_err(syntax)? {
        let line = record.position().map_or(0, |p| p.line());
        let place = |col: usize| format!("line {line}, column `{}`", header[col]);
        let number = |col: usize| -> Result<f64, Error> {
            let cell = record.get(col).unwrap_or("");
            match cell.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(v),
                _ => Err(at(
                    path,
                    place(col),
                    format!("`{cell}` is not a finite number"),
                )),
            }
        };
        let (vx, vy) = (number(x)?, number(y)?);
        let vz = z.map(number).transpose()?;
        let point = if geographic {
            let (lat, lon) = (vy, vx);
            check_degrees(lat, lon).map_err(|(what, value, max)| ImportError::Degrees {
                path: path.to_string(),
                place: format!("line {line}"),
                what,
                value,
                min: -max,
                max,
            })?;
            let f = *frame.get_or_insert_with(|| Frame::at(lat, lon, vz.unwrap_or(0.0)));
            let [e, n, u] = f.enu(lat, lon, vz.unwrap_or(0.0));
            super::geo::metres(e, n, u, vz.is_some() && !options.flat)
        } else {
            match (vz, options.flat) {
                (Some(vz), false) => Coords::from(&[vx, vy, vz][..]),
                _ => Coords::from(&[vx, vy][..]),
            }
        };
        let time = match t.filter(|_| !options.no_times) {
            Some(col) => read_time(record.get(col).unwrap_or(""), &mut clock)
                .map_err(|why| at(path, place(col), why))?,
            None => None,
        };
        let key = id.map_or("", |col| record.get(col).unwrap_or(""));
        let g = match by_id.get(key) {
            Some(&g) => g,
            None => {
                by_id.insert(key.to_string(), groups.len());
                groups.push(Group {
                    id: key.to_string(),
                    points: Vec::new(),
                    times: Vec::new(),
                });
                groups.len() - 1
            }
        };
        groups[g].points.push(point);
        groups[g].times.push(time);
    }
    if groups.is_empty() {
        return Err(ImportError::Empty {
            path: path.to_string(),
            what: "no rows below the header".into(),
        }
        .into());
    }
    // Date-times: seconds since the earliest.
    let shift = match clock {
        Clock::Dates { .. } => groups
            .iter()
            .flat_map(|g| g.times.iter().flatten())
            .fold(f64::INFINITY, |a, b| a.min(*b)),
        _ => 0.0,
    };
    let mut curves = Vec::with_capacity(groups.len());
    for g in groups {
        let name = |what: &str| match id {
            Some(_) => format!("id `{}`: {what}", g.id),
            None => what.to_string(),
        };
        let times = match g.times.iter().any(Option::is_some) {
            false => None,
            true => {
                let mut times = fill_times(&g.points, &g.times).map_err(|i| {
                    at(
                        path,
                        name(&format!("row {i} of the curve")),
                        "has no time and no timed rows on both sides to interpolate between",
                    )
                })?;
                times.iter_mut().for_each(|x| *x -= shift);
                if let Some((i, why)) = not_increasing(&times) {
                    return Err(at(path, name(&format!("row {i} of the curve")), why));
                }
                Some(times)
            }
        };
        let label = id.map(|_| g.id.clone());
        curves.push(options.curve(g.points, times, label));
    }
    Ok(Scene {
        curves,
        ..Scene::default()
    })
}

/// A `t` cell: seconds, a date-time, or empty (`None`); the first value decides the column's
/// clock.
fn read_time(cell: &str, clock: &mut Clock) -> Result<Option<f64>, String> {
    if cell.is_empty() {
        return Ok(None);
    }
    match (*clock, cell.parse::<f64>()) {
        (Clock::Dates { .. }, Ok(_)) => {
            return Err(format!("`{cell}` is a number in a column of date-times"))
        }
        (Clock::Seconds, Err(_)) => return Err(format!("`{cell}` is not a number of seconds")),
        (_, Ok(v)) if v.is_finite() => {
            *clock = Clock::Seconds;
            return Ok(Some(v));
        }
        (_, Ok(_)) => return Err(format!("`{cell}` is not a finite number of seconds")),
        (_, Err(_)) => {}
    }
    let parsed = time::OffsetDateTime::parse(cell, &Iso8601::PARSING)
        .or_else(|_| {
            time::PrimitiveDateTime::parse(cell, &Iso8601::PARSING).map(|d| d.assume_utc())
        })
        .map_err(|_| format!("`{cell}` is neither seconds nor an ISO 8601 date-time"))?;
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
