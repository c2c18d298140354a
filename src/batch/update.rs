//! Rewriting packed curves in place with curves of the same shapes (an animation's next frame):
//! every shape checked before anything is written.

use super::pack::Packer;
use super::*;

/// One run of curves rewritten by [`Batch::update_curves`]: the curves, their lowered forms,
/// and their slices of the batch's arrays.
pub(super) struct UpdateRun<'a> {
    /// Index of the run's first curve in the batch.
    first: usize,
    curves: &'a [Curve],
    lowered: &'a mut Vec<Lowered>,
    control: &'a mut [[f32; 4]],
    sampling: &'a mut [SegmentSampling],
    colors: &'a mut [[f32; 4]],
    origins: &'a mut [glam::DVec3],
}

/// Curves per run of [`Batch::update_curves`] at least. A second thread pays only on long runs:
/// on a loaded two-core machine, waiting for it to be scheduled cost more than it saved
/// (10 000 curves: 0.6 – 0.9 ms on one thread, 0.7 – 3.1 ms on two).
pub(super) const UPDATE_RUN: usize = 32_768;

/// Runs `check` on every job, then `write` on every job only when every check passed: a failed
/// check leaves everything unwritten. Jobs run on their own threads (the first on the calling
/// one), the two phases separated by a barrier, so one thread per job serves both. The error
/// is the first in job order; a panic in a job is resumed here.
pub(super) fn check_then_write<J: Send>(
    mut jobs: Vec<J>,
    check: impl Fn(&mut J) -> Result<(), SceneError> + Sync,
    write: impl Fn(J) + Sync,
) -> Result<(), SceneError> {
    use std::sync::atomic::{AtomicBool, Ordering};
    if jobs.len() <= 1 {
        for job in jobs.iter_mut() {
            check(job)?;
        }
        jobs.into_iter().for_each(write);
        return Ok(());
    }
    let barrier = std::sync::Barrier::new(jobs.len());
    let failed = AtomicBool::new(false);
    /// Arrives at the barrier when dropped, on a panic too (then as a failure), so that no job
    /// waits for one that will never come.
    struct Arrive<'a>(&'a std::sync::Barrier, &'a AtomicBool);
    impl Drop for Arrive<'_> {
        fn drop(&mut self) {
            if std::thread::panicking() {
                self.1.store(true, Ordering::SeqCst);
            }
            self.0.wait();
        }
    }
    let run = |mut job: J| -> Result<(), SceneError> {
        let arrive = Arrive(&barrier, &failed);
        let checked = check(&mut job);
        if checked.is_err() {
            failed.store(true, Ordering::SeqCst);
        }
        drop(arrive);
        if !failed.load(Ordering::SeqCst) {
            write(job);
        }
        checked
    };
    let run = &run;
    let results: Vec<Result<(), SceneError>> = std::thread::scope(|scope| {
        let mut jobs = jobs.into_iter();
        let here = jobs.next();
        let handles: Vec<_> = jobs.map(|job| scope.spawn(move || run(job))).collect();
        let mine = here.map(run);
        mine.into_iter()
            .chain(
                handles
                    .into_iter()
                    .map(|h| h.join().unwrap_or_else(|e| std::panic::resume_unwind(e))),
            )
            .collect()
    });
    results.into_iter().collect()
}

/// What [`Batch::update_curves`] rewrote: ranges of curves, control values and sampling
/// records.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Changed {
    /// Curves (headers, colours).
    pub curves: Range<usize>,
    /// Control values.
    pub control: Range<usize>,
    /// Sampling records.
    pub sampling: Range<usize>,
}

impl Batch {
    /// Rewrites in place the curves packed at `first..first + curves.len()` with `curves`: the
    /// same curves moved, as an animation sends them each frame. Each must pack to the header
    /// it replaces (same kind, ends, point count, sampling, times or not…); its control values,
    /// sampling records, colour and origin are rewritten, nothing else. Matrix kinds are written
    /// straight from their points; lowered curves (natural's solve, per-point tcb, times,
    /// Lagrange, adaptive or frame sampling, arc length) are re-planned, which allocates. A
    /// curve of another shape is an error and leaves the batch unchanged. The result names
    /// what changed, for [`crate::gpu::Tessellator::write_changed`].
    ///
    /// Every curve's shape is checked against its header before anything is written; then the
    /// curves are written straight into the batch's arrays (from 65 536 curves on, in runs on
    /// parallel threads; below that one thread is faster).
    pub fn update_curves(&mut self, first: usize, curves: &[Curve]) -> Result<Changed, SceneError> {
        let threads = crate::parallel::threads();
        let runs = threads.clamp(1, (curves.len() / UPDATE_RUN).max(1));
        self.update_curves_on(first, curves, runs)
    }

    /// [`Batch::update_curves`] in `runs` runs of curves, each on its own thread.
    pub(super) fn update_curves_on(
        &mut self,
        first: usize,
        curves: &[Curve],
        runs: usize,
    ) -> Result<Changed, SceneError> {
        let end = first + curves.len();
        if end > self.headers.len() {
            return Err(SceneError::Shape(format!(
                "curves {first}..{end} of a batch of {}",
                self.headers.len()
            )));
        }
        if curves.is_empty() {
            return Ok(Changed::default());
        }
        let Batch {
            headers,
            control,
            bases,
            sampling,
            colors,
            origins,
            scratch,
            ..
        } = self;
        let (headers, bases) = (&headers[..], &bases[..]);
        // Where curve `g`'s control values and sampling records start (`g` up to the count).
        let totals = [control.len() - 3, sampling.len()];
        let starts = |g: usize| {
            headers.get(g).map_or(totals, |h| {
                [h.control_base as usize, h.sampling_base as usize]
            })
        };
        let ([c0, s0], [c1, s1]) = (starts(first), starts(end));
        let n = curves.len();
        let runs = runs.clamp(1, n);
        let per = n.div_ceil(runs);
        scratch.0.resize_with(runs, Vec::new);
        // Split the rewritten part of every array at the runs' starts.
        let (mut c, mut s, mut col, mut o) = (
            &mut control[c0..c1],
            &mut sampling[s0..s1],
            &mut colors[first..end],
            &mut origins[first..end],
        );
        let mut jobs = Vec::with_capacity(runs);
        for (start, lowered) in (0..n).step_by(per).zip(scratch.0.iter_mut()) {
            let r = start..(start + per).min(n);
            let (g0, g1) = (first + r.start, first + r.end);
            let ([a0, b0], [a1, b1]) = (starts(g0), starts(g1));
            let (cj, c_rest) = std::mem::take(&mut c).split_at_mut(a1 - a0);
            let (sj, s_rest) = std::mem::take(&mut s).split_at_mut(b1 - b0);
            let (colj, col_rest) = std::mem::take(&mut col).split_at_mut(r.len());
            let (oj, o_rest) = std::mem::take(&mut o).split_at_mut(r.len());
            (c, s, col, o) = (c_rest, s_rest, col_rest, o_rest);
            jobs.push(UpdateRun {
                first: g0,
                curves: &curves[r],
                lowered,
                control: cj,
                sampling: sj,
                colors: colj,
                origins: oj,
            });
        }
        let check = |run: &mut UpdateRun<'_>| -> Result<(), SceneError> {
            // Only the planned curves are kept for the write (a direct one is cheaper to lower
            // again than to store).
            run.lowered.clear();
            let mut packer = Packer::default();
            // The last direct kind whose matrix was found at its header's basis index.
            let mut verified: Option<(crate::kind::Kind, u32)> = None;
            for (i, c) in run.curves.iter().enumerate() {
                let g = run.first + i;
                let direct = Lowered::direct(c);
                let src = match &direct {
                    Some(l) => Source::of(l),
                    None => {
                        run.lowered.push(Lowered::Plan(Box::new(Plan::new(c))));
                        Source::of(&run.lowered[run.lowered.len() - 1])
                    }
                };
                let shape = packer.shape(c, src);
                let old = headers[g];
                let new = CurveHeader {
                    control_base: old.control_base,
                    vertex_base: old.vertex_base,
                    basis: old.basis,
                    segment_base: old.segment_base,
                    sampling_base: old.sampling_base,
                    ..shape
                };
                let same_matrix = match (src, verified) {
                    (Source::Direct(k, ..), Some((v, b))) if *k == v && b == old.basis => true,
                    _ => {
                        let same = bases.get(old.basis as usize) == Some(&packer.matrix(src));
                        if let (true, Source::Direct(k, ..)) = (same, src) {
                            verified = Some((*k, old.basis));
                        }
                        same
                    }
                };
                if new != old || !same_matrix {
                    return Err(SceneError::Shape(format!(
                        "curve {g}: packs as {new:?}, not as {old:?}"
                    )));
                }
                let [n_control, n_sampling, _, _] = src.sizes();
                let ([a0, b0], [a1, b1]) = (starts(g), starts(g + 1));
                if [n_control, n_sampling] != [a1 - a0, b1 - b0] {
                    return Err(SceneError::Shape(format!(
                        "curve {g}: {n_control} control values and {n_sampling} sampling records, packed as {} and {}",
                        a1 - a0,
                        b1 - b0
                    )));
                }
            }
            Ok(())
        };
        let write = |run: UpdateRun<'_>| {
            let mut packer = Packer::default();
            let (mut at_control, mut at_sampling) = (0, 0);
            let mut planned = run.lowered.iter();
            for (i, c) in run.curves.iter().enumerate() {
                let direct = Lowered::direct(c);
                let src = match &direct {
                    Some(l) => Source::of(l),
                    // The check lowered the same curves the same way.
                    None => Source::of(planned.next().expect("a plan per planned curve")),
                };
                let [n_control, n_sampling, _, _] = src.sizes();
                run.origins[i] = packer.write(
                    &mut run.control[at_control..at_control + n_control],
                    &mut run.sampling[at_sampling..at_sampling + n_sampling],
                    c,
                    src,
                );
                run.colors[i] = c.color;
                at_control += n_control;
                at_sampling += n_sampling;
            }
        };
        check_then_write(jobs, check, write)?;
        Ok(Changed {
            curves: first..end,
            control: c0..c1,
            sampling: s0..s1,
        })
    }
}
