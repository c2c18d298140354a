//! Every `#[repr(C)]` struct that a shader declares too: the one place where Rust and WGSL
//! must agree byte for byte (`tests/it/gpu/shaders.rs` checks each struct's size and every field's
//! offset against naga's layout of the WGSL).
//!
//! The structs are plain data and this room imports no other room: every room that fills or reads
//! one (the batch, the stroke pass, the compositor, the animation) stands above it, so the
//! imports all point down. What a struct's fields mean in a room's terms is built there
//! (`StyleRecord::new` beside the stroke pass, for one).

use bytemuck::{Pod, Zeroable};

/// The WGSL source of `shaders/NAME`, after `shaders/prelude.wgsl` (the helpers and constants
/// every shader shares): the one place where a pipeline's source is put together.
macro_rules! shader_source {
    ($name:literal) => {
        concat!(
            include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/shaders/prelude.wgsl")),
            include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/shaders/", $name))
        )
    };
}
pub(crate) use shader_source;

// The tessellation (`shaders/tessellate.wgsl`): its output and the batch it reads.

/// One tessellated vertex: position and the curve parameter.
///
/// This is the layout of the vertex buffer (`array<vec4<f32>>` in `shaders/tessellate.wgsl`, stride 16
/// bytes).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct Vertex {
    /// x, y, z in scene units.
    pub position: [f32; 3],
    /// Curve parameter: `i + u` on segment `i` (the last vertex has `segments`), or the time
    /// `t_i + u·(t_{i+1} − t_i)` when the curve has `times`.
    pub param: f32,
}

/// Derivatives and arc length of one vertex (`Extra` in WGSL, 32 bytes).
///
/// Derivatives are with respect to the segment parameter `u`, or to time when the curve has
/// `times`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct Extra {
    /// First derivative (velocity).
    pub velocity: [f32; 3],
    /// Arc length from the curve's start.
    pub s: f32,
    /// Second derivative (acceleration).
    pub acceleration: [f32; 3],
    /// Padding.
    pub _pad: f32,
}

impl Extra {
    /// `|velocity|`.
    pub fn speed(&self) -> f32 {
        glam::Vec3::from(self.velocity).length()
    }

    /// `velocity / |velocity|`, or zero where the curve stands still.
    pub fn unit_tangent(&self) -> [f32; 3] {
        glam::Vec3::from(self.velocity).normalize_or_zero().into()
    }
}

/// Per-curve record of the compute shader (`CurveHeader` in WGSL), 48 bytes.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default, Pod, Zeroable)]
pub struct CurveHeader {
    /// Index of the curve's first control value in the control buffer.
    pub control_base: u32,
    /// Window step per segment (kind's window rule).
    pub stride: u32,
    /// Number of segments (≥ 1).
    pub segments: u32,
    /// Samples per segment `S` (uniform sampling and arc-length spacing).
    pub samples: u32,
    /// Index of the curve's first vertex in the vertex buffer.
    pub vertex_base: u32,
    /// Index of the curve's basis matrix.
    pub basis: u32,
    /// Sum of the segments of all earlier curves (the shader finds a segment's curve by binary
    /// search over this field).
    pub segment_base: u32,
    /// `FLAG_*` bits.
    pub flags: u32,
    /// Index of the curve's first [`SegmentSampling`] (frame sampling).
    pub sampling_base: u32,
    /// Number of control points (Lagrange).
    pub points: u32,
    /// Vertices of the curve (adaptive curves: an upper bound; the GPU places the actual ones).
    pub vertex_count: u32,
    /// Adaptive curves: the tolerance in scene units.
    pub tolerance: f32,
}

/// Explicit sample positions of one segment (`Sampling` in WGSL).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct SegmentSampling {
    /// First vertex of the segment within its curve.
    pub first: u32,
    /// Vertices on the segment.
    pub count: u32,
    /// `u` of the first vertex.
    pub u0: f32,
    /// Step of `u`.
    pub du: f32,
}

/// Uniform parameters of one dispatch (`Params` in WGSL), 64 bytes.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct Params {
    /// Curves in the batch.
    pub curve_count: u32,
    /// Segments in the batch.
    pub segment_count: u32,
    /// `WANT_EXTRAS` and `SCAN` bits.
    pub flags: u32,
    /// Uniform-shape batches ([`Batch::uniform_shape`](crate::batch::Batch::uniform_shape)): control values per curve.
    pub control_step: u32,
    /// Uniform-shape batches: the header every curve shares, but for its bases (curve `c` starts
    /// at control `c·control_step`, vertex `c·vertex_count`, segment `c·segments`).
    pub shape: CurveHeader,
}

// The engine's passes: strokes and markers (`shaders/stroke.wgsl`), lines (`shaders/lines.wgsl`).

/// Per-frame uniform (`Frame` in WGSL, 656 bytes): the camera and the image size.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct FrameUniform {
    /// Scene to clip space, column-major (`P·V`, or the orthographic view).
    pub view_proj: [[f32; 4]; 4],
    /// Image size in pixels.
    pub viewport: [f32; 2],
    /// 1: analytic coverage; 0: hard edges.
    pub antialias: u32,
    /// Padding.
    pub _pad: u32,
    /// The colour maps' stops.
    pub maps: [[f32; 4]; 36],
}

/// Per-curve record of the engine's stroke pass (`Style` in `shaders/stroke.wgsl`, 64 bytes).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct StyleRecord {
    /// First vertex of the curve in the batch's vertex buffer.
    pub first: u32,
    /// Its vertex count.
    pub count: u32,
    /// Join (bits 0–1: miter, bevel, round), cap (bits 2–3: butt, square, round), paint
    /// (bits 4–5: solid, gradient, speed), colour map (bits 6–7), closed (bit 10: the seam is
    /// a join, no caps).
    pub flags: u32,
    /// Width in pixels.
    pub width: f32,
    /// Miter limit.
    pub miter_limit: f32,
    /// Speed at the start of the colour map.
    pub speed_lo: f32,
    /// Speed at its end.
    pub speed_hi: f32,
    /// Padding.
    pub _pad: f32,
    /// Colour (gradient: at the start), straight RGBA.
    pub color0: [f32; 4],
    /// Gradient: colour at the end.
    pub color1: [f32; 4],
}

/// A marker instance of the engine's stroke pass (`Marker` in `shaders/stroke.wgsl`, 48 bytes).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct Marker {
    /// Centre in scene units.
    pub position: [f32; 3],
    /// Outer radius in pixels.
    pub radius: f32,
    /// Straight RGBA.
    pub color: [f32; 4],
    /// Ring thickness in pixels; 0 for a filled dot.
    pub ring: f32,
    /// Padding.
    pub _pad: [f32; 3],
}

/// The line renderer's 2D view, `clip.xy = position.xy · scale + offset` (`LineView` in
/// `shaders/lines.wgsl`, 16 bytes).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct LineView {
    /// Scale per axis.
    pub scale: [f32; 2],
    /// Offset per axis.
    pub offset: [f32; 2],
}

// The compositor of strips (`shaders/composite.wgsl`).

/// A run of pixels in one row with their coverage (`Strip` in `shaders/composite.wgsl`, 20 bytes).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Pod, Zeroable)]
pub struct Strip {
    /// First pixel.
    pub x: u32,
    /// Row.
    pub y: u32,
    /// Pixels.
    pub len: u32,
    /// Solid: the first coverage byte in [`Picture::alphas`](crate::picture::Picture::alphas); varying paint (`color == 0`):
    /// the first premultiplied colour in [`Picture::colors`](crate::picture::Picture::colors).
    pub offset: u32,
    /// The paint, premultiplied RGBA8 (`r` in the low byte), to scale by each pixel's
    /// coverage; 0 where every pixel has its own colour in [`Picture::colors`](crate::picture::Picture::colors).
    pub color: u32,
}

/// The target the strips are composited into (`Target` in `shaders/composite.wgsl`, 16 bytes).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct StripTarget {
    /// Target size in pixels.
    pub size: [f32; 2],
    /// 1 where the target stores linear light (the strips' sRGB values are decoded), else 0.
    pub linear: u32,
    /// Padding.
    pub _pad: u32,
}

// The animation: movers (`shaders/mover.wgsl`) and the evaluation of many (`shaders/eval.wgsl`).

/// One shape of a frame, in pixels (y down): `Item` in WGSL.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct Item {
    /// Dot: centre. Arrow: centroid and unit direction. Band: from and to.
    pub ab: [f32; 4],
    /// Straight RGBA (sRGB values).
    pub color: [f32; 4],
    /// Size in pixels (diameter, length, band width), shape (0 dot, 1 arrow, 2 band), opacity
    /// at `a` and at `b`.
    pub shape: [f32; 4],
    /// Bands: the unit normals of the lines through `a` and `b` that end the band (the
    /// bisectors of the joints with its neighbours, so that a trail's bands tile it).
    pub ends: [f32; 4],
}

/// The image the movers are drawn on (`MoverView` in `shaders/mover.wgsl`, 16 bytes).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct MoverView {
    /// Image size in pixels.
    pub viewport: [f32; 2],
    /// 1: analytic coverage; 0: hard edges.
    pub antialias: u32,
    /// Padding.
    pub _pad: u32,
}

/// `Header` in WGSL.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct EvalHeader {
    /// First segment of the curve.
    pub first: u32,
    /// Segments.
    pub segments: u32,
    /// 1: keyframe times; 2: arc-length spacing; 4: ease in-out.
    pub flags: u32,
    /// Padding.
    pub _pad: u32,
    /// Time span start.
    pub t0: f32,
    /// Time span end.
    pub t1: f32,
    /// Arc length of the curve (arc-length spacing).
    pub length: f32,
    /// Padding.
    pub _pad2: f32,
}

/// `Segment` in WGSL: power coefficients `a0 … a3` (xyz), start time, duration and the arc
/// length at the segment's start in the `w`s.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct EvalSegment {
    /// `a_k` with `w` = start time, duration, start length, 0.
    pub a: [[f32; 4]; 4],
}

/// One query: curve index and time.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct Query {
    /// Index of the curve in the [`GpuMotions`](crate::anim::GpuMotions)' curves.
    pub curve: u32,
    /// Time (the mover's rule; see [`crate::anim`]).
    pub t: f32,
}

/// One answer (`Out` in WGSL): position (in scene coordinates, f32), velocity, acceleration
/// (`w` unused).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct Evaluated {
    /// Position.
    pub position: [f32; 4],
    /// Velocity.
    pub velocity: [f32; 4],
    /// Acceleration.
    pub acceleration: [f32; 4],
}
