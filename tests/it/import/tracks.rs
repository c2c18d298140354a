//! Issue 33, the GPX and SVG importers' part: names the legend cannot draw left out with a
//! warning (the curves kept), one logical track as one colour and one legend entry, what a GPX
//! does not import named, repeated points, errors at their place, longitude 180, `-` as
//! standard input, svgz and UTF-16 named, a legend capped to its band, and memory: an SVG of
//! too many subpaths refused before its curves are made, the per-curve costs the README
//! states, a picture past its budget refused. Memory is measured by a counting allocator
//! over the library's calls, every thread's ([`common::alloc::Peak`]): those tests run in a
//! process of their own ([`common::alone`]), so that no other test allocates beside a
//! measurement; every test here takes [`serial`].

use crate::common;

use common::alloc::Peak;
use common::*;
use splinetess::import::{self, Format, Options};
use splinetess::Scene;
use std::path::Path;
use std::sync::{Mutex, MutexGuard};

/// One test of this file at a time (from when a measurement counted every thread here).
fn serial() -> MutexGuard<'static, ()> {
    static LOCK: Mutex<()> = Mutex::new(());
    LOCK.lock().unwrap_or_else(|e| e.into_inner())
}

// ---- Files ----

/// A GPX 1.1 document of `body` (tracks, routes, waypoints).
fn gpx(body: &str) -> String {
    format!(
        "<?xml version=\"1.0\"?>\n<gpx version=\"1.1\" creator=\"test\" \
         xmlns=\"http://www.topografix.com/GPX/1/1\" \
         xmlns:gpxtpx=\"http://www.garmin.com/xmlschemas/TrackPointExtension/v1\">\n{body}\n</gpx>\n"
    )
}

/// A track named `name` (none if empty) of segments of `(lat, lon)` points.
fn trk(name: &str, segments: &[&[(f64, f64)]]) -> String {
    let mut s = String::from("<trk>");
    if !name.is_empty() {
        s += &format!("<name>{name}</name>");
    }
    for seg in segments {
        s += "<trkseg>";
        for (lat, lon) in *seg {
            s += &format!("<trkpt lat=\"{lat}\" lon=\"{lon}\"/>");
        }
        s += "</trkseg>";
    }
    s + "</trk>\n"
}

const WALK: &[(f64, f64)] = &[(46.0, 7.0), (46.001, 7.001), (46.002, 7.0)];
const BACK: &[(f64, f64)] = &[(46.003, 7.002), (46.004, 7.003)];

/// `splinetess ARGS…`: the output, asserting success, and the `warning:` lines of stderr.
fn ok(args: &[&str]) -> (Scene, Vec<String>) {
    let o = run(args);
    assert!(o.status.success(), "{}", stderr(&o));
    let warnings = stderr_clean(&o)
        .lines()
        .filter(|l| l.starts_with("warning:"))
        .map(str::to_string)
        .collect();
    (Scene::from_json(&stdout(&o)).unwrap(), warnings)
}

fn import_file(file: &Path) -> (Scene, Vec<String>) {
    ok(&["import", file.to_str().unwrap()])
}

fn labels(s: &Scene) -> Vec<Option<String>> {
    s.curves.iter().map(|c| c.label.clone()).collect()
}

// ---- Labels ----

#[test]
fn names_the_legend_cannot_draw_are_left_out_with_one_warning_the_curves_kept() {
    let _s = serial();
    let long = "a".repeat(250);
    let body = [
        trk("東京", &[WALK]),
        trk("two\nlines\tand a tab", &[WALK]),
        trk(&long, &[WALK]),
        trk("שלום", &[WALK]),
        trk("run 🏃", &[WALK]),
        trk("plain", &[WALK]),
    ]
    .concat();
    let file = write("labels.gpx", gpx(&body));
    let (scene, warnings) = import_file(&file);
    assert_eq!(scene.curves.len(), 6, "every track is kept");
    let l = labels(&scene);
    assert_eq!(l[0], None);
    assert_eq!(l[1].as_deref(), Some("two lines and a tab"));
    let cut = l[2].as_deref().unwrap();
    assert_eq!(cut.chars().count(), 200, "{cut}");
    assert!(cut.ends_with('…') && cut.starts_with("aaaa"), "{cut}");
    assert_eq!((l[3].as_deref(), l[4].as_deref()), (None, None));
    assert_eq!(l[5].as_deref(), Some("plain"));
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    let w = &warnings[0];
    for needle in [
        "labels.gpx",
        "track 0 (U+6771",
        "track 3 (U+05E9",
        "track 4 (U+1F3C3",
        "2 names made one line",
    ] {
        assert!(w.contains(needle), "{needle}: {w}");
    }
    // What import wrote renders: `check` accepts the file as it is.
    let o = run(["check", file.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn every_importer_leaves_out_names_the_legend_cannot_draw() {
    let _s = serial();
    // CSV ids, GeoJSON feature names and glTF node names: the curve kept, the name left out
    // and named in the file's one warning line (it failed the whole render before).
    let csv = write(
        "labels.csv",
        "id,x,y\n東京,0,0\n東京,1,1\nplain,0,1\nplain,1,0\n",
    );
    let line = r#"{"type":"LineString","coordinates":[[8.5,47.1],[8.6,47.2]]}"#;
    let geojson = write(
        "labels.geojson",
        format!(
            r#"{{"type":"FeatureCollection","features":[
{{"type":"Feature","properties":{{"name":"שלום"}},"geometry":{line}}},
{{"type":"Feature","properties":{{"name":"plain"}},"geometry":{line}}}]}}"#
        ),
    );
    let keys: Vec<u8> = [0.0f32, 1.0].iter().flat_map(|f| f.to_le_bytes()).collect();
    let values: Vec<u8> = [0.0f32, 0.0, 0.0, 1.0, 2.0, 3.0]
        .iter()
        .flat_map(|f| f.to_le_bytes())
        .collect();
    let bin = [keys, values].concat();
    let gltf = r#"{"asset":{"version":"2.0"},"nodes":[{"name":"run 🏃"},{"name":"plain"}],
"animations":[{"channels":[{"sampler":0,"target":{"node":0,"path":"translation"}},
{"sampler":0,"target":{"node":1,"path":"translation"}}],"samplers":[{"input":0,"output":1}]}],
"buffers":[{"byteLength":32,"uri":"labels.bin"}],
"bufferViews":[{"buffer":0,"byteLength":8},{"buffer":0,"byteOffset":8,"byteLength":24}],
"accessors":[{"bufferView":0,"componentType":5126,"count":2,"type":"SCALAR","min":[0],"max":[1]},
{"bufferView":1,"componentType":5126,"count":2,"type":"VEC3"}]}"#;
    write("labels.bin", bin);
    let gltf = write("labels.gltf", gltf);
    for (file, record) in [
        (csv, "id `東京` (U+6771"),
        (geojson, "feature 0 (U+05E9"),
        (gltf, "node 0 (U+1F3C3"),
    ] {
        let (scene, warnings) = import_file(&file);
        assert_eq!(
            labels(&scene),
            [None, Some("plain".to_string())],
            "{}",
            file.display()
        );
        assert_eq!(warnings.len(), 1, "{warnings:?}");
        assert!(warnings[0].contains(record), "{record}: {}", warnings[0]);
        let o = run(["check", file.to_str().unwrap()]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
}

// ---- One logical track ----

#[test]
fn a_track_of_two_segments_is_one_colour_and_one_legend_entry() {
    let _s = serial();
    let body = [trk("ridge", &[WALK, BACK]), trk("valley", &[WALK])].concat();
    let (scene, _) = import_file(&write("segments.gpx", gpx(&body)));
    assert_eq!(
        scene.curves.len(),
        3,
        "two pieces of one track and one track"
    );
    assert_eq!(
        labels(&scene),
        [Some("ridge".to_string()), None, Some("valley".to_string())]
    );
    let valid = scene.validate().unwrap();
    let colour = |i: usize| valid.curves[i].color;
    assert_eq!(
        colour(0),
        colour(1),
        "the segments of one track share its colour"
    );
    assert_ne!(colour(0), colour(2), "the next track has its own");
    assert_eq!(
        colour(2),
        splinetess::scene::PALETTE[1],
        "the palette's second"
    );
    assert_eq!(
        valid.labels.iter().flatten().count(),
        2,
        "two legend entries"
    );
}

// ---- What is not imported ----

#[test]
fn gpx_names_what_it_does_not_import_in_one_warning_line() {
    let _s = serial();
    let mut body = String::from("<trk><name>t</name><trkseg>");
    for (i, (lat, lon)) in WALK.iter().enumerate() {
        body += &format!(
            "<trkpt lat=\"{lat}\" lon=\"{lon}\"><ele>500</ele><hdop>1.2</hdop><extensions>\
             <gpxtpx:TrackPointExtension><gpxtpx:hr>{}</gpxtpx:hr><gpxtpx:cad>80</gpxtpx:cad>\
             </gpxtpx:TrackPointExtension></extensions></trkpt>",
            120 + i
        );
    }
    body += "</trkseg></trk><wpt lat=\"46\" lon=\"7\"><name>hut</name></wpt>";
    let file = write("extensions.gpx", gpx(&body));
    let (scene, warnings) = import_file(&file);
    assert_eq!(scene.curves.len(), 2, "the track and the waypoint");
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    let w = &warnings[0];
    for needle in [
        "not imported",
        "hr (3 track points)",
        "cad (3 track points)",
        "hdop (3 track points)",
        "name (1 waypoint)",
    ] {
        assert!(w.contains(needle), "{needle}: {w}");
    }
    // The library gives the same line, as it does for SVG.
    let (_, line) = import::import_noting(&file, None, &Options::default()).unwrap();
    assert_eq!(format!("warning: {}", line.unwrap()), *w);
    // A file with nothing left out has no warning.
    let (_, none) = import_file(&write("plain.gpx", gpx(&trk("t", &[WALK]))));
    assert!(none.is_empty(), "{none:?}");
}

// ---- Repeated points and times ----

fn timed(points: &[(f64, f64, Option<&str>)]) -> String {
    let mut s = String::from("<trk><trkseg>");
    for (lat, lon, t) in points {
        s += &format!("<trkpt lat=\"{lat}\" lon=\"{lon}\">");
        if let Some(t) = t {
            s += &format!("<time>2024-05-01T12:00:{t}Z</time>");
        }
        s += "</trkpt>";
    }
    gpx(&(s + "</trkseg></trk>"))
}

#[test]
fn repeated_points_are_dropped_and_counted_not_refused_with_invented_times() {
    let _s = serial();
    // A device paused at the second point: the point written twice, untimed.
    let file = write(
        "paused.gpx",
        timed(&[
            (46.0, 7.0, Some("00")),
            (46.001, 7.0, None),
            (46.001, 7.0, None),
            (46.002, 7.0, Some("10")),
        ]),
    );
    let (scene, warnings) = import_file(&file);
    let c = &scene.curves[0];
    assert_eq!(c.points.len(), 3, "the repeat is dropped");
    let t = c.times.as_ref().unwrap();
    assert_eq!((t[0], t[2]), (0.0, 10.0));
    assert!((t[1] - 5.0).abs() < 1e-3, "{t:?}: halfway by distance");
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert!(warnings[0].contains("1 repeated point"), "{}", warnings[0]);
}

#[test]
fn times_that_go_back_are_named_by_the_file_s_points_and_times() {
    let _s = serial();
    let file = write(
        "back.gpx",
        timed(&[
            (46.0, 7.0, Some("00")),
            (46.001, 7.0, Some("20")),
            (46.002, 7.0, None),
            (46.003, 7.0, Some("05")),
        ]),
    );
    let o = run(["import", file.to_str().unwrap()]);
    assert_error(
        &o,
        2,
        "track 0 segment 0 point 3 (line 3): its time 2024-05-01T12:00:05Z is before point 1's \
         2024-05-01T12:00:20Z",
    );
    // An untimed point where the timed one before it is gets no time by distance: named
    // with the file's times, not an interpolated one.
    let still = gpx("<trk><trkseg>\
         <trkpt lat=\"46\" lon=\"7\"><time>2024-05-01T12:00:00Z</time></trkpt>\
         <trkpt lat=\"46.001\" lon=\"7\"><time>2024-05-01T12:00:05Z</time></trkpt>\
         <trkpt lat=\"46.001\" lon=\"7\"/>\
         <trkpt lat=\"46.002\" lon=\"7\"><time>2024-05-01T12:00:09Z</time></trkpt>\
         </trkseg></trk>");
    let o = run(["import", write("still.gpx", still).to_str().unwrap()]);
    assert_error(
        &o,
        2,
        "point 2 (line 3): it is where point 1 is (2024-05-01T12:00:05Z), so no time can be \
         spread between them by distance (its own: none)",
    );
}

// ---- Errors at their place; longitude 180 ----

#[test]
fn gpx_syntax_errors_give_the_line_and_column() {
    let _s = serial();
    let text = "<gpx version=\"1.1\">\n<trk>\n<trkseg><trkpt lat=\"1\" lon=\"2\"></trkseg>\n";
    let o = run(["import", write("mismatch.gpx", text).to_str().unwrap()]);
    assert_error(
        &o,
        2,
        "not a valid GPX file: XML: expected 'trkpt' tag, not 'trkseg' at 3:",
    );
    let o = run(["import", write("open.gpx", "<gpx><trk>").to_str().unwrap()]);
    assert_error(&o, 2, "the file ends at line 1");
    let bad = gpx("<trk><trkseg>\n<trkpt lat=\"1\" lon=\"x\"/></trkseg></trk>");
    let o = run(["import", write("lon_x.gpx", bad).to_str().unwrap()]);
    assert_error(&o, 2, "point 0 (line 4): its lon `x` is not a number");
}

#[test]
fn gpx_accepts_longitude_180_as_csv_and_geojson_do() {
    let _s = serial();
    let body = trk(
        "dateline",
        &[
            &[(10.0, 179.999), (10.0, 180.0)],
            &[(10.0, -180.0), (10.001, -179.999)],
        ],
    );
    let (scene, _) = import_file(&write("dateline.gpx", gpx(&body)));
    assert_eq!(scene.curves.len(), 2);
    // 180° and −180° are one meridian: the second run starts where the first ends.
    let (a, b) = (&scene.curves[0].points[1], &scene.curves[1].points[0]);
    assert!(
        a.iter().zip(b.iter()).all(|(x, y)| (x - y).abs() < 1e-6),
        "{a:?} {b:?}"
    );
    let o = run([
        "import",
        write(
            "beyond.gpx",
            gpx(&trk("", &[&[(10.0, 180.5), (10.0, 180.0)]])),
        )
        .to_str()
        .unwrap(),
    ]);
    assert_error(&o, 2, "longitude 180.5° is outside [-180, 180]");
}

// ---- Standard input; what a file is ----

const SVG: &str = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"40\" height=\"30\">\
                   <path d=\"M5 5L35 25\" stroke=\"#00f\"/></svg>";

#[test]
fn dash_is_standard_input_for_the_importers() {
    let _s = serial();
    let text = gpx(&trk("t", &[WALK]));
    let from_file = import_file(&write("stdin.gpx", &text)).0;
    let o = with_stdin(&["import", "-", "--from", "gpx"], text.as_bytes());
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(Scene::from_json(&stdout(&o)).unwrap(), from_file);
    let o = with_stdin(&["import", "-", "--from", "svg"], SVG.as_bytes());
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(Scene::from_json(&stdout(&o)).unwrap().curves.len(), 1);
    let o = with_stdin(&["import", "-", "--from", "csv"], b"x,y\n0,0\n1,2\n");
    assert!(o.status.success(), "{}", stderr(&o));
    // Errors name it.
    let o = with_stdin(&["import", "-", "--from", "gpx"], b"<gpx><trk>");
    assert_error(&o, 2, "standard input: not a valid GPX file");
    // A glTF's buffers lie beside its file: it is refused, with why.
    let o = with_stdin(&["import", "-", "--from", "gltf"], b"{}");
    assert_error(&o, 2, "not from standard input");
}

#[test]
fn svgz_and_utf16_are_named_for_what_they_are() {
    let _s = serial();
    let gz = [0x1f, 0x8b, 8, 0, 0, 0, 0, 0, 0, 3, 1, 2, 3];
    let o = run(["import", write("drawing.svg", gz).to_str().unwrap()]);
    assert_error(
        &o,
        2,
        "gzip-compressed file (svgz): it is not read; gunzip it first",
    );
    let utf8 = import_file(&write("utf8.svg", SVG)).0;
    for (name, bom, be) in [
        ("le.svg", [0xff, 0xfe], false),
        ("be.svg", [0xfe, 0xff], true),
    ] {
        let mut bytes = bom.to_vec();
        for u in SVG.encode_utf16() {
            bytes.extend(if be { u.to_be_bytes() } else { u.to_le_bytes() });
        }
        assert_eq!(import_file(&write(name, bytes)).0, utf8, "{name}");
    }
    let o = run([
        "import",
        write("latin1.svg", b"<svg>\xe9</svg>").to_str().unwrap(),
    ]);
    assert_error(&o, 2, "byte 5 (line 1) is not UTF-8");
}

// ---- The legend ----

#[test]
fn a_legend_of_many_labels_stays_within_its_band() {
    let _s = serial();
    let n = 100_000;
    let curves: Vec<String> = (0..n)
        .map(|i| {
            format!("{{\"kind\":\"linear\",\"points\":[[{i},0],[{i},1]],\"label\":\"curve {i}\"}}")
        })
        .collect();
    let json = format!(
        "{{\"width\":512,\"height\":512,\"curves\":[{}]}}",
        curves.join(",")
    );
    let scene = Scene::from_json(&json).unwrap().validate().unwrap();
    let names: Vec<&str> = scene.labels.iter().flatten().map(String::as_str).collect();
    let band = splinetess::text::top_band(None, &names, 512);
    let most = splinetess::text::PAD * 2.0
        + splinetess::text::MAX_LEGEND_ROWS as f32 * splinetess::text::ROW;
    assert!(band <= most, "band {band} px, at most {most}");
    let drawn = splinetess::legend::scene_labels(&scene);
    let texts: Vec<&str> = drawn
        .iter()
        .map(|l| l.text.as_str())
        .filter(|t| !t.is_empty())
        .collect();
    let last = texts.last().unwrap();
    let shown = texts.len() - 1;
    assert_eq!(*last, format!("… and {} more", n - shown));
    assert!(texts[..shown]
        .iter()
        .enumerate()
        .all(|(i, t)| *t == format!("curve {i}")));
    // Every label drawn lies in the band.
    assert!(drawn.iter().all(|l| l.y <= band), "a label below the band");
    // A legend that fits is drawn whole.
    let few = splinetess::text::legend_layout(&["a", "b", "c"], 512.0);
    assert_eq!((few.shown, few.more, few.rows), (3, None, 1));
    // `check` says so, once, on standard error (a warning: the exit code stays 0).
    let small = format!(
        "{{\"width\":512,\"height\":512,\"curves\":[{}]}}",
        curves[..200].join(",")
    );
    let o = run(["check", write("many-labels.json", small).to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let err = stderr(&o);
    let warned: Vec<&str> = err.lines().filter(|l| l.contains("legend:")).collect();
    assert_eq!(warned.len(), 1, "{err}");
    assert!(warned[0].contains("of the 200 labels fit"), "{}", warned[0]);
}

// ---- Memory ----

/// An SVG of `n` subpaths in one path: horizontal strokes `len` px long and `width` px wide
/// on a grid of 20 × 20 places 50 px apart, inside the image.
fn subpaths_svg(n: usize, len: u32, width: f64) -> String {
    let mut d = String::with_capacity(n * 16);
    for i in 0..n {
        let (x, y) = (5 + i % 20 * 50, 25 + i / 20 % 20 * 50);
        d += &format!("M{x} {y}h{len}");
    }
    format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"1000\" height=\"1000\">\
         <path d=\"{d}\" stroke=\"#000\" stroke-width=\"{width}\" fill=\"none\"/></svg>"
    )
}

#[test]
fn an_svg_of_too_many_subpaths_is_refused_before_its_curves_are_made() {
    if !common::alone(
        module_path!(),
        "an_svg_of_too_many_subpaths_is_refused_before_its_curves_are_made",
    ) {
        return;
    }
    let _s = serial();
    let n = import::svg::MAX_CURVES + 1;
    let file = write("many.svg", subpaths_svg(n, 1, 1.0));
    let size = std::fs::metadata(&file).unwrap().len() as usize;
    let peak = Peak::start();
    let e =
        import::import_noting(&file, Some(Format::Svg), &Options::default()).expect_err("refused");
    let used = peak.bytes();
    let e = e.to_string();
    assert!(
        e.contains(&format!("{n} subpaths would be {n} curves, about")),
        "{e}"
    );
    // The file, its XML and usvg's tree, not half a million curves (each about 1 KB).
    assert!(used < 40 * size, "{used} bytes for a file of {size}");
}

#[test]
fn imported_and_rendered_curves_cost_what_the_readme_states() {
    if !common::alone(
        module_path!(),
        "imported_and_rendered_curves_cost_what_the_readme_states",
    ) {
        return;
    }
    let _s = serial();
    let n = 20_000;
    let file = write("costs.svg", subpaths_svg(n, 1, 1.0));
    let peak = Peak::start();
    let (scene, _) = import::import_noting(&file, None, &Options::default()).unwrap();
    let imported = peak.bytes();
    assert_eq!(scene.curves.len(), n);
    assert!(
        imported <= n * import::svg::CURVE_BYTES,
        "import: {} bytes a curve",
        imported / n
    );
    let peak = Peak::start();
    let valid = scene.validate().unwrap();
    drop(scene);
    let picture = splinetess::picture::paint(&valid).unwrap();
    let rendered = peak.bytes();
    assert!(!picture.strips.is_empty());
    assert!(
        rendered <= n * import::svg::RENDER_BYTES,
        "render: {} bytes a curve",
        rendered / n
    );
}

#[test]
fn a_picture_past_its_budget_is_refused_with_an_estimate() {
    if !common::alone(
        module_path!(),
        "a_picture_past_its_budget_is_refused_with_an_estimate",
    ) {
        return;
    }
    let _s = serial();
    // 4000 strokes 40 px long and wide: 1600 px of coverage and 40 rows of 20-byte strips
    // each, about 10 MB.
    let file = write("wide.svg", subpaths_svg(4000, 40, 40.0));
    let (scene, _) = import::import_noting(&file, None, &Options::default()).unwrap();
    let valid = scene.validate().unwrap();
    let budget = 1 << 20;
    let peak = Peak::start();
    let e = splinetess::picture::paint_within(&valid, budget).expect_err("refused");
    let used = peak.bytes();
    let splinetess::Error::Scene(splinetess::error::SceneError::PictureTooLarge {
        estimate,
        drawn,
        curves,
        bytes,
        ..
    }) = e
    else {
        panic!("{e}")
    };
    assert_eq!(curves, 4000);
    assert!(drawn < curves / 2, "stopped early: {drawn}");
    assert!(bytes as usize > budget as usize && (bytes as usize) < 2 * budget as usize);
    let whole = 4000.0 * (40.0 * 40.0 + 40.0 * 20.0);
    assert!(
        (estimate as f64 / whole - 1.0).abs() < 0.5,
        "{estimate} for {whole}"
    );
    // Its coverage and the tessellation's vertices, not the whole picture.
    assert!(used < 8 << 20, "{used} bytes");
    // Within the budget, the same scene draws.
    assert!(splinetess::picture::paint_within(&valid, 64 << 20).is_ok());
}
