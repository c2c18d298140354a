//! Outputs never destroy what they replace: symlinks, FIFOs, devices, standard output, signals,
//! and big images read back in bands. Each test works in its own temporary directory.

use crate::common;

use common::{bin, fresh_dir, golden, stderr};

use std::io::Read;
use std::os::unix::fs::{FileTypeExt, MetadataExt, PermissionsExt};
use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// `tessellate --backend cpu` of a golden scene into `out` (no GPU needed).
fn tessellate(out: &Path) -> Output {
    bin()
        .args(["tessellate", "--backend", "cpu"])
        .arg(golden("cardinal_tension.json"))
        .arg("-o")
        .arg(out)
        .output()
        .unwrap()
}

/// The CSV bytes written to a plain new file.
fn reference_csv(d: &Path) -> Vec<u8> {
    let plain = d.join("plain.csv");
    let o = tessellate(&plain);
    assert!(o.status.success(), "{}", stderr(&o));
    let bytes = std::fs::read(&plain).unwrap();
    assert!(bytes.starts_with(b"curve,vertex,t,x,y,z,"));
    bytes
}

fn run(cmd: &str, args: &[&str]) {
    let s = Command::new(cmd).args(args).status().unwrap();
    assert!(s.success(), "{cmd} {args:?}");
}

/// Files of `d` whose names start with `prefix` (the hidden temporary files).
fn leftovers(d: &Path, prefix: &str) -> Vec<String> {
    std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .filter(|n| n.starts_with(prefix))
        .collect()
}

#[test]
fn a_symlink_is_kept_and_its_target_replaced() {
    let d = fresh_dir("symlink");
    let expected = reference_csv(&d);
    std::fs::create_dir(d.join("sub")).unwrap();
    std::fs::write(d.join("real.csv"), "old").unwrap();
    std::fs::set_permissions(d.join("real.csv"), std::fs::Permissions::from_mode(0o640)).unwrap();
    // A relative link in another directory: resolved against the link's own directory.
    std::os::unix::fs::symlink("../real.csv", d.join("sub/link.csv")).unwrap();
    let o = tessellate(&d.join("sub/link.csv"));
    assert!(o.status.success(), "{}", stderr(&o));
    let link = std::fs::symlink_metadata(d.join("sub/link.csv")).unwrap();
    assert!(link.file_type().is_symlink());
    assert_eq!(
        std::fs::read_link(d.join("sub/link.csv")).unwrap(),
        Path::new("../real.csv")
    );
    assert_eq!(std::fs::read(d.join("real.csv")).unwrap(), expected);
    // The replaced file keeps its mode; no temporary file is left in either directory.
    let mode = std::fs::metadata(d.join("real.csv")).unwrap().mode() & 0o777;
    assert_eq!(mode, 0o640);
    assert!(leftovers(&d, ".real.csv.").is_empty());
    assert!(leftovers(&d.join("sub"), ".").is_empty());

    // A dangling link: its target is created.
    std::os::unix::fs::symlink("new.csv", d.join("dangling.csv")).unwrap();
    let o = tessellate(&d.join("dangling.csv"));
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(std::fs::symlink_metadata(d.join("dangling.csv"))
        .unwrap()
        .file_type()
        .is_symlink());
    assert_eq!(std::fs::read(d.join("new.csv")).unwrap(), expected);
}

/// A thread that reads the FIFO `path` to its end.
fn read_fifo(path: &Path) -> std::thread::JoinHandle<Vec<u8>> {
    let path = path.to_path_buf();
    std::thread::spawn(move || {
        let mut got = Vec::new();
        std::fs::File::open(&path)
            .unwrap()
            .read_to_end(&mut got)
            .unwrap();
        got
    })
}

/// Fails the test when the run failed, first opening the FIFO for writing so its reader ends
/// instead of waiting forever.
fn unblock_on_failure(o: &Output, fifo: &Path) {
    if !o.status.success() {
        drop(std::fs::OpenOptions::new().write(true).open(fifo));
        panic!("{}", stderr(o));
    }
}

#[test]
fn a_fifo_with_a_reader_receives_the_exact_bytes() {
    let d = fresh_dir("fifo");
    let expected = reference_csv(&d);
    let fifo = d.join("pipe.csv");
    run("mkfifo", &[fifo.to_str().unwrap()]);
    let reader = read_fifo(&fifo);
    let o = tessellate(&fifo);
    unblock_on_failure(&o, &fifo);
    assert_eq!(reader.join().unwrap(), expected);
    assert!(std::fs::symlink_metadata(&fifo)
        .unwrap()
        .file_type()
        .is_fifo());
    // The FIFO's name has no say in the format: `--format` decides (default csv).
    let fifo2 = d.join("pipe");
    run("mkfifo", &[fifo2.to_str().unwrap()]);
    let reader = read_fifo(&fifo2);
    let o = tessellate(&fifo2);
    unblock_on_failure(&o, &fifo2);
    assert_eq!(reader.join().unwrap(), expected);
}

fn is_root() -> bool {
    std::fs::metadata("/proc/self").is_ok_and(|m| m.uid() == 0)
}

#[test]
fn a_full_device_stays_a_device_and_the_run_exits_3() {
    if !is_root() {
        assert!(
            std::env::var_os("CI").is_none(),
            "CI runs as root: mknod must work there"
        );
        eprintln!("\n*** SKIPPING: mknod needs root ***\n");
        return;
    }
    let d = fresh_dir("device");
    let full = d.join("full");
    // A private node of /dev/full's kind (character device 1, 7), never the real one.
    run("mknod", &[full.to_str().unwrap(), "c", "1", "7"]);
    let o = tessellate(&full);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    let e = stderr(&o);
    let lines: Vec<&str> = e.lines().collect();
    assert_eq!(lines.len(), 1, "{e}");
    assert!(lines[0].starts_with("splinetess: error: writing "), "{e}");
    assert!(lines[0].contains("No space left on device"), "{e}");
    let m = std::fs::symlink_metadata(&full).unwrap();
    assert!(m.file_type().is_char_device());
    assert_eq!(m.rdev(), std::fs::metadata("/dev/full").unwrap().rdev());
    assert_eq!(leftovers(&d, ".full"), Vec::<String>::new());
}

#[test]
fn stdout_gets_the_same_bytes_as_a_file_and_nothing_else() {
    let d = fresh_dir("stdout");
    let expected = reference_csv(&d);
    let o = tessellate(Path::new("-"));
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(o.stdout, expected);
    assert!(!d.join("-").exists() && !Path::new("-").exists());

    // A reader that goes away: EPIPE is an error, one line, exit 3.
    let scene = d.join("many.json");
    let o = bin()
        .args(["random-scene", "--curves", "300", "-o"])
        .arg(&scene)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let mut child = bin()
        .args(["tessellate", "--backend", "cpu", "-o", "-"])
        .arg(&scene)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = [0u8; 16];
    child.stdout.take().unwrap().read_exact(&mut first).unwrap();
    // The pipe's read end is closed here.
    let o = child.wait_with_output().unwrap();
    assert_eq!(&first, b"curve,vertex,t,x");
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    let e = stderr(&o);
    assert_eq!(e.lines().count(), 1, "{e}");
    assert!(
        e.starts_with("splinetess: error: writing standard output: Broken pipe"),
        "{e}"
    );
}

#[test]
fn a_rendered_png_on_stdout_equals_the_file() {
    if common::gpu().is_none() {
        return;
    }
    let d = fresh_dir("stdout_png");
    let file = d.join("demo.png");
    let o = bin().args(["render", "-o"]).arg(&file).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let o = bin().args(["render", "-o", "-"]).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(o.stdout, std::fs::read(&file).unwrap());
    assert!(o.stdout.starts_with(b"\x89PNG\r\n\x1a\n"));
}

/// `random-scene` of 150 000 curves: about a second of JSON writing, long enough to interrupt.
fn start_big_random_scene(out: &Path) -> std::process::Child {
    bin()
        .args(["random-scene", "--curves", "150000", "-o"])
        .arg(out)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// Waits until a hidden temporary file named after `name` appears in `d`.
fn wait_for_temporary(d: &Path, name: &str, child: &mut std::process::Child) -> String {
    let prefix = format!(".{name}.");
    let start = Instant::now();
    loop {
        if let Some(t) = leftovers(d, &prefix).pop() {
            return t;
        }
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run ended before its temporary file was seen"
        );
        assert!(start.elapsed() < Duration::from_secs(60));
        std::thread::sleep(Duration::from_millis(1));
    }
}

#[test]
fn a_killed_run_leaves_the_old_file_intact() {
    use std::os::unix::process::ExitStatusExt;
    let d = fresh_dir("killed");
    let out = d.join("scene.json");
    std::fs::write(&out, "precious").unwrap();

    // SIGKILL: nothing can clean up, but the old file is untouched and the leftover says whose it is.
    let mut child = start_big_random_scene(&out);
    let tmp = wait_for_temporary(&d, "scene.json", &mut child);
    child.kill().unwrap();
    let status = child.wait().unwrap();
    assert_eq!(status.signal(), Some(9));
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "precious");
    assert!(
        tmp.starts_with(".scene.json.") && tmp.ends_with(".tmp"),
        "{tmp}"
    );
    std::fs::remove_file(d.join(&tmp)).unwrap();

    // SIGTERM: the temporary file is removed and the process ends by the signal.
    let mut child = start_big_random_scene(&out);
    wait_for_temporary(&d, "scene.json", &mut child);
    run("kill", &["-TERM", &child.id().to_string()]);
    let status = child.wait().unwrap();
    assert_eq!(status.signal(), Some(15), "{status:?}");
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "precious");
    assert_eq!(leftovers(&d, "."), Vec::<String>::new());

    // Uninterrupted, the same run replaces the file with a complete scene.
    let o = start_big_random_scene(&out).wait_with_output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&out).unwrap();
    let scene = splinetess::Scene::from_json(&text).unwrap();
    assert_eq!(scene.curves.len(), 150_000);
}

/// `tessellate --backend cpu` streams its file chunk by chunk: killed while writing, it leaves
/// the old file as it was; left alone, it replaces it with the whole file.
#[test]
fn a_killed_streaming_tessellate_leaves_the_old_file_intact() {
    let d = fresh_dir("killed-tessellate");
    let scene = d.join("big.json");
    let o = bin()
        .args(["random-scene", "--curves", "60000", "-o"])
        .arg(&scene)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let out = d.join("v.csv");
    std::fs::write(&out, "precious").unwrap();
    let start = || {
        bin()
            .args(["tessellate", "--backend", "cpu"])
            .arg(&scene)
            .arg("-o")
            .arg(&out)
            .stderr(Stdio::piped())
            .spawn()
            .unwrap()
    };
    let mut child = start();
    let tmp = wait_for_temporary(&d, "v.csv", &mut child);
    child.kill().unwrap();
    child.wait().unwrap();
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "precious");
    std::fs::remove_file(d.join(&tmp)).unwrap();
    let o = start().wait_with_output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.starts_with("curve,vertex,t,x,y,z,"), "{}", &text[..40]);
    assert!(text.lines().count() > 1_000_000);
    assert_eq!(leftovers(&d, "."), Vec::<String>::new());
}

#[test]
fn outputs_are_chosen_by_extension_and_unknown_ones_refused() {
    let d = fresh_dir("extensions");
    for (name, needle) in [
        ("x.jpg", "unknown output extension `.jpg`"),
        ("noext", "no extension to tell the format by"),
    ] {
        let out = d.join(name);
        let o = bin().args(["render", "-o"]).arg(&out).output().unwrap();
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        let e = stderr(&o);
        assert_eq!(e.lines().count(), 1, "{e}");
        assert!(
            e.starts_with("splinetess: error: ") && e.contains(needle),
            "{e}"
        );
        assert!(!out.exists());
    }
    let o = tessellate(&d.join("v.png"));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("unknown output extension `.png`"));
    let o = bin()
        .args(["tessellate", "--backend", "cpu", "--format", "npy"])
        .arg(golden("cardinal_tension.json"))
        .arg("-o")
        .arg(d.join("v.csv"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--format npy contradicts the extension"));
    // `--format` names the format of a file without a known extension.
    let o = bin()
        .args(["tessellate", "--backend", "cpu", "--format", "csv"])
        .arg(golden("cardinal_tension.json"))
        .arg("-o")
        .arg(d.join("vertices.txt"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        std::fs::read(d.join("vertices.txt")).unwrap(),
        reference_csv(&d)
    );
}

#[test]
fn a_big_image_is_read_back_in_bands_without_seams() {
    if common::gpu().is_none() {
        return;
    }
    // 8192 px wide: 32 KiB a row, so the 32 MiB bands hold 1024 rows and 1100 rows take two.
    let (w, h) = (8192u32, 1100u32);
    let d = fresh_dir("bands");
    let scene = d.join("diagonal.json");
    std::fs::write(
        &scene,
        format!(
            r##"{{"width": {w}, "height": {h}, "background": "#000000",
                "view": {{"min": [0, 0], "max": [{w}, {h}]}},
                "curves": [{{"kind": "linear", "points": [[0, 0], [{w}, {h}]],
                             "color": "#ffffff", "width": 6}}]}}"##
        ),
    )
    .unwrap();
    let out = d.join("diagonal.png");
    let o = bin()
        .arg("render")
        .arg(&scene)
        .arg("-o")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let img = common::read_png(&out);
    assert_eq!(img.dimensions(), (w, h));
    // Each row's lit pixels are centred on the diagonal: a band copied to the wrong rows, or a
    // row with its padding left in, moves the centre by far more than a pixel.
    let slope = w as f64 / h as f64;
    for y in 20..h - 20 {
        let (mut sum, mut weight) = (0.0, 0.0);
        for x in 0..w {
            let v = img.get_pixel(x, y).0[0] as f64;
            sum += v * (x as f64 + 0.5);
            weight += v;
        }
        assert!(weight > 0.0, "row {y} is empty");
        let centre = sum / weight;
        // The view's y axis points up: row y is at scene y = h − y − 0.5.
        let expected = (h as f64 - y as f64 - 0.5) * slope;
        assert!(
            (centre - expected).abs() < 1.0,
            "row {y}: centre {centre}, expected {expected}"
        );
    }
}
