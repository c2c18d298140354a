//! Bad scenes give a typed error with a message that names the problem.
//!
//! Each message through the library and the CLI, and first in `check`'s list.

use crate::common;

use splinetess::{Scene, SceneError};

fn err(json: &str) -> SceneError {
    match Scene::from_json(json).and_then(|s| s.validate()) {
        Ok(_) => panic!("accepted: {json}"),
        Err(e) => e,
    }
}

fn msg(json: &str) -> String {
    err(json).to_string()
}

#[test]
fn malformed_json_reports_line_and_column() {
    let e = err("{\n  \"curves\": [\n    {\"kind\": \"linear\",, }\n]}");
    match e {
        SceneError::Json { line, column, .. } => assert_eq!((line, column), (3, 23)),
        other => panic!("{other:?}"),
    }
}

#[test]
fn unknown_fields_and_kinds_are_named() {
    let m = msg(r##"{"curves": [{"kind": "linear", "points": [[0,0],[1,1]], "colour": "#fff"}]}"##);
    assert!(m.contains("unknown field `colour`"), "{m}");
    let m = msg(r#"{"curves": [], "widht": 3}"#);
    assert!(m.contains("`widht`"), "{m}");
    let m = msg(r#"{"curves": [{"kind": "spiral", "points": [[0,0],[1,1]]}]}"#);
    for k in [
        "linear",
        "hermite",
        "cardinal",
        "catmull-rom",
        "bezier",
        "bspline",
    ] {
        assert!(m.contains(&format!("`{k}`")), "{m}");
    }
    let m = msg(r#"{"curves": [{"kind": "linear", "points": "no"}]}"#);
    assert!(m.contains("invalid type"), "{m}");
}

#[test]
fn point_counts_are_checked_per_kind() {
    let m = msg(r#"{"curves": [{"kind": "catmull-rom", "points": [[0,0],[1,1],[2,0]]}]}"#);
    assert!(m.contains("needs at least 4 points, got 3"), "{m}");
    let m = msg(r#"{"curves": [{"kind": "bezier", "points": [[0,0],[1,1],[2,0],[3,3],[4,4]]}]}"#);
    assert!(m.contains("3k+1"), "{m}");
    let m = msg(
        r#"{"curves": [{"kind": "hermite", "points": [[0,0],[1,1],[2,0]], "tangents": [[1,0],[1,0]]}]}"#,
    );
    assert!(m.contains("2 tangents for 3 points"), "{m}");
    let m = msg(r#"{"curves": [{"kind": "hermite", "points": [[0,0],[1,1]]}]}"#);
    assert!(m.contains("needs `tangents`"), "{m}");
    let m = msg(r#"{"curves": [{"kind": "linear", "points": [[0,0],[1,1,2,3]]}]}"#);
    assert!(m.contains("point 1 has 4 coordinates"), "{m}");
}

#[test]
fn fields_and_ends_must_fit_the_kind() {
    let m = msg(
        r#"{"curves": [{"kind": "bezier", "tension": 0.5, "points": [[0,0],[1,1],[2,0],[3,3]]}]}"#,
    );
    assert!(m.contains("`tension` does not apply to kind bezier"), "{m}");
    let m = msg(r#"{"curves": [{"kind": "linear", "ends": "extend", "points": [[0,0],[1,1]]}]}"#);
    assert!(
        m.contains("ends 'extend' does not apply to kind linear"),
        "{m}"
    );
}

#[test]
fn ranges_are_checked() {
    let base = r#""kind": "linear", "points": [[0,0],[1,1]]"#;
    let m = msg(&format!(
        r#"{{"curves": [{{{base}, "samples_per_segment": 0}}]}}"#
    ));
    assert!(
        m.contains("samples_per_segment must be in 1..=4096, got 0"),
        "{m}"
    );
    let m = msg(&format!(
        r#"{{"curves": [{{{base}, "samples_per_segment": 5000}}]}}"#
    ));
    assert!(m.contains("got 5000"), "{m}");
    let m = msg(&format!(r#"{{"width": 0, "curves": [{{{base}}}]}}"#));
    assert!(m.contains("width must be in 1..="), "{m}");
    let m = msg(r#"{"view": {"min": [1, 0], "max": [0, 1]}, "curves": []}"#);
    assert!(m.contains("view must have finite min < max"), "{m}");
    let m = msg(&format!(
        r##"{{"curves": [{{{base}, "color": "#12345"}}]}}"##
    ));
    assert!(m.contains("curve 0: bad colour"), "{m}");
    let m = msg(&format!(
        r#"{{"curves": [{{{base}, "color": [1, 0, 2]}}]}}"#
    ));
    assert!(m.contains("outside [0, 1]"), "{m}");
    // A number too large for f64 is a JSON error, not infinity.
    let m = msg(r#"{"curves": [{"kind": "linear", "points": [[0,0],[1e999,1]]}]}"#);
    assert!(m.contains("line 1"), "{m}");
}

#[test]
fn non_finite_values_name_curve_and_point() {
    // JSON cannot spell NaN; library users can.
    let mut spec: Scene = Scene::from_json(r#"{"curves": [{"kind": "linear", "points": [[0,0],[1,1]]}, {"kind": "linear", "points": [[0,0],[1,1],[2,2]]}]}"#).unwrap();
    spec.curves[1].points[2][1] = f64::NAN;
    let m = spec.validate().unwrap_err().to_string();
    assert_eq!(m, "curve 1: point 2 is not finite");
}

#[test]
fn colours_parse_in_every_form() {
    let s = Scene::from_json(
        r##"{"background": "#ff000080", "curves": [
            {"kind": "linear", "points": [[0,0],[1,1]], "color": "#00ff00"},
            {"kind": "linear", "points": [[0,0],[1,1]], "color": [0, 0, 1, 0.5]}]}"##,
    )
    .unwrap()
    .validate()
    .unwrap();
    assert_eq!(s.background, [1.0, 0.0, 0.0, 128.0 / 255.0]);
    assert_eq!(s.curves[0].color, [0.0, 1.0, 0.0, 1.0]);
    assert_eq!(s.curves[1].color, [0.0, 0.0, 1.0, 0.5]);
}

#[test]
fn default_view_keeps_aspect_and_margin() {
    let s = Scene::from_json(
        r#"{"width": 200, "height": 100, "curves": [{"kind": "linear", "points": [[0,0],[10,10]]}]}"#,
    )
    .unwrap()
    .validate()
    .unwrap();
    let (min, max) = s.view;
    // Height 10 plus 5 % each side = 11, plus the stroke's 1.75 px (half of 1.5 and a pixel of
    // anti-aliasing) on each side of the 100 px: 11 / (1 − 3.5/100); width doubled for 2:1.
    let h = 11.0 / (1.0 - 3.5 / 100.0);
    assert!((max[1] - min[1] - h).abs() < 1e-9, "{min:?} {max:?}");
    assert!((max[0] - min[0] - 2.0 * h).abs() < 1e-9);
    assert!(((min[0] + max[0]) / 2.0 - 5.0).abs() < 1e-9);
}

#[test]
fn tolerance_is_checked() {
    let base = r#""kind": "catmull-rom", "points": [[0,0],[1,1],[2,0],[3,1]]"#;
    let m = msg(&format!(r#"{{"curves": [{{{base}, "tolerance": 0}}]}}"#));
    assert!(
        m.contains("tolerance must be a number of at least 0.001 pixels, got 0"),
        "{m}"
    );
    let m = msg(&format!(r#"{{"curves": [{{{base}, "tolerance": -1}}]}}"#));
    assert!(m.contains("got -1"), "{m}");
    let m = msg(&format!(
        r#"{{"curves": [{{{base}, "tolerance": 0.5, "samples_per_segment": 4}}]}}"#
    ));
    assert!(
        m.contains("`samples_per_segment` cannot be combined with tolerance"),
        "{m}"
    );
    let m = msg(r#"{"curves": [{"kind": "lagrange", "points": [[0,0],[1,1]], "tolerance": 0.5}]}"#);
    assert!(
        m.contains("`tolerance` does not apply to kind lagrange"),
        "{m}"
    );
    // Pixels become scene units through the view: 100 units over 200 px = 0.5 units per pixel.
    let s = Scene::from_json(&format!(
        r#"{{"width": 200, "height": 200, "view": {{"min": [0, 0], "max": [100, 100]}}, "curves": [{{{base}, "tolerance": 0.5}}]}}"#
    ))
    .unwrap()
    .validate()
    .unwrap();
    assert_eq!(
        s.curves[0].sampling,
        splinetess::scene::Sampling::Tolerance(0.25)
    );
    // Through a camera: the pixel size at the nearest control point. Eye 10 units above the
    // z = 0 plane, 90° field of view over 100 px: 2·10·tan 45° / 100 = 0.2 units per pixel.
    let s = Scene::from_json(&format!(
        r#"{{"width": 100, "height": 100, "camera": {{"eye": [0, 0, 10], "target": [0, 0, 0], "up": [0, 1, 0], "fov_y": 90}},
            "curves": [{{{base}, "tolerance": 0.5}}]}}"#
    ))
    .unwrap()
    .validate()
    .unwrap();
    match s.curves[0].sampling {
        splinetess::scene::Sampling::Tolerance(t) => assert!((t - 0.1).abs() < 1e-12, "{t}"),
        other => panic!("{other:?}"),
    }
}

/// Every input error, through the library and through the CLI: the same message, one line on
/// stderr, exit code 2, no output file.
#[test]
fn every_input_error_reads_the_same_through_the_cli() {
    let line = r#""kind": "linear", "points": [[0,0],[1,1]]"#;
    let cases: Vec<(String, &str)> = vec![
        ("{\n\"curves\": [,]}".into(), "line 2 column"),
        (r#"{"curves": [], "extra": 1}"#.into(), "unknown field `extra`"),
        (r#"{"curves": [{"kind": "spline", "points": []}]}"#.into(), "expected one of `linear`"),
        (r#"{"curves": [{"kind": "linear", "points": [[0, "a"]]}]}"#.into(), "invalid type"),
        (r#"{"curves": [{"kind": "bspline", "points": [[0,0],[1,1]]}]}"#.into(), "needs at least 4 points, got 2"),
        (r#"{"curves": [{"kind": "hermite", "points": [[0,0],[1,1]], "tangents": [[1,0]]}]}"#.into(), "1 tangents for 2 points"),
        (r#"{"curves": [{"kind": "bezier", "points": [[0,0],[1,1],[2,2]]}]}"#.into(), "needs at least 4 points"),
        (r#"{"curves": [{"kind": "bezier", "points": [[0,0],[1,1],[2,2],[3,3],[4,4]]}]}"#.into(), "3k+1 points, got 5"),
        (r#"{"curves": [{"kind": "natural", "points": [[0,0],[1,1],[2,2]], "times": [0, 2, 1]}]}"#.into(), "strictly increasing"),
        (r#"{"curves": [{"kind": "natural", "points": [[0,0],[1,1],[2,2]], "times": [0, 1]}]}"#.into(), "`times` needs 3 entries, got 2"),
        (r#"{"curves": [{"kind": "linear", "points": [[0,0],[1,1e301]]}]}"#.into(), "point 1 is 1e301, beyond"),
        (r#"{"curves": [{"kind": "linear", "points": [[0,0],[1,1e300]]}]}"#.into(), "curve 0: its points span 1e300 around their centre, more than the 1e18"),
        (format!(r#"{{"curves": [{{{line}, "samples_per_segment": 0}}]}}"#), "samples_per_segment must be in 1..=4096, got 0"),
        (format!(r#"{{"curves": [{{{line}, "samples_per_segment": 9999}}]}}"#), "got 9999"),
        (format!(r#"{{"curves": [{{{line}, "tolerance": 0}}]}}"#), "tolerance must be a number"),
        (format!(r#"{{"curves": [{{{line}, "frame_step": -1}}]}}"#), "frame_step must be a positive number"),
        (format!(r#"{{"width": 0, "curves": [{{{line}}}]}}"#), "width must be in 1..=16384, got 0"),
        (format!(r#"{{"height": 20000, "curves": [{{{line}}}]}}"#), "height must be in 1..=16384, got 20000"),
        (format!(r#"{{"curves": [{{{line}, "spacing": "arc-length", "samples_per_segment": 1000}}]}}"#), "at most 256 for arc-length spacing"),
        (r#"{"curves": [{"kind": "lagrange", "points": [[0,0],[1,1],[2,0]], "samples_per_segment": 4000}]}"#.into(), "for this lagrange curve"),
        (format!(r#"{{"curves": [{{{line}, "width": 0}}]}}"#), "curve 0: width must be in (0, 512] pixels, got 0"),
        (format!(r#"{{"curves": [{{{line}, "width": -2}}]}}"#), "width must be in (0, 512] pixels, got -2"),
        (format!(r#"{{"curves": [{{{line}, "width": 1e9}}]}}"#), "got 1000000000"),
        (format!(r#"{{"curves": [{{{line}, "miter_limit": 0.5}}]}}"#), "miter_limit must be in [1, 32], got 0.5"),
        (format!(r#"{{"curves": [{{{line}, "marker_size": 0}}]}}"#), "marker_size must be in (0, 256] pixels"),
        (format!(r#"{{"curves": [{{{line}, "join": "mitre"}}]}}"#), "expected one of `miter`, `bevel`, `round`"),
        (format!(r#"{{"curves": [{{{line}, "cap": "flat"}}]}}"#), "expected one of `butt`, `square`, `round`"),
        (format!(r##"{{"curves": [{{{line}, "gradient": ["#ff0000"]}}]}}"##), "`gradient` needs 2 entries, got 1"),
        (format!(r##"{{"curves": [{{{line}, "gradient": ["#ff0000", "blue"]}}]}}"##), "curve 0 gradient: bad colour"),
        (format!(r##"{{"curves": [{{{line}, "gradient": ["#ff0000", "#00ff00"], "color": "#ffffff"}}]}}"##), "`color` cannot be combined with `gradient`"),
        (format!(r##"{{"curves": [{{{line}, "gradient": ["#ff0000", "#00ff00"], "color_by": "speed"}}]}}"##), "`gradient` cannot be combined with `color_by`"),
        (format!(r#"{{"curves": [{{{line}, "colormap": "viridis"}}]}}"#), "`colormap` cannot be combined with a curve without `color_by: speed`"),
        (format!(r#"{{"curves": [{{{line}, "color_by": "speed", "speed_range": [2, 1]}}]}}"#), "speed_range must be two finite speeds"),
        (format!(r#"{{"curves": [{{{line}, "color_by": "speed", "colormap": "jet"}}]}}"#), "expected one of `balanced`, `viridis`, `magma`, `turbo`"),
        (format!(r#"{{"msaa": 2, "curves": [{{{line}}}]}}"#), "msaa must be 1 or 4, got 2"),
        (format!(r#"{{"camera": {{"eye": [0,0,1], "target": [0,0,1]}}, "curves": [{{{line}}}]}}"#), "camera: eye and target are the same point"),
        (format!(r#"{{"camera": {{"eye": [0,0,5], "target": [0,0,0], "up": [0,0,2]}}, "curves": [{{{line}}}]}}"#), "up must not be zero or parallel"),
        (format!(r#"{{"camera": {{"eye": [0,0,5], "target": [0,0,0], "up": [0,1,0], "fov_y": 180}}, "curves": [{{{line}}}]}}"#), "fov_y must be in (0, 180) degrees, got 180"),
        (format!(r#"{{"camera": {{"eye": [0,0,5], "target": [0,0,0], "up": [0,1,0]}}, "view": {{"min": [0,0], "max": [1,1]}}, "curves": [{{{line}}}]}}"#), "`view` and `camera` exclude each other"),
        (format!(r#"{{"camera": {{"eye": [0,0,5], "target": [0,0,0], "lookat": [0,1,0]}}, "curves": [{{{line}}}]}}"#), "unknown field `lookat`"),
    ];
    for (i, (json, needle)) in cases.iter().enumerate() {
        let lib = msg(json);
        assert!(lib.contains(needle), "library: {lib:?} lacks {needle:?}");
        // `splinetess check` finds it too, first.
        let all = splinetess::scene::check(json);
        assert_eq!(all.first().map(|p| &p.error), Some(&err(json)), "{json}");
        let path = common::tmp(&format!("case-{i}.json"));
        std::fs::write(&path, json).unwrap();
        let out = common::tmp(&format!("case-{i}.png"));
        let o = common::bin()
            .arg("render")
            .arg(&path)
            .arg("-o")
            .arg(&out)
            .output()
            .unwrap();
        let stderr = common::stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{json}: {stderr}");
        assert_eq!(
            stderr.trim_end(),
            format!("splinetess: error: {lib}"),
            "{json}"
        );
        assert!(!out.exists());
    }
}

/// A top-down camera without `up` is told that the default up is the problem; times name
/// indices and values; frame_step's per-segment limit says "segment".
#[test]
fn camera_times_and_frame_step_messages_name_what_is_wrong() {
    let line = r#""kind": "linear", "points": [[0,0],[1,1]]"#;
    let m = msg(&format!(
        r#"{{"camera": {{"eye": [0,0,5], "target": [0,0,0]}}, "curves": [{{{line}}}]}}"#
    ));
    assert!(m.contains("up [0, 0, 1] is parallel"), "{m}");
    assert!(m.contains("`up` defaults to [0, 0, 1]"), "{m}");
    assert!(m.contains("e.g. [0, 1, 0]"), "{m}");
    // An explicit parallel up is not blamed on the default.
    let m = msg(&format!(
        r#"{{"camera": {{"eye": [0,0,5], "target": [0,0,0], "up": [0,0,-2]}}, "curves": [{{{line}}}]}}"#
    ));
    assert!(
        m.contains("up [0, 0, -2] is parallel") && !m.contains("defaults"),
        "{m}"
    );
    // The suggested up works.
    Scene::from_json(&format!(
        r#"{{"camera": {{"eye": [0,0,5], "target": [0,0,0], "up": [0,1,0]}}, "curves": [{{{line}}}]}}"#
    ))
    .unwrap()
    .validate()
    .unwrap();
    let m = msg(
        r#"{"curves": [{"kind": "natural", "points": [[0,0],[1,1],[2,0],[3,1]], "times": [0, 2, 1, 3]}]}"#,
    );
    assert!(m.contains("times[2] = 1 is not above times[1] = 2"), "{m}");
    let m = msg(&format!(
        r#"{{"curves": [{{{line}, "frame_step": 0.0001}}]}}"#
    ));
    assert!(
        m.contains("10001 frames per segment, more than the 4096 allowed per segment"),
        "{m}"
    );
    let m = msg(
        r#"{"curves": [{"kind": "natural", "points": [[0,0],[1,1],[2,0]], "times": [0, 1, 2], "frame_step": 1e-8}]}"#,
    );
    assert!(
        m.contains("frames per curve, more than the 16777216 allowed per curve"),
        "{m}"
    );
}

#[test]
fn a_scene_that_is_not_an_object_says_what_a_scene_must_be() {
    for (json, found) in [
        ("[1, 2]", "an array"),
        ("\"scene\"", "a string"),
        (" 3.5", "a number"),
    ] {
        let e = err(json);
        assert_eq!(e, SceneError::NotAnObject { found }, "{json}");
        assert_eq!(
            e.to_string(),
            format!("the scene must be a JSON object with a `curves` array, not {found}")
        );
    }
    // Broken JSON is still a syntax error with its position.
    assert!(matches!(err("[1,"), SceneError::Json { line: 1, .. }));
}

#[test]
fn wrong_types_name_the_field_and_the_expected_type() {
    let m = msg(r#"{"curves": [{"kind": "linear", "points": "no"}]}"#);
    assert!(
        m.contains("curves[0].points: invalid type: string \"no\", expected an array"),
        "{m}"
    );
    let m = msg(r#"{"curves": [{"kind": "linear", "points": [[0, 0], [1, "a"]]}]}"#);
    assert!(
        m.contains("curves[0].points[1][1]: invalid type: string \"a\", expected a number"),
        "{m}"
    );
    let m = msg(r#"{"width": "big", "curves": []}"#);
    assert!(m.contains("width: invalid type: string \"big\""), "{m}");
    let m = msg(r#"{"curves": [7]}"#);
    assert!(
        m.contains("curves[0]: invalid type: integer `7`, expected an object"),
        "{m}"
    );
    let m = msg(r#"{"curves": {}}"#);
    assert!(
        m.contains("curves: invalid type: object, expected an array"),
        "{m}"
    );
    // A point that is not an array, and a colour of neither form, say what was expected.
    let m = msg(r#"{"curves": [{"kind": "linear", "points": [[0, 0], 5]}]}"#);
    assert!(
        m.contains("curves[0].points[1]: invalid type: integer `5`, expected an array"),
        "{m}"
    );
    let m = msg(r#"{"curves": [{"kind": "linear", "points": [[0, 0], [1, 1]], "color": 3}]}"#);
    assert!(
        m.contains(
            "curves[0].color: invalid type: integer `3`, expected a colour (\"#rrggbb\", \"#rrggbbaa\" or an array of 3 or 4 numbers)"
        ),
        "{m}"
    );
}

#[test]
fn unknown_names_suggest_the_nearest_known_one() {
    let m = msg(r##"{"curves": [{"kind": "linear", "points": [[0,0],[1,1]], "colour": "#fff"}]}"##);
    assert!(
        m.contains("unknown field `colour`; did you mean `color`?"),
        "{m}"
    );
    let m = msg(r#"{"curves": [{"kind": "catmul-rom", "points": [[0,0],[1,1]]}]}"#);
    assert!(m.contains("did you mean `catmull-rom`?"), "{m}");
    let m = msg(r#"{"curves": [], "widht": 3}"#);
    assert!(m.contains("did you mean `width`?"), "{m}");
    // Nothing near: no guess.
    let m = msg(r#"{"curves": [], "zzzzzzzz": 3}"#);
    assert!(!m.contains("did you mean"), "{m}");
}

/// A scene large enough to be validated in runs on several threads reports every curve's
/// problems in file order, as curve-by-curve validation does, and keeps every good curve.
#[test]
fn a_large_scene_reports_its_problems_in_file_order() {
    let mut scene = splinetess::random::random_scene(12_000, 8, 4.0, 512);
    let good = scene.validate().unwrap();
    let bad = [11_999, 3, 6_001, 8_191, 8_192];
    for &i in &bad {
        scene.curves[i].points.truncate(1);
    }
    scene.curves[6_001].label = Some("\u{7}".into());
    let problems = scene.validate_all().unwrap_err();
    let expected: Vec<String> = {
        let mut sorted = bad;
        sorted.sort();
        sorted
            .iter()
            .flat_map(|&i| {
                let mut e: Vec<String> = scene.curves[i]
                    .validate_all(i)
                    .unwrap_err()
                    .iter()
                    .map(|e| e.to_string())
                    .collect();
                if i == 6_001 {
                    e.push("label".into());
                }
                e
            })
            .collect()
    };
    let got: Vec<String> = problems.iter().map(|p| p.error.to_string()).collect();
    assert_eq!(got.len(), expected.len(), "{got:?}");
    for (g, e) in got.iter().zip(&expected) {
        assert!(
            g == e || (e == "label" && g.contains("label")),
            "{g} vs {e}"
        );
    }
    // The good curves are those of the unbroken scene.
    let (mut fixed, original) = (
        scene.clone(),
        splinetess::random::random_scene(12_000, 8, 4.0, 512),
    );
    for &i in &bad {
        fixed.curves[i] = original.curves[i].clone();
    }
    fixed.curves[6_001].label = None;
    assert_eq!(fixed.validate().unwrap().curves, good.curves);
}
