//! Validation of a NURBS curve's degree, knot vector and weights.

use super::check_steps;
use crate::error::SceneError;
use crate::kind::{Ends, KindName};
use crate::scene::validate::finite;
use crate::scene::*;

impl CurveSpec {
    /// A NURBS curve's degree, knots and weights (`None` for other kinds, which may give none
    /// of them); pre-weighted points (`weighted_points`) are divided by their weights.
    pub(super) fn nurbs(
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
}
