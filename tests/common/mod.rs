//! Shared test helpers: one GPU per test binary, random curves, image comparison.
#![allow(dead_code)]

use splinetess::kind::{Ends, KindName};
use splinetess::random::{random_curve, Rng};
use splinetess::scene::Curve;
use splinetess::Gpu;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

/// The `splinetess` binary of this build.
pub fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_splinetess"))
}

/// `name` in this test binary's own folder `dir` of the target's temporary directory.
pub fn tmp_in(dir: &str, name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// A file of `golden/`.
pub fn golden(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("golden")
        .join(name)
}

/// A command's standard error as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).to_string()
}

/// Asserts exit `code` and a single `splinetess: error:` line containing `needle`.
pub fn assert_error(o: &Output, code: i32, needle: &str) {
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

/// The test binary's GPU. Without an adapter: a panic when `CI` is set (GPU tests must run
/// there), otherwise a loud skip.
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
