//! CPU reference evaluator (f64): the same semantics as the compute shader, written as the
//! lecture states it, `f(u) = Σ_j b_j(u) · G_j` with the blending functions `b_j(u) = [1 u u² u³]·B`.

use crate::batch::Vertex;
use crate::kind::{blend, control_array};
use crate::scene::Curve;
use glam::DVec3;
use std::ops::Range;

/// Vertices of a batch of curves and the range of each curve.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Tessellation {
    /// All vertices, curve after curve.
    pub vertices: Vec<Vertex>,
    /// `vertices[ranges[i]]` belongs to curve `i`.
    pub ranges: Vec<Range<u32>>,
}

impl Tessellation {
    /// The vertices of curve `i`.
    pub fn curve(&self, i: usize) -> &[Vertex] {
        let r = &self.ranges[i];
        &self.vertices[r.start as usize..r.end as usize]
    }
}

/// Evaluates segment `segment` of `curve` at `u` in f64.
pub fn eval(curve: &Curve, control: &[DVec3], segment: usize, u: f64) -> DVec3 {
    let b = blend(&curve.kind.basis(), u);
    let base = segment * curve.kind.stride();
    (0..4)
        .map(|j| b[j] * control.get(base + j).copied().unwrap_or(DVec3::ZERO))
        .sum()
}

/// Tessellates one curve: `segments · S + 1` vertices at `u = k/S`, joints not repeated.
pub fn tessellate_curve(curve: &Curve, out: &mut Vec<Vertex>) {
    let control = control_array(&curve.kind, curve.ends, &curve.points, &curve.tangents);
    let segments = curve.kind.segments(curve.points.len(), curve.ends);
    let s = curve.samples as usize;
    for seg in 0..segments {
        let last = seg + 1 == segments;
        for k in 0..s + usize::from(last) {
            let u = k as f64 / s as f64;
            let p = eval(curve, &control, seg, u);
            out.push(Vertex {
                position: [p.x as f32, p.y as f32, p.z as f32],
                param: (seg as f64 + u) as f32,
            });
        }
    }
}

/// Tessellates every curve on the CPU.
pub fn tessellate(curves: &[Curve]) -> Tessellation {
    let mut t = Tessellation::default();
    for c in curves {
        let start = t.vertices.len() as u32;
        tessellate_curve(c, &mut t.vertices);
        t.ranges.push(start..t.vertices.len() as u32);
    }
    t
}
