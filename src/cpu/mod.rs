//! The CPU backend and reference (f64): the same plans as the compute shader, evaluated as the lecture
//! states it, `f(u) = Σ_j b_j(u) · G_j` with the blending functions `b_j(u) = [1 u u² u³]·B`
//! (and their derivatives), Lagrange through Newton's divided differences rather than the
//! shader's per-span Chebyshev series, and arc length by composite Gauss-Legendre quadrature.
//!
//! `reference`: the evaluator of one plan; `tables`: a plan's vertices with its arc-length
//! tables; `fast`: the SIMD path of direct curves; `stream`: chunks of a large output on
//! every thread, in order.

use crate::layout::Vertex;
use crate::lower::{Form, Plan, Samples};
use crate::scene::{Curve, Spacing};
use crate::vertex::{Options, Tessellation};

mod fast;
mod reference;
mod stream;
mod tables;

pub use fast::tessellate_fast_into;
pub use reference::{Evaluator, Point};
pub use stream::{try_prepare, Part, Prepared};
pub use tables::tessellate_plan;
use tables::{tessellate_plan_by, ArcRule};

/// Tessellates every curve on the CPU, positions only.
pub fn tessellate(curves: &[Curve]) -> Tessellation {
    tessellate_with(curves, Options::default())
}

/// The CPU backend of `splinetess tessellate`: as [`tessellate_with`] on every available thread,
/// with the `s` column integrated by the compute shader's rule (per-segment tables of 16 pieces,
/// in f64) instead of the reference's pieces of 1/256: lengths within the GPU's accuracy, 1e-4
/// of the curve's length (tested), at a tenth of the quadrature or less. First checks
/// the batch against the output budget ([`crate::lower::MAX_OUTPUT_BYTES`]), so an enormous
/// request is an error, not an allocation failure.
pub fn try_tessellate_with(
    curves: &[Curve],
    options: Options,
) -> Result<Tessellation, crate::error::SceneError> {
    let parts = try_tessellate_parts(curves, options)?;
    let mut out = Tessellation::default();
    append_parts(&mut out, parts);
    Ok(out)
}

/// As [`try_tessellate_with`], as the threads' runs of consecutive curves in scene order, not
/// concatenated: a [`crate::io::VertexWriter`] takes them one after another, so a vertex file
/// never needs the output held twice.
pub fn try_tessellate_parts(
    curves: &[Curve],
    options: Options,
) -> Result<Vec<Tessellation>, crate::error::SceneError> {
    let vertices: u64 = curves
        .iter()
        .map(|c| crate::lower::Lowered::new(c).vertex_bound() as u64)
        .sum();
    crate::lower::budget(vertices, options)?;
    let threads = crate::parallel::threads();
    Ok(parts_by(curves, options, threads, ArcRule::Tables))
}

/// The CPU backend's parts on `threads` threads (tests split a scene this way).
#[cfg(test)]
pub(crate) fn tessellate_parts_on(
    curves: &[Curve],
    options: Options,
    threads: usize,
) -> Vec<Tessellation> {
    parts_by(curves, options, threads, ArcRule::Tables)
}

/// Tessellates `curves` in order, each planned just before its vertices are written.
fn tessellate_curves(curves: &[Curve], options: Options, rule: ArcRule) -> Tessellation {
    let mut t = Tessellation::default();
    for c in curves {
        let plan = Plan::new(c);
        let start = t.vertices.len() as u32;
        tessellate_plan_by(&plan, &mut t, options, rule);
        t.ranges.push(start..t.vertices.len() as u32);
        t.origins.push(plan.origin);
    }
    t
}

/// Tessellates every curve on the CPU with `options`.
pub fn tessellate_with(curves: &[Curve], options: Options) -> Tessellation {
    tessellate_curves(curves, options, ArcRule::Reference)
}

/// Tessellates on `threads` threads: contiguous runs of curves with about equal vertex counts,
/// concatenated in order (same output as [`tessellate_with`]).
pub fn tessellate_parallel(curves: &[Curve], options: Options, threads: usize) -> Tessellation {
    parallel_by(curves, options, threads, ArcRule::Reference)
}

/// The CLI's CPU backend ([`try_tessellate_with`]) on `threads` threads, without the budget
/// check: the f64 evaluator with arc length by the GPU's 16-piece tables.
pub fn tessellate_tables(curves: &[Curve], options: Options, threads: usize) -> Tessellation {
    parallel_by(curves, options, threads, ArcRule::Tables)
}

fn parallel_by(curves: &[Curve], options: Options, threads: usize, rule: ArcRule) -> Tessellation {
    let mut out = Tessellation::default();
    append_parts(&mut out, parts_by(curves, options, threads, rule));
    out
}

/// Appends consecutive parts to `out`, the first moved in, the others copied after it.
fn append_parts(out: &mut Tessellation, parts: Vec<Tessellation>) {
    for p in parts {
        if out.ranges.is_empty() {
            *out = p;
            continue;
        }
        let base = out.vertices.len() as u32;
        out.vertices.extend_from_slice(&p.vertices);
        out.extras.extend_from_slice(&p.extras);
        out.ranges
            .extend(p.ranges.iter().map(|r| r.start + base..r.end + base));
        out.origins.extend_from_slice(&p.origins);
    }
}

/// Contiguous runs of curves with about equal work, one per thread, tessellated side by side;
/// each curve is planned just before its vertices are written.
fn parts_by(
    curves: &[Curve],
    options: Options,
    threads: usize,
    rule: ArcRule,
) -> Vec<Tessellation> {
    let threads = threads.max(1).min(curves.len().max(1));
    let run = |part: &[Curve]| tessellate_curves(part, options, rule);
    if threads == 1 {
        return vec![run(curves)];
    }
    // Split by an estimate of the work: points × samples.
    let weight = |c: &Curve| {
        c.points.len()
            * match c.sampling {
                crate::scene::Sampling::PerSegment(s) => s as usize,
                crate::scene::Sampling::FrameStep(_) | crate::scene::Sampling::Tolerance(_) => 16,
            }
    };
    let total: usize = curves.iter().map(weight).sum();
    let mut bounds = vec![0];
    let mut acc = 0;
    for (i, c) in curves.iter().enumerate() {
        acc += weight(c);
        if acc * threads >= total * bounds.len() && bounds.len() < threads {
            bounds.push(i + 1);
        }
    }
    bounds.push(curves.len());
    bounds.dedup();
    std::thread::scope(|scope| {
        let handles: Vec<_> = bounds
            .windows(2)
            .map(|w| {
                let slice = &curves[w[0]..w[1]];
                scope.spawn(move || run(slice))
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().unwrap_or_else(|e| std::panic::resume_unwind(e)))
            .collect()
    })
}

/// Writes one plan's vertices into `out` (exactly `plan.vertex_count` long) in f32, the way the
/// compute shader does for plain segments: `a = B·G` once per segment (in f64, rounded), then
/// Horner's rule per sample; timed segments (knot spans) take `t = start + u·duration` in f32,
/// rational ones divide by `w(u)` (Horner too). Plans that are not cubics with uniform samples
/// and parameter spacing go through the reference.
pub(crate) fn fast_plan(plan: &Plan, out: &mut [Vertex]) {
    let (basis, stride, weights) = match &plan.form {
        Form::Cubic { basis, stride } => (basis, *stride, None),
        Form::Rational {
            basis,
            stride,
            weights,
        } => (basis, *stride, Some(weights)),
        Form::Lagrange { .. } => (&crate::kind::HERMITE, 0, None),
    };
    let (Samples::Uniform(s), Spacing::Parameter, 1..) = (&plan.samples, plan.spacing, stride)
    else {
        let mut t = Tessellation::default();
        tessellate_plan(plan, &mut t, Options::default());
        out.copy_from_slice(&t.vertices);
        return;
    };
    let s = *s as usize;
    let step = 1.0 / s as f32;
    for seg in 0..plan.segments {
        let a = crate::lower::coefficients(basis, stride, &plan.control, seg).map(|c| c.as_vec3());
        let w = weights
            .map(|w| crate::lower::weight_coefficients(basis, stride, w, seg).map(|c| c as f32));
        let horner = |u: f32| {
            let p = a[0] + u * (a[1] + u * (a[2] + u * a[3]));
            match w {
                Some(w) => p / (w[0] + u * (w[1] + u * (w[2] + u * w[3]))),
                None => p,
            }
        };
        let (base, span) = match &plan.timing {
            Some(t) => (t[seg][0] as f32, t[seg][1] as f32),
            None => (seg as f32, 1.0),
        };
        let row = &mut out[seg * s..];
        for (k, v) in row.iter_mut().take(s).enumerate() {
            let u = k as f32 * step;
            *v = Vertex {
                position: horner(u).into(),
                param: base + u * span,
            };
        }
        if seg + 1 == plan.segments {
            // The shader's final vertex: the sum of the coefficients, or for timed segments
            // Horner at u = 1 (as its general loop writes it).
            let position = match plan.timing {
                Some(_) => horner(1.0),
                None => a[0] + a[1] + a[2] + a[3],
            };
            out[seg * s + s] = Vertex {
                position: position.into(),
                param: base + span,
            };
        }
    }
}

/// Fast CPU path on `threads` threads into a new [`Tessellation`] (see
/// [`tessellate_fast_into`], which reuses the output).
pub fn tessellate_fast(curves: &[Curve], threads: usize) -> Tessellation {
    let mut t = Tessellation::default();
    tessellate_fast_into(curves, threads, &mut t);
    t
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;

    /// The chunks of [`Prepared::stream`], in the order the sink gets them, are the CPU
    /// backend's tessellation cut at curve boundaries, each numbered by its first curve.
    #[test]
    fn streamed_chunks_are_the_whole_tessellation_in_order() {
        let curves = crate::random::mixed_curves(6000, 9);
        for options in [Options::default(), Options { extras: true }] {
            let whole = try_tessellate_with(&curves, options).unwrap();
            let prepared = try_prepare(&curves, options).unwrap();
            assert_eq!(prepared.vertex_count(), whole.vertices.len());
            let mut got = Tessellation::default();
            let mut firsts = Vec::new();
            let run = prepared.stream(
                |p: Part<'_>| Ok::<_, ()>((p.first_curve, p.tessellation.clone())),
                |(first, t)| {
                    assert_eq!(first, got.ranges.len());
                    firsts.push(first);
                    append_parts(&mut got, vec![t]);
                    Ok(())
                },
            );
            assert_eq!(run, Ok(()));
            assert!(firsts.len() > 3, "{} chunks", firsts.len());
            assert!(got == whole, "extras {}", options.extras);
        }
    }

    /// Curves longer than a chunk are streamed in parts: the parts, in the sink's order, hold
    /// the whole tessellation's vertices, and their rows encode to the whole's file (vertex
    /// numbers continue within a curve, curve numbers across parts), for parameter, adaptive,
    /// frame and arc-length sampling, with and without the `s` column.
    #[test]
    fn long_curves_stream_in_parts_that_make_the_whole() {
        use crate::kind::{Ends, KindName};
        use crate::scene::{Curve, Ease, Sampling};
        let short = crate::random::mixed_curves(40, 21);
        let points: Vec<DVec3> = (0..30_000)
            .map(|i| {
                let t = i as f64 * 0.01;
                DVec3::new(t.cos() * (1.0 + t), t.sin() * (1.0 + t), 0.0)
            })
            .collect();
        let long = |sampling: Sampling, spacing: Spacing| {
            let mut c = Curve::new(KindName::CatmullRom, Ends::Open, points.clone(), vec![]);
            c.sampling = sampling;
            c.spacing = spacing;
            c
        };
        let mut curves = short[..20].to_vec();
        curves.push(long(Sampling::PerSegment(5), Spacing::Parameter));
        curves.push(long(Sampling::Tolerance(0.0005), Spacing::Parameter));
        curves.extend_from_slice(&short[20..25]);
        curves.push(long(Sampling::FrameStep(0.2), Spacing::Parameter));
        curves.push(long(
            Sampling::PerSegment(4),
            Spacing::ArcLength(Ease::InOut),
        ));
        curves.push(long(
            Sampling::FrameStep(0.3),
            Spacing::ArcLength(Ease::Linear),
        ));
        curves.extend_from_slice(&short[25..]);
        for options in [Options::default(), Options { extras: true }] {
            let columns: Vec<_> = (crate::io::Column::ALL.iter())
                .filter(|c| options.extras || !c.is_extra())
                .copied()
                .collect();
            let encoder = crate::io::Encoder::new(&columns, true);
            let whole = try_tessellate_with(&curves, options).unwrap();
            let prepared = try_prepare(&curves, options).unwrap();
            assert_eq!(prepared.vertex_count(), whole.vertices.len());
            let (mut vertices, mut extras, mut bytes) = (Vec::new(), Vec::new(), Vec::new());
            let (mut parts, mut ended, mut inside) = (0, 0, 0);
            let run = prepared.stream(
                |p: Part<'_>| {
                    let mut b = Vec::new();
                    encoder
                        .encode(p.rows(), p.first_curve as u32, &mut b)
                        .unwrap();
                    let at = (p.first_curve as u32, p.first_vertex, p.curves_ended);
                    Ok::<_, ()>((at, p.tessellation.clone(), b))
                },
                |((first_curve, first_vertex, curves_ended), t, b)| {
                    assert_eq!(first_curve, ended, "curves before this part");
                    parts += 1;
                    inside += usize::from(first_vertex > 0);
                    ended += curves_ended;
                    vertices.extend_from_slice(&t.vertices);
                    extras.extend_from_slice(&t.extras);
                    bytes.extend_from_slice(&b);
                    Ok(())
                },
            );
            assert_eq!(run, Ok(()));
            assert_eq!(ended as usize, curves.len());
            assert!(inside >= 10, "{inside} parts begin inside a curve");
            assert!(vertices == whole.vertices, "extras {}", options.extras);
            assert!(extras == whole.extras, "extras {}", options.extras);
            let mut expected = Vec::new();
            encoder
                .encode(crate::vertex::Rows::from(&whole), 0, &mut expected)
                .unwrap();
            assert!(
                bytes == expected,
                "{parts} parts, extras {}",
                options.extras
            );
        }
    }

    /// An error of `work` or of `sink` ends the stream with that error, after the chunks
    /// before it and none after; a worker's panic reaches the caller.
    #[test]
    fn a_failing_chunk_stops_the_stream() {
        let curves = crate::random::mixed_curves(6000, 10);
        let prepared = try_prepare(&curves, Options::default()).unwrap();
        let second = second_chunk(&prepared);
        let mut firsts = Vec::new();
        let run = prepared.stream(
            |Part {
                 first_curve: first, ..
             }| {
                if first == second {
                    Err(first)
                } else {
                    Ok(first)
                }
            },
            |first| {
                firsts.push(first);
                Ok(())
            },
        );
        assert_eq!(run, Err(second));
        assert_eq!(firsts, vec![0]);
        let mut calls = 0;
        let run = prepared.stream(
            |Part {
                 first_curve: first, ..
             }| Ok(first),
            |first| {
                calls += 1;
                if calls == 3 {
                    Err(first)
                } else {
                    Ok(())
                }
            },
        );
        assert!(matches!(run, Err(f) if f > second));
        assert_eq!(calls, 3);
        let panicked = std::panic::catch_unwind(|| {
            prepared.stream(
                |Part {
                     first_curve: first, ..
                 }| {
                    assert!(first < second, "chunk at {first}");
                    Ok::<_, ()>(())
                },
                |_| Ok(()),
            )
        });
        assert!(panicked.is_err());
    }

    /// The AVX2 lanes and the plain ones give the same bits, for cubic and Lagrange segments.
    /// Only x86-64 has the AVX2 path; there the test needs a CPU that has AVX2 (every x86-64
    /// CPU from Intel since 2013, from AMD since 2015), failing rather than passing having
    /// compared nothing.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn arc_length_lanes_agree_bit_for_bit() {
        assert!(
            std::arch::is_x86_feature_detected!("avx2"),
            "no AVX2: nothing compared"
        );
        let curves = crate::random::mixed_curves(400, 12);
        let mut compared = [0, 0];
        for c in &curves {
            let plan = Plan::new(c);
            let e = Evaluator::new(&plan);
            for seg in 0..plan.segments {
                let v = e.velocity(seg);
                for (a, b) in [(0.0, 1.0), (0.3125, 0.37), (0.9, 0.95)] {
                    // SAFETY: the CPU has AVX2, asserted above.
                    let wide = unsafe { v.halves_avx2(a, b) };
                    assert_eq!(wide.to_bits(), v.halves_lanes(a, b).to_bits());
                }
                compared[usize::from(!v.newton.is_empty())] += 1;
            }
        }
        assert!(compared.iter().all(|&n| n > 100), "{compared:?}");
    }

    /// Each Lagrange span's Chebyshev series and its derivative's, summed by Clenshaw's
    /// recurrence in f64, are the polynomial and its derivative as the Newton form gives them,
    /// for every point count the scenes allow (within 1e-8: at 24 equispaced points both f64
    /// forms lose about nine digits; f32 keeps seven).
    #[test]
    fn lagrange_spans_as_chebyshev_series_are_the_polynomial() {
        use crate::kind::{Ends, KindName};
        let clenshaw = |c: &[DVec3], t: f64| {
            let (mut b1, mut b2) = (DVec3::ZERO, DVec3::ZERO);
            for c in c[1..].iter().rev() {
                (b1, b2) = (*c + 2.0 * t * b1 - b2, b1);
            }
            c[0] + t * b1 - b2
        };
        let mut rng = crate::random::Rng::new(4);
        for n in 2..=crate::scene::MAX_LAGRANGE_POINTS {
            let points: Vec<DVec3> = (0..n)
                .map(|_| {
                    DVec3::new(
                        rng.range(-50.0, 50.0),
                        rng.range(-50.0, 50.0),
                        rng.range(-5.0, 5.0),
                    )
                })
                .collect();
            let plan = Plan::new(&Curve::new(KindName::Lagrange, Ends::Open, points, vec![]));
            let Form::Lagrange { weights } = &plan.form else {
                panic!("not a Lagrange plan")
            };
            let e = Evaluator::new(&plan);
            let mut all = vec![DVec3::ZERO; (2 * n - 1) * plan.segments];
            crate::lower::lagrange_chebyshev(&plan.control, weights, &mut all);
            for (span, coeffs) in all.chunks(2 * n - 1).enumerate() {
                for u in [0.0, 0.013, 0.5, 0.77, 1.0] {
                    let want = e.eval(span, u);
                    let t = 2.0 * u - 1.0;
                    let (p, d1) = (clenshaw(&coeffs[..n], t), clenshaw(&coeffs[n..], t));
                    let scale = 1.0 + want.p.abs().max_element() + want.d1.abs().max_element();
                    assert!(
                        (p - want.p).abs().max_element() <= 1e-8 * scale,
                        "n {n} span {span} u {u}: {p} vs {}",
                        want.p
                    );
                    assert!(
                        (d1 - want.d1).abs().max_element() <= 1e-8 * scale,
                        "n {n} span {span} u {u}: {d1} vs {}",
                        want.d1
                    );
                }
            }
        }
    }

    /// The first curve of the stream's second chunk.
    fn second_chunk(prepared: &Prepared<'_>) -> usize {
        let mut firsts = Vec::new();
        let _ = prepared.stream(
            |Part {
                 first_curve: first, ..
             }| Ok::<_, ()>(first),
            |f| {
                firsts.push(f);
                Ok(())
            },
        );
        firsts[1]
    }
}
