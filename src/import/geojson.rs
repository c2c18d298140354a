//! GeoJSON (RFC 7946, read with serde_json): every `LineString` and each line of a
//! `MultiLineString` becomes a curve through its positions `[lon, lat(, height)]`, in the same
//! local east-north-up frame as GPX (tangent at the first position, or `--origin`); a
//! feature's `name` property is its curves' label. A `FeatureCollection`, a `Feature`, a bare
//! geometry and `GeometryCollection`s are read; other geometries (points, polygons) are left
//! out. The text is held whole while it is read (GeoJSON is one JSON value).

use super::geo::{check_degrees, Frame};
use super::Options;
use crate::error::{Error, ImportError};
use crate::scene::{CurveSpec, Scene};
use serde_json::Value;

/// Reads GeoJSON `text` (`path` names it in errors).
pub fn read(text: &str, path: &str, options: &Options) -> Result<Scene, Error> {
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
    };
    reader.object(&root, "the top level", None, 0)?;
    if reader.curves.is_empty() {
        return Err(ImportError::Empty {
            path: path.to_string(),
            what: "no LineString or MultiLineString with two or more positions".into(),
        }
        .into());
    }
    Ok(Scene {
        curves: reader.curves,
        ..Scene::default()
    })
}

struct Reader<'a> {
    path: &'a str,
    options: &'a Options,
    frame: Option<Frame>,
    curves: Vec<CurveSpec>,
}

/// Nesting deeper than this is refused (a hostile file would otherwise recurse without end).
const MAX_DEPTH: usize = 64;

impl Reader<'_> {
    fn bad(&self, place: &str, why: impl Into<String>) -> Error {
        super::at(self.path, place, why)
    }

    fn object(
        &mut self,
        v: &Value,
        place: &str,
        label: Option<&str>,
        depth: usize,
    ) -> Result<(), Error> {
        if depth > MAX_DEPTH {
            return Err(self.bad(place, format!("nested more than {MAX_DEPTH} deep")));
        }
        let kind = v.get("type").and_then(Value::as_str).unwrap_or("");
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
                let name = v
                    .get("properties")
                    .and_then(|p| p.get("name"))
                    .and_then(Value::as_str);
                match v.get("geometry") {
                    Some(Value::Null) | None => {}
                    Some(g) => self.object(g, &format!("{place}.geometry"), name, depth + 1)?,
                }
            }
            "GeometryCollection" => {
                let Some(list) = v.get("geometries").and_then(Value::as_array) else {
                    return Err(self.bad(place, "a GeometryCollection needs a `geometries` array"));
                };
                for (i, g) in list.iter().enumerate() {
                    self.object(g, &format!("{place}.geometries[{i}]"), label, depth + 1)?;
                }
            }
            "LineString" => {
                let line = v.get("coordinates").unwrap_or(&Value::Null);
                self.line(line, &format!("{place}.coordinates"), label)?;
            }
            "MultiLineString" => {
                let Some(lines) = v.get("coordinates").and_then(Value::as_array) else {
                    return Err(self.bad(
                        place,
                        "a MultiLineString needs `coordinates`, an array of lines",
                    ));
                };
                for (i, l) in lines.iter().enumerate() {
                    self.line(l, &format!("{place}.coordinates[{i}]"), label)?;
                }
            }
            "Point" | "MultiPoint" | "Polygon" | "MultiPolygon" => {}
            _ => {
                return Err(self.bad(
                    place,
                    format!(
                        "`type` must be a GeoJSON object type, got {}",
                        v.get("type").unwrap_or(&Value::Null)
                    ),
                ))
            }
        }
        Ok(())
    }

    fn line(&mut self, v: &Value, place: &str, label: Option<&str>) -> Result<(), Error> {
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
            return Ok(());
        }
        let points = points
            .into_iter()
            .map(|[e, n, u]| super::geo::metres(e, n, u, three_d))
            .collect();
        let c = self.options.curve(points, None, label.map(str::to_string));
        self.curves.push(c);
        Ok(())
    }
}
