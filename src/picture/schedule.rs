//! The threads of a picture: the curves' shapes scan-converted into strips on every core, in
//! painter's order, within a budget of bytes. A curve with more vertices than a thread's share
//! is drawn by all threads, in bands of rows; runs of the other curves are split among the
//! threads by vertex counts. The parts come back in order, so the strips are the same whatever
//! the number of threads.

use super::shapes::{Part, Shape};
use crate::error::SceneError;
use crate::raster::Rasterizer;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering::Relaxed};

/// Vertices below which a curve is never split into bands of rows.
const BIG_CURVE: usize = 20_000;

/// The bytes a picture's strips may take, counted by every thread ([`Part::bytes`]).
pub(super) struct Budget {
    limit: u64,
    used: AtomicU64,
    drawn: AtomicUsize,
    over: AtomicBool,
}

impl Budget {
    /// A budget of `limit` bytes.
    pub(super) fn new(limit: u64) -> Budget {
        Budget {
            limit,
            used: AtomicU64::new(0),
            drawn: AtomicUsize::new(0),
            over: AtomicBool::new(false),
        }
    }

    /// Counts what a curve's shapes added; false once the budget is reached.
    fn count(&self, grew: u64, curve_done: bool) -> bool {
        let total = self.used.fetch_add(grew, Relaxed) + grew;
        if curve_done {
            self.drawn.fetch_add(1, Relaxed);
        }
        if total > self.limit {
            self.over.store(true, Relaxed);
        }
        !self.over()
    }

    fn over(&self) -> bool {
        self.over.load(Relaxed)
    }

    /// Once the budget is reached: the refusal, estimating the picture of all `curves` as
    /// `bytes · curves / drawn`.
    pub(super) fn refusal(&self, curves: usize) -> Option<SceneError> {
        if !self.over() {
            return None;
        }
        let (bytes, drawn) = (self.used.load(Relaxed), self.drawn.load(Relaxed).max(1));
        Some(SceneError::PictureTooLarge {
            estimate: bytes.saturating_mul(curves as u64) / drawn as u64,
            drawn,
            curves,
            bytes,
            budget: self.limit,
        })
    }
}

/// Hands each shape of curve `i` to the sink, in the order they are drawn.
pub(super) type ShapesOf<'a> = dyn Fn(usize, &mut dyn FnMut(&Shape)) + Sync + 'a;

/// The strips of every curve's shapes in order, curve `i` having `sizes[i]` of the
/// tessellation's `vertices` and handing its shapes to `shapes_of`, on an image of `size`
/// pixels; drawing stops (each thread after its current curve) once `budget` is reached.
pub(super) fn draw(
    sizes: &[usize],
    vertices: usize,
    size: [u32; 2],
    antialias: bool,
    budget: &Budget,
    shapes_of: &ShapesOf<'_>,
) -> Part {
    let [width, height] = size;
    let threads = crate::parallel::threads();
    let share = (vertices / threads).max(BIG_CURVE);
    let big = |i: usize| threads > 1 && sizes[i] > share;
    let mut all = Part::default();
    let mut i = 0;
    while i < sizes.len() {
        if big(i) {
            let mut shapes = Vec::new();
            shapes_of(i, &mut |s| shapes.push(s.clone()));
            for shape in &shapes {
                let bands = crate::parallel::runs(height as usize, threads, 16);
                let parts = crate::parallel::run_jobs(bands, |rows| {
                    let mut r = Rasterizer::new(width, height);
                    let mut part = Part::default();
                    if !budget.over() {
                        part.add_rows(&mut r, shape, antialias, rows.start as u32..rows.end as u32);
                        budget.count(part.bytes(), false);
                    }
                    part
                });
                for p in parts {
                    all.append(p);
                }
            }
            budget.drawn.fetch_add(1, Relaxed);
            if budget.over() {
                break;
            }
            i += 1;
            continue;
        }
        let end = (i..sizes.len()).find(|&j| big(j)).unwrap_or(sizes.len());
        let total: usize = sizes[i..end].iter().sum::<usize>().max(1);
        let mut jobs = Vec::new();
        let (mut start, mut acc) = (i, 0usize);
        for (j, n) in sizes.iter().enumerate().take(end).skip(i) {
            acc += n;
            if acc * threads >= total * (jobs.len() + 1) || j + 1 == end {
                jobs.push(start..j + 1);
                start = j + 1;
            }
        }
        let parts = crate::parallel::run_jobs(jobs, |range| {
            let mut r = Rasterizer::new(width, height);
            let mut part = Part::default();
            for k in range {
                let before = part.bytes();
                shapes_of(k, &mut |shape| part.add(&mut r, shape, antialias));
                if !budget.count(part.bytes() - before, true) {
                    break;
                }
            }
            part
        });
        for p in parts {
            all.append(p);
        }
        if budget.over() {
            break;
        }
        i = end;
    }
    all
}
