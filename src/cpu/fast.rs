//! The CPU fast path: what the compute shader's plain kernel does, on the CPU's own SIMD.
//!
//! Per segment, the power coefficients `a_k = Σ_j B[k][j]·G_j` are formed once (in f64, then
//! rounded); each sample is then Horner's rule `a₀ + u(a₁ + u(a₂ + u·a₃))` on a four-wide
//! vector whose fourth lane carries the curve parameter (`a₀.w = i`, `a₁.w = 1`), so a vertex is
//! three vector multiply-adds and one 16-byte store. Samples `u_k = k·(1/S)` as the shader
//! forms them. Work is split by segments, not curves (one long curve uses every thread); the
//! output and the per-thread control arrays are reused between calls.

use super::Tessellation;
use crate::kind::{control_array_into, Kind};
use crate::layout::Vertex;
use crate::lower::direct;
use crate::lower::{self, Plan};
use crate::scene::{Curve, Sampling};
use glam::Vec4;

/// `a_k = Σ_j B[k][j]·G_j` of segment `seg` in f32 (as the shader forms them) from the control
/// values `g` (padded with zeros past the last window), the fourth lane the curve parameter's
/// polynomial `seg + u`.
#[inline]
fn coefficients(basis: &[[f32; 4]; 4], stride: usize, g: &[Vec4], seg: usize) -> [Vec4; 4] {
    let w = &g[seg * stride..seg * stride + 4];
    let lane = [seg as f32, 1.0, 0.0, 0.0];
    std::array::from_fn(|k| {
        let b = basis[k];
        let a = b[0] * w[0] + b[1] * w[1] + b[2] * w[2] + b[3] * w[3];
        a.truncate().extend(lane[k])
    })
}

/// Writes the `us.len()` samples of one segment (and `u = 1` when `out` has one more slot).
#[inline]
fn segment(a: &[Vec4; 4], us: &[f32], out: &mut [Vertex]) {
    let [a0, a1, a2, a3] = *a;
    for (v, &u) in out.iter_mut().zip(us) {
        *v = bytemuck::cast((a0 + u * (a1 + u * (a2 + u * a3))).to_array());
    }
    if let Some(v) = out.get_mut(us.len()) {
        *v = bytemuck::cast((a0 + a1 + a2 + a3).to_array());
    }
}

/// One thread's share: global segments `[g0, g1)` of `curves`, written into `out` (which starts
/// at the first vertex of segment `g0`).
/// The last share also takes curves without segments at the very end.
fn run(
    curves: &[Curve],
    origins: &[glam::DVec3],
    seg_base: &[usize],
    (g0, g1, last): (usize, usize, bool),
    out: &mut [Vertex],
) {
    let mut control = Vec::new();
    let mut moved = Vec::new();
    let mut g: Vec<Vec4> = Vec::new();
    let mut us: Vec<f32> = Vec::new();
    let mut matrix: Option<(Kind, [[f32; 4]; 4])> = None;
    let n = curves.len();
    // The first curve starting at g0, else the one holding it.
    let mut c = seg_base[..n].partition_point(|b| *b < g0);
    if c == n || seg_base[c] > g0 {
        c = c.saturating_sub(1);
    }
    let mut at = 0;
    while c < n && (seg_base[c] < g1 || (last && seg_base[c] <= g1)) {
        let curve = &curves[c];
        let segments = seg_base[c + 1] - seg_base[c];
        match direct(curve) {
            Some((kind, s)) if segments > 0 => {
                let (lo, hi) = (
                    g0.max(seg_base[c]) - seg_base[c],
                    g1.min(seg_base[c + 1]) - seg_base[c],
                );
                let s = s as usize;
                if us.len() != s {
                    let step = 1.0 / s as f32;
                    us.clear();
                    us.extend((0..s).map(|k| k as f32 * step));
                }
                let points = if origins[c] == glam::DVec3::ZERO {
                    &curve.points
                } else {
                    curve.relative_into(origins[c], &mut moved);
                    &moved
                };
                control_array_into(&kind, curve.ends, points, &curve.tangents, &mut control);
                g.clear();
                g.extend(control.iter().map(|p| p.as_vec3().extend(0.0)));
                g.extend([Vec4::ZERO; 3]);
                // Consecutive curves mostly share a kind: its matrix is formed once.
                let basis = match matrix {
                    Some((k, b)) if k == kind => b,
                    _ => {
                        let b = kind.basis().map(|r| r.map(|v| v as f32));
                        matrix = Some((kind, b));
                        b
                    }
                };
                let stride = kind.stride();
                for seg in lo..hi {
                    let n = s + usize::from(seg + 1 == segments);
                    segment(
                        &coefficients(&basis, stride, &g, seg),
                        &us,
                        &mut out[at..at + n],
                    );
                    at += n;
                }
            }
            _ => {
                // Split points never fall inside such a curve: it is done whole.
                let plan = Plan::new(curve);
                let n = plan.vertex_count;
                super::fast_plan(&plan, &mut out[at..at + n]);
                at += n;
            }
        }
        c += 1;
    }
}

/// Fast CPU tessellation into `out`, positions only, on `threads` threads; `out`'s buffers are
/// reused (no allocation when the previous call produced as many vertices and curves).
/// Agrees with the f64 reference within f32 rounding (tested).
pub fn tessellate_fast_into(curves: &[Curve], threads: usize, out: &mut Tessellation) {
    // First segment and first vertex of every curve.
    let mut seg_base = Vec::with_capacity(curves.len() + 1);
    out.ranges.clear();
    out.extras.clear();
    out.origins.clear();
    let (mut segs, mut verts) = (0usize, 0u32);
    for c in curves {
        seg_base.push(segs);
        let n = lower::vertex_count(c) as u32;
        out.ranges.push(verts..verts + n);
        out.origins.push(c.origin());
        segs += lower::segments(c);
        verts += n;
    }
    seg_base.push(segs);
    if out.vertices.len() != verts as usize {
        out.vertices.clear();
        out.vertices
            .resize(verts as usize, bytemuck::Zeroable::zeroed());
    }
    // First vertex of global segment g (g = total: the end).
    let vertex_of = |g: usize| -> usize {
        if g >= segs {
            return verts as usize;
        }
        let c = seg_base.partition_point(|b| *b <= g) - 1;
        let s = match curves[c].sampling {
            Sampling::PerSegment(s) => s as usize,
            _ => 0,
        };
        out.ranges[c].start as usize + (g - seg_base[c]) * s
    };
    // Split points by segments; moved to the curve's start inside curves done whole. (Valid
    // curves have segments; should one have none, one thread places it.)
    let empty = seg_base.windows(2).any(|w| w[0] == w[1]);
    let threads = if empty {
        1
    } else {
        threads.clamp(1, segs.max(1))
    };
    let mut bounds: Vec<usize> = (0..=threads)
        .map(|t| {
            let g = segs * t / threads;
            if g == 0 || g >= segs {
                return g;
            }
            let c = seg_base.partition_point(|b| *b <= g) - 1;
            match direct(&curves[c]) {
                Some(_) => g,
                None => seg_base[c],
            }
        })
        .collect();
    bounds.dedup();
    let starts: Vec<usize> = bounds.iter().map(|&g| vertex_of(g)).collect();
    let mut rest = &mut out.vertices[..];
    let mut jobs = Vec::with_capacity(bounds.len());
    for w in 0..bounds.len() - 1 {
        let (part, tail) = rest.split_at_mut(starts[w + 1] - starts[w]);
        jobs.push(((bounds[w], bounds[w + 1], w + 2 == bounds.len()), part));
        rest = tail;
    }
    let seg_base = &seg_base[..];
    let origins = &out.origins[..];
    std::thread::scope(|scope| {
        let mut jobs = jobs.into_iter();
        let first = jobs.next();
        for (share, part) in jobs {
            scope.spawn(move || run(curves, origins, seg_base, share, part));
        }
        if let Some((share, part)) = first {
            run(curves, origins, seg_base, share, part);
        }
    });
}
