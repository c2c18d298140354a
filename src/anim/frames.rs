//! The frames of an animation on the GPU: the scene's paths rendered once into a background
//! texture; per frame one copy of it into a reused target, one render pass drawing the movers
//! (`shaders/mover.wgsl`) and one copy into a staging buffer. Two such slots alternate, so the
//! readback of frame k overlaps the rendering of frame k + 1.

use super::Motion;
use crate::camera::Projection;
use crate::error::Error;
use crate::gpu::{Gpu, COLOR_FORMAT};
use crate::layout::{Item, MoverView};
use crate::scene::{Mover, MoverShape};
use crate::view::ValidScene;
use glam::{DVec2, DVec3};

/// WGSL source of the mover stage.
pub const SHADER: &str = crate::layout::shader_source!("mover.wgsl");

/// Pieces of a trail (butt-ended bands fading from transparent to [`TRAIL_ALPHA`]).
pub const TRAIL_PIECES: usize = 48;
/// Opacity of the newest piece of a trail.
pub const TRAIL_ALPHA: f32 = 0.8;
/// Opacity of a ghost (the mover at a key time).
pub const GHOST_ALPHA: f32 = 0.35;

/// The movers of a scene with their curves' motions and the scene's projection to pixels.
pub struct Movers {
    movers: Vec<Mover>,
    motions: Vec<Motion>,
    projection: Projection,
}

impl Movers {
    /// The movers of `scene`.
    pub fn new(scene: &ValidScene) -> Movers {
        let motions = scene
            .movers
            .iter()
            .map(|m| Motion::new(&scene.curves[m.curve]))
            .collect();
        Movers {
            movers: scene.movers.clone(),
            motions,
            projection: scene.projection(),
        }
    }

    /// The motion of each mover, in the scene's order.
    pub fn motions(&self) -> &[Motion] {
        &self.motions
    }

    /// The animation's time span: the earliest first key and the latest last key of the
    /// curves with movers (`None` without movers).
    pub fn span(&self) -> Option<[f64; 2]> {
        self.motions
            .iter()
            .map(Motion::span)
            .reduce(|a, b| [a[0].min(b[0]), a[1].max(b[1])])
    }

    /// Where `p` lands in the image, in pixels (y down; pixel centres at `i + ½`); `None`
    /// behind the camera.
    pub fn pixel(&self, p: DVec3) -> Option<DVec2> {
        self.projection.pixel(p).map(|(q, _)| DVec2::from(q))
    }

    /// Most items of one frame.
    pub fn capacity(&self) -> usize {
        self.movers
            .iter()
            .zip(&self.motions)
            .map(|(m, motion)| item_count(m, motion))
            .sum()
    }

    /// The items of the frame at time `t`, replacing `out`'s: per mover its ghosts, its trail,
    /// then the mover itself.
    pub fn items(&self, t: f64, out: &mut Vec<Item>) {
        out.clear();
        for (m, motion) in self.movers.iter().zip(&self.motions) {
            let color = m.color;
            if m.ghosts {
                for &key in motion.keys() {
                    self.shape(m, motion, key, GHOST_ALPHA, out);
                }
            }
            if m.trail > 0.0 {
                let width = (m.size / 3.0).max(1.0) as f32;
                let points: Vec<Option<DVec2>> = (0..=TRAIL_PIECES)
                    .map(|i| {
                        let time = t - m.trail * (1.0 - i as f64 / TRAIL_PIECES as f64);
                        self.pixel(motion.at(time).position)
                    })
                    .collect();
                let dir = |i: usize| match (points.get(i), points.get(i + 1)) {
                    (Some(Some(a)), Some(Some(b))) => (*b - *a).normalize_or_zero(),
                    _ => DVec2::ZERO,
                };
                let alpha = |k: usize| TRAIL_ALPHA * k as f32 / TRAIL_PIECES as f32;
                for i in 0..TRAIL_PIECES {
                    let (Some(a), Some(b)) = (points[i], points[i + 1]) else {
                        continue;
                    };
                    let here = dir(i);
                    let before = if i > 0 { dir(i - 1) } else { DVec2::ZERO };
                    let cut = |n: DVec2| match n.normalize_or_zero() {
                        DVec2::ZERO => here,
                        n => n,
                    };
                    let (na, nb) = (cut(before + here), cut(here + dir(i + 1)));
                    out.push(Item {
                        ab: [a.x as f32, a.y as f32, b.x as f32, b.y as f32],
                        color,
                        shape: [width, 2.0, alpha(i), alpha(i + 1)],
                        ends: [na.x as f32, na.y as f32, nb.x as f32, nb.y as f32],
                    });
                }
            }
            self.shape(m, motion, t, 1.0, out);
        }
    }

    /// The mover `m` itself at time `t` with opacity `alpha`.
    fn shape(&self, m: &Mover, motion: &Motion, t: f64, alpha: f32, out: &mut Vec<Item>) {
        let state = motion.at(t);
        let Some(c) = self.pixel(state.position) else {
            return;
        };
        let (kind, dir) = match m.shape {
            MoverShape::Dot => (0.0, DVec2::ZERO),
            MoverShape::Arrow => {
                // A direction on screen: the image of a short step along it.
                let step = 1e-6 * (1.0 + state.position.length());
                let screen = |d: DVec3| {
                    self.pixel(state.position + d * step)
                        .map_or(DVec2::ZERO, |a| (a - c).normalize_or_zero())
                };
                // The facing's direction, else the heading's (also where the facing points
                // at the eye); a curve without direction there points right.
                let faced = m
                    .facing
                    .as_ref()
                    .map_or(DVec2::ZERO, |f| screen(f.direction(t)));
                let d = match faced {
                    DVec2::ZERO => screen(state.heading),
                    d => d,
                };
                (1.0, if d == DVec2::ZERO { DVec2::X } else { d })
            }
        };
        out.push(Item {
            ab: [c.x as f32, c.y as f32, dir.x as f32, dir.y as f32],
            color: m.color,
            shape: [m.size as f32, kind, alpha, alpha],
            ends: [0.0; 4],
        });
    }
}

fn item_count(m: &Mover, motion: &Motion) -> usize {
    let ghosts = if m.ghosts { motion.keys().len() } else { 0 };
    let trail = if m.trail > 0.0 { TRAIL_PIECES } else { 0 };
    1 + ghosts + trail
}

/// One frame in flight: its target, staging buffer and items.
struct Slot {
    target: wgpu::Texture,
    staging: wgpu::Buffer,
    items: wgpu::Buffer,
    submitted: Option<wgpu::SubmissionIndex>,
}

/// Renders the frames of `scene` at `times` and hands each to `sink` in order as straight-alpha
/// RGBA8 rows (`4 · width` bytes a row, top to bottom). The paths are tessellated and drawn once;
/// per frame only the movers are drawn, over a copy of them.
pub fn render_frames(
    gpu: &Gpu,
    scene: &ValidScene,
    times: &[f64],
    sink: &mut dyn FnMut(Vec<u8>) -> Result<(), Error>,
) -> Result<(), Error> {
    let background = gpu.render_target(scene)?;
    render_over(gpu, scene, &background, times, sink)
}

/// [`render_frames`] over a background already rendered by [`Gpu::render_target`].
pub fn render_over(
    gpu: &Gpu,
    scene: &ValidScene,
    background: &wgpu::Texture,
    times: &[f64],
    sink: &mut dyn FnMut(Vec<u8>) -> Result<(), Error>,
) -> Result<(), Error> {
    let device = &gpu.device;
    let (width, height) = (scene.width, scene.height);
    let movers = Movers::new(scene);
    let capacity = movers.capacity().max(1);
    let row = width * 4;
    let padded =
        row.div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    let item_bytes = std::mem::size_of::<Item>() as u64;
    let (pipeline, bind_group) = pipeline(gpu, scene)?;
    let mut slots = Vec::with_capacity(2);
    for _ in 0..2 {
        slots.push(gpu.checked(|| Slot {
            target: device.create_texture(&wgpu::TextureDescriptor {
                label: Some("frame"),
                size: background.size(),
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: COLOR_FORMAT,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                    | wgpu::TextureUsages::COPY_DST
                    | wgpu::TextureUsages::COPY_SRC,
                view_formats: &[],
            }),
            staging: crate::gpu::new_buffer(
                device,
                &wgpu::BufferDescriptor {
                    label: Some("frame readback"),
                    size: padded as u64 * height as u64,
                    usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
                    mapped_at_creation: false,
                },
            ),
            items: crate::gpu::new_buffer(
                device,
                &wgpu::BufferDescriptor {
                    label: Some("mover items"),
                    size: capacity as u64 * item_bytes,
                    usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                },
            ),
            submitted: None,
        })?);
    }
    let mut items = Vec::with_capacity(capacity);
    let finish = |slot: &mut Slot, sink: &mut dyn FnMut(Vec<u8>) -> Result<(), Error>| {
        let Some(index) = slot.submitted.take() else {
            return Ok(());
        };
        let slice = slot.staging.slice(..);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        device
            .poll(wgpu::PollType::Wait {
                submission_index: Some(index),
                timeout: None,
            })
            .map_err(|e| Error::Gpu(format!("waiting for a frame: {e}")))?;
        rx.recv()
            .map_err(|_| Error::Gpu("buffer map callback never ran".into()))?
            .map_err(|e| Error::Gpu(format!("mapping a frame: {e}")))?;
        let mut pixels = Vec::with_capacity((row * height) as usize);
        {
            let data = slice
                .get_mapped_range()
                .map_err(|e| Error::Gpu(format!("reading a frame: {e}")))?;
            for r in data.chunks_exact(padded as usize) {
                pixels.extend_from_slice(&r[..row as usize]);
            }
        }
        slot.staging.unmap();
        crate::gpu::unpremultiply(&mut pixels);
        sink(pixels)
    };
    for (k, &t) in times.iter().enumerate() {
        movers.items(t, &mut items);
        let slot = &mut slots[k % 2];
        gpu.queue
            .write_buffer(&slot.items, 0, bytemuck::cast_slice(&items));
        let index = gpu.checked(|| {
            let mut enc = device.create_command_encoder(&Default::default());
            enc.copy_texture_to_texture(
                background.as_image_copy(),
                slot.target.as_image_copy(),
                background.size(),
            );
            {
                let view = slot.target.create_view(&Default::default());
                let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some("movers"),
                    color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                        view: &view,
                        depth_slice: None,
                        resolve_target: None,
                        ops: wgpu::Operations {
                            load: wgpu::LoadOp::Load,
                            store: wgpu::StoreOp::Store,
                        },
                    })],
                    depth_stencil_attachment: None,
                    timestamp_writes: None,
                    occlusion_query_set: None,
                    multiview_mask: None,
                });
                if !items.is_empty() {
                    pass.set_pipeline(&pipeline);
                    pass.set_bind_group(0, &bind_group, &[]);
                    pass.set_vertex_buffer(0, slot.items.slice(..));
                    pass.draw(0..6, 0..items.len() as u32);
                }
            }
            enc.copy_texture_to_buffer(
                slot.target.as_image_copy(),
                wgpu::TexelCopyBufferInfo {
                    buffer: &slot.staging,
                    layout: wgpu::TexelCopyBufferLayout {
                        offset: 0,
                        bytes_per_row: Some(padded),
                        rows_per_image: Some(height),
                    },
                },
                background.size(),
            );
            gpu.queue.submit([enc.finish()])
        })?;
        slot.submitted = Some(index);
        // The previous frame, rendered while this one was recorded.
        if k > 0 {
            finish(&mut slots[(k - 1) % 2], sink)?;
        }
    }
    if let Some(k) = times.len().checked_sub(1) {
        finish(&mut slots[k % 2], sink)?;
    }
    gpu.wait()
}

/// The mover pipeline and its uniform's bind group.
fn pipeline(
    gpu: &Gpu,
    scene: &ValidScene,
) -> Result<(wgpu::RenderPipeline, wgpu::BindGroup), Error> {
    let device = &gpu.device;
    let uniform = MoverView {
        viewport: [scene.width as f32, scene.height as f32],
        antialias: scene.antialias as u32,
        _pad: 0,
    };
    let buffer = crate::gpu::buffer_with(
        device,
        "mover view",
        bytemuck::bytes_of(&uniform),
        wgpu::BufferUsages::UNIFORM,
    )?;
    gpu.checked(|| pipeline_with(device, &buffer))
}

fn pipeline_with(
    device: &wgpu::Device,
    buffer: &wgpu::Buffer,
) -> (wgpu::RenderPipeline, wgpu::BindGroup) {
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("mover.wgsl"),
        source: wgpu::ShaderSource::Wgsl(SHADER.into()),
    });
    let layout =
        crate::gpu::uniform_layout(device, "mover view", wgpu::ShaderStages::VERTEX_FRAGMENT);
    let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("movers"),
        bind_group_layouts: &[Some(&layout)],
        immediate_size: 0,
    });
    let buffers = [Some(wgpu::VertexBufferLayout {
        array_stride: std::mem::size_of::<Item>() as u64,
        step_mode: wgpu::VertexStepMode::Instance,
        attributes: &wgpu::vertex_attr_array![
            0 => Float32x4, 1 => Float32x4, 2 => Float32x4, 3 => Float32x4
        ],
    })];
    let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("movers"),
        layout: Some(&pipeline_layout),
        vertex: wgpu::VertexState {
            module: &module,
            entry_point: Some("vs_item"),
            compilation_options: Default::default(),
            buffers: &buffers,
        },
        primitive: wgpu::PrimitiveState::default(),
        depth_stencil: None,
        multisample: Default::default(),
        fragment: Some(wgpu::FragmentState {
            module: &module,
            entry_point: Some("fs_item"),
            compilation_options: Default::default(),
            targets: &[Some(wgpu::ColorTargetState {
                format: COLOR_FORMAT,
                blend: Some(wgpu::BlendState::PREMULTIPLIED_ALPHA_BLENDING),
                write_mask: wgpu::ColorWrites::ALL,
            })],
        }),
        multiview_mask: None,
        cache: None,
    });
    let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("mover view"),
        layout: &layout,
        entries: &[wgpu::BindGroupEntry {
            binding: 0,
            resource: buffer.as_entire_binding(),
        }],
    });
    (pipeline, bind_group)
}
