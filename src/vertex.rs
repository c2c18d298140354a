//! What every evaluator writes and every encoding reads: vertices, their derivatives, and the
//! vertices of a batch of curves with each curve's range and origin. The compute shader's
//! vertex buffers have these layouts (`shaders/tessellate.wgsl`).

use crate::layout::{Extra, Vertex};
use glam::DVec3;
use std::ops::Range;

/// What a tessellation computes besides positions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Options {
    /// Velocity, acceleration and arc length per vertex ([`Extra`]).
    pub extras: bool,
}

/// Vertices of a batch of curves and the range of each curve.
///
/// Positions are relative to each curve's origin (`origins[i]`, see [`crate::origin`]): zero
/// for curves near the scene origin for their size, so their vertices are scene coordinates;
/// [`Tessellation::position`] gives any vertex in scene coordinates in f64.
///
/// ```
/// use splinetess::{Curve, Ends, KindName};
/// let line = Curve::new(KindName::Linear, Ends::Open,
///     vec![glam::DVec3::ZERO, glam::DVec3::X], vec![]);
/// let t = splinetess::cpu::tessellate(&[line.clone(), line]);
/// assert_eq!(t.ranges, vec![0..17, 17..34]);
/// assert_eq!(t.curve(1)[16].position, [1.0, 0.0, 0.0]);
/// ```
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Tessellation {
    /// All vertices, curve after curve.
    pub vertices: Vec<Vertex>,
    /// Derivatives and arc length per vertex, when requested (else empty).
    pub extras: Vec<Extra>,
    /// `vertices[ranges[i]]` belongs to curve `i`.
    pub ranges: Vec<Range<u32>>,
    /// The origin of each curve: its positions are relative to it.
    pub origins: Vec<DVec3>,
}

impl Tessellation {
    /// The vertices of curve `i`.
    pub fn curve(&self, i: usize) -> &[Vertex] {
        let r = &self.ranges[i];
        &self.vertices[r.start as usize..r.end as usize]
    }

    /// Vertex `v` of curve `i` in scene coordinates: the curve's origin plus the f32 position
    /// relative to it, added in f64.
    pub fn position(&self, i: usize, v: usize) -> DVec3 {
        let p = self.curve(i)[v].position.map(f64::from);
        self.origin(i) + DVec3::from(p)
    }

    /// The origin of curve `i` (zero when not recorded).
    pub fn origin(&self, i: usize) -> DVec3 {
        self.origins.get(i).copied().unwrap_or(DVec3::ZERO)
    }

    /// The derivatives of curve `i` (empty when not requested).
    pub fn curve_extras(&self, i: usize) -> &[Extra] {
        let r = &self.ranges[i];
        self.extras
            .get(r.start as usize..r.end as usize)
            .unwrap_or(&[])
    }
}

/// The vertices of consecutive curves, borrowed: a whole [`Tessellation`], or one GPU batch
/// read where it lies (`Gpu::read_back_with`), with no copy in between.
#[derive(Debug, Clone, Copy)]
pub struct Rows<'a> {
    /// Vertices, curve after curve.
    pub vertices: &'a [Vertex],
    /// Derivatives and arc length per vertex, or empty.
    pub extras: &'a [Extra],
    /// `vertices[ranges[i]]` belongs to the `i`-th curve of these rows.
    pub ranges: &'a [std::ops::Range<u32>],
    /// The curves' origins (zero where absent).
    pub origins: &'a [glam::DVec3],
    /// Number within its curve of the first row: 0, but where the rows begin inside a curve
    /// (a long curve written in parts, the CPU backend's `cpu::Part`).
    pub first_vertex: u32,
}

impl<'a> From<&'a Tessellation> for Rows<'a> {
    fn from(t: &'a Tessellation) -> Rows<'a> {
        Rows {
            vertices: &t.vertices,
            extras: &t.extras,
            ranges: &t.ranges,
            origins: &t.origins,
            first_vertex: 0,
        }
    }
}

impl Rows<'_> {
    /// Vertices within the curves' ranges: the rows these write.
    pub fn len(&self) -> usize {
        self.ranges.iter().map(|r| r.len()).sum()
    }

    /// Whether no curve has a vertex.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}
