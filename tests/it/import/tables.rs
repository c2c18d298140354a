//! CSV and GeoJSON import (issue 33): the CSV importer's memory against its stated bound
//! (measured per thread by the test binary's counting allocator, [`common::alloc`]), the
//! refusal of a table over the bound before its points are read, `--id` suggested, delimiters
//! sniffed and given, decimal commas, ids of one row and repeated untimed rows, messages that
//! quote the file's own times and values, byte order marks, one colour and one legend entry a
//! GeoJSON track, the warning line of what is not imported, and import flags refused where they
//! do not apply.

use crate::common;

use common::alloc::peak_of;
use common::*;
use splinetess::import::{self, Columns, Options};
use splinetess::kind::KindName;
use splinetess::Error;
use std::io::Write as _;
use std::path::{Path, PathBuf};

// ---- Helpers ----

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// The scene and warning line the library makes of `file`.
fn noting(file: &Path, options: &Options) -> Result<(splinetess::Scene, Option<String>), Error> {
    import::import_noting(file, None, options)
}

fn ok(file: &Path, options: &Options) -> (splinetess::Scene, Option<String>) {
    let out = noting(file, options).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
    if let Some(w) = &out.1 {
        assert!(!w.contains("  ") && !w.contains('\n'), "one tidy line: {w}");
    }
    out
}

fn err(file: &Path, options: &Options) -> String {
    match noting(file, options) {
        Ok(_) => panic!("{} imported", file.display()),
        Err(e) => {
            let e = e.to_string();
            assert!(!e.contains("  ") && !e.contains('\n'), "one tidy line: {e}");
            e
        }
    }
}

fn points(c: &splinetess::scene::CurveSpec) -> Vec<Vec<f64>> {
    c.points.iter().map(|p| p.to_vec()).collect()
}

// ---- Memory ----

/// The README's bound: 40 bytes a row (a point of up to three coordinates and its time).
const STATED_BYTES_PER_ROW: usize = 40;

#[test]
fn a_million_row_table_imports_within_the_stated_bytes_a_row() {
    let dir = fresh_dir("million");
    let file = dir.join("million.csv");
    let rows = 1_000_000usize;
    {
        let mut w = std::io::BufWriter::new(std::fs::File::create(&file).unwrap());
        writeln!(w, "id,x,y,z,t").unwrap();
        for i in 0..rows {
            let id = ["a", "b", "c"][i % 3];
            writeln!(w, "{id},{i},{},{},{i}.5", (i * 7) % 1000, i % 13).unwrap();
        }
    }
    let ((scene, warning), peak) = peak_of(|| ok(&file, &Options::default()));
    assert_eq!(warning, None);
    assert_eq!(scene.curves.len(), 3);
    let held: usize = scene.curves.iter().map(|c| c.points.len()).sum();
    assert_eq!(held, rows);
    assert!(scene
        .curves
        .iter()
        .all(|c| c.times.as_ref().unwrap().len() == rows / 3
            || c.times.as_ref().unwrap().len() == rows / 3 + 1));
    let bound = STATED_BYTES_PER_ROW * rows + (1 << 20);
    eprintln!(
        "peak {peak} bytes: {:.1} a row; {} an id",
        peak as f64 / rows as f64,
        import::csv::BYTES_PER_ID
    );
    assert!(
        peak <= bound,
        "peak {peak} bytes for {rows} rows: {} a row, over the stated {STATED_BYTES_PER_ROW}",
        peak as f64 / rows as f64
    );
}

#[test]
fn a_table_over_the_bound_is_refused_before_its_points_are_read() {
    let dir = fresh_dir("over");
    let file = dir.join("over.csv");
    let rows = 100_000usize;
    let mut text = String::from("x,y,t\n");
    for i in 0..rows {
        text += &format!("{i},0,{i}\n");
    }
    std::fs::write(&file, text).unwrap();
    let options = Options::default();
    let (result, peak) = peak_of(|| {
        import::csv::read_within(
            std::fs::File::open(&file).unwrap(),
            "over.csv",
            &options,
            1_000_000,
        )
    });
    let Err(e) = result else {
        panic!("a table over the bound was imported")
    };
    let e = e.to_string();
    // 40 bytes a row: 4 MB for 100 000 rows.
    assert!(
        e.contains("100000 rows in 1 curves would take about 4.0 MB"),
        "{e}"
    );
    assert!(e.contains("beyond the 1.0 MB"), "{e}");
    assert!(peak < 200_000, "{peak} bytes held before the refusal");
    // The same table within the bound is read.
    let (scene, _) = import::csv::read_within(
        std::fs::File::open(&file).unwrap(),
        "over.csv",
        &options,
        10_000_000,
    )
    .unwrap();
    assert_eq!(scene.curves[0].points.len(), rows);
}

// ---- Columns, delimiters ----

#[test]
fn a_column_named_like_an_id_is_suggested_with_id() {
    let dir = fresh_dir("hint");
    // Two vehicles interleaved: as one curve their times go back.
    let table = "vehicle_id,x,y,t\nv1,0,0,0\nv2,5,5,0\nv1,1,1,1\nv2,6,6,1\n";
    let file = write(&dir, "fleet.csv", table);
    let o = run(["import".as_ref(), file.as_os_str()]);
    assert_error(&o, 2, "--id vehicle_id");
    let e = err(&file, &Options::default());
    assert!(
        e.contains("line 3, column `t`: `0` is not after `0` at line 2"),
        "{e}"
    );
    let named = Options {
        columns: Columns {
            id: Some("vehicle_id".into()),
            ..Columns::default()
        },
        ..Options::default()
    };
    let (scene, warning) = ok(&file, &named);
    assert_eq!(scene.curves.len(), 2);
    assert_eq!(warning, None);
    // Without times the table imports as one curve, and the warning names the column.
    let file = write(
        &dir,
        "camel.csv",
        "trackID,x,y\nA,0,0\nA,1,0\nB,4,4\nB,5,5\n",
    );
    let (scene, warning) = ok(&file, &Options::default());
    assert_eq!(scene.curves.len(), 1);
    let w = warning.unwrap();
    assert!(
        w.contains("column `trackID` (if `trackID` names the curves: --id trackID)"),
        "{w}"
    );
    // Names that merely end in the letters are not ids.
    let file = write(&dir, "paid.csv", "paid,x,y\n1,0,0\n2,1,0\n");
    let w = ok(&file, &Options::default()).1.unwrap();
    assert!(!w.contains("--id"), "{w}");
}

#[test]
fn semicolons_and_tabs_are_sniffed_and_delimiter_names_others() {
    let dir = fresh_dir("delimiters");
    let want = vec![vec![0.0, 0.0], vec![1.5, 2.0], vec![3.0, 1.0]];
    for (name, text) in [
        ("semi.csv", "id;x;y\na;0;0\na;1.5;2\na;3;1\n"),
        ("tab.csv", "id\tx\ty\na\t0\t0\na\t1.5\t2\na\t3\t1\n"),
        ("quoted.csv", "\"id;1\",x,y\na,0,0\na,1.5,2\na,3,1\n"),
    ] {
        let file = write(&dir, name, text);
        let (scene, _) = ok(&file, &Options::default());
        assert_eq!(scene.curves.len(), 1, "{name}");
        assert_eq!(points(&scene.curves[0]), want, "{name}");
    }
    // Given: any one character, `\t` and `tab` for a tab.
    let file = write(&dir, "pipe.csv", "x|y\n0|0\n1.5|2\n3|1\n");
    let s = import(&file, &["--delimiter", "|"]);
    assert_eq!(points(&s.curves[0]), want);
    let file = write(&dir, "tab.txt", "x\ty\n0\t0\n1.5\t2\n3\t1\n");
    for flag in ["\\t", "tab", "TAB"] {
        let s = import(&file, &["--from", "csv", "--delimiter", flag]);
        assert_eq!(points(&s.curves[0]), want, "--delimiter {flag}");
    }
    let o = run([
        "import".as_ref(),
        file.as_os_str(),
        "--delimiter".as_ref(),
        "ab".as_ref(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("expected one ASCII character"),
        "{}",
        stderr(&o)
    );
    // A comma stays the default.
    let file = write(&dir, "comma.csv", "x,y\n0,0\n1.5,2\n3,1\n");
    assert_eq!(points(&ok(&file, &Options::default()).0.curves[0]), want);
}

#[test]
fn decimal_commas_read_where_fields_are_not_separated_by_commas() {
    // As European spreadsheets export: `;` between fields, a comma before the decimals.
    let dir = fresh_dir("decimal-commas");
    let want = vec![vec![0.0, 0.0], vec![1.5, -2.25], vec![3000.0, 1.0]];
    for (name, text) in [
        ("semi.csv", "x;y;t\n0;0;0\n1,5;-2,25;0,5\n3,0e3;1;1,25\n"),
        (
            "tab.csv",
            "x\ty\tt\n0\t0\t0\n1,5\t-2,25\t0,5\n3,0e3\t1\t1,25\n",
        ),
    ] {
        let file = write(&dir, name, text);
        let (scene, _) = ok(&file, &Options::default());
        assert_eq!(points(&scene.curves[0]), want, "{name}");
        assert_eq!(scene.curves[0].times, Some(vec![0.0, 0.5, 1.25]), "{name}");
    }
    // With commas between fields a comma is never a decimal: `1,5` is two cells.
    let file = write(&dir, "comma.csv", "x,y\n0,0\n\"1,5\",2\n3,1\n");
    let o = run(["import".as_ref(), file.as_os_str()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("`1,5` is not a finite number"),
        "{}",
        stderr(&o)
    );
    // Two commas are not a number either.
    let file = write(&dir, "two.csv", "x;y\n0;0\n1,5,0;2\n");
    let o = run(["import".as_ref(), file.as_os_str()]);
    assert!(
        stderr(&o).contains("`1,5,0` is not a finite number"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn a_byte_order_mark_is_skipped_in_csv_and_geojson() {
    let dir = fresh_dir("bom");
    let file = write(&dir, "bom.csv", "\u{feff}x;y\n0;0\n1;1\n");
    let (scene, warning) = ok(&file, &Options::default());
    assert_eq!(points(&scene.curves[0]), [[0.0, 0.0], [1.0, 1.0]]);
    assert_eq!(warning, None);
    let file = write(
        &dir,
        "bom.geojson",
        "\u{feff}{\"type\":\"LineString\",\"coordinates\":[[7,46],[7.001,46]]}",
    );
    assert_eq!(ok(&file, &Options::default()).0.curves.len(), 1);
}

// ---- Rows ----

#[test]
fn an_id_of_one_row_is_left_out_and_named() {
    let dir = fresh_dir("one_row");
    let file = write(
        &dir,
        "ids.csv",
        "id,x,y\na,0,0\nlonely,9,9\na,1,1\nb,2,2\nb,3,3\nsolo,8,8\n",
    );
    let (scene, warning) = ok(&file, &Options::default());
    let labels: Vec<_> = scene.curves.iter().map(|c| c.label.clone()).collect();
    assert_eq!(labels, [Some("a".to_string()), Some("b".to_string())]);
    let w = warning.unwrap();
    assert!(
        w.contains("2 ids of one row (one point is not a curve): `lonely`, `solo`"),
        "{w}"
    );
    // On the command line: the scene, and the warning on stderr.
    let o = run(["import".as_ref(), file.as_os_str()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("warning: ") && stderr(&o).contains("`lonely`"));
    // Every id of one row: refused, saying why.
    let file = write(&dir, "all.csv", "id,x,y\na,0,0\nb,1,1\n");
    let e = err(&file, &Options::default());
    assert!(
        e.contains("every id has one row, and a curve needs at least 2 points"),
        "{e}"
    );
}

#[test]
fn repeated_untimed_points_are_dropped_and_counted() {
    let dir = fresh_dir("repeats");
    // A logger that repeats its last fix without a time while it waits.
    let file = write(
        &dir,
        "repeats.csv",
        "x,y,t\n0,0,0\n1,0,\n1,0,\n2,0,10\n2,0,\n2,0,10\n3,0,11\n",
    );
    let (scene, warning) = ok(&file, &Options::default());
    let c = &scene.curves[0];
    assert_eq!(points(c), [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [3.0, 0.0]]);
    // Row 3 halfway by distance between the times at 0 and 2.
    assert_eq!(c.times.as_deref(), Some(&[0.0, 5.0, 10.0, 11.0][..]));
    let w = warning.unwrap();
    assert!(w.contains("3 rows repeating the point before"), "{w}");
    // An untimed row followed by the same place with a time: the time is the row's.
    let file = write(&dir, "late.csv", "x,y,t\n0,0,0\n4,0,\n4,0,8\n");
    let c = &ok(&file, &Options::default()).0.curves[0];
    assert_eq!(c.times.as_deref(), Some(&[0.0, 8.0][..]));
    // Without a time column, consecutive repeats alone go.
    let file = write(&dir, "plain.csv", "x,y\n0,0\n0,0\n1,1\n0,0\n");
    let c = &ok(&file, &Options::default()).0.curves[0];
    assert_eq!(points(c), [[0.0, 0.0], [1.0, 1.0], [0.0, 0.0]]);
}

#[test]
fn time_errors_quote_the_files_rows_and_times() {
    let dir = fresh_dir("time_errors");
    let cases = [
        (
            "back.csv",
            "x,y,t\n0,0,0.0\n1,0,1.50\n2,0,1.5\n",
            "line 4, column `t`: `1.5` is not after `1.50` at line 3",
        ),
        (
            "gap_back.csv",
            "id,x,y,t\nq,0,0,10\nq,1,0,\nq,2,0,5\n",
            "line 4, column `t`: in id `q`: `5` is not after `10` at line 2",
        ),
        (
            "untimed_start.csv",
            "x,y,t\n0,0,\n1,0,1\n",
            "line 2, column `t`: has no time, and no row before it has one",
        ),
        (
            "untimed_end.csv",
            "x,y,t\n0,0,0\n1,0,1\n2,0,\n3,0,\n",
            "line 4, column `t`: has no time, and no row after it has one",
        ),
        (
            "dates.csv",
            "x,y,t\n0,0,2024-05-01T12:00:00Z\n1,0,2024-05-01T11:59:59Z\n",
            "`2024-05-01T11:59:59Z` is not after `2024-05-01T12:00:00Z` at line 2",
        ),
    ];
    for (name, text, needle) in cases {
        let file = write(&dir, name, text);
        let e = err(&file, &Options::default());
        assert!(e.contains(needle), "{name}: {e}");
        assert!(!e.contains("s is not after"), "{name}: {e}");
        let o = run(["import".as_ref(), file.as_os_str()]);
        assert_error(&o, 2, needle);
    }
}

// ---- GeoJSON ----

#[test]
fn geojson_messages_name_what_was_found() {
    let dir = fresh_dir("geojson_messages");
    let cases = [
        ("number.geojson", "42", "got a number (42)"),
        (
            "type.geojson",
            r#"{"type": 42}"#,
            "`type` must be the name of a GeoJSON object type, got a number (42)",
        ),
        (
            "untyped.geojson",
            r#"{"coordinates": []}"#,
            "needs a `type`",
        ),
        (
            "in_list.geojson",
            r#"{"type":"FeatureCollection","features":[true]}"#,
            "features[0]: a GeoJSON object (with a `type`) was expected, got a boolean (true)",
        ),
        ("unknown.geojson", r#"{"type":"Circle"}"#, "got `Circle`"),
    ];
    for (name, text, needle) in cases {
        let e = err(&write(&dir, name, text), &Options::default());
        assert!(e.contains(needle), "{name}: {e}");
        assert!(!e.contains("null"), "{name}: {e}");
    }
}

#[test]
fn one_geojson_track_is_one_colour_and_one_legend_entry() {
    let dir = fresh_dir("tracks");
    let text = r#"{"type":"FeatureCollection","features":[
{"type":"Feature","properties":{"name":"two"},"geometry":{"type":"MultiLineString",
 "coordinates":[[[7,46],[7.001,46]],[[7.002,46],[7.003,46.001]]]}},
{"type":"Feature","properties":{"name":"one"},"geometry":{"type":"LineString",
 "coordinates":[[7,46.002],[7.001,46.003]]}},
{"type":"Feature","properties":{"name":"pair"},"geometry":{"type":"GeometryCollection",
 "geometries":[{"type":"LineString","coordinates":[[7,46.004],[7.001,46.004]]},
               {"type":"LineString","coordinates":[[7,46.005],[7.001,46.005]]}]}}]}"#;
    let (scene, _) = ok(&write(&dir, "tracks.geojson", text), &Options::default());
    let labels: Vec<_> = scene.curves.iter().map(|c| c.label.as_deref()).collect();
    assert_eq!(labels, [Some("two"), None, Some("one"), Some("pair"), None]);
    let valid = scene.validate().unwrap();
    let colors: Vec<[f32; 4]> = valid.curves.iter().map(|c| c.color).collect();
    assert_eq!(colors[0], colors[1], "the MultiLineString's pieces");
    assert_eq!(colors[3], colors[4], "the collection's pieces");
    assert_ne!(colors[0], colors[2]);
    assert_ne!(colors[2], colors[3]);
    // The first three tracks take the palette's first three colours, as curves 0, 1, 2 of a
    // scene without colours would.
    assert_eq!(colors[0], splinetess::scene::PALETTE[0]);
    assert_eq!(colors[2], splinetess::scene::PALETTE[1]);
    assert_eq!(colors[3], splinetess::scene::PALETTE[2]);
    // The legend has one entry a track.
    assert_eq!(valid.labels.iter().flatten().count(), 3);
}

#[test]
fn what_is_not_imported_is_named_in_one_warning_line() {
    let dir = fresh_dir("warnings");
    let text = r#"{"type":"FeatureCollection","features":[
{"type":"Feature","properties":{},"geometry":{"type":"Point","coordinates":[7,46]}},
{"type":"Feature","properties":{},"geometry":{"type":"Point","coordinates":[7,46.1]}},
{"type":"Feature","properties":{},"geometry":{"type":"Polygon","coordinates":[[[7,46],[7.1,46],[7,46.1],[7,46]]]}},
{"type":"Feature","properties":{},"geometry":{"type":"LineString","coordinates":[[7,46]]}},
{"type":"Feature","properties":{},"geometry":{"type":"LineString","coordinates":[[7,46],[7.1,46]]}}]}"#;
    let file = write(&dir, "mixed.geojson", text);
    let (scene, warning) = ok(&file, &Options::default());
    assert_eq!(scene.curves.len(), 1);
    let w = warning.unwrap();
    assert!(
        w.starts_with(&format!("{}: not imported: ", file.display())),
        "{w}"
    );
    assert!(
        w.contains("2 Points, 1 Polygon (only lines become curves)"),
        "{w}"
    );
    assert!(w.contains("1 line of fewer than 2 positions"), "{w}");
    let o = run(["import".as_ref(), file.as_os_str()]);
    assert!(o.status.success());
    let lines: Vec<_> = stderr_clean(&o).lines().map(str::to_string).collect();
    assert_eq!(lines.len(), 1, "{lines:?}");
    // Nothing but points: refused, saying what there was.
    let file = write(
        &dir,
        "points.geojson",
        r#"{"type":"Point","coordinates":[7,46]}"#,
    );
    assert!(err(&file, &Options::default()).contains("1 Point (only lines become curves)"));
    // A table's columns not used.
    let file = write(
        &dir,
        "extra.csv",
        "id,x,y,hr,cadence\na,0,0,120,80\na,1,1,121,82\n",
    );
    let w = ok(&file, &Options::default()).1.unwrap();
    assert!(w.contains("not imported: columns `hr`, `cadence`"), "{w}");
    let file = write(&dir, "plain.csv", "id,x,y\na,0,0\na,1,1\n");
    assert_eq!(ok(&file, &Options::default()).1, None);
}

// ---- Flags ----

#[test]
fn flags_that_do_not_apply_to_a_format_are_refused() {
    let dir = fresh_dir("flags");
    let gpx = write(
        &dir,
        "t.gpx",
        r#"<gpx version="1.1" creator="t" xmlns="http://www.topografix.com/GPX/1/1"><trk><trkseg><trkpt lat="46" lon="7"/><trkpt lat="46.001" lon="7"/></trkseg></trk></gpx>"#,
    );
    let gltf = write(&dir, "t.gltf", r#"{"asset":{"version":"2.0"}}"#);
    let svg = write(
        &dir,
        "t.svg",
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="10" height="10"><path d="M0 0L5 5" stroke="black"/></svg>"#,
    );
    let geojson = write(
        &dir,
        "t.geojson",
        r#"{"type":"LineString","coordinates":[[7,46],[7.001,46]]}"#,
    );
    let csv = write(&dir, "t.csv", "x,y\n0,0\n1,1\n");
    let cases: [(&Path, &[&str], &str); 8] = [
        (&gpx, &["--geo"], "--geo applies to CSV, not to a GPX file"),
        (
            &gpx,
            &["--id", "who"],
            "--id applies to CSV, not to a GPX file",
        ),
        (
            &gltf,
            &["--origin", "46,7"],
            "--origin applies to GPX, CSV, GeoJSON, not to a glTF file",
        ),
        (
            &gltf,
            &["--2d"],
            "--2d applies to GPX, CSV, GeoJSON, not to a glTF file",
        ),
        (
            &svg,
            &["--speedup", "2"],
            "--speedup applies to files with times: GPX, glTF, CSV, not to a SVG file",
        ),
        (
            &geojson,
            &["--no-times"],
            "--no-times applies to files with times: GPX, glTF, CSV, not to a GeoJSON file",
        ),
        (
            &csv,
            &["--no-waypoints"],
            "--no-waypoints applies to GPX, not to a CSV file",
        ),
        (
            &csv,
            &["--origin", "46,7"],
            "--origin places the frame of longitudes and latitudes",
        ),
    ];
    for (file, flags, needle) in cases {
        let mut args = vec!["import".to_string(), file.display().to_string()];
        args.extend(flags.iter().map(|s| s.to_string()));
        assert_error(&run(&args), 2, needle);
    }
    // And through the library, the same check.
    let o = Options {
        delimiter: Some(b';'),
        ..Options::default()
    };
    assert!(err(&geojson, &o).contains("--delimiter applies to CSV, not to a GeoJSON file"));
    // What does apply is taken.
    let o = Options {
        geographic: true,
        flat: true,
        ..Options::default()
    };
    let csv_deg = write(&dir, "deg.csv", "x,y\n7,46\n7.001,46\n");
    assert_eq!(ok(&csv_deg, &o).0.curves.len(), 1);
}

#[test]
fn kinds_that_points_alone_cannot_make_are_refused_with_those_that_can() {
    let dir = fresh_dir("kinds");
    let csv = write(&dir, "k.csv", "x,y\n0,0\n1,1\n2,0\n3,1\n");
    for kind in [KindName::Hermite, KindName::QuadraticDerivatives] {
        let o = Options {
            kind: Some(kind),
            ..Options::default()
        };
        let e = err(&csv, &o);
        assert!(e.contains(&format!("--kind {kind} needs")), "{e}");
        assert!(
            e.contains("the kinds made from points alone: linear, quadratic,"),
            "{e}"
        );
        assert!(!e.contains("hermite,"), "{e}");
    }
    let o = run(["import", csv.to_str().unwrap(), "--kind", "hermite"]);
    assert_error(&o, 2, "--kind hermite needs a tangent at every point");
    // Every kind in that list makes a valid curve of a track (quadratic: 2k+1 points).
    for kind in KindName::ALL {
        if matches!(kind, KindName::Hermite | KindName::QuadraticDerivatives) {
            continue;
        }
        let o = Options {
            kind: Some(kind),
            ..Options::default()
        };
        let n = if kind == KindName::Quadratic { 3 } else { 4 };
        let mut table = String::from("x,y\n");
        for i in 0..n {
            table += &format!("{i},{}\n", i % 2);
        }
        let file = write(&dir, &format!("{kind}.csv"), &table);
        let (scene, _) = ok(&file, &o);
        assert!(scene.validate().is_ok(), "{kind}");
    }
}
