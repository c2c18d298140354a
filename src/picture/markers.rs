//! Markers: rings at control points and dots at segment joints, drawn over everything as
//! discs and rings of edges.

use super::composite::{pack, premultiplied};
use super::shapes::{Shape, ShapePaint};
use crate::camera::Projection;
use crate::kind::{Ends, KindName};
use crate::lower::Plan;
use crate::raster::{self, FillRule, StrokeStyle};
use crate::scene::Curve;
use crate::style::Paint;
use glam::DVec3;

/// A marker: a disc (`ring == 0`) or a ring of width `ring` inside `radius`, in pixels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Marker {
    /// Centre in the scene.
    pub position: DVec3,
    /// Outer radius in pixels.
    pub radius: f64,
    /// Straight sRGB RGBA.
    pub color: [f32; 4],
    /// Ring width in pixels; 0 for a disc.
    pub ring: f64,
}

/// Rings at control points and dots at segment joints, as each curve's `markers` asks: rings in
/// the curve's colour, dots 60 % of the way to white so they show on the stroke.
pub fn markers(curves: &[Curve]) -> Vec<Marker> {
    let mut out = Vec::new();
    for c in curves {
        let m = c.style.markers;
        let size = c.style.marker_size;
        let color = match c.style.paint {
            Paint::Gradient { from, .. } => from,
            _ => c.color,
        };
        if m.joints() && !c.points.is_empty() {
            let plan = Plan::new(c);
            let eval = crate::cpu::Evaluator::new(&plan);
            let light = [0, 1, 2, 3].map(|k| {
                if k == 3 {
                    color[3]
                } else {
                    color[k] + (1.0 - color[k]) * 0.6
                }
            });
            let dot = |p: DVec3| Marker {
                position: p,
                radius: size * 0.3,
                color: light,
                ring: 0.0,
            };
            for seg in 0..plan.segments {
                out.push(dot(plan.origin + eval.eval(seg, 0.0).p));
            }
            // A closed curve's last joint is its first.
            if plan.segments > 0 && c.ends != Ends::Closed {
                out.push(dot(plan.origin + eval.eval(plan.segments - 1, 1.0).p));
            }
        }
        if m.points() {
            let step = if c.kind == KindName::QuadraticDerivatives {
                3
            } else {
                1
            };
            for p in c.points.iter().step_by(step) {
                out.push(Marker {
                    position: *p,
                    radius: size * 0.5,
                    color,
                    ring: (size * 0.2).max(1.2),
                });
            }
        }
    }
    out
}

/// The shape of each marker in front of the camera: a disc, or a ring stroked round its
/// middle circle, in the marker's colour.
pub(super) fn marker_shapes(markers: &[Marker], projection: &Projection) -> Vec<Shape> {
    let mut out = Vec::with_capacity(markers.len());
    for m in markers {
        let Some((c, _)) = projection.pixel(m.position) else {
            continue;
        };
        let mut circle = Vec::new();
        let mut edges = Vec::new();
        if m.ring > 0.0 {
            let ring = m.ring.min(m.radius);
            raster::outline::circle(c, m.radius - 0.5 * ring, &mut circle);
            let style = StrokeStyle {
                width: ring,
                join: crate::style::Join::Round,
                cap: crate::style::Cap::Butt,
                miter_limit: 4.0,
                closed: true,
            };
            raster::stroke(&circle, &style, &mut edges);
        } else {
            raster::outline::circle(c, m.radius, &mut circle);
            raster::contour(&circle, &mut edges);
        }
        out.push(Shape {
            edges,
            rule: FillRule::Nonzero,
            paint: ShapePaint::Solid(pack(premultiplied(m.color))),
        });
    }
    out
}
