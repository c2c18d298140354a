//! Shared test helpers: the binary, temporary files, goldens, one-line errors, scenes, image
//! decoding and comparison, one GPU per process, random curves, tests run alone, and the
//! counting allocator ([`alloc`]).
#![allow(dead_code)]

pub mod alloc;

use image::{AnimationDecoder, Frame, RgbaImage};
use splinetess::kind::{Ends, KindName};
use splinetess::random::{random_curve, Rng};
use splinetess::scene::Curve;
use splinetess::{Gpu, Scene, ValidScene};
use std::ffi::OsStr;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

// ---- The binary ----

/// The `splinetess` binary of this build.
pub fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_splinetess"))
}

/// Runs the binary with `args` and waits for its output.
pub fn run<S: AsRef<OsStr>>(args: impl IntoIterator<Item = S>) -> Output {
    bin().args(args).output().unwrap()
}

/// Runs `COMMAND INPUT -o OUTPUT` and asserts that it succeeds.
pub fn run_to(command: &str, input: &Path, output: &Path) {
    let o = run([
        command.as_ref(),
        input.as_os_str(),
        "-o".as_ref(),
        output.as_os_str(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
}

/// The scene `splinetess import FILE FLAGS…` writes (asserting that it succeeds).
pub fn import(file: &Path, flags: &[&str]) -> Scene {
    let mut args = vec!["import".to_string(), file.display().to_string()];
    args.extend(flags.iter().map(|s| s.to_string()));
    let o = run(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    Scene::from_json(&stdout(&o)).unwrap()
}

/// A command's standard output as text.
pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).to_string()
}

/// A command's standard error as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).to_string()
}

/// Whether a line of standard error is a driver's, not ours (Mesa's `XDG_RUNTIME_DIR` warning).
fn is_driver_line(line: &str) -> bool {
    line.contains("XDG_RUNTIME_DIR")
}

/// A command's standard error without the drivers' lines, its lines joined by `\n`.
pub fn stderr_clean(o: &Output) -> String {
    stderr(o)
        .lines()
        .filter(|l| !is_driver_line(l))
        .collect::<Vec<_>>()
        .join("\n")
}

/// Asserts exit `code` and a single `splinetess: error:` line containing `needle`.
pub fn assert_error(o: &Output, code: i32, needle: &str) {
    let e = stderr(o);
    assert_eq!(o.status.code(), Some(code), "stderr: {e}");
    let lines: Vec<&str> = e.lines().filter(|l| !is_driver_line(l)).collect();
    assert_eq!(lines.len(), 1, "expected one line, got: {e}");
    assert!(lines[0].starts_with("splinetess: error: "), "{e}");
    assert!(lines[0].contains(needle), "{e}");
}

/// The `splinetess: error:` lines of standard error (drivers may print their own lines).
pub fn error_lines(o: &Output) -> Vec<String> {
    stderr(o)
        .lines()
        .filter(|l| l.starts_with("splinetess: error:"))
        .map(str::to_string)
        .collect()
}

// ---- Files ----

/// The calling test file's own folder of the target's temporary directory, `target/tmp/NAME/`
/// (NAME: the file's, e.g. `golden` for `render/golden.rs`; the caller's by `#[track_caller]`,
/// so that tests of other files, in the same process, use the same names safely), created.
#[track_caller]
pub fn tmp_dir() -> PathBuf {
    let file = Path::new(std::panic::Location::caller().file());
    let name = file.file_stem().unwrap();
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// `name` in the calling test file's temporary folder ([`tmp_dir`]).
#[track_caller]
pub fn tmp(name: &str) -> PathBuf {
    tmp_dir().join(name)
}

/// `text` written to `name` in the calling test file's temporary folder ([`tmp`]).
#[track_caller]
pub fn write(name: &str, text: impl AsRef<[u8]>) -> PathBuf {
    let p = tmp(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// A fresh, empty folder `name` in the calling test file's temporary folder: one test's own.
#[track_caller]
pub fn fresh_dir(name: &str) -> PathBuf {
    let d = tmp(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A file of the repository, by its path from the root.
pub fn repo_file(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

/// A file of `golden/`.
pub fn golden(name: &str) -> PathBuf {
    repo_file("golden").join(name)
}

/// Every scene (`.json`) of `golden/`, sorted.
pub fn golden_scenes() -> Vec<PathBuf> {
    files_with("golden", "json")
}

/// The files of the repository's folder `dir` with extension `ext`, sorted.
pub fn files_with(dir: &str, ext: &str) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(repo_file(dir))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == ext))
        .collect();
    v.sort();
    v
}

// ---- Scenes ----

/// A scene from its JSON text, validated.
pub fn scene(json: &str) -> ValidScene {
    Scene::from_json(json).unwrap().validate().unwrap()
}

/// A scene file, read and validated.
pub fn load(path: &Path) -> ValidScene {
    scene(&std::fs::read_to_string(path).unwrap())
}

/// A scene's background as an 8-bit pixel.
pub fn background(scene: &ValidScene) -> [u8; 4] {
    scene.background.map(|c| (c * 255.0).round() as u8)
}

// ---- Images ----

/// An image file (a PNG) decoded as RGBA.
pub fn read_png(path: &Path) -> RgbaImage {
    image::open(path).unwrap().to_rgba8()
}

/// Every frame of a GIF.
pub fn gif_frames(bytes: &[u8]) -> Vec<Frame> {
    let decoder = image::codecs::gif::GifDecoder::new(std::io::Cursor::new(bytes)).unwrap();
    decoder.into_frames().collect::<Result<_, _>>().unwrap()
}

/// Every frame of an APNG.
pub fn apng_frames(bytes: &[u8]) -> Vec<Frame> {
    let decoder = image::codecs::png::PngDecoder::new(std::io::Cursor::new(bytes)).unwrap();
    decoder
        .apng()
        .unwrap()
        .into_frames()
        .collect::<Result<_, _>>()
        .unwrap()
}

/// A 64 × 64 picture of one horizontal 1-px line at pixel row `row` (as a file).
#[track_caller]
pub fn line_image(name: &str, row: u32) -> PathBuf {
    let mut img = image::RgbaImage::from_pixel(64, 64, image::Rgba([16, 16, 24, 255]));
    for x in 4..60 {
        img.put_pixel(x, row, image::Rgba([255, 136, 0, 255]));
    }
    let path = tmp(name);
    img.save(&path).unwrap();
    path
}

/// How many pixels differ from the background `bg`.
pub fn lit(img: &RgbaImage, bg: [u8; 4]) -> usize {
    img.pixels().filter(|p| p.0 != bg).count()
}

/// Pixels whose channels differ by more than 16/255: the golden rule, computed here on its own.
pub fn pixels_over(a: &RgbaImage, b: &RgbaImage) -> Vec<(u32, u32)> {
    a.enumerate_pixels()
        .filter(|(x, y, p)| {
            let q = b.get_pixel(*x, *y);
            p.0.iter().zip(q.0).any(|(u, v)| u.abs_diff(v) > 16)
        })
        .map(|(x, y, _)| (x, y))
        .collect()
}

/// The golden rule of `render/golden.rs`: pixels of `actual` with a channel more than 16/255
/// from `expected`'s, at most 0.2 % of `expected`'s pixels that differ from the `background`.
/// Returns (pixels over, allowed).
pub fn golden_rule(
    actual: &RgbaImage,
    expected: &RgbaImage,
    background: [u8; 4],
) -> (usize, usize) {
    let over = actual
        .pixels()
        .zip(expected.pixels())
        .filter(|(p, q)| p.0.iter().zip(q.0).any(|(u, v)| u.abs_diff(v) > 16))
        .count();
    let lit = lit(expected, background);
    (over, (lit as f64 * 0.002).ceil() as usize)
}

/// `img` box-filtered down `n` times (the mean of each `n × n` block).
pub fn shrink(img: &RgbaImage, n: u32) -> RgbaImage {
    RgbaImage::from_fn(img.width() / n, img.height() / n, |x, y| {
        let mut sum = [0u32; 4];
        for dy in 0..n {
            for dx in 0..n {
                let p = img.get_pixel(x * n + dx, y * n + dy);
                for (s, v) in sum.iter_mut().zip(p.0) {
                    *s += u32::from(v);
                }
            }
        }
        image::Rgba(sum.map(|s| ((s + n * n / 2) / (n * n)) as u8))
    })
}

/// The mean over `a`'s pixels of the largest colour-channel difference from `b`, in 1/255.
pub fn mean_error(a: &RgbaImage, b: &RgbaImage) -> f64 {
    let err: u64 = a
        .pixels()
        .zip(b.pixels())
        .map(|(p, q)| {
            (0..3)
                .map(|i| p.0[i].abs_diff(q.0[i]) as u64)
                .max()
                .unwrap()
        })
        .sum();
    err as f64 / (a.width() * a.height()) as f64
}

// ---- The GPU and random curves ----

/// The process's GPU, shared by its tests. Without an adapter: a panic when `CI` is set (GPU
/// tests must run there), otherwise a loud skip.
pub fn gpu() -> Option<&'static Gpu> {
    static GPU: OnceLock<Option<Gpu>> = OnceLock::new();
    GPU.get_or_init(|| match Gpu::new() {
        Ok(g) => {
            eprintln!("GPU tests on {}", g.describe());
            Some(g)
        }
        Err(e) if std::env::var_os("CI").is_some() => {
            panic!("CI is set but no GPU adapter was found: {e}")
        }
        Err(e) => {
            eprintln!("\n*** SKIPPING GPU TEST: {e} ***\n");
            None
        }
    })
    .as_ref()
}

/// A device of its own on `adapter` with `features` and `limits`.
pub fn request_device(
    adapter: &wgpu::Adapter,
    features: wgpu::Features,
    limits: wgpu::Limits,
) -> (wgpu::Device, wgpu::Queue) {
    pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
        required_features: features,
        required_limits: limits,
        ..Default::default()
    }))
    .unwrap()
}

/// The test GPU (Vulkan, `name` "gpu") and, when present, the GL backend too ("gl").
pub fn gpus() -> Vec<(&'static str, &'static Gpu)> {
    static GL: OnceLock<Option<Gpu>> = OnceLock::new();
    let mut v = Vec::new();
    if let Some(g) = gpu() {
        v.push(("gpu", g));
    }
    if let Some(g) = GL.get_or_init(|| Gpu::with_backends(&[wgpu::Backends::GL]).ok()) {
        v.push(("gl", g));
    }
    v
}

/// [`gpus`] for one test at a time: wgpu's GL backend times out (and panics) when a thread
/// waits more than 6 s for the one GL context, which a loaded machine's long GL call can
/// exceed; tests that use the GL backend hold this guard while they do.
pub fn serial_gpus() -> (
    std::sync::MutexGuard<'static, ()>,
    Vec<(&'static str, &'static Gpu)>,
) {
    static GL_USERS: std::sync::Mutex<()> = std::sync::Mutex::new(());
    let guard = GL_USERS.lock().unwrap_or_else(|e| e.into_inner());
    (guard, gpus())
}

/// A random valid curve of `kind` with `ends` (points in [-50, 50]²).
pub fn curve_with(rng: &mut Rng, kind: KindName, ends: Ends) -> Curve {
    loop {
        let mut spec = random_curve(rng, kind, [0.0, 0.0], 50.0);
        if spec.ends == Some(ends) && spec.times.is_none() {
            spec.points
                .iter_mut()
                .for_each(|p| p.iter_mut().for_each(|x| *x += rng.range(-0.05, 0.05)));
            return spec.validate(0).expect("random curves are valid");
        }
    }
}

/// Every (kind, ends) pair the kind supports.
pub fn kind_ends() -> Vec<(KindName, Ends)> {
    KindName::ALL
        .into_iter()
        .flat_map(|k| k.ends().iter().map(move |e| (k, *e)))
        .collect()
}

/// Samples per segment of a uniformly sampled curve.
pub fn samples(c: &Curve) -> usize {
    match c.sampling {
        splinetess::scene::Sampling::PerSegment(s) => s as usize,
        other => panic!("not uniform: {other:?}"),
    }
}

/// A `.npy` file read back by hand: the header's dictionary text and the raw records.
pub struct Npy {
    /// The header's dictionary, as written.
    pub dict: String,
    /// The records.
    pub data: Vec<u8>,
}

pub fn read_npy(path: &Path) -> Npy {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(&bytes[..8], b"\x93NUMPY\x01\x00", "magic and version 1.0");
    let len = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
    assert_eq!((10 + len) % 64, 0, "header padded to 64 bytes");
    let dict = std::str::from_utf8(&bytes[10..10 + len])
        .unwrap()
        .to_string();
    assert!(dict.ends_with('\n'));
    Npy {
        dict,
        data: bytes[10 + len..].to_vec(),
    }
}

/// A scene of `curves` random curves (`splinetess random-scene`) written to `name` in the
/// calling test file's folder.
#[track_caller]
pub fn random_scene_file(name: &str, curves: usize, seed: u64) -> PathBuf {
    let scene = tmp(name);
    let o = run([
        "random-scene".to_string(),
        "--curves".into(),
        curves.to_string(),
        "--seed".into(),
        seed.to_string(),
        "-o".into(),
        scene.display().to_string(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    scene
}

/// The tessellation backends this machine can run: `cpu`, and `gpu` where there is an adapter.
pub fn backends() -> Vec<&'static str> {
    let mut backends = vec!["cpu"];
    if gpu().is_some() {
        backends.push("gpu");
    }
    backends
}

// ---- Files of other formats ----

/// A GLB of `json` (its JSON chunk) and `bin` (its binary chunk), each padded to 4 bytes.
pub fn glb(json: &str, bin: &[u8]) -> Vec<u8> {
    let mut j = json.as_bytes().to_vec();
    while !j.len().is_multiple_of(4) {
        j.push(b' ');
    }
    let mut b = bin.to_vec();
    while !b.len().is_multiple_of(4) {
        b.push(0);
    }
    let total = 12 + 8 + j.len() + 8 + b.len();
    let mut out = Vec::new();
    out.extend(b"glTF");
    out.extend(2u32.to_le_bytes());
    out.extend((total as u32).to_le_bytes());
    out.extend((j.len() as u32).to_le_bytes());
    out.extend(b"JSON");
    out.extend(j);
    out.extend((b.len() as u32).to_le_bytes());
    out.extend(b"BIN\0");
    out.extend(b);
    out
}

/// The binary with `args` and `input` on standard input, run to its end.
pub fn with_stdin(args: &[&str], input: &[u8]) -> Output {
    use std::io::Write;
    use std::process::Stdio;
    let mut child = bin()
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // A child that refuses its input may exit before reading it: a broken pipe, not a failure.
    match child.stdin.take().unwrap().write_all(input) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => {}
        written => written.unwrap(),
    }
    child.wait_with_output().unwrap()
}

/// Runs `command` to its end, or fails the test if it is still running after `seconds` (a
/// hang guard, far above the time the work takes: a FIFO read for ever, a quadratic walk).
pub fn bounded(command: &mut Command, seconds: u64) -> Output {
    use std::io::Read;
    use std::process::Stdio;
    let mut child = command
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Read both pipes while waiting: a child blocked on a full pipe would look hung.
    let drain = |mut pipe: Box<dyn Read + Send>| {
        std::thread::spawn(move || {
            let mut bytes = Vec::new();
            pipe.read_to_end(&mut bytes).unwrap();
            bytes
        })
    };
    let out = drain(Box::new(child.stdout.take().unwrap()));
    let err = drain(Box::new(child.stderr.take().unwrap()));
    let start = std::time::Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if start.elapsed().as_secs() >= seconds {
            let _ = child.kill();
            let _ = child.wait();
            panic!("{command:?} still ran after {seconds} s");
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    };
    Output {
        status,
        stdout: out.join().unwrap(),
        stderr: err.join().unwrap(),
    }
}

// ---- Tests that need the process to themselves ----

/// Set in a process that runs one test alone ([`alone`]).
const ALONE: &str = "SPLINETESS_TEST_ALONE";

/// Whether this process runs one test alone ([`alone`]).
pub fn is_alone() -> bool {
    std::env::var_os(ALONE).is_some()
}

/// Whether the test `name` of `module` (its `module_path!()`) runs its body here: in a process
/// of its own, true; beside other tests, this call runs the test binary again for that test
/// alone on one thread, asserts that it passed, and returns false. For what is process-wide:
/// the allocator's count over every thread, wgpu's counters of live buffers, GL devices.
pub fn alone(module: &str, name: &str) -> bool {
    if is_alone() {
        return true;
    }
    // Test names are module paths without the crate's name.
    let test = match module.split_once("::") {
        Some((_, path)) => format!("{path}::{name}"),
        None => name.to_string(),
    };
    let o = Command::new(std::env::current_exe().unwrap())
        .args([test.as_str(), "--exact", "--test-threads=1"])
        .env(ALONE, "1")
        .output()
        .unwrap();
    let out = stdout(&o);
    assert!(
        o.status.success() && out.contains(" 1 passed"),
        "{test} in a process of its own:\n{out}\n{}",
        stderr(&o)
    );
    false
}
