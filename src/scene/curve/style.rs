//! Validation of a curve's style: width, joins, caps, miter limit, paint, markers and fill, each
//! against its range.

use crate::error::SceneError;
use crate::scene::*;
use crate::style::{self, Paint, Style};

impl CurveSpec {
    /// Width, joins, caps, paint and markers, each checked against its range.
    pub(super) fn style(&self, curve: usize) -> Result<Style, SceneError> {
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
