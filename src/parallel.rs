//! Work split over the machine's threads: the thread count (read once per process), runs of a
//! range, and jobs run on scoped threads with their results in order.

use std::ops::Range;
use std::sync::OnceLock;

/// Threads available to this process, read once: `available_parallelism` reads cgroup files
/// on every call, which costs more than the work of a short curve.
pub fn threads() -> usize {
    static THREADS: OnceLock<usize> = OnceLock::new();
    *THREADS.get_or_init(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
}

/// `0..len` in at most `threads` consecutive runs of at least `min` (but for a shorter whole),
/// for [`run_jobs`].
pub fn runs(len: usize, threads: usize, min: usize) -> Vec<Range<usize>> {
    let per = len.div_ceil(threads.max(1)).max(min).max(1);
    (0..len)
        .step_by(per)
        .map(|a| a..(a + per).min(len))
        .collect()
}

/// Runs `f` on every job, each on its own thread when there are several; results in job
/// order. A panic in a job is resumed here, never turned into a missing result.
pub fn run_jobs<T: Send, R: Send>(jobs: Vec<T>, f: impl Fn(T) -> R + Sync) -> Vec<R> {
    if jobs.len() <= 1 {
        return jobs.into_iter().map(f).collect();
    }
    let f = &f;
    std::thread::scope(|scope| {
        let handles: Vec<_> = jobs
            .into_iter()
            .map(|job| scope.spawn(move || f(job)))
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().unwrap_or_else(|e| std::panic::resume_unwind(e)))
            .collect()
    })
}
