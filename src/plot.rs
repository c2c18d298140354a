//! Pictures of the blending functions `b_j(u)` of a kind (the lecture's basis figures), as a
//! scene drawn by the project's own renderer.

use crate::kind::{blend, Ends, Kind, KindName, Tcb};
use crate::scene::{ColorSpec, CurveSpec, Scene, ViewSpec};

/// Colours of `b_0 … b_3` (then cycled).
const COLORS: [&str; 6] = [
    "#ff8800", "#42a5f5", "#66bb6a", "#ef5350", "#ab47bc", "#ffee58",
];
const AXIS: &str = "#8c8ca0";
/// Samples of each blending function over `u ∈ [0, 1]`.
const SAMPLES: usize = 256;

fn line(points: Vec<[f64; 2]>, color: &str) -> CurveSpec {
    let mut c = CurveSpec::new(
        KindName::Linear,
        points.iter().map(|p| p.to_vec()).collect(),
    );
    c.samples_per_segment = Some(1);
    c.color = Some(ColorSpec::Hex(color.into()));
    c
}

/// The blending functions of `kind` as polylines `(u, b_j(u))`.
///
/// Matrix kinds: the columns of the basis matrix, `b_j(u) = Σ_k B[k][j] u^k` (all-zero columns
/// skipped). Lagrange and natural have no fixed matrix: their cardinal functions through
/// `points` equispaced nodes are drawn instead, the curve through `(x_i, δ_ij)` tessellated by
/// the kind itself.
pub fn blending_functions(kind: KindName, tcb: Tcb, points: usize) -> Vec<Vec<[f64; 2]>> {
    let matrix = match kind {
        KindName::Linear => Some(Kind::Linear),
        KindName::Quadratic => Some(Kind::Quadratic),
        KindName::QuadraticDerivatives => Some(Kind::QuadraticDerivatives),
        KindName::Hermite => Some(Kind::Hermite),
        KindName::Cardinal | KindName::KochanekBartels => Some(Kind::Cardinal(tcb)),
        KindName::CatmullRom => Some(Kind::Cardinal(Tcb::default())),
        KindName::Bezier => Some(Kind::Bezier),
        KindName::Bspline => Some(Kind::Bspline),
        KindName::Natural | KindName::Lagrange => None,
    };
    if let Some(k) = matrix {
        let basis = k.basis();
        return (0..4)
            .filter(|j| (0..4).any(|r| basis[r][*j] != 0.0))
            .map(|j| {
                (0..=SAMPLES)
                    .map(|i| {
                        let u = i as f64 / SAMPLES as f64;
                        [u, blend(&basis, u)[j]]
                    })
                    .collect()
            })
            .collect();
    }
    let n = points.max(2);
    let ends = if kind == KindName::Natural {
        Ends::Natural
    } else {
        Ends::Open
    };
    (0..n)
        .map(|j| {
            let pts = (0..n)
                .map(|i| {
                    let x = i as f64 / (n - 1) as f64;
                    glam::DVec3::new(x, if i == j { 1.0 } else { 0.0 }, 0.0)
                })
                .collect();
            let mut c = crate::scene::Curve::new(kind, ends, pts, vec![]);
            c.sampling = crate::scene::Sampling::PerSegment((SAMPLES / (n - 1)).max(8) as u32);
            crate::cpu::tessellate(&[c])
                .vertices
                .iter()
                .map(|v| [v.position[0] as f64, v.position[1] as f64])
                .collect()
        })
        .collect()
}

/// A scene with the blending functions of `kind` over `u ∈ [0, 1]`, axes with ticks at
/// quarters, and a faint line at `b = 1`.
pub fn basis_scene(kind: KindName, tcb: Tcb, points: usize, width: u32, height: u32) -> Scene {
    let functions = blending_functions(kind, tcb, points);
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    for p in functions.iter().flatten() {
        lo = lo.min(p[1]);
        hi = hi.max(p[1]);
    }
    let margin_y = 0.08 * (hi - lo);
    let (y0, y1) = (lo - margin_y, hi + margin_y);
    let tick = 0.02 * (y1 - y0);
    let mut curves = vec![
        line(vec![[0.0, 0.0], [1.0, 0.0]], AXIS),
        line(vec![[0.0, lo], [0.0, hi]], AXIS),
        line(vec![[0.0, 1.0], [1.0, 1.0]], "#3a3a4a"),
    ];
    for q in 1..=4 {
        let u = q as f64 / 4.0;
        curves.push(line(vec![[u, -tick], [u, tick]], AXIS));
    }
    curves.push(line(vec![[-0.015, 1.0], [0.015, 1.0]], AXIS));
    for (j, f) in functions.into_iter().enumerate() {
        curves.push(line(f, COLORS[j % COLORS.len()]));
    }
    Scene {
        width: Some(width),
        height: Some(height),
        background: None,
        view: Some(ViewSpec {
            min: [-0.08, y0],
            max: [1.08, y1],
        }),
        curves,
        ..Default::default()
    }
}

/// Throughput (Mverts/s, y) against the batch size (log₁₀ curves, x), one polyline per path, as
/// `bench --sweep --plot` draws it; grid lines at each power of ten and every 100 Mverts/s.
pub fn throughput_scene(results: &[crate::bench::Measurement], width: u32, height: u32) -> Scene {
    let mut paths: Vec<&str> = results.iter().map(|m| m.path.as_str()).collect();
    paths.dedup();
    paths.sort();
    paths.dedup();
    let xs: Vec<f64> = results
        .iter()
        .map(|m| (m.curves.max(1) as f64).log10())
        .collect();
    let (x0, x1) = xs
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), x| (a.min(*x), b.max(*x)));
    let (x0, x1) = if x1 > x0 {
        (x0, x1)
    } else {
        (x0 - 1.0, x0 + 1.0)
    };
    let top = results.iter().map(|m| m.mverts_per_s).fold(100.0, f64::max) * 1.1;
    let mut curves = vec![
        line(vec![[x0, 0.0], [x1, 0.0]], AXIS),
        line(vec![[x0, 0.0], [x0, top]], AXIS),
    ];
    let mut e = x0.ceil();
    while e <= x1 {
        curves.push(line(vec![[e, 0.0], [e, top]], "#2a2a38"));
        e += 1.0;
    }
    let mut y = 100.0;
    while y < top {
        curves.push(line(vec![[x0, y], [x1, y]], "#2a2a38"));
        y += 100.0;
    }
    for (i, p) in paths.iter().enumerate() {
        let pts: Vec<[f64; 2]> = results
            .iter()
            .filter(|m| m.path == *p)
            .map(|m| [(m.curves.max(1) as f64).log10(), m.mverts_per_s])
            .collect();
        if pts.len() >= 2 {
            curves.push(line(pts, COLORS[i % COLORS.len()]));
        }
    }
    let dx = 0.05 * (x1 - x0);
    Scene {
        width: Some(width),
        height: Some(height),
        background: None,
        view: Some(ViewSpec {
            min: [x0 - dx, -0.05 * top],
            max: [x1 + dx, top * 1.02],
        }),
        curves,
        ..Default::default()
    }
}
