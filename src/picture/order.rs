//! Painter's order: what is drawn, and in which order. Control polygons beneath their curves;
//! through a camera, the curves farthest from the eye first.

use crate::camera::Camera;
use crate::kind::{Ends, KindName};
use crate::scene::Curve;
use crate::view::ValidScene;
use glam::DVec3;

/// The curves in painter's order for a camera: farthest first, by the distance from the eye to
/// the centroid of their control points, or (orthographic) the centroid's depth along the view
/// direction (stable, so equal distances keep the scene's order).
pub fn far_to_near(curves: &[Curve], camera: &Camera) -> Vec<Curve> {
    let eye = DVec3::from(camera.eye);
    let ahead = (DVec3::from(camera.target) - eye).normalize_or_zero();
    let distance = |c: &Curve| {
        let n = c.points.len().max(1) as f64;
        let d = c.points.iter().sum::<DVec3>() / n - eye;
        if camera.is_orthographic() {
            d.dot(ahead)
        } else {
            d.length()
        }
    };
    let mut keyed: Vec<(f64, &Curve)> = curves.iter().map(|c| (distance(c), c)).collect();
    keyed.sort_by(|a, b| b.0.total_cmp(&a.0));
    keyed.into_iter().map(|(_, c)| c.clone()).collect()
}

/// The curves as drawn: each one with `control_polygon` preceded by its control polygon, a
/// 1-px linear curve through its control positions (closed with it), in
/// [`crate::style::CONTROL_POLYGON_COLOR`].
pub fn with_control_polygons(curves: &[Curve]) -> Vec<Curve> {
    let mut out = Vec::with_capacity(curves.len());
    for c in curves {
        if c.style.control_polygon {
            let ends = match c.ends {
                Ends::Closed => Ends::Closed,
                _ => Ends::Open,
            };
            let points: Vec<DVec3> = crate::view::control_positions(c).copied().collect();
            if points.len() >= 2 {
                let mut p = Curve::new(KindName::Linear, ends, points, vec![]);
                p.sampling = crate::scene::Sampling::PerSegment(1);
                p.color = crate::style::CONTROL_POLYGON_COLOR;
                p.style.width = 1.0;
                out.push(p);
            }
        }
        out.push(c.clone());
    }
    out
}

/// The curves of a scene in the order they are drawn.
pub fn drawn_curves(scene: &ValidScene) -> Vec<Curve> {
    let polygons = scene.curves.iter().any(|c| c.style.control_polygon);
    let drawn = if polygons {
        with_control_polygons(&scene.curves)
    } else {
        scene.curves.clone()
    };
    match &scene.camera {
        Some(cam) => far_to_near(&drawn, cam),
        None => drawn,
    }
}
