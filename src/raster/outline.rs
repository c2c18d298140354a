//! Stroke expansion: a polyline in pixel space becomes the directed edges of its outline, each
//! segment on its own (no neighbour search).
//!
//! Every segment contributes a band, the rectangle `p_i ± r·n_i` to `p_{i+1} ± r·n_i`
//! (`r` half the width, `n_i` the unit normal). Where the direction turns by more than a few
//! degrees, the bands are closed through the joint (the "pivot") and the join is a wedge on the
//! outer side: a pie slice of the round join's disc, the miter triangle, or the bevel triangle.
//! Every piece winds the same way, so the nonzero rule fills their union once, whatever
//! overlaps: hairpins, self-crossings, closed seams (Levien & Uguray, *GPU-friendly Stroke
//! Expansion*, 2024). Where the turn is small, consecutive bands are joined side to side
//! instead, which leaves out two edges per joint across the stroke: at most
//! [`DIRECT_SAGITTA`] of the round join's arc is lost on the outer side.

use crate::style::{Cap, Join};

/// A directed line edge in pixel space (x right, y down).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Edge {
    /// Start.
    pub from: [f32; 2],
    /// End.
    pub to: [f32; 2],
    /// Where along the polyline each end lies, in vertices (`i + f` between vertex `i` and
    /// `i + 1`): what paints that vary along a curve look up.
    pub along: [f32; 2],
}

/// Largest distance in pixels between a round arc and its flattened chords.
pub const ARC_TOLERANCE: f64 = 0.1;

/// Largest sagitta `r·(1 − cos(θ/2))` of a turn by `θ` that joins two bands side to side
/// instead of through the joint, in pixels.
pub const DIRECT_SAGITTA: f64 = 0.02;

/// How one curve is stroked.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StrokeStyle {
    /// Width in pixels.
    pub width: f64,
    /// Joins.
    pub join: Join,
    /// Caps of open curves.
    pub cap: Cap,
    /// Miter limit: the longest miter, in widths, `1/cos(θ/2)` for a turn by `θ`.
    pub miter_limit: f64,
    /// The last vertex joins the first (no caps).
    pub closed: bool,
}

type P = [f64; 2];

fn sub(a: P, b: P) -> P {
    [a[0] - b[0], a[1] - b[1]]
}
fn add(a: P, b: P) -> P {
    [a[0] + b[0], a[1] + b[1]]
}
fn scale(a: P, s: f64) -> P {
    [a[0] * s, a[1] * s]
}
fn cross(a: P, b: P) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}
fn dot(a: P, b: P) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

/// Appends directed edges; the pieces wind negatively (shoelace), as a band `p ± r·n` with
/// `n = (−d_y, d_x)` does.
struct Sink<'a> {
    out: &'a mut Vec<Edge>,
    /// Where along the polyline the pieces being added lie.
    along: [f32; 2],
}

impl Sink<'_> {
    fn edge(&mut self, a: P, b: P) {
        if a[1] != b[1] {
            self.out.push(Edge {
                from: [a[0] as f32, a[1] as f32],
                to: [b[0] as f32, b[1] as f32],
                along: self.along,
            });
        }
    }

    /// Edges of segment `i` run from `i` to `i + 1` along the polyline, in either direction.
    fn side(&mut self, a: P, b: P, ta: f32, tb: f32) {
        self.along = [ta, tb];
        self.edge(a, b);
    }

    /// What follows lies at vertex `t`.
    fn at(&mut self, t: f32) {
        self.along = [t, t];
    }

    /// A closed polygon, reoriented to wind as the bands do.
    fn polygon(&mut self, pts: &[P]) {
        let n = pts.len();
        let area: f64 = (0..n).map(|i| cross(pts[i], pts[(i + 1) % n])).sum();
        for i in 0..n {
            let (a, b) = (pts[i], pts[(i + 1) % n]);
            if area > 0.0 {
                self.edge(b, a);
            } else {
                self.edge(a, b);
            }
        }
    }
}

/// Angle step of a flattened arc of radius `r` within [`ARC_TOLERANCE`]: `2·acos(1 − tol/r)`.
fn arc_step(r: f64) -> f64 {
    if r <= ARC_TOLERANCE {
        std::f64::consts::PI / 2.0
    } else {
        2.0 * (1.0 - ARC_TOLERANCE / r).acos()
    }
}

/// Points of the arc of radius `r` around `c` from angle `a0` to `a1` (either direction),
/// both ends included (on the circle, where the arc meets a band). The points between lie on
/// the radius `R = 2r/(1 + cos(h/2))` (h the angle step), so that the chords cross the circle
/// and lie as far outside it as inside: the flattened arc keeps the disc's area, where
/// inscribed chords would lose `r²(h − sin h)/2` a step.
fn arc(c: P, r: f64, a0: f64, a1: f64, pts: &mut Vec<P>) {
    let steps = ((a1 - a0).abs() / arc_step(r)).ceil().max(1.0) as usize;
    let h = (a1 - a0).abs() / steps as f64;
    let outer = 2.0 * r / (1.0 + (0.5 * h).cos());
    for k in 0..=steps {
        let a = a0 + (a1 - a0) * k as f64 / steps as f64;
        let radius = if k == 0 || k == steps { r } else { outer };
        pts.push([c[0] + radius * a.cos(), c[1] + radius * a.sin()]);
    }
}

/// Arc length in pixels from the first point to each point of a polyline.
pub fn arc_lengths(points: &[[f64; 2]]) -> Vec<f32> {
    let mut total = 0.0f64;
    let mut out = Vec::with_capacity(points.len());
    for (k, p) in points.iter().enumerate() {
        if k > 0 {
            let q = points[k - 1];
            total += (p[0] - q[0]).hypot(p[1] - q[1]);
        }
        out.push(total as f32);
    }
    out
}

/// How far a stroke's outline reaches from its polyline: half the width, times the miter
/// limit with miter joins and √2 with square caps.
pub fn outline_reach(style: &StrokeStyle) -> f32 {
    let miter = if style.join == Join::Miter {
        style.miter_limit.max(1.0)
    } else {
        1.0
    };
    let cap = if style.cap == Cap::Square {
        std::f64::consts::SQRT_2
    } else {
        1.0
    };
    (0.5 * style.width * miter.max(cap)) as f32
}

/// Appends the outline edges of `points` stroked with `style` to `out`. Consecutive points
/// closer than 1e-6 px are one point; a polyline of one point is a dot with round caps, else
/// nothing.
pub fn stroke(points: &[[f64; 2]], style: &StrokeStyle, out: &mut Vec<Edge>) {
    let r = 0.5 * style.width;
    if r.is_nan() || r <= 0.0 || !r.is_finite() {
        return;
    }
    let mut pts: Vec<P> = Vec::with_capacity(points.len());
    // Each kept point's vertex index, for paints along the curve.
    let mut index: Vec<f32> = Vec::with_capacity(points.len());
    for (i, &p) in points.iter().enumerate() {
        if !(p[0].is_finite() && p[1].is_finite()) {
            continue;
        }
        match pts.last() {
            Some(&q) if dot(sub(p, q), sub(p, q)) < 1e-12 => {}
            _ => {
                pts.push(p);
                index.push(i as f32);
            }
        }
    }
    if style.closed && pts.len() > 1 {
        let (f, l) = (pts[0], pts[pts.len() - 1]);
        if dot(sub(f, l), sub(f, l)) < 1e-12 {
            pts.pop();
            index.pop();
        }
    }
    let mut sink = Sink {
        out,
        along: [0.0; 2],
    };
    if pts.len() < 2 {
        if let (Some(&p), false) = (pts.first(), style.closed) {
            dot_cap(&mut sink, p, r, style.cap);
        }
        return;
    }
    let closed = style.closed;
    let segs = if closed { pts.len() } else { pts.len() - 1 };
    let seg = |i: usize| (pts[i % pts.len()], pts[(i + 1) % pts.len()]);
    let normal = |i: usize| {
        let (a, b) = seg(i);
        let d = sub(b, a);
        let len = dot(d, d).sqrt();
        [-d[1] / len * r, d[0] / len * r]
    };
    let cos_direct = {
        // r·(1 − cos(θ/2)) ≤ DIRECT_SAGITTA ⇔ cos θ ≥ 2·(1 − s/r)² − 1
        let c = (1.0 - DIRECT_SAGITTA / r).max(0.0);
        2.0 * c * c - 1.0
    };
    let mut scratch = Vec::new();
    for i in 0..segs {
        let n = normal(i);
        let (a, b) = seg(i);
        let (ta, tb) = (index[i % pts.len()], index[(i + 1) % pts.len()]);
        let tb = if tb < ta {
            index[pts.len() - 1] + 1.0
        } else {
            tb
        };
        sink.side(add(a, n), add(b, n), ta, tb);
        sink.side(sub(b, n), sub(a, n), tb, ta);
    }
    // Joints: between segment i−1 and i at point i (closed: every point, the seam included).
    let first_joint = if closed { 0 } else { 1 };
    for j in first_joint..pts.len() - usize::from(!closed) {
        let n0 = normal((j + segs - 1) % segs);
        let n1 = normal(j % segs);
        let p = pts[j];
        sink.at(index[j]);
        join(&mut sink, p, n0, n1, r, style, cos_direct, &mut scratch);
    }
    if !closed {
        let n = normal(0);
        sink.at(index[0]);
        start_cap(&mut sink, pts[0], n, r, style.cap, &mut scratch);
        let n = normal(segs - 1);
        sink.at(index[pts.len() - 1]);
        end_cap(&mut sink, pts[pts.len() - 1], n, r, style.cap, &mut scratch);
    }
}

#[allow(clippy::too_many_arguments)]
fn join(
    sink: &mut Sink,
    p: P,
    n0: P,
    n1: P,
    r: f64,
    style: &StrokeStyle,
    cos_direct: f64,
    scratch: &mut Vec<P>,
) {
    let cos = dot(n0, n1) / (r * r);
    if cos >= cos_direct {
        sink.edge(add(p, n0), add(p, n1));
        sink.edge(sub(p, n1), sub(p, n0));
        return;
    }
    // Through the joint: the end of one band and the start of the next.
    sink.edge(add(p, n0), sub(p, n0));
    sink.edge(sub(p, n1), add(p, n1));
    // The outer side: where the normals point away from the turn.
    let s = if cross(n0, n1) > 0.0 { -1.0 } else { 1.0 };
    let (o0, o1) = (scale(n0, s), scale(n1, s));
    scratch.clear();
    match style.join {
        Join::Round => {
            let a0 = o0[1].atan2(o0[0]);
            let mut a1 = o1[1].atan2(o1[0]);
            // The short way round from o0 to o1 (the outer arc spans less than π).
            let d = a1 - a0;
            if d > std::f64::consts::PI {
                a1 -= 2.0 * std::f64::consts::PI;
            } else if d < -std::f64::consts::PI {
                a1 += 2.0 * std::f64::consts::PI;
            }
            scratch.push(p);
            arc(p, r, a0, a1, scratch);
        }
        Join::Miter | Join::Bevel => {
            scratch.push(p);
            scratch.push(add(p, o0));
            let half = add(o0, o1);
            let len = dot(half, half).sqrt();
            // 1/cos(θ/2) = 2r/|n0 + n1|
            let ratio = 2.0 * r / len;
            if style.join == Join::Miter && len > 0.0 && ratio <= style.miter_limit {
                scratch.push(add(p, scale(half, ratio * r / len)));
            }
            scratch.push(add(p, o1));
        }
    }
    sink.polygon(scratch);
}

/// The cap at the first point `p` of a band with normal `n`: closes the band from `p − n` to
/// `p + n` behind `p`.
fn start_cap(sink: &mut Sink, p: P, n: P, r: f64, cap: Cap, scratch: &mut Vec<P>) {
    let back = [-n[1], n[0]]; // −d·r
    match cap {
        Cap::Butt => sink.edge(sub(p, n), add(p, n)),
        Cap::Square => {
            let q = add(p, back);
            sink.edge(sub(p, n), sub(q, n));
            sink.edge(sub(q, n), add(q, n));
            sink.edge(add(q, n), add(p, n));
        }
        Cap::Round => {
            scratch.clear();
            let a = n[1].atan2(n[0]);
            arc(p, r, a + std::f64::consts::PI, a, scratch);
            for w in scratch.windows(2) {
                sink.edge(w[0], w[1]);
            }
        }
    }
}

/// The cap at the last point `p` of a band with normal `n`: closes it from `p + n` to `p − n`
/// beyond `p`.
fn end_cap(sink: &mut Sink, p: P, n: P, r: f64, cap: Cap, scratch: &mut Vec<P>) {
    let ahead = [n[1], -n[0]]; // d·r
    match cap {
        Cap::Butt => sink.edge(add(p, n), sub(p, n)),
        Cap::Square => {
            let q = add(p, ahead);
            sink.edge(add(p, n), add(q, n));
            sink.edge(add(q, n), sub(q, n));
            sink.edge(sub(q, n), sub(p, n));
        }
        Cap::Round => {
            scratch.clear();
            let a = n[1].atan2(n[0]);
            arc(p, r, a, a - std::f64::consts::PI, scratch);
            for w in scratch.windows(2) {
                sink.edge(w[0], w[1]);
            }
        }
    }
}

/// A polyline of one point, as SVG draws zero-length subpaths: a disc of radius `r` with round
/// caps, the square `[x − r, x + r] × [y − r, y + r]` with square caps (aligned with the x
/// axis, the direction being undefined), nothing with butt caps.
fn dot_cap(sink: &mut Sink, p: P, r: f64, cap: Cap) {
    match cap {
        Cap::Round => {
            let mut pts = Vec::new();
            circle(p, r, &mut pts);
            sink.polygon(&pts);
        }
        Cap::Square => {
            let [x, y] = p;
            sink.polygon(&[
                [x - r, y - r],
                [x + r, y - r],
                [x + r, y + r],
                [x - r, y + r],
            ]);
        }
        Cap::Butt => {}
    }
}

/// Appends the edges of a closed polygon through `points` (a fill's contour), as given: the
/// fill rule decides what its winding means.
pub fn contour(points: &[[f64; 2]], out: &mut Vec<Edge>) {
    let mut sink = Sink {
        out,
        along: [0.0; 2],
    };
    let pts: Vec<P> = points
        .iter()
        .copied()
        .filter(|p| p[0].is_finite() && p[1].is_finite())
        .collect();
    for i in 0..pts.len() {
        sink.edge(pts[i], pts[(i + 1) % pts.len()]);
    }
}

/// Points of a circle of radius `r` around `c` within [`ARC_TOLERANCE`] (not repeating the
/// first), appended to `out`.
pub fn circle(c: [f64; 2], r: f64, out: &mut Vec<[f64; 2]>) {
    if r > 0.0 {
        let steps = (2.0 * std::f64::consts::PI / arc_step(r)).ceil().max(3.0) as usize;
        let h = 2.0 * std::f64::consts::PI / steps as f64;
        let outer = 2.0 * r / (1.0 + (0.5 * h).cos());
        for k in 0..steps {
            let a = h * k as f64;
            out.push([c[0] + outer * a.cos(), c[1] + outer * a.sin()]);
        }
    }
}
