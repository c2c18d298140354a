//! CPU reference evaluator (f64): the same plans as the compute shader, evaluated as the lecture
//! states it, `f(u) = Σ_j b_j(u) · G_j` with the blending functions `b_j(u) = [1 u u² u³]·B`
//! (and their derivatives), Lagrange through Newton's divided differences rather than the
//! shader's per-span Chebyshev series, and arc length by composite Gauss-Legendre quadrature.

use crate::batch::{Extra, Options, Vertex};
use crate::plan::{Form, Plan, Samples};
use crate::scene::{Curve, Spacing};
use glam::DVec3;
use std::ops::Range;

mod fast;
pub(crate) use fast::direct;
pub use fast::tessellate_fast_into;

/// Vertices of a batch of curves and the range of each curve.
///
/// Positions are relative to each curve's origin (`origins[i]`, see [`crate::origin`]): zero
/// for curves near the scene origin for their size, so their vertices are scene coordinates;
/// [`Tessellation::position`] gives any vertex in scene coordinates in f64.
///
/// ```
/// use splinetess::{Curve, Ends, KindName};
/// let line = Curve::new(KindName::Linear, Ends::Open,
///     vec![glam::DVec3::ZERO, glam::DVec3::X], vec![]);
/// let t = splinetess::cpu::tessellate(&[line.clone(), line]);
/// assert_eq!(t.ranges, vec![0..17, 17..34]);
/// assert_eq!(t.curve(1)[16].position, [1.0, 0.0, 0.0]);
/// ```
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Tessellation {
    /// All vertices, curve after curve.
    pub vertices: Vec<Vertex>,
    /// Derivatives and arc length per vertex, when requested (else empty).
    pub extras: Vec<Extra>,
    /// `vertices[ranges[i]]` belongs to curve `i`.
    pub ranges: Vec<Range<u32>>,
    /// The origin of each curve: its positions are relative to it.
    pub origins: Vec<DVec3>,
}

impl Tessellation {
    /// The vertices of curve `i`.
    pub fn curve(&self, i: usize) -> &[Vertex] {
        let r = &self.ranges[i];
        &self.vertices[r.start as usize..r.end as usize]
    }

    /// Vertex `v` of curve `i` in scene coordinates: the curve's origin plus the f32 position
    /// relative to it, added in f64.
    pub fn position(&self, i: usize, v: usize) -> DVec3 {
        let p = self.curve(i)[v].position.map(f64::from);
        self.origin(i) + DVec3::from(p)
    }

    /// The origin of curve `i` (zero when not recorded).
    pub fn origin(&self, i: usize) -> DVec3 {
        self.origins.get(i).copied().unwrap_or(DVec3::ZERO)
    }

    /// The derivatives of curve `i` (empty when not requested).
    pub fn curve_extras(&self, i: usize) -> &[Extra] {
        let r = &self.ranges[i];
        self.extras
            .get(r.start as usize..r.end as usize)
            .unwrap_or(&[])
    }
}

/// Position and its first two derivatives with respect to the segment parameter `u`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Point {
    /// `f(u)`.
    pub p: DVec3,
    /// `f′(u)`.
    pub d1: DVec3,
    /// `f″(u)`.
    pub d2: DVec3,
}

/// Evaluates one plan in f64.
pub struct Evaluator<'a> {
    plan: &'a Plan,
    /// Newton coefficients of the Lagrange polynomial (empty for cubic forms).
    newton: Vec<DVec3>,
}

/// `f′` of one segment ([`Evaluator::velocity`]): the derivative's power coefficients
/// `[a₁, 2a₂, 3a₃]` of a cubic, or the Newton coefficients of a Lagrange curve (non-empty).
#[derive(Clone, Copy)]
struct Velocity<'e> {
    a: [DVec3; 3],
    newton: &'e [DVec3],
    seg: f64,
}

impl Velocity<'_> {
    /// `f′(u)`.
    fn at(&self, u: f64) -> DVec3 {
        if self.newton.is_empty() {
            return self.a[0] + u * (self.a[1] + u * self.a[2]);
        }
        let n = self.newton.len();
        let m = (n - 1) as f64;
        let x = (self.seg + u) / m;
        let (mut p, mut d1) = (self.newton[n - 1], DVec3::ZERO);
        for k in (0..n - 1).rev() {
            let dx = x - k as f64 / m;
            d1 = d1 * dx + p;
            p = p * dx + self.newton[k];
        }
        d1 / m
    }

    /// `∫_a^b |f′(u)| du` by 5-point Gauss-Legendre.
    fn gauss(&self, a: f64, b: f64) -> f64 {
        let (mid, half) = (0.5 * (a + b), 0.5 * (b - a));
        GL5.iter()
            .map(|(x, w)| w * self.at(mid + half * x).length())
            .sum::<f64>()
            * half
    }

    /// The compute shader's rule for `∫_a^b |f′|`: two 5-point halves. The ten nodes are
    /// evaluated side by side in arrays of lanes, which the compiler vectorises: four lanes at
    /// a time where the CPU has AVX2 (the same operations in the same order, so the same bits).
    fn halves(&self, a: f64, b: f64) -> f64 {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2, checked just above.
            return unsafe { self.halves_avx2(a, b) };
        }
        self.halves_lanes(a, b)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn halves_avx2(&self, a: f64, b: f64) -> f64 {
        self.halves_lanes(a, b)
    }

    #[inline(always)]
    fn halves_lanes(&self, a: f64, b: f64) -> f64 {
        let m = 0.5 * (a + b);
        let half = 0.5 * (m - a);
        let (ca, cb) = (0.5 * (a + m), 0.5 * (m + b));
        let mut u = [0.0; 10];
        for (k, (x, _)) in GL5.iter().enumerate() {
            u[k] = ca + half * x;
            u[k + 5] = cb + half * x;
        }
        let mut speed = self.speeds_squared(u);
        for (s, w) in speed.iter_mut().zip(GL10_WEIGHTS) {
            *s = w * s.sqrt();
        }
        let sum: f64 = speed.iter().sum();
        sum * half
    }

    /// `|f′(u)|²` at ten values of `u`.
    #[inline(always)]
    fn speeds_squared(&self, u: [f64; 10]) -> [f64; 10] {
        let n = self.newton.len();
        // Explicit lane loops, not `array::map`: its closure is not inlined into the AVX2
        // function and would run two lanes wide. Same operations in the same order as
        // `(c0 + u·(c1 + u·c2)).length_squared()` (0 + x² is x² exactly).
        let mut s = [0.0; 10];
        if n == 0 {
            let (c0, c1, c2) = (self.a[0], self.a[1], self.a[2]);
            for i in 0..3 {
                for l in 0..10 {
                    let v = c0[i] + u[l] * (c1[i] + u[l] * c2[i]);
                    s[l] += v * v;
                }
            }
            return s;
        }
        // Horner on the Newton form, carrying p and p′, one lane per node.
        let m = (n - 1) as f64;
        let mut x = [0.0; 10];
        for l in 0..10 {
            x[l] = (self.seg + u[l]) / m;
        }
        let top = self.newton[n - 1];
        let (mut p, mut d) = ([[0.0; 10]; 3], [[0.0; 10]; 3]);
        for (i, p) in p.iter_mut().enumerate() {
            *p = [top[i]; 10];
        }
        for k in (0..n - 1).rev() {
            let node = k as f64 / m;
            let c = self.newton[k];
            for i in 0..3 {
                for l in 0..10 {
                    let dx = x[l] - node;
                    d[i][l] = d[i][l] * dx + p[i][l];
                    p[i][l] = p[i][l] * dx + c[i];
                }
            }
        }
        let scale = 1.0 / (m * m);
        for l in 0..10 {
            s[l] = (d[0][l] * d[0][l] + d[1][l] * d[1][l] + d[2][l] * d[2][l]) * scale;
        }
        s
    }
}

/// Gauss-Legendre nodes and weights on [−1, 1], 5 points.
const GL5: [(f64, f64); 5] = [
    (0.0, 0.568_888_888_888_888_9),
    (0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
    (-0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
    (0.906_179_845_938_664, 0.236_926_885_056_189_1),
    (-0.906_179_845_938_664, 0.236_926_885_056_189_1),
];
/// The weights of [`GL5`] twice: the two halves of [`Velocity::halves`].
const GL10_WEIGHTS: [f64; 10] = {
    let mut w = [0.0; 10];
    let mut k = 0;
    while k < 10 {
        w[k] = GL5[k % 5].1;
        k += 1;
    }
    w
};
/// Pieces per segment of the reference arc-length quadrature.
const PIECES: usize = 256;

impl<'a> Evaluator<'a> {
    /// Prepares `plan` for evaluation.
    pub fn new(plan: &'a Plan) -> Evaluator<'a> {
        let newton = match plan.form {
            Form::Lagrange { .. } => {
                // Divided differences at x_j = j/(n−1).
                let n = plan.control.len();
                let x = |j: usize| j as f64 / (n - 1) as f64;
                let mut c = plan.control.clone();
                for k in 1..n {
                    for j in (k..n).rev() {
                        c[j] = (c[j] - c[j - 1]) / (x(j) - x(j - k));
                    }
                }
                c
            }
            Form::Cubic { .. } => Vec::new(),
        };
        Evaluator { plan, newton }
    }

    /// `f`, `f′`, `f″` of segment `seg` at `u` (derivatives with respect to `u`).
    pub fn eval(&self, seg: usize, u: f64) -> Point {
        match &self.plan.form {
            #[allow(clippy::needless_range_loop)] // j indexes a column of the basis and the window
            Form::Cubic { basis, stride } => {
                let (mut p, mut d1, mut d2) = (DVec3::ZERO, DVec3::ZERO, DVec3::ZERO);
                for j in 0..4 {
                    let g = self
                        .plan
                        .control
                        .get(seg * stride + j)
                        .copied()
                        .unwrap_or(DVec3::ZERO);
                    // b_j(u) = Σ_k B[k][j] u^k and its derivatives.
                    let b = |k: usize| basis[k][j];
                    let bj = b(0) + u * b(1) + u * u * b(2) + u * u * u * b(3);
                    let dbj = b(1) + 2.0 * u * b(2) + 3.0 * u * u * b(3);
                    let ddbj = 2.0 * b(2) + 6.0 * u * b(3);
                    p += bj * g;
                    d1 += dbj * g;
                    d2 += ddbj * g;
                }
                Point { p, d1, d2 }
            }
            Form::Lagrange { .. } => {
                let n = self.newton.len();
                let m = (n - 1) as f64;
                let x = (seg as f64 + u) / m;
                // Horner on the Newton form, carrying the first two derivatives.
                let (mut p, mut d1, mut d2) = (self.newton[n - 1], DVec3::ZERO, DVec3::ZERO);
                for k in (0..n - 1).rev() {
                    let dx = x - k as f64 / m;
                    d2 = d2 * dx + 2.0 * d1;
                    d1 = d1 * dx + p;
                    p = p * dx + self.newton[k];
                }
                Point {
                    p,
                    d1: d1 / m,
                    d2: d2 / (m * m),
                }
            }
        }
    }

    /// `f′` of segment `seg` as a function of `u`, formed once for many evaluations: for a
    /// cubic `f′(u) = a₁ + 2a₂u + 3a₃u²` with `a_k = Σ_j B[k][j]·G_j`; for a Lagrange span
    /// Horner's rule on the Newton form carrying `p` and `p′` only.
    fn velocity(&self, seg: usize) -> Velocity<'_> {
        let mut a = [DVec3::ZERO; 4];
        if let Form::Cubic { basis, stride } = &self.plan.form {
            for (j, g) in self
                .plan
                .control
                .iter()
                .skip(seg * stride)
                .take(4)
                .enumerate()
            {
                for (k, a) in a.iter_mut().enumerate() {
                    *a += basis[k][j] * *g;
                }
            }
        }
        Velocity {
            a: [a[1], 2.0 * a[2], 3.0 * a[3]],
            newton: &self.newton,
            seg: seg as f64,
        }
    }

    /// `∫_a^b |f′(u)| du` on segment `seg` by 5-point Gauss-Legendre.
    fn gauss(&self, seg: usize, a: f64, b: f64) -> f64 {
        self.velocity(seg).gauss(a, b)
    }

    /// Arc length of segment `seg` from `u = 0` to `u`.
    pub fn length_to(&self, seg: usize, u: f64) -> f64 {
        self.length_between(seg, 0.0, u)
    }

    /// Arc length of segment `seg` from `a` to `b`: 5-point Gauss-Legendre on
    /// `⌈256·(b − a)⌉` equal pieces.
    pub fn length_between(&self, seg: usize, a: f64, b: f64) -> f64 {
        let pieces = (((b - a) * PIECES as f64).ceil() as usize).max(1);
        let h = (b - a) / pieces as f64;
        (0..pieces)
            .map(|i| self.gauss(seg, a + h * i as f64, a + h * (i + 1) as f64))
            .sum()
    }

    /// `u` on segment `seg` where the arc length from the segment's start is `r`
    /// (bisection safeguarding Newton, to 1e-13 in `u`).
    fn solve_u(&self, seg: usize, r: f64) -> f64 {
        self.solve_between(seg, r, (0.0, 0.0), 1.0, |u| self.length_to(seg, u))
    }

    /// As [`Evaluator::solve_u`] within `[u0, u1]`, where the length from the segment's start is
    /// `s0` at `u0` and `length(u)` at `u`.
    pub(crate) fn solve_between(
        &self,
        seg: usize,
        r: f64,
        (u0, s0): (f64, f64),
        u1: f64,
        length: impl Fn(f64) -> f64,
    ) -> f64 {
        let (mut lo, mut hi) = (u0, u1);
        let mut u = 0.5 * (u0 + u1);
        for _ in 0..100 {
            let f = s0 + length(u) - r;
            // Relative: coordinates may be as small as 1e-30.
            if f.abs() <= 1e-14 * r {
                break;
            }
            if f > 0.0 {
                hi = u;
            } else {
                lo = u;
            }
            let v = self.eval(seg, u).d1.length();
            let newton = if v > 0.0 { u - f / v } else { f64::NAN };
            u = if newton > lo && newton < hi {
                newton
            } else {
                0.5 * (lo + hi)
            };
            if hi - lo < 1e-13 {
                break;
            }
        }
        u
    }
}

/// Writes one vertex (and its derivatives) of segment `seg` at `u`.
fn push(
    plan: &Plan,
    e: &Evaluator,
    seg: usize,
    u: f64,
    s: f64,
    out: &mut Tessellation,
    opt: Options,
) {
    let pt = e.eval(seg, u);
    let [start, duration] = plan.segment_time(seg);
    let (d1, d2) = match plan.timing {
        Some(_) => (pt.d1 / duration, pt.d2 / (duration * duration)),
        None => (pt.d1, pt.d2),
    };
    out.vertices.push(Vertex {
        position: pt.p.as_vec3().into(),
        param: (start + u * duration) as f32,
    });
    if opt.extras {
        out.extras.push(Extra {
            velocity: d1.as_vec3().into(),
            s: s as f32,
            acceleration: d2.as_vec3().into(),
            _pad: 0.0,
        });
    }
}

/// Tessellates one plan, appending to `out`.
pub fn tessellate_plan(plan: &Plan, out: &mut Tessellation, opt: Options) {
    tessellate_plan_by(plan, out, opt, ArcRule::Reference);
}

/// How the `s` column is integrated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum ArcRule {
    /// 5-point Gauss-Legendre on pieces of at most 1/256 of a segment (the reference).
    Reference,
    /// The compute shader's rule in f64: per segment a table of 16 pieces, each two 5-point
    /// Gauss-Legendre halves; `s(u)` = the table at the piece below `u` plus the quadrature
    /// from there (none at the table's nodes).
    Tables,
}

const TABLE_PIECES: usize = crate::batch::LENGTH_PIECES as usize;

fn tessellate_plan_by(plan: &Plan, out: &mut Tessellation, opt: Options, rule: ArcRule) {
    let e = Evaluator::new(plan);
    let lengths = Lengths::of(plan, &e, opt, rule, 1);
    tessellate_units(plan, &e, &lengths, opt, 0..units(plan), out);
}

/// A curve's arc length by segment: with the tables rule, each segment's table of the length
/// at the end of each of its pieces; and the length at each segment's start (one more: the
/// curve's length). Empty when neither the `s` column nor arc-length spacing asks for it.
#[derive(Debug, Default)]
struct Lengths {
    tables: Vec<[f64; TABLE_PIECES]>,
    starts: Vec<f64>,
}

impl Lengths {
    /// The tables of `plan`'s segments on `threads` threads (in runs of consecutive segments,
    /// the same values as on one), then their running sum.
    fn of(plan: &Plan, e: &Evaluator, opt: Options, rule: ArcRule, threads: usize) -> Lengths {
        let want_lengths = opt.extras || matches!(plan.spacing, Spacing::ArcLength(_));
        if !want_lengths {
            return Lengths::default();
        }
        let table = |seg: usize| {
            let velocity = e.velocity(seg);
            let mut t = [0.0; TABLE_PIECES];
            let mut acc = 0.0;
            for (q, v) in t.iter_mut().enumerate() {
                let n = TABLE_PIECES as f64;
                acc += velocity.halves(q as f64 / n, (q + 1) as f64 / n);
                *v = acc;
            }
            t
        };
        let tables: Vec<[f64; TABLE_PIECES]> = match (rule, threads) {
            (ArcRule::Tables, 0 | 1) => (0..plan.segments).map(table).collect(),
            (ArcRule::Tables, _) => {
                let runs = crate::batch::runs(plan.segments, threads, 1);
                crate::batch::run_jobs(runs, |r| r.map(table).collect::<Vec<_>>()).concat()
            }
            (ArcRule::Reference, _) => Vec::new(),
        };
        let mut starts = Vec::with_capacity(plan.segments + 1);
        let mut s = 0.0;
        for seg in 0..plan.segments {
            starts.push(s);
            s += match tables.get(seg) {
                Some(t) => t[TABLE_PIECES - 1],
                None => e.length_to(seg, 1.0),
            };
        }
        starts.push(s);
        Lengths { tables, starts }
    }
}

/// The units a curve's vertices are written by: its vertices one by one with arc-length
/// spacing (each placed at its share of the whole length), else its segments.
fn units(plan: &Plan) -> usize {
    match (&plan.samples, plan.spacing) {
        (Samples::Uniform(_) | Samples::Frames(_), Spacing::ArcLength(_)) => plan.vertex_count,
        _ => plan.segments,
    }
}

/// Vertices that unit `i` of [`units`] writes.
fn unit_vertices(plan: &Plan, i: usize) -> usize {
    let last = usize::from(i + 1 == plan.segments);
    match (&plan.samples, plan.spacing) {
        (Samples::Uniform(_) | Samples::Frames(_), Spacing::ArcLength(_)) => 1,
        (Samples::Uniform(s), _) => *s as usize + last,
        (Samples::Adaptive { counts, .. }, _) => counts[i] as usize + last,
        (Samples::Frames(f), _) => f[i].count as usize,
    }
}

/// Writes the vertices of units `range` ([`units`]) of `plan` to `out`: the whole curve's
/// vertices when the range covers every unit, and the same vertices, cut at unit boundaries,
/// when consecutive ranges do.
fn tessellate_units(
    plan: &Plan,
    e: &Evaluator,
    lengths: &Lengths,
    opt: Options,
    range: Range<usize>,
    out: &mut Tessellation,
) {
    let (tables, starts) = (&lengths.tables, &lengths.starts);
    // Reference rule: samples come in order along each segment, so each one's arc length extends
    // the previous one's by the quadrature over the gap.
    let mut last = (usize::MAX, 0.0f64, 0.0f64);
    // The last segment's velocity, formed once for its vertices.
    let mut velocity = (usize::MAX, e.velocity(0));
    let mut arc = |seg: usize, u: f64| {
        if !opt.extras {
            return 0.0;
        }
        if let Some(t) = tables.get(seg) {
            if u >= 1.0 {
                return starts[seg] + t[TABLE_PIECES - 1];
            }
            let q = ((u * TABLE_PIECES as f64) as usize).min(TABLE_PIECES - 1);
            let node = q as f64 / TABLE_PIECES as f64;
            let below = if q > 0 { t[q - 1] } else { 0.0 };
            let rest = if u > node {
                if velocity.0 != seg {
                    velocity = (seg, e.velocity(seg));
                }
                velocity.1.halves(node, u)
            } else {
                0.0
            };
            return starts[seg] + below + rest;
        }
        let (from, s0) = match last {
            (s, lu, ls) if s == seg && u >= lu => (lu, ls),
            _ => (0.0, 0.0),
        };
        let s = s0 + e.length_between(seg, from, u);
        last = (seg, u, s);
        starts[seg] + s
    };
    match (&plan.samples, plan.spacing) {
        (Samples::Uniform(_) | Samples::Frames(_), Spacing::ArcLength(ease)) => {
            let total = starts[plan.segments];
            let n = plan.vertex_count;
            // Vertex j's fraction of the (eased) length: j/(n−1), or with frames j·Δ/T.
            let fractions: Vec<f64> = match &plan.samples {
                Samples::Frames(f) => {
                    // The frames' records before the range are skipped whole.
                    let mut x = Vec::with_capacity(range.len());
                    let mut j = 0;
                    for r in f {
                        let count = r.count as usize;
                        if j >= range.end {
                            break;
                        }
                        if j + count > range.start {
                            for k in 0..count {
                                if range.contains(&(j + k)) {
                                    x.push((r.u0 + k as f64 * r.du).min(1.0));
                                }
                            }
                        }
                        j += count;
                    }
                    x
                }
                _ => range.map(|j| j as f64 / (n - 1) as f64).collect(),
            };
            for x in fractions {
                let target = total * ease.apply(x);
                let (seg, u) = if x <= 0.0 {
                    (0, 0.0)
                } else if x >= 1.0 {
                    (plan.segments - 1, 1.0)
                } else {
                    // The segment holding `target`: the last whose start is at or below it.
                    let seg = starts[1..plan.segments].partition_point(|x| *x <= target);
                    let r = target - starts[seg];
                    let u = match tables.get(seg) {
                        // The table piece holding r, then Newton on that piece alone.
                        Some(t) => {
                            let q = t.partition_point(|x| *x < r).min(TABLE_PIECES - 1);
                            let n = TABLE_PIECES as f64;
                            let (u0, s0) = (q as f64 / n, if q > 0 { t[q - 1] } else { 0.0 });
                            let velocity = e.velocity(seg);
                            e.solve_between(seg, r, (u0, s0), (q + 1) as f64 / n, |u| {
                                velocity.halves(u0, u)
                            })
                        }
                        None => e.solve_u(seg, r),
                    };
                    (seg, u)
                };
                push(plan, e, seg, u, target, out, opt);
            }
        }
        (Samples::Uniform(samples), Spacing::Parameter) => {
            let s = *samples as usize;
            for seg in range {
                let last = seg + 1 == plan.segments;
                for k in 0..s + usize::from(last) {
                    let u = k as f64 / s as f64;
                    push(plan, e, seg, u, arc(seg, u), out, opt);
                }
            }
        }
        (Samples::Adaptive { counts, .. }, _) => {
            for seg in range {
                let n = counts[seg];
                let last = seg + 1 == plan.segments;
                for k in 0..n as usize + usize::from(last) {
                    let u = k as f64 / n as f64;
                    push(plan, e, seg, u, arc(seg, u), out, opt);
                }
            }
        }
        (Samples::Frames(frames), _) => {
            for seg in range {
                let f = &frames[seg];
                for k in 0..f.count {
                    let u = f.u0 + k as f64 * f.du;
                    push(plan, e, seg, u, arc(seg, u), out, opt);
                }
            }
        }
    }
}

/// Tessellates every curve on the CPU, positions only.
pub fn tessellate(curves: &[Curve]) -> Tessellation {
    tessellate_with(curves, Options::default())
}

/// The CPU backend of `splinetess tessellate`: as [`tessellate_with`] on every available thread,
/// with the `s` column integrated by the compute shader's rule (per-segment tables of 16 pieces,
/// in f64) instead of the reference's pieces of 1/256: lengths within the GPU's accuracy, 1e-4
/// of the curve's length (tested), at a tenth of the quadrature or less. First checks
/// the batch against the output budget ([`crate::batch::MAX_OUTPUT_BYTES`]), so an enormous
/// request is an error, not an allocation failure.
pub fn try_tessellate_with(
    curves: &[Curve],
    options: Options,
) -> Result<Tessellation, crate::error::SceneError> {
    let parts = try_tessellate_parts(curves, options)?;
    let mut out = Tessellation::default();
    append_parts(&mut out, parts);
    Ok(out)
}

/// As [`try_tessellate_with`], as the threads' runs of consecutive curves in scene order, not
/// concatenated: a [`crate::io::VertexWriter`] takes them one after another, so a vertex file
/// never needs the output held twice.
pub fn try_tessellate_parts(
    curves: &[Curve],
    options: Options,
) -> Result<Vec<Tessellation>, crate::error::SceneError> {
    let vertices: u64 = curves
        .iter()
        .map(|c| crate::batch::Lowered::new(c).vertex_bound() as u64)
        .sum();
    crate::batch::budget(vertices, options)?;
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    Ok(parts_by(curves, options, threads, ArcRule::Tables))
}

/// Vertices per chunk of [`Prepared::stream`]: small enough that two chunks per thread in
/// flight hold a few MB, large enough that handing one over costs nothing.
const STREAM_VERTICES: usize = 1 << 15;

/// One chunk of [`Prepared::stream`]: the vertices of whole consecutive curves, or a part of
/// one long curve.
#[derive(Debug, Clone, Copy)]
pub struct Part<'a> {
    /// Index of the chunk's first curve.
    pub first_curve: usize,
    /// Number within that curve of the chunk's first vertex: 0, but for the second and later
    /// parts of a long curve.
    pub first_vertex: u32,
    /// Curves whose last vertex is in this chunk.
    pub curves_ended: u32,
    /// The vertices, with one range per curve of the chunk.
    pub tessellation: &'a Tessellation,
}

impl<'a> Part<'a> {
    /// The chunk as rows of a vertex file ([`crate::io::Encoder::encode`]), numbered within
    /// their curves.
    pub fn rows(&self) -> crate::io::Rows<'a> {
        crate::io::Rows {
            first_vertex: self.first_vertex,
            ..crate::io::Rows::from(self.tessellation)
        }
    }
}

/// A chunk as [`Prepared::stream`] plans it.
#[derive(Debug)]
enum Chunk<'a> {
    /// Consecutive whole curves.
    Curves(Range<usize>),
    /// Units `units` of the long curve `curve`, whose first part is chunk `first_part` (the
    /// key of its shared lengths).
    Part {
        curve: usize,
        plan: &'a Plan,
        units: Range<usize>,
        first_part: usize,
        first_vertex: usize,
        ends: bool,
    },
}

/// Curves lowered for the CPU backend (planned where they need a plan, on all threads), with
/// their exact vertex count: a `.npy` header can be written before the first vertex exists.
pub struct Prepared<'c> {
    curves: &'c [Curve],
    lowered: Vec<crate::batch::Lowered>,
    options: Options,
    vertex_count: usize,
}

/// Lowers `curves` for [`Prepared::stream`]; errors when the output would exceed
/// [`crate::batch::MAX_OUTPUT_BYTES`].
pub fn try_prepare(
    curves: &[Curve],
    options: Options,
) -> Result<Prepared<'_>, crate::error::SceneError> {
    use crate::batch::Lowered;
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mut lowered = crate::batch::lower(curves, threads);
    crate::batch::budget(
        lowered.iter().map(|l| l.vertex_bound() as u64).sum(),
        options,
    )?;
    // A long curve is streamed in parts, which share its plan.
    for (c, l) in curves.iter().zip(lowered.iter_mut()) {
        if matches!(l, Lowered::Direct { .. }) && l.vertex_bound() > STREAM_VERTICES {
            *l = Lowered::Plan(Box::new(Plan::new(c)));
        }
    }
    let vertex_count = lowered
        .iter()
        .map(|l| match l {
            Lowered::Plan(p) => p.vertex_count,
            direct => direct.vertex_bound(),
        })
        .sum();
    Ok(Prepared {
        curves,
        lowered,
        options,
        vertex_count,
    })
}

impl Prepared<'_> {
    /// Vertices the curves tessellate to.
    pub fn vertex_count(&self) -> usize {
        self.vertex_count
    }

    /// Tessellates the curves as the CPU backend does ([`try_tessellate_with`]), chunk after
    /// chunk (about 32 768 vertices each: runs of consecutive curves, or parts of a longer
    /// curve) on all threads. `work` turns a chunk ([`Part`]) into a result on the worker's
    /// thread, for instance its rows encoded for a vertex file; `sink` takes the results on the
    /// calling thread in scene order. Each thread has at most two chunks in flight, so the
    /// whole tessellation is never held. The first error of `work` or `sink` stops the rest; a
    /// worker's panic is re-raised.
    ///
    /// A long curve's arc-length tables are computed once, on all threads, by the first part
    /// that needs them, and freed once its last part is done.
    pub fn stream<R: Send, E: Send>(
        &self,
        work: impl Fn(Part<'_>) -> Result<R, E> + Sync,
        mut sink: impl FnMut(R) -> Result<(), E>,
    ) -> Result<(), E> {
        let chunks = self.chunks();
        let all = std::thread::available_parallelism().map_or(1, |n| n.get());
        let threads = all.clamp(1, chunks.len().max(1));
        // Per chunk that is a long curve's part: its curve's slot of lengths.
        let slots: Vec<std::sync::Mutex<Option<std::sync::Arc<Lengths>>>> =
            chunks.iter().map(|_| std::sync::Mutex::new(None)).collect();
        let lengths = |first_part: usize, plan: &Plan| {
            let mut slot = slots[first_part]
                .lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner);
            slot.get_or_insert_with(|| {
                let e = Evaluator::new(plan);
                std::sync::Arc::new(Lengths::of(plan, &e, self.options, ArcRule::Tables, all))
            })
            .clone()
        };
        let (work, chunks, lengths) = (&work, &chunks, &lengths);
        std::thread::scope(|scope| {
            // Worker k takes chunks k, k + threads, …: the calling thread reads their channels
            // in turn, so results come in order and none waits in a queue of its own.
            let receivers: Vec<_> = (0..threads)
                .map(|k| {
                    let (tx, rx) = std::sync::mpsc::sync_channel(1);
                    scope.spawn(move || {
                        let mut t = Tessellation::default();
                        for chunk in chunks.iter().skip(k).step_by(threads) {
                            t.vertices.clear();
                            t.extras.clear();
                            t.ranges.clear();
                            t.origins.clear();
                            let part = match chunk {
                                Chunk::Curves(range) => {
                                    self.tessellate_into(range.clone(), &mut t);
                                    Part {
                                        first_curve: range.start,
                                        first_vertex: 0,
                                        curves_ended: range.len() as u32,
                                        tessellation: &t,
                                    }
                                }
                                Chunk::Part {
                                    curve,
                                    plan,
                                    units,
                                    first_part,
                                    first_vertex,
                                    ends,
                                } => {
                                    let e = Evaluator::new(plan);
                                    let lengths = lengths(*first_part, plan);
                                    tessellate_units(
                                        plan,
                                        &e,
                                        &lengths,
                                        self.options,
                                        units.clone(),
                                        &mut t,
                                    );
                                    t.ranges.push(0..t.vertices.len() as u32);
                                    t.origins.push(plan.origin);
                                    Part {
                                        first_curve: *curve,
                                        first_vertex: *first_vertex as u32,
                                        curves_ended: u32::from(*ends),
                                        tessellation: &t,
                                    }
                                }
                            };
                            let result = work(part);
                            let failed = result.is_err();
                            if tx.send(result).is_err() || failed {
                                return;
                            }
                        }
                    });
                    rx
                })
                .collect();
            for (i, chunk) in chunks.iter().enumerate() {
                // A closed channel is a worker that panicked: the scope re-raises it.
                let Ok(result) = receivers[i % threads].recv() else {
                    break;
                };
                if let Chunk::Part {
                    first_part,
                    ends: true,
                    ..
                } = chunk
                {
                    // Every part of this curve is done: its tables go.
                    let mut slot = slots[*first_part]
                        .lock()
                        .unwrap_or_else(std::sync::PoisonError::into_inner);
                    *slot = None;
                }
                sink(result?)?;
            }
            Ok(())
        })
    }

    /// The chunks of [`Prepared::stream`]: runs of whole curves of about [`STREAM_VERTICES`],
    /// and each longer curve in parts of about as many, cut at its units ([`units`]).
    fn chunks(&self) -> Vec<Chunk<'_>> {
        use crate::batch::Lowered;
        let mut chunks = Vec::new();
        let (mut start, mut acc) = (0, 0);
        for (i, l) in self.lowered.iter().enumerate() {
            match l {
                Lowered::Plan(plan) if plan.vertex_count > STREAM_VERTICES => {
                    if start < i {
                        chunks.push(Chunk::Curves(start..i));
                    }
                    let (first_part, n) = (chunks.len(), units(plan));
                    let (mut from, mut first_vertex, mut vertices) = (0, 0, 0);
                    for unit in 0..n {
                        vertices += unit_vertices(plan, unit);
                        if vertices >= STREAM_VERTICES || unit + 1 == n {
                            chunks.push(Chunk::Part {
                                curve: i,
                                plan,
                                units: from..unit + 1,
                                first_part,
                                first_vertex,
                                ends: unit + 1 == n,
                            });
                            (from, first_vertex, vertices) = (unit + 1, first_vertex + vertices, 0);
                        }
                    }
                    (start, acc) = (i + 1, 0);
                }
                _ => {
                    acc += l.vertex_bound();
                    if acc >= STREAM_VERTICES {
                        chunks.push(Chunk::Curves(start..i + 1));
                        (start, acc) = (i + 1, 0);
                    }
                }
            }
        }
        if start < self.curves.len() {
            chunks.push(Chunk::Curves(start..self.curves.len()));
        }
        chunks
    }

    /// Appends curves `range` to `t`, each planned just before unless lowering planned it.
    fn tessellate_into(&self, range: Range<usize>, t: &mut Tessellation) {
        for (c, l) in self.curves[range.clone()].iter().zip(&self.lowered[range]) {
            let owned;
            let plan = match l {
                crate::batch::Lowered::Plan(p) => &**p,
                _ => {
                    owned = Plan::new(c);
                    &owned
                }
            };
            let start = t.vertices.len() as u32;
            tessellate_plan_by(plan, t, self.options, ArcRule::Tables);
            t.ranges.push(start..t.vertices.len() as u32);
            t.origins.push(plan.origin);
        }
    }
}

/// The CPU backend's parts on `threads` threads (tests split a scene this way).
#[cfg(test)]
pub(crate) fn tessellate_parts_on(
    curves: &[Curve],
    options: Options,
    threads: usize,
) -> Vec<Tessellation> {
    parts_by(curves, options, threads, ArcRule::Tables)
}

/// Tessellates `curves` in order, each planned just before its vertices are written.
fn tessellate_curves(curves: &[Curve], options: Options, rule: ArcRule) -> Tessellation {
    let mut t = Tessellation::default();
    for c in curves {
        let plan = Plan::new(c);
        let start = t.vertices.len() as u32;
        tessellate_plan_by(&plan, &mut t, options, rule);
        t.ranges.push(start..t.vertices.len() as u32);
        t.origins.push(plan.origin);
    }
    t
}

/// Tessellates every curve on the CPU with `options`.
pub fn tessellate_with(curves: &[Curve], options: Options) -> Tessellation {
    tessellate_curves(curves, options, ArcRule::Reference)
}

/// Tessellates on `threads` threads: contiguous runs of curves with about equal vertex counts,
/// concatenated in order (same output as [`tessellate_with`]).
pub fn tessellate_parallel(curves: &[Curve], options: Options, threads: usize) -> Tessellation {
    parallel_by(curves, options, threads, ArcRule::Reference)
}

/// The CLI's CPU backend ([`try_tessellate_with`]) on `threads` threads, without the budget
/// check: the f64 evaluator with arc length by the GPU's 16-piece tables.
pub fn tessellate_tables(curves: &[Curve], options: Options, threads: usize) -> Tessellation {
    parallel_by(curves, options, threads, ArcRule::Tables)
}

fn parallel_by(curves: &[Curve], options: Options, threads: usize, rule: ArcRule) -> Tessellation {
    let mut out = Tessellation::default();
    append_parts(&mut out, parts_by(curves, options, threads, rule));
    out
}

/// Appends consecutive parts to `out`, the first moved in, the others copied after it.
fn append_parts(out: &mut Tessellation, parts: Vec<Tessellation>) {
    for p in parts {
        if out.ranges.is_empty() {
            *out = p;
            continue;
        }
        let base = out.vertices.len() as u32;
        out.vertices.extend_from_slice(&p.vertices);
        out.extras.extend_from_slice(&p.extras);
        out.ranges
            .extend(p.ranges.iter().map(|r| r.start + base..r.end + base));
        out.origins.extend_from_slice(&p.origins);
    }
}

/// Contiguous runs of curves with about equal work, one per thread, tessellated side by side;
/// each curve is planned just before its vertices are written.
fn parts_by(
    curves: &[Curve],
    options: Options,
    threads: usize,
    rule: ArcRule,
) -> Vec<Tessellation> {
    let threads = threads.max(1).min(curves.len().max(1));
    let run = |part: &[Curve]| tessellate_curves(part, options, rule);
    if threads == 1 {
        return vec![run(curves)];
    }
    // Split by an estimate of the work: points × samples.
    let weight = |c: &Curve| {
        c.points.len()
            * match c.sampling {
                crate::scene::Sampling::PerSegment(s) => s as usize,
                crate::scene::Sampling::FrameStep(_) | crate::scene::Sampling::Tolerance(_) => 16,
            }
    };
    let total: usize = curves.iter().map(weight).sum();
    let mut bounds = vec![0];
    let mut acc = 0;
    for (i, c) in curves.iter().enumerate() {
        acc += weight(c);
        if acc * threads >= total * bounds.len() && bounds.len() < threads {
            bounds.push(i + 1);
        }
    }
    bounds.push(curves.len());
    bounds.dedup();
    std::thread::scope(|scope| {
        let handles: Vec<_> = bounds
            .windows(2)
            .map(|w| {
                let slice = &curves[w[0]..w[1]];
                scope.spawn(move || run(slice))
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().unwrap_or_else(|e| std::panic::resume_unwind(e)))
            .collect()
    })
}

/// Writes one plan's vertices into `out` (exactly `plan.vertex_count` long) in f32, the way the
/// compute shader does for plain segments: `a = B·G` once per segment (in f64, rounded), then
/// Horner's rule per sample. Plans that are not plain cubics go through the reference.
pub(crate) fn fast_plan(plan: &Plan, out: &mut [Vertex]) {
    let (Form::Cubic { basis, stride }, Samples::Uniform(s), Spacing::Parameter, None) =
        (&plan.form, &plan.samples, plan.spacing, &plan.timing)
    else {
        let mut t = Tessellation::default();
        tessellate_plan(plan, &mut t, Options::default());
        out.copy_from_slice(&t.vertices);
        return;
    };
    let s = *s as usize;
    let step = 1.0 / s as f32;
    for seg in 0..plan.segments {
        let a = crate::plan::coefficients(basis, *stride, &plan.control, seg).map(|c| c.as_vec3());
        let base = seg as f32;
        let row = &mut out[seg * s..];
        for (k, v) in row.iter_mut().take(s).enumerate() {
            let u = k as f32 * step;
            let p = a[0] + u * (a[1] + u * (a[2] + u * a[3]));
            *v = Vertex {
                position: p.into(),
                param: base + u,
            };
        }
        if seg + 1 == plan.segments {
            out[seg * s + s] = Vertex {
                position: (a[0] + a[1] + a[2] + a[3]).into(),
                param: base + 1.0,
            };
        }
    }
}

/// Fast CPU path on `threads` threads into a new [`Tessellation`] (see
/// [`tessellate_fast_into`], which reuses the output).
pub fn tessellate_fast(curves: &[Curve], threads: usize) -> Tessellation {
    let mut t = Tessellation::default();
    tessellate_fast_into(curves, threads, &mut t);
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The chunks of [`Prepared::stream`], in the order the sink gets them, are the CPU
    /// backend's tessellation cut at curve boundaries, each numbered by its first curve.
    #[test]
    fn streamed_chunks_are_the_whole_tessellation_in_order() {
        let curves = crate::batch::mixed(6000, 9);
        for options in [Options::default(), Options { extras: true }] {
            let whole = try_tessellate_with(&curves, options).unwrap();
            let prepared = try_prepare(&curves, options).unwrap();
            assert_eq!(prepared.vertex_count(), whole.vertices.len());
            let mut got = Tessellation::default();
            let mut firsts = Vec::new();
            let run = prepared.stream(
                |p: Part<'_>| Ok::<_, ()>((p.first_curve, p.tessellation.clone())),
                |(first, t)| {
                    assert_eq!(first, got.ranges.len());
                    firsts.push(first);
                    append_parts(&mut got, vec![t]);
                    Ok(())
                },
            );
            assert_eq!(run, Ok(()));
            assert!(firsts.len() > 3, "{} chunks", firsts.len());
            assert!(got == whole, "extras {}", options.extras);
        }
    }

    /// Curves longer than a chunk are streamed in parts: the parts, in the sink's order, hold
    /// the whole tessellation's vertices, and their rows encode to the whole's file (vertex
    /// numbers continue within a curve, curve numbers across parts), for parameter, adaptive,
    /// frame and arc-length sampling, with and without the `s` column.
    #[test]
    fn long_curves_stream_in_parts_that_make_the_whole() {
        use crate::kind::{Ends, KindName};
        use crate::scene::{Curve, Ease, Sampling};
        let short = crate::batch::mixed(40, 21);
        let points: Vec<DVec3> = (0..30_000)
            .map(|i| {
                let t = i as f64 * 0.01;
                DVec3::new(t.cos() * (1.0 + t), t.sin() * (1.0 + t), 0.0)
            })
            .collect();
        let long = |sampling: Sampling, spacing: Spacing| {
            let mut c = Curve::new(KindName::CatmullRom, Ends::Open, points.clone(), vec![]);
            c.sampling = sampling;
            c.spacing = spacing;
            c
        };
        let mut curves = short[..20].to_vec();
        curves.push(long(Sampling::PerSegment(5), Spacing::Parameter));
        curves.push(long(Sampling::Tolerance(0.0005), Spacing::Parameter));
        curves.extend_from_slice(&short[20..25]);
        curves.push(long(Sampling::FrameStep(0.2), Spacing::Parameter));
        curves.push(long(
            Sampling::PerSegment(4),
            Spacing::ArcLength(Ease::InOut),
        ));
        curves.push(long(
            Sampling::FrameStep(0.3),
            Spacing::ArcLength(Ease::Linear),
        ));
        curves.extend_from_slice(&short[25..]);
        for options in [Options::default(), Options { extras: true }] {
            let columns: Vec<_> = (crate::io::Column::ALL.iter())
                .filter(|c| options.extras || !c.is_extra())
                .copied()
                .collect();
            let encoder = crate::io::Encoder::new(&columns, true);
            let whole = try_tessellate_with(&curves, options).unwrap();
            let prepared = try_prepare(&curves, options).unwrap();
            assert_eq!(prepared.vertex_count(), whole.vertices.len());
            let (mut vertices, mut extras, mut bytes) = (Vec::new(), Vec::new(), Vec::new());
            let (mut parts, mut ended, mut inside) = (0, 0, 0);
            let run = prepared.stream(
                |p: Part<'_>| {
                    let mut b = Vec::new();
                    encoder
                        .encode(p.rows(), p.first_curve as u32, &mut b)
                        .unwrap();
                    let at = (p.first_curve as u32, p.first_vertex, p.curves_ended);
                    Ok::<_, ()>((at, p.tessellation.clone(), b))
                },
                |((first_curve, first_vertex, curves_ended), t, b)| {
                    assert_eq!(first_curve, ended, "curves before this part");
                    parts += 1;
                    inside += usize::from(first_vertex > 0);
                    ended += curves_ended;
                    vertices.extend_from_slice(&t.vertices);
                    extras.extend_from_slice(&t.extras);
                    bytes.extend_from_slice(&b);
                    Ok(())
                },
            );
            assert_eq!(run, Ok(()));
            assert_eq!(ended as usize, curves.len());
            assert!(inside >= 10, "{inside} parts begin inside a curve");
            assert!(vertices == whole.vertices, "extras {}", options.extras);
            assert!(extras == whole.extras, "extras {}", options.extras);
            let mut expected = Vec::new();
            encoder
                .encode(crate::io::Rows::from(&whole), 0, &mut expected)
                .unwrap();
            assert!(
                bytes == expected,
                "{parts} parts, extras {}",
                options.extras
            );
        }
    }

    /// An error of `work` or of `sink` ends the stream with that error, after the chunks
    /// before it and none after; a worker's panic reaches the caller.
    #[test]
    fn a_failing_chunk_stops_the_stream() {
        let curves = crate::batch::mixed(6000, 10);
        let prepared = try_prepare(&curves, Options::default()).unwrap();
        let second = second_chunk(&prepared);
        let mut firsts = Vec::new();
        let run = prepared.stream(
            |Part {
                 first_curve: first, ..
             }| {
                if first == second {
                    Err(first)
                } else {
                    Ok(first)
                }
            },
            |first| {
                firsts.push(first);
                Ok(())
            },
        );
        assert_eq!(run, Err(second));
        assert_eq!(firsts, vec![0]);
        let mut calls = 0;
        let run = prepared.stream(
            |Part {
                 first_curve: first, ..
             }| Ok(first),
            |first| {
                calls += 1;
                if calls == 3 {
                    Err(first)
                } else {
                    Ok(())
                }
            },
        );
        assert!(matches!(run, Err(f) if f > second));
        assert_eq!(calls, 3);
        let panicked = std::panic::catch_unwind(|| {
            prepared.stream(
                |Part {
                     first_curve: first, ..
                 }| {
                    assert!(first < second, "chunk at {first}");
                    Ok::<_, ()>(())
                },
                |_| Ok(()),
            )
        });
        assert!(panicked.is_err());
    }

    /// The AVX2 lanes and the plain ones give the same bits, for cubic and Lagrange segments.
    /// Only x86-64 has the AVX2 path; there the test needs a CPU that has AVX2 (every x86-64
    /// CPU from Intel since 2013, from AMD since 2015), failing rather than passing having
    /// compared nothing.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn arc_length_lanes_agree_bit_for_bit() {
        assert!(
            std::arch::is_x86_feature_detected!("avx2"),
            "no AVX2: nothing compared"
        );
        let curves = crate::batch::mixed(400, 12);
        let mut compared = [0, 0];
        for c in &curves {
            let plan = Plan::new(c);
            let e = Evaluator::new(&plan);
            for seg in 0..plan.segments {
                let v = e.velocity(seg);
                for (a, b) in [(0.0, 1.0), (0.3125, 0.37), (0.9, 0.95)] {
                    // SAFETY: the CPU has AVX2, asserted above.
                    let wide = unsafe { v.halves_avx2(a, b) };
                    assert_eq!(wide.to_bits(), v.halves_lanes(a, b).to_bits());
                }
                compared[usize::from(!v.newton.is_empty())] += 1;
            }
        }
        assert!(compared.iter().all(|&n| n > 100), "{compared:?}");
    }

    /// Each Lagrange span's Chebyshev series and its derivative's, summed by Clenshaw's
    /// recurrence in f64, are the polynomial and its derivative as the Newton form gives them,
    /// for every point count the scenes allow (within 1e-8: at 24 equispaced points both f64
    /// forms lose about nine digits; f32 keeps seven).
    #[test]
    fn lagrange_spans_as_chebyshev_series_are_the_polynomial() {
        use crate::kind::{Ends, KindName};
        let clenshaw = |c: &[DVec3], t: f64| {
            let (mut b1, mut b2) = (DVec3::ZERO, DVec3::ZERO);
            for c in c[1..].iter().rev() {
                (b1, b2) = (*c + 2.0 * t * b1 - b2, b1);
            }
            c[0] + t * b1 - b2
        };
        let mut rng = crate::scene::Rng::new(4);
        for n in 2..=crate::scene::MAX_LAGRANGE_POINTS {
            let points: Vec<DVec3> = (0..n)
                .map(|_| {
                    DVec3::new(
                        rng.range(-50.0, 50.0),
                        rng.range(-50.0, 50.0),
                        rng.range(-5.0, 5.0),
                    )
                })
                .collect();
            let plan = Plan::new(&Curve::new(KindName::Lagrange, Ends::Open, points, vec![]));
            let Form::Lagrange { weights } = &plan.form else {
                panic!("not a Lagrange plan")
            };
            let e = Evaluator::new(&plan);
            let mut all = vec![DVec3::ZERO; (2 * n - 1) * plan.segments];
            crate::plan::lagrange_chebyshev(&plan.control, weights, &mut all);
            for (span, coeffs) in all.chunks(2 * n - 1).enumerate() {
                for u in [0.0, 0.013, 0.5, 0.77, 1.0] {
                    let want = e.eval(span, u);
                    let t = 2.0 * u - 1.0;
                    let (p, d1) = (clenshaw(&coeffs[..n], t), clenshaw(&coeffs[n..], t));
                    let scale = 1.0 + want.p.abs().max_element() + want.d1.abs().max_element();
                    assert!(
                        (p - want.p).abs().max_element() <= 1e-8 * scale,
                        "n {n} span {span} u {u}: {p} vs {}",
                        want.p
                    );
                    assert!(
                        (d1 - want.d1).abs().max_element() <= 1e-8 * scale,
                        "n {n} span {span} u {u}: {d1} vs {}",
                        want.d1
                    );
                }
            }
        }
    }

    /// The first curve of the stream's second chunk.
    fn second_chunk(prepared: &Prepared<'_>) -> usize {
        let mut firsts = Vec::new();
        let _ = prepared.stream(
            |Part {
                 first_curve: first, ..
             }| Ok::<_, ()>(first),
            |f| {
                firsts.push(f);
                Ok(())
            },
        );
        firsts[1]
    }
}
