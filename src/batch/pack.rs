//! Packing: every buffer sized from the curves first, then runs of curves written into their own
//! slices on parallel threads.

use super::*;
use crate::lower::MAX_OUTPUT_BYTES;
use crate::lower::RATIONAL_STRIDE;

pub(super) fn check_totals(
    vertices: u64,
    segments: u64,
    options: Options,
) -> Result<(), SceneError> {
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

/// One curve's packing input.
#[derive(Clone, Copy)]
pub(super) enum Source<'a> {
    /// A matrix kind read straight from the points: kind, samples per segment, segments,
    /// control values.
    Direct(&'a crate::kind::Kind, u32, usize, usize),
    /// A lowered curve.
    Plan(&'a Plan),
}

impl<'a> Source<'a> {
    pub(super) fn of(l: &'a Lowered) -> Source<'a> {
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
    pub(super) fn sizes(self) -> [usize; 4] {
        match self {
            Source::Direct(_, samples, segments, control) => {
                [control, 0, segments, segments * samples as usize + 1]
            }
            Source::Plan(p) => [
                crate::lower::gpu_control_len(p),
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
pub(super) struct Sink<'a> {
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
pub(super) struct Packer {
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
pub(super) fn basis_index(bases: &mut Vec<[[f32; 4]; 4]>, m: [[f32; 4]; 4]) -> u32 {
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

pub(super) fn to_f32(p: &glam::DVec3) -> [f32; 4] {
    [p.x as f32, p.y as f32, p.z as f32, 0.0]
}

impl Packer {
    pub(super) fn basis(&mut self, sink: &mut Sink<'_>, m: [[f32; 4]; 4]) -> u32 {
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
    pub(super) fn matrix(&mut self, src: Source<'_>) -> [[f32; 4]; 4] {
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
                Form::Cubic { basis, .. } | Form::Rational { basis, .. } => {
                    basis.map(|r| r.map(|v| v as f32))
                }
                Form::Lagrange { .. } => [[0.0; 4]; 4],
            },
        }
    }

    /// The header of `c` but for where it starts and its basis (bases and basis index zero):
    /// with [`Packer::matrix`], everything the curve's shape decides, computed without writing
    /// anything.
    pub(super) fn shape(&self, c: &Curve, src: Source<'_>) -> CurveHeader {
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
                    Form::Rational { stride, .. } => {
                        flags |= FLAG_RATIONAL;
                        *stride
                    }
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
    pub(super) fn write(
        &mut self,
        control: &mut [[f32; 4]],
        sampling: &mut [SegmentSampling],
        c: &Curve,
        src: Source<'_>,
    ) -> glam::DVec3 {
        match src {
            Source::Direct(kind, ..) => {
                let origin = c.origin();
                let points = if origin == glam::DVec3::ZERO {
                    &c.points
                } else {
                    // As a plan does: the window is built from the moved points.
                    c.relative_into(origin, &mut self.moved);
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
                    Form::Rational {
                        stride, weights, ..
                    } => {
                        // (w·P, w) per Bézier point; the fifth slot of each segment is its
                        // (start, duration), written with the timing below.
                        for ((v, p), w) in control.iter_mut().zip(&plan.control).zip(weights) {
                            *v = to_f32(p);
                            v[3] = *w as f32;
                        }
                        *stride
                    }
                    Form::Lagrange { weights } => {
                        self.control.resize(control.len(), glam::DVec3::ZERO);
                        crate::lower::lagrange_chebyshev(&plan.control, weights, &mut self.control);
                        for (v, c) in control.iter_mut().zip(&self.control) {
                            *v = to_f32(c);
                        }
                        1
                    }
                };
                if let Some(timing) = &plan.timing {
                    let rational = matches!(plan.form, Form::Rational { .. });
                    for (i, [start, duration]) in timing.iter().enumerate() {
                        if rational {
                            let slot = &mut control[i * stride + RATIONAL_STRIDE - 1];
                            (slot[0], slot[1]) = (*start as f32, *duration as f32);
                            continue;
                        }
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
    pub(super) fn push(&mut self, sink: &mut Sink<'_>, c: &Curve, src: Source<'_>) {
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
    /// Every buffer is sized from the curves' [`Source::sizes`] first, then runs of curves are
    /// written into their own slices in parallel (nothing is copied twice); basis-matrix indices
    /// are remapped to the batch's list after the join.
    pub(super) fn pack(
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
}
