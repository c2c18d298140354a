//! The hairline renderer: every curve one 1-px line strip, straight from the compute output
//! (`shaders/lines.wgsl`), for targets whose adapters lack vertex-stage storage buffers.

use super::buffers::GpuBatch;
use super::resources::{buffer_with, uniform_layout};
use super::stroke::StrokeRenderer;
use crate::error::Error;
use crate::layout::LineView;

/// WGSL source of the line stage.
pub const SHADER: &str = crate::layout::shader_source!("lines.wgsl");

/// Line-strip pipeline for one colour target format: 1-px hairlines from the vertex buffer as
/// plain vertex input, for targets whose adapters lack vertex-stage storage buffers.
///
/// ```no_run
/// # fn demo(device: &wgpu::Device, pass: &mut wgpu::RenderPass<'_>,
/// #         batch: &splinetess::gpu::GpuBatch) -> Result<(), splinetess::Error> {
/// use splinetess::gpu::{view_transform, LineRenderer};
/// let lines = LineRenderer::new(device, wgpu::TextureFormat::Rgba8Unorm);
/// let view = lines.view_bind_group(device, &view_transform([0.0, 0.0], [10.0, 10.0]))?;
/// lines.draw(pass, batch, &view);
/// # Ok(()) }
/// ```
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
        let layout = uniform_layout(device, "view", wgpu::ShaderStages::VERTEX);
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
            Some(wgpu::VertexBufferLayout {
                array_stride: 16,
                step_mode: wgpu::VertexStepMode::Instance,
                attributes: &wgpu::vertex_attr_array![2 => Float32x4],
            }),
        ];
        // Colours are sRGB; a target that stores linear light gets them converted.
        let linear = [("LINEAR_TARGET", 1.0)];
        let fragment_constants: &[(&str, f64)] = match StrokeRenderer::linear_target(format) {
            true => &linear,
            false => &[],
        };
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
                compilation_options: wgpu::PipelineCompilationOptions {
                    constants: fragment_constants,
                    ..Default::default()
                },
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
        view: &LineView,
    ) -> Result<wgpu::BindGroup, Error> {
        let buffer = buffer_with(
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
    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>, batch: &GpuBatch, view: &wgpu::BindGroup) {
        if batch.vertex_count == 0 {
            return;
        }
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, view, &[]);
        pass.set_vertex_buffer(0, batch.vertices.slice(..));
        pass.set_vertex_buffer(1, batch.colors.slice(..));
        pass.set_vertex_buffer(2, batch.placements.slice(..));
        for (i, r) in batch.ranges.iter().enumerate() {
            // The instance index selects the curve's colour.
            pass.draw(r.clone(), i as u32..i as u32 + 1);
        }
    }
}
