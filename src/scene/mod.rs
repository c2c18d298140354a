//! The scene format: JSON in, validated curves out.
//!
//! - [`format`](mod@format): the serde types of a scene file;
//! - `schema` (the `schema` feature): the format's JSON Schema, `json_schema()`;
//! - [`coords`]: points and vectors as a file writes them;
//! - [`color`]: colour parsing;
//! - [`json`]: parsing JSON into the format with messages that name the field and suggest names;
//! - [`check`](mod@check): parsing that keeps going after an error, every problem with its JSON path;
//! - [`validate`] and [`curve`]: checking every field into the model;
//! - [`model`]: what validation yields ([`Curve`], [`Sampling`], [`Spacing`], [`Model`]).
//!
//! Every field but `curves`, `kind` and `points` is optional; the defaults are the `DEFAULT_*`
//! constants below. Unknown fields are rejected so that a typo never passes silently. Nothing
//! here evaluates a curve: the default view, which needs the curves' extent, is fitted above
//! (`crate::view`).

pub mod check;
pub mod color;
pub mod coords;
pub mod curve;
pub mod format;
pub mod json;
pub mod model;
#[cfg(feature = "schema")]
mod schema;
pub mod validate;

pub use check::{check, Problem};
pub use color::parse_color;
pub use coords::Coords;
pub use format::*;
pub use model::*;
#[cfg(feature = "schema")]
pub use schema::json_schema;
pub use validate::MAX_TEXT;

/// Image width when the scene gives none.
pub const DEFAULT_WIDTH: u32 = 512;
/// Image height when the scene gives none.
pub const DEFAULT_HEIGHT: u32 = 512;
/// Background when the scene gives none.
pub const DEFAULT_BACKGROUND: [f32; 4] = [16.0 / 255.0, 16.0 / 255.0, 24.0 / 255.0, 1.0];
/// Samples per segment when a curve gives no sampling and no image is known (`Curve::new`,
/// `CurveSpec::validate`), and in a scene for Lagrange curves and arc-length spacing.
pub const DEFAULT_SAMPLES: u32 = 16;
/// Tolerance in pixels of a scene's curves that give no sampling (and support `tolerance`):
/// adaptive sampling within a tenth of a pixel of the curve, smooth at any image size; a
/// straight segment (every `linear` one) gets one sample. (At 0.25 px a polyline's direction
/// turns by up to `8·tol/L` between pieces `L` pixels long, which shows as corners on long
/// gentle curves: 7° every 15 px on the `quadratic` golden.)
pub const DEFAULT_TOLERANCE_PX: f64 = 0.1;
/// Largest accepted `samples_per_segment`.
pub const MAX_SAMPLES: u32 = 4096;
/// Loop iterations one GPU invocation may spend: lavapipe and llvmpipe (Mesa 22) end a shader's
/// loops after 65535 iterations in all, silently; the limits below keep every mode inside it.
pub const LOOP_BUDGET: u64 = 60_000;
/// Largest `samples_per_segment` with arc-length spacing (each vertex inverts the length table).
pub const MAX_ARC_SAMPLES: u32 = 256;

/// Largest `samples_per_segment` of a Lagrange curve of `n` points: a dozen evaluations per
/// vertex when arc length is computed, seventy with arc-length spacing, each counted as three
/// loops over `n` values (the barycentric form's; the Chebyshev spans evaluated since loop
/// once, so the limit is conservative and unchanged).
pub fn lagrange_max_samples(n: usize, arc_length: bool) -> u32 {
    let per_vertex = if arc_length { 70 } else { 12 } * (3 * n as u64 + 2);
    ((LOOP_BUDGET / per_vertex).saturating_sub(1)).clamp(1, MAX_SAMPLES as u64) as u32
}
/// Most points of a Lagrange curve: equispaced interpolation of higher degree is hopelessly
/// ill-conditioned (the Lebesgue constant grows like 2ⁿ), in f32 on the GPU above all.
pub const MAX_LAGRANGE_POINTS: usize = 24;
/// Most vertices one curve may produce with `frame_step`.
pub const MAX_FRAMES: f64 = (1u64 << 24) as f64;
/// Smallest accepted `tolerance`, in pixels: below it no image would show a difference, and the
/// sample counts would only hit their clamp.
pub const MIN_TOLERANCE_PX: f64 = 0.001;
/// Largest accepted magnitude of a tangent, parameter or time, and of a point's offset from its
/// curve's origin ([`crate::origin`]): the GPU computes in f32, whose range ends near 3.4e38,
/// and squared lengths (speeds, arc lengths) of values up to a few times this bound must stay
/// inside it: (6·10¹⁸)²·3 ≈ 1.1e38.
pub const MAX_COORDINATE: f64 = 1e18;
/// Largest accepted magnitude of a point's coordinate: anywhere in f64's range with room for
/// the differences and box centres taken in f64. Curves are evaluated relative to their own
/// origin, so only their extent meets [`MAX_COORDINATE`].
pub const MAX_WORLD_COORDINATE: f64 = 1e300;
/// Largest accepted image side in pixels (the device may allow less; the renderer checks that too).
pub const MAX_IMAGE_SIDE: u32 = 16384;
/// Margin around the points' bounding box of the default view, as a fraction of its size.
pub const VIEW_MARGIN: f64 = 0.05;

/// Colours of curves that give none, in order (cycled).
pub const PALETTE: [[f32; 4]; 8] = [
    [1.0, 0.533, 0.0, 1.0],
    [0.259, 0.647, 0.961, 1.0],
    [0.4, 0.733, 0.416, 1.0],
    [0.937, 0.325, 0.314, 1.0],
    [0.671, 0.278, 0.737, 1.0],
    [1.0, 0.933, 0.345, 1.0],
    [0.149, 0.776, 0.855, 1.0],
    [0.925, 0.251, 0.478, 1.0],
];
