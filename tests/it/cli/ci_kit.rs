//! The CI kit: `render --expect`, `compare`, `check` and `schema`, through the binary.
//!
//! `compare` and `render --expect`: exit codes 0/1/2, the one line, the difference image marking
//! exactly the pixels over the tolerance, a curve of `compare_kinds` moved by one pixel failing
//! against its golden. `check`: every problem of a scene with a dozen of them, with its JSON path
//! and line; the golden scenes silent. The committed `scene.schema.json` current and every golden
//! scene valid against it (and bad scenes not). Text: labels where they are placed, bands equal to
//! the whole image, the font's glyphs, titles and labels validated.

use crate::common;

use common::{bin, golden, line_image, read_png, run, stderr_clean, stdout, tmp};
use std::path::PathBuf;

fn red(img: &image::RgbaImage) -> Vec<(u32, u32)> {
    img.enumerate_pixels()
        .filter(|(_, _, p)| p.0 == [255, 0, 0, 255])
        .map(|(x, y, _)| (x, y))
        .collect()
}

#[test]
fn compare_exit_codes_and_difference_image() {
    let a = line_image("line20.png", 20);
    let same = line_image("line20-again.png", 20);
    let moved = line_image("line21.png", 21);
    let diff = tmp("line-difference.png");
    let _ = std::fs::remove_file(&diff);

    let o = run([
        "compare".as_ref(),
        same.as_os_str(),
        a.as_os_str(),
        "--diff".as_ref(),
        diff.as_os_str(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr_clean(&o));
    let line = stdout(&o);
    assert_eq!(line.lines().count(), 1, "{line}");
    assert!(line.contains("0 of 4096 pixels over 16/255"), "{line}");
    assert!(line.contains("worst difference 0/255: within"), "{line}");
    assert!(
        !diff.exists(),
        "a difference image was written for equal images"
    );

    let o = run([
        "compare".as_ref(),
        moved.as_os_str(),
        a.as_os_str(),
        "--diff".as_ref(),
        diff.as_os_str(),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr_clean(&o));
    let line = stdout(&o);
    // 56 pixels left row 20 and 56 arrived in row 21; 56 lit pixels allow ⌈0.112⌉ = 1.
    assert!(line.contains("112 of 4096 pixels over 16/255"), "{line}");
    assert!(line.contains("allowed 1: 0.2% of 56 lit"), "{line}");
    assert!(
        line.contains("worst difference 239/255: NOT within"),
        "{line}"
    );
    let d = read_png(&diff);
    let mut expected: Vec<(u32, u32)> = (4..60).flat_map(|x| [(x, 20), (x, 21)]).collect();
    expected.sort_by_key(|&(x, y)| (y, x));
    assert_eq!(red(&d), expected);

    // Thresholds: 112 pixels allowed as a count passes; a channel tolerance of 239 passes too.
    for (option, value, code) in [
        ("--max-pixels", "112", 0),
        ("--max-pixels", "111", 1),
        ("--max-channel-diff", "239", 0),
        ("--max-channel-diff", "238", 1),
    ] {
        let args = ["compare".as_ref(), moved.as_os_str(), a.as_os_str()];
        let o = run(args.into_iter().chain([option.as_ref(), value.as_ref()]));
        assert_eq!(
            o.status.code(),
            Some(code),
            "{option} {value}: {}",
            stdout(&o)
        );
    }
}

#[test]
fn compare_refuses_other_sizes_and_non_images() {
    // A file of its own: the test above rewrites line20.png while it runs.
    let a = line_image("line20-sizes.png", 20);
    let o = run([
        "compare".as_ref(),
        a.as_os_str(),
        golden("demo.png").as_os_str(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(
        stderr_clean(&o),
        "splinetess: error: cannot compare: the image is 64×64 pixels, the reference 768×512"
    );
    let o = run([
        "compare".as_ref(),
        a.as_os_str(),
        golden("demo.json").as_os_str(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr_clean(&o).starts_with("splinetess: error: reading ")
            && stderr_clean(&o).contains("demo.json: not a PNG image"),
        "{}",
        stderr_clean(&o)
    );
    let o = run([
        "compare".as_ref(),
        a.as_os_str(),
        tmp("no-such.png").as_os_str(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr_clean(&o).contains("no-such.png"),
        "{}",
        stderr_clean(&o)
    );
    for value in ["2x", "101%", "-1"] {
        let o = run([
            "compare".as_ref(),
            a.as_os_str(),
            a.as_os_str(),
            "--max-pixels".as_ref(),
            value.as_ref(),
        ]);
        assert_eq!(o.status.code(), Some(2), "{}", stderr_clean(&o));
    }
}

#[test]
fn render_expect_refuses_bad_references_before_rendering() {
    // No GPU needed: the reference is read and its size checked first.
    let out = tmp("never.png");
    let _ = std::fs::remove_file(&out);
    let o = bin()
        .args(["render"])
        .arg(golden("demo.json"))
        .arg("-o")
        .arg(&out)
        .arg("--expect")
        .arg(golden("compare_kinds.png"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(
        stderr_clean(&o),
        "splinetess: error: cannot compare: the scene renders 768×512 pixels, the reference 640×360"
    );
    assert!(!out.exists());
    let o = bin()
        .args(["render", "--max-pixels", "3", "-o"])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr_clean(&o).contains("need --expect"),
        "{}",
        stderr_clean(&o)
    );
    let o = bin()
        .args(["render", "-o", "-", "--expect"])
        .arg(golden("demo.png"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr_clean(&o).contains("needs a file output"),
        "{}",
        stderr_clean(&o)
    );
}

/// `compare_kinds` with its view written out (so that moving a curve moves nothing else), and
/// its third curve shifted right by `shift` pixels.
fn compare_kinds_shifted(name: &str, shift: f64) -> PathBuf {
    let path = golden("compare_kinds.json");
    let text = std::fs::read_to_string(&path).unwrap();
    let scene = splinetess::Scene::from_json(&text).unwrap();
    let valid = scene.validate().unwrap();
    let (min, max) = valid.view;
    let dx = shift * (max[0] - min[0]) / valid.width as f64;
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["view"] = serde_json::json!({"min": min, "max": max});
    for p in v["curves"][2]["points"].as_array_mut().unwrap() {
        p[0] = serde_json::json!(p[0].as_f64().unwrap() + dx);
    }
    let out = tmp(name);
    std::fs::write(&out, serde_json::to_string(&v).unwrap()).unwrap();
    out
}

#[test]
fn render_expect_passes_the_golden_and_fails_a_moved_curve() {
    if common::gpu().is_none() {
        return;
    }
    let reference = golden("compare_kinds.png");
    let same = compare_kinds_shifted("kinds-same.json", 0.0);
    let out = tmp("kinds-same.png");
    let o = bin()
        .arg("render")
        .arg(&same)
        .arg("-o")
        .arg(&out)
        .arg("--expect")
        .arg(&reference)
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}{}",
        stdout(&o),
        stderr_clean(&o)
    );
    assert!(stdout(&o).contains(": within"), "{}", stdout(&o));
    assert!(!tmp("kinds-same-difference.png").exists());

    let moved = compare_kinds_shifted("kinds-moved.json", 1.0);
    let out = tmp("kinds-moved.png");
    let diff = tmp("kinds-moved-difference.png");
    let _ = std::fs::remove_file(&diff);
    let o = bin()
        .arg("render")
        .arg(&moved)
        .arg("-o")
        .arg(&out)
        .arg("--expect")
        .arg(&reference)
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(1),
        "{}{}",
        stdout(&o),
        stderr_clean(&o)
    );
    let line = stdout(&o);
    assert_eq!(line.lines().count(), 1, "{line}");
    assert!(line.contains("NOT within"), "{line}");
    assert!(line.contains("kinds-moved-difference.png"), "{line}");
    // The output is kept, and the difference image marks exactly the pixels over 16/255.
    let actual = read_png(&out);
    let expected = read_png(&reference);
    let d = read_png(&diff);
    let moved_pixels = common::pixels_over(&actual, &expected);
    assert!(moved_pixels.len() > 100, "{} moved", moved_pixels.len());
    let mut marked = red(&d);
    marked.sort_by_key(|&(x, y)| (y, x));
    let mut moved_sorted = moved_pixels.clone();
    moved_sorted.sort_by_key(|&(x, y)| (y, x));
    assert_eq!(marked, moved_sorted);
    assert!(line.contains(&format!("{} of 230400 pixels over", moved_pixels.len())));
}

/// A scene with a dozen problems in six curves and two scene fields.
const BAD: &str = r##"{"width": "big", "msaa": 3,
 "curves": [
  {"kind": "linear", "points": [[0, 0], [1, "a"], [2, "b"]], "colour": "#fff"},
  {"kind": "bspline", "points": [[0, 0], [1, 1]], "width": -1, "color": "red"},
  {"kind": "spiral", "points": [[0, 0]]},
  7,
  {"kind": "hermite", "points": [[0, 0], [1, 1]], "tangents": [[1, 0], [1, 1e300]]},
  {"points": [[0, 0]]},
  {"kind": "catmull-rom", "points": [[0, 0], [1, 1], [2, 0], [3, 1]], "ends": "extend"},
  {"kind": "natural", "points": [[0, 0], [1, 1], [2, 0]], "times": [0, 2, 1], "cap": "flat"}
 ]}"##;

#[test]
fn check_reports_every_problem_with_its_path() {
    let problems = splinetess::scene::check(BAD);
    let got: Vec<(String, Option<usize>)> = problems
        .iter()
        .map(|p| {
            let line = match p.error {
                splinetess::SceneError::Json { line, .. } => Some(line),
                _ => None,
            };
            (p.path.clone(), line)
        })
        .collect();
    let want: Vec<(&str, Option<usize>)> = vec![
        ("width", Some(1)),
        ("curves[0].points[1][1]", Some(3)),
        ("curves[0].points[2][1]", Some(3)),
        ("curves[0].colour", Some(3)),
        ("curves[2].kind", Some(5)),
        ("curves[3]", Some(6)),
        ("curves[5]", Some(8)),
        ("curves[7].cap", Some(10)),
        ("curves[1].points", None),
        ("curves[1].color", None),
        ("curves[1].width", None),
        ("curves[4].tangents[1]", None),
        ("msaa", None),
    ];
    let want: Vec<(String, Option<usize>)> =
        want.into_iter().map(|(p, l)| (p.to_string(), l)).collect();
    assert_eq!(got, want);
    // Curve 7's times are valid JSON but not increasing: hidden only because its cap does not
    // parse (a curve that does not parse is not validated).
    let text = problems.iter().map(ToString::to_string).collect::<Vec<_>>();
    assert_eq!(
        text[1],
        "curves[0].points[1][1]: invalid type: string \"a\", expected a number (line 3, column 47)"
    );
    assert_eq!(
        text[9],
        "curves[1].color: bad colour: \"red\" does not start with '#'"
    );
    assert_eq!(
        text[11],
        "curves[4].tangents[1]: tangent 1 is 1e300, beyond ±1e18 (the GPU computes in f32)"
    );
    // One code path: loading and validating report the first of these.
    let first = splinetess::Scene::from_json(BAD).unwrap_err();
    assert_eq!(first, problems[0].error);
}

#[test]
fn check_command_lists_problems_and_exits_2() {
    let bad = tmp("bad.json");
    std::fs::write(&bad, BAD).unwrap();
    let missing = tmp("missing.json");
    let _ = std::fs::remove_file(&missing);
    let o = run([
        "check".as_ref(),
        bad.as_os_str(),
        golden("demo.json").as_os_str(),
        missing.as_os_str(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let out = stdout(&o);
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines.len(), 14, "{out}");
    let name = bad.display().to_string();
    assert!(
        lines[0].starts_with(&format!("{name}: width: invalid type")),
        "{out}"
    );
    assert_eq!(
        lines[12],
        format!("{name}: msaa: msaa must be 1 or 4, got 3")
    );
    assert!(
        lines[13].starts_with(&format!("{}: cannot read: ", missing.display())),
        "{out}"
    );
    assert_eq!(
        stderr_clean(&o),
        "splinetess: error: 14 problems in 2 of 3 files"
    );
}

#[test]
fn check_accepts_every_golden_scene_silently() {
    let mut args = vec![std::ffi::OsString::from("check")];
    args.extend(
        common::golden_scenes()
            .into_iter()
            .map(PathBuf::into_os_string),
    );
    assert!(args.len() > 20);
    let o = run(args);
    assert_eq!(o.status.code(), Some(0), "{}", stderr_clean(&o));
    assert_eq!((stdout(&o).as_str(), stderr_clean(&o).as_str()), ("", ""));
    // Without a file: an argument error.
    assert_eq!(run(["check"]).status.code(), Some(2));
}

fn committed_schema() -> String {
    std::fs::read_to_string(common::repo_file("scene.schema.json")).unwrap_or_default()
}

#[test]
fn the_committed_schema_is_current() {
    let generated = splinetess::scene::json_schema();
    assert!(
        committed_schema() == generated,
        "scene.schema.json is not the schema of the scene types: regenerate it with \
         `cargo run -- schema > scene.schema.json` and commit it"
    );
    let o = run(["schema"]);
    assert_eq!(o.status.code(), Some(0));
    assert_eq!(stdout(&o), generated);
    let v: serde_json::Value = serde_json::from_str(&generated).unwrap();
    assert_eq!(v["$schema"], "https://json-schema.org/draft/2020-12/schema");
}

#[test]
fn every_golden_scene_validates_against_the_schema() {
    let schema: serde_json::Value = serde_json::from_str(&committed_schema()).unwrap();
    let validator = jsonschema::validator_for(&schema).unwrap();
    let mut checked = 0;
    for p in common::golden_scenes() {
        let scene: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap();
        let errors: Vec<String> = validator
            .iter_errors(&scene)
            .map(|e| e.to_string())
            .collect();
        assert!(errors.is_empty(), "{}: {errors:?}", p.display());
        checked += 1;
    }
    assert!(checked > 20);
    // A scene naming the schema, as the README shows, is valid to both.
    let named = r#"{"$schema": "./scene.schema.json", "curves": [{"kind": "linear", "points": [[0, 0], [1, 1]]}]}"#;
    assert!(validator.is_valid(&serde_json::from_str(named).unwrap()));
    assert!(splinetess::Scene::from_json(named).is_ok());
    // The schema is no formality: what the parser refuses, it refuses.
    for bad in [
        r#"{"curves": [], "widht": 3}"#,
        r#"{"curves": [{"kind": "spiral", "points": []}]}"#,
        r#"{"curves": [{"kind": "linear", "points": [[0, "a"]]}]}"#,
        r#"{"curves": [{"kind": "linear", "points": [], "ends": "loop"}]}"#,
        r#"{"curves": [{"kind": "linear", "points": [], "colour": "red"}]}"#,
        r#"{"width": 0, "curves": []}"#,
        r#"{"points": []}"#,
    ] {
        let v: serde_json::Value = serde_json::from_str(bad).unwrap();
        assert!(!validator.is_valid(&v), "the schema accepts {bad}");
    }
}

// Text in pictures.

use splinetess::legend;
use splinetess::text::{self, Align, Label, Overlay};

#[test]
fn the_bundled_font_has_every_character_the_pictures_use() {
    // The face parses: text has a width.
    let w = text::text_width("b", 13.0);
    assert!(w > 5.0, "{w}");
    let blank = image::RgbaImage::from_pixel(40, 20, image::Rgba([0, 0, 0, 255]));
    let draw = |s: &str| {
        let mut img = blank.clone();
        Overlay::new(
            &[Label::text(s, 2.0, 10.0, 13.0, [1.0; 4], Align::Left)],
            40,
            20,
        )
        .apply(&mut img);
        img
    };
    // Each subscript digit draws its own shape, unlike U+E000 (no glyph in the face).
    let missing = draw("\u{e000}");
    for c in ['₀', '₁', '₂', '₃', '…', 'é'] {
        assert_ne!(draw(&c.to_string()), missing, "{c} has no glyph");
    }
}

#[test]
fn labels_land_where_they_are_placed_and_bands_match_the_whole() {
    let (w, h) = (200u32, 60u32);
    let labels = [
        Label::text(
            "centred",
            100.0,
            20.0,
            13.0,
            [1.0, 1.0, 1.0, 1.0],
            Align::Center,
        ),
        Label::text(
            "right",
            190.0,
            45.0,
            13.0,
            [1.0, 0.5, 0.0, 1.0],
            Align::Right,
        ),
        Label::rect(10.0, 45.0, 20.0, 4.0, [0.0, 1.0, 0.0, 1.0]),
    ];
    let overlay = Overlay::new(&labels, w, h);
    let mut whole = image::RgbaImage::from_pixel(w, h, image::Rgba([16, 16, 24, 255]));
    let mut banded = whole.clone();
    overlay.apply(&mut whole);
    // The same overlay over bands of 7 rows (the streamed PNG's path).
    for (i, band) in banded.as_mut().chunks_mut(7 * w as usize * 4).enumerate() {
        overlay.apply_rows(band, w, 7 * i as u32);
    }
    assert_eq!(whole, banded);
    // Ink bounding boxes: "centred" around x = 100 and y = 20; "right" ends at x = 190.
    let ink = |x0: u32, x1: u32, y0: u32, y1: u32| {
        let mut b = (u32::MAX, 0, u32::MAX, 0);
        for y in y0..y1 {
            for x in x0..x1 {
                if whole.get_pixel(x, y).0 != [16, 16, 24, 255] {
                    b = (b.0.min(x), b.1.max(x), b.2.min(y), b.3.max(y));
                }
            }
        }
        b
    };
    let c = ink(40, 160, 0, 32);
    assert!((c.0 + c.1).abs_diff(200) <= 4, "centred: {c:?}");
    assert!(c.2 >= 12 && c.3 <= 28, "centred rows: {c:?}");
    let r = ink(100, 200, 33, 60);
    assert!(r.1 <= 190 && r.1 >= 186, "right: {r:?}");
    // The rectangle: exactly 20 × 4 green pixels.
    let green = whole.pixels().filter(|p| p.0 == [0, 255, 0, 255]).count();
    assert_eq!(green, 80);
}

#[test]
fn titles_and_labels_are_checked_and_listed() {
    let line = r#""kind": "linear", "points": [[0, 0], [1, 1]]"#;
    let ok = format!(r#"{{"title": "T", "curves": [{{{line}, "label": "a"}}, {{{line}}}]}}"#);
    let s = splinetess::Scene::from_json(&ok)
        .unwrap()
        .validate()
        .unwrap();
    assert_eq!(s.title.as_deref(), Some("T"));
    assert_eq!(s.labels, [Some("a".to_string()), None]);
    let labels = legend::scene_labels(&s);
    // The title, the legend's panel, one swatch and one label.
    assert_eq!(labels.len(), 4);
    assert_eq!(labels[3].text, "a");
    let long = "x".repeat(201);
    let bad = format!(
        r#"{{"title": "two\nlines", "curves": [{{{line}, "label": "{long}"}}, {{{line}, "label": 3}}]}}"#
    );
    let p = splinetess::scene::check(&bad);
    let text: Vec<String> = p.iter().map(ToString::to_string).collect();
    assert_eq!(text.len(), 3, "{text:?}");
    assert!(text[0].starts_with("curves[1].label: invalid type: integer `3`, expected a string"));
    assert_eq!(
        text[1],
        "title: must be one line without control characters"
    );
    assert_eq!(
        text[2],
        "curves[0].label: must be at most 200 characters, got 201"
    );
}

#[test]
fn the_automatic_view_leaves_the_title_and_legend_band_free() {
    let pts = r#""points": [[0, 0], [1, 5], [3, 6], [4, 1]]"#;
    let json = format!(
        r#"{{"title": "A title", "width": 320, "height": 240, "curves": [
            {{"kind": "linear", {pts}, "label": "one"}},
            {{"kind": "bezier", {pts}, "label": "two"}}]}}"#
    );
    let scene = splinetess::Scene::from_json(&json)
        .unwrap()
        .validate()
        .unwrap();
    let band = text::top_band(Some("A title"), &["one", "two"], 320);
    assert!(band > 30.0, "{band}");
    // Every control point (the top one is the highest point drawn) lies below the band.
    for p in &scene.curves[0].points {
        let (x, y) = legend::to_pixels(&scene, p.x, p.y);
        assert!(
            y > band && (0.0..320.0).contains(&x),
            "({x}, {y}) in the band"
        );
    }
    // Same units per pixel on both axes: the view keeps the image's aspect.
    let (min, max) = scene.view;
    let (ux, uy) = ((max[0] - min[0]) / 320.0, (max[1] - min[1]) / 240.0);
    assert!((ux - uy).abs() < 1e-9 * ux, "{ux} vs {uy}");
    // Without text no band is taken.
    assert_eq!(text::top_band(None, &[], 320), 0.0);
}
