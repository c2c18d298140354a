//! `splinetess import` and the commands that read GPX, glTF, CSV and GeoJSON directly (issue 26):
//! GPX vertices at their points against an independent WGS84 → ENU implementation, times,
//! glTF LINEAR/STEP/CUBICSPLINE against the glTF rule in f64, CSV and GeoJSON round trips, and
//! every bad file as one line, exit 2.
//!
//! GPX points (the scene's, and the tessellated vertices of a 500 m walk) within 1 mm at 100 km of
//! the independent WGS84 → ENU (reduced latitude, two rotations), their `t` seconds since the first
//! point, missing and repeated times, the `gpx` crate's files of `tests/data/gpx/` (MIT; see its
//! README); glTF channels under a transformed parent, as `.gltf` with a buffer file, with a `data:`
//! URI and as `.glb`, at the keys and between them (1e-6 of the path's size); `animate` of such a
//! file, each mover's centroid against the rule at each frame's time (within 0.5 px; measured
//! 0.021); rotation channels (LINEAR with a far-sign key, STEP, CUBICSPLINE) turning the arrow as
//! an independent f64 slerp/Hermite says (measured 9e-8 rad), the eye-facing fallback and every bad
//! `facing`; `examples/drone.gltf` with both its cameras; the same points through CSV, GeoJSON and
//! GPX; a day of 1 Hz GPX points (86 400) imported, rendered and animated; bad files for
//! `tessellate`, `import` and `check`; glTF buffer URIs outside the file's folder (`../`, absolute,
//! links out, `/dev/zero`, a FIFO, `file:`) refused unread, channel targets the gltf crate would
//! unwrap, a 100 000-node chain and 40 000 channels in linear time, a byte-order mark.

use crate::common;

use common::*;
use glam::{DMat3, DMat4, DQuat, DVec3};
use splinetess::scene::ColorSpec;
use splinetess::Scene;
use std::path::{Path, PathBuf};

// ---- An independent WGS84 → ENU: reduced latitude and the frame as two rotations ----

/// ECEF by the reduced (parametric) latitude β, `tan β = (1 − f) tan φ`: the ellipse point is
/// `(a cos β, b sin β)` in the meridian plane, the height added along the normal (cos φ, sin φ).
fn ecef_reduced(lat: f64, lon: f64, h: f64) -> DVec3 {
    let a = 6_378_137.0;
    let f = 1.0 / 298.257_223_563;
    let b = a * (1.0 - f);
    let phi = lat.to_radians();
    let beta = ((1.0 - f) * phi.tan()).atan();
    let r = a * beta.cos() + h * phi.cos(); // distance from the axis
    let z = b * beta.sin() + h * phi.sin();
    let lam = lon.to_radians();
    DVec3::new(r * lam.cos(), r * lam.sin(), z)
}

/// ENU as `R₁(π/2 − φ₀)·R₃(π/2 + λ₀)·(P − P₀)` (the textbook passive rotations).
fn enu_rotations(origin: [f64; 3], p: [f64; 3]) -> DVec3 {
    let r3 = |t: f64| {
        DMat3::from_cols_array(&[t.cos(), -t.sin(), 0.0, t.sin(), t.cos(), 0.0, 0.0, 0.0, 1.0])
    };
    let r1 = |t: f64| {
        DMat3::from_cols_array(&[1.0, 0.0, 0.0, 0.0, t.cos(), -t.sin(), 0.0, t.sin(), t.cos()])
    };
    let (phi0, lam0) = (origin[0].to_radians(), origin[1].to_radians());
    let rot = r1(std::f64::consts::FRAC_PI_2 - phi0) * r3(std::f64::consts::FRAC_PI_2 + lam0);
    rot * (ecef_reduced(p[0], p[1], p[2]) - ecef_reduced(origin[0], origin[1], origin[2]))
}

#[test]
fn independent_enu_agrees_with_textbook_values() {
    // On the equator at the prime meridian the frame's east is +Y, north +Z, up +X of ECEF.
    let p = ecef_reduced(0.0, 0.0, 0.0);
    assert!((p.x - 6_378_137.0).abs() < 1e-6 && p.y.abs() < 1e-6 && p.z.abs() < 1e-6);
    let pole = ecef_reduced(90.0, 0.0, 0.0);
    assert!((pole.z - 6_356_752.314_245).abs() < 1e-3, "{pole}");
    let d = enu_rotations([0.0, 0.0, 0.0], [0.0, 0.0, 10.0]);
    assert!((d - DVec3::new(0.0, 0.0, 10.0)).length() < 1e-6, "{d}");
}

// ---- Files ----

/// A GPX of one track segment: (lat, lon, elevation, seconds after 12:00:00Z) per point.
fn gpx(points: &[(f64, f64, Option<f64>, Option<f64>)]) -> String {
    let mut s = String::from(
        "<?xml version=\"1.0\"?>\n<gpx version=\"1.1\" creator=\"test\" \
         xmlns=\"http://www.topografix.com/GPX/1/1\">\n<trk><name>t</name><trkseg>\n",
    );
    for (lat, lon, ele, t) in points {
        s += &format!("<trkpt lat=\"{lat}\" lon=\"{lon}\">");
        if let Some(e) = ele {
            s += &format!("<ele>{e}</ele>");
        }
        if let Some(t) = t {
            let (h, m, sec) = ((t / 3600.0) as u32, ((t % 3600.0) / 60.0) as u32, t % 60.0);
            s += &format!("<time>2024-05-01T{:02}:{m:02}:{sec:06.3}Z</time>", 12 + h);
        }
        s += "</trkpt>\n";
    }
    s + "</trkseg></trk></gpx>\n"
}

/// `tessellate FILE --backend cpu` to `.npy` with columns `t,x,y,z`: per vertex (curve, t, p).
fn tessellate(file: &Path, flags: &[&str]) -> Vec<(u32, f32, DVec3)> {
    tessellate_on("cpu", file, flags)
}

fn tessellate_on(backend: &str, file: &Path, flags: &[&str]) -> Vec<(u32, f32, DVec3)> {
    let out = tmp(&format!(
        "{}.npy",
        file.file_name().unwrap().to_string_lossy()
    ));
    let mut args = vec![
        "tessellate".to_string(),
        file.display().to_string(),
        "--backend".into(),
        backend.into(),
        "--columns".into(),
        "curve,t,x,y,z".into(),
        "-o".into(),
        out.display().to_string(),
    ];
    args.extend(flags.iter().map(|s| s.to_string()));
    let o = run(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let npy = read_npy(&out);
    assert!(
        npy.dict
            .contains("('curve', '<u4'), ('t', '<f4'), ('x', '<f8'), ('y', '<f8'), ('z', '<f8')"),
        "{}",
        npy.dict
    );
    npy.data
        .chunks_exact(32)
        .map(|r| {
            let f8 = |i: usize| f64::from_le_bytes(r[i..i + 8].try_into().unwrap());
            (
                u32::from_le_bytes(r[0..4].try_into().unwrap()),
                f32::from_le_bytes(r[4..8].try_into().unwrap()),
                DVec3::new(f8(8), f8(16), f8(24)),
            )
        })
        .collect()
}

// ---- GPX ----

/// A walk of about 500 m, 100 km south of the frame's tangent point (or `scale` times longer).
fn track(scale: f64) -> Vec<(f64, f64, Option<f64>, Option<f64>)> {
    (0..12)
        .map(|i| {
            let i = i as f64;
            let lat = 46.1 + scale * (0.0003 * i + 0.0001 * (i * 1.3).sin());
            let lon = 7.4 + scale * (0.0004 * i + 0.0002 * (i * 0.7).cos());
            (
                lat,
                lon,
                Some(500.0 + 4.0 * i + 1.3 * (i * 2.1).sin()),
                Some(i * 7.5 + (i * i) * 0.5),
            )
        })
        .collect()
}

fn far_track() -> Vec<(f64, f64, Option<f64>, Option<f64>)> {
    track(1.0)
}

/// The scene's points of a 5 km track 100 km from the origin are its ENU coordinates within a
/// millimetre (the tessellation's vertices hold that for curves up to about 2 km long: f32
/// relative to the curve's origin, 4e-6 of its size).
#[test]
fn gpx_points_are_enu_within_a_millimetre_at_100_km() {
    let points = track(10.0);
    let s = import(
        &write("far5km.gpx", gpx(&points)),
        &["--origin", "47.0,7.45"],
    );
    for (k, (lat, lon, ele, _)) in points.iter().enumerate() {
        let want = enu_rotations([47.0, 7.45, 0.0], [*lat, *lon, ele.unwrap()]);
        let p = DVec3::from_slice(&s.curves[0].points[k]);
        assert!((p - want).length() < 1e-3, "point {k}: {p} vs {want}");
        assert!(want.truncate().length() > 95_000.0);
    }
}

#[test]
fn gpx_vertices_at_points_are_enu_within_a_millimetre_at_100_km() {
    let points = far_track();
    let file = write("far.gpx", gpx(&points));
    let origin = [47.0, 7.45];
    let rows = tessellate(
        &file,
        &["--origin", "47.0,7.45", "--samples", "4", "--no-waypoints"],
    );
    assert_eq!(rows.len(), (points.len() - 1) * 4 + 1);
    let mut farthest: f64 = 0.0;
    for (k, (lat, lon, ele, t)) in points.iter().enumerate() {
        let (curve, vt, p) = rows[4 * k];
        assert_eq!(curve, 0);
        let want = enu_rotations([origin[0], origin[1], 0.0], [*lat, *lon, ele.unwrap()]);
        farthest = farthest.max(want.truncate().length());
        assert!(
            (p - want).length() < 1e-3,
            "point {k}: {p} vs {want}: {} m",
            (p - want).length()
        );
        // Seconds since the first point.
        assert_eq!(vt, t.unwrap() as f32, "point {k}");
    }
    assert!(
        farthest > 95_000.0,
        "the track lies {farthest} m from the origin"
    );
}

#[test]
fn gpx_frame_at_the_first_point_2d_speedup_and_missing_times() {
    let mut points = far_track();
    points[3].3 = None;
    points[4].3 = None;
    let s = import(
        &write("gaps.gpx", gpx(&points)),
        &["--2d", "--speedup", "2"],
    );
    let c = &s.curves[0];
    assert_eq!(c.points[0].as_slice(), &[0.0, 0.0]);
    assert!(c.points.iter().all(|p| p.len() == 2));
    assert_eq!(c.alpha, Some(0.5));
    assert_eq!(c.kind, splinetess::KindName::CatmullRom);
    let t = c.times.as_ref().unwrap();
    for k in [0, 1, 2, 5, 11] {
        assert_eq!(t[k], points[k].3.unwrap() / 2.0, "key {k}");
    }
    // Interpolated by distance between points 2 and 5.
    let d = |a: usize, b: usize| {
        let (p, q) = (&c.points[a], &c.points[b]);
        ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt()
    };
    let (s3, total) = (d(2, 3), d(2, 3) + d(3, 4) + d(4, 5));
    let want = t[2] + (t[5] - t[2]) * s3 / total;
    assert!((t[3] - want).abs() < 1e-9, "{} vs {want}", t[3]);
    assert!(c.mover.is_some());
    // A track without any time: no times, no mover.
    let bare: Vec<_> = far_track()
        .into_iter()
        .map(|(a, b, c, _)| (a, b, c, None))
        .collect();
    let s = import(&write("bare.gpx", gpx(&bare)), &[]);
    assert!(s.curves[0].times.is_none() && s.curves[0].mover.is_none());
    assert_eq!(s.curves[0].points[0].len(), 3);
}

#[test]
fn gpx_test_files_of_the_gpx_crate_import_and_check() {
    let dir = repo_file("tests/data/gpx");
    let mut n = 0;
    for e in std::fs::read_dir(&dir).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_none_or(|e| e != "gpx") {
            continue;
        }
        let o = run(["check".as_ref(), p.as_os_str()]);
        assert_eq!(
            o.status.code(),
            Some(0),
            "{}: {}{}",
            p.display(),
            stdout(&o),
            stderr(&o)
        );
        n += 1;
    }
    assert!(n >= 5);
    let s = import(&dir.join("wikipedia_example.gpx"), &[]);
    assert_eq!(s.curves[0].times.as_deref(), Some(&[0.0, 5.0, 8.0][..]));
    // A planner's repeated times are spread by distance (caltopo's second track).
    let s = import(&dir.join("caltopo-export.gpx"), &[]);
    assert!(
        s.curves[0].times.is_none(),
        "one stamp on every point: no times"
    );
    let t = s.curves[1].times.as_ref().unwrap();
    assert!(t[0] < t[1] && t[1] < t[2], "{t:?}");
}

/// A day of 1 Hz points imports, renders and animates.
#[test]
fn a_day_at_one_hertz() {
    let mut s = String::from(
        "<?xml version=\"1.0\"?>\n<gpx version=\"1.1\" creator=\"test\" \
         xmlns=\"http://www.topografix.com/GPX/1/1\"><trk><trkseg>\n",
    );
    for i in 0..86_400u32 {
        let a = i as f64 / 86_400.0 * std::f64::consts::TAU;
        let (lat, lon) = (45.0 + 0.05 * a.sin(), 6.0 + 0.07 * (2.0 * a).sin());
        let (h, m, sec) = (i / 3600, (i / 60) % 60, i % 60);
        s += &format!(
            "<trkpt lat=\"{lat:.7}\" lon=\"{lon:.7}\"><ele>{:.1}</ele><time>2024-05-01T{h:02}:{m:02}:{sec:02}Z</time></trkpt>\n",
            300.0 + 50.0 * a.cos()
        );
    }
    s += "</trkseg></trk></gpx>\n";
    let file = write("day.gpx", &s);
    let scene = import(&file, &[]);
    let t = scene.curves[0].times.as_ref().unwrap();
    assert_eq!((t.len(), t[86_399]), (86_400, 86_399.0));
    let Some(_) = gpu() else { return };
    let png = tmp("day.png");
    let o = run([
        "render".as_ref(),
        file.as_os_str(),
        "-o".as_ref(),
        png.as_os_str(),
        // Larger is faster here: at 512² the segments are a tenth of a pixel, and each walks
        // its neighbours within the stroke's reach (see BENCHMARKS).
        "--width".as_ref(),
        "2048".as_ref(),
        "--height".as_ref(),
        "2048".as_ref(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(lit(&read_png(&png), [16, 16, 24, 255]) > 1000);
    let gif = tmp("day.gif");
    let o = run([
        "animate".as_ref(),
        file.as_os_str(),
        "-o".as_ref(),
        gif.as_os_str(),
        "--speedup".as_ref(),
        "21600".as_ref(),
        "--fps".as_ref(),
        "1".as_ref(),
        "--duration".as_ref(),
        "1".as_ref(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(gif_frames(&std::fs::read(&gif).unwrap()).len(), 2);
}

// ---- glTF ----

/// The glTF rule of one channel at time `t` (f64), before the world transform.
fn gltf_rule(mode: &str, keys: &[f64], values: &[[f32; 3]], t: f64) -> DVec3 {
    let v = |i: usize| DVec3::from(values[i].map(f64::from));
    let n = keys.len();
    let k = keys[..n - 1]
        .partition_point(|x| *x <= t)
        .saturating_sub(1)
        .min(n - 2);
    let dt = keys[k + 1] - keys[k];
    let u = ((t - keys[k]) / dt).clamp(0.0, 1.0);
    match mode {
        "LINEAR" => v(k) + (v(k + 1) - v(k)) * u,
        "STEP" if t >= keys[k + 1] => v(k + 1),
        "STEP" => v(k),
        _ => {
            let (u2, u3) = (u * u, u * u * u);
            let (h00, h10, h01, h11) = (
                2.0 * u3 - 3.0 * u2 + 1.0,
                u3 - 2.0 * u2 + u,
                -2.0 * u3 + 3.0 * u2,
                u3 - u2,
            );
            // Per key: in-tangent, value, out-tangent.
            h00 * v(3 * k + 1)
                + h10 * dt * v(3 * k + 2)
                + h01 * v(3 * (k + 1) + 1)
                + h11 * dt * v(3 * (k + 1))
        }
    }
}

struct Channel {
    mode: &'static str,
    keys: Vec<f32>,
    values: Vec<[f32; 3]>,
}

fn channels() -> Vec<Channel> {
    let keys = vec![0.0, 0.5, 1.25, 2.0, 3.5];
    let vals = |n: usize, s: f32| {
        (0..n)
            .map(|i| [s * i as f32, (i as f32 * 1.7).sin() * 2.0, 0.3 * i as f32])
            .collect::<Vec<_>>()
    };
    let mut cubic = Vec::new();
    for (i, v) in vals(5, 1.0).into_iter().enumerate() {
        let tin = [1.0, -0.5 + i as f32, 0.25];
        // Key 2's out-tangent differs from its in-tangent: the curve splits there.
        let tout = if i == 2 { [-2.0, 1.5, 0.0] } else { tin };
        cubic.extend([tin, v, tout]);
    }
    vec![
        Channel {
            mode: "LINEAR",
            keys: keys.clone(),
            values: vals(5, 1.5),
        },
        Channel {
            mode: "STEP",
            keys: keys.clone(),
            values: vals(5, -1.0),
        },
        Channel {
            mode: "CUBICSPLINE",
            keys,
            values: cubic,
        },
    ]
}

/// A rotation channel of node `node`: per key a quaternion `[x, y, z, w]` (CUBICSPLINE: three).
struct Rotation {
    mode: &'static str,
    node: usize,
    keys: Vec<f32>,
    values: Vec<[f32; 4]>,
}

/// A glTF of three child nodes under a translated, rotated, scaled parent, one channel each
/// (LINEAR, STEP, CUBICSPLINE): the JSON (buffer `uri`, or none for a GLB) and the buffer.
fn gltf_json(channels: &[Channel], uri: Option<&str>) -> (String, Vec<u8>) {
    gltf_json_with(channels, &[], uri)
}

/// [`gltf_json`] with rotation channels beside the translations.
fn gltf_json_with(
    channels: &[Channel],
    rotations: &[Rotation],
    uri: Option<&str>,
) -> (String, Vec<u8>) {
    let mut bin = Vec::new();
    let (mut views, mut accessors, mut samplers, mut chans) = (vec![], vec![], vec![], vec![]);
    let all = channels
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let values: Vec<f32> = c.values.iter().flatten().copied().collect();
            (c.mode, i + 1, "translation", &c.keys, values, "VEC3")
        })
        .chain(rotations.iter().map(|r| {
            let values: Vec<f32> = r.values.iter().flatten().copied().collect();
            (r.mode, r.node, "rotation", &r.keys, values, "VEC4")
        }))
        .collect::<Vec<_>>();
    for (i, (mode, node, path, keys, values, vec)) in all.iter().enumerate() {
        let per = if *vec == "VEC4" { 4 } else { 3 };
        for (data, ty, count) in [
            (
                keys.iter()
                    .flat_map(|k| k.to_le_bytes())
                    .collect::<Vec<u8>>(),
                "SCALAR",
                keys.len(),
            ),
            (
                values.iter().flat_map(|k| k.to_le_bytes()).collect(),
                *vec,
                values.len() / per,
            ),
        ] {
            let extra = if ty == "SCALAR" {
                format!(r#","min":[{}],"max":[{}]"#, keys[0], keys[keys.len() - 1])
            } else {
                String::new()
            };
            views.push(format!(
                r#"{{"buffer":0,"byteOffset":{},"byteLength":{}}}"#,
                bin.len(),
                data.len()
            ));
            accessors.push(format!(
                r#"{{"bufferView":{},"componentType":5126,"count":{count},"type":"{ty}"{extra}}}"#,
                views.len() - 1
            ));
            bin.extend(data);
        }
        samplers.push(format!(
            r#"{{"input":{},"output":{},"interpolation":"{mode}"}}"#,
            2 * i,
            2 * i + 1,
        ));
        chans.push(format!(
            r#"{{"sampler":{i},"target":{{"node":{node},"path":"{path}"}}}}"#
        ));
    }
    let buffer = match uri {
        Some(u) => format!(r#"{{"byteLength":{},"uri":"{u}"}}"#, bin.len()),
        None => format!(r#"{{"byteLength":{}}}"#, bin.len()),
    };
    let json = format!(
        r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0]}}],
"nodes":[{{"name":"parent","children":[1,2,3],"translation":[10,-2,1],"rotation":[0,0,0.3826834,0.9238795],"scale":[2,2,2]}},
{{"name":"linear"}},{{"name":"step"}},{{"name":"cubic"}}],
"animations":[{{"channels":[{}],"samplers":[{}]}}],
"buffers":[{buffer}],"bufferViews":[{}],"accessors":[{}]}}"#,
        chans.join(","),
        samplers.join(","),
        views.join(","),
        accessors.join(",")
    );
    (json, bin)
}

/// The parent's rest transform: T·R·S.
fn parent() -> DMat4 {
    DMat4::from_scale_rotation_translation(
        DVec3::splat(2.0),
        DQuat::from_xyzw(0.0, 0.0, 0.382_683_4, 0.923_879_5),
        DVec3::new(10.0, -2.0, 1.0),
    )
}

fn check_gltf_file(file: &Path) {
    let chans = channels();
    let rows = tessellate(file, &["--samples", "4"]);
    let scene = import(file, &[]);
    // LINEAR, STEP, then CUBICSPLINE as one Bézier keyed at its joints (its tangents jump at
    // key 2).
    let kinds: Vec<_> = scene.curves.iter().map(|c| c.kind.to_string()).collect();
    assert_eq!(kinds, ["linear", "linear", "bezier"]);
    assert_eq!(scene.curves[2].label.as_deref(), Some("cubic"));
    let w = parent();
    for (curve, spec) in scene.curves.iter().enumerate() {
        let ch = &chans[curve];
        let keys: Vec<f64> = ch.keys.iter().map(|k| f64::from(*k)).collect();
        let times = spec.times.as_ref().unwrap();
        let verts: Vec<DVec3> = rows
            .iter()
            .filter(|r| r.0 == curve as u32)
            .map(|r| r.2)
            .collect();
        assert_eq!(verts.len(), (times.len() - 1) * 4 + 1);
        let (lo, hi) = verts
            .iter()
            .fold((DVec3::MAX, DVec3::MIN), |(a, b), p| (a.min(*p), b.max(*p)));
        let size = (hi - lo).length();
        let mut checked = 0;
        for (j, p) in verts.iter().enumerate() {
            let (seg, u) = (j / 4, (j % 4) as f64 / 4.0);
            let (seg, u) = if seg == times.len() - 1 {
                (seg - 1, 1.0)
            } else {
                (seg, u)
            };
            // STEP: the odd segments are the jumps, in the last thousandth of an interval.
            if ch.mode == "STEP" && seg % 2 == 1 && u > 0.0 && u < 1.0 {
                continue;
            }
            let t = times[seg] + u * (times[seg + 1] - times[seg]);
            let want = w.transform_point3(gltf_rule(ch.mode, &keys, &ch.values, t));
            assert!(
                (*p - want).length() <= 1e-6 * size,
                "{} vertex {j} at t = {t}: {p} vs {want}",
                ch.mode
            );
            checked += 1;
        }
        assert!(checked >= 9, "{checked}");
    }
    // The GPU evaluates the same curves (linear with times, hermite) in f32, relative to each
    // curve's origin: within 1e-5 of the extent, as every kind.
    if gpu().is_some() {
        let gpu_rows = tessellate_on("gpu", file, &["--samples", "4"]);
        assert_eq!(gpu_rows.len(), rows.len());
        for (g, c) in gpu_rows.iter().zip(&rows) {
            assert_eq!(g.0, c.0);
            assert!((g.2 - c.2).length() < 1e-5 * 30.0, "{:?} vs {:?}", g, c);
        }
    }
}

#[test]
fn gltf_linear_step_cubicspline_follow_the_gltf_rule() {
    use base64::Engine;
    let (json, bin) = gltf_json(&channels(), Some("anim.bin"));
    let dir = fresh_dir("gltf");
    std::fs::write(dir.join("anim.bin"), &bin).unwrap();
    std::fs::write(dir.join("anim.gltf"), &json).unwrap();
    check_gltf_file(&dir.join("anim.gltf"));
    let uri = format!(
        "data:application/octet-stream;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(&bin)
    );
    let (json, _) = gltf_json(&channels(), Some(&uri));
    std::fs::write(dir.join("embedded.gltf"), &json).unwrap();
    check_gltf_file(&dir.join("embedded.gltf"));
    let (json, bin) = gltf_json(&channels(), None);
    std::fs::write(dir.join("anim.glb"), glb(&json, &bin)).unwrap();
    check_gltf_file(&dir.join("anim.glb"));
}

/// `v` turned by the unit quaternion `q = [x, y, z, w]`: `v + 2w(q⃗×v) + 2q⃗×(q⃗×v)`.
fn rotate(q: [f64; 4], v: DVec3) -> DVec3 {
    let r = DVec3::new(q[0], q[1], q[2]);
    v + 2.0 * q[3] * r.cross(v) + 2.0 * r.cross(r.cross(v))
}

fn unit(q: [f64; 4]) -> [f64; 4] {
    let l = q.iter().map(|x| x * x).sum::<f64>().sqrt();
    q.map(|x| x / l)
}

/// The glTF rule of a rotation channel at time `t` in f64: slerp along the shorter arc
/// (`LINEAR`), the key's value (`STEP`), the normalised Hermite of the components
/// (`CUBICSPLINE`); held before the first key and after the last.
fn rotation_rule(mode: &str, keys: &[f64], values: &[[f32; 4]], t: f64) -> [f64; 4] {
    let cubic = mode == "CUBICSPLINE";
    let v = |i: usize| values[if cubic { 3 * i + 1 } else { i }].map(f64::from);
    let n = keys.len();
    if t <= keys[0] {
        return unit(v(0));
    }
    if t >= keys[n - 1] {
        return unit(v(n - 1));
    }
    let k = keys.partition_point(|x| *x <= t) - 1;
    let dt = keys[k + 1] - keys[k];
    let u = (t - keys[k]) / dt;
    let (a, mut b) = (unit(v(k)), unit(v(k + 1)));
    match mode {
        "STEP" => a,
        "LINEAR" => {
            let mut d: f64 = (0..4).map(|i| a[i] * b[i]).sum();
            if d < 0.0 {
                b = b.map(|x| -x);
                d = -d;
            }
            let th = d.min(1.0).acos();
            if th < 1e-9 {
                return a;
            }
            let (wa, wb) = (((1.0 - u) * th).sin() / th.sin(), (u * th).sin() / th.sin());
            unit([0, 1, 2, 3].map(|i| wa * a[i] + wb * b[i]))
        }
        _ => {
            let (u2, u3) = (u * u, u * u * u);
            let out = values[3 * k + 2].map(f64::from);
            let inn = values[3 * (k + 1)].map(f64::from);
            let (va, vb) = (v(k), v(k + 1));
            unit([0, 1, 2, 3].map(|i| {
                (2.0 * u3 - 3.0 * u2 + 1.0) * va[i]
                    + (u3 - 2.0 * u2 + u) * dt * out[i]
                    + (-2.0 * u3 + 3.0 * u2) * vb[i]
                    + (u3 - u2) * dt * inn[i]
            }))
        }
    }
}

/// A quaternion `[x, y, z, w]` turning +Z by `tilt` about x, then by `turn` about z.
fn tilted(tilt: f64, turn: f64) -> [f32; 4] {
    let (qx, qz) = (
        DQuat::from_rotation_x(tilt.to_radians()),
        DQuat::from_rotation_z(turn.to_radians()),
    );
    (qz * qx).to_array().map(|x| x as f32)
}

/// Rotation channels of the three nodes (LINEAR with a key whose quaternion is the far sign of
/// its neighbour's, STEP, CUBICSPLINE) and one of the parent, which has no translation.
fn rotations() -> Vec<Rotation> {
    let keys = vec![0.0, 1.0, 2.5, 3.5];
    let angles = [(80.0, 0.0), (100.0, 70.0), (70.0, 160.0), (95.0, 250.0)];
    let mut values: Vec<[f32; 4]> = angles.iter().map(|(a, b)| tilted(*a, *b)).collect();
    values[2] = values[2].map(|x| -x);
    let mut cubic = Vec::new();
    for (i, (a, b)) in angles.iter().enumerate() {
        let q = tilted(*a, *b);
        let d = [0.05 * i as f32, -0.1, 0.08, 0.02];
        cubic.extend([d, q, d.map(|x| -x)]);
    }
    vec![
        Rotation {
            mode: "LINEAR",
            node: 1,
            keys: keys.clone(),
            values: values.clone(),
        },
        Rotation {
            mode: "STEP",
            node: 2,
            keys: keys.clone(),
            values,
        },
        Rotation {
            mode: "CUBICSPLINE",
            node: 3,
            keys: keys.clone(),
            values: cubic,
        },
        Rotation {
            mode: "LINEAR",
            node: 0,
            keys: vec![0.0, 1.0],
            values: vec![[0.0, 0.0, 0.0, 1.0]; 2],
        },
    ]
}

/// A node's rotation channel turns its mover's arrow: along the node's +Z turned by the glTF
/// rule's rotation and the parents' rest rotation, projected onto the image; `--speedup`
/// scales its times; a rotation without a translation is named in the warning.
#[test]
fn gltf_rotation_channels_turn_the_arrow() {
    let dir = fresh_dir("gltf-rotation");
    let (json, bin) = gltf_json_with(&channels(), &rotations(), Some("anim.bin"));
    std::fs::write(dir.join("anim.bin"), &bin).unwrap();
    let file = dir.join("anim.gltf");
    std::fs::write(&file, &json).unwrap();
    let o = run(["import", file.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        stderr(&o).trim(),
        format!(
            "warning: {}: not drawn: the channels of rotation of parent (no translation)",
            file.display()
        )
    );
    let scene = Scene::from_json(&stdout(&o)).unwrap();
    let rots = rotations();
    for (c, r) in scene.curves.iter().zip(&rots) {
        let m = c.mover.as_ref().unwrap();
        assert_eq!(m.shape, Some(splinetess::scene::MoverShape::Arrow));
        let f = m.facing.as_ref().unwrap();
        assert_eq!(f.axis, Some([0.0, 0.0, 1.0]));
        let keys: Vec<f64> = r.keys.iter().map(|k| f64::from(*k)).collect();
        assert_eq!(f.times, keys);
    }
    let fast = import(&file, &["--speedup", "2"]);
    let f = fast.curves[0]
        .mover
        .as_ref()
        .unwrap()
        .facing
        .as_ref()
        .unwrap();
    assert_eq!(f.times, [0.0, 0.5, 1.25, 1.75]);

    let valid = scene.validate().unwrap();
    let movers = splinetess::anim::Movers::new(&valid);
    let (min, max) = valid.view;
    let (sx, sy) = (
        valid.width as f64 / (max[0] - min[0]),
        valid.height as f64 / (max[1] - min[1]),
    );
    let parent_q = [0.0, 0.0, 0.382_683_4, 0.923_879_5];
    let (mut items, mut checked, mut worst) = (Vec::new(), 0, 0.0f64);
    for step in -2..=40 {
        let t = step as f64 * 0.1;
        movers.items(t, &mut items);
        assert_eq!(items.len(), 3);
        for (i, r) in rots.iter().take(3).enumerate() {
            let keys: Vec<f64> = r.keys.iter().map(|k| f64::from(*k)).collect();
            let q = rotation_rule(r.mode, &keys, &r.values, t);
            let d = rotate(unit(parent_q), rotate(q, DVec3::Z));
            let want = glam::DVec2::new(d.x * sx, -d.y * sy);
            if want.length() < 0.3 * sx.min(sy) {
                continue; // nearly at the eye: the arrow follows the velocity instead
            }
            let want = want.normalize();
            let got = glam::DVec2::new(items[i].ab[2] as f64, items[i].ab[3] as f64);
            let angle = got.angle_to(want).abs();
            worst = worst.max(angle);
            assert!(
                angle < 1e-3,
                "{} at t = {t}: arrow {got}, glTF rule {want}",
                r.mode
            );
            checked += 1;
        }
    }
    assert!(checked > 100, "{checked}");
    eprintln!("worst arrow angle against the glTF rule: {worst:e} rad");
}

/// A facing pointing at the eye leaves the arrow along the velocity; bad facings are one line.
#[test]
fn facing_at_the_eye_follows_the_velocity_and_bad_facings_are_refused() {
    let scene = |facing: &str| {
        format!(
            r#"{{"curves": [{{"kind": "linear", "points": [[0, 0], [10, 5]], "times": [0, 1],
             "mover": {{"shape": "arrow", "facing": {facing}}}}}]}}"#
        )
    };
    let s = Scene::from_json(&scene(
        r#"{"times": [0], "rotations": [[0, 0, 0, 1]], "axis": [0, 0, 1]}"#,
    ))
    .unwrap()
    .validate()
    .unwrap();
    let movers = splinetess::anim::Movers::new(&s);
    let mut items = Vec::new();
    movers.items(0.5, &mut items);
    let (min, max) = s.view;
    let want = glam::DVec2::new(
        10.0 * s.width as f64 / (max[0] - min[0]),
        -5.0 * s.height as f64 / (max[1] - min[1]),
    )
    .normalize();
    let got = glam::DVec2::new(items[0].ab[2] as f64, items[0].ab[3] as f64);
    assert!(got.angle_to(want).abs() < 1e-4, "{got} vs {want}");
    // About z by 90°: the default axis +x turns to +y, up on the screen.
    let q = std::f64::consts::FRAC_1_SQRT_2;
    let s = Scene::from_json(&scene(&format!(
        r#"{{"times": [0], "rotations": [[0, 0, {q}, {q}]]}}"#
    )))
    .unwrap()
    .validate()
    .unwrap();
    splinetess::anim::Movers::new(&s).items(0.5, &mut items);
    assert!(
        (items[0].ab[2].abs() < 1e-4) && (items[0].ab[3] + 1.0).abs() < 1e-4,
        "{:?}",
        items[0]
    );
    for (facing, message) in [
        (
            r#"{"times": [], "rotations": []}"#,
            "needs at least one key",
        ),
        (
            r#"{"times": [0, 0], "rotations": [[0,0,0,1],[0,0,0,1]]}"#,
            "times[1] = 0 is not above times[0] = 0",
        ),
        (
            r#"{"times": [0, 1], "rotations": [[0,0,0,1]]}"#,
            "2 keys need 2 rotations, got 1",
        ),
        (
            r#"{"times": [0], "rotations": [[0,0,0,1]], "interpolation": "cubic"}"#,
            "1 keys need 3 rotations (cubic",
        ),
        (
            r#"{"times": [0], "rotations": [[0,0,0,0]]}"#,
            "rotations[0] is zero",
        ),
        (
            r#"{"times": [0], "rotations": [[0,0,0,1]], "axis": [0,0,0]}"#,
            "axis must be a finite direction",
        ),
    ] {
        let path = write("facing.json", scene(facing));
        let o = run(["check", path.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2), "{facing}");
        let e = stdout(&o);
        assert!(
            e.contains("curves[0].mover.facing: ") && e.contains(message),
            "{facing}: {e}"
        );
        assert_eq!(e.matches("mover.facing").count(), 1, "{e}");
    }
}

/// `animate` of a glTF puts each node's mover where the glTF rule puts the node at the frame's
/// time (LINEAR, STEP, CUBICSPLINE), within half a pixel.
#[test]
fn animate_of_a_gltf_shows_each_node_where_the_gltf_rule_puts_it() {
    if gpu().is_none() {
        return;
    }
    let dir = fresh_dir("gltf-animate");
    let (json, bin) = gltf_json(&channels(), Some("anim.bin"));
    std::fs::write(dir.join("anim.bin"), &bin).unwrap();
    std::fs::write(dir.join("anim.gltf"), &json).unwrap();
    let mut scene = import(&dir.join("anim.gltf"), &[]);
    scene.width = Some(320);
    scene.height = Some(240);
    scene.background = Some(ColorSpec::Hex("#000000".into()));
    for (c, colour) in scene
        .curves
        .iter_mut()
        .zip(["#ff0000", "#00ff00", "#0000ff"])
    {
        c.color = Some(ColorSpec::Hex("#00000000".into()));
        c.label = None; // no legend over the frame
        let m = c.mover.as_mut().unwrap();
        m.color = Some(ColorSpec::Hex(colour.into()));
        m.size = Some(8.0);
    }
    let path = dir.join("scene.json");
    std::fs::write(&path, serde_json::to_string(&scene).unwrap()).unwrap();
    let frames = dir.join("frames");
    let gif = dir.join("anim.gif");
    let o = run([
        "animate",
        path.to_str().unwrap(),
        "-o",
        gif.to_str().unwrap(),
        "--fps",
        "4",
        "--frames-dir",
        frames.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let valid = scene.validate().unwrap();
    let times = splinetess::anim::frame_times(&valid, 4, None).unwrap();
    let (min, max) = valid.view;
    let pixel = |p: DVec3| {
        glam::DVec2::new(
            (p.x - min[0]) / (max[0] - min[0]) * valid.width as f64,
            (max[1] - p.y) / (max[1] - min[1]) * valid.height as f64,
        )
    };
    let chans = channels();
    let w = parent();
    let (mut checked, mut worst) = (0, 0.0f64);
    for (k, t) in times.iter().enumerate() {
        let img = read_png(&frames.join(format!("frame_{k:05}.png")));
        let want: Vec<glam::DVec2> = chans
            .iter()
            .map(|ch| {
                let keys: Vec<f64> = ch.keys.iter().map(|k| f64::from(*k)).collect();
                pixel(w.transform_point3(gltf_rule(ch.mode, &keys, &ch.values, *t)))
            })
            .collect();
        for c in 0..3 {
            // Overlapping dots hide each other: only separate ones are measured.
            if (0..3).any(|d| d != c && (want[d] - want[c]).length() < 12.0) {
                continue;
            }
            let (mut sum, mut weight) = (glam::DVec2::ZERO, 0.0);
            for (x, y, p) in img.enumerate_pixels() {
                let v = p.0[c] as f64;
                sum += v * glam::DVec2::new(x as f64 + 0.5, y as f64 + 0.5);
                weight += v;
            }
            assert!(weight > 0.0, "frame {k}: mover {c} missing");
            let off = (sum / weight - want[c]).length();
            worst = worst.max(off);
            assert!(
                off <= 0.5,
                "frame {k} (t = {t}), {}: {off} px off",
                chans[c].mode
            );
            checked += 1;
        }
    }
    assert!(checked >= 20, "{checked}");
    eprintln!("worst mover offset against the glTF rule: {worst:.3} px over {checked}");
}

// ---- CSV and GeoJSON ----

#[test]
fn csv_round_trip_one_curve_per_id_in_table_order() {
    let file = write(
        "table.csv",
        "id,x,y,z,t\nb,0,0,1,0\na,5,5,0,10\nb,1,2,1,1.5\na,6,4,0,11\nb,3,1,2,4\na,8,8,1,13\n",
    );
    let s = import(&file, &["--kind", "natural"]);
    assert_eq!(s.curves.len(), 2);
    assert_eq!(s.curves[0].label.as_deref(), Some("b"));
    let pts: Vec<Vec<f64>> = s.curves[0].points.iter().map(|p| p.to_vec()).collect();
    assert_eq!(pts, [[0.0, 0.0, 1.0], [1.0, 2.0, 1.0], [3.0, 1.0, 2.0]]);
    assert_eq!(s.curves[1].times.as_deref(), Some(&[10.0, 11.0, 13.0][..]));
    assert_eq!(s.curves[1].kind, splinetess::KindName::Natural);
    // The scene JSON reads back to the same scene, and renders/tessellates from the CSV itself.
    let json = serde_json::to_string(&s).unwrap();
    assert_eq!(Scene::from_json(&json).unwrap(), s);
    let rows = tessellate(&file, &["--samples", "2", "--kind", "natural"]);
    assert_eq!(rows.len(), 2 * (2 * 2 + 1));
    assert!((rows[2].2 - DVec3::new(1.0, 2.0, 1.0)).length() < 1e-12);
    // Named columns, a flat table.
    let file = write("named.csv", "who,east,north\n1,0,0\n1,1,1\n1,2,0\n");
    let s = import(&file, &["--id", "who", "--x", "east", "--y", "north"]);
    assert_eq!(s.curves[0].points[2].as_slice(), &[2.0, 0.0]);
}

#[test]
fn csv_and_geojson_lon_lat_go_through_the_gpx_frame() {
    let pts = far_track();
    let mut csv = String::from("lon,lat,ele,time\n");
    let mut coords = Vec::new();
    for (lat, lon, ele, t) in &pts {
        let secs = 30.0 + t.unwrap();
        csv += &format!(
            "{lon},{lat},{},2024-05-01T12:{:02}:{:06.3}Z\n",
            ele.unwrap(),
            (secs / 60.0) as u32,
            secs % 60.0
        );
        coords.push(format!("[{lon},{lat},{}]", ele.unwrap()));
    }
    let from_gpx = import(&write("same.gpx", gpx(&pts)), &[]);
    let from_csv = import(&write("same.csv", &csv), &[]);
    assert_eq!(from_csv.curves[0].points.len(), pts.len());
    let geo = format!(
        r#"{{"type":"FeatureCollection","features":[
{{"type":"Feature","properties":{{"name":"ridge"}},"geometry":{{"type":"LineString","coordinates":[{}]}}}},
{{"type":"Feature","properties":{{"name":"two"}},"geometry":{{"type":"MultiLineString","coordinates":[[{}],[{}]]}}}},
{{"type":"Feature","properties":{{}},"geometry":{{"type":"Point","coordinates":[7,46]}}}}]}}"#,
        coords.join(","),
        coords[..3].join(","),
        coords[3..].join(",")
    );
    let from_geojson = import(&write("same.geojson", &geo), &[]);
    for (k, p) in from_gpx.curves[0].points.iter().enumerate() {
        assert_eq!(
            from_csv.curves[0].points[k].as_slice(),
            p.as_slice(),
            "csv point {k}"
        );
        assert_eq!(
            from_geojson.curves[0].points[k].as_slice(),
            p.as_slice(),
            "geojson point {k}"
        );
        let want = enu_rotations(
            [pts[0].0, pts[0].1, pts[0].2.unwrap()],
            [pts[k].0, pts[k].1, pts[k].2.unwrap()],
        );
        assert!((DVec3::from_slice(p) - want).length() < 1e-3);
    }
    assert_eq!(
        from_csv.curves[0].times, from_gpx.curves[0].times,
        "date-times: seconds since the earliest"
    );
    // A MultiLineString is one track: its label on its first line alone (one legend entry).
    let labels: Vec<_> = from_geojson
        .curves
        .iter()
        .map(|c| c.label.as_deref())
        .collect();
    assert_eq!(labels, [Some("ridge"), Some("two"), None]);
    // `.json` is a scene's extension: a GeoJSON named so needs --from.
    let as_json = write("same_geo.json", &geo);
    assert_eq!(import(&as_json, &["--from", "geojson"]).curves.len(), 3);
}

// ---- Bad files ----

#[test]
fn bad_files_exit_2_with_one_line() {
    let waypoints_only = "<?xml version=\"1.0\"?><gpx version=\"1.1\" creator=\"t\" xmlns=\"http://www.topografix.com/GPX/1/1\"><wpt lat=\"1\" lon=\"2\"/></gpx>";
    let mut lat95 = far_track();
    lat95[2].0 = 95.0;
    let mut back = far_track();
    back[4].3 = Some(1.0);
    let mut untimed_start = far_track();
    untimed_start[0].3 = None;
    let mut ch = channels();
    ch[0].values.pop();
    let (mismatch, bin) = gltf_json(&ch, Some("mismatch.bin"));
    std::fs::write(tmp("mismatch.bin"), bin).unwrap();
    let cases: Vec<(PathBuf, &[&str], &str)> = vec![
        (
            write("no_tracks.gpx", waypoints_only),
            &[],
            "no track or route",
        ),
        (write("lat95.gpx", gpx(&lat95)), &[], "latitude"),
        (write("back.gpx", gpx(&back)), &[], "is before point 3's"),
        (
            write("untimed.gpx", gpx(&untimed_start)),
            &[],
            "point 0 (line 4): has no time",
        ),
        (
            write("broken.gpx", "<gpx><trk>"),
            &[],
            "not a valid GPX file",
        ),
        (
            write("mismatch.gltf", &mismatch),
            &[],
            "5 keys but 4 output values (LINEAR needs 1 per key)",
        ),
        (
            write("notgltf.glb", "glTF\u{2}\0\0\0"),
            &[],
            "not a valid glTF file",
        ),
        (
            write("nocol.csv", "a,b\n1,2\n"),
            &[],
            "no column `x`/`lon`/`longitude`/`lng` for x",
        ),
        (
            write("named_t.csv", "x,y\n1,2\n"),
            &["--t", "when"],
            "no column `when` for t",
        ),
        (
            write("lat95.csv", "lon,lat\n7,46\n7,95\n"),
            &[],
            "line 3: latitude 95° is outside [-90, 90]",
        ),
        (
            write("nan.csv", "x,y\n1,2\n1,abc\n"),
            &[],
            "line 3, column `y`: `abc` is not a finite number",
        ),
        (
            write("ragged.csv", "x,y\n1,2\n1\n"),
            &[],
            "not a valid CSV file",
        ),
        (write("empty.csv", "x,y\n"), &[], "no rows"),
        (
            write(
                "lat95.geojson",
                r#"{"type":"LineString","coordinates":[[7,46],[7,95]]}"#,
            ),
            &[],
            "coordinates[1]: latitude 95°",
        ),
        (
            write("points.geojson", r#"{"type":"Point","coordinates":[7,46]}"#),
            &[],
            "no LineString",
        ),
        (
            write("scene.json", r#"{"curves":[]}"#),
            &["--kind", "linear"],
            "apply to the files import reads",
        ),
        (write("notes.txt", "x"), &[], "name the format with --from"),
        (
            write(
                "drawing.svg",
                r#"<svg xmlns="http://www.w3.org/2000/svg" width="10" height="10"><path d="M0 0L5 5" stroke="black"/></svg>"#,
            ),
            &["--kind", "bspline"],
            "an SVG path keeps its own segments",
        ),
        (
            write("short.csv", "x,y\n1,2\n"),
            &[],
            "needs at least 2 points",
        ),
    ];
    for (file, flags, needle) in &cases {
        let command = if file.extension().is_some_and(|e| e == "txt") {
            "import"
        } else {
            "tessellate"
        };
        let mut args = vec![command.to_string(), file.display().to_string()];
        if command == "tessellate" {
            args.extend([
                "--backend".into(),
                "cpu".into(),
                "-o".into(),
                tmp("bad.csv").display().to_string(),
            ]);
        }
        args.extend(flags.iter().map(|s| s.to_string()));
        assert_error(&run(&args), 2, needle);
        if file.extension().is_some_and(|e| e == "json") {
            // check refuses import flags with a scene JSON too.
            let o = run(["check".as_ref(), file.as_os_str()]
                .into_iter()
                .chain(flags.iter().map(std::ffi::OsStr::new)));
            assert_error(&o, 2, needle);
        }
        if !file.extension().is_some_and(|e| e == "json" || e == "txt") {
            let o = run(["import".as_ref(), file.as_os_str()]
                .into_iter()
                .chain(flags.iter().map(std::ffi::OsStr::new)));
            assert_error(&o, 2, needle);
            // check lists it as FILE: message and exits 2.
            let o = run(["check".as_ref(), file.as_os_str()]
                .into_iter()
                .chain(flags.iter().map(std::ffi::OsStr::new)));
            assert_eq!(o.status.code(), Some(2), "{}", file.display());
            assert!(
                stdout(&o).contains(needle),
                "{}: {}",
                file.display(),
                stdout(&o)
            );
        }
    }
}

/// The README's glTF example (examples/drone.gltf, written by examples/gltf_drone.py): both
/// nodes' curves with their interpolations, arrows turned by the rotation channels, and its
/// two cameras by name.
#[test]
fn the_drone_example_imports_with_both_cameras() {
    let file = repo_file("examples/drone.gltf");
    let top = import(&file, &["--camera", "top"]);
    let kinds: Vec<_> = top.curves.iter().map(|c| c.kind.to_string()).collect();
    assert_eq!(kinds, ["bezier", "linear"]);
    for (c, mode) in top.curves.iter().zip(["linear", "step"]) {
        let f = c.mover.as_ref().unwrap().facing.as_ref().unwrap();
        assert_eq!(
            serde_json::to_value(f.interpolation).unwrap().as_str(),
            Some(mode)
        );
    }
    let cam = serde_json::to_value(top.camera.unwrap()).unwrap();
    assert_eq!(cam["projection"], "orthographic");
    assert_eq!(cam["height"], 8.0);
    assert_eq!((top.width, top.height), (Some(768), Some(512)));
    let chase = import(&file, &["--camera", "chase"]);
    let cam = serde_json::to_value(chase.camera.unwrap()).unwrap();
    // yfov is an f32 in the file.
    assert!((cam["fov_y"].as_f64().unwrap() - 0.8f64.to_degrees()).abs() < 1e-5);
}

// ---- Files from strangers (issue 33): references, the crate's unwraps, time ----

/// A glTF of [`channels`] whose buffer is `uri`, written as `dir/anim.gltf`; the buffer's bytes.
fn stranger_gltf(dir: &Path, uri: &str) -> (PathBuf, Vec<u8>) {
    let (json, bin) = gltf_json(&channels(), Some(uri));
    let file = dir.join("anim.gltf");
    std::fs::write(&file, json).unwrap();
    (file, bin)
}

/// `import FILE`, bounded by a hang guard.
fn import_bounded(file: &Path) -> std::process::Output {
    bounded(bin().arg("import").arg(file), 20)
}

#[test]
fn gltf_buffers_reach_only_regular_files_inside_its_folder() {
    let root = fresh_dir("strangers");
    let dir = root.join("model");
    std::fs::create_dir_all(dir.join("sub")).unwrap();
    // A buffer of valid floats outside the folder: read, it would import as the curves' points.
    let (_, bin) = gltf_json(&channels(), Some("x"));
    let secret = root.join("secret.bin");
    std::fs::write(&secret, &bin).unwrap();
    std::os::unix::fs::symlink(&secret, dir.join("link.bin")).unwrap();
    std::os::unix::fs::symlink("/dev/zero", dir.join("zero.bin")).unwrap();
    std::os::unix::fs::symlink(&dir, dir.join("sub/up")).unwrap();
    let fifo = dir.join("fifo.bin");
    assert!(std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap()
        .success());
    std::fs::create_dir_all(dir.join("folder.bin")).unwrap();
    let absolute = secret.display().to_string();
    let file_uri = format!("file://{absolute}");
    for (uri, why) in [
        ("../secret.bin", "outside the file's folder"),
        ("sub/../../secret.bin", "outside the file's folder"),
        (absolute.as_str(), "absolute path"),
        ("link.bin", "outside the file's folder"),
        ("/dev/zero", "absolute path"),
        ("zero.bin", "outside the file's folder"),
        ("fifo.bin", "not a regular file"),
        ("folder.bin", "not a regular file"),
        (file_uri.as_str(), "only data: URIs and files beside it"),
        (
            "https://example.com/a.bin",
            "only data: URIs and files beside it",
        ),
        ("missing.bin", "cannot be opened"),
    ] {
        let (file, _) = stranger_gltf(&dir, uri);
        let o = import_bounded(&file);
        assert_error(&o, 2, why);
        let line = stderr(&o);
        assert!(line.contains(&format!("uri {uri:?}")), "{uri}: {line}");
        assert!(stdout(&o).is_empty(), "{uri}: {}", stdout(&o));
        // Nothing of the secret's values reaches the message.
        assert!(!line.contains("key time"), "{uri}: {line}");
    }
    // Inside the folder, through a subfolder and a link that stays inside: read.
    std::fs::write(dir.join("sub/anim.bin"), &bin).unwrap();
    for uri in ["sub/anim.bin", "sub/up/sub/anim.bin"] {
        let (file, _) = stranger_gltf(&dir, uri);
        let o = import_bounded(&file);
        assert_eq!(o.status.code(), Some(0), "{uri}: {}", stderr(&o));
    }
    // A file longer than declared is read up to its byteLength; a shorter one refused unread.
    let mut longer = bin.clone();
    longer.extend([0xff; 64]);
    std::fs::write(dir.join("longer.bin"), &longer).unwrap();
    let (file, _) = stranger_gltf(&dir, "longer.bin");
    assert_eq!(import(&file, &[]).curves.len(), channels().len());
    std::fs::write(dir.join("short.bin"), &bin[..bin.len() - 4]).unwrap();
    let (file, _) = stranger_gltf(&dir, "short.bin");
    assert_error(
        &import_bounded(&file),
        2,
        &format!("holds {} bytes but declares {}", bin.len() - 4, bin.len()),
    );
}

#[test]
fn gltf_channels_the_crate_would_unwrap_are_checked_first() {
    let dir = fresh_dir("unwraps");
    let uri = gltf_data_uri();
    let (json, _) = gltf_json(&channels(), Some(&uri));
    // A target node beyond the nodes: the gltf crate's `Target::node` unwraps it.
    let beyond = dir.join("beyond.gltf");
    std::fs::write(&beyond, json.replacen(r#""node":1"#, r#""node":7"#, 1)).unwrap();
    let o = import_bounded(&beyond);
    assert_error(
        &o,
        2,
        "animations[0].channels[0].target.node: node 7 does not exist (the file has 4)",
    );
    // KHR_animation_pointer's `pointer` path: left out and named; the other channels import.
    let pointer = dir.join("pointer.gltf");
    std::fs::write(
        &pointer,
        json.replacen(r#""path":"translation""#, r#""path":"pointer""#, 1),
    )
    .unwrap();
    let o = import_bounded(&pointer);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let scene = Scene::from_json(&stdout(&o)).unwrap();
    assert_eq!(scene.curves.len(), channels().len() - 1);
    assert!(
        stderr(&o).contains("1 path other than translation"),
        "{}",
        stderr(&o)
    );
    // `check` goes on to the next file and writes its report.
    let gpx_file = write("after-the-gltf.gpx", gpx(&track(1.0)));
    let report = dir.join("check.xml");
    let o = bounded(
        bin()
            .arg("check")
            .arg(&beyond)
            .arg(&gpx_file)
            .arg("--junit")
            .arg(&report),
        20,
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert_eq!(stdout(&o).lines().count(), 1, "{}", stdout(&o));
    let xml = std::fs::read_to_string(&report).unwrap();
    assert!(xml.contains(r#"tests="2" failures="1""#), "{xml}");
}

/// The buffer of [`channels`] as a `data:` URI.
fn gltf_data_uri() -> String {
    let (_, bin) = gltf_json(&channels(), None);
    format!("data:application/octet-stream;base64,{}", base64(&bin))
}

/// RFC 4648 base64 with padding (the tests' own, not the importer's).
fn base64(bytes: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::new();
    for c in bytes.chunks(3) {
        let n = u32::from(c[0]) << 16
            | u32::from(*c.get(1).unwrap_or(&0)) << 8
            | u32::from(*c.get(2).unwrap_or(&0));
        for k in 0..4 {
            if k <= c.len() {
                out.push(A[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

#[test]
fn gltf_deep_chains_and_many_channels_import_in_linear_time() {
    // 100 000 nodes in one chain, the animated node at the bottom: a walk up from every node
    // is quadratic (past 60 s before); one walk down from the root is linear.
    let n = 100_000;
    let mut nodes: Vec<String> = (0..n - 1)
        .map(|i| format!(r#"{{"children":[{}],"translation":[0.001,0,0]}}"#, i + 1))
        .collect();
    nodes.push(r#"{"name":"bottom"}"#.into());
    let anim = |nodes: &[String], channels: &str, samplers: &str| {
        format!(
            r#"{{"asset":{{"version":"2.0"}},"nodes":[{}],
"animations":[{{"channels":[{channels}],"samplers":[{samplers}]}}],
"buffers":[{{"byteLength":32,"uri":"data:application/octet-stream;base64,{}"}}],
"bufferViews":[{{"buffer":0,"byteLength":8}},{{"buffer":0,"byteOffset":8,"byteLength":24}}],
"accessors":[{{"bufferView":0,"componentType":5126,"count":2,"type":"SCALAR","min":[0],"max":[1]}},
{{"bufferView":1,"componentType":5126,"count":2,"type":"VEC3"}}]}}"#,
            nodes.join(","),
            base64(
                &[0.0f32, 1.0, 0.0, 0.0, 0.0, 1.0, 2.0, 3.0]
                    .iter()
                    .flat_map(|f| f.to_le_bytes())
                    .collect::<Vec<u8>>()
            )
        )
    };
    let dir = fresh_dir("linear");
    let deep = dir.join("deep.gltf");
    std::fs::write(
        &deep,
        anim(
            &nodes,
            &format!(
                r#"{{"sampler":0,"target":{{"node":{},"path":"translation"}}}}"#,
                n - 1
            ),
            r#"{"input":0,"output":1}"#,
        ),
    )
    .unwrap();
    let o = bounded(bin().arg("import").arg(&deep), 30);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let scene = Scene::from_json(&stdout(&o)).unwrap();
    // The bottom's origin: its 99 999 ancestors' translations, then the keys.
    let p = &scene.curves[0].points[0];
    assert!((p[0] - 0.001 * (n - 1) as f64).abs() < 1e-3, "{p:?}");
    // 40 000 channels (translation and rotation of 20 000 nodes): one lookup each.
    let nodes: Vec<String> = (0..20_000).map(|_| "{}".to_string()).collect();
    let channels: Vec<String> = (0..40_000)
        .map(|i| {
            format!(
                r#"{{"sampler":{},"target":{{"node":{},"path":"{}"}}}}"#,
                i % 2,
                i / 2,
                if i % 2 == 0 { "translation" } else { "scale" }
            )
        })
        .collect();
    let wide = dir.join("wide.gltf");
    std::fs::write(
        &wide,
        anim(
            &nodes,
            &channels.join(","),
            r#"{"input":0,"output":1},{"input":0,"output":1}"#,
        ),
    )
    .unwrap();
    let o = bounded(bin().arg("import").arg(&wide).arg("--no-times"), 30);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(Scene::from_json(&stdout(&o)).unwrap().curves.len(), 20_000);
}

#[test]
fn a_glb_header_shorter_than_itself_is_refused() {
    // Found by the fuzzer: gltf 1.4.1 subtracts the header's 12 bytes from the declared
    // length before comparing (binary.rs:252), an overflow panic in debug builds.
    let (json, bin) = gltf_json(&channels(), None);
    let mut bytes = glb(&json, &bin);
    for length in [0u32, 11] {
        bytes[8..12].copy_from_slice(&length.to_le_bytes());
        let file = write("short-header.glb", "");
        std::fs::write(&file, &bytes).unwrap();
        let o = import_bounded(&file);
        assert_error(
            &o,
            2,
            &format!("its GLB header declares {length} bytes, less than the header's 12"),
        );
    }
}

#[test]
fn a_gltf_may_start_with_a_byte_order_mark() {
    let dir = fresh_dir("bom");
    let (json, _) = gltf_json(&channels(), Some(&gltf_data_uri()));
    let file = dir.join("bom.gltf");
    std::fs::write(
        &file,
        [b"\xEF\xBB\xBF".as_slice(), json.as_bytes()].concat(),
    )
    .unwrap();
    assert_eq!(import(&file, &[]).curves.len(), channels().len());
}
