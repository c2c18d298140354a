//! Packing validated curves into the storage-buffer layout the compute shader reads
//! (`shaders/tessellate.wgsl` declares the same structs).

use crate::error::SceneError;
use crate::plan::{Form, Plan, Samples};
use crate::scene::{Curve, Ease, Spacing};
use bytemuck::{Pod, Zeroable};
use std::ops::Range;

/// One tessellated vertex: position and the curve parameter.
///
/// This is the layout of the vertex buffer (`array<vec4<f32>>` in WGSL, stride 16 bytes).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct Vertex {
    /// x, y, z in scene units.
    pub position: [f32; 3],
    /// Curve parameter: `i + u` on segment `i` (the last vertex has `segments`), or the time
    /// `t_i + u·(t_{i+1} − t_i)` when the curve has `times`.
    pub param: f32,
}

/// Derivatives and arc length of one vertex (`Extra` in WGSL, 32 bytes).
///
/// Derivatives are with respect to the segment parameter `u`, or to time when the curve has
/// `times`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct Extra {
    /// First derivative (velocity).
    pub velocity: [f32; 3],
    /// Arc length from the curve's start.
    pub s: f32,
    /// Second derivative (acceleration).
    pub acceleration: [f32; 3],
    /// Padding.
    pub _pad: f32,
}

impl Extra {
    /// `|velocity|`.
    pub fn speed(&self) -> f32 {
        glam::Vec3::from(self.velocity).length()
    }

    /// `velocity / |velocity|`, or zero where the curve stands still.
    pub fn unit_tangent(&self) -> [f32; 3] {
        glam::Vec3::from(self.velocity).normalize_or_zero().into()
    }
}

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
/// Params flag: outputs placed by the GPU prefix scan (the batch has adaptive curves).
pub const SCAN: u32 = 2;
/// Params flag: write derivatives and arc length.
pub const WANT_EXTRAS: u32 = 1;
/// Pieces of the per-segment arc-length table (`PIECES` in WGSL).
pub const LENGTH_PIECES: u32 = 16;

/// Per-curve record of the compute shader (`CurveHeader` in WGSL), 48 bytes.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default, Pod, Zeroable)]
pub struct CurveHeader {
    /// Index of the curve's first control value in the control buffer.
    pub control_base: u32,
    /// Window step per segment (kind's window rule).
    pub stride: u32,
    /// Number of segments (≥ 1).
    pub segments: u32,
    /// Samples per segment `S` (uniform sampling and arc-length spacing).
    pub samples: u32,
    /// Index of the curve's first vertex in the vertex buffer.
    pub vertex_base: u32,
    /// Index of the curve's basis matrix.
    pub basis: u32,
    /// Sum of the segments of all earlier curves (the shader finds a segment's curve by binary
    /// search over this field).
    pub segment_base: u32,
    /// `FLAG_*` bits.
    pub flags: u32,
    /// Index of the curve's first [`SegmentSampling`] (frame sampling).
    pub sampling_base: u32,
    /// Number of control points (Lagrange).
    pub points: u32,
    /// Vertices of the curve (adaptive curves: an upper bound; the GPU places the actual ones).
    pub vertex_count: u32,
    /// Adaptive curves: the tolerance in scene units.
    pub tolerance: f32,
}

/// Explicit sample positions of one segment (`Sampling` in WGSL).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct SegmentSampling {
    /// First vertex of the segment within its curve.
    pub first: u32,
    /// Vertices on the segment.
    pub count: u32,
    /// `u` of the first vertex.
    pub u0: f32,
    /// Step of `u`.
    pub du: f32,
}

/// Uniform parameters of one dispatch (`Params` in WGSL), 64 bytes.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct Params {
    /// Curves in the batch.
    pub curve_count: u32,
    /// Segments in the batch.
    pub segment_count: u32,
    /// `WANT_EXTRAS` and `SCAN` bits.
    pub flags: u32,
    /// Uniform-shape batches ([`Batch::uniform_shape`]): control values per curve.
    pub control_step: u32,
    /// Uniform-shape batches: the header every curve shares, but for its bases (curve `c` starts
    /// at control `c·control_step`, vertex `c·vertex_count`, segment `c·segments`).
    pub shape: CurveHeader,
}

/// What a tessellation computes besides positions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Options {
    /// Velocity, acceleration and arc length per vertex ([`Extra`]).
    pub extras: bool,
}

/// Upper bound of the output of one batch (vertices plus derivatives), in bytes (4 GiB): larger
/// batches are rejected up front rather than failing in the driver. Batches beyond the device's
/// binding limits are split into chunks ([`chunks`]).
pub const MAX_OUTPUT_BYTES: u64 = 4 << 30;

/// GPU memory one curve needs per buffer: vertex output, derivative output, control values,
/// header, arc-length table, sampling records.
fn curve_bytes(plan: &Plan, options: Options) -> [u64; 6] {
    let v = vertex_bound(plan) as u64;
    let s = plan.segments as u64;
    let frames = matches!(plan.samples, Samples::Frames(_));
    [
        v * std::mem::size_of::<Vertex>() as u64,
        if options.extras {
            v * std::mem::size_of::<Extra>() as u64
        } else {
            0
        },
        crate::plan::gpu_control_len(plan) as u64 * 16,
        std::mem::size_of::<CurveHeader>() as u64,
        s * (LENGTH_PIECES as u64 + 2) * 4 + 8,
        if frames {
            s * std::mem::size_of::<SegmentSampling>() as u64
        } else {
            0
        },
    ]
}

/// Splits curves into consecutive chunks whose every buffer fits `max_binding` bytes and whose
/// segments fit `max_segments` invocations. A curve that alone exceeds a limit is an error.
pub fn chunks(
    plans: &[Plan],
    options: Options,
    max_binding: u64,
    max_segments: u64,
) -> Result<Vec<Range<usize>>, SceneError> {
    let needs: Vec<([u64; 6], u64)> = plans
        .iter()
        .map(|p| (curve_bytes(p, options), p.segments as u64))
        .collect();
    chunk_ranges(&needs, max_binding, max_segments)
}

/// [`chunks`] from each curve's buffer bytes and segments.
fn chunk_ranges(
    needs: &[([u64; 6], u64)],
    max_binding: u64,
    max_segments: u64,
) -> Result<Vec<Range<usize>>, SceneError> {
    let mut out = Vec::new();
    let mut start = 0;
    let mut used = [0u64; 6];
    let mut segments = 0u64;
    for (i, (need, segs)) in needs.iter().enumerate() {
        // 3 padding control values at the end of every chunk.
        let fits = |used: &[u64; 6], total: u64| {
            (0..6).all(|k| used[k] + need[k] + if k == 2 { 48 } else { 0 } <= max_binding)
                && total + segs <= max_segments
        };
        if !fits(&used, segments) {
            if i == start {
                let bytes = *need.iter().max().unwrap_or(&0);
                return Err(SceneError::CurveTooLarge {
                    curve: i,
                    bytes,
                    max: max_binding,
                });
            }
            out.push(start..i);
            start = i;
            used = [0; 6];
            segments = 0;
            if !fits(&used, segments) {
                let bytes = *need.iter().max().unwrap_or(&0);
                return Err(SceneError::CurveTooLarge {
                    curve: i,
                    bytes,
                    max: max_binding,
                });
            }
        }
        for k in 0..6 {
            used[k] += need[k];
        }
        segments += segs;
    }
    if start < needs.len() {
        out.push(start..needs.len());
    }
    Ok(out)
}

/// A curve as packing sees it: evaluated by its kind's own basis matrix straight from its points
/// (no plan built: the control array is written in place), or lowered to a [`Plan`] first
/// (natural, per-point tcb, times, Lagrange, adaptive or frame sampling, arc-length spacing).
#[derive(Debug, Clone)]
pub enum Lowered {
    /// A matrix kind with uniform samples and parameter spacing.
    Direct {
        /// The kind's matrix and window rule.
        kind: crate::kind::Kind,
        /// Samples per segment.
        samples: u32,
        /// Segments.
        segments: usize,
        /// Length of the control array.
        control: usize,
    },
    /// Anything else.
    Plan(Box<Plan>),
}

impl Lowered {
    /// Lowers `c` (cheaply when it is direct).
    pub fn new(c: &Curve) -> Lowered {
        Lowered::direct(c).unwrap_or_else(|| Lowered::Plan(Box::new(Plan::new(c))))
    }

    /// `c` lowered when it is direct (no plan needed), else `None`.
    fn direct(c: &Curve) -> Option<Lowered> {
        crate::cpu::direct(c).map(|(kind, samples)| Lowered::Direct {
            samples,
            segments: kind.segments(c.points.len(), c.ends),
            control: crate::kind::control_len(&kind, c.ends, c.points.len()),
            kind,
        })
    }

    /// Vertices to reserve ([`vertex_bound`]).
    pub fn vertex_bound(&self) -> usize {
        match self {
            Lowered::Direct {
                samples, segments, ..
            } => segments * *samples as usize + 1,
            Lowered::Plan(p) => vertex_bound(p),
        }
    }

    fn segments(&self) -> usize {
        match self {
            Lowered::Direct { segments, .. } => *segments,
            Lowered::Plan(p) => p.segments,
        }
    }

    /// GPU memory per buffer, as [`curve_bytes`].
    fn bytes(&self, options: Options) -> [u64; 6] {
        match self {
            Lowered::Plan(p) => curve_bytes(p, options),
            Lowered::Direct {
                segments, control, ..
            } => {
                let v = self.vertex_bound() as u64;
                [
                    v * std::mem::size_of::<Vertex>() as u64,
                    if options.extras {
                        v * std::mem::size_of::<Extra>() as u64
                    } else {
                        0
                    },
                    *control as u64 * 16,
                    std::mem::size_of::<CurveHeader>() as u64,
                    *segments as u64 * (LENGTH_PIECES as u64 + 2) * 4 + 8,
                    0,
                ]
            }
        }
    }
}

/// Lowers curves on `threads` threads, each writing its run straight into the result.
pub fn lower(curves: &[Curve], threads: usize) -> Vec<Lowered> {
    let n = curves.len();
    let threads = threads.clamp(1, n.max(1));
    let per = n.div_ceil(threads).max(1);
    let mut out = Vec::with_capacity(n);
    let slots = &mut out.spare_capacity_mut()[..n];
    run_jobs(
        slots.chunks_mut(per).zip(curves.chunks(per)).collect(),
        |(to, from)| {
            for (slot, c) in to.iter_mut().zip(from) {
                slot.write(Lowered::new(c));
            }
        },
    );
    // SAFETY: the first `n` slots are written: `run_jobs` returns once every job has finished
    // (a panic in one is resumed above, and the written values then leak, never read).
    unsafe { out.set_len(n) };
    out
}

/// `0..len` in at most `threads` consecutive runs of at least `min` (but for a shorter whole),
/// for [`run_jobs`].
pub(crate) fn runs(len: usize, threads: usize, min: usize) -> Vec<Range<usize>> {
    let per = len.div_ceil(threads.max(1)).max(min).max(1);
    (0..len)
        .step_by(per)
        .map(|a| a..(a + per).min(len))
        .collect()
}

/// Runs `f` on every job, each on its own thread when there are several; results in job
/// order. A panic in a job is resumed here, never turned into a missing result.
pub(crate) fn run_jobs<T: Send, R: Send>(jobs: Vec<T>, f: impl Fn(T) -> R + Sync) -> Vec<R> {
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

/// [`chunks`] and [`check_budget`] for lowered curves.
pub fn chunks_lowered(
    lowered: &[Lowered],
    options: Options,
    max_binding: u64,
    max_segments: u64,
) -> Result<Vec<Range<usize>>, SceneError> {
    let vertices: u64 = lowered.iter().map(|l| l.vertex_bound() as u64).sum();
    budget(vertices, options)?;
    let needs: Vec<([u64; 6], u64)> = lowered
        .iter()
        .map(|l| (l.bytes(options), l.segments() as u64))
        .collect();
    chunk_ranges(&needs, max_binding, max_segments)
}

/// Checks a whole batch against [`MAX_OUTPUT_BYTES`] before anything is allocated.
pub fn check_budget(plans: &[Plan], options: Options) -> Result<(), SceneError> {
    budget(plans.iter().map(|p| vertex_bound(p) as u64).sum(), options)
}

/// Checks `vertices` vertices against [`MAX_OUTPUT_BYTES`].
pub fn budget(vertices: u64, options: Options) -> Result<(), SceneError> {
    let per_vertex = std::mem::size_of::<Vertex>() as u64
        + if options.extras {
            std::mem::size_of::<Extra>() as u64
        } else {
            0
        };
    let bytes = vertices * per_vertex;
    if bytes > MAX_OUTPUT_BYTES {
        return Err(SceneError::TooLarge {
            vertices,
            bytes,
            budget: MAX_OUTPUT_BYTES,
        });
    }
    Ok(())
}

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
    /// each span's Chebyshev coefficients instead, [`crate::plan::lagrange_chebyshev`]),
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

/// One run of curves rewritten by [`Batch::update_curves`]: the curves, their lowered forms,
/// and their slices of the batch's arrays.
struct UpdateRun<'a> {
    /// Index of the run's first curve in the batch.
    first: usize,
    curves: &'a [Curve],
    lowered: &'a mut Vec<Lowered>,
    control: &'a mut [[f32; 4]],
    sampling: &'a mut [SegmentSampling],
    colors: &'a mut [[f32; 4]],
    origins: &'a mut [glam::DVec3],
}

/// The lowered curves of each run of the last in-place update, kept for the next one (no
/// allocation per frame for matrix kinds).
#[derive(Debug, Clone, Default)]
struct UpdateScratch(Vec<Vec<Lowered>>);

/// Curves per run of [`Batch::update_curves`] at least. A second thread pays only on long runs:
/// on a loaded two-core machine, waiting for it to be scheduled cost more than it saved
/// (10 000 curves: 0.6 – 0.9 ms on one thread, 0.7 – 3.1 ms on two).
const UPDATE_RUN: usize = 32_768;

/// Runs `check` on every job, then `write` on every job only when every check passed: a failed
/// check leaves everything unwritten. Jobs run on their own threads (the first on the calling
/// one), the two phases separated by a barrier, so one thread per job serves both. The error
/// is the first in job order; a panic in a job is resumed here.
fn check_then_write<J: Send>(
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

/// Vertices to reserve for a plan: exact, except adaptive plans, whose f32 counts on the GPU may
/// exceed the f64 ones by one per segment.
pub fn vertex_bound(plan: &Plan) -> usize {
    match plan.samples {
        Samples::Adaptive { .. } => plan.vertex_count + plan.segments,
        _ => plan.vertex_count,
    }
}

fn check_totals(vertices: u64, segments: u64, options: Options) -> Result<(), SceneError> {
    let per_vertex = std::mem::size_of::<Vertex>() as u64
        + if options.extras {
            std::mem::size_of::<Extra>() as u64
        } else {
            0
        };
    let bytes = vertices * per_vertex;
    if bytes > MAX_OUTPUT_BYTES || segments > u32::MAX as u64 / 16 {
        return Err(SceneError::TooLarge {
            vertices,
            bytes,
            budget: MAX_OUTPUT_BYTES,
        });
    }
    Ok(())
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

/// One curve's packing input.
#[derive(Clone, Copy)]
enum Source<'a> {
    /// A matrix kind read straight from the points: kind, samples per segment, segments,
    /// control values.
    Direct(&'a crate::kind::Kind, u32, usize, usize),
    /// A lowered curve.
    Plan(&'a Plan),
}

impl<'a> Source<'a> {
    fn of(l: &'a Lowered) -> Source<'a> {
        match l {
            Lowered::Plan(p) => Source::Plan(p),
            Lowered::Direct {
                kind,
                samples,
                segments,
                control,
            } => Source::Direct(kind, *samples, *segments, *control),
        }
    }

    /// What the curve takes of each buffer: control values, sampling records, segments, vertices
    /// (the bound).
    fn sizes(self) -> [usize; 4] {
        match self {
            Source::Direct(_, samples, segments, control) => {
                [control, 0, segments, segments * samples as usize + 1]
            }
            Source::Plan(p) => [
                crate::plan::gpu_control_len(p),
                match &p.samples {
                    Samples::Frames(f) => f.len(),
                    _ => 0,
                },
                p.segments,
                vertex_bound(p),
            ],
        }
    }
}

/// Where a run of curves is packed: its slices of the batch's buffers, and the batch-wide
/// indices of its first control value, vertex, segment and sampling record.
struct Sink<'a> {
    headers: &'a mut [CurveHeader],
    control: &'a mut [[f32; 4]],
    sampling: &'a mut [SegmentSampling],
    colors: &'a mut [[f32; 4]],
    origins: &'a mut [glam::DVec3],
    ranges: &'a mut [Range<u32>],
    base: [u32; 4],
    /// Written so far: curves, control values, sampling records, segments, vertices.
    at: [usize; 5],
    /// This run's basis matrices (header indices refer to them until the join remaps them).
    bases: Vec<[[f32; 4]; 4]>,
    scan: bool,
    needs_lengths: bool,
}

/// Packs curves one after another into a sink, reusing its scratch space.
#[derive(Default)]
struct Packer {
    control: Vec<glam::DVec3>,
    /// The points of a curve relative to its origin.
    moved: Vec<glam::DVec3>,
    /// The last basis matrix seen and its index: consecutive curves mostly share one.
    last_basis: Option<([[f32; 4]; 4], u32)>,
    /// The last direct kind and its matrix (the cardinal family's matrix is computed).
    last_kind: Option<(crate::kind::Kind, [[f32; 4]; 4])>,
}

/// Index of `m` in `bases`, added when new (a linear search: batches hold a handful of
/// distinct matrices).
fn basis_index(bases: &mut Vec<[[f32; 4]; 4]>, m: [[f32; 4]; 4]) -> u32 {
    let key: [u32; 16] = bytemuck::cast(m);
    match bases
        .iter()
        .position(|b| bytemuck::cast::<_, [u32; 16]>(*b) == key)
    {
        Some(i) => i as u32,
        None => {
            bases.push(m);
            (bases.len() - 1) as u32
        }
    }
}

fn to_f32(p: &glam::DVec3) -> [f32; 4] {
    [p.x as f32, p.y as f32, p.z as f32, 0.0]
}

impl Packer {
    fn basis(&mut self, sink: &mut Sink<'_>, m: [[f32; 4]; 4]) -> u32 {
        match self.last_basis {
            Some((last, i)) if last == m => i,
            _ => {
                let i = basis_index(&mut sink.bases, m);
                self.last_basis = Some((m, i));
                i
            }
        }
    }

    /// The basis matrix of `src` in f32 (the cardinal family's is computed: cached by kind).
    fn matrix(&mut self, src: Source<'_>) -> [[f32; 4]; 4] {
        match src {
            Source::Direct(kind, ..) => match self.last_kind {
                Some((k, m)) if k == *kind => m,
                _ => {
                    let m = kind.basis().map(|r| r.map(|v| v as f32));
                    self.last_kind = Some((*kind, m));
                    m
                }
            },
            Source::Plan(plan) => match &plan.form {
                Form::Cubic { basis, .. } => basis.map(|r| r.map(|v| v as f32)),
                Form::Lagrange { .. } => [[0.0; 4]; 4],
            },
        }
    }

    /// The header of `c` but for where it starts and its basis (bases and basis index zero):
    /// with [`Packer::matrix`], everything the curve's shape decides, computed without writing
    /// anything.
    fn shape(&self, c: &Curve, src: Source<'_>) -> CurveHeader {
        let mut flags = 0;
        let mut tolerance = 0.0f32;
        let (stride, samples, segments, count) = match src {
            Source::Direct(kind, samples, segments, _) => (
                kind.stride(),
                samples,
                segments,
                segments * samples as usize + 1,
            ),
            Source::Plan(plan) => {
                let stride = match &plan.form {
                    Form::Cubic { stride, .. } => *stride,
                    Form::Lagrange { .. } => {
                        flags |= FLAG_LAGRANGE;
                        1
                    }
                };
                if plan.timing.is_some() {
                    flags |= FLAG_TIMED;
                }
                let samples = match &plan.samples {
                    Samples::Uniform(s) => *s,
                    Samples::Adaptive { tolerance: t, .. } => {
                        flags |= FLAG_ADAPTIVE;
                        tolerance = *t as f32;
                        0
                    }
                    Samples::Frames(_) => {
                        flags |= FLAG_FRAMES;
                        0
                    }
                };
                if let Spacing::ArcLength(ease) = plan.spacing {
                    flags |= FLAG_ARC_LENGTH;
                    if ease == Ease::InOut {
                        flags |= FLAG_EASE_IN_OUT;
                    }
                }
                (stride, samples, plan.segments, vertex_bound(plan))
            }
        };
        CurveHeader {
            stride: stride as u32,
            segments: segments as u32,
            samples,
            flags,
            points: c.points.len() as u32,
            // By the bound: adaptive curves reserve one vertex per segment more than the f64
            // count.
            vertex_count: count as u32,
            tolerance,
            ..Zeroable::zeroed()
        }
    }

    /// Writes the control values of `c` into `control` and its sampling records into `sampling`
    /// (each exactly the curve's size, [`Source::sizes`]); returns the curve's origin.
    fn write(
        &mut self,
        control: &mut [[f32; 4]],
        sampling: &mut [SegmentSampling],
        c: &Curve,
        src: Source<'_>,
    ) -> glam::DVec3 {
        match src {
            Source::Direct(kind, ..) => {
                let origin = crate::origin::curve_origin(c);
                let points = if origin == glam::DVec3::ZERO {
                    &c.points
                } else {
                    // As a plan does: the window is built from the moved points.
                    crate::origin::relative_into(c, origin, &mut self.moved);
                    &self.moved
                };
                crate::kind::control_array_into(
                    kind,
                    c.ends,
                    points,
                    &c.tangents,
                    &mut self.control,
                );
                for (v, p) in control.iter_mut().zip(&self.control) {
                    *v = to_f32(p);
                }
                origin
            }
            Source::Plan(plan) => {
                let stride = match &plan.form {
                    Form::Cubic { stride, .. } => {
                        for (v, p) in control.iter_mut().zip(&plan.control) {
                            *v = to_f32(p);
                        }
                        *stride
                    }
                    Form::Lagrange { weights } => {
                        self.control.resize(control.len(), glam::DVec3::ZERO);
                        crate::plan::lagrange_chebyshev(&plan.control, weights, &mut self.control);
                        for (v, c) in control.iter_mut().zip(&self.control) {
                            *v = to_f32(c);
                        }
                        1
                    }
                };
                if let Some(timing) = &plan.timing {
                    for (i, [start, duration]) in timing.iter().enumerate() {
                        control[i * stride][3] = *start as f32;
                        control[i * stride + 1][3] = *duration as f32;
                    }
                }
                if let Samples::Frames(f) = &plan.samples {
                    for (o, s) in sampling.iter_mut().zip(f) {
                        *o = SegmentSampling {
                            first: s.first,
                            count: s.count,
                            u0: s.u0 as f32,
                            du: s.du as f32,
                        };
                    }
                }
                plan.origin
            }
        }
    }

    /// Writes curve `c` at the sink's cursors.
    fn push(&mut self, sink: &mut Sink<'_>, c: &Curve, src: Source<'_>) {
        let [curve, at_control, at_sampling, at_segment, at_vertex] = sink.at;
        let [n_control, n_sampling, _, _] = src.sizes();
        let (shape, matrix) = (self.shape(c, src), self.matrix(src));
        let origin = self.write(
            &mut sink.control[at_control..at_control + n_control],
            &mut sink.sampling[at_sampling..at_sampling + n_sampling],
            c,
            src,
        );
        let basis = self.basis(sink, matrix);
        sink.scan |= shape.flags & FLAG_ADAPTIVE != 0;
        sink.needs_lengths |= shape.flags & FLAG_ARC_LENGTH != 0;
        let [control_base, vertex_base, segment_base, sampling_base] = sink.base;
        let vertex_base = vertex_base + at_vertex as u32;
        let (segments, count) = (shape.segments as usize, shape.vertex_count as usize);
        sink.headers[curve] = CurveHeader {
            control_base: control_base + at_control as u32,
            vertex_base,
            basis,
            segment_base: segment_base + at_segment as u32,
            sampling_base: sampling_base + at_sampling as u32,
            ..shape
        };
        sink.ranges[curve] = vertex_base..vertex_base + count as u32;
        sink.colors[curve] = c.color;
        sink.origins[curve] = origin;
        sink.at = [
            curve + 1,
            at_control + n_control,
            at_sampling + n_sampling,
            at_segment + segments,
            at_vertex + count,
        ];
    }
}

impl Batch {
    /// Packs curves; errors only when the output would exceed [`MAX_OUTPUT_BYTES`].
    pub fn new(curves: &[Curve], options: Options) -> Result<Batch, SceneError> {
        let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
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

    /// Every buffer is sized from the curves' [`Source::sizes`] first, then runs of curves are
    /// written into their own slices in parallel (nothing is copied twice); basis-matrix indices
    /// are remapped to the batch's list after the join.
    fn pack(
        curves: &[Curve],
        sources: &[Source<'_>],
        exact_vertices: u64,
        options: Options,
        threads: usize,
    ) -> Result<Batch, SceneError> {
        let n = curves.len();
        // Runs of at least 4096 curves: below that a thread costs more than it saves.
        let threads = threads.clamp(1, n.div_ceil(4096).max(1));
        let per = n.div_ceil(threads).max(1);
        let add =
            |a: [usize; 4], s: [usize; 4]| [a[0] + s[0], a[1] + s[1], a[2] + s[2], a[3] + s[3]];
        // Each run's share of every buffer, summed on the run's thread.
        let runs: Vec<[usize; 4]> = run_jobs(sources.chunks(per).collect(), |part| {
            part.iter().map(|s| s.sizes()).fold([0; 4], add)
        });
        let total = runs.iter().copied().fold([0; 4], add);
        check_totals(exact_vertices, total[2] as u64, options)?;
        // Zeroed by the allocator (fresh pages are zero), so that the pages are first touched
        // by the threads that fill them, in parallel.
        let mut b = Batch {
            headers: bytemuck::zeroed_vec(n),
            // 3 zero values after the last, so that every four-wide window is in bounds.
            control: vec![[0.0; 4]; total[0] + 3],
            bases: Vec::new(),
            sampling: bytemuck::zeroed_vec(total[1]),
            colors: vec![[0.0; 4]; n],
            origins: vec![glam::DVec3::ZERO; n],
            ranges: vec![0..0; n],
            segment_count: total[2] as u32,
            vertex_count: total[3] as u32,
            options,
            needs_lengths: options.extras,
            scan: false,
            scratch: UpdateScratch::default(),
        };
        // Split every buffer at the runs' starts.
        let mut sinks = Vec::with_capacity(threads);
        {
            let (mut h, mut c, mut s, mut col, mut o, mut r) = (
                &mut b.headers[..],
                &mut b.control[..],
                &mut b.sampling[..],
                &mut b.colors[..],
                &mut b.origins[..],
                &mut b.ranges[..],
            );
            let mut base = [0usize; 4];
            for (start, run) in (0..n).step_by(per).zip(runs) {
                let end = (start + per).min(n);
                let (h0, h1) = std::mem::take(&mut h).split_at_mut(end - start);
                let (c0, c1) = std::mem::take(&mut c).split_at_mut(run[0]);
                let (s0, s1) = std::mem::take(&mut s).split_at_mut(run[1]);
                let (col0, col1) = std::mem::take(&mut col).split_at_mut(end - start);
                let (o0, o1) = std::mem::take(&mut o).split_at_mut(end - start);
                let (r0, r1) = std::mem::take(&mut r).split_at_mut(end - start);
                (h, c, s, col, o, r) = (h1, c1, s1, col1, o1, r1);
                let sink = Sink {
                    headers: h0,
                    control: c0,
                    sampling: s0,
                    colors: col0,
                    origins: o0,
                    ranges: r0,
                    base: [base[0], base[3], base[2], base[1]].map(|v| v as u32),
                    at: [0; 5],
                    bases: Vec::new(),
                    scan: false,
                    needs_lengths: false,
                };
                sinks.push((start..end, sink));
                for k in 0..4 {
                    base[k] += run[k];
                }
            }
        }
        fn fill<'s>(
            curves: &[Curve],
            sources: &[Source<'_>],
            (range, mut sink): (Range<usize>, Sink<'s>),
        ) -> Sink<'s> {
            let mut packer = Packer::default();
            for i in range {
                packer.push(&mut sink, &curves[i], sources[i]);
            }
            sink
        }
        let done: Vec<Sink<'_>> = run_jobs(sinks, |job| fill(curves, sources, job));
        let mut bases = Vec::new();
        let (mut scan, mut needs_lengths) = (false, options.extras);
        for sink in done {
            let remap: Vec<u32> = sink
                .bases
                .iter()
                .map(|m| basis_index(&mut bases, *m))
                .collect();
            if remap.iter().enumerate().any(|(i, r)| *r != i as u32) {
                for h in sink.headers.iter_mut() {
                    h.basis = remap[h.basis as usize];
                }
            }
            scan |= sink.scan;
            needs_lengths |= sink.needs_lengths;
        }
        if bases.is_empty() {
            bases.push([[0.0; 4]; 4]);
        }
        b.bases = bases;
        b.scan = scan;
        b.needs_lengths = needs_lengths;
        Ok(b)
    }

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
        let threads = std::thread::available_parallelism().map_or(1, |t| t.get());
        let runs = threads.clamp(1, (curves.len() / UPDATE_RUN).max(1));
        self.update_curves_on(first, curves, runs)
    }

    /// [`Batch::update_curves`] in `runs` runs of curves, each on its own thread.
    fn update_curves_on(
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
pub(crate) use tests::mixed;

#[cfg(test)]
mod tests {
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
        let curves = &mixed(20_000, 5);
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

    /// `n` random curves of every kind and end condition, some with keyframe times, adaptive,
    /// frame or arc-length sampling.
    pub(crate) fn mixed(n: usize, seed: u64) -> Vec<Curve> {
        use crate::scene::Sampling;
        let mut curves = crate::scene::random_scene(n, seed, 4.0, 512)
            .validate()
            .unwrap()
            .curves;
        for (i, c) in curves.iter_mut().enumerate() {
            match i % 23 {
                3 => c.sampling = Sampling::Tolerance(0.05),
                7 => c.sampling = Sampling::FrameStep(0.25),
                11 => c.spacing = Spacing::ArcLength(Ease::InOut),
                _ => {}
            }
        }
        curves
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
        let original = mixed(9000, 31);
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
        let original = mixed(9000, 37);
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
