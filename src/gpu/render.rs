//! The render pass: every curve one line strip in its own colour, read straight from the compute
//! output; plus the blocking offscreen render and readback.

use super::Gpu;
use crate::error::Error;
use crate::scene::ValidScene;
use bytemuck::{Pod, Zeroable};

/// WGSL source of the line stage.
pub const SHADER: &str = include_str!("../../shaders/lines.wgsl");
/// Format of offscreen images: PNG bytes equal the colours given in the scene.
pub const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

/// The orthographic view, `clip.xy = position.xy · scale + offset` (`View` in WGSL).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct ViewUniform {
    /// Scale per axis.
    pub scale: [f32; 2],
    /// Offset per axis.
    pub offset: [f32; 2],
}

/// Maps the rectangle `[min, max]` onto clip space `[−1, 1]²` (y up).
pub fn view_transform(min: [f64; 2], max: [f64; 2]) -> ViewUniform {
    let sx = 2.0 / (max[0] - min[0]);
    let sy = 2.0 / (max[1] - min[1]);
    ViewUniform {
        scale: [sx as f32, sy as f32],
        offset: [(-1.0 - min[0] * sx) as f32, (-1.0 - min[1] * sy) as f32],
    }
}

/// Line-strip pipeline for one colour target format.
pub struct LineRenderer {
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
}

impl LineRenderer {
    /// Creates the pipeline for targets of `format` (sample count 1, no depth).
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat) -> LineRenderer {
        LineRenderer::with_target(device, format, 1, None)
    }

    /// Creates the pipeline for the caller's render pass: its colour `format`, `sample_count`
    /// and depth format (curves then test and write depth with `LessEqual`).
    pub fn with_target(
        device: &wgpu::Device,
        format: wgpu::TextureFormat,
        sample_count: u32,
        depth_format: Option<wgpu::TextureFormat>,
    ) -> LineRenderer {
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("lines.wgsl"),
            source: wgpu::ShaderSource::Wgsl(SHADER.into()),
        });
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("view"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            }],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("lines"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let buffers = [
            Some(wgpu::VertexBufferLayout {
                array_stride: 16,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &wgpu::vertex_attr_array![0 => Float32x4],
            }),
            Some(wgpu::VertexBufferLayout {
                array_stride: 16,
                step_mode: wgpu::VertexStepMode::Instance,
                attributes: &wgpu::vertex_attr_array![1 => Float32x4],
            }),
        ];
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("lines"),
            layout: Some(&pipeline_layout),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &buffers,
            },
            primitive: wgpu::PrimitiveState {
                topology: wgpu::PrimitiveTopology::LineStrip,
                ..Default::default()
            },
            depth_stencil: depth_format.map(|format| wgpu::DepthStencilState {
                format,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::LessEqual),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample: wgpu::MultisampleState {
                count: sample_count,
                ..Default::default()
            },
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("fs_main"),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format,
                    blend: Some(wgpu::BlendState::ALPHA_BLENDING),
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        });
        LineRenderer { pipeline, layout }
    }

    /// A bind group holding `view`.
    pub fn view_bind_group(
        &self,
        device: &wgpu::Device,
        view: &ViewUniform,
    ) -> Result<wgpu::BindGroup, Error> {
        let buffer = super::buffer_with(
            device,
            "view",
            bytemuck::bytes_of(view),
            wgpu::BufferUsages::UNIFORM,
        )?;
        Ok(device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("view"),
            layout: &self.layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: buffer.as_entire_binding(),
            }],
        }))
    }

    /// Records one line strip per curve of `batch` into `pass`.
    pub fn draw(
        &self,
        pass: &mut wgpu::RenderPass<'_>,
        batch: &super::GpuBatch,
        view: &wgpu::BindGroup,
    ) {
        if batch.vertex_count == 0 {
            return;
        }
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, view, &[]);
        pass.set_vertex_buffer(0, batch.vertices.slice(..));
        pass.set_vertex_buffer(1, batch.colors.slice(..));
        for (i, r) in batch.ranges.iter().enumerate() {
            // The instance index selects the curve's colour.
            pass.draw(r.clone(), i as u32..i as u32 + 1);
        }
    }
}

impl Gpu {
    /// Tessellates and renders a scene offscreen and reads the image back.
    pub fn render(&self, scene: &ValidScene) -> Result<image::RgbaImage, Error> {
        let (width, height) = (scene.width, scene.height);
        let max = self.device.limits().max_texture_dimension_2d;
        if width > max || height > max {
            return Err(Error::Scene(crate::error::SceneError::ImageSize {
                name: if width > max { "width" } else { "height" },
                value: width.max(height),
                max,
            }));
        }
        let mut batches = self.prepare(&scene.curves, Default::default())?;
        let tessellated = batches.iter().any(|b| b.offsets.is_some());
        if tessellated {
            // Adaptive curves: the GPU places the vertices; draws need the resulting ranges.
            self.submit_checked(|enc| {
                for b in &batches {
                    self.tessellator.encode(enc, b);
                }
            })?;
            self.resolve_ranges(&mut batches)?;
        }
        let renderer = self.checked(|| self.renderer(COLOR_FORMAT))?;
        let view_group =
            renderer.view_bind_group(&self.device, &view_transform(scene.view.0, scene.view.1))?;
        let texture = self.checked(|| {
            self.device.create_texture(&wgpu::TextureDescriptor {
                label: Some("target"),
                size: wgpu::Extent3d {
                    width,
                    height,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: COLOR_FORMAT,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
                view_formats: &[],
            })
        })?;
        let target = texture.create_view(&Default::default());
        // Rows of a texture-to-buffer copy are padded to 256 bytes.
        let row = width * 4;
        let padded =
            row.div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let staging = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("image readback"),
            size: padded as u64 * height as u64,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        let [r, g, b, a] = scene.background.map(f64::from);
        self.submit_checked(|enc| {
            if !tessellated {
                for b in &batches {
                    self.tessellator.encode(enc, b);
                }
            }
            {
                let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some("lines"),
                    color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                        view: &target,
                        depth_slice: None,
                        resolve_target: None,
                        ops: wgpu::Operations {
                            load: wgpu::LoadOp::Clear(wgpu::Color { r, g, b, a }),
                            store: wgpu::StoreOp::Store,
                        },
                    })],
                    depth_stencil_attachment: None,
                    timestamp_writes: None,
                    occlusion_query_set: None,
                    multiview_mask: None,
                });
                for b in &batches {
                    renderer.draw(&mut pass, b, &view_group);
                }
            }
            enc.copy_texture_to_buffer(
                wgpu::TexelCopyTextureInfo {
                    texture: &texture,
                    mip_level: 0,
                    origin: wgpu::Origin3d::ZERO,
                    aspect: wgpu::TextureAspect::All,
                },
                wgpu::TexelCopyBufferInfo {
                    buffer: &staging,
                    layout: wgpu::TexelCopyBufferLayout {
                        offset: 0,
                        bytes_per_row: Some(padded),
                        rows_per_image: Some(height),
                    },
                },
                wgpu::Extent3d {
                    width,
                    height,
                    depth_or_array_layers: 1,
                },
            );
        })?;
        let data = self.map_read(&staging)?;
        let mut pixels = Vec::with_capacity((row * height) as usize);
        for y in 0..height as usize {
            let start = y * padded as usize;
            pixels.extend_from_slice(&data[start..start + row as usize]);
        }
        image::RgbaImage::from_raw(width, height, pixels)
            .ok_or_else(|| Error::Gpu("readback size mismatch".into()))
    }
}
