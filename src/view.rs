//! The view that fits what is drawn, and the scene framed in it.
//!
//! Validation of a scene ([`crate::scene`]) checks fields; fitting the default view needs the
//! curves' exact extent (their plans and the CPU evaluator) and the band the title and legend
//! take ([`crate::text`]), so it happens here, above the evaluators: [`Scene::validate`] is
//! [`Scene::to_model`] followed by [`frame`].

use crate::camera::{Camera, Projection};
use crate::error::SceneError;
use crate::kind::KindName;
use crate::scene::*;
use crate::style::{Cap, Join, Markers};
use glam::DVec3;

/// A validated scene, framed: the view fitted and tolerances in scene units.
#[derive(Debug, Clone, PartialEq)]
pub struct ValidScene {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Background RGBA.
    pub background: [f32; 4],
    /// View rectangle `(min, max)` in scene units, aspect matched to the image.
    pub view: ([f64; 2], [f64; 2]),
    /// The curves.
    pub curves: Vec<Curve>,
    /// The perspective camera, if any (then `view` is unused).
    pub camera: Option<Camera>,
    /// Samples per pixel: 1 or 4.
    pub msaa: u32,
    /// Analytic anti-aliasing.
    pub antialias: bool,
    /// The movers of the curves that have one, in curve order (`splinetess animate`).
    pub movers: Vec<Mover>,
    /// The title drawn at the top, if any (drawn by `crate::text`).
    pub title: Option<String>,
    /// Each curve's legend label, if any (same order as `curves`).
    pub labels: Vec<Option<String>>,
}

impl ValidScene {
    /// Where this scene's points land in its image: [`Projection::new`] with its camera (around
    /// the [`bounding_sphere`] of its curves) or its view.
    pub fn projection(&self) -> Projection {
        Projection::new(
            self.camera.as_ref(),
            self.view,
            [self.width, self.height],
            || bounding_sphere(&self.curves),
        )
    }
}

impl Scene {
    /// Checks every field and returns the curves in the form the tessellators take; the error
    /// is the first of [`Scene::validate_all`]'s.
    pub fn validate(&self) -> Result<ValidScene, SceneError> {
        self.validate_all()
            .map_err(|mut problems| problems.swap_remove(0).error)
    }

    /// [`Scene::validate`], with every problem: each scene field's, and each curve's first
    /// error of its geometry, its colour and its style (see [`check`](fn@crate::scene::check)).
    pub fn validate_all(&self) -> Result<ValidScene, Vec<Problem>> {
        self.to_model().map(frame)
    }
}

/// A validated model framed: the scene's view, or the default view fitted around its curves
/// (and its movers, below the title and legend band), and every tolerance converted from
/// pixels to scene units, with the view's larger scene-units-per-pixel or, through a camera,
/// with the pixel size at the nearest control point.
pub fn frame(model: Model) -> ValidScene {
    let Model {
        width,
        height,
        background,
        view,
        mut curves,
        camera,
        msaa,
        antialias,
        movers,
        title,
        labels,
    } = model;
    let view = view.unwrap_or_else(|| {
        // Movers reach half their size beyond the curve.
        let reach = movers.iter().map(|m| m.size / 2.0).fold(0.0, f64::max);
        // The title and legend take a band at the top: the curves fit below it.
        let shown: Vec<&str> = labels.iter().filter_map(|l| l.as_deref()).collect();
        let band = crate::text::top_band(title.as_deref(), &shown, width) as f64;
        let rest = (height as f64 - band).round() as u32;
        if band > 0.0 && rest >= height / 2 {
            let (min, mut max) = view_around(&curves, reach, width, rest);
            max[1] += band * (max[1] - min[1]) / rest as f64;
            (min, max)
        } else {
            view_around(&curves, reach, width, height)
        }
    });
    let units_per_pixel = match &camera {
        None => {
            ((view.1[0] - view.0[0]) / width as f64).max((view.1[1] - view.0[1]) / height as f64)
        }
        Some(cam) => {
            let eye = DVec3::from(cam.eye);
            let nearest = curves
                .iter()
                .flat_map(|c| &c.points)
                .map(|p| (*p - eye).length())
                .fold(f64::INFINITY, f64::min);
            let (centre, radius) = bounding_sphere(&curves);
            let near = ((centre - eye).length() + radius) * 1e-4;
            cam.units_per_pixel(nearest.max(near), height)
        }
    };
    for c in &mut curves {
        if let Sampling::Tolerance(px) = c.sampling {
            c.sampling = Sampling::Tolerance(px * units_per_pixel);
        }
    }
    ValidScene {
        width,
        height,
        background,
        view,
        curves,
        camera,
        msaa,
        antialias,
        movers,
        title,
        labels,
    }
}

/// Centre and radius of a sphere around every control point (the box's circumsphere).
pub fn bounding_sphere(curves: &[Curve]) -> (DVec3, f64) {
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    for p in curves.iter().flat_map(|c| &c.points) {
        lo = lo.min(*p);
        hi = hi.max(*p);
    }
    if !lo.is_finite() {
        return (DVec3::ZERO, 1.0);
    }
    ((lo + hi) * 0.5, ((hi - lo) * 0.5).length().max(1e-9))
}

/// The view that fits what is drawn: the bounding box of the curves themselves (each cubic
/// segment's exact extremes, where `f′(u) = 0` per axis; Lagrange spans sampled 64 times),
/// and of the control points where rings or the control polygon show them, plus
/// [`VIEW_MARGIN`] of its size and the pixels that strokes and markers reach beyond it, widened
/// to the image's aspect ratio. Degenerate boxes (no points, one point, a vertical line) get a
/// unit extent.
pub fn default_view(curves: &[Curve], width: u32, height: u32) -> ([f64; 2], [f64; 2]) {
    view_around(curves, 0.0, width, height)
}

/// [`default_view`] with at least `min_reach` pixels around the curves (movers).
fn view_around(curves: &[Curve], min_reach: f64, width: u32, height: u32) -> ([f64; 2], [f64; 2]) {
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    // Pixels drawn beyond the box, on every side.
    let mut reach = if min_reach > 0.0 {
        min_reach + 1.0
    } else {
        0.0
    };
    // The curves' boxes in runs on all threads (min and max do not depend on the order).
    let threads = crate::parallel::threads();
    let per = curves.len().div_ceil(threads).max(BOUNDS_RUN);
    let boxes = crate::parallel::run_jobs(curves.chunks(per).collect(), |run: &[Curve]| {
        run.iter().map(curve_bounds).fold(EMPTY_BOX, join_boxes)
    });
    (lo, hi) = boxes.into_iter().fold((lo, hi), join_boxes);
    for c in curves {
        let st = &c.style;
        let hw = st.width.max(1.0) / 2.0;
        let mut r = match (st.join, st.cap) {
            (Join::Miter, _) => hw * st.miter_limit,
            (_, Cap::Square) => hw * std::f64::consts::SQRT_2,
            _ => hw,
        };
        if st.markers != Markers::None {
            r = r.max(st.marker_size / 2.0);
        }
        if st.markers.points() || st.control_polygon {
            for p in control_positions(c) {
                lo = lo.min(*p);
                hi = hi.max(*p);
            }
        }
        // Anti-aliasing adds a pixel.
        reach = reach.max(r + 1.0);
    }
    if !lo.is_finite() {
        lo = DVec3::splat(-1.0);
        hi = DVec3::splat(1.0);
    }
    let centre = (lo + hi) * 0.5;
    let mut size = (hi - lo) * (1.0 + 2.0 * VIEW_MARGIN);
    let aspect = width as f64 / height as f64;
    if size.x <= 0.0 && size.y <= 0.0 {
        size.x = 1.0;
        size.y = 1.0;
    }
    // A view narrower than f64 resolves at its centre rounds to `min = max` (a short line at
    // x = 1e15: pixels per unit infinite, positions NaN): each side at least
    // `MIN_VIEW_RESOLUTION` of the centre's largest coordinate (2¹⁶ steps of f64 across), and
    // wide enough that `pixels / size` stays finite.
    let floor = (centre.x.abs().max(centre.y.abs()) * MIN_VIEW_RESOLUTION).max(MIN_VIEW_SIZE);
    size.x = size.x.max(floor);
    size.y = size.y.max(floor);
    // `reach` pixels on both sides of the content: size / (1 − 2·reach/pixels), at most ×10
    // (strokes wider than the image stay cut).
    size.x /= (1.0 - 2.0 * reach / width as f64).max(0.1);
    size.y /= (1.0 - 2.0 * reach / height as f64).max(0.1);
    if size.x < size.y * aspect {
        size.x = size.y * aspect;
    } else {
        size.y = size.x / aspect;
    }
    (
        [centre.x - size.x / 2.0, centre.y - size.y / 2.0],
        [centre.x + size.x / 2.0, centre.y + size.y / 2.0],
    )
}

/// The control points that are positions (the derivative entries of `quadratic-derivatives`
/// are vectors).
pub fn control_positions(c: &Curve) -> impl Iterator<Item = &DVec3> {
    let step = if c.kind == KindName::QuadraticDerivatives {
        3
    } else {
        1
    };
    c.points.iter().step_by(step)
}

/// Corners of the box around the curve itself.
/// Curves (or segments of one curve) per run of [`view_around`]'s threads: below that a thread
/// costs more than it saves.
const BOUNDS_RUN: usize = 4096;

/// Smallest side of a fitted view relative to its centre's coordinates: `2⁻³⁶`, so that the
/// view spans `2¹⁶` steps of f64 and `min < max` after rounding.
pub const MIN_VIEW_RESOLUTION: f64 = 1.0 / (1u64 << 36) as f64;

/// Smallest side of a fitted view in scene units: `16384 / size` (the widest image) stays
/// finite far above it.
pub const MIN_VIEW_SIZE: f64 = 1e-290;

/// The box that contains nothing.
const EMPTY_BOX: (DVec3, DVec3) = (DVec3::INFINITY, DVec3::NEG_INFINITY);

fn join_boxes(a: (DVec3, DVec3), b: (DVec3, DVec3)) -> (DVec3, DVec3) {
    (a.0.min(b.0), a.1.max(b.1))
}

/// The bounding box of curve `c`, its segments in runs on all threads when it has many.
fn curve_bounds(c: &Curve) -> (DVec3, DVec3) {
    if c.points.is_empty() {
        return EMPTY_BOX;
    }
    let plan = crate::lower::Plan::new(c);
    let threads = crate::parallel::threads();
    let runs = crate::parallel::runs(plan.segments, threads, BOUNDS_RUN);
    let boxes = crate::parallel::run_jobs(runs, |r| segment_bounds(&plan, r));
    let (lo, hi) = boxes.into_iter().fold(EMPTY_BOX, join_boxes);
    // The plan is relative to the curve's origin.
    (lo + plan.origin, hi + plan.origin)
}

/// The bounding box of segments `range` of `plan`, relative to its origin.
fn segment_bounds(plan: &crate::lower::Plan, range: std::ops::Range<usize>) -> (DVec3, DVec3) {
    use crate::lower::{coefficients, Form};
    let (mut lo, mut hi) = EMPTY_BOX;
    match &plan.form {
        Form::Cubic { basis, stride } => {
            for seg in range {
                let a = coefficients(basis, *stride, &plan.control, seg);
                // The segment lies in the hull of its Bézier points: when that is inside the
                // box with a margin far above any rounding, the box cannot grow here.
                let bezier = [
                    a[0],
                    a[0] + a[1] / 3.0,
                    a[0] + (2.0 * a[1] + a[2]) / 3.0,
                    a[0] + a[1] + a[2] + a[3],
                ];
                let margin = 1e-9 * (a[0].abs() + a[1].abs() + a[2].abs() + a[3].abs());
                let (hull_lo, hull_hi) = bezier
                    .iter()
                    .fold(EMPTY_BOX, |(l, h), b| (l.min(*b), h.max(*b)));
                if (hull_lo - margin).cmpge(lo).all() && (hull_hi + margin).cmple(hi).all() {
                    continue;
                }
                let at = |u: f64| a[0] + u * (a[1] + u * (a[2] + u * a[3]));
                let mut add = |u: f64| {
                    let p = at(u);
                    lo = lo.min(p);
                    hi = hi.max(p);
                };
                add(0.0);
                add(1.0);
                // Roots of f′(u) = a₁ + 2a₂u + 3a₃u² in (0, 1), axis by axis.
                let (a1, a2, a3) = (a[1].to_array(), a[2].to_array(), a[3].to_array());
                for ((c0, l), q) in a1.iter().zip(&a2).zip(&a3) {
                    let (q, l, c0) = (3.0 * q, 2.0 * l, *c0);
                    let roots: [f64; 2] = if q.abs() < 1e-12 * (l.abs() + c0.abs()).max(1e-300) {
                        [if l != 0.0 { -c0 / l } else { -1.0 }, -1.0]
                    } else {
                        let disc = l * l - 4.0 * q * c0;
                        if disc < 0.0 {
                            [-1.0, -1.0]
                        } else {
                            let r = disc.sqrt();
                            [(-l - r) / (2.0 * q), (-l + r) / (2.0 * q)]
                        }
                    };
                    for u in roots {
                        if u > 0.0 && u < 1.0 {
                            add(u);
                        }
                    }
                }
            }
        }
        // Rational segments too: a box by dense samples (their hull's would be too large).
        Form::Lagrange { .. } | Form::Rational { .. } => {
            let eval = crate::cpu::Evaluator::new(plan);
            for seg in range {
                for k in 0..=64 {
                    let p = eval.eval(seg, k as f64 / 64.0).p;
                    lo = lo.min(p);
                    hi = hi.max(p);
                }
            }
        }
    }
    (lo, hi)
}
