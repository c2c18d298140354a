//! Wide strokes with joins, caps, analytic anti-aliasing, gradients and colour by speed, and
//! markers: pipelines for the caller's target, recording into the caller's render pass.
//!
//! The stroke pipeline reads the batch's vertex buffer (and, for colour by speed, its extras)
//! as storage buffers in the vertex stage and the vertices again in the fragment stage (which
//! segment owns a pixel), so adapters need `DownlevelFlags::VERTEX_STORAGE | FRAGMENT_STORAGE`
//! (every Vulkan, Metal and DX12 adapter, and GL 4.3+; not WebGL2).

use super::buffers::GpuBatch;
use super::resources::buffer_with;
use crate::error::Error;
use crate::layout::FrameUniform;
use crate::layout::{Marker, StyleRecord};
use crate::style::{Paint, Style};

/// WGSL source of the stroke and marker stages.
pub const SHADER: &str = crate::layout::shader_source!("stroke.wgsl");

/// Paint code of colour by speed in [`StyleRecord::flags`] (`PAINT_SPEED` in WGSL).
const PAINT_SPEED: u32 = 2;
/// Flag of a closed curve in [`StyleRecord::flags`] (`CLOSED` in WGSL).
const CLOSED: u32 = 1 << 10;

impl StyleRecord {
    /// Whether the record colours by speed (and so reads the batch's derivatives).
    pub fn paints_speed(&self) -> bool {
        (self.flags >> 4) & 3 == PAINT_SPEED
    }

    /// The record of a curve drawn from `range` of its batch; `closed` for a curve with
    /// `ends: closed` (its seam is then joined like every other joint).
    pub fn new(
        style: &Style,
        color: [f32; 4],
        range: &std::ops::Range<u32>,
        speeds: [f64; 2],
        closed: bool,
    ) -> StyleRecord {
        let (paint, map, color1, color0) = match style.paint {
            Paint::Solid => (0, 0, color, color),
            Paint::Gradient { from, to } => (1, 0, to, from),
            Paint::Speed { map, .. } => (PAINT_SPEED, map.index(), color, color),
        };
        StyleRecord {
            first: range.start,
            count: range.end - range.start,
            flags: style.join as u32
                | (style.cap as u32) << 2
                | paint << 4
                | map << 6
                | if closed { CLOSED } else { 0 },
            width: style.width as f32,
            miter_limit: style.miter_limit as f32,
            speed_lo: speeds[0] as f32,
            speed_hi: speeds[1] as f32,
            _pad: 0.0,
            color0,
            color1,
        }
    }
}

/// A frame uniform on the GPU and its bind group.
pub struct Frame {
    buffer: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
}

impl Frame {
    /// Rewrites the uniform (a new camera or image size): one `write_buffer`.
    pub fn update(&self, queue: &wgpu::Queue, uniform: &FrameUniform) {
        queue.write_buffer(&self.buffer, 0, bytemuck::bytes_of(uniform));
    }
}

/// The per-curve style records of one batch on the GPU, bound with its vertex buffers.
pub struct Strokes {
    buffer: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    counts: Vec<u32>,
    /// One indirect draw per curve, recorded as one `multi_draw_indirect` where the device has
    /// `INDIRECT_FIRST_INSTANCE` (lavapipe keeps state per direct draw: 2.5 KB each).
    indirect: Option<wgpu::Buffer>,
}

impl Strokes {
    /// Rewrites the records in place (same number of curves; the vertex ranges must match the
    /// batch's).
    pub fn update(&mut self, queue: &wgpu::Queue, styles: &[StyleRecord]) -> Result<(), Error> {
        check_styles(styles, self.counts.len())?;
        queue.write_buffer(&self.buffer, 0, bytemuck::cast_slice(styles));
        if let Some(args) = &self.indirect {
            queue.write_buffer(args, 0, bytemuck::cast_slice(&draw_args(styles)));
        }
        self.counts = styles.iter().map(|s| s.count).collect();
        Ok(())
    }
}

/// Marker instances on the GPU.
pub struct Markers {
    buffer: wgpu::Buffer,
    count: u32,
}

/// Stroke and marker pipelines for one colour format, sample count and depth format.
///
/// ```no_run
/// # fn demo(gpu: &splinetess::Gpu, batch: &splinetess::gpu::GpuBatch,
/// #         records: &[splinetess::layout::StyleRecord], pass: &mut wgpu::RenderPass<'_>)
/// #         -> Result<(), splinetess::Error> {
/// use splinetess::gpu::StrokeRenderer;
/// use splinetess::layout::FrameUniform;
/// let renderer = StrokeRenderer::new(&gpu.device, wgpu::TextureFormat::Rgba8Unorm, 1, None)?;
/// let frame = renderer.frame(&gpu.device, &FrameUniform::orthographic([0.0; 2], [1.0; 2], [512, 512], true))?;
/// let strokes = renderer.strokes(&gpu.device, batch, records)?;
/// renderer.draw(pass, &frame, &strokes);
/// # Ok(()) }
/// ```
pub struct StrokeRenderer {
    stroke: wgpu::RenderPipeline,
    marker: wgpu::RenderPipeline,
    frame_layout: wgpu::BindGroupLayout,
    batch_layout: wgpu::BindGroupLayout,
    /// Bound in place of the extras of batches packed without them.
    no_extras: wgpu::Buffer,
}

fn storage_entry(binding: u32, visibility: wgpu::ShaderStages) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only: true },
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

/// One record per curve, with disjoint ranges in vertex order, as a batch's ranges are.
fn check_styles(styles: &[StyleRecord], curves: usize) -> Result<(), Error> {
    if styles.len() != curves {
        return Err(Error::BatchShape(format!(
            "{} style records for a batch of {curves} curves",
            styles.len()
        )));
    }
    let ordered = styles
        .windows(2)
        .all(|w| w[0].first + w[0].count <= w[1].first);
    if !ordered {
        return Err(Error::BatchShape(
            "style records must be in vertex order with disjoint ranges".into(),
        ));
    }
    Ok(())
}

/// Per curve the arguments of its draw: six vertices per segment, the instance selecting the
/// curve's record (`DrawIndirectArgs` layout).
fn draw_args(styles: &[StyleRecord]) -> Vec<[u32; 4]> {
    styles
        .iter()
        .enumerate()
        .map(|(i, s)| [6 * s.count.saturating_sub(1), 1, 0, i as u32])
        .collect()
}

impl StrokeRenderer {
    /// Features to ask for in `request_device`: none are required; `INDIRECT_FIRST_INSTANCE`
    /// where the adapter has it (one `multi_draw_indirect` per batch instead of a draw per
    /// curve).
    pub fn required_features(adapter: &wgpu::Adapter) -> wgpu::Features {
        adapter.features() & wgpu::Features::INDIRECT_FIRST_INSTANCE
    }

    /// Limits to ask for in `request_device`: WebGPU's defaults (which every Vulkan, Metal and
    /// DX12 adapter meets) with the adapter's own storage-buffer and buffer sizes, so that large
    /// batches fit in one binding. The strokes need 4 storage buffers in the vertex stage, 1 in
    /// the fragment stage and 8 inter-stage locations.
    pub fn required_limits(adapter: &wgpu::Adapter) -> wgpu::Limits {
        super::resources::binding_limits(adapter)
    }

    /// Downlevel capabilities the adapter must have (`adapter.get_downlevel_capabilities()`):
    /// storage buffers in the vertex and fragment stages, and per-sample shading for
    /// `sample_count > 1`.
    pub fn required_downlevel_flags(sample_count: u32) -> wgpu::DownlevelFlags {
        let mut flags =
            wgpu::DownlevelFlags::VERTEX_STORAGE | wgpu::DownlevelFlags::FRAGMENT_STORAGE;
        if sample_count > 1 {
            flags |= wgpu::DownlevelFlags::MULTISAMPLED_SHADING;
        }
        flags
    }

    /// The limits of `device` below what the stroke pipelines need, as a typed error.
    fn check_device(device: &wgpu::Device) -> Result<(), Error> {
        let have = device.limits();
        super::resources::check_limits(
            &[
                (
                    "max_storage_buffers_per_shader_stage",
                    4,
                    have.max_storage_buffers_per_shader_stage,
                ),
                (
                    "max_inter_stage_shader_variables",
                    8,
                    have.max_inter_stage_shader_variables,
                ),
                ("max_vertex_buffers", 1, have.max_vertex_buffers),
            ],
            "StrokeRenderer",
        )
    }

    /// Whether a colour target stores linear light: the `*Srgb` formats (they encode on write
    /// and blend in linear light) and the float formats. Strokes are written in linear light
    /// there and sRGB-encoded on the other (unorm) formats.
    pub fn linear_target(format: wgpu::TextureFormat) -> bool {
        use wgpu::TextureFormat as F;
        format.is_srgb()
            || matches!(
                format,
                F::Rgba16Float | F::Rgba32Float | F::Rg11b10Ufloat | F::Rgb9e5Ufloat
            )
    }

    /// Creates the pipelines for the caller's colour `format`, `sample_count` and depth format
    /// (then strokes test and write depth with `LessEqual`; markers are annotations, drawn over
    /// everything without a depth test). Blending is
    /// premultiplied alpha (`One, OneMinusSrcAlpha`).
    ///
    /// Errors (instead of wgpu's uncaptured-error handler) when the device cannot build them:
    /// a format it cannot render or blend, an unsupported sample count, or no per-sample shading
    /// (`DownlevelFlags::MULTISAMPLED_SHADING`) for a multisampled target. The error scope
    /// resolves at once; nothing waits for the GPU.
    pub fn new(
        device: &wgpu::Device,
        format: wgpu::TextureFormat,
        sample_count: u32,
        depth_format: Option<wgpu::TextureFormat>,
    ) -> Result<StrokeRenderer, Error> {
        StrokeRenderer::check_device(device)?;
        super::resources::checked(device, || {
            StrokeRenderer::build(device, format, sample_count, depth_format)
        })
    }

    fn build(
        device: &wgpu::Device,
        format: wgpu::TextureFormat,
        sample_count: u32,
        depth_format: Option<wgpu::TextureFormat>,
    ) -> StrokeRenderer {
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("stroke.wgsl"),
            source: wgpu::ShaderSource::Wgsl(SHADER.into()),
        });
        let frame_layout =
            super::resources::uniform_layout(device, "frame", wgpu::ShaderStages::VERTEX_FRAGMENT);
        let batch_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("strokes"),
            // The fragment stage reads vertices to decide which segment owns a pixel.
            entries: &[
                storage_entry(0, wgpu::ShaderStages::VERTEX_FRAGMENT),
                storage_entry(1, wgpu::ShaderStages::VERTEX),
                storage_entry(2, wgpu::ShaderStages::VERTEX),
                storage_entry(3, wgpu::ShaderStages::VERTEX),
            ],
        });
        let stroke_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("stroke"),
            bind_group_layouts: &[Some(&frame_layout), Some(&batch_layout)],
            immediate_size: 0,
        });
        let marker_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("marker"),
            bind_group_layouts: &[Some(&frame_layout)],
            immediate_size: 0,
        });
        let depth_stencil = depth_format.map(|format| wgpu::DepthStencilState {
            format,
            depth_write_enabled: Some(true),
            depth_compare: Some(wgpu::CompareFunction::LessEqual),
            stencil: Default::default(),
            bias: Default::default(),
        });
        let blend = wgpu::BlendState::PREMULTIPLIED_ALPHA_BLENDING;
        let targets = [Some(wgpu::ColorTargetState {
            format,
            blend: Some(blend),
            write_mask: wgpu::ColorWrites::ALL,
        })];
        let marker_buffers = [Some(wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<Marker>() as u64,
            step_mode: wgpu::VertexStepMode::Instance,
            attributes: &wgpu::vertex_attr_array![0 => Float32x4, 1 => Float32x4, 2 => Float32x4],
        })];
        // `LINEAR_TARGET` in WGSL, given only where it differs from the default.
        let linear = [("LINEAR_TARGET", 1.0)];
        let fragment_constants: &[(&str, f64)] = match StrokeRenderer::linear_target(format) {
            true => &linear,
            false => &[],
        };
        // `PROVOKING_LAST` likewise: GL takes flat values from a triangle's last vertex (wgpu
        // leaves its default convention), every other backend from the first.
        let last = [("PROVOKING_LAST", 1.0)];
        let vertex_constants: &[(&str, f64)] = match device.adapter_info().backend {
            wgpu::Backend::Gl => &last,
            _ => &[],
        };
        let pipeline = |label: &str,
                        layout: &wgpu::PipelineLayout,
                        vs: &str,
                        fs: &str,
                        buffers: &[Option<wgpu::VertexBufferLayout<'_>>],
                        depth_test: bool| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(layout),
                vertex: wgpu::VertexState {
                    module: &module,
                    entry_point: Some(vs),
                    compilation_options: wgpu::PipelineCompilationOptions {
                        constants: vertex_constants,
                        ..Default::default()
                    },
                    buffers,
                },
                primitive: wgpu::PrimitiveState::default(),
                depth_stencil: depth_stencil.clone().map(|mut d| {
                    if !depth_test {
                        d.depth_write_enabled = Some(false);
                        d.depth_compare = Some(wgpu::CompareFunction::Always);
                    }
                    d
                }),
                multisample: wgpu::MultisampleState {
                    count: sample_count,
                    ..Default::default()
                },
                fragment: Some(wgpu::FragmentState {
                    module: &module,
                    entry_point: Some(fs),
                    compilation_options: wgpu::PipelineCompilationOptions {
                        constants: fragment_constants,
                        ..Default::default()
                    },
                    targets: &targets,
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        // Multisampled targets shade per sample (needs `DownlevelFlags::MULTISAMPLED_SHADING`).
        let per_sample = sample_count > 1;
        let stroke = pipeline(
            "stroke",
            &stroke_layout,
            "vs_stroke",
            if per_sample {
                "fs_stroke_samples"
            } else {
                "fs_stroke"
            },
            &[],
            true,
        );
        let marker = pipeline(
            "marker",
            &marker_layout,
            "vs_marker",
            if per_sample {
                "fs_marker_samples"
            } else {
                "fs_marker"
            },
            &marker_buffers,
            false,
        );
        let no_extras = super::resources::new_buffer(
            device,
            &wgpu::BufferDescriptor {
                label: Some("no extras"),
                size: 64,
                usage: wgpu::BufferUsages::STORAGE,
                mapped_at_creation: false,
            },
        );
        StrokeRenderer {
            stroke,
            marker,
            frame_layout,
            batch_layout,
            no_extras,
        }
    }

    /// The frame uniform on the GPU (`UNIFORM | COPY_DST`, so [`Frame::update`] can rewrite it).
    pub fn frame(&self, device: &wgpu::Device, uniform: &FrameUniform) -> Result<Frame, Error> {
        let buffer = buffer_with(
            device,
            "frame",
            bytemuck::bytes_of(uniform),
            wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        )?;
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("frame"),
            layout: &self.frame_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: buffer.as_entire_binding(),
            }],
        });
        Ok(Frame { buffer, bind_group })
    }

    /// Binds `batch`'s vertex buffer (and extras) with one [`StyleRecord`] per curve of the
    /// batch, whose `first`/`count` are the curve's range in `batch.ranges`. Colour by speed
    /// needs a batch packed with `Options { extras: true }`.
    pub fn strokes(
        &self,
        device: &wgpu::Device,
        batch: &GpuBatch,
        styles: &[StyleRecord],
    ) -> Result<Strokes, Error> {
        check_styles(styles, batch.ranges.len())?;
        let speed = styles.iter().any(StyleRecord::paints_speed);
        if speed && batch.extras.is_none() {
            return Err(Error::BatchShape(
                "colour by speed needs a batch packed with extras (derivatives)".into(),
            ));
        }
        let buffer = buffer_with(
            device,
            "styles",
            bytemuck::cast_slice(styles),
            wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
        )?;
        let extras = batch.extras.as_ref().unwrap_or(&self.no_extras);
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("strokes"),
            layout: &self.batch_layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: batch.vertices.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: extras.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: buffer.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 3,
                    resource: batch.placements.as_entire_binding(),
                },
            ],
        });
        let indirect = match device
            .features()
            .contains(wgpu::Features::INDIRECT_FIRST_INSTANCE)
        {
            true => Some(buffer_with(
                device,
                "stroke draws",
                bytemuck::cast_slice(&draw_args(styles)),
                wgpu::BufferUsages::INDIRECT | wgpu::BufferUsages::COPY_DST,
            )?),
            false => None,
        };
        Ok(Strokes {
            buffer,
            bind_group,
            counts: styles.iter().map(|s| s.count).collect(),
            indirect,
        })
    }

    /// Marker instances on the GPU.
    pub fn markers(&self, device: &wgpu::Device, markers: &[Marker]) -> Result<Markers, Error> {
        let buffer = buffer_with(
            device,
            "markers",
            bytemuck::cast_slice(markers),
            wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
        )?;
        Ok(Markers {
            buffer,
            count: markers.len() as u32,
        })
    }

    /// Records the strokes of one batch: per curve a draw of `6·(count − 1)` vertices (a quad
    /// per segment), its instance index selecting the curve's record; one `multi_draw_indirect`
    /// where the device has `INDIRECT_FIRST_INSTANCE`.
    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>, frame: &Frame, strokes: &Strokes) {
        self.draw_curves(pass, frame, strokes, 0..strokes.counts.len());
    }

    /// Records the strokes of the batch's curves `curves` only (to split a huge batch over
    /// several render passes).
    pub fn draw_curves(
        &self,
        pass: &mut wgpu::RenderPass<'_>,
        frame: &Frame,
        strokes: &Strokes,
        curves: std::ops::Range<usize>,
    ) {
        let curves = curves.start.min(strokes.counts.len())..curves.end.min(strokes.counts.len());
        if curves.is_empty() {
            return;
        }
        pass.set_pipeline(&self.stroke);
        pass.set_bind_group(0, &frame.bind_group, &[]);
        pass.set_bind_group(1, &strokes.bind_group, &[]);
        match &strokes.indirect {
            Some(args) => pass.multi_draw_indirect(
                args,
                curves.start as u64 * 16,
                (curves.end - curves.start) as u32,
            ),
            None => {
                for i in curves {
                    let count = strokes.counts[i];
                    if count >= 2 {
                        pass.draw(0..6 * (count - 1), i as u32..i as u32 + 1);
                    }
                }
            }
        }
    }

    /// Segments of each curve of `strokes`.
    pub fn segments(strokes: &Strokes) -> impl Iterator<Item = u32> + '_ {
        strokes.counts.iter().map(|c| c.saturating_sub(1))
    }

    /// Records the markers (drawn over the strokes when recorded after them).
    pub fn draw_markers(&self, pass: &mut wgpu::RenderPass<'_>, frame: &Frame, markers: &Markers) {
        if markers.count == 0 {
            return;
        }
        pass.set_pipeline(&self.marker);
        pass.set_bind_group(0, &frame.bind_group, &[]);
        pass.set_vertex_buffer(0, markers.buffer.slice(..));
        pass.draw(0..6, 0..markers.count);
    }
}
