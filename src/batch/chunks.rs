//! Splitting a batch into chunks that fit the device's binding and dispatch limits, from each
//! curve's bytes per buffer.

use super::*;

/// GPU memory one curve needs per buffer: vertex output, derivative output, control values,
/// header, arc-length table, sampling records.
pub(super) fn curve_bytes(plan: &Plan, options: Options) -> [u64; 6] {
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
        crate::lower::gpu_control_len(plan) as u64 * 16,
        std::mem::size_of::<CurveHeader>() as u64,
        s * (LENGTH_PIECES as u64 + 2) * 4 + 8,
        if frames {
            s * std::mem::size_of::<SegmentSampling>() as u64
        } else {
            0
        },
    ]
}

/// GPU memory per buffer of a lowered curve, as [`curve_bytes`].
pub(super) fn lowered_bytes(l: &Lowered, options: Options) -> [u64; 6] {
    match l {
        Lowered::Plan(p) => curve_bytes(p, options),
        Lowered::Direct {
            segments, control, ..
        } => {
            let v = l.vertex_bound() as u64;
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
pub(super) fn chunk_ranges(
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

/// [`chunks`] and [`check_budget`](crate::lower::check_budget) for lowered curves.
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
        .map(|l| (lowered_bytes(l, options), l.segments() as u64))
        .collect();
    chunk_ranges(&needs, max_binding, max_segments)
}
