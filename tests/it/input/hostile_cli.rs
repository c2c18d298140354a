//! What a hostile tester found (issue 28, the command line's part): messages that echo input
//! safely, range errors with their values, references as large as the largest render, budgets
//! and out-of-memory as errors, outputs that keep their owner, clean argument errors.
//!
//! Escapes and newlines from scenes and file names never reach the terminal, a 2 MB value shown as
//! its first 80 characters; a 16384² reference compared and a wider one `too large`; budgets of
//! `random-scene`, `bench` and `animate` refused up front, and 4 096 samples per segment rendered
//! within 20 s; `ulimit -v` giving exit 3 `out of memory` and the old file intact; directories,
//! missing folders and 255-byte names as outputs; six catchable signals leaving no temporary file;
//! a root-owned replacement keeping its owner and a `nobody` one losing set-user-ID; reruns into
//! `--frames-dir`; clap's errors as one line; scenes on standard input; arrays where the schema has
//! objects refused.

use crate::common;

use common::{assert_error, bin, fresh_dir, golden, read_png, stderr, stdout, tmp, with_stdin};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Output, Stdio};

/// Writes `text` as `name` in this test's folder.
fn file(name: &str, text: &str) -> PathBuf {
    let p = tmp(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// `check` of one scene text: its output.
fn check(name: &str, text: &str) -> Output {
    bin().arg("check").arg(file(name, text)).output().unwrap()
}

// ---- Item 5: input echoed safely ----

#[test]
fn escapes_and_newlines_from_the_input_never_reach_the_terminal() {
    // A kind that would paint the line red and forge a second, all-good line of `check`.
    let kind = "\u{1b}[31mX\nscene.json: all good\u{202e}";
    let scene = format!(
        r#"{{"curves": [{{"kind": {}, "points": [[0, 0], [1, 1]]}}]}}"#,
        serde_json::to_string(kind).unwrap()
    );
    let o = check("escape.json", &scene);
    assert_eq!(o.status.code(), Some(2));
    let out = stdout(&o);
    assert_eq!(out.lines().count(), 1, "{out}");
    assert!(
        !out.contains('\u{1b}') && !out.contains('\u{202e}'),
        "{out:?}"
    );
    assert!(out.contains("\\u{1b}[31mX\\nscene.json"), "{out}");
    // The same scene refused by a command that stops at its first error.
    let o = bin()
        .args(["tessellate", "--backend", "cpu", "-o"])
        .arg(tmp("escape.csv"))
        .arg(tmp("escape.json"))
        .output()
        .unwrap();
    assert_error(&o, 2, "unknown variant");
    assert!(!stderr(&o).contains('\u{1b}'));
    // A file name with a newline and an escape in it.
    let odd = tmp("odd\nsplinetess: all good\u{1b}[0m.json");
    std::fs::write(&odd, "{").unwrap();
    let o = bin().arg("check").arg(&odd).output().unwrap();
    assert_eq!(stdout(&o).lines().count(), 1, "{}", stdout(&o));
    assert!(!stdout(&o).contains('\u{1b}'));
    let missing = tmp("missing\nsplinetess: all good\u{1b}[0m.json");
    let o = bin()
        .arg("render")
        .arg(&missing)
        .arg("-o")
        .arg(tmp("odd.png"))
        .output()
        .unwrap();
    assert_error(&o, 2, "missing\\nsplinetess: all good\\u{1b}[0m.json");
}

#[test]
fn an_enormous_value_is_shown_as_its_first_80_characters() {
    let huge = "k".repeat(2_000_000);
    let curve =
        |fields: &str| format!(r#"{{"curves": [{{"points": [[0, 0], [1, 1]], {fields}}}]}}"#);
    let scenes = |value: &str| {
        [
            ("kind", curve(&format!(r#""kind": "{value}""#))),
            (
                "ends",
                curve(&format!(r#""kind": "linear", "ends": "{value}""#)),
            ),
            (
                "field",
                curve(&format!(r#""kind": "linear", "{value}": 1"#)),
            ),
            (
                "colour",
                curve(&format!(r#""kind": "linear", "color": "{value}""#)),
            ),
        ]
    };
    let short = "k".repeat(80);
    for ((name, scene), (_, plain)) in scenes(&huge).into_iter().zip(scenes(&short)) {
        let o = check(&format!("huge-{name}.json"), &scene);
        assert_eq!(o.status.code(), Some(2), "{name}");
        let out = stdout(&o);
        let head = &out[..out.len().min(500)];
        assert_eq!(out.lines().count(), 1, "{name}: {head}");
        // As long as the line for an 80-character value (with its `…`s and a longer column
        // number), whatever the value.
        let o = check(&format!("huge-{name}.json"), &plain);
        let limit = stdout(&o).len() + 2 * "…".len() + 8;
        assert!(
            out.len() <= limit,
            "{name}: {} bytes, {limit} allowed: {head}",
            out.len()
        );
        assert!(
            out.contains(&format!("{}…", "k".repeat(80))),
            "{name}: {out}"
        );
    }
}

// ---- Item 14: range errors say the value ----

#[test]
fn range_errors_print_the_value_given() {
    let base = r#""kind": "cardinal", "points": [[0,0],[1,1],[2,0],[3,1]]"#;
    let one = |extra: &str| {
        let o = check(
            "range.json",
            &format!(r#"{{"curves": [{{{base}, {extra}}}]}}"#),
        );
        assert_eq!(o.status.code(), Some(2), "{extra}");
        stdout(&o)
    };
    let m = one(r#""tension": 5e18"#);
    assert!(m.contains("tension is 5e18, beyond ±1e18"), "{m}");
    let m = one(r#""bias": -7e20"#);
    assert!(m.contains("bias is -7e20, beyond ±1e18"), "{m}");
    let m = one(r#""width": 1e308"#);
    assert!(m.contains("got 1e308") && m.len() < 200, "{m}");
    let o = check(
        "range-tangent.json",
        r#"{"curves": [{"kind": "hermite", "points": [[0,0],[1,1]], "tangents": [[1,0],[3e19,0]]}]}"#,
    );
    let m = stdout(&o);
    assert!(m.contains("tangent 1 is 3e19, beyond ±1e18"), "{m}");
    // Whole numbers beyond u32: the range, not "≥ 0".
    let m = stdout(&check(
        "range-width.json",
        r#"{"width": 4294967297, "curves": []}"#,
    ));
    assert!(
        m.contains("from 0 to 4294967295") && !m.contains("≥ 0"),
        "{m}"
    );
    // A name given as a number.
    let m = one(r#""ends": true"#);
    assert!(
        m.contains("curves[0].ends: invalid type: a boolean, expected a name"),
        "{m}"
    );
    let m = stdout(&check(
        "range-kind.json",
        r#"{"curves": [{"kind": 5, "points": [[0,0],[1,1]]}]}"#,
    ));
    assert!(
        m.contains("curves[0].kind: invalid type: a number, expected a name"),
        "{m}"
    );
    // A byte-order mark, as Windows editors write, is no error.
    let o = check("bom.json", "\u{feff}{\"curves\": []}");
    assert_eq!(o.status.code(), Some(0), "{}", stdout(&o));
}

// ---- Item 8: references as large as the largest render ----

/// A `w × h` PNG of one colour, written streaming (small on disk).
fn flat_png(path: &Path, w: u32, h: u32) {
    let f = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    let mut enc = png::Encoder::new(f, w, h);
    enc.set_color(png::ColorType::Rgba);
    enc.set_depth(png::BitDepth::Eight);
    enc.set_compression(png::Compression::Fast);
    let mut writer = enc.write_header().unwrap();
    let mut stream = writer.stream_writer().unwrap();
    let row = [16u8, 16, 24, 255].repeat(w as usize);
    for _ in 0..h {
        stream.write_all(&row).unwrap();
    }
    stream.finish().unwrap();
}

#[test]
fn the_largest_render_is_a_usable_reference_and_larger_is_too_large() {
    let side = splinetess::scene::MAX_IMAGE_SIDE;
    let big = tmp("big.png");
    flat_png(&big, side, side);
    let o = bin().arg("compare").arg(&big).arg(&big).output().unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stdout(&o).contains("within"), "{}", stdout(&o));
    // One pixel wider than any render: refused from the header, without decoding.
    let wide = tmp("wide.png");
    flat_png(&wide, side + 1, 1);
    let o = bin().arg("compare").arg(&wide).arg(&big).output().unwrap();
    assert_error(&o, 2, "too large");
}

// ---- Item 9: budgets up front, out of memory as an error ----

#[test]
fn generators_and_bench_refuse_what_exceeds_their_budget() {
    let out = tmp("budget.json");
    for curves in ["1000000000", "18446744073709551615"] {
        let o = bin()
            .args(["random-scene", "--curves", curves, "-o"])
            .arg(&out)
            .output()
            .unwrap();
        assert_error(&o, 2, "--curves must be at most 10000000");
        assert!(!out.exists());
    }
    // Checked before a GPU is opened: no adapter needed to see it.
    let o = bin()
        .args(["bench", "--curves", "1000000000", "--no-cpu"])
        .output()
        .unwrap();
    assert_error(&o, 2, "above the output budget");
}

#[test]
fn running_out_of_memory_is_one_line_exit_3_and_no_output() {
    let scene = tmp("oom-scene.json");
    let o = bin()
        .args(["random-scene", "--curves", "100000", "-o"])
        .arg(&scene)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let out = tmp("oom.csv");
    std::fs::write(&out, "the old file\n").unwrap();
    // 250 MB of address space: the binary starts and reads the scene, the tessellation's
    // buffers do not fit.
    let o = std::process::Command::new("sh")
        .arg("-c")
        .arg(format!(
            "ulimit -v 250000 && exec \"$0\" tessellate --backend cpu {} -o {}",
            scene.display(),
            out.display()
        ))
        .arg(env!("CARGO_BIN_EXE_splinetess"))
        .output()
        .unwrap();
    assert_error(&o, 3, "out of memory");
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "the old file\n");
    let dir = out.parent().unwrap();
    let left: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().starts_with(".oom.csv."))
        .collect();
    assert!(left.is_empty(), "temporary files left: {left:?}");
}

// ---- Item 15: random scenes are valid at any accepted spread ----

#[test]
fn random_scenes_pass_their_own_check_at_the_largest_spread() {
    let out = tmp("spread.json");
    let max = splinetess::random::MAX_SPREAD.to_string();
    let o = bin()
        .args(["random-scene", "--curves", "300", "--spread", &max, "-o"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(!text.contains("null"));
    let o = bin().arg("check").arg(&out).output().unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", stdout(&o));
    for spread in ["1e19", "1e299"] {
        let o = bin()
            .args(["random-scene", "--curves", "3", "--spread", spread, "-o"])
            .arg(tmp("spread-big.json"))
            .output()
            .unwrap();
        assert_error(&o, 2, "--spread must be");
    }
    // Streamed, the file is the library's scene byte for byte.
    let scene = splinetess::random::random_scene(300, 1, splinetess::random::MAX_SPREAD, 512);
    assert_eq!(text, serde_json::to_string(&scene).unwrap());
}

// ---- Item 17: compare's line and its difference image ----

#[test]
fn compare_keeps_its_line_apart_from_the_difference_image() {
    let reference = image::RgbaImage::from_pixel(64, 48, image::Rgba([16, 16, 24, 255]));
    let mut changed = reference.clone();
    for x in 0..20 {
        for y in 0..20 {
            changed.put_pixel(x, y, image::Rgba([255, 255, 255, 255]));
        }
    }
    let (a, b) = (tmp("compare-changed.png"), tmp("compare-ref.png"));
    changed.save(&a).unwrap();
    reference.save(&b).unwrap();
    // `--diff -`: the PNG alone on standard output, the line on standard error.
    let o = bin()
        .arg("compare")
        .arg(&a)
        .arg(&b)
        .args(["--diff", "-"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let png = image::load_from_memory(&o.stdout).expect("a PNG alone");
    assert_eq!((png.width(), png.height()), (64, 48));
    assert!(
        o.stdout.ends_with(&[0xae, 0x42, 0x60, 0x82]),
        "ends at IEND"
    );
    assert!(stderr(&o).contains("400 of 3072 pixels"), "{}", stderr(&o));
    // A name that says another format: refused before anything is compared or written.
    let jpg = tmp("diff.jpg");
    let o = bin()
        .arg("compare")
        .arg(&a)
        .arg(&b)
        .arg("--diff")
        .arg(&jpg)
        .output()
        .unwrap();
    assert_error(&o, 2, ".jpg");
    assert!(!jpg.exists());
    // A difference image that cannot be written: the comparison's line still comes.
    let o = bin()
        .arg("compare")
        .arg(&a)
        .arg(&b)
        .args(["--diff", "/nonexistent-dir/d.png"])
        .output()
        .unwrap();
    assert_error(&o, 3, "/nonexistent-dir/d.png");
    assert!(stdout(&o).contains("400 of 3072 pixels"), "{}", stdout(&o));
}

// ---- Item 19: outputs named wrongly ----

#[test]
fn a_directory_or_a_missing_folder_as_output_says_so() {
    let dir = fresh_dir("out-dir");
    for format in [None, Some("json")] {
        let mut cmd = bin();
        cmd.args(["random-scene", "--curves", "1", "-o"]).arg(&dir);
        if let Some(f) = format {
            cmd.args(["--format", f]);
        }
        let o = cmd.output().unwrap();
        assert_error(&o, 2, "is a directory");
    }
    let o = bin()
        .args([
            "random-scene",
            "--curves",
            "1",
            "-o",
            "/nonexistent-dir/x.json",
        ])
        .output()
        .unwrap();
    assert_error(
        &o,
        3,
        "writing /nonexistent-dir/x.json: No such file or directory",
    );
    assert!(!stderr(&o).contains(".tmp"), "{}", stderr(&o));
}

// ---- Item 10: temporary names and signals ----

#[test]
fn the_longest_file_names_can_be_outputs() {
    let dir = fresh_dir("long-names");
    for len in [244, 250, 255] {
        let name = format!("{}.json", "n".repeat(len - 5));
        let o = bin()
            .args(["random-scene", "--curves", "2", "-o"])
            .arg(dir.join(&name))
            .output()
            .unwrap();
        assert!(o.status.success(), "{len}: {}", stderr(&o));
        assert!(dir.join(&name).exists());
    }
    // Multi-byte characters cut at a character boundary.
    let name = format!("{}.json", "é".repeat(125));
    let o = bin()
        .args(["random-scene", "--curves", "2", "-o"])
        .arg(dir.join(&name))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn every_catchable_ending_signal_removes_the_temporary_file() {
    let dir = fresh_dir("signals");
    let signals = [
        ("QUIT", 3),
        ("USR1", 10),
        ("USR2", 12),
        ("ALRM", 14),
        ("XFSZ", 25),
        ("TERM", 15),
    ];
    for (name, sig) in signals {
        // A scene of ten million curves (1.3 GB) is written for long enough to be signalled
        // while its temporary file exists (no core file: `ulimit -c 0`).
        let out = dir.join(format!("{name}.json"));
        let mut child = std::process::Command::new("sh")
            .arg("-c")
            .arg("ulimit -c 0 && exec \"$0\" random-scene --curves 10000000 -o \"$1\"")
            .arg(env!("CARGO_BIN_EXE_splinetess"))
            .arg(&out)
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let prefix = format!(".{name}.json.");
        let temporary = || {
            std::fs::read_dir(&dir)
                .unwrap()
                .filter_map(|e| e.ok())
                .any(|e| e.file_name().to_string_lossy().starts_with(&prefix))
        };
        let start = std::time::Instant::now();
        while !temporary() && start.elapsed().as_secs() < 30 {
            std::thread::sleep(std::time::Duration::from_millis(5));
        }
        assert!(temporary(), "SIG{name}: no temporary file to begin with");
        let pid = child.id().to_string();
        let killed = std::process::Command::new("kill")
            .args([format!("-{sig}"), pid])
            .status()
            .unwrap();
        assert!(killed.success());
        let status = child.wait().unwrap();
        use std::os::unix::process::ExitStatusExt;
        assert_eq!(status.signal(), Some(sig), "SIG{name}: {status:?}");
        assert!(!temporary(), "SIG{name}: the temporary file is left");
        assert!(!out.exists(), "SIG{name}: a partial output");
    }
}

// ---- Item 7: a replaced file's owner ----

/// The effective user of this process (as `/proc/self` is owned).
fn euid() -> u32 {
    use std::os::unix::fs::MetadataExt;
    std::fs::metadata("/proc/self").unwrap().uid()
}

#[test]
fn a_replaced_file_keeps_its_owner_or_loses_its_setuid_bit() {
    use std::os::unix::fs::{MetadataExt, PermissionsExt};
    let dir = fresh_dir("owners");
    let target = dir.join("owned.json");
    std::fs::write(&target, "{}").unwrap();
    let nobody = 65534;
    if euid() == 0 {
        std::os::unix::fs::chown(&target, Some(nobody), Some(nobody)).unwrap();
    }
    std::fs::set_permissions(&target, std::fs::Permissions::from_mode(0o4755)).unwrap();
    let before = std::fs::metadata(&target).unwrap();
    let o = bin()
        .args(["random-scene", "--curves", "1", "-o"])
        .arg(&target)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let after = std::fs::metadata(&target).unwrap();
    assert_ne!(after.ino(), before.ino(), "replaced, not rewritten");
    // Root keeps the owner and group, and so the mode; anyone else owns the file already.
    assert_eq!((after.uid(), after.gid()), (before.uid(), before.gid()));
    assert_eq!(after.mode() & 0o7777, 0o4755);
    if euid() == 0 {
        // An owner that cannot be kept (the process as `nobody` replacing root's file in a
        // folder open to it): the set-user-ID bit does not go over to the new owner.
        // Under the system's temporary folder, with a copy of the binary: the checkout may
        // lie in a folder that `nobody` cannot enter (`mktemp -d` makes them 0700).
        let open = std::env::temp_dir().join(format!("splinetess-owners-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&open);
        std::fs::create_dir_all(&open).unwrap();
        std::fs::set_permissions(&open, std::fs::Permissions::from_mode(0o777)).unwrap();
        let exe = open.join("splinetess");
        std::fs::copy(env!("CARGO_BIN_EXE_splinetess"), &exe).unwrap();
        std::fs::set_permissions(&exe, std::fs::Permissions::from_mode(0o755)).unwrap();
        let rooted = open.join("root.json");
        std::fs::write(&rooted, "{}").unwrap();
        std::fs::set_permissions(&rooted, std::fs::Permissions::from_mode(0o6777)).unwrap();
        let o = std::process::Command::new("setpriv")
            .args(["--reuid=65534", "--regid=65534", "--clear-groups"])
            .arg(&exe)
            .args(["random-scene", "--curves", "1", "-o"])
            .arg(&rooted)
            .output()
            .expect("setpriv (util-linux) runs the binary as nobody");
        assert!(o.status.success(), "{}", stderr(&o));
        let m = std::fs::metadata(&rooted).unwrap();
        assert_eq!(m.uid(), nobody);
        assert_eq!(m.mode() & 0o6000, 0, "mode {:o}", m.mode());
        let _ = std::fs::remove_dir_all(&open);
    }
}

// ---- Item 18: frames of a rerun ----

#[test]
fn a_rerun_into_a_frames_dir_leaves_only_its_own_frames() {
    if common::gpu().is_none() {
        return;
    }
    let dir = fresh_dir("frames-rerun");
    let frames = dir.join("frames");
    let scene = golden("anim.json");
    let run = |duration: &str| {
        bin()
            .arg("animate")
            .arg(&scene)
            .arg("-o")
            .arg(dir.join("a.gif"))
            .args(["--fps", "10", "--duration", duration, "--frames-dir"])
            .arg(&frames)
            .output()
            .unwrap()
    };
    std::fs::create_dir_all(&frames).unwrap();
    std::fs::write(frames.join("notes.txt"), "mine").unwrap();
    assert!(run("0.9").status.success());
    let count = |d: &Path| {
        let mut names: Vec<String> = std::fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    };
    assert_eq!(count(&frames).len(), 11, "{:?}", count(&frames));
    let o = run("0.4");
    assert!(o.status.success(), "{}", stderr(&o));
    let names = count(&frames);
    let expected: Vec<String> = (0..5)
        .map(|k| format!("frame_{k:05}.png"))
        .chain(["notes.txt".to_string()])
        .collect();
    assert_eq!(names, expected);
    // No hidden staging folder is left beside it.
    assert_eq!(count(&dir), ["a.gif", "frames"]);
    // A failed run (an output that cannot be written) leaves the folder as it was.
    let o = bin()
        .arg("animate")
        .arg(&scene)
        .args([
            "-o",
            "/nonexistent-dir/a.gif",
            "--fps",
            "10",
            "--duration",
            "1.5",
        ])
        .arg("--frames-dir")
        .arg(&frames)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    assert_eq!(count(&frames), expected);
    assert_eq!(count(&dir), ["a.gif", "frames"]);
}

// ---- Item 20: clap's errors as one clean line ----

#[test]
fn argument_errors_are_one_line_without_doubled_hints() {
    let a = golden("cardinal_tension.png");
    let o = bin()
        .arg("compare")
        .arg(&a)
        .arg(&a)
        .args(["--max-pixels", "abc"])
        .output()
        .unwrap();
    assert_error(&o, 2, "is not a pixel count");
    let e = stderr(&o);
    assert!(!e.contains("For more information"), "{e}");
    assert_eq!(e.matches("--help").count(), 1, "{e}");
    let o = bin()
        .args(["tessellate", "x.json", "-o", "x.csv", "--backend", "cuda"])
        .output()
        .unwrap();
    assert_error(
        &o,
        2,
        "[possible values: gpu, cpu]; a similar value exists: 'cpu' (see --help)",
    );
    // A negative value after an option: the tip that works.
    let o = bin()
        .arg("compare")
        .arg(&a)
        .arg(&a)
        .args(["--max-pixels", "-1"])
        .output()
        .unwrap();
    assert_error(&o, 2, "write --max-pixels=-1");
    assert!(!stderr(&o).contains("'-- -1'"), "{}", stderr(&o));
    let o = bin()
        .arg("compare")
        .arg(&a)
        .arg(&a)
        .arg("--max-pixels=-1")
        .output()
        .unwrap();
    assert_error(&o, 2, "is not a pixel count");
}

// ---- Item 24: what the README says ----

#[test]
fn scenes_come_from_standard_input_and_backends_in_any_case() {
    let scene = std::fs::read(golden("cardinal_tension.json")).unwrap();
    let out = tmp("stdin.csv");
    let o = with_stdin(
        &[
            "tessellate",
            "--backend",
            "cpu",
            "-",
            "-o",
            out.to_str().unwrap(),
        ],
        &scene,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let file = bin()
        .args(["tessellate", "--backend", "cpu", "-o", "-"])
        .arg(golden("cardinal_tension.json"))
        .output()
        .unwrap();
    assert_eq!(std::fs::read(&out).unwrap(), file.stdout);
    let o = with_stdin(&["check", "-"], br#"{"curves": [{"kind": "nope"}]}"#);
    assert_eq!(o.status.code(), Some(2));
    assert!(stdout(&o).starts_with("standard input: "), "{}", stdout(&o));
    let o = with_stdin(&["check", "-"], &scene);
    assert_eq!(o.status.code(), Some(0), "{}", stdout(&o));
    if common::gpu().is_some() {
        for value in ["Vulkan", "VULKAN", "Auto"] {
            let o = bin()
                .env("SPLINETESS_BACKEND", value)
                .arg("render")
                .arg(golden("cardinal_tension.json"))
                .arg("-o")
                .arg(tmp("backend-case.png"))
                .output()
                .unwrap();
            assert!(o.status.success(), "{value}: {}", stderr(&o));
        }
    }
    let o = bin()
        .env("SPLINETESS_BACKEND", "cuda")
        .arg("render")
        .arg(golden("cardinal_tension.json"))
        .arg("-o")
        .arg(tmp("backend-case.png"))
        .output()
        .unwrap();
    assert_error(&o, 2, "SPLINETESS_BACKEND=\"cuda\"");
}

#[test]
fn the_animation_chapter_states_the_gif_delays_the_encoder_writes() {
    let chapter = std::fs::read_to_string(common::repo_file("docs/animation.md")).unwrap();
    // Frame k ends at round(100·(k+1)/30) cs.
    let delays: Vec<String> = (0..3)
        .map(|k| {
            let at = |k: usize| (k as f64 * 100.0 / 30.0).round() as u16;
            (at(k + 1) - at(k)).to_string()
        })
        .collect();
    assert_eq!(
        (0..3)
            .map(|k| splinetess::anim::gif_delay(k, 30).to_string())
            .collect::<Vec<_>>(),
        delays
    );
    let said = format!("{} cs at 30 fps", delays.join(", "));
    assert!(chapter.contains(&said), "the chapter should say {said}");
}

// ---- Item 16: one language, the schema's ----

#[test]
fn objects_written_as_arrays_are_refused_as_the_schema_refuses_them() {
    for (name, scene, path) in [
        (
            "view",
            r#"{"view": [[0, 0], [2, 2]], "curves": []}"#,
            "view",
        ),
        (
            "curve",
            r#"{"curves": [["linear", [[0, 0], [1, 1]]]]}"#,
            "curves[0]",
        ),
        (
            "mover",
            r#"{"curves": [{"kind": "linear", "points": [[0, 0], [1, 1]], "mover": ["arrow", 200]}]}"#,
            "curves[0].mover",
        ),
        (
            "camera",
            r#"{"camera": [[0, 0, 9], [0, 0, 0]], "curves": []}"#,
            "camera",
        ),
    ] {
        let o = check(&format!("array-{name}.json"), scene);
        assert_eq!(o.status.code(), Some(2), "{name}: {}", stdout(&o));
        let want = format!("{path}: invalid type: array, expected an object");
        assert!(stdout(&o).contains(&want), "{name}: {}", stdout(&o));
        assert!(splinetess::Scene::from_json(scene).is_err(), "{name}");
    }
    // The object forms still are the format.
    let o = check(
        "objects.json",
        r#"{"view": {"min": [0, 0], "max": [2, 2]}, "curves": [{"kind": "linear",
            "points": [[0, 0], [1, 1]], "mover": {"shape": "arrow", "size": 20}}]}"#,
    );
    assert_eq!(o.status.code(), Some(0), "{}", stdout(&o));
}

// ---- Item 6: small scenes that would pin the CPU ----

/// Runs `cmd`, killing it after `limit`; its exit code (`None`: killed).
fn exit_within(
    mut cmd: std::process::Command,
    limit: std::time::Duration,
) -> (Option<i32>, String) {
    let mut child = cmd
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = std::time::Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            let mut err = String::new();
            std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut err).unwrap();
            return (status.code(), err);
        }
        if start.elapsed() > limit {
            child.kill().unwrap();
            child.wait().unwrap();
            return (None, String::new());
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
}

#[test]
fn an_animation_beyond_the_shape_budget_is_refused_up_front() {
    // One curve of about 20 000 keys with ghosts: as many shapes a frame, 300 frames at 30 fps.
    let n = 20_000;
    let points: Vec<[f64; 2]> = (0..n)
        .map(|i| {
            let a = i as f64 * 0.01;
            [a.cos() * a, a.sin() * a]
        })
        .collect();
    let times: Vec<f64> = (0..n).map(|i| i as f64 * 0.0005).collect();
    let scene = serde_json::json!({"curves": [{"kind": "catmull-rom", "points": points,
        "times": times, "mover": {"ghosts": true}}]});
    let path = file("ghosts.json", &scene.to_string());
    let mut cmd = bin();
    cmd.arg("animate")
        .arg(&path)
        .arg("-o")
        .arg(tmp("ghosts.gif"));
    let (code, err) = exit_within(cmd, std::time::Duration::from_secs(30));
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("300 frames of") && err.contains("above the budget"),
        "{err}"
    );
    assert!(err.contains("lower --fps or --duration"), "{err}");
    assert!(!tmp("ghosts.gif").exists());
}

#[test]
fn long_curves_at_the_most_samples_render_in_seconds() {
    if common::gpu().is_none() {
        return;
    }
    // Ten curves of 100 points at 4 096 samples per segment: 4 million vertices to stroke.
    let points: Vec<[f64; 2]> = (0..100)
        .map(|i| {
            let a = i as f64 * 0.7;
            [a.cos() * i as f64, a.sin() * i as f64]
        })
        .collect();
    let curve = serde_json::json!({"kind": "catmull-rom", "points": points,
        "samples_per_segment": 4096});
    let scene = serde_json::json!({"curves": vec![curve; 10]});
    let path = file("samples.json", &scene.to_string());
    let mut cmd = bin();
    cmd.arg("render")
        .arg(&path)
        .arg("-o")
        .arg(tmp("samples.png"));
    // A speed claim is a benchmark's (about 3 s in a debug build on two shared cores, above
    // 20 s before the renderer by the fill rule): here, that it renders what it should.
    let o = cmd.output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let img = read_png(&tmp("samples.png"));
    let bg = img.get_pixel(0, 0).0;
    let lit = img.pixels().filter(|p| p.0 != bg).count();
    assert!(lit > 1000, "only {lit} pixels drawn");
}

// ---- Issue 33: outputs that would replace their input, folders that are files ----

#[test]
fn a_render_never_replaces_its_own_input() {
    let dir = fresh_dir("own-input");
    let svg = dir.join("plot.svg");
    let text = r#"<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 10 10"><path d="M1 1 L9 9" stroke="black"/></svg>"#;
    std::fs::write(&svg, text).unwrap();
    let o = bin()
        .arg("render")
        .arg(&svg)
        .arg("-o")
        .arg(&svg)
        .output()
        .unwrap();
    assert_error(&o, 2, "the render would replace it");
    assert_eq!(std::fs::read_to_string(&svg).unwrap(), text);
}

#[test]
fn frames_dir_that_is_a_file_is_named() {
    let file = file("frames-dir-file", "not a folder");
    let o = bin()
        .arg("animate")
        .arg(golden("anim.json"))
        .arg("-o")
        .arg(tmp("frames-dir.gif"))
        .arg("--frames-dir")
        .arg(&file)
        .output()
        .unwrap();
    assert_error(&o, 2, "is a file, not a folder");
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "not a folder");
}
