//! Vector output: a scene as the paths, fills and text of its picture, in pixels of the image
//! (x right, y down), for the SVG ([`svg`]) and PDF ([`pdf`]) writers.
//!
//! Every segment of a curve evaluated by a basis matrix (linear, quadratic, every cubic kind,
//! and the per-segment Hermite data of natural splines, times and knot spacings) is written as
//! its exact Bézier in a 2D view, whose map to pixels is affine: from the power coefficients
//! `f(u) = a₀ + a₁u + a₂u² + a₃u³` the Bernstein control points are
//!
//! - cubic: `P₀ = a₀`, `P₁ = a₀ + a₁/3`, `P₂ = a₀ + 2a₁/3 + a₂/3`, `P₃ = a₀ + a₁ + a₂ + a₃`;
//! - quadratic (`a₃ = 0`): `P₀ = a₀`, `P₁ = a₀ + a₁/2`, `P₂ = a₀ + a₁ + a₂`;
//! - line (`a₂ = a₃ = 0`): `P₀ = a₀`, `P₁ = a₀ + a₁`.
//!
//! An orthographic camera's map is affine too, so it gets the same exact Béziers. Curves of other
//! forms (Lagrange) and every curve seen through a perspective camera are
//! written as their render's polyline (the scene's sampling and tolerance). A varying paint
//! (gradient, colour by speed) is written as one piece per polyline edge in the colour at its
//! middle. Fills, groups, control polygons and markers are drawn in the order the PNG renderer
//! draws them.

pub mod pdf;
pub mod svg;

use crate::camera::Projection;
use crate::error::Error;
use crate::kind::{Ends, KindName};
use crate::lower::{coefficients, Form, Plan};
use crate::picture;
use crate::scene::Curve;
use crate::srgb::linear_to_srgb;
use crate::style::{Cap, FillRule, Join, Paint};
use crate::text::{Align, Label};
use crate::vertex::Options;
use crate::view::ValidScene;
use glam::DVec3;

/// A point in pixels.
pub type Point = [f64; 2];

/// One segment of a contour, from the current point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Segment {
    /// A straight line to the point.
    Line(Point),
    /// A quadratic Bézier: control, end.
    Quad(Point, Point),
    /// A cubic Bézier: two controls, end.
    Cubic(Point, Point, Point),
}

/// A connected run of segments.
#[derive(Debug, Clone, PartialEq)]
pub struct Contour {
    /// The first point.
    pub start: Point,
    /// The segments.
    pub segments: Vec<Segment>,
    /// Closed: the last point joins the first.
    pub closed: bool,
}

/// How a path is stroked.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stroke {
    /// Straight sRGB RGBA.
    pub color: [f32; 4],
    /// Width in pixels.
    pub width: f64,
    /// Joins.
    pub join: Join,
    /// Caps.
    pub cap: Cap,
    /// Miter limit.
    pub miter_limit: f64,
}

/// How a path is filled.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fill {
    /// Straight sRGB RGBA.
    pub color: [f32; 4],
    /// Which windings are inside.
    pub rule: FillRule,
}

/// One thing drawn, in painting order.
#[derive(Debug, Clone, PartialEq)]
pub enum Item {
    /// Contours filled, then stroked.
    Path(Shape),
    /// A line of text.
    Text(Text),
}

/// Contours filled, then stroked.
#[derive(Debug, Clone, PartialEq)]
pub struct Shape {
    /// The contours.
    pub contours: Vec<Contour>,
    /// The fill, if any.
    pub fill: Option<Fill>,
    /// The stroke, if any.
    pub stroke: Option<Stroke>,
}

/// A line of text: `x` by `align`, `y` its vertical centre.
#[derive(Debug, Clone, PartialEq)]
pub struct Text {
    /// The text.
    pub text: String,
    /// Horizontal position.
    pub x: f64,
    /// Vertical centre.
    pub y: f64,
    /// Em size in pixels (the font's, not the label's line height).
    pub size: f64,
    /// Straight sRGB RGBA.
    pub color: [f32; 4],
    /// What `x` is.
    pub align: Align,
}

/// A scene's picture as vector items.
#[derive(Debug, Clone, PartialEq)]
pub struct Drawing {
    /// Image width and height in pixels.
    pub size: [u32; 2],
    /// Straight sRGB RGBA.
    pub background: [f32; 4],
    /// What is drawn, in order.
    pub items: Vec<Item>,
}

/// The Bernstein control points of the power coefficients `a` (see the module documentation),
/// as the lowest-degree segment they are: a line, a quadratic or a cubic.
pub fn bernstein(a: [DVec3; 4]) -> (DVec3, Vec<DVec3>) {
    if a[3] == DVec3::ZERO && a[2] == DVec3::ZERO {
        (a[0], vec![a[0] + a[1]])
    } else if a[3] == DVec3::ZERO {
        (a[0], vec![a[0] + a[1] / 2.0, a[0] + a[1] + a[2]])
    } else {
        (
            a[0],
            vec![
                a[0] + a[1] / 3.0,
                a[0] + a[1] * (2.0 / 3.0) + a[2] / 3.0,
                a[0] + a[1] + a[2] + a[3],
            ],
        )
    }
}

/// A scene's picture: its curves as [`drawn`](picture::drawn_curves) (control polygons, painter's
/// order), each one's fill (its own, or its group's at the group's first filled curve) under its
/// stroke, then the markers, then `labels` (the title and legend).
pub fn drawing(scene: &ValidScene, labels: &[Label]) -> Result<Drawing, Error> {
    let curves = picture::drawn_curves(scene);
    let projection = Frame::of(scene);
    // Orthographic views are affine maps too: Bézier control points map with them.
    let exact = scene.camera.is_none_or(|c| c.is_orthographic());
    let extras = curves
        .iter()
        .any(|c| matches!(c.style.paint, Paint::Speed { .. }));
    let t = crate::cpu::try_tessellate_with(&curves, Options { extras })?;
    let contours: Vec<Vec<Contour>> = curves
        .iter()
        .enumerate()
        .map(
            |(i, c)| match exact.then(|| exact_contour(c, &projection)).flatten() {
                Some(contour) => vec![contour],
                None => polyline_contours(&t, i, c.ends == Ends::Closed, &projection),
            },
        )
        .collect();
    let mut groups: std::collections::HashMap<i64, Vec<usize>> = Default::default();
    for (i, c) in curves.iter().enumerate() {
        if let Some(g) = c.style.fill_group {
            groups.entry(g).or_default().push(i);
        }
    }
    let mut items = Vec::new();
    for (i, c) in curves.iter().enumerate() {
        let fill = match c.style.fill_group {
            Some(g) => {
                let members = &groups[&g];
                match members.iter().find(|&&j| curves[j].style.fill.is_some()) {
                    Some(&l) if l == i => {
                        let all = members.iter().flat_map(|&j| contours[j].clone()).collect();
                        curves[l].style.fill.map(|f| (all, f))
                    }
                    _ => None,
                }
            }
            None => c.style.fill.map(|f| (contours[i].clone(), f)),
        };
        let fill = fill.map(|(contours, f)| {
            let contours: Vec<Contour> = contours
                .into_iter()
                .map(|mut k| {
                    k.closed = true;
                    k
                })
                .collect();
            (
                contours,
                Fill {
                    color: f.color,
                    rule: f.rule,
                },
            )
        });
        let stroke = c.style.stroke.then_some(Stroke {
            color: c.color,
            width: c.style.width,
            join: c.style.join,
            cap: c.style.cap,
            miter_limit: c.style.miter_limit,
        });
        let varying = !matches!(c.style.paint, Paint::Solid);
        // A curve with its own fill and a solid stroke is one path, as an SVG would write it.
        match (fill, stroke) {
            (Some((fc, f)), Some(s)) if c.style.fill_group.is_none() && !varying => {
                items.push(Item::Path(Shape {
                    contours: fc,
                    fill: Some(f),
                    stroke: Some(s),
                }))
            }
            (fill, stroke) => {
                if let Some((fc, f)) = fill {
                    items.push(Item::Path(Shape {
                        contours: fc,
                        fill: Some(f),
                        stroke: None,
                    }));
                }
                match stroke {
                    Some(s) if varying => pieces(c, &t, i, s, &projection, &mut items),
                    Some(s) => items.push(Item::Path(Shape {
                        contours: contours[i].clone(),
                        fill: None,
                        stroke: Some(s),
                    })),
                    None => {}
                }
            }
        }
    }
    // The curves' items so far are in the frame's units: clipped to its guard box, then mapped
    // to pixels.
    for item in &mut items {
        if let Item::Path(shape) = item {
            shape.contours = std::mem::take(&mut shape.contours)
                .into_iter()
                .filter_map(|k| projection.clip(k))
                .map(|k| projection.in_pixels(k))
                .collect();
        }
    }
    for m in picture::markers(&curves) {
        let Some(centre) = projection.pre(m.position) else {
            continue;
        };
        if !projection.inside(centre) {
            continue;
        }
        let centre = projection.post(centre);
        let item = if m.ring > 0.0 {
            let ring = m.ring.min(m.radius);
            Item::Path(Shape {
                contours: vec![circle(centre, m.radius - 0.5 * ring)],
                fill: None,
                stroke: Some(Stroke {
                    color: m.color,
                    width: ring,
                    join: Join::Round,
                    cap: Cap::Butt,
                    miter_limit: 4.0,
                }),
            })
        } else {
            Item::Path(Shape {
                contours: vec![circle(centre, m.radius)],
                fill: Some(Fill {
                    color: m.color,
                    rule: FillRule::Nonzero,
                }),
                stroke: None,
            })
        };
        items.push(item);
    }
    for l in labels {
        let (x, y, size) = (f64::from(l.x), f64::from(l.y), f64::from(l.size));
        if l.text.is_empty() {
            // A rectangle: left edge at x, centred on y, `size` high.
            let (w, h) = (f64::from(l.width), size);
            let (x0, y0) = (x, y - h / 2.0);
            items.push(Item::Path(Shape {
                contours: vec![Contour {
                    start: [x0, y0],
                    segments: vec![
                        Segment::Line([x0 + w, y0]),
                        Segment::Line([x0 + w, y0 + h]),
                        Segment::Line([x0, y0 + h]),
                    ],
                    closed: true,
                }],
                fill: Some(Fill {
                    color: l.color,
                    rule: FillRule::Nonzero,
                }),
                stroke: None,
            }));
        } else {
            items.push(Item::Text(Text {
                text: l.text.clone(),
                x,
                y,
                size: f64::from(crate::text::em_size(l.size)),
                color: l.color,
                align: l.align,
            }));
        }
    }
    Ok(Drawing {
        size: [scene.width, scene.height],
        background: scene.background,
        items,
    })
}

/// The exact contour of a curve of a cubic form through an affine `projection`; `None` for
/// other forms (flattened instead).
fn exact_contour(c: &Curve, projection: &Frame) -> Option<Contour> {
    if c.kind == KindName::Lagrange {
        return None;
    }
    let plan = Plan::new(c);
    let Form::Cubic { basis, stride } = &plan.form else {
        return None;
    };
    // Control points beyond the guard box: the polyline, clipped, instead.
    let px = |p: DVec3| {
        projection
            .pre(plan.origin + p)
            .filter(|q| projection.inside(*q))
    };
    let mut start = None;
    let mut segments = Vec::with_capacity(plan.segments);
    for seg in 0..plan.segments {
        let a = coefficients(basis, *stride, &plan.control, seg);
        let (p0, rest) = bernstein(a);
        if start.is_none() {
            start = Some(px(p0)?);
        }
        let q: Vec<Point> = rest.into_iter().map(px).collect::<Option<_>>()?;
        segments.push(match q[..] {
            [p] => Segment::Line(p),
            [c1, p] => Segment::Quad(c1, p),
            [c1, c2, p] => Segment::Cubic(c1, c2, p),
            _ => return None,
        });
    }
    Some(Contour {
        start: start?,
        segments,
        closed: c.ends == Ends::Closed,
    })
}

/// Curve `i`'s polyline in pixels, one contour per run of vertices in front of the camera.
fn polyline_contours(
    t: &crate::vertex::Tessellation,
    i: usize,
    closed: bool,
    projection: &Frame,
) -> Vec<Contour> {
    let origin = t.origin(i);
    let mut out = Vec::new();
    let mut run: Vec<Point> = Vec::new();
    let flush = |run: &mut Vec<Point>, out: &mut Vec<Contour>| {
        if run.len() >= 2 {
            out.push(Contour {
                start: run[0],
                segments: run[1..].iter().map(|&p| Segment::Line(p)).collect(),
                closed: false,
            });
        }
        run.clear();
    };
    for v in t.curve(i) {
        match projection.pre(origin + DVec3::from(v.position.map(f64::from))) {
            Some(p) => run.push(p),
            None => flush(&mut run, &mut out),
        }
    }
    flush(&mut run, &mut out);
    if closed && out.len() == 1 {
        out[0].closed = true;
    }
    out
}

/// A curve whose colour varies along it: one two-point path per polyline edge, in the colour
/// at the edge's middle (interpolated in linear light, as the renderer does), round-capped so
/// that the pieces meet.
fn pieces(
    c: &Curve,
    t: &crate::vertex::Tessellation,
    i: usize,
    stroke: Stroke,
    projection: &Frame,
    items: &mut Vec<Item>,
) {
    let vs = t.curve(i);
    let colors = picture::curve_colors(c, t, i);
    let origin = t.origin(i);
    let px = |k: usize| projection.pre(origin + DVec3::from(vs[k].position.map(f64::from)));
    for k in 1..vs.len() {
        let (Some(a), Some(b)) = (px(k - 1), px(k)) else {
            continue;
        };
        let (ca, cb) = (colors[k - 1], colors[k]);
        let mid = |j: usize| (ca[j] + cb[j]) / 2.0;
        let color = [
            linear_to_srgb(mid(0)),
            linear_to_srgb(mid(1)),
            linear_to_srgb(mid(2)),
            mid(3),
        ];
        items.push(Item::Path(Shape {
            contours: vec![Contour {
                start: a,
                segments: vec![Segment::Line(b)],
                closed: false,
            }],
            fill: None,
            stroke: Some(Stroke {
                color,
                cap: if k == 1 || k + 1 == vs.len() {
                    stroke.cap
                } else {
                    Cap::Round
                },
                join: Join::Round,
                ..stroke
            }),
        }));
    }
}

/// A circle as four cubic Béziers, each within 2.7·10⁻⁴ of the radius: the control points
/// `κ = 4(√2 − 1)/3` of the radius along the tangents at the quarter points.
fn circle(c: Point, r: f64) -> Contour {
    let k = 4.0 * (std::f64::consts::SQRT_2 - 1.0) / 3.0 * r;
    let [x, y] = c;
    Contour {
        start: [x + r, y],
        segments: vec![
            Segment::Cubic([x + r, y + k], [x + k, y + r], [x, y + r]),
            Segment::Cubic([x - k, y + r], [x - r, y + k], [x - r, y]),
            Segment::Cubic([x - r, y - k], [x - k, y - r], [x, y - r]),
            Segment::Cubic([x + k, y - r], [x + r, y - k], [x + r, y]),
        ],
        closed: true,
    }
}

/// `#rrggbb` of a straight sRGB colour (alpha apart).
pub fn hex(c: [f32; 4]) -> String {
    let b = |v: f32| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
    format!("#{:02x}{:02x}{:02x}", b(c[0]), b(c[1]), b(c[2]))
}

/// How far beyond the image, in pixels, contours are clipped: far past the reach of any
/// stroke (`MAX_WIDTH/2 · MAX_MITER_LIMIT` = 8192 px), so the edges the clip adds along the
/// guard box are never seen, and close enough that every written number is short and finite.
pub const GUARD_PX: f64 = (1u64 << 20) as f64;

/// The units contours are built and clipped in before they become pixels: in a 2D view the
/// offset from the view's corner in scene units (`p − min`, finite wherever `p` lies, where
/// `(p − min)·scale` may overflow for a tiny view), through a camera its pixels (finite ones
/// only). Positions are clipped to the guard box ([`GUARD_PX`] around the image) there, where
/// the arithmetic cannot overflow.
#[derive(Debug, Clone, Copy)]
struct Frame {
    projection: Projection,
    /// The guard box's corners in the frame's units.
    lo: Point,
    hi: Point,
}

impl Frame {
    fn of(scene: &ValidScene) -> Frame {
        let projection = scene.projection();
        let (w, h) = (f64::from(scene.width), f64::from(scene.height));
        let (lo, hi) = match projection {
            Projection::View { scale, .. } => (
                [-GUARD_PX / scale[0], -GUARD_PX / scale[1]],
                [(w + GUARD_PX) / scale[0], (h + GUARD_PX) / scale[1]],
            ),
            Projection::Camera { .. } => ([-GUARD_PX, -GUARD_PX], [w + GUARD_PX, h + GUARD_PX]),
        };
        Frame { projection, lo, hi }
    }

    /// A scene point in the frame's units; `None` behind the camera or where it is not finite.
    fn pre(&self, p: DVec3) -> Option<Point> {
        let q = match self.projection {
            Projection::View { min, .. } => [p.x - min[0], p.y - min[1]],
            Projection::Camera { .. } => self.projection.pixel(p)?.0,
        };
        // Within ±1e300 the clip's differences stay finite.
        q.iter()
            .all(|v| v.is_finite() && v.abs() < 1e300)
            .then_some(q)
    }

    /// A point of the frame in pixels.
    fn post(&self, q: Point) -> Point {
        match self.projection {
            Projection::View { scale, height, .. } => [q[0] * scale[0], height - q[1] * scale[1]],
            Projection::Camera { .. } => q,
        }
    }

    fn inside(&self, q: Point) -> bool {
        (0..2).all(|i| q[i] >= self.lo[i] && q[i] <= self.hi[i])
    }

    /// A contour in pixels.
    fn in_pixels(&self, k: Contour) -> Contour {
        let f = |p: Point| self.post(p);
        Contour {
            start: f(k.start),
            segments: k
                .segments
                .iter()
                .map(|s| match *s {
                    Segment::Line(p) => Segment::Line(f(p)),
                    Segment::Quad(a, p) => Segment::Quad(f(a), f(p)),
                    Segment::Cubic(a, b, p) => Segment::Cubic(f(a), f(b), f(p)),
                })
                .collect(),
            closed: k.closed,
        }
    }

    /// The contour clipped to the guard box (Sutherland–Hodgman, one side of the box after
    /// another): inside it unchanged, each run outside replaced by the box's edge between
    /// where it left and where it came back, so a fill keeps its winding inside the box and a
    /// stroke its every visible pixel. `None` when nothing is left. Contours with curved
    /// segments are whole inside (their control points are, [`exact_contour`]).
    fn clip(&self, k: Contour) -> Option<Contour> {
        let mut pts = vec![k.start];
        let mut curved = false;
        for s in &k.segments {
            match *s {
                Segment::Line(p) => pts.push(p),
                Segment::Quad(_, p) | Segment::Cubic(_, _, p) => {
                    curved = true;
                    pts.push(p)
                }
            }
        }
        if curved || pts.iter().all(|p| self.inside(*p)) {
            return Some(k);
        }
        for axis in 0..2 {
            for (bound, above) in [(self.lo[axis], true), (self.hi[axis], false)] {
                let keep = |p: Point| {
                    if above {
                        p[axis] >= bound
                    } else {
                        p[axis] <= bound
                    }
                };
                let cross = |p: Point, q: Point| {
                    let t = (bound - p[axis]) / (q[axis] - p[axis]);
                    let o = 1 - axis;
                    let mut r = [0.0; 2];
                    r[axis] = bound;
                    r[o] = p[o] + t * (q[o] - p[o]);
                    r
                };
                pts = clip_side(&pts, k.closed, keep, cross);
                if pts.len() < 2 {
                    return None;
                }
            }
        }
        Some(Contour {
            start: pts[0],
            segments: pts[1..].iter().map(|&p| Segment::Line(p)).collect(),
            closed: k.closed,
        })
    }
}

/// One step of Sutherland–Hodgman: the points of the polyline (polygon when `closed`) on the
/// kept side, with the crossing of each edge that crosses the side's line.
fn clip_side(
    pts: &[Point],
    closed: bool,
    keep: impl Fn(Point) -> bool,
    cross: impl Fn(Point, Point) -> Point,
) -> Vec<Point> {
    let mut out = Vec::with_capacity(pts.len() + 2);
    let n = pts.len();
    let (first, mut prev) = if closed {
        (0, pts[n - 1])
    } else {
        if keep(pts[0]) {
            out.push(pts[0]);
        }
        (1, pts[0])
    };
    for &cur in &pts[first..] {
        match (keep(prev), keep(cur)) {
            (true, true) => out.push(cur),
            (true, false) => out.push(cross(prev, cur)),
            (false, true) => {
                out.push(cross(prev, cur));
                out.push(cur);
            }
            (false, false) => {}
        }
        prev = cur;
    }
    out
}
