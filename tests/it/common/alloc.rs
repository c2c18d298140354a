//! The test binary's allocator: the system's, counting live bytes and their peak per thread
//! ([`peak_of`], exact beside other tests) and, once a [`Peak`] has started, over every thread
//! (for a test that runs [`alone`](super::alone) in a process of its own, where no other test
//! allocates).

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicBool, AtomicIsize, Ordering::Relaxed};

struct Counting;

thread_local! {
    static LIVE: Cell<isize> = const { Cell::new(0) };
    static PEAK: Cell<isize> = const { Cell::new(0) };
}

/// Whether every thread's allocations are counted (from the first [`Peak::start`] on).
static ALL: AtomicBool = AtomicBool::new(false);
static ALL_LIVE: AtomicIsize = AtomicIsize::new(0);
static ALL_PEAK: AtomicIsize = AtomicIsize::new(0);

fn grew(n: usize) {
    let _ = LIVE.try_with(|live| {
        let v = live.get() + n as isize;
        live.set(v);
        let _ = PEAK.try_with(|p| p.set(p.get().max(v)));
    });
    if ALL.load(Relaxed) {
        let live = ALL_LIVE.fetch_add(n as isize, Relaxed) + n as isize;
        ALL_PEAK.fetch_max(live, Relaxed);
    }
}

fn shrank(n: usize) {
    let _ = LIVE.try_with(|live| live.set(live.get() - n as isize));
    if ALL.load(Relaxed) {
        ALL_LIVE.fetch_sub(n as isize, Relaxed);
    }
}

// SAFETY: every call is forwarded to `System`; the counters are thread-local cells and atomics.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            grew(layout.size());
        }
        p
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        let p = unsafe { System.alloc_zeroed(layout) };
        if !p.is_null() {
            grew(layout.size());
        }
        p
    }
    unsafe fn dealloc(&self, p: *mut u8, layout: Layout) {
        unsafe { System.dealloc(p, layout) };
        shrank(layout.size());
    }
    unsafe fn realloc(&self, p: *mut u8, layout: Layout, new: usize) -> *mut u8 {
        let q = unsafe { System.realloc(p, layout, new) };
        if !q.is_null() {
            // Counted as a copy: old and new both held for a moment (an upper bound where the
            // system grows the block in place).
            grew(new);
            shrank(layout.size());
        }
        q
    }
}

#[global_allocator]
static COUNTING: Counting = Counting;

/// `f`'s result and the most bytes this thread held during it beyond what it held before
/// (the result's own included).
pub fn peak_of<T>(f: impl FnOnce() -> T) -> (T, usize) {
    let base = LIVE.with(Cell::get);
    PEAK.with(|p| p.set(base));
    let out = f();
    let peak = PEAK.with(Cell::get) - base;
    (out, peak.max(0) as usize)
}

/// The peak of the bytes every thread allocated beyond those live when it started. Only in a
/// test run [`alone`](super::alone): other tests' allocations would count.
pub struct Peak(isize);

impl Peak {
    pub fn start() -> Peak {
        assert!(
            super::is_alone(),
            "a process-wide measurement needs common::alone"
        );
        ALL.store(true, Relaxed);
        let live = ALL_LIVE.load(Relaxed);
        ALL_PEAK.store(live, Relaxed);
        Peak(live)
    }

    pub fn bytes(&self) -> usize {
        (ALL_PEAK.load(Relaxed) - self.0).max(0) as usize
    }
}
