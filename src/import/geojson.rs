//! GeoJSON (RFC 7946, read with serde_json): every `LineString` and each line of a
//! `MultiLineString` becomes a curve through its positions `[lon, lat(, height)]`, in the same
//! local east-north-up frame as GPX (tangent at the first position, or `--origin`). A
//! `FeatureCollection`, a `Feature`, a bare geometry and `GeometryCollection`s are read; other
//! geometries (points, polygons) and lines of fewer than two positions are left out, counted
//! in the file's warning line. The text is held whole while it is read (GeoJSON is one JSON
//! value); a UTF-8 byte order mark before it is skipped.
//!
//! One feature is one track: its lines (a `MultiLineString`'s, or a collection's) are pieces
//! of one curve group, drawn in one colour, its `name` property the label of the first piece
//! alone, so that the legend has one entry for it. A bare line geometry is a track of its own.

use super::geo::{check_degrees, Frame};
use super::Options;
use crate::display::shown;
use crate::error::{Error, ImportError};
use crate::scene::{ColorSpec, CurveSpec, Scene, PALETTE};
use serde_json::Value;
use std::collections::BTreeMap;

/// Reads GeoJSON `text` (`path` names it in errors and the warning), with its warning line:
/// what is not imported.
pub fn read(text: &str, path: &str, options: &Options) -> Result<(Scene, Option<String>), Error> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let root: Value = serde_json::from_str(text).map_err(|e| ImportError::Syntax {
        path: path.to_string(),
        format: "GeoJSON",
        why: e.to_string(),
    })?;
    let mut reader = Reader {
        path,
        options,
        frame: options.origin.map(|[lat, lon]| Frame::at(lat, lon, 0.0)),
        curves: Vec::new(),
        tracks: 0,
        left_out: BTreeMap::new(),
        labels: super::Labels::default(),
    };
    reader.object(&root, "the top level", None, 0)?;
    let warning = reader.warning();
    if reader.curves.is_empty() {
        let found = match &warning {
            Some(w) => format!(" ({})", &w[path.len() + 2..]),
            None => String::new(),
        };
        return Err(ImportError::Empty {
            path: path.to_string(),
            what: format!("no LineString or MultiLineString with two or more positions{found}"),
        }
        .into());
    }
    // One colour a track: where a track has several pieces, every curve names its track's
    // palette colour (else the palette by curve index already gives each track its own).
    let pieces = reader.curves.len();
    let mut tracks: Vec<usize> = reader.curves.iter().map(|(_, t)| *t).collect();
    tracks.dedup();
    let mut curves = Vec::with_capacity(pieces);
    let mut rank = 0;
    let mut previous = None;
    for (mut c, track) in reader.curves {
        if previous.is_some_and(|p| p != track) {
            rank += 1;
        }
        previous = Some(track);
        if tracks.len() < pieces {
            c.color = Some(palette_color(rank));
        }
        curves.push(c);
    }
    Ok((
        Scene {
            curves,
            ..Scene::default()
        },
        warning,
    ))
}

/// Palette colour `k` (cycled) as a scene writes it: the same floats the default gives.
fn palette_color(k: usize) -> ColorSpec {
    let c = PALETTE[k % PALETTE.len()];
    // Through the f32's shortest text, so the JSON says `0.533`, not `0.5329999923706055`.
    ColorSpec::Floats(
        c.iter()
            .map(|v| v.to_string().parse().unwrap_or(f64::from(*v)))
            .collect(),
    )
}

/// What a JSON value is, for a message: `a number (42)`, `null`, `an array`, …
fn what_is(v: &Value) -> String {
    let text = |v: &Value| shown(&v.to_string());
    match v {
        Value::Null => "null".into(),
        Value::Bool(_) => format!("a boolean ({})", text(v)),
        Value::Number(_) => format!("a number ({})", text(v)),
        Value::String(_) => format!("a string ({})", text(v)),
        Value::Array(_) => "an array".into(),
        Value::Object(_) => "an object".into(),
    }
}

struct Reader<'a> {
    path: &'a str,
    options: &'a Options,
    frame: Option<Frame>,
    /// Each curve with its track's number.
    curves: Vec<(CurveSpec, usize)>,
    /// Tracks begun (features and bare lines).
    tracks: usize,
    /// What is left out, counted by its name in the warning: `(one, many)`.
    left_out: BTreeMap<(&'static str, &'static str), usize>,
    /// The features' names as legend labels.
    labels: super::Labels,
}

/// A track being read: its number and its label.
#[derive(Clone, Copy)]
struct Track<'v> {
    number: usize,
    label: Option<&'v str>,
}

/// A line left out for having fewer than two positions, as the warning counts it.
const SHORT: &str = "line of fewer than 2 positions";
const SHORT_MANY: &str = "lines of fewer than 2 positions";

/// Nesting deeper than this is refused (a hostile file would otherwise recurse without end).
const MAX_DEPTH: usize = 64;

impl<'v> Reader<'_> {
    fn bad(&self, place: &str, why: impl Into<String>) -> Error {
        super::at(self.path, place, why)
    }

    fn leave_out(&mut self, one: &'static str, many: &'static str) {
        *self.left_out.entry((one, many)).or_default() += 1;
    }

    /// `PATH: not imported: 2 Points, 1 Polygon (only lines become curves); …`.
    fn warning(&self) -> Option<String> {
        let mut shapes = Vec::new();
        let mut short = None;
        for (&(one, many), &n) in &self.left_out {
            let item = format!("{n} {}", if n == 1 { one } else { many });
            match one {
                SHORT => short = Some(item),
                _ => shapes.push(item),
            }
        }
        let mut parts = Vec::new();
        if !shapes.is_empty() {
            parts.push(format!("{} (only lines become curves)", shapes.join(", ")));
        }
        parts.extend(short);
        parts.extend(self.labels.note());
        (!parts.is_empty()).then(|| format!("{}: not imported: {}", self.path, parts.join("; ")))
    }

    /// The track of a line: the feature's, else a new one.
    fn track(&mut self, within: Option<Track<'v>>) -> Track<'v> {
        within.unwrap_or_else(|| {
            self.tracks += 1;
            Track {
                number: self.tracks - 1,
                label: None,
            }
        })
    }

    fn object(
        &mut self,
        v: &'v Value,
        place: &str,
        within: Option<Track<'v>>,
        depth: usize,
    ) -> Result<(), Error> {
        if depth > MAX_DEPTH {
            return Err(self.bad(place, format!("nested more than {MAX_DEPTH} deep")));
        }
        let kind = match v.get("type") {
            Some(Value::String(kind)) => kind.as_str(),
            Some(other) => {
                return Err(self.bad(
                    place,
                    format!(
                        "`type` must be the name of a GeoJSON object type, got {}",
                        what_is(other)
                    ),
                ))
            }
            None if v.is_object() => {
                return Err(self.bad(place, "a GeoJSON object needs a `type`, and this has none"))
            }
            None => {
                return Err(self.bad(
                    place,
                    format!(
                        "a GeoJSON object (with a `type`) was expected, got {}",
                        what_is(v)
                    ),
                ))
            }
        };
        match kind {
            "FeatureCollection" => {
                let Some(features) = v.get("features").and_then(Value::as_array) else {
                    return Err(self.bad(place, "a FeatureCollection needs a `features` array"));
                };
                for (i, f) in features.iter().enumerate() {
                    self.object(f, &format!("features[{i}]"), None, depth + 1)?;
                }
            }
            "Feature" => {
                let label = v
                    .get("properties")
                    .and_then(|p| p.get("name"))
                    .and_then(Value::as_str);
                let track = Track {
                    label,
                    ..self.track(None)
                };
                match v.get("geometry") {
                    Some(Value::Null) | None => {}
                    Some(g) => {
                        self.object(g, &format!("{place}.geometry"), Some(track), depth + 1)?
                    }
                }
            }
            "GeometryCollection" => {
                let Some(list) = v.get("geometries").and_then(Value::as_array) else {
                    return Err(self.bad(place, "a GeometryCollection needs a `geometries` array"));
                };
                for (i, g) in list.iter().enumerate() {
                    self.object(g, &format!("{place}.geometries[{i}]"), within, depth + 1)?;
                }
            }
            "LineString" => {
                let line = v.get("coordinates").unwrap_or(&Value::Null);
                let track = self.track(within);
                self.line(line, &format!("{place}.coordinates"), track)?;
            }
            "MultiLineString" => {
                let Some(lines) = v.get("coordinates").and_then(Value::as_array) else {
                    return Err(self.bad(
                        place,
                        "a MultiLineString needs `coordinates`, an array of lines",
                    ));
                };
                let track = self.track(within);
                for (i, l) in lines.iter().enumerate() {
                    self.line(l, &format!("{place}.coordinates[{i}]"), track)?;
                }
            }
            "Point" => self.leave_out("Point", "Points"),
            "MultiPoint" => self.leave_out("MultiPoint", "MultiPoints"),
            "Polygon" => self.leave_out("Polygon", "Polygons"),
            "MultiPolygon" => self.leave_out("MultiPolygon", "MultiPolygons"),
            _ => {
                return Err(self.bad(
                    place,
                    format!(
                        "`type` must be a GeoJSON object type (FeatureCollection, Feature, \
                         GeometryCollection, LineString, MultiLineString, Point, MultiPoint, \
                         Polygon, MultiPolygon), got `{}`",
                        shown(kind)
                    ),
                ))
            }
        }
        Ok(())
    }

    fn line(&mut self, v: &Value, place: &str, track: Track<'v>) -> Result<(), Error> {
        let Some(list) = v.as_array() else {
            return Err(self.bad(place, "a line's coordinates must be an array of positions"));
        };
        let mut points = Vec::with_capacity(list.len());
        let mut three_d = !self.options.flat;
        for (i, p) in list.iter().enumerate() {
            let here = format!("{place}[{i}]");
            let nums: Option<Vec<f64>> = p
                .as_array()
                .map(|a| a.iter().map(Value::as_f64).collect::<Option<Vec<f64>>>())
                .unwrap_or(None);
            let Some(nums) = nums.filter(|n| (2..=3).contains(&n.len())) else {
                return Err(self.bad(
                    &here,
                    "a position must be [longitude, latitude] or [longitude, latitude, height]",
                ));
            };
            let (lon, lat, h) = (nums[0], nums[1], nums.get(2).copied());
            check_degrees(lat, lon).map_err(|(what, value, max)| ImportError::Degrees {
                path: self.path.to_string(),
                place: here.clone(),
                what,
                value,
                min: -max,
                max,
            })?;
            three_d &= h.is_some();
            let frame = *self
                .frame
                .get_or_insert_with(|| Frame::at(lat, lon, h.unwrap_or(0.0)));
            points.push(frame.enu(lat, lon, h.unwrap_or(0.0)));
        }
        if points.len() < 2 {
            self.leave_out(SHORT, SHORT_MANY);
            return Ok(());
        }
        let points = points
            .into_iter()
            .map(|[e, n, u]| super::geo::metres(e, n, u, three_d))
            .collect();
        // The track's label on its first piece alone: one legend entry a track.
        let first = self.curves.last().is_none_or(|(_, t)| *t != track.number);
        let label = track
            .label
            .filter(|_| first)
            .and_then(|l| self.labels.label(|| format!("feature {}", track.number), l));
        let c = self.options.curve(points, None, label);
        self.curves.push((c, track.number));
        Ok(())
    }
}
