//! A mutation fuzzer over the scene parser, the validator, the batch builder and the CPU
//! tessellator, on the stable toolchain (cargo-fuzz needs nightly). It mutates the golden scenes
//! (bit flips, inserted, deleted and duplicated ranges, hostile numbers, splices, truncations)
//! for `SPLINETESS_FUZZ_SECONDS` (default 5; `.ci/run` sets 20) and fails on any panic, writing
//! the input that caused it to `target/tmp/fuzz-crash.json`.

mod common;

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
        .map(splinetess::plan::Plan::new)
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
            let out = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("fuzz-crash.json");
            std::fs::write(&out, &input).unwrap();
            panic!(
                "panic on a mutated scene after {runs} runs; input in {}",
                out.display()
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
