//! The `splinetess` binary: the README's commands, CSV output on both backends, error exits.

use crate::common;

use common::{assert_error, bin, golden, read_npy, read_png, run, stderr, tmp};
use std::path::Path;

#[test]
fn render_without_scene_writes_the_demo() {
    if common::gpu().is_none() {
        return;
    }
    let out = tmp("demo.png");
    let _ = std::fs::remove_file(&out);
    let o = bin().args(["render", "-o"]).arg(&out).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let img = read_png(&out);
    assert_eq!(img.dimensions(), (768, 512));
    let bg = img.get_pixel(0, 0).0;
    let lit = common::lit(&img, bg);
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
fn an_unknown_backend_is_bad_input_and_an_unwritable_output_a_runtime_error() {
    let o = bin()
        .env("SPLINETESS_BACKEND", "metal")
        .args(["render", "-o"])
        .arg(tmp("never.png"))
        .output()
        .unwrap();
    assert_error(
        &o,
        2,
        "SPLINETESS_BACKEND=\"metal\": expected vulkan, gl or auto",
    );
    assert!(!tmp("never.png").exists());
    let o = bin()
        .args(["tessellate", "--backend", "cpu"])
        .arg(golden("cardinal_tension.json"))
        .arg("-o")
        .arg(tmp("no-such-directory/v.csv"))
        .output()
        .unwrap();
    assert_error(&o, 3, "no-such-directory/v.csv: No such file or directory");
    if common::gpu().is_some() {
        let o = bin()
            .env("SPLINETESS_BACKEND", "auto")
            .args(["render", "-o"])
            .arg(tmp("auto.png"))
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", stderr(&o));
    }
}

fn tessellate_to(scene: &Path, out: &Path, extra: &[&str]) {
    let o = bin()
        .arg("tessellate")
        .args(extra)
        .arg(scene)
        .arg("-o")
        .arg(out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn npy_holds_the_csv_values_with_named_fields() {
    let scene = common::random_scene_file("npy-scene.json", 40, 5);
    let backends = common::backends();
    for backend in backends {
        let (csv, npy) = (tmp("v.csv"), tmp("v.npy"));
        tessellate_to(&scene, &csv, &["--backend", backend]);
        tessellate_to(&scene, &npy, &["--backend", backend]);
        let text = std::fs::read_to_string(&csv).unwrap();
        let mut lines = text.lines();
        let names: Vec<&str> = lines.next().unwrap().split(',').collect();
        let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
        assert!(rows.len() > 1000, "{} rows", rows.len());
        let npy = read_npy(&npy);
        let descr = names
            .iter()
            .map(|n| {
                let ty = match *n {
                    "curve" | "vertex" => "<u4",
                    "x" | "y" | "z" => "<f8",
                    _ => "<f4",
                };
                format!("('{n}', '{ty}')")
            })
            .collect::<Vec<_>>()
            .join(", ");
        assert!(
            npy.dict.starts_with(&format!(
                "{{'descr': [{descr}], 'fortran_order': False, 'shape': ({},), }}",
                rows.len()
            )),
            "{}",
            npy.dict
        );
        assert_eq!(names.len(), 13);
        // Records: curve, vertex (u4), t (f4), x, y, z (f8), 7 × f4.
        let width = 4 * 3 + 8 * 3 + 4 * 7;
        let at = |k: usize| {
            if k <= 3 {
                4 * k
            } else if k <= 6 {
                12 + 8 * (k - 3)
            } else {
                36 + 4 * (k - 6)
            }
        };
        assert_eq!(npy.data.len(), rows.len() * width);
        // Every CSV value reads back to the very value the .npy holds: f32 values as f32, and
        // coordinates (f64: origin + relative) as f64, or as the f32 they are when the curve
        // has no origin.
        for (r, rec) in rows.iter().zip(npy.data.chunks_exact(width)) {
            for (k, field) in r.iter().enumerate() {
                if k < 2 {
                    let raw: [u8; 4] = rec[at(k)..at(k) + 4].try_into().unwrap();
                    assert_eq!(field.parse::<u32>().unwrap(), u32::from_le_bytes(raw));
                } else if (3..6).contains(&k) {
                    let raw: [u8; 8] = rec[at(k)..at(k) + 8].try_into().unwrap();
                    let v = f64::from_le_bytes(raw);
                    let as64: f64 = field.parse().unwrap();
                    let as32: f32 = field.parse().unwrap();
                    assert!(as64 == v || f64::from(as32) == v, "{field} vs {v}: {r:?}");
                } else {
                    let raw: [u8; 4] = rec[at(k)..at(k) + 4].try_into().unwrap();
                    let v: f32 = field.parse().unwrap();
                    assert_eq!(v.to_bits(), f32::from_le_bytes(raw).to_bits(), "{r:?}");
                }
            }
        }

        // `--columns` picks and orders the fields in both formats.
        let (csv2, npy2) = (tmp("v2.csv"), tmp("v2.npy"));
        tessellate_to(
            &scene,
            &csv2,
            &["--backend", backend, "--columns", "s,x,curve"],
        );
        tessellate_to(
            &scene,
            &npy2,
            &["--backend", backend, "--columns", "s,x,curve"],
        );
        let text2 = std::fs::read_to_string(&csv2).unwrap();
        let mut lines2 = text2.lines();
        assert_eq!(lines2.next(), Some("s,x,curve"));
        for (full, picked) in rows.iter().zip(lines2) {
            assert_eq!(picked, format!("{},{},{}", full[12], full[3], full[0]));
        }
        let npy2 = read_npy(&npy2);
        assert!(npy2
            .dict
            .starts_with("{'descr': [('s', '<f4'), ('x', '<f8'), ('curve', '<u4')],"));
        for (a, b) in npy.data.chunks_exact(width).zip(npy2.data.chunks_exact(16)) {
            assert_eq!(&b[..4], &a[at(12)..at(12) + 4]);
            assert_eq!(&b[4..12], &a[at(3)..at(3) + 8]);
            assert_eq!(&b[12..16], &a[..4]);
        }
    }
    let o = bin()
        .args(["tessellate", "--backend", "cpu", "--columns", "x,x"])
        .arg(&scene)
        .arg("-o")
        .arg(tmp("never.csv"))
        .output()
        .unwrap();
    assert_error(&o, 2, "--columns: `x` given twice");
}

#[test]
fn an_empty_scene_has_the_full_header() {
    let scene = tmp("empty.json");
    std::fs::write(&scene, r#"{"curves": []}"#).unwrap();
    let mut backends = vec!["cpu"];
    if common::gpu().is_some() {
        backends.push("gpu");
    }
    for backend in backends {
        let out = tmp("empty.csv");
        tessellate_to(&scene, &out, &["--backend", backend]);
        assert_eq!(
            std::fs::read_to_string(&out).unwrap(),
            "curve,vertex,t,x,y,z,dx,dy,dz,ddx,ddy,ddz,s\n",
            "{backend}"
        );
        let npy = tmp("empty.npy");
        tessellate_to(&scene, &npy, &["--backend", backend]);
        let npy = read_npy(&npy);
        assert!(npy.dict.contains("'shape': (0,)"));
        assert!(npy.data.is_empty());
    }
}

#[test]
fn a_successful_run_prints_nothing_on_stderr() {
    if common::gpu().is_none() {
        return;
    }
    let o = bin()
        .env_remove("XDG_RUNTIME_DIR")
        .args(["render", "-o"])
        .arg(tmp("quiet.png"))
        .output()
        .unwrap();
    assert!(o.status.success());
    assert_eq!(stderr(&o), "");
    let o = bin()
        .env_remove("XDG_RUNTIME_DIR")
        .arg("tessellate")
        .arg(golden("cardinal_tension.json"))
        .arg("-o")
        .arg(tmp("quiet.csv"))
        .output()
        .unwrap();
    assert!(o.status.success());
    assert_eq!(stderr(&o), "");
}

#[test]
fn verbose_prints_every_stage() {
    if common::gpu().is_none() {
        return;
    }
    let e = verbose_tessellate(&[], "verbose.csv");
    has_stage_lines(
        &e,
        &[
            "parse",
            "validate",
            "adapter",
            "pack+upload",
            "compute",
            "readback+write",
        ],
    );
    // Not on a terminal: no progress bar.
    assert!(!e.contains('\r') && !e.contains('\x1b'), "{e:?}");
}

#[test]
fn verbose_prints_every_stage_of_the_cpu_backend() {
    let e = verbose_tessellate(&["--backend", "cpu"], "verbose-cpu.npy");
    has_stage_lines(&e, &["parse", "validate", "plan", "tessellate+write"]);
    assert!(!e.contains("adapter"), "the CPU backend opened a GPU: {e}");
}

/// `tessellate --verbose` of a golden scene into `output` (a temporary file): its stderr. It
/// succeeds and prints nothing on stdout.
fn verbose_tessellate(args: &[&str], output: &str) -> String {
    let o = bin()
        .args(["--verbose", "tessellate"])
        .args(args)
        .arg(golden("cardinal_tension.json"))
        .arg("-o")
        .arg(tmp(output))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(o.stdout.is_empty());
    stderr(&o)
}

/// Asserts that stderr `e` has a `stage: … ms` line for each of `stages`.
fn has_stage_lines(e: &str, stages: &[&str]) {
    for stage in stages {
        let line = e
            .lines()
            .find(|l| l.trim_start().starts_with(&format!("{stage}:")))
            .unwrap_or_else(|| panic!("no {stage} line in {e}"));
        assert!(line.trim_end().ends_with(" ms"), "{line}");
    }
}

#[test]
fn plot_basis_refuses_options_that_mean_nothing() {
    let out = tmp("never-basis.png");
    let _ = std::fs::remove_file(&out);
    let o = out.to_str().unwrap();
    for (args, needle) in [
        (
            vec!["plot-basis", "bezier", "--tension", "0.5"],
            "--tension does not apply to bezier",
        ),
        (
            vec!["plot-basis", "hermite", "--points", "9"],
            "--points does not apply to hermite",
        ),
        (
            vec!["plot-basis", "lagrange", "--points", "40"],
            "--points must be in 2..=24, got 40",
        ),
        (
            vec!["plot-basis", "natural", "--points", "1"],
            "--points must be in 2..=24, got 1",
        ),
        (
            vec!["plot-basis", "cardinal", "--tension", "nan"],
            "--tension must be a finite number, got NaN",
        ),
        (
            vec!["plot-basis", "cardinal", "--continuity", "1"],
            "--continuity does not apply to cardinal",
        ),
    ] {
        let mut args = args;
        args.extend(["-o", o]);
        assert_error(&run(&args), 2, needle);
    }
    assert!(!out.exists());
}

#[test]
fn argument_errors_are_one_line() {
    let o = run(["render", "--no-such-flag"]);
    assert_error(&o, 2, "unexpected argument '--no-such-flag' found");
    let o = run(["render", "--outptu", "x.png"]);
    assert_error(&o, 2, "a similar argument exists: '--output'");
    let o = run(["tessellate"]);
    assert_error(&o, 2, "required arguments were not provided");
    let o = run(["render", "--width", "wide"]);
    assert_error(&o, 2, "invalid value 'wide' for '--width <WIDTH>'");
    // Help is not an error.
    let o = run(["render", "--help"]);
    assert_eq!(o.status.code(), Some(0));
    assert!(common::stdout(&o).contains("--output"));
    // A misspelt scene field gets a suggestion through the CLI too.
    let bad = tmp("typo.json");
    std::fs::write(
        &bad,
        r##"{"curves": [{"kind": "linear", "points": [[0,0],[1,1]], "colr": "#fff"}]}"##,
    )
    .unwrap();
    let o = bin().arg("render").arg(&bad).output().unwrap();
    assert_error(&o, 2, "did you mean `color`?");
}

#[test]
fn no_adapter_says_what_works_for_each_command() {
    let no_vulkan = |args: &[&str]| {
        bin()
            .env("SPLINETESS_BACKEND", "vulkan")
            .env("VK_ICD_FILENAMES", "/nonexistent/icd.json")
            .env("VK_DRIVER_FILES", "/nonexistent/icd.json")
            .args(args)
            .output()
            .unwrap()
    };
    let png = tmp("never-adapter.png");
    let _ = std::fs::remove_file(&png);
    let o = no_vulkan(&["render", "-o", png.to_str().unwrap()]);
    assert_error(&o, 3, "rendering needs one (there is no CPU renderer)");
    assert!(!stderr(&o).contains("--backend"), "{}", stderr(&o));
    let scene = golden("cardinal_tension.json");
    let csv = tmp("never-adapter.csv");
    let o = no_vulkan(&[
        "tessellate",
        scene.to_str().unwrap(),
        "-o",
        csv.to_str().unwrap(),
    ]);
    assert_error(&o, 3, "or tessellate without a GPU: `--backend cpu`");
    assert!(!png.exists() && !csv.exists());
}

#[test]
fn random_scene_refuses_what_render_would_reject() {
    let out = tmp("never-random.json");
    let _ = std::fs::remove_file(&out);
    let o = out.to_str().unwrap();
    assert_error(
        &run(["random-scene", "--size", "0", "-o", o]),
        2,
        "--size must be in 1..=16384",
    );
    assert_error(
        &run(["random-scene", "--size", "100000", "-o", o]),
        2,
        "got 100000",
    );
    assert_error(
        &run(["random-scene", "--spread", "-1", "-o", o]),
        2,
        "--spread must be a positive number of at most 1e17, got -1",
    );
    assert!(!out.exists());
    let o2 = run([
        "random-scene",
        "--curves",
        "5",
        "--spread",
        "0.5",
        "--size",
        "16384",
        "-o",
        o,
    ]);
    assert!(o2.status.success(), "{}", stderr(&o2));
    let scene = splinetess::Scene::from_json(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert!(scene.validate().is_ok());
}

#[test]
fn render_overrides_size_and_background() {
    if common::gpu().is_none() {
        return;
    }
    let out = tmp("override.png");
    let o = bin()
        .arg("render")
        .arg(golden("cardinal_tension.json"))
        .args([
            "--width",
            "100",
            "--height",
            "60",
            "--background",
            "#ff0000",
        ])
        .arg("-o")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let img = read_png(&out);
    assert_eq!(img.dimensions(), (100, 60));
    assert_eq!(img.get_pixel(0, 0).0, [255, 0, 0, 255]);
    let o = bin()
        .args(["render", "--background", "red", "-o"])
        .arg(&out)
        .output()
        .unwrap();
    assert_error(&o, 2, "bad colour");
}

#[test]
fn kinds_lists_ends_and_point_rules() {
    let o = run(["kinds"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8(o.stdout).unwrap();
    let rows: Vec<Vec<String>> = text
        .lines()
        .skip(1)
        .map(|l| {
            vec![
                l[..22].trim().to_string(),
                l[23..31].trim().to_string(),
                l.get(32..59).unwrap_or(&l[32..]).trim().to_string(),
                l.get(60..).unwrap_or("").to_string(),
            ]
        })
        .collect();
    let find = |kind: &str, ends: &str| {
        let mut current = String::new();
        for r in &rows {
            if !r[0].is_empty() {
                current = r[0].clone();
            }
            if current == kind && r[1] == ends {
                return r[2].clone();
            }
        }
        panic!("no row {kind} {ends} in\n{text}")
    };
    assert_eq!(find("bezier", "open"), "3k+1, at least 4 (default)");
    assert_eq!(find("bezier", "closed"), "3k, at least 3");
    assert_eq!(find("catmull-rom", "open"), "at least 4 (default)");
    assert_eq!(find("catmull-rom", "extend"), "at least 2");
    assert_eq!(find("natural", "natural"), "at least 2 (default)");
    assert_eq!(find("natural", "clamped"), "at least 2");
    assert_eq!(find("lagrange", "open"), "2 to 24 (default)");
    assert_eq!(find("quadratic", "open"), "2k+1, at least 3 (default)");
    assert_eq!(find("linear", "closed"), "at least 3");
    let params = |kind: &str| {
        let row = rows.iter().find(|r| r[0] == kind).unwrap();
        row[3].clone()
    };
    assert_eq!(
        params("catmull-rom"),
        "alpha (0 uniform, 0.5 centripetal, 1 chordal)"
    );
    assert_eq!(params("cardinal"), "tension, bias, alpha");
    assert!(params("kochanek-bartels").ends_with("alpha"));
    assert_eq!(params("bspline"), "");
    // Every kind, each of its end conditions once.
    for kind in splinetess::KindName::ALL {
        for ends in kind.ends() {
            find(kind.as_str(), ends.as_str());
        }
    }
}

#[test]
fn a_large_csv_keeps_every_row_in_order() {
    // 10 000 curves: about 300 000 rows, several groups of 32 768-row chunks per thread.
    let scene = tmp("large-order.json");
    let o = run([
        "random-scene",
        "--curves",
        "10000",
        "--seed",
        "9",
        "-o",
        scene.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = tmp("large-order.csv");
    tessellate_to(&scene, &csv, &["--backend", "cpu"]);
    let valid = splinetess::Scene::from_json(&std::fs::read_to_string(&scene).unwrap())
        .unwrap()
        .validate()
        .unwrap();
    let t = splinetess::cpu::try_tessellate_with(
        &valid.curves,
        splinetess::vertex::Options { extras: true },
    )
    .unwrap();
    assert!(t.vertices.len() > 200_000, "{}", t.vertices.len());
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines().skip(1);
    for c in 0..t.ranges.len() {
        for (i, (v, e)) in t.curve(c).iter().zip(t.curve_extras(c)).enumerate() {
            let line = lines.next().expect("a row per vertex");
            let f: Vec<&str> = line.split(',').collect();
            assert_eq!(
                (f[0], f[1]),
                (c.to_string().as_str(), i.to_string().as_str())
            );
            let expected = [
                v.param,
                v.position[0],
                v.position[1],
                v.position[2],
                e.velocity[0],
                e.velocity[1],
                e.velocity[2],
                e.acceleration[0],
                e.acceleration[1],
                e.acceleration[2],
                e.s,
            ];
            for (k, (text, value)) in f[2..].iter().zip(expected).enumerate() {
                if (1..4).contains(&k) {
                    // Coordinates: origin + relative in f64 (the f32 itself without an origin).
                    let x = t.position(c, i)[k - 1];
                    let (as64, as32) = (text.parse::<f64>().unwrap(), text.parse::<f32>().unwrap());
                    assert!(as64 == x || f64::from(as32) == x, "{line}: {x}");
                    continue;
                }
                assert_eq!(
                    text.parse::<f32>().unwrap().to_bits(),
                    value.to_bits(),
                    "{line}"
                );
            }
        }
    }
    assert_eq!(lines.next(), None);
}
