//! A mutation fuzzer over the scene parser, the validator, the batch builder and the CPU
//! tessellator, and over every importer (GPX, glTF, GLB, SVG, CSV, GeoJSON, seeded by the
//! tests' files), on the stable toolchain (cargo-fuzz needs nightly). It mutates the golden scenes
//! (bit flips, inserted, deleted and duplicated ranges, hostile numbers, splices, truncations)
//! for `SPLINETESS_FUZZ_SECONDS` (default 5; `.ci/run` sets 20) and fails on any panic, writing
//! the input that caused it to `target/tmp/fuzz-crash.json`.

use crate::common;

use splinetess::random::Rng;
use std::time::{Duration, Instant};

const NUMBERS: [&str; 12] = [
    "1e308",
    "-1e308",
    "1e-320",
    "0",
    "-0",
    "1e19",
    "4294967296",
    "-1",
    "0.5",
    "1e999",
    "NaN",
    "null",
];

fn seeds() -> Vec<Vec<u8>> {
    let mut v: Vec<Vec<u8>> = common::golden_scenes()
        .into_iter()
        .map(|p| std::fs::read(p).unwrap())
        .filter(|b| b.len() < 100_000)
        .collect();
    v.push(br#"{"curves":[{"kind":"natural","points":[[0,0],[1,1],[2,0]],"ends":"clamped","start_tangent":[1,0],"end_tangent":[1,0],"times":[0,1,3],"frame_step":0.1}]}"#.to_vec());
    v.push(br#"{"curves":[{"kind":"kochanek-bartels","points":[[0,0],[1,1],[2,0],[3,1]],"tcb":[[0,0,0],[1,1,1],[-1,-1,-1],[0,0,0]],"spacing":"arc-length","ease":"in-out"}]}"#.to_vec());
    v.push(br#"{"curves":[{"kind":"lagrange","points":[[0,0],[1,1],[2,0],[3,1]],"samples_per_segment":40}]}"#.to_vec());
    v.push(br#"{"curves":[{"kind":"bezier","points":[[0,0],[1,1],[2,0],[3,1],[4,2],[5,0],[6,1]],"times":[0,1.5,4],"mover":{"shape":"arrow","facing":{"times":[0,2],"rotations":[[0,0,0,1],[0.1,0,0,0],[0,0,0.1,0],[0,0,0,1],[0,0,1,0],[0,0,0,1]],"interpolation":"cubic","axis":[0,0,1]}}}]}"#.to_vec());
    v.sort();
    v
}

fn mutate(rng: &mut Rng, seeds: &[Vec<u8>]) -> Vec<u8> {
    let mut b = seeds[rng.int(0, seeds.len() - 1)].clone();
    for _ in 0..rng.int(1, 4) {
        let n = b.len().max(1);
        let at = rng.int(0, n - 1).min(b.len());
        match rng.int(0, 6) {
            0 if !b.is_empty() => {
                let i = at.min(b.len() - 1);
                b[i] ^= 1 << rng.int(0, 7);
            }
            1 => b.insert(at, rng.next_u64() as u8),
            2 => {
                let end = (at + rng.int(0, 16)).min(b.len());
                b.drain(at..end);
            }
            3 => {
                let end = (at + rng.int(0, 64)).min(b.len());
                let piece = b[at..end].to_vec();
                b.splice(at..at, piece);
            }
            4 => {
                // Replace the number starting at or after `at` with a hostile one.
                if let Some(start) = b[at..]
                    .iter()
                    .position(|c| c.is_ascii_digit())
                    .map(|i| i + at)
                {
                    let end = b[start..]
                        .iter()
                        .position(|c| !(c.is_ascii_digit() || b".eE+-".contains(c)))
                        .map_or(b.len(), |i| i + start);
                    let num = NUMBERS[rng.int(0, NUMBERS.len() - 1)].as_bytes().to_vec();
                    b.splice(start..end, num);
                }
            }
            5 => {
                let other = &seeds[rng.int(0, seeds.len() - 1)];
                let cut = rng.int(0, other.len());
                b.truncate(at);
                b.extend_from_slice(&other[cut..]);
            }
            _ => b.truncate(at),
        }
    }
    b
}

/// Everything a scene file goes through on the CPU side; errors are fine, panics are not.
fn run(input: &[u8]) {
    let Ok(text) = std::str::from_utf8(input) else {
        return;
    };
    let Ok(scene) = splinetess::Scene::from_json(text) else {
        return;
    };
    let Ok(valid) = scene.validate() else { return };
    let plans: Vec<_> = valid
        .curves
        .iter()
        .map(splinetess::lower::Plan::new)
        .collect();
    let vertices: usize = plans.iter().map(|p| p.vertex_count).sum();
    if vertices > 300_000 {
        return;
    }
    let _ = splinetess::Batch::from_plans(&valid.curves, &plans, Default::default());
    let options = splinetess::vertex::Options { extras: true };
    let t = splinetess::cpu::tessellate_with(&valid.curves, options);
    assert_eq!(t.vertices.len(), vertices);
    let _ = splinetess::io::csv(&t);
    // The movers of `animate` (motions, facings, trails) at a few times, ends and beyond.
    let movers = splinetess::anim::Movers::new(&valid);
    if movers.capacity() < 10_000 {
        if let Some([t0, t1]) = movers.span() {
            let mut items = Vec::new();
            for x in [-0.5, 0.0, 0.3, 1.0, 1.5] {
                movers.items(t0 + x * (t1 - t0), &mut items);
            }
        }
    }
}

/// Fails the test with `why`, the input kept in `target/tmp/fuzz-crash.EXT`.
fn crashed(ext: &str, input: &[u8], why: String) -> ! {
    let out = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("fuzz-crash.{ext}"));
    std::fs::write(&out, input).unwrap();
    panic!("{why}; input in {}", out.display());
}

#[test]
fn mutated_scenes_never_panic() {
    let seconds: u64 = std::env::var("SPLINETESS_FUZZ_SECONDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(5);
    let seeds = seeds();
    let mut rng = Rng::new(0x5eed);
    let start = Instant::now();
    let mut runs = 0u64;
    let mut parsed = 0u64;
    while start.elapsed() < Duration::from_secs(seconds) {
        let input = mutate(&mut rng, &seeds);
        let ok = std::str::from_utf8(&input)
            .ok()
            .and_then(|t| splinetess::Scene::from_json(t).ok())
            .is_some();
        parsed += u64::from(ok);
        if std::panic::catch_unwind(|| run(&input)).is_err() {
            crashed(
                "json",
                &input,
                format!("panic on a mutated scene after {runs} runs"),
            );
        }
        runs += 1;
    }
    eprintln!("fuzz: {runs} inputs in {seconds} s, {parsed} parsed as scenes");
    assert!(runs > 100, "only {runs} inputs ran");
    assert!(
        parsed > runs / 20,
        "the mutations rarely produce scenes ({parsed} of {runs})"
    );
}

/// Seeds of every importer, by extension: the tests' real files (tests/data) and the example.
fn import_seeds() -> Vec<(&'static str, Vec<u8>)> {
    let mut v = Vec::new();
    for (dir, ext) in [("tests/data/gpx", "gpx"), ("tests/data/svg", "svg")] {
        for p in common::files_with(dir, ext) {
            let b = std::fs::read(p).unwrap();
            if b.len() < 200_000 {
                v.push((ext, b));
            }
        }
    }
    let drone = std::fs::read(common::repo_file("examples/drone.gltf")).unwrap();
    v.push((
        "glb",
        common::glb(std::str::from_utf8(&drone).unwrap(), &[0; 64]),
    ));
    v.push(("gltf", drone));
    v.push((
        "csv",
        b"id,t,lat,lon,ele\na,2024-05-01T10:00:00Z,47.1,8.5,400\na,2024-05-01T10:00:05Z,47.2,8.6,410\nb,3,1e308,-180,0\nb,4,90,180,1\n"
            .to_vec(),
    ));
    v.push(("csv", b"x;y;z;t\n0;0;0;0\n1;2;3;1\n4,5;6;7;2\n".to_vec()));
    v.push((
        "geojson",
        br#"{"type":"FeatureCollection","features":[{"type":"Feature","properties":{"name":"a","time":[0,1,2]},"geometry":{"type":"LineString","coordinates":[[8.5,47.1,400],[8.6,47.2],[8.7,47.3,1e308]]}},{"type":"Feature","properties":null,"geometry":{"type":"MultiLineString","coordinates":[[[0,0],[1,1]],[[2,2],[3,3],[4,4]]]}},{"type":"Point","coordinates":[0,0]}]}"#
            .to_vec(),
    ));
    v
}

/// What one import came to, beside success and a clear error.
enum Caught {
    /// A panic inside another project's parser, caught by the importer's guard as it should be
    /// (its place: `usvg-0.51.0/src/…`).
    InDependency(String),
    /// A panic in this crate's own code: a bug.
    Ours(String),
}

/// One import of `bytes` as a file of extension `ext`; errors are fine, and so is a panic of
/// another project's parser that the importer's guard turned into an error (counted); a panic
/// of this crate's code is not.
fn import_once(dir: &std::path::Path, ext: &str, bytes: &[u8]) -> Result<(), Caught> {
    let file = dir.join(format!("input.{ext}"));
    std::fs::write(&file, bytes).unwrap();
    let options = splinetess::import::Options::default();
    match splinetess::import::import_noting(&file, None, &options) {
        Err(splinetess::Error::Import(e @ splinetess::error::ImportError::ReaderFailed { .. })) => {
            let why = e.to_string();
            // The quiet hook names the place: `(src/…)` is this crate's own code.
            if why.contains("(src/") || why.contains("(tests/") {
                Err(Caught::Ours(why))
            } else {
                Err(Caught::InDependency(why))
            }
        }
        Err(_) => Ok(()),
        Ok((scene, _)) => {
            // What an import yields goes on through validation like any scene.
            let _ = scene.validate();
            Ok(())
        }
    }
}

#[test]
fn mutated_imports_never_panic() {
    let seconds: u64 = std::env::var("SPLINETESS_FUZZ_SECONDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(5);
    splinetess::import::guard::install_quiet_hook();
    let seeds = import_seeds();
    let dir = common::fresh_dir("fuzz-import");
    let mut rng = Rng::new(0x1e0);
    let start = Instant::now();
    let mut runs = 0u64;
    let mut imported = std::collections::BTreeMap::<&str, u64>::new();
    let mut caught = std::collections::BTreeSet::<String>::new();
    while start.elapsed() < Duration::from_secs(seconds) || runs < seeds.len() as u64 {
        // Every seed once as it is, then mutations of seeds of the same format.
        let (ext, input) = match seeds.get(runs as usize) {
            Some((ext, b)) => (*ext, b.clone()),
            None => {
                let ext = seeds[rng.int(0, seeds.len() - 1)].0;
                let same: Vec<Vec<u8>> = seeds
                    .iter()
                    .filter(|(e, _)| *e == ext)
                    .map(|(_, b)| b.clone())
                    .collect();
                (ext, mutate(&mut rng, &same))
            }
        };
        let failure = match std::panic::catch_unwind(|| import_once(&dir, ext, &input)) {
            Ok(Ok(())) => None,
            Ok(Err(Caught::InDependency(why))) => {
                caught.insert(
                    why.rsplit_once(" (")
                        .map_or(why.clone(), |(_, p)| p.trim_end_matches(')').to_string()),
                );
                None
            }
            Ok(Err(Caught::Ours(why))) => Some(why),
            Err(_) => Some("a panic outside the importer's guard".to_string()),
        };
        if let Some(why) = failure {
            crashed(
                ext,
                &input,
                format!("a {ext} import panicked after {runs} runs ({why})"),
            );
        }
        *imported.entry(ext).or_default() += 1;
        runs += 1;
    }
    eprintln!("fuzz: {runs} imports in {seconds} s: {imported:?}");
    // Panics of other projects' parsers that the guard caught: each one line of its file.
    eprintln!("fuzz: caught in dependencies: {caught:?}");
    assert!(runs > 50, "only {runs} imports ran");
    for ext in ["gpx", "gltf", "glb", "svg", "csv", "geojson"] {
        assert!(
            imported.get(ext).is_some_and(|&n| n > 0),
            "no {ext} input ran"
        );
    }
}
