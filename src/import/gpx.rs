//! GPX 1.0 and 1.1 (read as XML with `roxmltree`, which `usvg` brings; no DTD is fetched, no
//! entity is expanded beyond its limits): every track and every route becomes a curve group
//! through its points in the local east-north-up frame ([`super::geo`]), waypoints become
//! markers.
//!
//! Rules: the frame is tangent at the file's first point (tracks, then routes, then
//! waypoints; at its elevation, else 0), or at `--origin lat,lon` (height 0). Latitudes are
//! in [−90, 90], longitudes in [−180, 180]. A point's height is its elevation, else 0; a run
//! whose every point has an elevation is 3D (`[east, north, up]`), any other (and every run
//! with `--2d`) is `[east, north]`. A track of several segments is one logical track: its
//! segments are curves of one colour (the track's place in the palette) and one legend entry
//! (its name, on its first segment). Consecutive exact repeats of a point (the same place,
//! elevation and time, or both untimed: a device that logs while paused) are dropped and
//! counted in the warning: they carry no geometry and a zero-length chord gives no knot
//! spacing to a centripetal curve. Times are seconds since the earliest time in the file: a
//! run with no times has none (and no mover); a run with some gets the missing ones
//! interpolated by distance between the timed points around them, and one that starts or ends
//! untimed is refused, as are times that go back along a run (named by the file's own points
//! and times). Repeated times (a coarse clock, a planner's stamps) are spread the same way: of
//! each group of consecutive points with one time the last keeps it (the first, in the group
//! that opens the run), the others are interpolated; a run whose points all have one time has
//! none. (`--no-times` imports such files' geometry). Runs of one point are left out. Each
//! waypoint is a two-point `linear` curve at its place with `markers: points` (a ring, no
//! line).
//!
//! What is not imported (extensions such as heart rate and cadence, waypoint names, fix
//! accuracy, descriptions; runs of one point; repeated points; names the legend cannot draw)
//! is named in one warning line.

use super::geo::{check_degrees, Frame};
use super::{at, fill_times, Labels, Options};
use crate::error::{Error, ImportError};
use crate::kind::KindName;
use crate::scene::{ColorSpec, Coords, CurveSpec, Scene, PALETTE};
use crate::style::Markers;
use std::collections::BTreeMap;
use time::format_description::well_known::Iso8601;
use usvg::roxmltree::{self, Node};

/// One point as read: its index in its run and byte offset in the file, latitude, longitude,
/// elevation, time (ns since the Unix epoch) and the time as the file writes it.
struct Fix<'a> {
    index: usize,
    offset: usize,
    lat: f64,
    lon: f64,
    ele: Option<f64>,
    time: Option<i128>,
    time_text: Option<&'a str>,
}

impl Fix<'_> {
    /// The same place, elevation and time as `other` (both untimed counts as the same time).
    fn repeats(&self, other: &Fix) -> bool {
        self.lat == other.lat
            && self.lon == other.lon
            && self.ele == other.ele
            && self.time == other.time
    }
}

/// One track segment or route: its place (`track 2 segment 1`), the logical track it belongs
/// to (its number among the file's tracks and routes that have a curve), its name, its points.
struct Run<'a> {
    text: &'a str,
    place: String,
    logical: (bool, usize),
    label: Option<String>,
    fixes: Vec<Fix<'a>>,
}

/// What the file holds that the scene does not, for the warning line.
#[derive(Default)]
struct Notes {
    /// Elements not imported, by (local name, whose: `track point`, `waypoint`, …).
    elements: BTreeMap<(String, &'static str), usize>,
    repeats: usize,
    short_runs: usize,
    labels: Labels,
}

impl Notes {
    /// Counts the element children of `node` other than `used`; an `extensions` child by the
    /// leaf elements inside it (`hr`, `cad`, `atemp`: what devices put there).
    fn children(&mut self, node: Node, whose: &'static str, used: &[&str]) {
        for c in node.children().filter(Node::is_element) {
            let name = c.tag_name().name();
            if used.contains(&name) {
                continue;
            }
            if name == "extensions" {
                for leaf in c
                    .descendants()
                    .filter(|d| d.is_element() && !d.children().any(|e| e.is_element()))
                    .filter(|d| d != &c)
                {
                    self.add(leaf.tag_name().name(), whose);
                }
            } else {
                self.add(name, whose);
            }
        }
    }

    fn add(&mut self, name: &str, whose: &'static str) {
        match self.elements.get_mut(&(name.to_string(), whose)) {
            Some(n) => *n += 1,
            None => {
                self.elements.insert((name.to_string(), whose), 1);
            }
        }
    }

    /// `PATH: not imported: cad (120 track points), hr (120 track points), name (1 waypoint);
    /// 2 repeated points … left out`.
    fn line(&self, path: &str) -> Option<String> {
        /// Kinds of element named; the rest counted.
        const SHOWN: usize = 8;
        let mut parts = Vec::new();
        if !self.elements.is_empty() {
            let mut items: Vec<String> = self
                .elements
                .iter()
                .take(SHOWN)
                .map(|((name, whose), n)| match n {
                    1 => format!("{name} (1 {whose})"),
                    _ => format!("{name} ({n} {whose}s)"),
                })
                .collect();
            if self.elements.len() > SHOWN {
                items.push(format!("{} more kinds", self.elements.len() - SHOWN));
            }
            parts.push(format!("not imported: {}", items.join(", ")));
        }
        let plural = |n: usize, one: &str, many: &str| match n {
            1 => format!("1 {one}"),
            _ => format!("{n} {many}"),
        };
        if self.repeats > 0 {
            parts.push(format!(
                "{} (the place, elevation and time of the point before) left out",
                plural(self.repeats, "repeated point", "repeated points")
            ));
        }
        if self.short_runs > 0 {
            parts.push(format!(
                "{} left out",
                plural(
                    self.short_runs,
                    "track segment or route of one point",
                    "track segments or routes of one point"
                )
            ));
        }
        parts.extend(self.labels.note());
        (!parts.is_empty()).then(|| format!("{path}: {}", parts.join("; ")))
    }
}

/// A GPX document's `text` (`path` names it in errors and the warning) as a scene, and its
/// warning line: what the file holds that the scene does not.
pub fn read(text: &str, path: &str, options: &Options) -> Result<(Scene, Option<String>), Error> {
    let syntax = |why: String| {
        Error::from(ImportError::Syntax {
            path: path.to_string(),
            format: "GPX",
            why,
        })
    };
    let xml_options = roxmltree::ParsingOptions {
        allow_dtd: true,
        ..Default::default()
    };
    let doc = roxmltree::Document::parse_with_options(text, xml_options).map_err(|e| {
        syntax(match e {
            // The errors without a place of their own: the file ends too early.
            roxmltree::Error::UnclosedRootNode | roxmltree::Error::UnexpectedEndOfStream => {
                format!(
                    "{e} (the file ends at line {})",
                    text.lines().count().max(1)
                )
            }
            _ => format!("XML: {e}"),
        })
    })?;
    let root = doc.root_element();
    if root.tag_name().name() != "gpx" {
        return Err(syntax(format!(
            "the root element is <{}> (line {}), not <gpx>",
            root.tag_name().name(),
            line_of(text, root.range().start)
        )));
    }
    let mut notes = Notes::default();
    let mut runs: Vec<Run> = Vec::new();
    let mut waypoints = Vec::new();
    let (mut tracks, mut routes) = (0, 0);
    for node in root.children().filter(Node::is_element) {
        match node.tag_name().name() {
            "trk" => {
                let ti = tracks;
                tracks += 1;
                notes.children(node, "track", &["name", "trkseg"]);
                let name = children(node, "name").next().and_then(|n| n.text());
                for (si, seg) in children(node, "trkseg").enumerate() {
                    notes.children(seg, "track segment", &["trkpt"]);
                    let place = format!("track {ti} segment {si}");
                    let mut fixes = Vec::new();
                    for (i, p) in children(seg, "trkpt").enumerate() {
                        notes.children(p, "track point", &["ele", "time"]);
                        fixes.push(fix(text, p, i, path, &|| format!("{place} point {i}"))?);
                    }
                    runs.push(Run {
                        text,
                        place,
                        logical: (true, ti),
                        label: name.map(str::to_string),
                        fixes,
                    });
                }
            }
            "rte" => {
                let ri = routes;
                routes += 1;
                notes.children(node, "route", &["name", "rtept"]);
                let place = format!("route {ri}");
                let mut fixes = Vec::new();
                for (i, p) in children(node, "rtept").enumerate() {
                    notes.children(p, "route point", &["ele", "time"]);
                    fixes.push(fix(text, p, i, path, &|| format!("{place} point {i}"))?);
                }
                let name = children(node, "name").next().and_then(|n| n.text());
                runs.push(Run {
                    text,
                    place,
                    logical: (false, ri),
                    label: name.map(str::to_string),
                    fixes,
                });
            }
            "wpt" if !options.no_waypoints => {
                let i = waypoints.len();
                notes.children(node, "waypoint", &["ele", "time"]);
                waypoints.push(fix(text, node, i, path, &|| format!("waypoint {i}"))?);
            }
            // The file's own description (name, author, bounds) is not data of the scene.
            "metadata" | "wpt" => {}
            other => notes.add(other, "file-level element"),
        }
    }
    for run in &mut runs {
        let n = run.fixes.len();
        run.fixes.dedup_by(|b, a| b.repeats(a));
        notes.repeats += n - run.fixes.len();
    }
    let before = runs.len();
    runs.retain(|r| r.fixes.len() >= 2);
    notes.short_runs = before - runs.len();
    if runs.is_empty() {
        return Err(ImportError::Empty {
            path: path.to_string(),
            what: "no track or route with two or more points (a GPX of waypoints alone has \
                   no curve)"
                .into(),
        }
        .into());
    }
    let frame = match options.origin {
        Some([lat, lon]) => Frame::at(lat, lon, 0.0),
        None => {
            let p = &runs[0].fixes[0];
            Frame::at(p.lat, p.lon, p.ele.unwrap_or(0.0))
        }
    };
    let t0 = runs
        .iter()
        .flat_map(|r| r.fixes.iter().filter_map(|p| p.time))
        .min();
    let mut curves = Vec::with_capacity(runs.len() + waypoints.len());
    // The logical tracks in file order, numbered as the palette colours them.
    let mut logical: Vec<(bool, usize)> = Vec::new();
    for run in runs {
        let three_d = !options.flat && run.fixes.iter().all(|p| p.ele.is_some());
        let mut points = Vec::with_capacity(run.fixes.len());
        for p in &run.fixes {
            points.push(local(&frame, p, three_d, path, || point(&run, p))?);
        }
        let times = match t0 {
            Some(t0) if !options.no_times => times(&run, &points, t0, path)?,
            _ => None,
        };
        let first = !logical.contains(&run.logical);
        if first {
            logical.push(run.logical);
        }
        let label = match (first, &run.label) {
            (true, Some(name)) => {
                let (is_track, i) = run.logical;
                let record = || match is_track {
                    true => format!("track {i}"),
                    false => format!("route {i}"),
                };
                notes.labels.label(record, name)
            }
            _ => None,
        };
        let mut c = options.curve(points, times, label);
        // One colour per logical track: the palette's by its number, written where the
        // scene's default (by curve index) would give another.
        let number = logical.len() - 1;
        if number != curves.len() {
            let rgba = PALETTE[number % PALETTE.len()];
            c.color = Some(ColorSpec::Floats(
                rgba.iter().map(|&v| f64::from(v)).collect(),
            ));
        }
        curves.push(c);
    }
    for (i, w) in waypoints.iter().enumerate() {
        let p = local(&frame, w, !options.flat && w.ele.is_some(), path, || {
            format!("waypoint {i} (line {})", line_of(text, w.offset))
        })?;
        let mut c = CurveSpec::new(KindName::Linear, [p.clone(), p]);
        c.markers = Some(Markers::Points);
        options.finish(&mut c);
        curves.push(c);
    }
    let scene = Scene {
        curves,
        ..Scene::default()
    };
    Ok((scene, notes.line(path)))
}

/// The element children of `n` named `name` (any namespace).
fn children<'a, 'i>(n: Node<'a, 'i>, name: &'static str) -> impl Iterator<Item = Node<'a, 'i>> {
    n.children()
        .filter(move |c| c.is_element() && c.tag_name().name() == name)
}

/// `track 0 segment 1 point 7 (line 52)`: a point of a run by the file's own numbering.
fn point(run: &Run, p: &Fix) -> String {
    format!(
        "{} point {} (line {})",
        run.place,
        p.index,
        line_of(run.text, p.offset)
    )
}

/// The line (from 1) of byte `offset` of `text`; counted only for a message.
fn line_of(text: &str, offset: usize) -> usize {
    1 + text.as_bytes()[..offset.min(text.len())]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
}

/// A point element (`trkpt`, `rtept`, `wpt`): its `lat` and `lon` attributes, `ele` and
/// `time` children; `place` names it in errors (`track 0 segment 1 point 7`).
fn fix<'a>(
    text: &str,
    node: Node<'a, '_>,
    index: usize,
    path: &str,
    place: &dyn Fn() -> String,
) -> Result<Fix<'a>, Error> {
    let offset = node.range().start;
    let err = |why: String| {
        at(
            path,
            format!("{} (line {})", place(), line_of(text, offset)),
            why,
        )
    };
    let degrees = |name: &str| -> Result<f64, Error> {
        let v = node
            .attribute(name)
            .ok_or_else(|| err(format!("has no `{name}` attribute")))?;
        v.trim()
            .parse()
            .map_err(|_| err(format!("its {name} `{v}` is not a number")))
    };
    let (lat, lon) = (degrees("lat")?, degrees("lon")?);
    // An empty element (`<ele></ele>`, as some devices write) is no value.
    let child = |name: &str| {
        node.children()
            .find(|c| c.is_element() && c.tag_name().name() == name)
            .map(|c| c.text().unwrap_or("").trim())
            .filter(|t| !t.is_empty())
    };
    let ele = match child("ele") {
        Some(e) => Some(
            e.parse::<f64>()
                .map_err(|_| err(format!("its ele `{e}` is not a number")))?,
        ),
        None => None,
    };
    let time_text = child("time");
    let time = match time_text {
        Some(t) => Some(
            time::OffsetDateTime::parse(t, &Iso8601::PARSING)
                .or_else(|_| {
                    time::PrimitiveDateTime::parse(t, &Iso8601::PARSING).map(|d| d.assume_utc())
                })
                .map_err(|_| err(format!("its time `{t}` is not an ISO 8601 date-time")))?
                .unix_timestamp_nanos(),
        ),
        None => None,
    };
    Ok(Fix {
        index,
        offset,
        lat,
        lon,
        ele: ele.filter(|e| e.is_finite()),
        time,
        time_text,
    })
}

/// The times of a run in seconds since `t0` (see the module documentation), `None` where it
/// has none; errors name the file's own points and times.
fn times(run: &Run, points: &[Coords], t0: i128, path: &str) -> Result<Option<Vec<f64>>, Error> {
    let fixes = &run.fixes;
    if !fixes.iter().any(|p| p.time.is_some()) {
        return Ok(None);
    }
    // Times that go back, as the file writes them.
    let mut prev: Option<&Fix> = None;
    for p in fixes.iter().filter(|p| p.time.is_some()) {
        if let Some(q) = prev.filter(|q| p.time < q.time) {
            return Err(at(
                path,
                point(run, p),
                format!(
                    "its time {} is before point {}'s {} (times must not go back along a run; \
                     --no-times imports the geometry alone)",
                    p.time_text.unwrap_or(""),
                    q.index,
                    q.time_text.unwrap_or("")
                ),
            ));
        }
        prev = Some(p);
    }
    let mut secs: Vec<Option<f64>> = fixes
        .iter()
        .map(|p| p.time.map(|t| (t - t0) as f64 * 1e-9))
        .collect();
    let stamp = secs.iter().flatten().all(|t| Some(*t) == secs[0]);
    if stamp {
        // One stamp for the whole run (a planner's): no times, unless some are missing.
        return match fill_times(points, &secs) {
            Ok(_) => Ok(None),
            Err(i) => Err(untimed(run, i, path)),
        };
    }
    spread_repeats(&mut secs);
    let times = fill_times(points, &secs).map_err(|i| untimed(run, i, path))?;
    if let Some(i) = (1..times.len()).find(|&i| times[i] <= times[i - 1]) {
        let (p, q) = (&fixes[i], &fixes[i - 1]);
        return Err(at(
            path,
            point(run, p),
            format!(
                "it is where point {} is ({}), so no time can be spread between them by \
                 distance (its own: {}); --no-times imports the geometry alone",
                q.index,
                q.time_text.unwrap_or("untimed"),
                p.time_text.unwrap_or("none"),
            ),
        ));
    }
    Ok(Some(times))
}

fn untimed(run: &Run, i: usize, path: &str) -> Error {
    at(
        path,
        point(run, &run.fixes[i]),
        "has no time and no timed points on both sides to interpolate between (--no-times \
         imports the geometry alone)",
    )
}

/// Repeated times (a coarse clock, a planner's stamps) as missing, for [`fill_times`] to spread
/// by distance: of each group of consecutive timed points with one time, the last keeps it
/// (the first, for the group that opens the run).
fn spread_repeats(times: &mut [Option<f64>]) {
    let timed: Vec<usize> = (0..times.len()).filter(|&i| times[i].is_some()).collect();
    let mut g = 0;
    while g < timed.len() {
        let mut end = g + 1;
        while end < timed.len() && times[timed[end]] == times[timed[g]] {
            end += 1;
        }
        let keep = if g == 0 { timed[g] } else { timed[end - 1] };
        for &i in &timed[g..end] {
            if i != keep {
                times[i] = None;
            }
        }
        g = end;
    }
}

/// A fix in the frame: `[east, north, up]`, or `[east, north]` unless `three_d`.
fn local(
    frame: &Frame,
    p: &Fix,
    three_d: bool,
    path: &str,
    place: impl FnOnce() -> String,
) -> Result<Coords, Error> {
    check_degrees(p.lat, p.lon).map_err(|(what, value, max)| ImportError::Degrees {
        path: path.to_string(),
        place: place(),
        what,
        value,
        min: -max,
        max,
    })?;
    let [e, n, u] = frame.enu(p.lat, p.lon, p.ele.unwrap_or(0.0));
    Ok(super::geo::metres(e, n, u, three_d))
}
