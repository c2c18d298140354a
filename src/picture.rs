//! A scene drawn as coverage strips, in painter's order, on CPU threads: each curve tessellated,
//! projected to pixels, its stroke expanded and scan-converted by the nonzero rule
//! ([`crate::raster`]); control polygons beneath their curves and markers on top. The strips are
//! then composited premultiplied source-over in the target's stored (sRGB-encoded) values: on the
//! CPU ([`Picture::composite`]) or by the GPU (`gpu::composite`).

use crate::camera::{Camera, Projection};
use crate::error::Error;
use crate::kind::{Ends, KindName};
use crate::plan::Plan;
use crate::raster::coverage::lerp_at;
use crate::raster::{
    self, arc_lengths, outline_reach, Along, Edge, FillRule, Polyline, Rasterizer, Run, StrokeStyle,
};
use crate::scene::Curve;
use crate::srgb::{linear_to_srgb, srgb_to_linear};
use crate::style::{speed_extent, Paint};
use crate::vertex::Options;
use crate::view::ValidScene;
use glam::DVec3;

/// A run of pixels in one row with their coverage (`Strip` in `shaders/composite.wgsl`, 20 bytes).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Strip {
    /// First pixel.
    pub x: u32,
    /// Row.
    pub y: u32,
    /// Pixels.
    pub len: u32,
    /// Solid: the first coverage byte in [`Picture::alphas`]; varying paint (`color == 0`):
    /// the first premultiplied colour in [`Picture::colors`].
    pub offset: u32,
    /// The paint, premultiplied RGBA8 (`r` in the low byte), to scale by each pixel's
    /// coverage; 0 where every pixel has its own colour in [`Picture::colors`].
    pub color: u32,
}

/// A scene as strips in painter's order.
#[derive(Debug, Clone, Default)]
pub struct Picture {
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// The background, premultiplied RGBA8.
    pub background: [u8; 4],
    /// The strips, composited in order.
    pub strips: Vec<Strip>,
    /// Coverage bytes of solid strips.
    pub alphas: Vec<u8>,
    /// Premultiplied colours of the pixels of varying strips (RGBA8, `r` in the low byte).
    pub colors: Vec<u32>,
    /// Through a camera: the depth (clip z/w) of each pixel of [`Picture::colors`]; the
    /// composite keeps the nearest (`LessEqual`, as a depth buffer does); else empty.
    pub depths: Vec<f32>,
}

fn pack(c: [u8; 4]) -> u32 {
    u32::from_le_bytes(c)
}

/// `round(a·b/255)` in integers.
#[inline]
fn mul255(a: u32, b: u32) -> u32 {
    let t = a * b + 128;
    (t + (t >> 8)) >> 8
}

/// Straight sRGB-encoded RGBA in [0, 1] to premultiplied RGBA8.
pub fn premultiplied(c: [f32; 4]) -> [u8; 4] {
    let a = c[3].clamp(0.0, 1.0);
    let q = |v: f32| (v.clamp(0.0, 1.0) * 255.0 + 0.5) as u8;
    [q(c[0] * a), q(c[1] * a), q(c[2] * a), q(a)]
}

/// Premultiplied RGBA8 `src` scaled by `coverage`/255, over `dst`.
#[inline]
pub fn over(dst: &mut [u8], src: u32, coverage: u32) {
    let s = src.to_le_bytes();
    let sa = mul255(u32::from(s[3]), coverage);
    let keep = 255 - sa;
    for c in 0..4 {
        let sc = mul255(u32::from(s[c]), coverage);
        dst[c] = (sc + mul255(u32::from(dst[c]), keep)).min(255) as u8;
    }
}

impl Picture {
    /// The image, premultiplied RGBA8, row by row: the background, then every strip over it in
    /// order.
    pub fn composite(&self) -> Vec<u8> {
        let (w, h) = (self.width as usize, self.height as usize);
        let mut image = Vec::with_capacity(w * h * 4);
        for _ in 0..w * h {
            image.extend_from_slice(&self.background);
        }
        let threads = crate::parallel::threads().min(h.max(1));
        let band = h.div_ceil(threads.max(1)).max(1);
        let bands: Vec<(usize, &mut [u8])> = image.chunks_mut(band * w * 4).enumerate().collect();
        crate::parallel::run_jobs(bands, |(b, pixels)| {
            let rows = (b * band) as u32..((b + 1) * band) as u32;
            self.composite_rows(rows, pixels);
        });
        image
    }

    /// Composites the strips of `rows` into `pixels`, which hold those rows.
    pub fn composite_rows(&self, rows: std::ops::Range<u32>, pixels: &mut [u8]) {
        let w = self.width as usize;
        let mut depth = if self.depths.is_empty() {
            Vec::new()
        } else {
            vec![1.0f32; w * rows.len()]
        };
        for s in &self.strips {
            if !rows.contains(&s.y) {
                continue;
            }
            let row = (s.y - rows.start) as usize * w;
            let (x, n, o) = (s.x as usize, s.len as usize, s.offset as usize);
            let px = &mut pixels[(row + x) * 4..(row + x + n) * 4];
            if s.color != 0 {
                for (p, &a) in px.chunks_exact_mut(4).zip(&self.alphas[o..o + n]) {
                    over(p, s.color, u32::from(a));
                }
            } else if depth.is_empty() {
                for (p, &c) in px.chunks_exact_mut(4).zip(&self.colors[o..o + n]) {
                    over(p, c, 255);
                }
            } else {
                let z = &mut depth[row + x..row + x + n];
                let colors = self.colors[o..o + n].iter().zip(&self.depths[o..o + n]);
                for ((p, (&c, &d)), z) in px.chunks_exact_mut(4).zip(colors).zip(z) {
                    if d <= *z {
                        over(p, c, 255);
                        *z = d;
                    }
                }
            }
        }
    }
}

/// The curves in painter's order for a camera: farthest first, by the distance from the eye to
/// the centroid of their control points, or (orthographic) the centroid's depth along the view
/// direction (stable, so equal distances keep the scene's order).
pub fn far_to_near(curves: &[Curve], camera: &Camera) -> Vec<Curve> {
    let eye = DVec3::from(camera.eye);
    let ahead = (DVec3::from(camera.target) - eye).normalize_or_zero();
    let distance = |c: &Curve| {
        let n = c.points.len().max(1) as f64;
        let d = c.points.iter().sum::<DVec3>() / n - eye;
        if camera.is_orthographic() {
            d.dot(ahead)
        } else {
            d.length()
        }
    };
    let mut keyed: Vec<(f64, &Curve)> = curves.iter().map(|c| (distance(c), c)).collect();
    keyed.sort_by(|a, b| b.0.total_cmp(&a.0));
    keyed.into_iter().map(|(_, c)| c.clone()).collect()
}

/// The curves as drawn: each one with `control_polygon` preceded by its control polygon, a
/// 1-px linear curve through its control positions (closed with it), in
/// [`crate::style::CONTROL_POLYGON_COLOR`].
pub fn with_control_polygons(curves: &[Curve]) -> Vec<Curve> {
    let mut out = Vec::with_capacity(curves.len());
    for c in curves {
        if c.style.control_polygon {
            let ends = match c.ends {
                Ends::Closed => Ends::Closed,
                _ => Ends::Open,
            };
            let points: Vec<DVec3> = crate::view::control_positions(c).copied().collect();
            if points.len() >= 2 {
                let mut p = Curve::new(KindName::Linear, ends, points, vec![]);
                p.sampling = crate::scene::Sampling::PerSegment(1);
                p.color = crate::style::CONTROL_POLYGON_COLOR;
                p.style.width = 1.0;
                out.push(p);
            }
        }
        out.push(c.clone());
    }
    out
}

/// The curves of a scene in the order they are drawn.
pub fn drawn_curves(scene: &ValidScene) -> Vec<Curve> {
    let polygons = scene.curves.iter().any(|c| c.style.control_polygon);
    let drawn = if polygons {
        with_control_polygons(&scene.curves)
    } else {
        scene.curves.clone()
    };
    match &scene.camera {
        Some(cam) => far_to_near(&drawn, cam),
        None => drawn,
    }
}

/// A marker: a disc (`ring == 0`) or a ring of width `ring` inside `radius`, in pixels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Marker {
    /// Centre in the scene.
    pub position: DVec3,
    /// Outer radius in pixels.
    pub radius: f64,
    /// Straight sRGB RGBA.
    pub color: [f32; 4],
    /// Ring width in pixels; 0 for a disc.
    pub ring: f64,
}

/// Rings at control points and dots at segment joints, as each curve's `markers` asks: rings in
/// the curve's colour, dots 60 % of the way to white so they show on the stroke.
pub fn markers(curves: &[Curve]) -> Vec<Marker> {
    let mut out = Vec::new();
    for c in curves {
        let m = c.style.markers;
        let size = c.style.marker_size;
        let color = match c.style.paint {
            Paint::Gradient { from, .. } => from,
            _ => c.color,
        };
        if m.joints() && !c.points.is_empty() {
            let plan = Plan::new(c);
            let eval = crate::cpu::Evaluator::new(&plan);
            let light = [0, 1, 2, 3].map(|k| {
                if k == 3 {
                    color[3]
                } else {
                    color[k] + (1.0 - color[k]) * 0.6
                }
            });
            let dot = |p: DVec3| Marker {
                position: p,
                radius: size * 0.3,
                color: light,
                ring: 0.0,
            };
            for seg in 0..plan.segments {
                out.push(dot(plan.origin + eval.eval(seg, 0.0).p));
            }
            // A closed curve's last joint is its first.
            if plan.segments > 0 && c.ends != Ends::Closed {
                out.push(dot(plan.origin + eval.eval(plan.segments - 1, 1.0).p));
            }
        }
        if m.points() {
            let step = if c.kind == KindName::QuadraticDerivatives {
                3
            } else {
                1
            };
            for p in c.points.iter().step_by(step) {
                out.push(Marker {
                    position: *p,
                    radius: size * 0.5,
                    color,
                    ring: (size * 0.2).max(1.2),
                });
            }
        }
    }
    out
}

/// Vertices below which a curve is never split into bands of rows.
const BIG_CURVE: usize = 20_000;

/// One shape to scan-convert: its edges, its rule, and its paint.
#[derive(Clone)]
struct Shape {
    edges: Vec<Edge>,
    rule: FillRule,
    paint: ShapePaint,
}

#[derive(Clone)]
enum ShapePaint {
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
struct Part {
    strips: Vec<Strip>,
    alphas: Vec<u8>,
    colors: Vec<u32>,
    depths: Vec<f32>,
}

impl Part {
    fn add(&mut self, r: &mut Rasterizer, shape: &Shape, antialias: bool) {
        let rows = 0..r.height();
        self.add_rows(r, shape, antialias, rows);
    }

    /// Adds the strips of `shape` in `rows`.
    fn add_rows(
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
    fn bytes(&self) -> u64 {
        (self.strips.len() * std::mem::size_of::<Strip>()
            + self.alphas.len()
            + 4 * (self.colors.len() + self.depths.len())) as u64
    }

    /// Appends `other`, its offsets moved past what `self` holds.
    fn append(&mut self, other: Part) {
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

/// The straight sRGB RGBA at `t` vertices along a polyline with per-vertex colours in linear
/// light: interpolated in linear light, then encoded.
fn paint_along(colors: &[[f32; 4]], t: f32) -> [f32; 4] {
    let last = colors.len().saturating_sub(1);
    let t = t.clamp(0.0, last as f32);
    let i = (t.floor() as usize).min(last);
    let f = t - i as f32;
    let (a, b) = (colors[i], colors[(i + 1).min(last)]);
    let l = |c: usize| a[c] + (b[c] - a[c]) * f;
    [
        linear_to_srgb(l(0)),
        linear_to_srgb(l(1)),
        linear_to_srgb(l(2)),
        l(3),
    ]
}

/// Per-vertex colours (linear light, straight alpha) of curve `i` of `t`, `c`: its paint at
/// each vertex's parameter or speed (speeds from 0, or the paint's range, to the fastest).
pub fn curve_colors(c: &Curve, t: &crate::vertex::Tessellation, i: usize) -> Vec<[f32; 4]> {
    let params: Vec<f32> = t.curve(i).iter().map(|v| v.param).collect();
    let ex = t.curve_extras(i);
    let speeds: Vec<f32> = ex.iter().map(|e| e.speed()).collect();
    let range = match c.style.paint {
        Paint::Speed { range: Some(r), .. } => r,
        _ => speed_extent(ex).unwrap_or([0.0, 1.0]),
    };
    vertex_colors(c, &params, &speeds, range)
}

/// Per-vertex colours (linear light, straight alpha) of a curve with a paint that varies.
fn vertex_colors(c: &Curve, params: &[f32], speeds: &[f32], range: [f64; 2]) -> Vec<[f32; 4]> {
    let lin = |c: [f32; 4]| {
        [
            srgb_to_linear(c[0]),
            srgb_to_linear(c[1]),
            srgb_to_linear(c[2]),
            c[3],
        ]
    };
    match c.style.paint {
        Paint::Gradient { from, to } => {
            let (a, b) = (lin(from), lin(to));
            let (p0, p1) = (
                params.first().copied().unwrap_or(0.0),
                params.last().copied().unwrap_or(0.0),
            );
            params
                .iter()
                .map(|&p| {
                    let f = if p1 != p0 {
                        ((p - p0) / (p1 - p0)).clamp(0.0, 1.0)
                    } else {
                        0.0
                    };
                    std::array::from_fn(|k| a[k] + (b[k] - a[k]) * f)
                })
                .collect()
        }
        Paint::Speed { map, .. } => speeds
            .iter()
            .map(|&s| {
                let f = (s as f64 - range[0]) / (range[1] - range[0]).max(1e-30);
                let rgb = map.sample(f);
                lin([rgb[0], rgb[1], rgb[2], c.color[3]])
            })
            .collect(),
        Paint::Solid => vec![lin(c.color); params.len()],
    }
}

/// Most bytes a picture's strips and coverage may take ([`Part::bytes`]): 1 GiB. The picture
/// holds every shape's coverage until it is composited, so its size is the pixels the curves
/// cover counted with their overlaps (10⁵ strokes 50 px wide and 500 px long over one image
/// are 3 GB); a scene that reaches the budget is refused ([`SceneError::PictureTooLarge`])
/// with an estimate of the whole, before memory grows further. Below 4 GiB, so that the
/// strips' `u32` offsets hold.
///
/// [`SceneError::PictureTooLarge`]: crate::error::SceneError::PictureTooLarge
pub const MAX_PICTURE_BYTES: u64 = 1 << 30;
const _: () = assert!(MAX_PICTURE_BYTES < 1 << 32);

/// Draws a validated scene into strips: strokes in painter's order (control polygons beneath
/// their curves), then markers; refused past [`MAX_PICTURE_BYTES`].
pub fn paint(scene: &ValidScene) -> Result<Picture, Error> {
    paint_within(scene, MAX_PICTURE_BYTES)
}

/// [`paint`] with a budget of `budget` bytes (at most [`MAX_PICTURE_BYTES`]) for the strips
/// and coverage: the curves are drawn until their picture reaches it (each thread stops after
/// its current curve), then [`SceneError::PictureTooLarge`] estimates the whole picture as
/// `bytes · curves / drawn`.
///
/// [`SceneError::PictureTooLarge`]: crate::error::SceneError::PictureTooLarge
pub fn paint_within(scene: &ValidScene, budget: u64) -> Result<Picture, Error> {
    use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering::Relaxed};
    let budget = budget.min(MAX_PICTURE_BYTES);
    let (used, drawn, over) = (
        AtomicU64::new(0),
        AtomicUsize::new(0),
        AtomicBool::new(false),
    );
    // Counts what a curve's shapes added; false once the budget is reached.
    let count = |grew: u64, curve_done: bool| {
        let total = used.fetch_add(grew, Relaxed) + grew;
        if curve_done {
            drawn.fetch_add(1, Relaxed);
        }
        if total > budget {
            over.store(true, Relaxed);
        }
        !over.load(Relaxed)
    };
    let curves = drawn_curves(scene);
    let extras = curves
        .iter()
        .any(|c| matches!(c.style.paint, Paint::Speed { .. }));
    let t = crate::cpu::try_tessellate_with(&curves, Options { extras })?;
    let projection = scene.projection();
    // With this renderer every edge is anti-aliased analytically: msaa asks for it too.
    let antialias = scene.antialias || scene.msaa > 1;
    let (width, height) = (scene.width, scene.height);
    let threads = crate::parallel::threads();
    let fills = fill_shapes(&curves, &t, &projection);
    // Every shape of a curve, its fill first.
    let shapes_of = |i: usize, out: &mut dyn FnMut(&Shape)| {
        if let Some(fill) = fills.get(&i) {
            out(fill);
        }
        if curves[i].style.stroke {
            curve_shapes(&curves[i], &t, i, &projection, &mut |shape| out(&shape));
        }
    };
    // A curve with more vertices than a thread's share is drawn by all threads, in bands of
    // rows; runs of the other curves are split among the threads by vertex counts.
    let share = (t.vertices.len() / threads).max(BIG_CURVE);
    let big = |i: usize| threads > 1 && t.ranges[i].len() > share;
    let mut all = Part::default();
    let mut i = 0;
    while i < curves.len() {
        if big(i) {
            let mut shapes = Vec::new();
            shapes_of(i, &mut |s| shapes.push(s.clone()));
            for shape in &shapes {
                let bands = crate::parallel::runs(height as usize, threads, 16);
                let parts = crate::parallel::run_jobs(bands, |rows| {
                    let mut r = Rasterizer::new(width, height);
                    let mut part = Part::default();
                    if !over.load(Relaxed) {
                        part.add_rows(&mut r, shape, antialias, rows.start as u32..rows.end as u32);
                        count(part.bytes(), false);
                    }
                    part
                });
                for p in parts {
                    all.append(p);
                }
            }
            drawn.fetch_add(1, Relaxed);
            if over.load(Relaxed) {
                break;
            }
            i += 1;
            continue;
        }
        let end = (i..curves.len()).find(|&j| big(j)).unwrap_or(curves.len());
        let total: usize = t.ranges[i..end]
            .iter()
            .map(|r| r.len())
            .sum::<usize>()
            .max(1);
        let mut jobs = Vec::new();
        let (mut start, mut acc) = (i, 0usize);
        for j in i..end {
            acc += t.ranges[j].len();
            if acc * threads >= total * (jobs.len() + 1) || j + 1 == end {
                jobs.push(start..j + 1);
                start = j + 1;
            }
        }
        let parts = crate::parallel::run_jobs(jobs, |range| {
            let mut r = Rasterizer::new(width, height);
            let mut part = Part::default();
            for k in range {
                let before = part.bytes();
                shapes_of(k, &mut |shape| part.add(&mut r, shape, antialias));
                if !count(part.bytes() - before, true) {
                    break;
                }
            }
            part
        });
        for p in parts {
            all.append(p);
        }
        if over.load(Relaxed) {
            break;
        }
        i = end;
    }
    if over.load(Relaxed) {
        let (bytes, drawn) = (used.load(Relaxed), drawn.load(Relaxed).max(1));
        return Err(Error::Scene(crate::error::SceneError::PictureTooLarge {
            estimate: bytes.saturating_mul(curves.len() as u64) / drawn as u64,
            drawn,
            curves: curves.len(),
            bytes,
            budget,
        }));
    }
    // Markers over everything.
    let mut r = Rasterizer::new(width, height);
    for m in markers(&curves) {
        let Some((c, _)) = projection.pixel(m.position) else {
            continue;
        };
        let mut circle = Vec::new();
        let mut edges = Vec::new();
        if m.ring > 0.0 {
            let ring = m.ring.min(m.radius);
            raster::outline::circle(c, m.radius - 0.5 * ring, &mut circle);
            let style = StrokeStyle {
                width: ring,
                join: crate::style::Join::Round,
                cap: crate::style::Cap::Butt,
                miter_limit: 4.0,
                closed: true,
            };
            raster::stroke(&circle, &style, &mut edges);
        } else {
            raster::outline::circle(c, m.radius, &mut circle);
            raster::contour(&circle, &mut edges);
        }
        let shape = Shape {
            edges,
            rule: FillRule::Nonzero,
            paint: ShapePaint::Solid(pack(premultiplied(m.color))),
        };
        all.add(&mut r, &shape, antialias);
    }
    Ok(Picture {
        width,
        height,
        background: premultiplied(scene.background),
        strips: all.strips,
        alphas: all.alphas,
        colors: all.colors,
        depths: all.depths,
    })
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
fn fill_shapes(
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
fn curve_shapes(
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
