//! `splinetess bench`: every row of the roofline on a small batch, and options that are honoured
//! or refused with a reason (never silently changed).
//!
//! Every roofline row with its floor fraction (positions, derivatives, Bézier).

use crate::common;

use common::{bin, error_lines, stderr, stdout};
use std::process::Output;

fn bench(args: &[&str]) -> Output {
    bin().arg("bench").args(args).output().unwrap()
}

#[test]
fn json_rows_cover_floors_kernels_and_cpu_paths_with_floor_fractions() {
    if common::gpu().is_none() {
        return;
    }
    for extra in [
        &[][..],
        &["--derivatives"][..],
        &["--kind", "bezier", "--points", "10"][..],
    ] {
        let mut args = vec![
            "--curves",
            "300",
            "--runs",
            "2",
            "--cpu-runs",
            "1",
            "--json",
        ];
        args.extend_from_slice(extra);
        let o = bench(&args);
        assert!(o.status.success(), "{extra:?}: {}", stderr(&o));
        let rows: Vec<serde_json::Value> = stdout(&o)
            .lines()
            .map(|l| serde_json::from_str(l).unwrap())
            .collect();
        let paths: Vec<&str> = rows.iter().map(|r| r["path"].as_str().unwrap()).collect();
        let cpu: &[&str] = if extra.contains(&"--derivatives") {
            &["cpu-tables-1"]
        } else {
            &["cpu-ref-1", "cpu-fast-1", "cpu-fast-1-cold"]
        };
        let always = ["gpu-floor", "gpu", "gpu-general", "gpu-e2e", "cpu-fill-1"];
        for want in always.iter().chain(cpu) {
            assert!(paths.contains(want), "{extra:?}: no {want} in {paths:?}");
        }
        // Every path produced the same number of vertices, and every row but the reference
        // has its fraction of the floor measured in the same run.
        let n = rows[0]["vertices"].as_u64().unwrap();
        assert!(n > 0);
        for r in &rows {
            assert_eq!(r["vertices"].as_u64(), Some(n), "{r}");
            let floor = r["floor_fraction"].as_f64();
            assert!(floor.is_some_and(|f| f > 0.0), "{r}");
            if r["path"].as_str().unwrap().ends_with("floor") || r["path"] == "cpu-fill-1" {
                assert_eq!(floor, Some(1.0));
            }
        }
        let bytes = if extra.contains(&"--derivatives") {
            48.0
        } else {
            16.0
        };
        let r = &rows[0];
        let gbps = r["mverts_per_s"].as_f64().unwrap() * bytes / 1e3;
        assert!((r["gbytes_per_s"].as_f64().unwrap() - gbps).abs() <= 1e-6 * gbps.max(1.0));
    }
}

#[test]
fn options_that_cannot_be_honoured_are_refused() {
    let cases: [(&[&str], &str); 8] = [
        (&["--curves", "0"], "--curves must be at least 1"),
        (&["--runs", "0"], "--runs"),
        (&["--kind", "bezier", "--points", "8"], "3k+1 points"),
        (&["--kind", "lagrange", "--points", "40"], "2 to 24 points"),
        (
            &["--kind", "quadratic-derivatives", "--points", "7"],
            "3k points",
        ),
        (&["--samples", "0"], "--samples must be 1 to"),
        (
            &["--kind", "bspline", "--alpha", "0.5"],
            "--alpha applies to catmull-rom, cardinal and kochanek-bartels",
        ),
        (&["--alpha", "1.5"], "--alpha must be in [0, 1]"),
    ];
    for (args, needle) in cases {
        let o = bench(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let e = error_lines(&o);
        assert_eq!(e.len(), 1, "{args:?}: {e:?}");
        assert!(e[0].contains(needle), "{args:?}: {e:?}");
    }
    // Combinations clap refuses: exit 2 and a message naming the option.
    for (args, needle) in [
        (&["--plot", "p.png"][..], "--sweep"),
        (&["--sweep", "--curves", "10000"][..], "--curves"),
    ] {
        let o = bench(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(stderr(&o).contains(needle), "{args:?}");
    }
}

/// `--alpha`: the knot-spaced batch, and the same points with uniform knots in the same run.
#[test]
fn alpha_rows_stand_beside_uniform_rows() {
    if common::gpu().is_none() {
        return;
    }
    let o = bench(&[
        "--curves",
        "300",
        "--runs",
        "2",
        "--cpu-runs",
        "1",
        "--json",
        "--alpha",
        "0.5",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let rows: Vec<serde_json::Value> = stdout(&o)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let alpha = |path: &str| {
        let r = rows.iter().find(|r| r["path"] == path);
        r.unwrap_or_else(|| panic!("no {path}"))["alpha"].as_f64()
    };
    for (path, want) in [
        ("gpu", 0.5),
        ("gpu-uniform", 0.0),
        ("gpu-e2e", 0.5),
        ("gpu-e2e-uniform", 0.0),
        ("cpu-fast-1", 0.5),
        ("cpu-fast-1-uniform", 0.0),
    ] {
        assert_eq!(alpha(path), Some(want), "{path}");
    }
    let n = rows[0]["vertices"].as_u64();
    assert!(rows.iter().all(|r| r["vertices"].as_u64() == n));
    assert!(rows.iter().all(|r| r["floor_fraction"].as_f64().is_some()));
}

#[test]
fn frames_mode_reports_host_and_frame_times() {
    if common::gpu().is_none() {
        return;
    }
    let o = bench(&["--frames", "--curves", "40", "--runs", "2", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let rows: Vec<serde_json::Value> = stdout(&o)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let paths: Vec<&str> = rows.iter().map(|r| r["path"].as_str().unwrap()).collect();
    assert_eq!(
        paths,
        [
            "frame-host-update",
            "frame-host-repack",
            "frame-lines",
            "frame-strokes",
            "frame-strokes-msaa4"
        ]
    );
    for r in &rows {
        assert!(r["ms"].as_f64().is_some_and(|ms| ms > 0.0), "{r}");
        assert_eq!(r["curves"].as_u64(), Some(40));
    }
}

/// A run longer than a second into a pipe prints no progress (it would litter CI logs with
/// carriage returns): stderr holds nothing but driver lines.
#[test]
fn a_long_run_into_a_pipe_prints_no_progress() {
    if common::gpu().is_none() {
        return;
    }
    // About 3 s on lavapipe: before the fix, "bench: gpu run i/n" appeared after the first.
    let o = bench(&["--curves", "20000", "--runs", "40", "--no-cpu"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(!e.contains('\r') && !e.contains("bench:"), "{e:?}");
}
