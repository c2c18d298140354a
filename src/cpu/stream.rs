//! The CPU backend streamed: chunks of about 32 768 vertices (runs of whole curves, or parts of
//! a long one) tessellated on every thread and handed over in scene order.

use super::reference::Evaluator;
use super::tables::{tessellate_plan_by, tessellate_units, unit_vertices, units, ArcRule, Lengths};
use crate::lower::Plan;
use crate::scene::Curve;
use crate::vertex::{Options, Tessellation};
use std::ops::Range;

/// Vertices per chunk of [`Prepared::stream`]: small enough that two chunks per thread in
/// flight hold a few MB, large enough that handing one over costs nothing.
pub(super) const STREAM_VERTICES: usize = 1 << 15;

/// One chunk of [`Prepared::stream`]: the vertices of whole consecutive curves, or a part of
/// one long curve.
#[derive(Debug, Clone, Copy)]
pub struct Part<'a> {
    /// Index of the chunk's first curve.
    pub first_curve: usize,
    /// Number within that curve of the chunk's first vertex: 0, but for the second and later
    /// parts of a long curve.
    pub first_vertex: u32,
    /// Curves whose last vertex is in this chunk.
    pub curves_ended: u32,
    /// The vertices, with one range per curve of the chunk.
    pub tessellation: &'a Tessellation,
}

impl<'a> Part<'a> {
    /// The chunk as rows of a vertex file ([`crate::io::Encoder::encode`]), numbered within
    /// their curves.
    pub fn rows(&self) -> crate::vertex::Rows<'a> {
        crate::vertex::Rows {
            first_vertex: self.first_vertex,
            ..crate::vertex::Rows::from(self.tessellation)
        }
    }
}

/// A chunk as [`Prepared::stream`] plans it.
#[derive(Debug)]
pub(super) enum Chunk<'a> {
    /// Consecutive whole curves.
    Curves(Range<usize>),
    /// Units `units` of the long curve `curve`, whose first part is chunk `first_part` (the
    /// key of its shared lengths).
    Part {
        curve: usize,
        plan: &'a Plan,
        units: Range<usize>,
        first_part: usize,
        first_vertex: usize,
        ends: bool,
    },
}

/// Curves lowered for the CPU backend (planned where they need a plan, on all threads), with
/// their exact vertex count: a `.npy` header can be written before the first vertex exists.
pub struct Prepared<'c> {
    curves: &'c [Curve],
    lowered: Vec<crate::lower::Lowered>,
    options: Options,
    vertex_count: usize,
}

/// Lowers `curves` for [`Prepared::stream`]; errors when the output would exceed
/// [`crate::lower::MAX_OUTPUT_BYTES`].
pub fn try_prepare(
    curves: &[Curve],
    options: Options,
) -> Result<Prepared<'_>, crate::error::SceneError> {
    use crate::lower::Lowered;
    let threads = crate::parallel::threads();
    let mut lowered = crate::lower::lower(curves, threads);
    crate::lower::budget(
        lowered.iter().map(|l| l.vertex_bound() as u64).sum(),
        options,
    )?;
    // A long curve is streamed in parts, which share its plan.
    for (c, l) in curves.iter().zip(lowered.iter_mut()) {
        if matches!(l, Lowered::Direct { .. }) && l.vertex_bound() > STREAM_VERTICES {
            *l = Lowered::Plan(Box::new(Plan::new(c)));
        }
    }
    let vertex_count = lowered
        .iter()
        .map(|l| match l {
            Lowered::Plan(p) => p.vertex_count,
            direct => direct.vertex_bound(),
        })
        .sum();
    Ok(Prepared {
        curves,
        lowered,
        options,
        vertex_count,
    })
}

impl Prepared<'_> {
    /// Vertices the curves tessellate to.
    pub fn vertex_count(&self) -> usize {
        self.vertex_count
    }

    /// Tessellates the curves as the CPU backend does ([`try_tessellate_with`](super::try_tessellate_with)), chunk after
    /// chunk (about 32 768 vertices each: runs of consecutive curves, or parts of a longer
    /// curve) on all threads. `work` turns a chunk ([`Part`]) into a result on the worker's
    /// thread, for instance its rows encoded for a vertex file; `sink` takes the results on the
    /// calling thread in scene order. Each thread has at most two chunks in flight, so the
    /// whole tessellation is never held. The first error of `work` or `sink` stops the rest; a
    /// worker's panic is re-raised.
    ///
    /// A long curve's arc-length tables are computed once, on all threads, by the first part
    /// that needs them, and freed once its last part is done.
    pub fn stream<R: Send, E: Send>(
        &self,
        work: impl Fn(Part<'_>) -> Result<R, E> + Sync,
        mut sink: impl FnMut(R) -> Result<(), E>,
    ) -> Result<(), E> {
        let chunks = self.chunks();
        let all = crate::parallel::threads();
        let threads = all.clamp(1, chunks.len().max(1));
        // Per chunk that is a long curve's part: its curve's slot of lengths.
        let slots: Vec<std::sync::Mutex<Option<std::sync::Arc<Lengths>>>> =
            chunks.iter().map(|_| std::sync::Mutex::new(None)).collect();
        let lengths = |first_part: usize, plan: &Plan| {
            let mut slot = slots[first_part]
                .lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner);
            slot.get_or_insert_with(|| {
                let e = Evaluator::new(plan);
                std::sync::Arc::new(Lengths::of(plan, &e, self.options, ArcRule::Tables, all))
            })
            .clone()
        };
        let (work, chunks, lengths) = (&work, &chunks, &lengths);
        std::thread::scope(|scope| {
            // Worker k takes chunks k, k + threads, …: the calling thread reads their channels
            // in turn, so results come in order and none waits in a queue of its own.
            let receivers: Vec<_> = (0..threads)
                .map(|k| {
                    let (tx, rx) = std::sync::mpsc::sync_channel(1);
                    scope.spawn(move || {
                        let mut t = Tessellation::default();
                        for chunk in chunks.iter().skip(k).step_by(threads) {
                            t.vertices.clear();
                            t.extras.clear();
                            t.ranges.clear();
                            t.origins.clear();
                            let part = match chunk {
                                Chunk::Curves(range) => {
                                    self.tessellate_into(range.clone(), &mut t);
                                    Part {
                                        first_curve: range.start,
                                        first_vertex: 0,
                                        curves_ended: range.len() as u32,
                                        tessellation: &t,
                                    }
                                }
                                Chunk::Part {
                                    curve,
                                    plan,
                                    units,
                                    first_part,
                                    first_vertex,
                                    ends,
                                } => {
                                    let e = Evaluator::new(plan);
                                    let lengths = lengths(*first_part, plan);
                                    tessellate_units(
                                        plan,
                                        &e,
                                        &lengths,
                                        self.options,
                                        units.clone(),
                                        &mut t,
                                    );
                                    t.ranges.push(0..t.vertices.len() as u32);
                                    t.origins.push(plan.origin);
                                    Part {
                                        first_curve: *curve,
                                        first_vertex: *first_vertex as u32,
                                        curves_ended: u32::from(*ends),
                                        tessellation: &t,
                                    }
                                }
                            };
                            let result = work(part);
                            let failed = result.is_err();
                            if tx.send(result).is_err() || failed {
                                return;
                            }
                        }
                    });
                    rx
                })
                .collect();
            for (i, chunk) in chunks.iter().enumerate() {
                // A closed channel is a worker that panicked: the scope re-raises it.
                let Ok(result) = receivers[i % threads].recv() else {
                    break;
                };
                if let Chunk::Part {
                    first_part,
                    ends: true,
                    ..
                } = chunk
                {
                    // Every part of this curve is done: its tables go.
                    let mut slot = slots[*first_part]
                        .lock()
                        .unwrap_or_else(std::sync::PoisonError::into_inner);
                    *slot = None;
                }
                sink(result?)?;
            }
            Ok(())
        })
    }

    /// The chunks of [`Prepared::stream`]: runs of whole curves of about [`STREAM_VERTICES`],
    /// and each longer curve in parts of about as many, cut at its units ([`units`]).
    pub(super) fn chunks(&self) -> Vec<Chunk<'_>> {
        use crate::lower::Lowered;
        let mut chunks = Vec::new();
        let (mut start, mut acc) = (0, 0);
        for (i, l) in self.lowered.iter().enumerate() {
            match l {
                Lowered::Plan(plan) if plan.vertex_count > STREAM_VERTICES => {
                    if start < i {
                        chunks.push(Chunk::Curves(start..i));
                    }
                    let (first_part, n) = (chunks.len(), units(plan));
                    let (mut from, mut first_vertex, mut vertices) = (0, 0, 0);
                    for unit in 0..n {
                        vertices += unit_vertices(plan, unit);
                        if vertices >= STREAM_VERTICES || unit + 1 == n {
                            chunks.push(Chunk::Part {
                                curve: i,
                                plan,
                                units: from..unit + 1,
                                first_part,
                                first_vertex,
                                ends: unit + 1 == n,
                            });
                            (from, first_vertex, vertices) = (unit + 1, first_vertex + vertices, 0);
                        }
                    }
                    (start, acc) = (i + 1, 0);
                }
                _ => {
                    acc += l.vertex_bound();
                    if acc >= STREAM_VERTICES {
                        chunks.push(Chunk::Curves(start..i + 1));
                        (start, acc) = (i + 1, 0);
                    }
                }
            }
        }
        if start < self.curves.len() {
            chunks.push(Chunk::Curves(start..self.curves.len()));
        }
        chunks
    }

    /// Appends curves `range` to `t`, each planned just before unless lowering planned it.
    pub(super) fn tessellate_into(&self, range: Range<usize>, t: &mut Tessellation) {
        for (c, l) in self.curves[range.clone()].iter().zip(&self.lowered[range]) {
            let owned;
            let plan = match l {
                crate::lower::Lowered::Plan(p) => &**p,
                _ => {
                    owned = Plan::new(c);
                    &owned
                }
            };
            let start = t.vertices.len() as u32;
            tessellate_plan_by(plan, t, self.options, ArcRule::Tables);
            t.ranges.push(start..t.vertices.len() as u32);
            t.origins.push(plan.origin);
        }
    }
}
