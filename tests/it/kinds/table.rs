//! The README's kinds table: where segment `i` of each kind starts, for every `ends` (the
//! window phase: with `ends: closed` and `extend` a windowed kind's segment `i` uses
//! `p_{i−1} … p_{i+2}`, with `open` `p_i … p_{i+3}`).

use splinetess::glam::DVec3;
use splinetess::kind::Tcb;
use splinetess::scene::{Curve, Sampling};
use splinetess::{Ends, KindName};

const S: usize = 8;

/// Seven points of an irregular loop (no symmetry that could hide an off-by-one).
fn points() -> Vec<DVec3> {
    [
        [0.0, 0.0],
        [2.0, 3.0],
        [5.0, 3.5],
        [7.0, 1.0],
        [6.0, -2.0],
        [3.0, -3.0],
        [1.0, -1.5],
    ]
    .iter()
    .map(|p| DVec3::new(p[0], p[1], 0.0))
    .collect()
}

/// The first vertex of each segment.
fn segment_starts(kind: KindName, ends: Ends, p: &[DVec3]) -> Vec<DVec3> {
    let tangents = if kind == KindName::Hermite {
        p.iter().map(|q| DVec3::new(q.y, -q.x, 0.0)).collect()
    } else {
        vec![]
    };
    let mut c = Curve::new(kind, ends, p.to_vec(), tangents);
    if kind == KindName::Cardinal {
        c.tcb = vec![Tcb {
            tension: 0.5,
            bias: 0.2,
            continuity: 0.0,
        }];
    }
    c.sampling = Sampling::PerSegment(S as u32);
    let t = splinetess::cpu::tessellate(&[c]);
    let n = (t.vertices.len() - 1) / S;
    (0..n)
        .map(|s| {
            let v = t.vertices[s * S].position;
            DVec3::new(v[0] as f64, v[1] as f64, v[2] as f64)
        })
        .collect()
}

fn assert_starts(kind: KindName, ends: Ends, want: &[DVec3]) {
    let got = segment_starts(kind, ends, &points());
    assert_eq!(got.len(), want.len(), "{kind} {ends:?}: segment count");
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(
            (*g - *w).length() < 1e-5,
            "{kind} {ends:?}: segment {i} starts at {g}, the table says {w}"
        );
    }
}

#[test]
fn interpolating_kinds_start_segment_i_at_p_i_when_closed() {
    let p = points();
    let n = p.len();
    for kind in [
        KindName::Linear,
        KindName::Hermite,
        KindName::Cardinal,
        KindName::CatmullRom,
        KindName::KochanekBartels,
        KindName::Natural,
    ] {
        // n segments, the last one returning to p_0.
        assert_starts(kind, Ends::Closed, &p[..n]);
    }
}

#[test]
fn windowed_kinds_use_p_i_minus_1_to_p_i_plus_2_when_closed_or_extended() {
    let p = points();
    let n = p.len();
    let wrap = |i: isize| p[i.rem_euclid(n as isize) as usize];
    // Cardinal family, open: segment i lies along p_{i+1} → p_{i+2} (window p_i … p_{i+3}).
    for kind in [KindName::CatmullRom, KindName::Cardinal] {
        assert_starts(kind, Ends::Open, &p[1..n - 2]);
        assert_starts(kind, Ends::Extend, &p[..n - 1]);
    }
    // B-spline: segment i starts at (w₀ + 4w₁ + w₂)/6 of its window w.
    let start = |a: DVec3, b: DVec3, c: DVec3| (a + 4.0 * b + c) / 6.0;
    let open: Vec<DVec3> = (0..n - 3)
        .map(|i| start(p[i], p[i + 1], p[i + 2]))
        .collect();
    assert_starts(KindName::Bspline, Ends::Open, &open);
    let closed: Vec<DVec3> = (0..n as isize)
        .map(|i| start(wrap(i - 1), wrap(i), wrap(i + 1)))
        .collect();
    assert_starts(KindName::Bspline, Ends::Closed, &closed);
    let phantom = |i: isize| match i {
        -1 => 2.0 * p[0] - p[1],
        i if i == n as isize => 2.0 * p[n - 1] - p[n - 2],
        i => p[i as usize],
    };
    let extend: Vec<DVec3> = (0..n as isize - 1)
        .map(|i| start(phantom(i - 1), phantom(i), phantom(i + 1)))
        .collect();
    assert_starts(KindName::Bspline, Ends::Extend, &extend);
}

#[test]
fn chains_close_on_their_own_stride() {
    // Bézier closed: 3k points, segment j = p_{3j} … p_{3j+3} (mod n); quadratic closed: 2k
    // points, segment j through p_{2j}, p_{2j+1}, p_{2j+2} (mod n).
    let p = points();
    let six = &p[..6];
    let got = segment_starts(KindName::Bezier, Ends::Closed, six);
    assert_eq!(got.len(), 2);
    for (j, g) in got.iter().enumerate() {
        assert!((*g - six[3 * j]).length() < 1e-5, "bezier segment {j}: {g}");
    }
    let got = segment_starts(KindName::Quadratic, Ends::Closed, six);
    assert_eq!(got.len(), 3);
    for (j, g) in got.iter().enumerate() {
        assert!(
            (*g - six[2 * j]).length() < 1e-5,
            "quadratic segment {j}: {g}"
        );
    }
}
