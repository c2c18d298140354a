//! From scene to clip space for the GPU: the scene's projection as the frame uniform of the
//! stroke pass, the line renderer's 2D view, and the floating origin everything is drawn
//! relative to.

use crate::camera::view_to_clip;
use crate::layout::{FrameUniform, LineView};
use crate::srgb::srgb_to_linear;
use crate::style::Colormap;
use crate::view::ValidScene;
use glam::{DVec3, Mat4};

/// Maps the rectangle `[min, max]` onto clip space `[−1, 1]²` (y up; [`view_to_clip`]).
pub fn view_transform(min: [f64; 2], max: [f64; 2]) -> LineView {
    let (scale, offset) = view_to_clip(min, max);
    LineView {
        scale: scale.map(|s| s as f32),
        offset: offset.map(|o| o as f32),
    }
}

impl FrameUniform {
    /// A frame with scene-to-clip matrix `view_proj` for an image of `size` pixels.
    pub fn new(view_proj: Mat4, size: [u32; 2], antialias: bool) -> FrameUniform {
        let mut maps = [[0.0; 4]; 36];
        for map in Colormap::ALL {
            let m = map.index() as usize;
            for (s, stop) in map.stops().iter().enumerate() {
                let [r, g, b] = stop.map(|c| srgb_to_linear(c as f32 / 255.0));
                maps[m * 9 + s] = [r, g, b, 1.0];
            }
        }
        FrameUniform {
            view_proj: view_proj.to_cols_array_2d(),
            viewport: [size[0] as f32, size[1] as f32],
            antialias: antialias as u32,
            _pad: 0,
            maps,
        }
    }

    /// A frame whose `view_proj` maps positions relative to `camera_origin`: `P·V·T(origin)`
    /// composed in f64, then rounded, so that its translation holds small numbers wherever the
    /// scene lies. Pair it with [`crate::gpu::GpuBatch::place`] at the same origin (a floating
    /// origin: the eye, or the view's centre).
    pub fn relative_to(
        view_proj: glam::DMat4,
        camera_origin: glam::DVec3,
        size: [u32; 2],
        antialias: bool,
    ) -> FrameUniform {
        let m = view_proj * glam::DMat4::from_translation(camera_origin);
        FrameUniform::new(m.as_mat4(), size, antialias)
    }

    /// The orthographic 2D view mapping the rectangle `[min, max]` of x and y onto the image
    /// (y up); z is ignored (depth 0).
    pub fn orthographic(
        min: [f64; 2],
        max: [f64; 2],
        size: [u32; 2],
        antialias: bool,
    ) -> FrameUniform {
        let v = view_transform(min, max);
        let m = Mat4::from_cols_array_2d(&[
            [v.scale[0], 0.0, 0.0, 0.0],
            [0.0, v.scale[1], 0.0, 0.0],
            [0.0; 4],
            [v.offset[0], v.offset[1], 0.0, 1.0],
        ]);
        FrameUniform::new(m, size, antialias)
    }
}

/// The camera origin of a scene's rendering: the camera's eye, or the centre of the 2D view.
/// Everything is drawn relative to it ([`GpuBatch::place`](super::GpuBatch::place)), so the vertex shaders see numbers
/// of the view's size, wherever the scene lies.
pub fn camera_origin(scene: &ValidScene) -> DVec3 {
    match &scene.camera {
        Some(cam) => DVec3::from(cam.eye),
        None => {
            let ((x0, y0), (x1, y1)) = (
                (scene.view.0[0], scene.view.0[1]),
                (scene.view.1[0], scene.view.1[1]),
            );
            DVec3::new(0.5 * (x0 + x1), 0.5 * (y0 + y1), 0.0)
        }
    }
}

/// The frame uniform of a validated scene: its projection ([`ValidScene::projection`]) as a
/// matrix onto clip space for positions relative to [`camera_origin`], composed in f64.
pub fn scene_frame(scene: &ValidScene) -> FrameUniform {
    let m = scene.projection().clip_from(camera_origin(scene));
    FrameUniform::new(m.as_mat4(), [scene.width, scene.height], scene.antialias)
}
