//! `--camera NAME`: the scene's [`Camera`] from a glTF camera, at its node's rest pose.
//!
//! - The name is matched against the camera objects' `name`s first, then against the names of
//!   the nodes that hold a camera; the first such node in the file's order is used.
//! - `W = A·L`, the node's own `matrix` or TRS `L` after its ancestors' rest transforms `A`
//!   (an animated camera node, or ancestor, counts with its rest pose). glTF cameras look down
//!   their local −Z with +Y up: `eye = W·(0,0,0)`, `target = eye + normalize(W·(0,0,−1))` (any
//!   point on the view axis would do), `up = normalize(W·(0,1,0))` (directions by `W`'s linear part).
//! - Perspective: `fov_y = yfov` in degrees. Orthographic: `height = 2·ymag`.
//! - Image size: with an `aspectRatio` (perspective) or `xmag/ymag` (orthographic) `a`, the
//!   scene gets `height = 512` (the default) and `width = round(512·a)` within `[1, 16384]`;
//!   `render --width/--height` still override it. Without one the image's own aspect is used.
//! - `znear`/`zfar` are not used: the near and far planes are fitted to the content.

use super::super::at;
use super::local;
use crate::camera::Camera;
use crate::error::Error;
use glam::{DMat4, DVec3};

/// The largest image side a scene accepts.
const MAX_SIDE: f64 = 16384.0;

/// The camera named `wanted` in `doc`, with the image size its aspect asks for (`None`: the
/// scene's); `parents` are the nodes' ancestors' rest transforms.
pub(super) fn camera(
    doc: &::gltf::Document,
    parents: &[DMat4],
    wanted: &str,
    name: &str,
) -> Result<(Camera, Option<[u32; 2]>), Error> {
    let holders: Vec<(::gltf::Node, ::gltf::Camera)> = doc
        .nodes()
        .filter_map(|n| n.camera().map(|c| (n, c)))
        .collect();
    if holders.is_empty() {
        let why = if doc.cameras().len() == 0 {
            "has no cameras"
        } else {
            "has cameras but no node holds one"
        };
        return Err(Error::Usage(format!(
            "{name}: --camera {}: the file {why}",
            quoted(wanted)
        )));
    }
    let found = holders
        .iter()
        .find(|(_, c)| c.name() == Some(wanted))
        .or_else(|| holders.iter().find(|(n, _)| n.name() == Some(wanted)));
    let Some((node, cam)) = found else {
        let mut names: Vec<String> = Vec::new();
        for (n, c) in &holders {
            for s in [c.name(), n.name()].into_iter().flatten() {
                let s = quoted(s);
                if !names.contains(&s) {
                    names.push(s);
                }
            }
        }
        let list = if names.is_empty() {
            "none of its cameras or their nodes has a name".to_string()
        } else {
            format!("its camera and camera node names: {}", names.join(", "))
        };
        return Err(Error::Usage(format!(
            "{name}: no camera named {}; {list}",
            quoted(wanted)
        )));
    };
    let place = format!("cameras[{}]", cam.index());
    let world = parents
        .get(node.index())
        .copied()
        .unwrap_or(DMat4::IDENTITY)
        * local(node);
    let eye = world.transform_point3(DVec3::ZERO);
    let ahead = world.transform_vector3(DVec3::NEG_Z);
    let up = world.transform_vector3(DVec3::Y);
    let finite = eye.is_finite() && ahead.is_finite() && up.is_finite();
    if !finite
        || ahead.length() == 0.0
        || up.length() == 0.0
        || ahead.normalize().cross(up.normalize()).length() < 1e-6
    {
        return Err(at(
            name,
            format!("nodes[{}]", node.index()),
            "the camera node's world transform is degenerate (a zero scale, a shear flattening its axes, or not finite)",
        ));
    }
    let target = eye + ahead.normalize();
    let (eye, target, up) = (eye.to_array(), target.to_array(), up.normalize().to_array());
    let (camera, aspect) = match cam.projection() {
        ::gltf::camera::Projection::Perspective(p) => {
            let yfov = f64::from(p.yfov());
            if !(yfov > 0.0 && yfov < std::f64::consts::PI) {
                return Err(at(
                    name,
                    &place,
                    format!("perspective.yfov must be in (0, π) radians, got {yfov}"),
                ));
            }
            let aspect = p.aspect_ratio().map(f64::from);
            (
                Camera::perspective(eye, target, up, yfov.to_degrees()),
                aspect,
            )
        }
        ::gltf::camera::Projection::Orthographic(o) => {
            let (xmag, ymag) = (f64::from(o.xmag()), f64::from(o.ymag()));
            for (what, v) in [("xmag", xmag), ("ymag", ymag)] {
                if !(v.is_finite() && v > 0.0) {
                    return Err(at(
                        name,
                        &place,
                        format!("orthographic.{what} must be a finite number above 0, got {v}"),
                    ));
                }
            }
            (
                Camera::orthographic(eye, target, up, 2.0 * ymag),
                Some(xmag / ymag),
            )
        }
    };
    let size = match aspect {
        None => None,
        Some(a) if a.is_finite() && a > 0.0 => {
            let h = crate::scene::DEFAULT_HEIGHT;
            Some([(h as f64 * a).round().clamp(1.0, MAX_SIDE) as u32, h])
        }
        Some(a) => {
            return Err(at(
                name,
                &place,
                format!("its aspect ratio must be a finite number above 0, got {a}"),
            ))
        }
    };
    Ok((camera, size))
}

/// A name from the file in backquotes, escaped to one line.
fn quoted(s: &str) -> String {
    format!("`{}`", s.escape_debug())
}
