//! The scene's camera and the one projection from scene to image.
//!
//! [`Camera`] is the scene format's perspective or orthographic camera; [`Projection`] is where
//! a scene's points land in the image (its 2D view, or its camera fitted around everything
//! drawn), built by [`Projection::new`] and nowhere else: the CPU picture, the vector output,
//! the GPU frame uniform and the animation's movers all take it from there.

use glam::{DMat4, DVec3, DVec4};
use serde::{Deserialize, Serialize};

/// How a camera maps the scene onto the image.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(rename_all = "kebab-case")]
pub enum CameraProjection {
    /// Farther is smaller: a vertical field of view `fov_y` (the default).
    #[default]
    Perspective,
    /// Parallel projection: the image shows `height` scene units from top to bottom, and the
    /// width the image's aspect gives, at every depth.
    Orthographic,
}

impl CameraProjection {
    fn is_perspective(&self) -> bool {
        *self == CameraProjection::Perspective
    }
}

/// A perspective or orthographic camera as written in a scene file.
///
/// ```
/// use glam::{DVec3, DVec4};
/// let cam = splinetess::camera::Camera::perspective([0.0, -10.0, 0.0], [0.0; 3],
///     [0.0, 0.0, 1.0], 45.0);
/// let m = cam.view_projection(1.0, DVec3::ZERO, 1.0);
/// let c = m * DVec4::new(0.0, 0.0, 0.0, 1.0);
/// // The target lands in the image centre, between the near and far planes.
/// assert!(c.x.abs() < 1e-12 && c.y.abs() < 1e-12 && (0.0..1.0).contains(&(c.z / c.w)));
/// ```
// Serialize and Deserialize call the derived code through `scene::format`'s objects-only
// visitor, as for every object of the scene format.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(remote = "Self", deny_unknown_fields)]
pub struct Camera {
    /// Eye position (orthographic: any point on the view axis; what lies behind it is shown
    /// too).
    pub eye: [f64; 3],
    /// A point on the view axis: the centre of the image.
    pub target: [f64; 3],
    /// Up direction (need not be orthogonal to the view direction, only not parallel).
    #[serde(default = "default_up")]
    pub up: [f64; 3],
    /// `perspective` (default) or `orthographic`.
    #[serde(default, skip_serializing_if = "CameraProjection::is_perspective")]
    #[cfg_attr(feature = "schema", schemars(extend("default" = "perspective")))]
    pub projection: CameraProjection,
    /// Perspective only: vertical field of view in degrees, `(0, 180)` (default 45).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "schema", schemars(extend("default" = 45.0)))]
    pub fov_y: Option<f64>,
    /// Orthographic only (and required there): the height of the view in scene units, `> 0`;
    /// its width is `height · width_px / height_px`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub height: Option<f64>,
}

/// The camera's `up` when a scene gives none.
pub const DEFAULT_UP: [f64; 3] = [0.0, 0.0, 1.0];
/// A perspective camera's `fov_y` when a scene gives none, in degrees.
pub const DEFAULT_FOV_Y: f64 = 45.0;

fn default_up() -> [f64; 3] {
    DEFAULT_UP
}

impl Camera {
    /// A perspective camera with a vertical field of view of `fov_y` degrees.
    pub fn perspective(eye: [f64; 3], target: [f64; 3], up: [f64; 3], fov_y: f64) -> Camera {
        Camera {
            eye,
            target,
            up,
            projection: CameraProjection::Perspective,
            fov_y: Some(fov_y),
            height: None,
        }
    }

    /// An orthographic camera showing `height` scene units from the image's top to its bottom.
    pub fn orthographic(eye: [f64; 3], target: [f64; 3], up: [f64; 3], height: f64) -> Camera {
        Camera {
            eye,
            target,
            up,
            projection: CameraProjection::Orthographic,
            fov_y: None,
            height: Some(height),
        }
    }

    /// Whether the projection is orthographic.
    pub fn is_orthographic(&self) -> bool {
        self.projection == CameraProjection::Orthographic
    }

    /// The vertical field of view in degrees (perspective; [`DEFAULT_FOV_Y`] when not given).
    pub fn fov_y(&self) -> f64 {
        self.fov_y.unwrap_or(DEFAULT_FOV_Y)
    }

    /// `P·V`: right-handed look-at view and a projection onto wgpu's clip space (depth in
    /// `[0, 1]`), with the near and far planes fitted to the sphere `(centre, radius)` around
    /// everything drawn. Perspective: `perspective_rh(fov_y, aspect, near, far)` with
    /// `near, far = d ∓ 1.01·r` (`d` the eye's distance to the centre; near at least
    /// `10⁻⁴·far`). Orthographic: `x_ndc = 2x/(h·aspect)`, `y_ndc = 2y/h` in view space, and
    /// depth over `[s − 1.01·r, s + 1.01·r]` along the view direction (`s` the centre's
    /// depth), which may reach behind the eye: everything in the sphere is inside.
    pub fn view_projection(&self, aspect: f64, centre: DVec3, radius: f64) -> DMat4 {
        let eye = DVec3::from(self.eye);
        let target = DVec3::from(self.target);
        let view = DMat4::look_at_rh(eye, target, DVec3::from(self.up));
        match self.projection {
            CameraProjection::Perspective => {
                let distance = (centre - eye).length();
                let far = (distance + radius * 1.01).max(1e-6);
                let near = (distance - radius * 1.01).max(far * 1e-4);
                DMat4::perspective_rh(self.fov_y().to_radians(), aspect, near, far) * view
            }
            CameraProjection::Orthographic => {
                let h = self.height.unwrap_or(1.0);
                let w = h * aspect;
                let depth = (centre - eye).dot((target - eye).normalize_or_zero());
                let reach = (radius * 1.01).max(1e-6 * (1.0 + depth.abs()));
                let (near, far) = (depth - reach, depth + reach);
                DMat4::orthographic_rh(-w / 2.0, w / 2.0, -h / 2.0, h / 2.0, near, far) * view
            }
        }
    }

    /// Scene units per pixel at distance `d` from the eye, for an image `height` pixels high:
    /// `2·d·tan(fov_y/2)/height` in perspective, `h/height` (any `d`) orthographic.
    pub fn units_per_pixel(&self, d: f64, height: u32) -> f64 {
        match self.projection {
            CameraProjection::Perspective => {
                2.0 * d * (self.fov_y().to_radians() * 0.5).tan() / height as f64
            }
            CameraProjection::Orthographic => self.height.unwrap_or(1.0) / height as f64,
        }
    }
}

/// Where a scene's points land in the image: its 2D view, or its camera's projection.
#[derive(Debug, Clone, Copy)]
pub enum Projection {
    /// `view` (min, max) onto a `width × height` image, y up.
    View {
        /// Scene x, y of the image's lower left corner.
        min: [f64; 2],
        /// Scene x, y of its upper right corner.
        max: [f64; 2],
        /// Pixels per scene unit, x and y.
        scale: [f64; 2],
        /// Image height.
        height: f64,
    },
    /// Clip space `P·V` onto the image.
    Camera {
        /// Scene to clip space.
        view_proj: DMat4,
        /// Image size.
        size: [f64; 2],
    },
}

impl Projection {
    /// The projection onto an image of `size` pixels: `camera`'s
    /// ([`Camera::view_projection`], its depth range fitted to `sphere`, the centre and radius
    /// of a sphere around everything drawn, asked for only with a camera), else the 2D `view`
    /// (min, max) with `scale = size / (max − min)` pixels per unit.
    pub fn new(
        camera: Option<&Camera>,
        view: ([f64; 2], [f64; 2]),
        size: [u32; 2],
        sphere: impl FnOnce() -> (DVec3, f64),
    ) -> Projection {
        let size = [size[0] as f64, size[1] as f64];
        match camera {
            Some(cam) => {
                let (centre, radius) = sphere();
                let view_proj = cam.view_projection(size[0] / size[1], centre, radius);
                Projection::Camera { view_proj, size }
            }
            None => {
                let (min, max) = view;
                Projection::View {
                    min,
                    max,
                    scale: [size[0] / (max[0] - min[0]), size[1] / (max[1] - min[1])],
                    height: size[1],
                }
            }
        }
    }

    /// Pixel position (x right, y down) of a scene point and its depth (clip z/w; 0 in 2D);
    /// `None` behind the camera's near plane.
    #[inline]
    pub fn pixel(&self, p: DVec3) -> Option<([f64; 2], f32)> {
        match *self {
            Projection::View {
                min, scale, height, ..
            } => Some((
                [
                    (p.x - min[0]) * scale[0],
                    height - (p.y - min[1]) * scale[1],
                ],
                0.0,
            )),
            Projection::Camera { view_proj, size } => {
                let c = view_proj * DVec4::new(p.x, p.y, p.z, 1.0);
                if c.w <= 1e-9 || c.z < 0.0 {
                    return None;
                }
                Some((
                    [
                        (c.x / c.w + 1.0) * 0.5 * size[0],
                        (1.0 - c.y / c.w) * 0.5 * size[1],
                    ],
                    (c.z / c.w) as f32,
                ))
            }
        }
    }

    /// The same projection as a matrix onto clip space, for positions relative to `origin`
    /// (the GPU's floating origin): `P·V·T(origin)` composed in f64 with a camera; in 2D the
    /// view's rectangle, moved by `−origin`, onto `[−1, 1]²` ([`view_to_clip`]; z ignored).
    pub fn clip_from(&self, origin: DVec3) -> DMat4 {
        match *self {
            Projection::View { min, max, .. } => {
                let (s, o) = view_to_clip(
                    [min[0] - origin.x, min[1] - origin.y],
                    [max[0] - origin.x, max[1] - origin.y],
                );
                DMat4::from_cols(
                    DVec4::new(s[0], 0.0, 0.0, 0.0),
                    DVec4::new(0.0, s[1], 0.0, 0.0),
                    DVec4::ZERO,
                    DVec4::new(o[0], o[1], 0.0, 1.0),
                )
            }
            Projection::Camera { view_proj, .. } => view_proj * DMat4::from_translation(origin),
        }
    }
}

/// Scale and offset per axis mapping the rectangle `[min, max]` onto clip space `[−1, 1]²`
/// (y up): `clip = p · scale + offset`, `scale = 2 / (max − min)`, `offset = −1 − min · scale`.
pub fn view_to_clip(min: [f64; 2], max: [f64; 2]) -> ([f64; 2], [f64; 2]) {
    let sx = 2.0 / (max[0] - min[0]);
    let sy = 2.0 / (max[1] - min[1]);
    ([sx, sy], [-1.0 - min[0] * sx, -1.0 - min[1] * sy])
}
