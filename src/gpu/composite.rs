//! The GPU half of the renderer: a [`Picture`]'s coverage strips drawn into a render pass as
//! instanced quads, blended premultiplied source-over in order. Strokes neither test nor write
//! depth: the picture resolves what lies in front on the CPU, and the strips go over what the
//! pass already holds.

use super::resources::buffer_with;
use crate::error::Error;
use crate::layout::StripTarget;
use crate::picture::Picture;

/// WGSL source of the composite stage.
pub const SHADER: &str = crate::layout::shader_source!("composite.wgsl");

/// The composite pipeline for one colour format, sample count and depth format.
///
/// ```no_run
/// # fn demo(gpu: &splinetess::Gpu, scene: &splinetess::ValidScene,
/// #         pass: &mut wgpu::RenderPass<'_>) -> Result<(), splinetess::Error> {
/// use splinetess::gpu::StripRenderer;
/// let renderer = StripRenderer::new(&gpu.device, wgpu::TextureFormat::Rgba8Unorm, 1, None);
/// let picture = splinetess::picture::paint(scene)?;
/// let strips = renderer.upload(&gpu.device, &picture)?;
/// renderer.draw(pass, &strips);
/// # Ok(()) }
/// ```
pub struct StripRenderer {
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    linear: bool,
}

/// A picture's strips on the GPU.
pub struct GpuStrips {
    bind_group: wgpu::BindGroup,
    count: u32,
    _buffers: [wgpu::Buffer; 4],
}

impl StripRenderer {
    /// The pipeline for targets of `format` with `samples` per pixel and, where the pass has
    /// one, a depth attachment of `depth` (left untouched).
    pub fn new(
        device: &wgpu::Device,
        format: wgpu::TextureFormat,
        samples: u32,
        depth: Option<wgpu::TextureFormat>,
    ) -> StripRenderer {
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("composite"),
            source: wgpu::ShaderSource::Wgsl(SHADER.into()),
        });
        let storage = |binding| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Storage { read_only: true },
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        };
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("composite"),
            entries: &[
                storage(0),
                storage(1),
                storage(2),
                super::resources::uniform_entry(3, wgpu::ShaderStages::VERTEX_FRAGMENT),
            ],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("composite"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("composite"),
            layout: Some(&pipeline_layout),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vs"),
                compilation_options: Default::default(),
                buffers: &[],
            },
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("fs"),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format,
                    blend: Some(wgpu::BlendState::PREMULTIPLIED_ALPHA_BLENDING),
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            primitive: wgpu::PrimitiveState {
                topology: wgpu::PrimitiveTopology::TriangleStrip,
                ..Default::default()
            },
            depth_stencil: depth.map(|format| wgpu::DepthStencilState {
                format,
                depth_write_enabled: Some(false),
                depth_compare: Some(wgpu::CompareFunction::Always),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample: wgpu::MultisampleState {
                count: samples,
                ..Default::default()
            },
            multiview_mask: None,
            cache: None,
        });
        StripRenderer {
            pipeline,
            layout,
            linear: format.is_srgb(),
        }
    }

    /// Uploads a picture's strips for a target of the picture's size.
    pub fn upload(&self, device: &wgpu::Device, picture: &Picture) -> Result<GpuStrips, Error> {
        let storage = wgpu::BufferUsages::STORAGE;
        let strips = buffer_with(
            device,
            "strips",
            bytemuck::cast_slice(&picture.strips),
            storage,
        )?;
        let alphas = buffer_with(device, "coverage", &picture.alphas, storage)?;
        let colors = buffer_with(
            device,
            "strip colours",
            bytemuck::cast_slice(&picture.colors),
            storage,
        )?;
        let target = StripTarget {
            size: [picture.width as f32, picture.height as f32],
            linear: u32::from(self.linear),
            _pad: 0,
        };
        let uniform = buffer_with(
            device,
            "composite target",
            bytemuck::bytes_of(&target),
            wgpu::BufferUsages::UNIFORM,
        )?;
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("composite"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: strips.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: alphas.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: colors.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 3,
                    resource: uniform.as_entire_binding(),
                },
            ],
        });
        Ok(GpuStrips {
            bind_group,
            count: picture.strips.len() as u32,
            _buffers: [strips, alphas, colors, uniform],
        })
    }

    /// Records the strips into `pass`, in order.
    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>, strips: &GpuStrips) {
        if strips.count == 0 {
            return;
        }
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &strips.bind_group, &[]);
        pass.draw(0..4, 0..strips.count);
    }
}
