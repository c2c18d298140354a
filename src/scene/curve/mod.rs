//! Validation of one curve: its geometry (points, ends, parameters, sampling) here, its NURBS
//! knots and weights (`nurbs`) and its style (`style`) beside it, and its colour.

mod nurbs;
mod style;

use super::validate::{finite, vec3};
use super::*;
use crate::error::SceneError;
use crate::kind::{Ends, KindName, Tcb};
use crate::style::Style;

impl CurveSpec {
    /// Whether a scene samples this curve adaptively at [`DEFAULT_TOLERANCE_PX`]: it gives none
    /// of `samples_per_segment`, `frame_step` and `tolerance`, its kind supports a tolerance
    /// (all but Lagrange) and its spacing is by parameter.
    pub fn default_sampling(&self) -> bool {
        self.samples_per_segment.is_none()
            && self.frame_step.is_none()
            && self.tolerance.is_none()
            && self.kind != KindName::Lagrange
            && self.spacing.unwrap_or_default() == SpacingName::Parameter
    }

    /// Validates curve number `index` of a scene: the first of [`CurveSpec::validate_all`]'s
    /// errors.
    pub fn validate(&self, index: usize) -> Result<Curve, SceneError> {
        self.validate_all(index)
            .map_err(|mut errors| errors.swap_remove(0))
    }

    /// Validates curve number `index` of a scene, with the first error of each independent
    /// part: the geometry (points, ends, parameters, sampling), the colour and the style.
    pub fn validate_all(&self, index: usize) -> Result<Curve, Vec<SceneError>> {
        let color = match &self.color {
            Some(c) => parse_color(c).map_err(|why| SceneError::Color {
                place: format!("curve {index}"),
                why,
            }),
            None => Ok(PALETTE[index % PALETTE.len()]),
        };
        match (self.geometry(index), color, self.style(index)) {
            (Ok(curve), Ok(color), Ok(style)) => Ok(Curve {
                color,
                style,
                ..curve
            }),
            (g, c, s) => Err([g.err(), c.err(), s.err()].into_iter().flatten().collect()),
        }
    }

    /// Everything of a curve but its colour and style (left at their defaults).
    fn geometry(&self, index: usize) -> Result<Curve, SceneError> {
        let curve = index;
        let kind = self.kind;
        let not_for = |field: &'static str| SceneError::FieldNotForKind { curve, field, kind };
        let mut points = self
            .points
            .iter()
            .enumerate()
            .map(|(i, p)| vec3(curve, "point", i, p))
            .collect::<Result<Vec<_>, _>>()?;
        // The positions' largest distance from their origin, at most MAX_COORDINATE.
        let within = |points: &[glam::DVec3]| {
            let step = crate::origin::position_step(kind);
            let origin = crate::origin::origin_of_every(points, step);
            let extent = (points.iter().step_by(step))
                .map(|p| (*p - origin).abs().max_element())
                .fold(0.0, f64::max);
            if extent > MAX_COORDINATE {
                return Err(SceneError::TooWide {
                    curve,
                    extent,
                    max: MAX_COORDINATE,
                });
            }
            Ok(())
        };
        within(&points)?;
        // The derivative entries of `quadratic-derivatives` are vectors, not positions: bounded
        // as tangents are (a derivative of 3e299 overflows every evaluation).
        let step = crate::origin::position_step(kind);
        for (i, p) in points.iter().enumerate().filter(|(i, _)| i % step != 0) {
            for x in p.to_array() {
                finite(curve, "point", i, x)?;
            }
        }
        let n = points.len();
        let ends = self.ends.unwrap_or(kind.ends()[0]);
        if !kind.ends().contains(&ends) {
            return Err(SceneError::EndsNotForKind {
                curve,
                ends,
                kind,
                valid: kind
                    .ends()
                    .iter()
                    .map(|e| e.as_str())
                    .collect::<Vec<_>>()
                    .join(", "),
            });
        }
        let need = kind.min_points(ends);
        if n < need {
            return Err(SceneError::TooFewPoints {
                curve,
                kind,
                ends,
                points: n,
                need,
            });
        }
        let closed = ends == Ends::Closed;
        let pattern = match kind {
            KindName::Bezier if closed => Some((3, 0, "3k")),
            KindName::Bezier => Some((3, 1, "3k+1")),
            KindName::Quadratic if closed => Some((2, 0, "2k")),
            KindName::Quadratic => Some((2, 1, "2k+1")),
            KindName::QuadraticDerivatives => Some((
                3,
                0,
                "3k (position, first and second derivative per segment)",
            )),
            _ => None,
        };
        if let Some((m, r, form)) = pattern {
            if n % m != r {
                return Err(SceneError::PointPattern {
                    curve,
                    kind,
                    points: n,
                    form,
                });
            }
        }
        if kind == KindName::Lagrange && n > MAX_LAGRANGE_POINTS {
            return Err(SceneError::TooManyPoints {
                curve,
                kind,
                points: n,
                max: MAX_LAGRANGE_POINTS,
            });
        }
        let tangents = match (&self.tangents, kind) {
            (Some(t), KindName::Hermite) => {
                if t.len() != n {
                    return Err(SceneError::TangentCount {
                        curve,
                        tangents: t.len(),
                        points: n,
                    });
                }
                t.iter()
                    .enumerate()
                    .map(|(i, m)| vec3(curve, "tangent", i, m))
                    .collect::<Result<Vec<_>, _>>()?
            }
            (None, KindName::Hermite) => return Err(SceneError::MissingTangents { curve }),
            (Some(_), _) => return Err(not_for("tangents")),
            (None, _) => Vec::new(),
        };
        let cardinal = matches!(kind, KindName::Cardinal | KindName::KochanekBartels);
        let kb = kind == KindName::KochanekBartels;
        for (field, given, ok) in [
            ("tension", self.tension.is_some(), cardinal),
            ("bias", self.bias.is_some(), cardinal),
            ("continuity", self.continuity.is_some(), kb),
            ("tcb", self.tcb.is_some(), kb),
        ] {
            if given && !ok {
                return Err(not_for(field));
            }
        }
        let tcb = if let Some(per_point) = &self.tcb {
            if self.tension.is_some() || self.bias.is_some() || self.continuity.is_some() {
                return Err(SceneError::Conflict {
                    curve,
                    a: "tcb",
                    b: "tension/bias/continuity",
                });
            }
            if per_point.len() != n {
                return Err(SceneError::Count {
                    curve,
                    field: "tcb",
                    given: per_point.len(),
                    need: n,
                });
            }
            per_point
                .iter()
                .enumerate()
                .map(|(i, [t, b, c])| {
                    Ok(Tcb {
                        tension: tcb_value(curve, "tcb", " tension", i, *t)?,
                        bias: tcb_value(curve, "tcb", " bias", i, *b)?,
                        continuity: tcb_value(curve, "tcb", " continuity", i, *c)?,
                    })
                })
                .collect::<Result<Vec<_>, SceneError>>()?
        } else if cardinal || kind == KindName::CatmullRom {
            vec![Tcb {
                tension: tcb_value(curve, "tension", "", 0, self.tension.unwrap_or(0.0))?,
                bias: tcb_value(curve, "bias", "", 0, self.bias.unwrap_or(0.0))?,
                continuity: tcb_value(curve, "continuity", "", 0, self.continuity.unwrap_or(0.0))?,
            }]
        } else {
            vec![]
        };
        let nurbs = self.nurbs(curve, ends, &mut points)?;
        if nurbs.is_some() {
            // Pre-weighted points were divided by their weights.
            within(&points)?;
        }
        let alpha = match self.alpha {
            None => 0.0,
            Some(_) if !(cardinal || kind == KindName::CatmullRom) => {
                return Err(SceneError::AlphaNotForKind { curve, kind })
            }
            Some(a) if (0.0..=1.0).contains(&a) => a,
            Some(value) => return Err(SceneError::Alpha { curve, value }),
        };
        let end_tangents = match (&self.start_tangent, &self.end_tangent) {
            (None, None) if ends == Ends::Clamped => {
                return Err(SceneError::MissingEndTangents { curve })
            }
            (None, None) => None,
            (Some(a), Some(b)) if ends == Ends::Clamped => Some([
                vec3(curve, "start_tangent", 0, a)?,
                vec3(curve, "end_tangent", 0, b)?,
            ]),
            (Some(_), Some(_)) | (Some(_), None) | (None, Some(_)) if ends != Ends::Clamped => {
                return Err(SceneError::EndTangentsNeedClamped { curve })
            }
            _ => return Err(SceneError::MissingEndTangents { curve }),
        };
        let times = match &self.times {
            None => None,
            Some(_) if !kind.takes_times() => return Err(not_for("times")),
            Some(t) => {
                // Bézier: one time per joint (segment end), else one per point.
                let need = match kind {
                    KindName::Bezier if closed => n / 3 + 1,
                    KindName::Bezier => (n - 1) / 3 + 1,
                    _ if closed => n + 1,
                    _ => n,
                };
                if t.len() != need {
                    return Err(SceneError::Count {
                        curve,
                        field: "times",
                        given: t.len(),
                        need,
                    });
                }
                for (i, x) in t.iter().enumerate() {
                    finite(curve, "time", i, *x)?;
                    if i > 0 && *x <= t[i - 1] {
                        return Err(SceneError::TimesNotIncreasing {
                            curve,
                            index: i,
                            value: *x,
                            previous: t[i - 1],
                        });
                    }
                }
                check_steps(curve, "times", t, &points)?;
                Some(t.clone())
            }
        };
        let given = [
            ("samples_per_segment", self.samples_per_segment.is_some()),
            ("frame_step", self.frame_step.is_some()),
            ("tolerance", self.tolerance.is_some()),
        ];
        let chosen: Vec<&'static str> = given.iter().filter(|g| g.1).map(|g| g.0).collect();
        if chosen.len() > 1 {
            return Err(SceneError::Conflict {
                curve,
                a: chosen[0],
                b: chosen[1],
            });
        }
        if let Some(tol) = self.tolerance {
            if !(tol.is_finite() && tol >= MIN_TOLERANCE_PX) {
                return Err(SceneError::Tolerance {
                    curve,
                    value: tol,
                    min: MIN_TOLERANCE_PX,
                });
            }
            if kind == KindName::Lagrange {
                return Err(not_for("tolerance"));
            }
        }
        let sampling = match (self.samples_per_segment, self.frame_step) {
            _ if self.tolerance.is_some() => {
                // In pixels here; `Scene::validate` converts to scene units once the view is known.
                Sampling::Tolerance(self.tolerance.unwrap_or(1.0))
            }
            (Some(_), Some(_)) => {
                return Err(SceneError::Conflict {
                    curve,
                    a: "samples_per_segment",
                    b: "frame_step",
                })
            }
            (_, Some(step)) => {
                if !(step.is_finite() && step > 0.0) {
                    return Err(SceneError::FrameStep { curve, value: step });
                }
                let span = match (&times, &nurbs) {
                    (Some(t), _) => t[t.len() - 1] - t[0],
                    (None, Some(nu)) => nu.domain(n, closed).1,
                    (None, None) => crate::kind::segment_count(kind, ends, n) as f64,
                };
                let frames = span / step + 1.0;
                if frames > MAX_FRAMES {
                    return Err(SceneError::TooManyFrames {
                        curve,
                        frames,
                        max: MAX_FRAMES,
                        per: "curve",
                    });
                }
                Sampling::FrameStep(step)
            }
            (s, None) => {
                let samples = s.unwrap_or(DEFAULT_SAMPLES);
                if samples == 0 || samples > MAX_SAMPLES {
                    return Err(SceneError::Samples {
                        curve,
                        value: samples,
                        max: MAX_SAMPLES,
                    });
                }
                Sampling::PerSegment(samples)
            }
        };
        let spacing = match (self.spacing.unwrap_or_default(), self.ease) {
            (SpacingName::Parameter, Some(_)) => {
                return Err(SceneError::Conflict {
                    curve,
                    a: "ease",
                    b: "spacing \"parameter\" (ease needs spacing \"arc-length\")",
                })
            }
            (SpacingName::Parameter, None) => Spacing::Parameter,
            (SpacingName::ArcLength, _) if matches!(sampling, Sampling::Tolerance(_)) => {
                return Err(SceneError::Conflict {
                    curve,
                    a: "spacing \"arc-length\"",
                    b: "tolerance",
                })
            }
            (SpacingName::ArcLength, e) => Spacing::ArcLength(e.unwrap_or_default()),
        };
        // Limits that keep one GPU invocation inside lavapipe's loop budget (LOOP_BUDGET).
        let arc = matches!(spacing, Spacing::ArcLength(_));
        if let Sampling::PerSegment(samples) = sampling {
            let max = match (kind, arc) {
                (KindName::Lagrange, _) => lagrange_max_samples(n, arc),
                (_, true) => MAX_ARC_SAMPLES,
                _ => MAX_SAMPLES,
            };
            if samples > max {
                return Err(SceneError::SamplesForMode {
                    curve,
                    value: samples,
                    max,
                    mode: if kind == KindName::Lagrange {
                        "this lagrange curve"
                    } else {
                        "arc-length spacing"
                    },
                });
            }
        }
        if let Sampling::FrameStep(step) = sampling {
            let longest = match (&times, &nurbs) {
                (Some(t), _) => t.windows(2).map(|w| w[1] - w[0]).fold(0.0, f64::max),
                (None, Some(nu)) => nu.longest_span(n, closed),
                (None, None) => 1.0,
            };
            let per_segment = longest / step + 1.0;
            if per_segment > MAX_SAMPLES as f64 {
                return Err(SceneError::TooManyFrames {
                    curve,
                    frames: per_segment,
                    max: MAX_SAMPLES as f64,
                    per: "segment",
                });
            }
            if arc {
                // The frames are shared out among the segments, each inverting the length.
                let (segments, span) = match (&times, &nurbs) {
                    (Some(t), _) => (
                        crate::kind::segment_count(kind, ends, n).max(1),
                        t[t.len() - 1] - t[0],
                    ),
                    (None, Some(nu)) => (nu.span_count(n, closed).max(1), nu.domain(n, closed).1),
                    (None, None) => {
                        let segments = crate::kind::segment_count(kind, ends, n).max(1);
                        (segments, segments as f64)
                    }
                };
                let per_segment = ((span / step).floor() + 1.0) / segments as f64;
                if per_segment.ceil() > MAX_ARC_SAMPLES as f64 {
                    return Err(SceneError::TooManyFrames {
                        curve,
                        frames: per_segment.ceil(),
                        max: MAX_ARC_SAMPLES as f64,
                        per: "segment with arc-length spacing",
                    });
                }
            }
        }
        Ok(Curve {
            kind,
            ends,
            points,
            tangents,
            tcb,
            alpha,
            nurbs,
            end_tangents,
            times,
            sampling,
            spacing,
            color: PALETTE[0],
            style: Style::default(),
        })
    }
}

/// Largest magnitude of a tension, bias or continuity: Kochanek and Bartels' range `[-1, 1]`.
/// Beyond it the tangents grow as `(1 + |t|)(1 + |b|)(1 + |c|)` and leave f32's range for
/// values such as 1e18.
pub const MAX_TCB: f64 = 1.0;

/// A tension, bias or continuity: finite (within ±1e18, the f32 message), then within
/// ±[`MAX_TCB`].
fn tcb_value(
    curve: usize,
    what: &'static str,
    part: &'static str,
    index: usize,
    x: f64,
) -> Result<f64, SceneError> {
    let x = finite(curve, what, index, x)?;
    if x.abs() > MAX_TCB {
        return Err(SceneError::TcbRange {
            curve,
            what,
            part,
            index,
            value: x,
            max: MAX_TCB,
        });
    }
    Ok(x)
}

/// Smallest step between consecutive distinct times or knots accepted for a curve `extent`
/// across (the largest side of its points' box): the derivatives per unit of them are about
/// `extent/step` (speeds are squared: kept within [`MAX_COORDINATE`]) and `extent/step²`
/// (kept within [`MAX_ACCELERATION`]), and `1/step²` within f64 (a step of at least 10⁻¹⁵⁰):
/// `min_step = max(extent/MAX_COORDINATE, √(extent/MAX_ACCELERATION), 10⁻¹⁵⁰)`.
pub fn min_step(extent: f64) -> f64 {
    (extent / MAX_COORDINATE)
        .max((extent / MAX_ACCELERATION).sqrt())
        .max(1e-150)
}

/// Largest second derivative [`min_step`] allows for: f32's range (3.4·10³⁸) with room for
/// the factors of the Hermite basis and its neighbours' tangents.
pub const MAX_ACCELERATION: f64 = 1e30;

/// Refuses a positive step of `values` (non-decreasing) below [`min_step`] of the curve's
/// extent.
pub(super) fn check_steps(
    curve: usize,
    field: &'static str,
    values: &[f64],
    points: &[glam::DVec3],
) -> Result<(), SceneError> {
    let (lo, hi) = points.iter().fold(
        (glam::DVec3::INFINITY, glam::DVec3::NEG_INFINITY),
        |(l, h), p| (l.min(*p), h.max(*p)),
    );
    let extent = if points.is_empty() {
        0.0
    } else {
        (hi - lo).max_element()
    };
    let min = min_step(extent);
    for (i, w) in values.windows(2).enumerate() {
        let step = w[1] - w[0];
        if step > 0.0 && step < min {
            return Err(SceneError::StepTooSmall {
                curve,
                field,
                index: i + 1,
                step,
                extent,
                min,
            });
        }
    }
    Ok(())
}
