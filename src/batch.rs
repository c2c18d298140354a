//! Packing validated curves into the storage-buffer layout the compute shader reads
//! (`shaders/tessellate.wgsl` declares the same structs).

use crate::error::SceneError;
use crate::kind::{control_array, Basis};
use crate::scene::Curve;
use bytemuck::{Pod, Zeroable};
use std::collections::HashMap;
use std::ops::Range;

/// One tessellated vertex: position and the curve parameter `w = segment + u`.
///
/// This is the layout of the vertex buffer (`array<vec4<f32>>` in WGSL, stride 16 bytes).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct Vertex {
    /// x, y, z in scene units.
    pub position: [f32; 3],
    /// Curve parameter: `i + u` on segment `i`; the last vertex has `w = segments`.
    pub param: f32,
}

/// Per-curve record of the compute shader (`CurveHeader` in WGSL), 32 bytes.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Pod, Zeroable)]
pub struct CurveHeader {
    /// Index of the curve's first control value in the control buffer.
    pub control_base: u32,
    /// Window step per segment (kind's window rule).
    pub stride: u32,
    /// Number of segments (≥ 1).
    pub segments: u32,
    /// Samples per segment `S`.
    pub samples: u32,
    /// Index of the curve's first vertex in the vertex buffer.
    pub vertex_base: u32,
    /// Index of the curve's basis matrix.
    pub basis: u32,
    /// Sum of the segments of all earlier curves (the shader finds a segment's curve by binary
    /// search over this field).
    pub segment_base: u32,
    /// Padding to 32 bytes.
    pub _pad: u32,
}

/// Uniform parameters of one dispatch (`Params` in WGSL).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Pod, Zeroable)]
pub struct Params {
    /// Curves in the batch.
    pub curve_count: u32,
    /// Segments in the batch.
    pub segment_count: u32,
    /// Padding.
    pub _pad: [u32; 2],
}

/// Upper bound of the vertex output of one batch, in bytes (1 GiB): larger batches are rejected
/// up front rather than failing in the driver.
pub const MAX_OUTPUT_BYTES: u64 = 1 << 30;

/// Curves packed for the GPU: the contents of the storage buffers, plus per-curve vertex ranges.
#[derive(Debug, Clone, Default)]
pub struct Batch {
    /// Per-curve records.
    pub headers: Vec<CurveHeader>,
    /// Control arrays of all curves, `[x, y, z, 0]`, followed by 3 zero entries so that every
    /// four-wide window is in bounds.
    pub control: Vec<[f32; 4]>,
    /// Distinct basis matrices; `bases[i][k]` is row `k` (coefficients of `u^k`).
    pub bases: Vec<[[f32; 4]; 4]>,
    /// Per-curve colours (straight RGBA).
    pub colors: Vec<[f32; 4]>,
    /// Vertex range of each curve in the output.
    pub ranges: Vec<Range<u32>>,
    /// Total segments.
    pub segment_count: u32,
    /// Total vertices.
    pub vertex_count: u32,
}

impl Batch {
    /// Packs curves; errors only when the output would exceed [`MAX_OUTPUT_BYTES`].
    pub fn new(curves: &[Curve]) -> Result<Batch, SceneError> {
        let mut vertices: u64 = 0;
        let mut segments: u64 = 0;
        for c in curves {
            let s = c.kind.segments(c.points.len(), c.ends) as u64;
            segments += s;
            vertices += s * c.samples as u64 + 1;
        }
        let bytes = vertices * std::mem::size_of::<Vertex>() as u64;
        if bytes > MAX_OUTPUT_BYTES || segments > u32::MAX as u64 {
            return Err(SceneError::TooLarge {
                vertices,
                bytes,
                budget: MAX_OUTPUT_BYTES,
            });
        }
        let mut b = Batch {
            headers: Vec::with_capacity(curves.len()),
            control: Vec::new(),
            bases: Vec::new(),
            colors: Vec::with_capacity(curves.len()),
            ranges: Vec::with_capacity(curves.len()),
            segment_count: segments as u32,
            vertex_count: vertices as u32,
        };
        let mut basis_index: HashMap<[u32; 16], u32> = HashMap::new();
        let (mut seg_base, mut vert_base) = (0u32, 0u32);
        for c in curves {
            let basis = to_f32(&c.kind.basis());
            let key: [u32; 16] = bytemuck::cast(basis);
            let next = b.bases.len() as u32;
            let bi = *basis_index.entry(key).or_insert(next);
            if bi == next {
                b.bases.push(basis);
            }
            let control = control_array(&c.kind, c.ends, &c.points, &c.tangents);
            let segments = c.kind.segments(c.points.len(), c.ends) as u32;
            b.headers.push(CurveHeader {
                control_base: b.control.len() as u32,
                stride: c.kind.stride() as u32,
                segments,
                samples: c.samples,
                vertex_base: vert_base,
                basis: bi,
                segment_base: seg_base,
                _pad: 0,
            });
            b.control.extend(
                control
                    .iter()
                    .map(|p| [p.x as f32, p.y as f32, p.z as f32, 0.0]),
            );
            let count = segments * c.samples + 1;
            b.ranges.push(vert_base..vert_base + count);
            b.colors.push(c.color);
            seg_base += segments;
            vert_base += count;
        }
        b.control.extend([[0.0; 4]; 3]);
        if b.bases.is_empty() {
            b.bases.push([[0.0; 4]; 4]);
        }
        Ok(b)
    }

    /// The dispatch parameters.
    pub fn params(&self) -> Params {
        Params {
            curve_count: self.headers.len() as u32,
            segment_count: self.segment_count,
            _pad: [0; 2],
        }
    }
}

fn to_f32(m: &Basis) -> [[f32; 4]; 4] {
    m.map(|row| row.map(|v| v as f32))
}
