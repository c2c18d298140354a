//! `tessellate --columns`: every column subset, in any order, in both formats and on both
//! backends, holds exactly the full file's values of those columns.
//!
//! Every column alone, the usual picks (`x,y`, `curve,vertex,t,x,y,z`, …), reversed and
//! pseudo-random subsets in pseudo-random orders, in CSV and `.npy`; a file without derivatives
//! has the very positions and parameters of one with them.

use crate::common;

use common::{bin, read_npy, stderr, tmp};
use std::path::Path;

/// The thirteen columns of a full vertex file, in its order.
const ALL: [&str; 13] = [
    "curve", "vertex", "t", "x", "y", "z", "dx", "dy", "dz", "ddx", "ddy", "ddz", "s",
];

/// Bytes of a column in a `.npy` record.
fn width(name: &str) -> usize {
    match name {
        "x" | "y" | "z" => 8,
        _ => 4,
    }
}

fn tessellate(scene: &Path, out: &Path, backend: &str, columns: Option<&str>) {
    let mut cmd = bin();
    cmd.args(["tessellate", "--backend", backend]).arg(scene);
    if let Some(c) = columns {
        cmd.args(["--columns", c]);
    }
    let o = cmd.arg("-o").arg(out).output().unwrap();
    assert!(
        o.status.success(),
        "--backend {backend} --columns {columns:?}: {}",
        stderr(&o)
    );
}

/// Column subsets to check: each column alone, the ones users ask for first, reversed and
/// repeated orders, and pseudo-random subsets in pseudo-random orders.
fn subsets() -> Vec<Vec<&'static str>> {
    let mut out: Vec<Vec<&str>> = ALL.iter().map(|c| vec![*c]).collect();
    out.push(vec!["x", "y"]);
    out.push(vec!["y", "x"]);
    out.push(vec!["x", "y", "z"]);
    out.push(vec!["curve", "vertex", "t", "x", "y", "z"]);
    out.push(vec!["curve", "x", "y"]);
    out.push(vec!["s", "dx", "curve"]);
    out.push(ALL.iter().rev().copied().collect());
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    for _ in 0..8 {
        let mut pick: Vec<&str> = ALL.iter().copied().filter(|_| next() % 2 == 0).collect();
        if pick.is_empty() {
            pick.push("t");
        }
        for i in (1..pick.len()).rev() {
            pick.swap(i, (next() % (i as u64 + 1)) as usize);
        }
        out.push(pick);
    }
    out
}

#[test]
fn every_column_subset_holds_the_full_files_values() {
    let scene = common::random_scene_file("columns-scene.json", 30, 11);
    let backends = common::backends();
    for backend in backends {
        let (full_csv, full_npy) = (tmp("columns-full.csv"), tmp("columns-full.npy"));
        tessellate(&scene, &full_csv, backend, None);
        tessellate(&scene, &full_npy, backend, None);
        let text = std::fs::read_to_string(&full_csv).unwrap();
        let mut lines = text.lines();
        assert_eq!(lines.next().unwrap(), ALL.join(","));
        let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
        assert!(rows.len() > 500, "{} rows", rows.len());
        let full = read_npy(&full_npy).data;
        let record: usize = ALL.iter().map(|c| width(c)).sum();
        assert_eq!(full.len(), rows.len() * record);
        let offset = |name: &str| -> usize {
            let i = ALL.iter().position(|c| *c == name).unwrap();
            ALL[..i].iter().map(|c| width(c)).sum()
        };
        for pick in subsets() {
            let list = pick.join(",");
            let (csv, npy_path) = (tmp("columns-pick.csv"), tmp("columns-pick.npy"));
            tessellate(&scene, &csv, backend, Some(&list));
            tessellate(&scene, &npy_path, backend, Some(&list));
            let text = std::fs::read_to_string(&csv).unwrap();
            let mut lines = text.lines();
            assert_eq!(lines.next(), Some(list.as_str()), "{backend}");
            let mut n = 0;
            for (row, line) in rows.iter().zip(lines) {
                let want: Vec<&str> = pick
                    .iter()
                    .map(|c| row[ALL.iter().position(|a| a == c).unwrap()])
                    .collect();
                assert_eq!(line, want.join(","), "{backend} --columns {list}");
                n += 1;
            }
            assert_eq!(n, rows.len(), "{backend} --columns {list}: rows");
            let common::Npy { dict, data } = read_npy(&npy_path);
            let names: Vec<String> = pick.iter().map(|c| format!("('{c}', ")).collect();
            let mut at = 0;
            for name in &names {
                let found = dict[at..].find(name.as_str());
                assert!(found.is_some(), "{backend} --columns {list}: {dict}");
                at += found.unwrap_or(0) + name.len();
            }
            let width_picked: usize = pick.iter().map(|c| width(c)).sum();
            assert_eq!(
                data.len(),
                rows.len() * width_picked,
                "{backend} --columns {list}"
            );
            for (a, b) in full
                .chunks_exact(record)
                .zip(data.chunks_exact(width_picked))
            {
                let mut k = 0;
                for c in &pick {
                    let (o, w) = (offset(c), width(c));
                    assert_eq!(
                        &b[k..k + w],
                        &a[o..o + w],
                        "{backend} --columns {list}: {c}"
                    );
                    k += w;
                }
            }
        }
    }
}
