//! GPX (the `gpx` crate): every track segment and every route becomes a curve through its
//! points in the local east-north-up frame ([`super::geo`]), waypoints become markers.
//!
//! Rules: the frame is tangent at the file's first point (tracks, then routes, then
//! waypoints; at its elevation, else 0), or at `--origin lat,lon` (height 0). A point's height
//! is its elevation, else 0; a run whose every point has an elevation is 3D (`[east, north,
//! up]`), any other (and every run with `--2d`) is `[east, north]`. Times are seconds since the
//! earliest time in the file: a run with no times has none (and no mover); a run with some
//! gets the missing ones interpolated by distance between the timed points around them, and
//! one that starts or ends untimed is refused, as are times that go back along a run. Repeated
//! times (a coarse clock, a planner's stamps) are spread the same way: of each group of
//! consecutive points with one time the last keeps it (the first, in the group that opens
//! the run), the others are interpolated; a run whose points all have one time has none.
//! (`--no-times` imports such files' geometry). Runs of one point are left out. Each waypoint
//! is a two-point `linear` curve at its place with `markers: points` (a ring, no line).

use super::geo::{check_degrees, Frame};
use super::{at, fill_times, not_increasing, Options};
use crate::error::{Error, ImportError};
use crate::kind::KindName;
use crate::scene::{Coords, CurveSpec, Scene};
use crate::style::Markers;
use std::io::Read;

/// One point as read: latitude, longitude, elevation, time (ns since the Unix epoch).
struct Fix {
    lat: f64,
    lon: f64,
    ele: Option<f64>,
    time: Option<i128>,
}

fn fix(w: &::gpx::Waypoint) -> Fix {
    let p = w.point();
    Fix {
        lat: p.y(),
        lon: p.x(),
        ele: w.elevation.filter(|e| e.is_finite()),
        time: w
            .time
            .map(|t| time::OffsetDateTime::from(t).unix_timestamp_nanos()),
    }
}

/// Reads a GPX document from `reader` (`path` names it in errors).
pub fn read(reader: impl Read, path: &str, options: &Options) -> Result<Scene, Error> {
    let doc = ::gpx::read(reader).map_err(|e| ImportError::Syntax {
        path: path.to_string(),
        format: "GPX",
        why: e.to_string(),
    })?;
    // The runs in file order: (place, label, points).
    let mut runs: Vec<(String, Option<String>, Vec<Fix>)> = Vec::new();
    for (ti, track) in doc.tracks.iter().enumerate() {
        let several = track.segments.len() > 1;
        for (si, seg) in track.segments.iter().enumerate() {
            let label = track.name.clone().map(|n| match several {
                true => format!("{n} ({})", si + 1),
                false => n,
            });
            let place = format!("track {ti} segment {si}");
            runs.push((place, label, seg.points.iter().map(fix).collect()));
        }
    }
    for (ri, route) in doc.routes.iter().enumerate() {
        let points = route.points.iter().map(fix).collect();
        runs.push((format!("route {ri}"), route.name.clone(), points));
    }
    runs.retain(|r| r.2.len() >= 2);
    if runs.is_empty() {
        return Err(ImportError::Empty {
            path: path.to_string(),
            what: "no track or route with two or more points (a GPX of waypoints alone has \
                   no curve)"
                .into(),
        }
        .into());
    }
    let waypoints: Vec<Fix> = match options.no_waypoints {
        true => vec![],
        false => doc.waypoints.iter().map(fix).collect(),
    };
    let frame = match options.origin {
        Some([lat, lon]) => Frame::at(lat, lon, 0.0),
        None => {
            let p = &runs[0].2[0];
            Frame::at(p.lat, p.lon, p.ele.unwrap_or(0.0))
        }
    };
    let t0 = runs
        .iter()
        .flat_map(|r| r.2.iter().filter_map(|p| p.time))
        .min();
    let mut curves = Vec::with_capacity(runs.len() + waypoints.len());
    for (place, label, fixes) in runs {
        let three_d = !options.flat && fixes.iter().all(|p| p.ele.is_some());
        let mut points = Vec::with_capacity(fixes.len());
        for (i, p) in fixes.iter().enumerate() {
            points.push(local(
                &frame,
                p,
                three_d,
                path,
                &format!("{place} point {i}"),
            )?);
        }
        let times = match t0 {
            Some(t0) if !options.no_times && fixes.iter().any(|p| p.time.is_some()) => {
                let mut secs: Vec<Option<f64>> = fixes
                    .iter()
                    .map(|p| p.time.map(|t| (t - t0) as f64 * 1e-9))
                    .collect();
                let stamp = secs.iter().flatten().all(|t| Some(*t) == secs[0]);
                if !stamp {
                    spread_repeats(&mut secs);
                }
                let times = fill_times(&points, &secs).map_err(|i| {
                    at(
                        path,
                        format!("{place} point {i}"),
                        "has no time and no timed points on both sides to interpolate between \
                         (--no-times imports the geometry alone)",
                    )
                })?;
                if let Some((i, why)) = not_increasing(&times).filter(|_| !stamp) {
                    return Err(at(path, format!("{place} point {i}"), why));
                }
                Some(times).filter(|_| !stamp)
            }
            _ => None,
        };
        curves.push(options.curve(points, times, label));
    }
    for (i, w) in waypoints.iter().enumerate() {
        let p = local(
            &frame,
            w,
            !options.flat && w.ele.is_some(),
            path,
            &format!("waypoint {i}"),
        )?;
        let mut c = CurveSpec::new(KindName::Linear, [p.clone(), p]);
        c.markers = Some(Markers::Points);
        options.finish(&mut c);
        curves.push(c);
    }
    Ok(Scene {
        curves,
        ..Scene::default()
    })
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
fn local(frame: &Frame, p: &Fix, three_d: bool, path: &str, place: &str) -> Result<Coords, Error> {
    check_degrees(p.lat, p.lon).map_err(|(what, value, max)| ImportError::Degrees {
        path: path.to_string(),
        place: place.to_string(),
        what,
        value,
        min: -max,
        max,
    })?;
    let [e, n, u] = frame.enu(p.lat, p.lon, p.ele.unwrap_or(0.0));
    Ok(super::geo::metres(e, n, u, three_d))
}
