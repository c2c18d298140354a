//! A scene drawn as coverage strips, in painter's order, on CPU threads: each curve tessellated,
//! projected to pixels, its stroke expanded and scan-converted by the nonzero rule
//! ([`crate::raster`]); control polygons beneath their curves and markers on top. The strips are
//! then composited premultiplied source-over in the target's stored (sRGB-encoded) values: on the
//! CPU ([`Picture::composite`]) or by the GPU (`gpu::composite`).
//!
//! - `composite`: the strips, the picture they make and its compositing;
//! - `order`: painter's order and control polygons;
//! - `colors`: colours along a curve whose paint varies;
//! - `markers`: rings and dots;
//! - `shapes`: a curve's stroke and fill as edges to scan-convert, and their strips;
//! - `schedule`: the threads, and the budget of bytes they share.

mod colors;
mod composite;
mod markers;
mod order;
mod schedule;
mod shapes;

pub use colors::curve_colors;
pub use composite::{over, premultiplied, Picture};
pub use markers::{markers, Marker};
pub use order::{drawn_curves, far_to_near, with_control_polygons};

use crate::error::Error;
use crate::raster::Rasterizer;
use crate::style::Paint;
use crate::vertex::Options;
use crate::view::ValidScene;
use markers::marker_shapes;
use schedule::Budget;
use shapes::{curve_shapes, fill_shapes, Shape};

/// Most bytes a picture's strips and coverage may take (20 a strip, 1 a pixel of solid coverage, 4
/// a pixel of colour and 4 of depth): 1 GiB. The picture holds every shape's coverage until it is
/// composited, so its size is the pixels the curves cover counted with their overlaps (10⁵ strokes
/// 50 px wide and 500 px long over one image are 3 GB); a scene that reaches the budget is refused
/// ([`SceneError::PictureTooLarge`]) with an estimate of the whole, before memory grows further.
/// Below 4 GiB, so that the strips' `u32` offsets hold.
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
    let budget = Budget::new(budget.min(MAX_PICTURE_BYTES));
    let curves = drawn_curves(scene);
    let extras = curves
        .iter()
        .any(|c| matches!(c.style.paint, Paint::Speed { .. }));
    let t = crate::cpu::try_tessellate_with(&curves, Options { extras })?;
    let projection = scene.projection();
    // With this renderer every edge is anti-aliased analytically: msaa asks for it too.
    let antialias = scene.antialias || scene.msaa > 1;
    let (width, height) = (scene.width, scene.height);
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
    let sizes: Vec<usize> = t.ranges.iter().map(|r| r.len()).collect();
    let size = [width, height];
    let mut all = schedule::draw(
        &sizes,
        t.vertices.len(),
        size,
        antialias,
        &budget,
        &shapes_of,
    );
    if let Some(refusal) = budget.refusal(curves.len()) {
        return Err(Error::Scene(refusal));
    }
    // Markers over everything.
    let mut r = Rasterizer::new(width, height);
    for shape in marker_shapes(&markers(&curves), &projection) {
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
