//! Every `#[repr(C)]` struct that a shader declares too: the one place where Rust and WGSL
//! must agree byte for byte (`tests/shaders.rs` checks each struct's size and every field's
//! offset against naga's layout of the WGSL).
//!
//! The structs are plain data and this room imports no other: every room that fills or reads
//! one (the batch, the stroke pass, the compositor, the animation) stands above it, so the
//! imports all point down. What a struct's fields mean in a room's terms is built there
//! (`StyleRecord::new` beside the stroke pass, for one).

/// Per-curve record of the engine's stroke pass (`Style` in `shaders/stroke.wgsl`, 64 bytes).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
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
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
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
