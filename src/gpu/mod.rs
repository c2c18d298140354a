//! GPU side: adapter and device ([`Gpu`]), the compute pass ([`Tessellator`]), the line renderer
//! ([`LineRenderer`]) and blocking helpers built on them.
//!
//! From the bottom up, each file importing only those below it (never this one): `resources`
//! (buffers, layouts, limits, error scopes), `frame` (the frame uniform and floating origin),
//! `tessellate` and `composite` (pipelines), `buffers` (a batch on the GPU and the pass that
//! fills it), `stroke` and `lines` (the engine's passes), `device` ([`Gpu`]), then `render` and
//! `readback` (what a [`Gpu`] does blocking).

mod buffers;
mod composite;
mod device;
mod frame;
mod lines;
mod readback;
mod render;
mod resources;
mod stroke;
mod tessellate;

pub use buffers::{placements, GpuBatch};
pub use composite::{GpuStrips, StripRenderer};
pub use device::{required_downlevel_flags, required_features, required_limits, Gpu};
pub use frame::{camera_origin, scene_frame, view_transform};
pub use lines::LineRenderer;
pub(crate) use render::unpremultiply;
pub use render::{far_to_near, markers, speed_ranges, style_records, COLOR_FORMAT, DEPTH_FORMAT};
pub use resources::{buffer_with, buffers_created};
pub(crate) use resources::{new_buffer, uniform_layout};
pub use stroke::{Frame, Markers, StrokeRenderer, Strokes};
pub use tessellate::{Tessellator, Variant};
