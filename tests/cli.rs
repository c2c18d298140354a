//! The `splinetess` binary: the README's commands, CSV output on both backends, error exits.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_splinetess"))
}

fn tmp(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("cli");
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn golden(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("golden")
        .join(name)
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).to_string()
}

/// Asserts exit `code` and a single `splinetess: error:` line containing `needle`.
fn assert_error(o: &Output, code: i32, needle: &str) {
    let e = stderr(o);
    assert_eq!(o.status.code(), Some(code), "stderr: {e}");
    let lines: Vec<&str> = e
        .lines()
        .filter(|l| !l.contains("XDG_RUNTIME_DIR"))
        .collect();
    assert_eq!(lines.len(), 1, "expected one line, got: {e}");
    assert!(lines[0].starts_with("splinetess: error: "), "{e}");
    assert!(lines[0].contains(needle), "{e}");
}

#[test]
fn render_without_scene_writes_the_demo() {
    if common::gpu().is_none() {
        return;
    }
    let out = tmp("demo.png");
    let _ = std::fs::remove_file(&out);
    let o = bin().args(["render", "-o"]).arg(&out).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let img = image::open(&out).unwrap().to_rgba8();
    assert_eq!(img.dimensions(), (768, 512));
    let bg = img.get_pixel(0, 0).0;
    let lit = img.pixels().filter(|p| p.0 != bg).count();
    assert!(lit > 5000, "only {lit} pixels drawn");
}

fn read_csv(path: &Path) -> (String, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().to_string();
    let rows = lines
        .map(|l| l.split(',').map(|v| v.parse::<f64>().unwrap()).collect())
        .collect();
    (header, rows)
}

#[test]
fn tessellate_gives_the_same_vertices_on_cpu_and_gpu() {
    if common::gpu().is_none() {
        return;
    }
    let scene = golden("compare_kinds.json");
    let mut results = Vec::new();
    for backend in ["cpu", "gpu"] {
        let out = tmp(&format!("compare_kinds-{backend}.csv"));
        let o = bin()
            .args(["tessellate", "--backend", backend])
            .arg(&scene)
            .arg("-o")
            .arg(&out)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", stderr(&o));
        results.push(read_csv(&out));
    }
    let ((h1, cpu), (h2, gpu)) = (&results[0], &results[1]);
    assert_eq!(h1, "curve,vertex,t,x,y,z,dx,dy,dz,ddx,ddy,ddz,s");
    assert_eq!(h1, h2);
    // 4 curves: polygon 6 segments × 1 + 1, catmull-rom extend 6 × 16 + 1, bspline 6 × 16 + 1,
    // bezier 2 × 16 + 1.
    assert_eq!(cpu.len(), 7 + 97 + 97 + 33);
    assert_eq!(cpu.len(), gpu.len());
    for (a, b) in cpu.iter().zip(gpu) {
        assert_eq!(a[..2], b[..2], "curve and vertex indices");
        for k in 2..6 {
            assert!((a[k] - b[k]).abs() <= 1e-5 * 10.0, "{a:?} vs {b:?}");
        }
        // Derivatives and arc length: within 1e-4 of their scale (f32 on the GPU).
        for k in 6..13 {
            assert!(
                (a[k] - b[k]).abs() <= 1e-4 * (1.0 + a[k].abs()) * 10.0,
                "column {k}: {a:?} vs {b:?}"
            );
        }
    }
    // Curves in scene order, vertices in curve order.
    assert!(cpu
        .windows(2)
        .all(|w| (w[0][0], w[0][1]) < (w[1][0], w[1][1])));
}

#[test]
fn tessellate_on_cpu_needs_no_gpu() {
    let out = tmp("cpu-only.csv");
    let o = bin()
        .env("SPLINETESS_BACKEND", "nonexistent")
        .args(["tessellate", "--backend", "cpu"])
        .arg(golden("cardinal_tension.json"))
        .arg("-o")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let (_, rows) = read_csv(&out);
    assert_eq!(rows.len(), 6 + 4 * (5 * 16 + 1));
}

#[test]
fn bad_input_exits_2_with_one_line_and_keeps_existing_output() {
    let out = tmp("kept.csv");
    std::fs::write(&out, "precious").unwrap();
    let bad = tmp("bad.json");
    std::fs::write(
        &bad,
        "{\"curves\": [{\"kind\": \"spline\", \"points\": []}]}",
    )
    .unwrap();
    let o = bin()
        .arg("tessellate")
        .arg(&bad)
        .arg("-o")
        .arg(&out)
        .output()
        .unwrap();
    assert_error(&o, 2, "unknown variant `spline`");
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "precious");

    let o = bin()
        .arg("render")
        .arg(tmp("missing.json"))
        .output()
        .unwrap();
    assert_error(&o, 2, "missing.json");

    std::fs::write(
        &bad,
        "{\"curves\": [\n{\"kind\": \"linear\", \"points\": [[0, 0]]}]}",
    )
    .unwrap();
    let png = tmp("kept.png");
    std::fs::write(&png, "precious").unwrap();
    let o = bin()
        .arg("render")
        .arg(&bad)
        .arg("-o")
        .arg(&png)
        .output()
        .unwrap();
    assert_error(&o, 2, "needs at least 2 points, got 1");
    assert_eq!(std::fs::read_to_string(&png).unwrap(), "precious");

    // Usage errors (clap) also exit 2.
    let o = bin().args(["render", "--no-such-flag"]).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn runtime_errors_exit_3() {
    let o = bin()
        .env("SPLINETESS_BACKEND", "metal")
        .args(["render", "-o"])
        .arg(tmp("never.png"))
        .output()
        .unwrap();
    assert_error(&o, 3, "SPLINETESS_BACKEND");
    assert!(!tmp("never.png").exists());
}
