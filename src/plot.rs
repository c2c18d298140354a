//! Pictures of the blending functions `b_j(u)` of a kind (the lecture's basis figures), as a
//! scene drawn by the project's own renderer.

use crate::kind::{blend, Ends, Kind, KindName, Tcb};
use crate::scene::{ColorSpec, CurveSpec, Scene, ViewSpec};
use crate::text::{Align, Label, TEXT_SIZE};

/// Colours of `b_0 … b_3` (then cycled).
const COLORS: [&str; 6] = [
    "#ff8800", "#42a5f5", "#66bb6a", "#ef5350", "#ab47bc", "#ffee58",
];
const AXIS: &str = "#8c8ca0";
/// Samples of each blending function over `u ∈ [0, 1]`.
const SAMPLES: usize = 256;

fn line(points: Vec<[f64; 2]>, color: &str) -> CurveSpec {
    let mut c = CurveSpec::new(KindName::Linear, points);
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
        KindName::Nurbs => {
            return nurbs_functions(&crate::nurbs::Nurbs::clamped(points.max(2)));
        }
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

/// The B-spline blending functions `N_{i,k}(t)` of a knot vector (Cox–de Boor,
/// [`crate::nurbs::basis_functions`]) as polylines `(t, N_i(t))` over the whole knot range
/// `[τ_0, τ_last]`, each sampled on every non-empty span (both ends of each span, so that the
/// steps of degree 0 and the kinks at repeated knots are drawn as they are).
pub fn nurbs_functions(nurbs: &crate::nurbs::Nurbs) -> Vec<Vec<[f64; 2]>> {
    let (t, k) = (&nurbs.knots, nurbs.degree);
    let count = t.len() - k - 1;
    let mut out = vec![Vec::new(); count];
    let per = (SAMPLES / t.len()).max(16);
    for w in t.windows(2).filter(|w| w[1] > w[0]) {
        for q in 0..=per {
            // Just inside the span at its ends: the right end belongs to the next span.
            let f = (q as f64 / per as f64).clamp(1e-9, 1.0 - 1e-9);
            let x = w[0] + f * (w[1] - w[0]);
            for (o, v) in out.iter_mut().zip(crate::nurbs::basis_functions(t, k, x)) {
                o.push([x, v]);
            }
        }
    }
    out
}

/// The blending functions of a NURBS knot vector over its knots (`splinetess plot-basis
/// nurbs`): [`nurbs_functions`], with ticks at the distinct knots and a title naming the
/// degree and the number of knots.
pub fn nurbs_basis_figure(nurbs: &crate::nurbs::Nurbs, width: u32, height: u32) -> Figure {
    let functions = nurbs_functions(nurbs);
    let t = &nurbs.knots;
    let mut distinct = t.clone();
    distinct.dedup();
    let title = format!(
        "nurbs, degree {}: blending functions N{} … N{} over {} knots",
        nurbs.degree,
        subscript(0),
        subscript(functions.len() - 1),
        t.len()
    );
    let span = t[t.len() - 1] - t[0];
    let step = nice_step(span, 8.0);
    let xticks: Vec<(f64, String)> = if distinct.len() <= 12 {
        distinct.iter().map(|x| (*x, number(*x, step))).collect()
    } else {
        let mut v = Vec::new();
        let mut x = (t[0] / step).ceil() * step;
        while x <= t[t.len() - 1] + 1e-9 * span {
            v.push((x, number(x, step)));
            x += step;
        }
        v
    };
    let names: Vec<String> = (0..functions.len())
        .map(|i| format!("N{}", subscript(i)))
        .collect();
    plot_functions(
        functions,
        names,
        title,
        ([t[0], t[t.len() - 1]], xticks),
        ["t (knot parameter)", "N(t)"],
        [width, height],
    )
}

/// A picture: a scene for the renderer and the text drawn over it ([`crate::text`]).
#[derive(Debug, Clone)]
pub struct Figure {
    /// The lines (axes, grid, data), with the title and legend labels.
    pub scene: Scene,
    /// Axis numbers and names, in pixels.
    pub labels: Vec<Label>,
}

/// Margins of a plot's frame in pixels: left, right, top, bottom.
type Margins = [f64; 4];

/// A plot frame: data `[x0, x1] × [y0, y1]` inside `margins` of a `width × height` image.
struct Frame {
    x: [f64; 2],
    y: [f64; 2],
    size: [f64; 2],
    margins: Margins,
}

impl Frame {
    /// The view that puts the data range inside the margins.
    fn view(&self) -> ViewSpec {
        let [l, r, t, b] = self.margins;
        let ux = (self.x[1] - self.x[0]) / (self.size[0] - l - r);
        let uy = (self.y[1] - self.y[0]) / (self.size[1] - t - b);
        ViewSpec {
            min: [self.x[0] - l * ux, self.y[0] - b * uy],
            max: [self.x[1] + r * ux, self.y[1] + t * uy],
        }
    }

    /// Pixel position of the data point `(x, y)`.
    fn px(&self, x: f64, y: f64) -> (f32, f32) {
        let [l, r, t, b] = self.margins;
        let fx = (x - self.x[0]) / (self.x[1] - self.x[0]);
        let fy = (y - self.y[0]) / (self.y[1] - self.y[0]);
        let px = l + fx * (self.size[0] - l - r);
        let py = self.size[1] - b - fy * (self.size[1] - t - b);
        (px as f32, py as f32)
    }

    /// The frame's lines (bottom and left axes), ticks with their numbers below and left, and
    /// the axis names: `x_name` centred below, `y_name` above the left axis.
    fn axes(
        &self,
        xticks: &[(f64, String)],
        yticks: &[(f64, String)],
        names: [&str; 2],
        curves: &mut Vec<CurveSpec>,
        labels: &mut Vec<Label>,
    ) {
        let ink = crate::text::ink(crate::scene::DEFAULT_BACKGROUND);
        let [x0, x1] = self.x;
        let [y0, y1] = self.y;
        // Ticks 5 px long, in data units of each axis.
        let tx = 5.0 * (x1 - x0) / (self.size[0] - self.margins[0] - self.margins[1]);
        let ty = 5.0 * (y1 - y0) / (self.size[1] - self.margins[2] - self.margins[3]);
        curves.push(line(vec![[x0, y0], [x1, y0]], AXIS));
        curves.push(line(vec![[x0, y0], [x0, y1]], AXIS));
        for (x, text) in xticks {
            curves.push(line(vec![[*x, y0], [*x, y0 - ty]], AXIS));
            let (px, py) = self.px(*x, y0);
            labels.push(Label::text(
                text,
                px,
                py + 14.0,
                TEXT_SIZE,
                ink,
                Align::Center,
            ));
        }
        for (y, text) in yticks {
            curves.push(line(vec![[x0, *y], [x0 - tx, *y]], AXIS));
            let (px, py) = self.px(x0, *y);
            labels.push(Label::text(
                text,
                px - 9.0,
                py,
                TEXT_SIZE,
                ink,
                Align::Right,
            ));
        }
        let (cx, by) = self.px((x0 + x1) / 2.0, y0);
        labels.push(Label::text(
            names[0],
            cx,
            by + 32.0,
            TEXT_SIZE,
            ink,
            Align::Center,
        ));
        let (lx, ty) = self.px(x0, y1);
        labels.push(Label::text(
            names[1],
            lx - 9.0,
            ty - 12.0,
            TEXT_SIZE,
            ink,
            Align::Left,
        ));
    }
}

/// Steps of 1, 2 or 5 × 10ᵏ: the smallest giving at most `most` intervals over `span`.
fn nice_step(span: f64, most: f64) -> f64 {
    let raw = (span / most).max(1e-12);
    let p = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * p)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * p)
}

/// `v` with as few decimals as `step` needs.
fn number(v: f64, step: f64) -> String {
    let decimals = (-step.log10().floor()).max(0.0) as usize;
    let s = format!("{v:.decimals$}");
    if s.starts_with('-') && s.trim_start_matches(['-', '0', '.']).is_empty() {
        s[1..].to_string()
    } else {
        s
    }
}

/// The kind and its parameters, as a title names them.
fn kind_title(kind: KindName, tcb: Tcb, points: usize) -> String {
    match kind {
        KindName::Cardinal => format!("cardinal (tension {}, bias {})", tcb.tension, tcb.bias),
        KindName::KochanekBartels => format!(
            "kochanek-bartels (tension {}, bias {}, continuity {})",
            tcb.tension, tcb.bias, tcb.continuity
        ),
        KindName::Lagrange | KindName::Natural => format!("{kind}, {points} nodes"),
        _ => kind.to_string(),
    }
}

/// `b` with the subscript digits of `j`: `b₀`, `b₁₂`.
fn subscripted(j: usize) -> String {
    format!("b{}", subscript(j))
}

/// The subscript digits of `j`: `₁₂`.
fn subscript(j: usize) -> String {
    j.to_string()
        .chars()
        .map(|c| char::from_u32(0x2080 + c.to_digit(10).unwrap_or(0)).unwrap_or(c))
        .collect()
}

/// The blending functions of `kind` over `u ∈ [0, 1]` (each `b_j` named in the legend), axes
/// with numbers at quarters of `u` and at steps of `b`, a faint line at `b = 1` (and at `b = 0`
/// where a function dips below it), and a title naming the kind and its parameters.
pub fn basis_figure(kind: KindName, tcb: Tcb, points: usize, width: u32, height: u32) -> Figure {
    if kind == KindName::Nurbs {
        return nurbs_basis_figure(&crate::nurbs::Nurbs::clamped(points.max(2)), width, height);
    }
    let functions = blending_functions(kind, tcb, points);
    let names: Vec<usize> = if matches!(kind, KindName::Lagrange | KindName::Natural) {
        (0..functions.len()).collect()
    } else {
        blending_indices(kind, tcb)
    };
    let legend: Vec<String> = (0..functions.len())
        .map(|j| subscripted(names.get(j).copied().unwrap_or(j)))
        .collect();
    let first = names.first().copied().unwrap_or(0);
    let last = names.last().copied().unwrap_or(0);
    let what = if matches!(kind, KindName::Lagrange | KindName::Natural) {
        "cardinal functions"
    } else {
        "blending functions"
    };
    let title = format!(
        "{}: {what} {} … {}",
        kind_title(kind, tcb, points),
        subscripted(first),
        subscripted(last)
    );
    let xticks: Vec<(f64, String)> = (0..=4)
        .map(|q| {
            (
                q as f64 / 4.0,
                ["0", "0.25", "0.5", "0.75", "1"][q].to_string(),
            )
        })
        .collect();
    let nodal = matches!(kind, KindName::Lagrange | KindName::Natural);
    let x_name = if nodal {
        "u (curve parameter, node i at i/(n-1))"
    } else {
        "u (segment parameter)"
    };
    plot_functions(
        functions,
        legend,
        title,
        ([0.0, 1.0], xticks),
        [x_name, "b(u)"],
        [width, height],
    )
}

/// Functions `(x, y)` drawn over `x` (range and ticks given), each named in the legend, with
/// numbered axes, a faint line at `y = 1` (and at `y = 0` where a function dips below it).
fn plot_functions(
    functions: Vec<Vec<[f64; 2]>>,
    legend: Vec<String>,
    title: String,
    (x, xticks): ([f64; 2], Vec<(f64, String)>),
    names: [&str; 2],
    [width, height]: [u32; 2],
) -> Figure {
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    for p in functions.iter().flatten() {
        lo = lo.min(p[1]);
        hi = hi.max(p[1]);
    }
    let margin_y = 0.04 * (hi - lo);
    let refs: Vec<&str> = legend.iter().map(String::as_str).collect();
    let band = crate::text::top_band(Some(&title), &refs, width) as f64;
    let frame = Frame {
        x,
        y: [lo - margin_y, hi + margin_y],
        size: [width as f64, height as f64],
        margins: [62.0, 24.0, band + 22.0, 48.0],
    };
    let mut curves = vec![line(vec![[x[0], 1.0], [x[1], 1.0]], "#3a3a4a")];
    if lo < 0.0 {
        curves.push(line(vec![[x[0], 0.0], [x[1], 0.0]], "#3a3a4a"));
    }
    let mut labels = Vec::new();
    let step = nice_step(hi - lo, 5.0);
    let mut yticks = Vec::new();
    let mut y = (lo / step).ceil() * step;
    while y <= hi + 1e-9 {
        yticks.push((y, number(y, step)));
        y += step;
    }
    frame.axes(&xticks, &yticks, names, &mut curves, &mut labels);
    for ((j, f), name) in functions.into_iter().enumerate().zip(legend) {
        let mut c = line(f, COLORS[j % COLORS.len()]);
        c.label = Some(name);
        curves.push(c);
    }
    let scene = Scene {
        width: Some(width),
        height: Some(height),
        view: Some(frame.view()),
        title: Some(title),
        curves,
        ..Default::default()
    };
    Figure { scene, labels }
}

/// The indices `j` of the non-zero columns of a matrix kind's basis matrix (the functions
/// [`blending_functions`] returns, in order).
fn blending_indices(kind: KindName, tcb: Tcb) -> Vec<usize> {
    let k = match kind {
        KindName::Linear => Kind::Linear,
        KindName::Quadratic => Kind::Quadratic,
        KindName::QuadraticDerivatives => Kind::QuadraticDerivatives,
        KindName::Hermite => Kind::Hermite,
        KindName::Cardinal | KindName::KochanekBartels => Kind::Cardinal(tcb),
        KindName::CatmullRom => Kind::Cardinal(Tcb::default()),
        KindName::Bezier => Kind::Bezier,
        KindName::Bspline => Kind::Bspline,
        KindName::Natural | KindName::Lagrange | KindName::Nurbs => return vec![],
    };
    let basis = k.basis();
    (0..4)
        .filter(|j| (0..4).any(|r| basis[r][*j] != 0.0))
        .collect()
}

/// The scene of [`basis_figure`] (its lines, title and legend; the axis numbers are the
/// figure's labels).
pub fn basis_scene(kind: KindName, tcb: Tcb, points: usize, width: u32, height: u32) -> Scene {
    basis_figure(kind, tcb, points, width, height).scene
}

/// `10^e` curves as a tick names it: 100, 1k, 10k, 100k, 1M.
fn count_name(e: i32) -> String {
    match e {
        i32::MIN..=2 => format!("{}", 10f64.powi(e)),
        3..=5 => format!("{}k", 10i64.pow(e as u32 - 3)),
        6..=8 => format!("{}M", 10i64.pow(e as u32 - 6)),
        _ => format!("1e{e}"),
    }
}

/// One point of a throughput figure: a measured path's M vertices/s on a batch of `curves`.
#[derive(Debug, Clone, Copy)]
pub struct Throughput<'a> {
    /// The path's name (a line of the legend).
    pub path: &'a str,
    /// Curves in the batch.
    pub curves: usize,
    /// Millions of vertices per second.
    pub mverts_per_s: f64,
}

/// Throughput (M vertices/s, y) against the batch size (curves, log scale, x), one polyline per
/// path named in the legend, as `bench --sweep --plot` draws it: grid lines at each power of
/// ten and at steps of throughput, numbered axes, a title naming `kind`.
pub fn throughput_figure(
    kind: &str,
    results: &[Throughput<'_>],
    width: u32,
    height: u32,
) -> Figure {
    let mut paths: Vec<&str> = results.iter().map(|m| m.path).collect();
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
    let most = results.iter().map(|m| m.mverts_per_s).fold(0.0, f64::max);
    let step = nice_step(most.max(1.0), 6.0);
    let top = ((most / step).ceil() * step).max(step);
    let title = format!("tessellation throughput, {kind} (median of runs)");
    let band = crate::text::top_band(Some(&title), &paths, width) as f64;
    let frame = Frame {
        x: [x0, x1],
        y: [0.0, top],
        size: [width as f64, height as f64],
        margins: [64.0, 28.0, band + 22.0, 48.0],
    };
    let mut curves = Vec::new();
    let mut xticks = Vec::new();
    let mut e = x0.ceil();
    while e <= x1 + 1e-9 {
        curves.push(line(vec![[e, 0.0], [e, top]], "#2a2a38"));
        xticks.push((e, count_name(e.round() as i32)));
        e += 1.0;
    }
    let mut yticks = Vec::new();
    let mut y = 0.0;
    while y <= top + 1e-9 {
        if y > 0.0 {
            curves.push(line(vec![[x0, y], [x1, y]], "#2a2a38"));
        }
        yticks.push((y, number(y, step)));
        y += step;
    }
    let mut labels = Vec::new();
    frame.axes(
        &xticks,
        &yticks,
        ["curves per batch (log scale)", "M vertices/s"],
        &mut curves,
        &mut labels,
    );
    for (i, p) in paths.iter().enumerate() {
        let pts: Vec<[f64; 2]> = results
            .iter()
            .filter(|m| m.path == *p)
            .map(|m| [(m.curves.max(1) as f64).log10(), m.mverts_per_s])
            .collect();
        if pts.len() >= 2 {
            let mut c = line(pts, COLORS[i % COLORS.len()]);
            c.label = Some(p.to_string());
            curves.push(c);
        }
    }
    let scene = Scene {
        width: Some(width),
        height: Some(height),
        view: Some(frame.view()),
        title: Some(title),
        curves,
        ..Default::default()
    };
    Figure { scene, labels }
}

/// The scene of [`throughput_figure`].
pub fn throughput_scene(kind: &str, results: &[Throughput<'_>], width: u32, height: u32) -> Scene {
    throughput_figure(kind, results, width, height).scene
}
