//! `--junit FILE`: JUnit XML reports of `check`, `compare` and `render --expect` (issue 28
//! item 26), read back by Python's XML parser (an independent reader of the format).
//!
//! A case per scene or image, the failures' messages, the difference image's path, names with `&`
//! and `<`, and a report never replacing an input.

use crate::common;

use common::{assert_error, golden, line_image, run, stderr, tmp};
use std::path::Path;
use std::process::Command;

/// The report parsed by Python's `xml.etree`: per test case `(name, failure message or "",
/// system-out or "")`, and the suite's `tests` and `failures` attributes.
fn parse(report: &Path) -> (Vec<(String, String, String)>, String, String) {
    let script = r#"
import sys, json, xml.etree.ElementTree as ET
root = ET.parse(sys.argv[1]).getroot()
suite = root.find("testsuite")
cases = []
for c in suite.findall("testcase"):
    f = c.find("failure")
    o = c.find("system-out")
    cases.append([c.get("name"), f.get("message") if f is not None else "", o.text if o is not None else ""])
print(json.dumps([cases, suite.get("tests"), suite.get("failures")]))
"#;
    let o = Command::new("python3")
        .args(["-c", script])
        .arg(report)
        .output()
        .expect("python3 reads the report (it is on every machine of this project)");
    assert!(o.status.success(), "not well-formed XML: {}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let cases = v[0]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| {
            let s = |i: usize| c[i].as_str().unwrap_or("").to_string();
            (s(0), s(1), s(2))
        })
        .collect();
    let s = |i: usize| v[i].as_str().unwrap_or("").to_string();
    (cases, s(1), s(2))
}

#[test]
fn check_reports_a_test_case_per_scene() {
    let dir = common::fresh_dir("junit-check");
    let good = dir.join("good & <fine>.json");
    std::fs::write(
        &good,
        r#"{"curves": [{"kind": "linear", "points": [[0, 0], [1, 1]]}]}"#,
    )
    .unwrap();
    let bad = dir.join("bad.json");
    std::fs::write(
        &bad,
        r#"{"curves": [{"kind": "nope", "points": [[0, 0], [1, 1]]}, {"kind": "linear", "points": [[0, 0]]}]}"#,
    )
    .unwrap();
    let report = dir.join("check.xml");
    let o = run([
        "check".as_ref(),
        good.as_os_str(),
        bad.as_os_str(),
        "--junit".as_ref(),
        report.as_os_str(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let (cases, tests, failures) = parse(&report);
    assert_eq!((tests.as_str(), failures.as_str()), ("2", "1"));
    assert_eq!(
        cases[0].0,
        good.display().to_string(),
        "the name, unescaped by the reader"
    );
    assert_eq!(cases[0].1, "", "a valid scene passes");
    assert_eq!(cases[1].0, bad.display().to_string());
    let first = common::stdout(&o).lines().next().unwrap().to_string();
    let problem = first.strip_prefix(&format!("{}: ", bad.display())).unwrap();
    assert_eq!(
        cases[1].1, problem,
        "the first problem is the failure's message"
    );
    // All valid: the report says so, the exit code is 0.
    let o = run([
        "check".as_ref(),
        good.as_os_str(),
        "--junit".as_ref(),
        report.as_os_str(),
    ]);
    assert_eq!(o.status.code(), Some(0));
    assert_eq!(parse(&report).2, "0");
    // The report never replaces a scene.
    let o = run([
        "check".as_ref(),
        good.as_os_str(),
        "--junit".as_ref(),
        good.as_os_str(),
    ]);
    assert_error(&o, 2, "the report would replace it");
    assert!(std::fs::read_to_string(&good).unwrap().contains("linear"));
}

#[test]
fn compare_reports_its_line_and_difference_image() {
    let (a, moved) = (line_image("junit-a.png", 20), line_image("junit-b.png", 30));
    let (diff, report) = (tmp("junit-diff.png"), tmp("junit-compare.xml"));
    let o = run([
        "compare".as_ref(),
        moved.as_os_str(),
        a.as_os_str(),
        "--diff".as_ref(),
        diff.as_os_str(),
        "--junit".as_ref(),
        report.as_os_str(),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let (cases, tests, failures) = parse(&report);
    assert_eq!((tests.as_str(), failures.as_str()), ("1", "1"));
    assert_eq!(
        cases[0].1,
        common::stdout(&o).trim_end(),
        "the line is the message"
    );
    assert!(
        cases[0].2.contains(&diff.display().to_string()),
        "{:?}",
        cases[0]
    );
    let o = run([
        "compare".as_ref(),
        a.as_os_str(),
        a.as_os_str(),
        "--junit".as_ref(),
        report.as_os_str(),
    ]);
    assert_eq!(o.status.code(), Some(0));
    assert_eq!(parse(&report).2, "0");
    let o = run([
        "compare".as_ref(),
        a.as_os_str(),
        moved.as_os_str(),
        "--junit".as_ref(),
        moved.as_os_str(),
    ]);
    assert_error(&o, 2, "the report would replace it");
}

#[test]
fn render_expect_reports_the_comparison() {
    if common::gpu().is_none() {
        return;
    }
    let (out, report) = (tmp("junit-render.png"), tmp("junit-render.xml"));
    let scene = golden("compare_kinds.json");
    let o = run([
        "render".as_ref(),
        scene.as_os_str(),
        "-o".as_ref(),
        out.as_os_str(),
        "--expect".as_ref(),
        golden("compare_kinds.png").as_os_str(),
        "--junit".as_ref(),
        report.as_os_str(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let (cases, tests, failures) = parse(&report);
    assert_eq!((tests.as_str(), failures.as_str()), ("1", "0"));
    assert_eq!(cases[0].0, out.display().to_string());
    let o = run([
        "render".as_ref(),
        scene.as_os_str(),
        "-o".as_ref(),
        out.as_os_str(),
        "--junit".as_ref(),
        report.as_os_str(),
    ]);
    assert_error(&o, 2, "--junit needs --expect");
}

#[test]
fn a_comparison_that_cannot_be_made_is_a_failing_case() {
    let a = line_image("junit-size-a.png", 20);
    let small = tmp("junit-size-small.png");
    image::RgbaImage::from_pixel(32, 16, image::Rgba([0, 0, 0, 255]))
        .save(&small)
        .unwrap();
    let missing = tmp("junit-size-missing.png");
    let report = tmp("junit-size.xml");
    for (reference, why) in [(&small, "64×64"), (&missing, "No such file")] {
        let _ = std::fs::remove_file(&report);
        let o = run([
            "compare".as_ref(),
            a.as_os_str(),
            reference.as_os_str(),
            "--junit".as_ref(),
            report.as_os_str(),
        ]);
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        let (cases, tests, failures) = parse(&report);
        assert_eq!((tests.as_str(), failures.as_str()), ("1", "1"), "{why}");
        assert!(cases[0].1.contains(" vs "), "{:?}", cases[0]);
        assert!(
            cases[0].1.contains(why) || stderr(&o).contains(why),
            "{why}: {:?} {}",
            cases[0],
            stderr(&o)
        );
    }
    // `render --expect` against a reference of another size: refused before any rendering.
    let _ = std::fs::remove_file(&report);
    let o = run([
        "render".as_ref(),
        golden("compare_kinds.json").as_os_str(),
        "-o".as_ref(),
        tmp("junit-size-render.png").as_os_str(),
        "--expect".as_ref(),
        small.as_os_str(),
        "--junit".as_ref(),
        report.as_os_str(),
    ]);
    assert_error(&o, 2, "the reference 32×16");
    let (cases, tests, failures) = parse(&report);
    assert_eq!((tests.as_str(), failures.as_str()), ("1", "1"));
    assert!(cases[0].1.contains("the reference 32×16"), "{:?}", cases[0]);
}

#[test]
fn names_with_tabs_and_line_breaks_survive_in_attributes() {
    let dir = common::fresh_dir("junit-names");
    let odd = dir.join("a\tb\nc.json");
    std::fs::write(&odd, "{").unwrap();
    let report = dir.join("names.xml");
    let o = run([
        "check".as_ref(),
        odd.as_os_str(),
        "--junit".as_ref(),
        report.as_os_str(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let xml = std::fs::read_to_string(&report).unwrap();
    assert!(xml.contains("a&#9;b&#10;c.json"), "{xml}");
    // A parser's attribute normalisation would turn a raw tab or line break into a space.
    let (cases, _, _) = parse(&report);
    assert_eq!(cases[0].0, odd.display().to_string());
}
