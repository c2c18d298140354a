//! Validation of one curve: its geometry (points, ends, parameters, sampling), colour and style.

use super::validate::{finite, vec3};
use super::*;
use crate::error::SceneError;
use crate::kind::{Ends, KindName, Tcb};
use crate::style::{self, Paint, Style};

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

    /// A NURBS curve's degree, knots and weights (`None` for other kinds, which may give none
    /// of them); pre-weighted points (`weighted_points`) are divided by their weights.
    fn nurbs(
        &self,
        curve: usize,
        ends: Ends,
        points: &mut [glam::DVec3],
    ) -> Result<Option<crate::nurbs::Nurbs>, SceneError> {
        let kind = self.kind;
        if kind != KindName::Nurbs {
            for (field, given) in [
                ("degree", self.degree.is_some()),
                ("knots", self.knots.is_some()),
                ("weights", self.weights.is_some()),
                ("weighted_points", self.weighted_points.is_some()),
            ] {
                if given {
                    return Err(SceneError::FieldNotForKind { curve, field, kind });
                }
            }
            return Ok(None);
        }
        let n = points.len();
        let closed = ends == Ends::Closed;
        let degree = match self.degree.unwrap_or(3) {
            d @ 1..=3 => d as usize,
            value => return Err(SceneError::Degree { curve, value }),
        };
        if n < degree + 1 {
            return Err(SceneError::PointsForDegree {
                curve,
                degree,
                points: n,
            });
        }
        let weights = match &self.weights {
            None => None,
            Some(w) if w.len() != n => {
                return Err(SceneError::Count {
                    curve,
                    field: "weights",
                    given: w.len(),
                    need: n,
                })
            }
            Some(w) => {
                for (index, &value) in w.iter().enumerate() {
                    if !(value.is_finite() && value > 0.0) {
                        return Err(SceneError::Weight {
                            curve,
                            index,
                            value,
                        });
                    }
                }
                let (lo, hi) = w
                    .iter()
                    .fold((f64::MAX, 0.0f64), |(l, h), x| (l.min(*x), h.max(*x)));
                let max = crate::nurbs::MAX_WEIGHT_RATIO;
                if hi / lo > max {
                    return Err(SceneError::WeightRatio {
                        curve,
                        ratio: hi / lo,
                        max,
                    });
                }
                Some(w.clone())
            }
        };
        if self.weighted_points == Some(true) {
            if let Some(w) = &weights {
                points.iter_mut().zip(w).for_each(|(p, w)| *p /= *w);
            }
        }
        // `Σ wᵢNᵢPᵢ / Σ wᵢNᵢ` is the same curve for weights `wᵢ/c`: divided by the largest they
        // lie in [10⁻⁶, 1] (the ratio is checked above), so weights all 1e308 or all 5e-324
        // neither overflow nor underflow in the evaluators.
        let weights = weights.map(|w| {
            let hi = w.iter().fold(0.0f64, |h, x| h.max(*x));
            w.iter().map(|x| x / hi).collect::<Vec<f64>>()
        });
        let knots = match &self.knots {
            None if closed => (0..=n).map(|i| i as f64).collect(),
            None => crate::nurbs::clamped_uniform(n, degree),
            Some(t) => {
                for (i, x) in t.iter().enumerate() {
                    finite(curve, "knot", i, *x)?;
                }
                let (full, need) = if closed {
                    (n + 1, format!("{} knots (n + 1: one period)", n + 1))
                } else {
                    (
                        n + degree + 1,
                        format!(
                            "{} knots (n + degree + 1, scipy's convention) or {} \
                             (n + degree − 1, OpenNURBS's, without the end knots)",
                            n + degree + 1,
                            n + degree - 1
                        ),
                    )
                };
                let knots = if t.len() == full {
                    t.clone()
                } else if !closed && t.len() + 2 == full {
                    // OpenNURBS leaves out the first and last knot: they repeat their
                    // neighbours.
                    let mut k = Vec::with_capacity(full);
                    k.push(t[0]);
                    k.extend_from_slice(t);
                    k.push(t[t.len() - 1]);
                    k
                } else {
                    return Err(SceneError::KnotCount {
                        curve,
                        degree,
                        points: n,
                        given: t.len(),
                        need,
                    });
                };
                // Indices as the user wrote them (one less for the OpenNURBS form).
                let shift = usize::from(knots.len() != t.len());
                for (i, w) in knots.windows(2).enumerate().skip(shift) {
                    if w[1] < w[0] {
                        return Err(SceneError::KnotsDescending {
                            curve,
                            index: i + 1 - shift,
                            value: w[1],
                            previous: w[0],
                        });
                    }
                }
                check_steps(curve, "knots", t, points)?;
                knots
            }
        };
        let nurbs = crate::nurbs::Nurbs {
            degree,
            knots,
            weights,
        };
        // Multiplicities, over the knots the spans use (a closed curve's periodic extension).
        // A knot inside the domain `(τ_k, τ_m)` at most `k` times (the curve stays whole), at
        // its ends `k + 1`.
        // The domain's ends as the knots themselves (`start + length` may round past `τ_m`).
        let full = nurbs.full_knots(n, closed);
        let (start, end) = (full[degree], full[if closed { n + degree } else { n }]);
        let (mut i, extra) = (0, if closed { degree } else { 0 });
        while i < full.len() {
            let x = full[i];
            let times = full[i..].iter().take_while(|y| **y == x).count();
            let max = if x > start && x < end {
                degree
            } else {
                degree + 1
            };
            if times > max {
                let index = (i.saturating_sub(extra)).min(nurbs.knots.len() - 1);
                return Err(SceneError::KnotMultiplicity {
                    curve,
                    index,
                    value: x,
                    times,
                    degree,
                    max,
                });
            }
            i += times;
        }
        if nurbs.span_count(n, closed) == 0 {
            let (first, last) = if closed { (0, n) } else { (degree, n) };
            return Err(SceneError::EmptyDomain {
                curve,
                first,
                last,
                value: nurbs.knots[first],
            });
        }
        Ok(Some(nurbs))
    }

    /// Width, joins, caps, paint and markers, each checked against its range.
    fn style(&self, curve: usize) -> Result<Style, SceneError> {
        let check = |field: &'static str, value: f64, ok: bool, range: String| {
            if ok {
                Ok(value)
            } else {
                Err(SceneError::StyleRange {
                    curve,
                    field,
                    range,
                    value,
                })
            }
        };
        if self.stroke.is_some() && self.width.is_some() {
            return Err(SceneError::Conflict {
                curve,
                a: "width",
                b: "`stroke: none` (a curve without a stroke draws no width)",
            });
        }
        let width = self.width.unwrap_or(style::DEFAULT_WIDTH);
        let width = check(
            "width",
            width,
            width > 0.0 && width <= style::MAX_WIDTH,
            format!("in (0, {}] pixels", style::MAX_WIDTH),
        )?;
        let miter_limit = self.miter_limit.unwrap_or(style::DEFAULT_MITER_LIMIT);
        let miter_limit = check(
            "miter_limit",
            miter_limit,
            (1.0..=style::MAX_MITER_LIMIT).contains(&miter_limit),
            format!("in [1, {}]", style::MAX_MITER_LIMIT),
        )?;
        let marker_size = self.marker_size.unwrap_or(style::DEFAULT_MARKER_SIZE);
        let marker_size = check(
            "marker_size",
            marker_size,
            marker_size > 0.0 && marker_size <= style::MAX_MARKER_SIZE,
            format!("in (0, {}] pixels", style::MAX_MARKER_SIZE),
        )?;
        let paint = match (&self.gradient, self.color_by) {
            (Some(_), Some(_)) => {
                return Err(SceneError::Conflict {
                    curve,
                    a: "gradient",
                    b: "`color_by`",
                })
            }
            (Some(_), None) | (None, Some(_)) if self.color.is_some() => {
                return Err(SceneError::Conflict {
                    curve,
                    a: "color",
                    b: if self.gradient.is_some() {
                        "`gradient`"
                    } else {
                        "`color_by`"
                    },
                })
            }
            (Some(stops), None) => {
                if stops.len() != 2 {
                    return Err(SceneError::Count {
                        curve,
                        field: "gradient",
                        need: 2,
                        given: stops.len(),
                    });
                }
                let parse = |c: &ColorSpec| {
                    parse_color(c).map_err(|why| SceneError::Color {
                        place: format!("curve {curve} gradient"),
                        why,
                    })
                };
                Paint::Gradient {
                    from: parse(&stops[0])?,
                    to: parse(&stops[1])?,
                }
            }
            (None, Some(ColorBy::Speed)) => {
                if let Some([lo, hi]) = self.speed_range {
                    if !(lo.is_finite() && hi.is_finite() && lo >= 0.0 && hi > lo) {
                        return Err(SceneError::StyleRange {
                            curve,
                            field: "speed_range",
                            range: "two finite speeds with 0 <= low < high".into(),
                            value: hi,
                        });
                    }
                }
                Paint::Speed {
                    map: self.colormap.unwrap_or_default(),
                    range: self.speed_range,
                }
            }
            (None, None) => Paint::Solid,
        };
        if !matches!(paint, Paint::Speed { .. }) {
            let stray = if self.colormap.is_some() {
                Some("colormap")
            } else if self.speed_range.is_some() {
                Some("speed_range")
            } else {
                None
            };
            if let Some(a) = stray {
                return Err(SceneError::Conflict {
                    curve,
                    a,
                    b: "a curve without `color_by: speed`",
                });
            }
        }
        let fill = match &self.fill {
            Some(c) => Some(crate::style::Fill {
                color: parse_color(c).map_err(|why| SceneError::Color {
                    place: format!("curve {curve} fill"),
                    why,
                })?,
                rule: self.fill_rule.unwrap_or_default(),
            }),
            None => {
                // A group member may leave its fill to the group.
                let stray = if self.fill_group.is_some() {
                    None
                } else if self.fill_rule.is_some() {
                    Some("fill_rule")
                } else if self.stroke.is_some() {
                    Some("stroke")
                } else {
                    None
                };
                if let Some(a) = stray {
                    return Err(SceneError::Conflict {
                        curve,
                        a,
                        b: "a curve without `fill` or `fill_group`",
                    });
                }
                None
            }
        };
        Ok(Style {
            width,
            join: self.join.unwrap_or_default(),
            cap: self.cap.unwrap_or_default(),
            miter_limit,
            paint,
            markers: self.markers.unwrap_or_default(),
            marker_size,
            control_polygon: self.control_polygon.unwrap_or(false),
            fill,
            fill_group: self.fill_group,
            stroke: self.stroke.is_none(),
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
fn check_steps(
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
