//! Packing validated curves into the storage-buffer layout the compute shader reads
//! (`shaders/tessellate.wgsl` declares the same structs).

use crate::error::SceneError;
use crate::layout::{CurveHeader, Extra, Params, SegmentSampling, Vertex};
pub use crate::lower::LENGTH_PIECES;
use crate::lower::{budget, lower, vertex_bound, Lowered};
use crate::lower::{Form, Plan, Samples};
use crate::parallel::run_jobs;
use crate::scene::{Curve, Ease, Spacing};
use crate::vertex::Options;
use bytemuck::Zeroable;
use std::ops::Range;

mod chunks;
mod pack;
mod update;

pub use chunks::{chunks, chunks_lowered};
use pack::Source;
pub use update::Changed;

/// Header flag: a Lagrange curve, evaluated from each span's Chebyshev coefficients.
pub const FLAG_LAGRANGE: u32 = 1;
/// Header flag: per-segment (start time, duration) in the control values' `w`.
pub const FLAG_TIMED: u32 = 2;
/// Header flag: explicit per-segment sample positions.
pub const FLAG_FRAMES: u32 = 4;
/// Header flag: arc-length spacing.
pub const FLAG_ARC_LENGTH: u32 = 8;
/// Header flag: smoothstep easing of arc-length spacing.
pub const FLAG_EASE_IN_OUT: u32 = 16;
/// Header flag: per-segment sample counts from Wang's formula.
pub const FLAG_ADAPTIVE: u32 = 32;
/// Header flag: rational segments, `(w·P, w)` per control value and (start, duration) in the
/// fifth slot of each segment ([`crate::lower::Form::Rational`]).
pub const FLAG_RATIONAL: u32 = 64;
/// Params flag: outputs placed by the GPU prefix scan (the batch has adaptive curves).
pub const SCAN: u32 = 2;
/// Params flag: write derivatives and arc length.
pub const WANT_EXTRAS: u32 = 1;

/// Curves packed for the GPU: the contents of the storage buffers, plus per-curve vertex ranges.
///
/// ```
/// use splinetess::{Batch, Curve, Ends, KindName};
/// let pts = (0..5).map(|i| glam::DVec3::new(i as f64, (i % 2) as f64, 0.0)).collect();
/// let curve = Curve::new(KindName::Bspline, Ends::Open, pts, vec![]);
/// let batch = Batch::new(&[curve], Default::default())?;
/// // Two segments of 16 samples: 33 vertices.
/// assert_eq!(batch.ranges, vec![0..33]);
/// # Ok::<(), splinetess::SceneError>(())
/// ```
#[derive(Debug, Clone, Default)]
pub struct Batch {
    /// Per-curve records.
    pub headers: Vec<CurveHeader>,
    /// Control arrays of all curves, `[x, y, z, w]` (`w`: segment timing; Lagrange curves hold
    /// each span's Chebyshev coefficients instead, [`crate::lower::lagrange_chebyshev`]),
    /// followed by 3 zero entries so that every four-wide window is in bounds.
    pub control: Vec<[f32; 4]>,
    /// Distinct basis matrices; `bases[i][k]` is row `k` (coefficients of `u^k`).
    pub bases: Vec<[[f32; 4]; 4]>,
    /// Explicit sample positions of frame-sampled curves.
    pub sampling: Vec<SegmentSampling>,
    /// Per-curve colours (straight RGBA).
    pub colors: Vec<[f32; 4]>,
    /// Per-curve origins ([`crate::origin::origin_of`]): control values, and the positions the
    /// GPU writes, are relative to them.
    pub origins: Vec<glam::DVec3>,
    /// Vertex range of each curve in the output.
    pub ranges: Vec<Range<u32>>,
    /// Total segments.
    pub segment_count: u32,
    /// Total vertices.
    pub vertex_count: u32,
    /// What to compute besides positions.
    pub options: Options,
    /// Whether the arc-length passes must run (extras requested or arc-length spacing).
    pub needs_lengths: bool,
    /// Whether the GPU places the outputs (adaptive curves): `ranges` and `vertex_count` are then
    /// upper bounds until the scan has run.
    pub scan: bool,
    /// Scratch space of [`Batch::update_curves`], kept between calls.
    scratch: UpdateScratch,
}

/// The lowered curves of each run of the last in-place update, kept for the next one (no
/// allocation per frame for matrix kinds).
#[derive(Debug, Clone, Default)]
struct UpdateScratch(Vec<Vec<Lowered>>);

impl Batch {
    /// Packs curves; errors only when the output would exceed [`MAX_OUTPUT_BYTES`](crate::lower::MAX_OUTPUT_BYTES).
    pub fn new(curves: &[Curve], options: Options) -> Result<Batch, SceneError> {
        let threads = crate::parallel::threads();
        Batch::from_lowered(curves, &lower(curves, threads), options, threads)
    }

    /// Packs curves whose plans are already built.
    pub fn from_plans(
        curves: &[Curve],
        plans: &[Plan],
        options: Options,
    ) -> Result<Batch, SceneError> {
        let exact: u64 = plans.iter().map(|p| p.vertex_count as u64).sum();
        let sources: Vec<Source<'_>> = plans.iter().map(Source::Plan).collect();
        Batch::pack(curves, &sources, exact, options, 1)
    }

    /// Packs lowered curves ([`lower`]) on `threads` threads.
    pub fn from_lowered(
        curves: &[Curve],
        lowered: &[Lowered],
        options: Options,
        threads: usize,
    ) -> Result<Batch, SceneError> {
        let exact: u64 = lowered
            .iter()
            .map(|l| match l {
                Lowered::Plan(p) => p.vertex_count as u64,
                direct => direct.vertex_bound() as u64,
            })
            .sum();
        let sources: Vec<Source<'_>> = lowered.iter().map(Source::of).collect();
        Batch::pack(curves, &sources, exact, options, threads)
    }
}

impl Batch {
    /// The dispatch parameters.
    pub fn params(&self) -> Params {
        let (control_step, shape) = self.uniform_shape().unwrap_or_default();
        Params {
            curve_count: self.headers.len() as u32,
            segment_count: self.segment_count,
            flags: self.params_flags(),
            control_step,
            shape,
        }
    }

    /// `WANT_EXTRAS` and `SCAN` as this batch needs them.
    pub fn params_flags(&self) -> u32 {
        (if self.options.extras { WANT_EXTRAS } else { 0 }) | if self.scan { SCAN } else { 0 }
    }

    /// The union of the curves' `FLAG_*` bits.
    pub fn curve_flags(&self) -> u32 {
        self.headers.iter().fold(0, |f, h| f | h.flags)
    }

    /// `(control values per curve, shared header)` when every curve has the same header but for
    /// where it starts (same kind, point count, sampling and basis matrix; not frame-sampled or
    /// adaptive): the shader then derives a segment's curve by one division and reads no
    /// header. The shared header's bases are zero.
    pub fn uniform_shape(&self) -> Option<(u32, CurveHeader)> {
        let first = *self.headers.first()?;
        if first.flags & (FLAG_FRAMES | FLAG_ADAPTIVE) != 0 {
            return None;
        }
        let step = match self.headers.get(1) {
            Some(h) => h.control_base,
            None => self.control.len() as u32,
        };
        let shape = CurveHeader {
            control_base: 0,
            vertex_base: 0,
            segment_base: 0,
            ..first
        };
        let same = self.headers.iter().enumerate().all(|(c, h)| {
            let c = c as u32;
            *h == CurveHeader {
                control_base: c * step,
                vertex_base: c * first.vertex_count,
                segment_base: c * first.segments,
                ..shape
            }
        });
        same.then_some((step, shape))
    }
}

#[cfg(test)]
mod tests {
    use super::update::check_then_write;
    use super::*;
    use crate::kind::{Ends, KindName};
    use glam::DVec3;

    fn line(n: usize, samples: u32) -> Curve {
        let pts = (0..n).map(|i| DVec3::new(i as f64, 0.0, 0.0)).collect();
        let mut c = Curve::new(KindName::Linear, Ends::Open, pts, vec![]);
        c.sampling = crate::scene::Sampling::PerSegment(samples);
        c
    }

    #[test]
    fn parallel_packing_equals_packing_plan_by_plan() {
        // Mixed kinds, times, frames, adaptive and arc-length curves: parts of 4096 curves.
        let curves = &crate::random::mixed_curves(20_000, 5);
        let plans: Vec<Plan> = curves.iter().map(Plan::new).collect();
        for options in [Options::default(), Options { extras: true }] {
            let one = Batch::from_plans(curves, &plans, options).unwrap();
            for threads in [1, 3] {
                let par =
                    Batch::from_lowered(curves, &lower(curves, threads), options, threads).unwrap();
                same_contents(&par, &one);
            }
        }
    }

    /// The scene's curves moved by `d` (every `far`-th one far away, so that its origin moves).
    fn moved(curves: &[Curve], d: f64, far: usize) -> Vec<Curve> {
        curves
            .iter()
            .enumerate()
            .map(|(i, c)| {
                let mut c = c.clone();
                let shift = if i % far == 0 { 3.0e6 } else { d };
                // Positions only: quadratic-derivatives curves keep their derivative entries.
                let step = crate::origin::position_step(c.kind);
                c.points
                    .iter_mut()
                    .step_by(step)
                    .for_each(|p| *p += DVec3::new(shift, -d, 0.0));
                c.color[0] = (c.color[0] + 0.25) % 1.0;
                c
            })
            .collect()
    }

    fn same_contents(a: &Batch, b: &Batch) {
        assert_eq!(a.headers, b.headers);
        assert_eq!(a.control, b.control);
        assert_eq!(a.bases, b.bases);
        assert_eq!(a.sampling, b.sampling);
        assert_eq!(a.colors, b.colors);
        assert_eq!(a.origins, b.origins);
        assert_eq!(a.ranges, b.ranges);
        let totals = |b: &Batch| (b.segment_count, b.vertex_count, b.needs_lengths, b.scan);
        assert_eq!(totals(a), totals(b));
    }

    #[test]
    fn updates_in_place_equal_packing_afresh_over_several_ranges_and_runs() {
        // 9000 curves: several runs.
        let original = crate::random::mixed_curves(9000, 31);
        let mut batch = Batch::new(&original, Options::default()).unwrap();
        let all = FLAG_LAGRANGE | FLAG_TIMED | FLAG_FRAMES | FLAG_ARC_LENGTH | FLAG_ADAPTIVE;
        assert_eq!(batch.curve_flags() & all, all);
        let mut now = original.clone();
        for (k, (range, runs)) in [
            (0..9000, 3),
            (1234..5678, 2),
            (4095..4097, 3),
            (0..9000, 1),
            (8999..9000, 2),
        ]
        .into_iter()
        .enumerate()
        {
            let moved = moved(&original[range.clone()], k as f64 + 0.5, 7 + k);
            let changed = batch.update_curves_on(range.start, &moved, runs).unwrap();
            now[range.clone()].clone_from_slice(&moved);
            let fresh = Batch::new(&now, Options::default()).unwrap();
            same_contents(&batch, &fresh);
            assert!(batch.origins[range.clone()].iter().any(|o| o.x > 1e6));
            assert_eq!(changed.curves, range);
            let (h0, h1) = (fresh.headers[range.start], fresh.headers.get(range.end));
            assert_eq!(
                changed.control,
                h0.control_base as usize
                    ..h1.map_or(fresh.control.len() - 3, |h| h.control_base as usize)
            );
        }
    }

    #[test]
    fn a_refused_update_changes_nothing_wherever_the_other_shape_is() {
        let original = crate::random::mixed_curves(9000, 37);
        let batch = Batch::new(&original, Options::default()).unwrap();
        let moved = moved(&original, 2.5, 5);
        let catmull = |c: &Curve| c.kind == KindName::CatmullRom && c.times.is_none();
        // One point fewer; the same sizes but another basis matrix (a Catmull-Rom curve as a
        // B-spline); planned instead of direct (keyframe times added).
        let fewer = |c: &mut Curve| {
            c.points.pop();
        };
        let other_matrix = |c: &mut Curve| c.kind = KindName::Bspline;
        let timed = |c: &mut Curve| {
            let keys = c.points.len() + usize::from(c.ends == Ends::Closed);
            c.times = Some((0..keys).map(|t| t as f64).collect());
        };
        let changes: [&dyn Fn(&mut Curve); 3] = [&fewer, &other_matrix, &timed];
        for (at, change) in [(10, 0), (4500, 1), (8800, 2), (3000, 0), (6001, 1)] {
            // The first suitable curve from `at` on: early, middle and last runs.
            let i = (at..9000).find(|&i| catmull(&original[i]) && original[i].points.len() > 5);
            let i = i.expect("a Catmull-Rom curve");
            let mut curves = moved.clone();
            changes[change](&mut curves[i]);
            for runs in [1, 3] {
                let mut b = batch.clone();
                let e = b.update_curves_on(0, &curves, runs).unwrap_err();
                assert!(e.to_string().contains(&format!("curve {i}:")), "{e}");
                same_contents(&b, &batch);
                // A sub-range holding the curve: refused too.
                let e = b
                    .update_curves_on(i - 3, &curves[i - 3..], runs)
                    .unwrap_err();
                assert!(e.to_string().starts_with("update in place"), "{e}");
                same_contents(&b, &batch);
            }
        }
        // Past the end.
        let mut b = batch.clone();
        assert!(b.update_curves_on(8999, &moved[..2], 2).is_err());
        same_contents(&b, &batch);
    }

    #[test]
    fn check_then_write_writes_only_when_every_check_passes() {
        use std::sync::atomic::{AtomicUsize, Ordering};
        let written = AtomicUsize::new(0);
        let write = |_: usize| {
            written.fetch_add(1, Ordering::SeqCst);
        };
        for jobs in [1, 3] {
            written.store(0, Ordering::SeqCst);
            let last = jobs - 1;
            let refuse = |j: &mut usize| match *j == last {
                true => Err(SceneError::Shape(format!("job {j}"))),
                false => Ok(()),
            };
            let e = check_then_write((0..jobs).collect(), refuse, write).unwrap_err();
            assert_eq!(e.to_string(), format!("update in place: job {last}"));
            assert_eq!(written.load(Ordering::SeqCst), 0);
            // A check that panics, on the calling thread or another: resumed here, nothing
            // written, no job left waiting at the barrier.
            for at in [0, last] {
                let panics = |j: &mut usize| match *j == at {
                    true => panic!("check {j}"),
                    false => Ok(()),
                };
                let caught = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                    check_then_write((0..jobs).collect(), panics, write)
                }));
                assert!(caught.is_err());
                assert_eq!(written.load(Ordering::SeqCst), 0);
            }
            check_then_write((0..jobs).collect(), |_| Ok(()), write).unwrap();
            assert_eq!(written.load(Ordering::SeqCst), jobs);
        }
    }

    #[test]
    fn chunks_respect_the_binding_limit_and_cover_every_curve() {
        // Each curve: 3 segments × 4 + 1 = 13 vertices = 208 bytes of output.
        let curves: Vec<Curve> = (0..100).map(|_| line(4, 4)).collect();
        let plans: Vec<Plan> = curves.iter().map(Plan::new).collect();
        let ranges = chunks(&plans, Options::default(), 1000, u64::MAX).unwrap();
        assert_eq!(ranges.first().unwrap().start, 0);
        assert_eq!(ranges.last().unwrap().end, 100);
        for w in ranges.windows(2) {
            assert_eq!(w[0].end, w[1].start);
        }
        for r in &ranges {
            let bytes: u64 = plans[r.clone()]
                .iter()
                .map(|p| p.vertex_count as u64 * 16)
                .sum();
            assert!(bytes <= 1000 && !r.is_empty());
        }
        // Four curves of 208 bytes fit in 1000; a fifth does not.
        assert_eq!(ranges[0], 0..4);
        // Segment limit: 3 segments each, at most 7 per chunk -> 2 curves.
        let ranges = chunks(&plans, Options::default(), u64::MAX, 7).unwrap();
        assert!(ranges.iter().all(|r| r.len() == 2));
        // A curve that alone exceeds the limit is an error naming it.
        let big = [line(4, 4), line(400, 4)];
        let plans: Vec<Plan> = big.iter().map(Plan::new).collect();
        let e = chunks(&plans, Options::default(), 1000, u64::MAX).unwrap_err();
        assert!(
            matches!(e, SceneError::CurveTooLarge { curve: 1, .. }),
            "{e}"
        );
    }
}
