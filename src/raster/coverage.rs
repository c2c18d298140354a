//! Scan conversion by the fill rule: the coverage of each pixel by a shape given as directed
//! edges.
//!
//! Each pixel row is sampled on [`SUBROWS`] horizontal lines (at `y + (k + ½)/16`). On each
//! line the edges' crossings, sorted by x, give the spans where the winding number is inside
//! (nonzero, or odd), and every span adds its exact horizontal extent to the pixels it covers:
//! `coverage(pixel) = Σ_lines |span ∩ [x, x + 1)| / 16`. The rule is applied per line, so a
//! region that a shape overlaps twice is covered once (an area integral of the windings would
//! count it twice).
//!
//! A span adds a step to a row of differences (`+w·(1 − f)` at its pixel and `+w·f` at the next,
//! `f` the fractional position), and one prefix sum per row turns them into coverage: the work
//! grows with crossings and lit pixels, not with a shape's area.

use super::outline::Edge;

/// Horizontal sample lines per pixel row.
pub const SUBROWS: u32 = 16;

pub use crate::style::FillRule;

#[inline]
fn inside(rule: FillRule, winding: i32) -> bool {
    match rule {
        FillRule::Nonzero => winding != 0,
        FillRule::Evenodd => winding & 1 != 0,
    }
}

/// The polyline a shape's places along refer to: what tells the two sides of one pass apart
/// from two passes that meet.
#[derive(Debug, Clone, Copy)]
pub struct Polyline<'a> {
    /// A closed polyline's period in vertices, else 0.
    pub period: f32,
    /// Arc length in pixels from the first vertex to each vertex.
    pub arc: &'a [f32],
    /// How far from the polyline its outline reaches, in pixels (half the stroke width, or
    /// the miter's reach).
    pub reach: f32,
}

impl Polyline<'_> {
    /// Whether a piece `d` pixels long between the places `t0` and `t1` can be of one pass:
    /// the arc between them is at most `d + 2·reach + 2` pixels (a band, a join or a cap, or
    /// a dense run of them). Farther apart along the curve than across the image, the two
    /// crossings are of two passes that meet, and the places between them mean nothing.
    fn one_pass(&self, t0: f32, t1: f32, d: f32) -> bool {
        let arc = (lerp_at(self.arc, t1) - lerp_at(self.arc, t0)).abs();
        let arc = match (self.period > 0.0, self.arc.last()) {
            (true, Some(&total)) => arc.min(total - arc),
            _ => arc,
        };
        arc <= d + 2.0 * self.reach + 2.0
    }
}

/// Whether runs say where along the polyline their pixels lie, and which place is in front
/// where a shape overlaps itself.
#[derive(Debug, Clone, Copy)]
pub enum Along<'a> {
    /// Coverage alone.
    No,
    /// The place latest along the polyline (as a pen drawing it would leave).
    Latest(Polyline<'a>),
    /// The place nearest the eye: the depth of each vertex, smaller in front.
    Front(&'a [f32], Polyline<'a>),
}

impl Along<'_> {
    fn period(&self) -> f32 {
        self.polyline().map_or(0.0, |p| p.period)
    }

    fn polyline(&self) -> Option<&Polyline<'_>> {
        match self {
            Along::No => None,
            Along::Latest(p) | Along::Front(_, p) => Some(p),
        }
    }

    /// The place of a pixel at `x` of a piece from `(x0, t0)` to `(x1, t1)`: linear between
    /// the ends for one pass, else the nearer end's (its own pass).
    #[inline]
    fn place(&self, x: f32, (x0, t0): (f32, f32), (x1, t1): (f32, f32)) -> f32 {
        let one = self.polyline().is_none_or(|p| p.one_pass(t0, t1, x1 - x0));
        if one {
            let slope = if x1 > x0 { (t1 - t0) / (x1 - x0) } else { 0.0 };
            t0 + (x - x0) * slope
        } else if x - x0 <= x1 - x {
            t0
        } else {
            t1
        }
    }

    #[inline]
    fn priority(&self, t: f32) -> f32 {
        match self {
            Along::No | Along::Latest(_) => t,
            Along::Front(depth, _) => -lerp_at(depth, t),
        }
    }
}

/// `values` (one per vertex) at `t` vertices along a polyline, linearly between neighbours,
/// clamped to the ends.
pub fn lerp_at(values: &[f32], t: f32) -> f32 {
    let last = values.len().saturating_sub(1);
    let t = t.clamp(0.0, last as f32);
    let i = (t as usize).min(last);
    let (a, b) = (values[i], values[(i + 1).min(last)]);
    a + (b - a) * (t - i as f32)
}

/// Fixed-point steps per pixel of a crossing's x in its sort key.
const X_STEPS: f32 = 256.0;

/// A run of coverage in one pixel row: pixels `x .. x + coverage.len()` of row `y`.
pub struct Run<'a> {
    /// Row.
    pub y: u32,
    /// First pixel.
    pub x: u32,
    /// Coverage of each pixel, 0 to 255.
    pub coverage: &'a [u8],
    /// Where along the polyline each pixel lies (in vertices), when asked for
    /// ([`Rasterizer::fill`]'s `along`); else empty. Where the shape overlaps itself, the
    /// place that [`Along`] puts in front.
    pub along: &'a [f32],
}

/// The scratch of scan conversion for images of one size, reused from shape to shape.
pub struct Rasterizer {
    width: u32,
    height: u32,
    /// Each edge's first and end sample lines.
    spans: Vec<(u32, u32)>,
    /// Each sample line's first crossing (then, once filled, its end).
    starts: Vec<u32>,
    /// Crossings by line: fixed-point x (bits 1–31), direction (bit 0).
    keys: Vec<u32>,
    /// Where along the polyline each crossing lies (only for `along`).
    alongs: Vec<f32>,
    /// Differences of coverage in the current row (`width + 2`).
    diff: Vec<f32>,
    /// Per pixel: coverage, and the place along the polyline in front with its priority.
    along_weight: Vec<f32>,
    along_best: Vec<f32>,
    along_priority: Vec<f32>,
    run: Vec<u8>,
    run_along: Vec<f32>,
    /// The pieces open on the current sample line: crossing x, place, direction.
    open: Vec<(f32, f32, bool)>,
}

impl Rasterizer {
    /// Scratch for images of `width × height` pixels.
    pub fn new(width: u32, height: u32) -> Rasterizer {
        Rasterizer {
            width,
            height,
            spans: Vec::new(),
            starts: Vec::new(),
            keys: Vec::new(),
            alongs: Vec::new(),
            diff: vec![0.0; width as usize + 2],
            along_weight: Vec::new(),
            along_best: Vec::new(),
            along_priority: Vec::new(),
            run: Vec::new(),
            run_along: Vec::new(),
            open: Vec::new(),
        }
    }

    /// Image height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// Calls `sink` with every run of nonzero coverage of the shape bounded by `edges` under
    /// `rule`, in rows `rows` of the image, row by row from the top. `antialias: false` gives
    /// hard edges (a pixel is covered when at least half of it is). With `along`, each run also
    /// gives where along the polyline its pixels lie (for paints that vary along a curve).
    ///
    /// Crossings are bucketed by sample line (a counting sort over the shape's lines), then
    /// sorted within each line, where a stroke has a handful.
    pub fn fill(
        &mut self,
        edges: &[Edge],
        rule: FillRule,
        rows: std::ops::Range<u32>,
        antialias: bool,
        order: Along,
        sink: &mut dyn FnMut(Run),
    ) {
        let along = !matches!(order, Along::No);
        let rows = rows.start.min(self.height)..rows.end.min(self.height);
        if rows.is_empty() || edges.is_empty() {
            return;
        }
        let (first, last) = (rows.start * SUBROWS, rows.end * SUBROWS);
        // Sample lines y_k = (k + ½)/16 with a.y ≤ y_k < b.y, within `rows`: k from
        // ⌈16·a.y − ½⌉ (floor of a non-negative value + 1 unless exact).
        let ceil_line = |y: f32| {
            let v = (y * SUBROWS as f32 - 0.5).clamp(first as f32, last as f32);
            let f = v as u32;
            f + u32::from((f as f32) < v)
        };
        self.spans.clear();
        let (mut kmin, mut kmax) = (u32::MAX, 0u32);
        for e in edges {
            let (ya, yb) = if e.from[1] < e.to[1] {
                (e.from[1], e.to[1])
            } else {
                (e.to[1], e.from[1])
            };
            let (k0, k1) = (ceil_line(ya), ceil_line(yb));
            self.spans.push((k0, k1));
            if k0 < k1 {
                kmin = kmin.min(k0);
                kmax = kmax.max(k1);
            }
        }
        if kmin >= kmax {
            return;
        }
        // Crossings per line, then each line's first slot.
        let n_lines = (kmax - kmin) as usize;
        self.starts.clear();
        self.starts.resize(n_lines + 1, 0);
        for &(k0, k1) in &self.spans {
            if k0 < k1 {
                let start = &mut self.starts[(k0 - kmin) as usize];
                *start = start.wrapping_add(1);
                let end = &mut self.starts[(k1 - kmin) as usize];
                *end = end.wrapping_sub(1);
            }
        }
        // Differences of the open edges per line, summed, give each line's count.
        let (mut open, mut total) = (0u32, 0u32);
        for c in self.starts.iter_mut() {
            open = open.wrapping_add(*c);
            *c = total;
            total += open;
        }
        self.keys.clear();
        self.keys.resize(total as usize, 0);
        if along {
            self.alongs.clear();
            self.alongs.resize(total as usize, 0.0);
        }
        let xmax = self.width as f32 + 1.0;
        for (e, &(k0, k1)) in edges.iter().zip(&self.spans) {
            if k0 >= k1 {
                continue;
            }
            let down = e.from[1] < e.to[1];
            let (a, b, ta, tb) = if down {
                (e.from, e.to, e.along[0], e.along[1])
            } else {
                (e.to, e.from, e.along[1], e.along[0])
            };
            let slope = (b[0] - a[0]) / (b[1] - a[1]);
            let t_slope = (tb - ta) / (b[1] - a[1]);
            let dir = u32::from(down);
            let starts = &mut self.starts[(k0 - kmin) as usize..(k1 - kmin) as usize];
            // Each line's x from the edge's own start, so that a band of rows gives the same
            // crossings as the whole image.
            let scale = slope * X_STEPS;
            let x0 = (a[0] + 1.0) * X_STEPS;
            let hi = (xmax + 1.0) * X_STEPS;
            let line_y = |k: u32| (k as f32 + 0.5) / SUBROWS as f32 - a[1];
            if along {
                for (k, slot) in (k0..k1).zip(starts.iter_mut()) {
                    let y = line_y(k);
                    let x = x0 + y * scale;
                    self.keys[*slot as usize] = ((x.clamp(0.0, hi) as u32) << 1) | dir;
                    self.alongs[*slot as usize] = ta + y * t_slope;
                    *slot += 1;
                }
            } else {
                for (k, slot) in (k0..k1).zip(starts.iter_mut()) {
                    let x = x0 + line_y(k) * scale;
                    self.keys[*slot as usize] = ((x.clamp(0.0, hi) as u32) << 1) | dir;
                    *slot += 1;
                }
            }
        }
        // Each slot now ends its line: line i is starts[i − 1] .. starts[i].
        let w = self.width as usize;
        if along {
            self.along_weight.resize(w + 1, 0.0);
            self.along_best.resize(w + 1, 0.0);
            self.along_priority.resize(w + 1, f32::NEG_INFINITY);
        }
        let weight = 1.0 / SUBROWS as f32;
        let mut row = u32::MAX;
        let (mut lo, mut hi) = (usize::MAX, 0usize);
        let mut begin = 0usize;
        for i in 0..n_lines {
            let end = self.starts[i] as usize;
            let k = kmin + i as u32;
            if k / SUBROWS != row {
                if row != u32::MAX && lo <= hi {
                    self.flush(row, lo, hi, antialias, along, sink);
                }
                row = k / SUBROWS;
                (lo, hi) = (usize::MAX, 0);
            }
            if end > begin {
                if along {
                    sort_pairs(&mut self.keys[begin..end], &mut self.alongs[begin..end]);
                } else if end - begin <= 16 {
                    insertion_sort(&mut self.keys[begin..end]);
                } else {
                    self.keys[begin..end].sort_unstable();
                }
                let mut winding = 0i32;
                let mut span = (0.0f32, 0.0f32);
                self.open.clear();
                for j in begin..end {
                    let key = self.keys[j];
                    let x = ((key >> 1) as f32 / X_STEPS - 1.0).clamp(0.0, w as f32);
                    let was = inside(rule, winding);
                    winding += if key & 1 == 1 { 1 } else { -1 };
                    let is = inside(rule, winding);
                    let t = if along { self.alongs[j] } else { 0.0 };
                    if along {
                        self.pair(x, t, key & 1 == 1, &order);
                    }
                    if !was && is {
                        span = (x, t);
                    } else if was && !is && x > span.0 {
                        let (x0, t0) = span;
                        let (i0, i1) = (x0 as usize, (x as usize).min(w));
                        lo = lo.min(i0);
                        hi = hi.max(i1.min(w - 1));
                        if along {
                            self.add_along(x0, x, t0, t, weight, &order);
                        } else {
                            let f0 = x0 - i0 as f32;
                            self.diff[i0] += weight * (1.0 - f0);
                            self.diff[i0 + 1] += weight * f0;
                            let f1 = x - i1 as f32;
                            self.diff[i1] -= weight * (1.0 - f1);
                            self.diff[i1 + 1] -= weight * f1;
                        }
                    }
                }
            }
            begin = end;
        }
        if row != u32::MAX && lo <= hi {
            self.flush(row, lo, hi, antialias, along, sink);
        }
    }

    /// Adds the coverage of a span of the union, pixel by pixel; its pixels lie, failing a
    /// better-known place ([`Rasterizer::pair`]), between `t0` at `x0` and `t1` at `x1`.
    #[allow(clippy::too_many_arguments)]
    fn add_along(&mut self, x0: f32, x1: f32, t0: f32, t1: f32, weight: f32, order: &Along) {
        let w = self.width as usize;
        let (i0, i1) = (x0 as usize, (x1 as usize).min(w - 1));
        for i in i0..=i1 {
            let (a, b) = ((i as f32).max(x0), ((i + 1) as f32).min(x1));
            if b > a {
                self.along_weight[i] += weight * (b - a);
                if self.along_priority[i] == f32::NEG_INFINITY {
                    self.along_priority[i] = f32::MIN;
                    self.along_best[i] = order.place(0.5 * (a + b), (x0, t0), (x1, t1));
                }
            }
        }
    }

    /// Pairs the crossings of one sample line into the pieces they bound: a crossing closes
    /// the open one of the other direction nearest to it along the polyline (the other side of
    /// its band, join or cap) that can be of the same pass ([`Polyline`]: passes of a curve
    /// that cross lie far apart along it), else opens a piece. Each closed piece offers
    /// its places to the pixels it spans, and each pixel keeps the one `order` puts in front:
    /// where a curve crosses itself, the pass in front, not a blend of both.
    fn pair(&mut self, x: f32, t: f32, down: bool, order: &Along) {
        let mut best: Option<(usize, f32)> = None;
        let period = order.period();
        let gap_to = |to: f32| {
            let gap = (to - t).abs();
            if period > 0.0 {
                gap.min(period - gap)
            } else {
                gap
            }
        };
        let line = order.polyline();
        for (k, &(xo, to, d)) in self.open.iter().enumerate() {
            let gap = gap_to(to);
            // Two passes that meet are not the sides of one piece.
            let near = line.is_none_or(|l| l.one_pass(to, t, (x - xo).abs()));
            if d != down && near && best.is_none_or(|(_, g)| gap < g) {
                best = Some((k, gap));
            }
        }
        let Some((k, _)) = best else {
            self.open.push((x, t, down));
            return;
        };
        let (xo, mut to, _) = self.open.swap_remove(k);
        // Across a closed polyline's seam, the near place of the other side.
        if period > 0.0 && (to - t).abs() > 0.5 * period {
            to += if to > t { -period } else { period };
        }
        let (x0, x1, t0, t1) = if xo <= x {
            (xo, x, to, t)
        } else {
            (x, xo, t, to)
        };
        let w = self.width as usize;
        let (i0, i1) = (x0 as usize, (x1 as usize).min(w - 1));
        for i in i0..=i1 {
            let (a, b) = ((i as f32).max(x0), ((i + 1) as f32).min(x1));
            if b >= a {
                let mut t = order.place(0.5 * (a + b), (x0, t0), (x1, t1));
                if t < 0.0 && period > 0.0 {
                    t += period;
                }
                let priority = order.priority(t);
                if priority > self.along_priority[i] {
                    self.along_priority[i] = priority;
                    self.along_best[i] = t;
                }
            }
        }
    }

    /// Turns the row's differences (or sums) in pixels `lo ..= hi` into runs and clears them.
    fn flush(
        &mut self,
        y: u32,
        lo: usize,
        hi: usize,
        antialias: bool,
        along: bool,
        sink: &mut dyn FnMut(Run),
    ) {
        let mut acc = 0.0f32;
        let mut start = None;
        self.run.clear();
        self.run_along.clear();
        for i in lo..=hi + 1 {
            let (c, t) = if i > hi {
                (0.0, 0.0)
            } else if along {
                self.along_priority[i] = f32::NEG_INFINITY;
                (
                    std::mem::take(&mut self.along_weight[i]),
                    self.along_best[i],
                )
            } else {
                acc += std::mem::take(&mut self.diff[i]);
                (acc, 0.0)
            };
            let a = if antialias {
                (c.clamp(0.0, 1.0) * 255.0 + 0.5) as u8
            } else if c >= 0.5 {
                255
            } else {
                0
            };
            if a > 0 {
                if start.is_none() {
                    start = Some(i);
                }
                self.run.push(a);
                if along {
                    self.run_along.push(t);
                }
            } else if let Some(x) = start.take() {
                sink(Run {
                    y,
                    x: x as u32,
                    coverage: &self.run,
                    along: &self.run_along,
                });
                self.run.clear();
                self.run_along.clear();
            }
        }
        // Differences past the last pixel (spans ending at the right edge).
        self.diff[hi + 1] = 0.0;
        if hi + 2 < self.diff.len() {
            self.diff[hi + 2] = 0.0;
        }
    }
}

/// Sorts a line's few crossings.
#[inline]
fn insertion_sort(keys: &mut [u32]) {
    for i in 1..keys.len() {
        let k = keys[i];
        let mut j = i;
        while j > 0 && keys[j - 1] > k {
            keys[j] = keys[j - 1];
            j -= 1;
        }
        keys[j] = k;
    }
}

/// Sorts `keys` and permutes `values` with them (insertion sort: a line has few crossings).
fn sort_pairs(keys: &mut [u32], values: &mut [f32]) {
    for i in 1..keys.len() {
        let (k, v) = (keys[i], values[i]);
        let mut j = i;
        while j > 0 && keys[j - 1] > k {
            keys[j] = keys[j - 1];
            values[j] = values[j - 1];
            j -= 1;
        }
        keys[j] = k;
        values[j] = v;
    }
}
