//! What is scan-converted: a curve's stroke and fill as shapes (edges, a fill rule, a paint),
//! its polyline projected to pixels and split where it leaves the camera's view, and the strips
//! a run of shapes leaves ([`Part`]).

use super::colors::{curve_colors, paint_along};
use super::composite::{mul255, pack, premultiplied};
use crate::camera::Projection;
use crate::kind::Ends;
use crate::layout::Strip;
use crate::raster::coverage::lerp_at;
use crate::raster::{
    self, arc_lengths, outline_reach, Along, Edge, FillRule, Polyline, Rasterizer, Run, StrokeStyle,
};
use crate::scene::Curve;
use crate::style::Paint;
use glam::DVec3;

/// One shape to scan-convert: its edges, its rule, and its paint.
#[derive(Clone)]
pub(super) struct Shape {
    pub(super) edges: Vec<Edge>,
    pub(super) rule: FillRule,
    pub(super) paint: ShapePaint,
}

/// How a shape's pixels are coloured.
#[derive(Clone)]
pub(super) enum ShapePaint {
    /// Premultiplied RGBA8.
    Solid(u32),
    /// Straight RGBA in linear light per vertex, looked up by where along the polyline a pixel
    /// lies; with `depth` (per vertex, through a camera), the place nearest the eye is in
    /// front where the curve overlaps itself, else the latest along it.
    Along {
        colors: Vec<[f32; 4]>,
        depth: Option<Vec<f32>>,
        /// A closed curve's period in vertices, else 0.
        period: f32,
        /// Arc length in pixels to each vertex.
        arc: Vec<f32>,
        /// How far the outline reaches from the polyline, in pixels.
        reach: f32,
    },
}

/// Strips of a run of consecutive shapes.
#[derive(Default)]
pub(super) struct Part {
    pub(super) strips: Vec<Strip>,
    pub(super) alphas: Vec<u8>,
    pub(super) colors: Vec<u32>,
    pub(super) depths: Vec<f32>,
}

impl Part {
    pub(super) fn add(&mut self, r: &mut Rasterizer, shape: &Shape, antialias: bool) {
        let rows = 0..r.height();
        self.add_rows(r, shape, antialias, rows);
    }

    /// Adds the strips of `shape` in `rows`.
    pub(super) fn add_rows(
        &mut self,
        r: &mut Rasterizer,
        shape: &Shape,
        antialias: bool,
        rows: std::ops::Range<u32>,
    ) {
        match &shape.paint {
            ShapePaint::Solid(color) => {
                let color = *color;
                if color == 0 {
                    return;
                }
                let mut sink = |run: Run| {
                    self.strips.push(Strip {
                        x: run.x,
                        y: run.y,
                        len: run.coverage.len() as u32,
                        offset: self.alphas.len() as u32,
                        color,
                    });
                    self.alphas.extend_from_slice(run.coverage);
                };
                r.fill(
                    &shape.edges,
                    shape.rule,
                    rows,
                    antialias,
                    Along::No,
                    &mut sink,
                );
            }
            ShapePaint::Along {
                colors,
                depth,
                period,
                arc,
                reach,
            } => {
                let line = Polyline {
                    period: *period,
                    arc,
                    reach: *reach,
                };
                let order = match depth {
                    Some(d) => Along::Front(d, line),
                    None => Along::Latest(line),
                };
                let mut sink = |run: Run| {
                    self.strips.push(Strip {
                        x: run.x,
                        y: run.y,
                        len: run.coverage.len() as u32,
                        offset: self.colors.len() as u32,
                        color: 0,
                    });
                    for (&a, &t) in run.coverage.iter().zip(run.along) {
                        let c = premultiplied(paint_along(colors, t));
                        let scaled = c.map(|v| mul255(u32::from(v), u32::from(a)) as u8);
                        self.colors.push(pack(scaled));
                        if let Some(d) = depth {
                            self.depths.push(lerp_at(d, t));
                        }
                    }
                };
                r.fill(&shape.edges, shape.rule, rows, antialias, order, &mut sink);
            }
        }
    }

    /// The bytes its strips and coverage take: 20 a strip, 1 a pixel of solid coverage, 4 a
    /// pixel of colour (paints that vary) and 4 of depth (through a camera).
    pub(super) fn bytes(&self) -> u64 {
        (self.strips.len() * std::mem::size_of::<Strip>()
            + self.alphas.len()
            + 4 * (self.colors.len() + self.depths.len())) as u64
    }

    /// Appends `other`, its offsets moved past what `self` holds.
    pub(super) fn append(&mut self, other: Part) {
        let (a, c) = (self.alphas.len() as u32, self.colors.len() as u32);
        self.strips.extend(other.strips.into_iter().map(|mut s| {
            s.offset += if s.color != 0 { a } else { c };
            s
        }));
        self.alphas.extend(other.alphas);
        self.colors.extend(other.colors);
        self.depths.extend(other.depths);
    }
}

/// The polyline of curve `i` in pixels: its vertices in front of the camera.
fn contour_points(
    t: &crate::vertex::Tessellation,
    i: usize,
    projection: &Projection,
) -> Vec<[f64; 2]> {
    let origin = t.origin(i);
    t.curve(i)
        .iter()
        .filter_map(|v| projection.pixel(origin + DVec3::from(v.position.map(f64::from))))
        .map(|(p, _)| p)
        .collect()
}

/// The fills, each keyed by the curve it is drawn with (under that curve's stroke): a curve's
/// own, or its group's at the group's first curve with a fill, made of every member's contour.
pub(super) fn fill_shapes(
    curves: &[Curve],
    t: &crate::vertex::Tessellation,
    projection: &Projection,
) -> std::collections::HashMap<usize, Shape> {
    let mut fills = std::collections::HashMap::new();
    let mut groups: std::collections::BTreeMap<i64, Vec<usize>> = Default::default();
    for (i, c) in curves.iter().enumerate() {
        match (c.style.fill_group, c.style.fill) {
            (Some(g), _) => groups.entry(g).or_default().push(i),
            (None, Some(fill)) => {
                let mut edges = Vec::new();
                raster::contour(&contour_points(t, i, projection), &mut edges);
                fills.insert(
                    i,
                    Shape {
                        edges,
                        rule: fill.rule,
                        paint: ShapePaint::Solid(pack(premultiplied(fill.color))),
                    },
                );
            }
            (None, None) => {}
        }
    }
    for members in groups.values() {
        let Some((leader, fill)) = members
            .iter()
            .find_map(|&i| curves[i].style.fill.map(|f| (i, f)))
        else {
            continue;
        };
        let mut edges = Vec::new();
        for &i in members {
            raster::contour(&contour_points(t, i, projection), &mut edges);
        }
        fills.insert(
            leader,
            Shape {
                edges,
                rule: fill.rule,
                paint: ShapePaint::Solid(pack(premultiplied(fill.color))),
            },
        );
    }
    fills
}

/// The shapes of curve `i` of tessellation `t`: its stroke, one shape per run of vertices in
/// front of the camera.
pub(super) fn curve_shapes(
    c: &Curve,
    t: &crate::vertex::Tessellation,
    i: usize,
    projection: &Projection,
    out: &mut dyn FnMut(Shape),
) {
    let origin = t.origin(i);
    let vs = t.curve(i);
    let camera = matches!(projection, Projection::Camera { .. });
    let mut points = Vec::with_capacity(vs.len());
    let mut depths = Vec::new();
    // Visible runs of vertices: (first vertex, first point) and the run's length.
    let mut runs: Vec<(usize, std::ops::Range<usize>)> = Vec::new();
    let mut run_start = None;
    for (k, v) in vs.iter().enumerate() {
        let p = origin + DVec3::from(v.position.map(f64::from));
        match projection.pixel(p) {
            Some((px, depth)) => {
                if run_start.is_none() {
                    run_start = Some((k, points.len()));
                }
                points.push(px);
                if camera {
                    depths.push(depth);
                }
            }
            None => {
                if let Some((v0, p0)) = run_start.take() {
                    runs.push((v0, p0..points.len()));
                }
            }
        }
    }
    if let Some((v0, p0)) = run_start {
        runs.push((v0, p0..points.len()));
    }
    let whole = runs.len() == 1 && runs[0].1.len() == vs.len();
    let style = StrokeStyle {
        width: c.style.width,
        join: c.style.join,
        cap: c.style.cap,
        miter_limit: c.style.miter_limit,
        closed: c.ends == Ends::Closed && whole,
    };
    let colors = match (c.style.paint, camera) {
        (Paint::Solid, false) => None,
        _ => Some(curve_colors(c, t, i)),
    };
    for (v0, run) in runs {
        let mut edges = Vec::new();
        raster::stroke(&points[run.clone()], &style, &mut edges);
        let paint = match &colors {
            None => ShapePaint::Solid(pack(premultiplied(c.color))),
            Some(colors) => ShapePaint::Along {
                colors: colors[v0..v0 + run.len()].to_vec(),
                depth: camera.then(|| depths[run.clone()].to_vec()),
                period: if style.closed {
                    run.len().saturating_sub(1) as f32
                } else {
                    0.0
                },
                arc: arc_lengths(&points[run.clone()]),
                reach: outline_reach(&style),
            },
        };
        out(Shape {
            edges,
            rule: FillRule::Nonzero,
            paint,
        });
    }
}
