//! The hairline renderer (every curve one 1-px line strip, straight from the compute output) and
//! the blocking offscreen render of a scene with strokes and markers, and its readback.

use super::camera::{camera_origin, scene_frame, ViewUniform};
use super::stroke::StrokeRenderer;
use super::{Gpu, GpuBatch};
use crate::cpu::{self, Evaluator};
use crate::error::Error;
use crate::kind::KindName;
use crate::plan::Plan;
use crate::scene::Curve;
use crate::style::{speed_extent, Marker, Paint, StyleRecord};
use crate::vertex::Options;
use crate::view::ValidScene;
use glam::DVec3;

/// WGSL source of the line stage.
pub const SHADER: &str = include_str!("../../shaders/lines.wgsl");
/// Format of offscreen images: PNG bytes equal the colours given in the scene.
pub const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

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
        let layout = super::uniform_layout(device, "view", wgpu::ShaderStages::VERTEX);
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
        pass.set_vertex_buffer(2, batch.placements.slice(..));
        for (i, r) in batch.ranges.iter().enumerate() {
            // The instance index selects the curve's colour.
            pass.draw(r.clone(), i as u32..i as u32 + 1);
        }
    }
}

/// Speeds at the two ends of the colour map of each curve, without a GPU readback (for frame
/// loops): the scene's `speed_range`, or 0 and the fastest vertex of the curve's f64
/// reference tessellation, which costs an arc-length quadrature per vertex — give long curves a
/// `speed_range`. `[0, 1]` for curves not coloured by speed. (`Gpu::render` reads the speeds
/// back from the GPU's derivatives instead.)
pub fn speed_ranges(curves: &[Curve]) -> Vec<[f64; 2]> {
    curves
        .iter()
        .map(|c| match c.style.paint {
            Paint::Speed { range: Some(r), .. } => r,
            Paint::Speed { range: None, .. } => {
                let t = cpu::tessellate_with(std::slice::from_ref(c), Options { extras: true });
                speed_extent(&t.extras).unwrap_or([0.0, 1.0])
            }
            _ => [0.0, 1.0],
        })
        .collect()
}

/// The style records of the curves of `batch` (a chunk starting at `batch.first_curve`).
pub fn style_records(curves: &[Curve], speeds: &[[f64; 2]], batch: &GpuBatch) -> Vec<StyleRecord> {
    batch
        .ranges
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let c = &curves[batch.first_curve + i];
            let closed = c.ends == crate::kind::Ends::Closed;
            StyleRecord::new(&c.style, c.color, r, speeds[batch.first_curve + i], closed)
        })
        .collect()
}

/// Rings at control points and dots at segment joints, as each curve's `markers` asks: rings in
/// the curve's colour, dots 60 % of the way to white so they show on the stroke. Positions are
/// relative to `camera` (subtracted in f64), as the frame's `view_proj` expects.
pub fn markers(curves: &[Curve], camera: DVec3) -> Vec<Marker> {
    let mut out = Vec::new();
    let marker = |p: DVec3, radius: f64, color: [f32; 4], ring: f64| Marker {
        position: (p - camera).as_vec3().to_array(),
        radius: radius as f32,
        color,
        ring: ring as f32,
        _pad: [0.0; 3],
    };
    for c in curves {
        let m = c.style.markers;
        let size = c.style.marker_size;
        let color = match c.style.paint {
            Paint::Gradient { from, .. } => from,
            _ => c.color,
        };
        if m.joints() && !c.points.is_empty() {
            let plan = Plan::new(c);
            let eval = Evaluator::new(&plan);
            let light = [0, 1, 2, 3].map(|k| {
                if k == 3 {
                    color[3]
                } else {
                    color[k] + (1.0 - color[k]) * 0.6
                }
            });
            for seg in 0..plan.segments {
                let p = plan.origin + eval.eval(seg, 0.0).p;
                out.push(marker(p, size * 0.3, light, 0.0));
            }
            // A closed curve's last joint is its first.
            if plan.segments > 0 && c.ends != crate::kind::Ends::Closed {
                out.push(marker(
                    plan.origin + eval.eval(plan.segments - 1, 1.0).p,
                    size * 0.3,
                    light,
                    0.0,
                ));
            }
        }
        if m.points() {
            let step = if c.kind == KindName::QuadraticDerivatives {
                3
            } else {
                1
            };
            for p in c.points.iter().step_by(step) {
                out.push(marker(*p, size * 0.5, color, (size * 0.2).max(1.2)));
            }
        }
    }
    out
}

/// Most segments drawn in one render pass of [`Gpu::render`].
pub const PASS_SEGMENTS: u64 = 1 << 18;

/// The curves in painter's order for a camera: farthest first, by the distance from the eye to
/// the centroid of their control points (stable, so equal distances keep the scene's order).
/// Depth testing still decides crossings; the order makes translucent curves and anti-aliased
/// rims blend over what lies behind them.
pub fn far_to_near(curves: &[Curve], camera: &crate::style::Camera) -> Vec<Curve> {
    let eye = DVec3::from(camera.eye);
    let distance = |c: &Curve| {
        let n = c.points.len().max(1) as f64;
        (c.points.iter().sum::<DVec3>() / n - eye).length()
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
                crate::kind::Ends::Closed => crate::kind::Ends::Closed,
                _ => crate::kind::Ends::Open,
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

/// Depth format of 3D scenes.
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

impl Gpu {
    /// Speeds at the ends of each curve's colour map: `speed_range` where given, else the
    /// 0 and the fastest vertex read back from the tessellated batches' derivatives (the
    /// values the shader colours with); `[0, 1]` for curves not coloured by speed.
    fn measured_speed_ranges(
        &self,
        curves: &[Curve],
        batches: &[GpuBatch],
    ) -> Result<Vec<[f64; 2]>, Error> {
        let mut out: Vec<[f64; 2]> = curves
            .iter()
            .map(|c| match c.style.paint {
                Paint::Speed { range: Some(r), .. } => r,
                _ => [0.0, 1.0],
            })
            .collect();
        // (curve, byte offset in the staging buffer, vertices) of each curve to measure.
        let mut wanted = Vec::new();
        let mut bytes = 0u64;
        let extra = std::mem::size_of::<crate::vertex::Extra>() as u64;
        for b in batches {
            for (i, r) in b.ranges.iter().enumerate() {
                let c = b.first_curve + i;
                if matches!(curves[c].style.paint, Paint::Speed { range: None, .. }) {
                    wanted.push((c, b, r.clone(), bytes));
                    bytes += (r.end - r.start) as u64 * extra;
                }
            }
        }
        if bytes == 0 {
            return Ok(out);
        }
        let staging = super::new_buffer(
            &self.device,
            &wgpu::BufferDescriptor {
                label: Some("speed readback"),
                size: bytes,
                usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
                mapped_at_creation: false,
            },
        );
        self.submit_checked(|enc| {
            for (_, b, r, at) in &wanted {
                if let Some(extras) = &b.extras {
                    let len = (r.end - r.start) as u64 * extra;
                    enc.copy_buffer_to_buffer(extras, r.start as u64 * extra, &staging, *at, len);
                }
            }
        })?;
        let data: Vec<crate::vertex::Extra> =
            bytemuck::pod_collect_to_vec(&self.map_read(&staging)?);
        for (c, _, r, at) in wanted {
            let first = (at / extra) as usize;
            let n = (r.end - r.start) as usize;
            if let Some(r) = speed_extent(&data[first..first + n]) {
                out[c] = r;
            }
        }
        Ok(out)
    }

    /// Tessellates and renders a scene offscreen and reads the image back (straight alpha).
    pub fn render(&self, scene: &ValidScene) -> Result<image::RgbaImage, Error> {
        let (width, height) = (scene.width, scene.height);
        let mut pixels = Vec::with_capacity(width as usize * height as usize * 4);
        self.render_rows(scene, &mut |rows| {
            pixels.extend_from_slice(rows);
            Ok(())
        })?;
        image::RgbaImage::from_raw(width, height, pixels)
            .ok_or_else(|| Error::Gpu("readback size mismatch".into()))
    }

    /// Renders like [`Gpu::render`], handing the image to `sink` top to bottom in bands of whole
    /// rows (straight-alpha RGBA8, `4 · width` bytes a row): beside the GPU's own target, only one
    /// band of at most `READBACK_BAND_BYTES` (32 MiB) is held, so big images fit in bounded memory.
    pub fn render_rows(
        &self,
        scene: &ValidScene,
        sink: &mut dyn FnMut(&[u8]) -> Result<(), Error>,
    ) -> Result<(), Error> {
        let texture = self.render_target(scene)?;
        self.read_rows(&texture, sink)
    }

    /// Tessellates and renders a scene into a new single-sampled [`COLOR_FORMAT`] texture
    /// (`RENDER_ATTACHMENT | COPY_SRC`, premultiplied alpha), left on the GPU: what animations
    /// copy under each frame's movers.
    pub fn render_target(&self, scene: &ValidScene) -> Result<wgpu::Texture, Error> {
        let (width, height) = (scene.width, scene.height);
        let max = self.device.limits().max_texture_dimension_2d;
        if width > max || height > max {
            return Err(Error::Scene(crate::error::SceneError::ImageSize {
                name: if width > max { "width" } else { "height" },
                value: width.max(height),
                max,
            }));
        }
        let caps = self.adapter.get_downlevel_capabilities();
        let storage = StrokeRenderer::required_downlevel_flags(1);
        if !caps.flags.contains(storage) {
            return Err(Error::Gpu(format!(
                "adapter {:?} cannot read storage buffers in vertex and fragment shaders, which strokes need",
                self.adapter.get_info().name
            )));
        }
        let samples = scene.msaa;
        if samples > 1
            && !caps
                .flags
                .contains(wgpu::DownlevelFlags::MULTISAMPLED_SHADING)
        {
            return Err(Error::Gpu(format!(
                "adapter {:?} cannot shade per sample, which msaa needs",
                self.adapter.get_info().name
            )));
        }
        let depth = scene.camera.map(|_| DEPTH_FORMAT);
        for format in std::iter::once(COLOR_FORMAT).chain(depth) {
            let flags = self.adapter.get_texture_format_features(format).flags;
            if !flags.sample_count_supported(samples) {
                return Err(Error::Gpu(format!(
                    "the adapter cannot render {format:?} with {samples} samples per pixel"
                )));
            }
        }
        // Copies of the curves only when some add a control polygon.
        let polygons = scene.curves.iter().any(|c| c.style.control_polygon);
        let drawn = polygons.then(|| with_control_polygons(&scene.curves));
        let drawn = drawn.as_deref().unwrap_or(&scene.curves);
        let sorted;
        let curves = match &scene.camera {
            Some(cam) => {
                sorted = far_to_near(drawn, cam);
                &sorted
            }
            None => drawn,
        };
        let extras = curves
            .iter()
            .any(|c| matches!(c.style.paint, Paint::Speed { .. }));
        let mut batches = self.prepare(curves, Options { extras })?;
        let adaptive = batches.iter().any(|b| b.offsets.is_some());
        let measure_speeds = curves
            .iter()
            .any(|c| matches!(c.style.paint, Paint::Speed { range: None, .. }));
        // Adaptive curves: the GPU places the vertices, and draws need the resulting ranges;
        // speed ranges come from the GPU's derivatives. Either needs the compute pass first.
        let tessellated = adaptive || measure_speeds;
        if tessellated {
            self.submit_checked(|enc| {
                for b in &batches {
                    self.tessellator.encode(enc, b);
                }
            })?;
        }
        if adaptive {
            self.resolve_ranges(&mut batches)?;
        }
        let speeds = self.measured_speed_ranges(curves, &batches)?;
        let origin = camera_origin(scene);
        for b in &mut batches {
            b.place(&self.queue, origin);
        }
        let renderer = self.stroke_renderer(COLOR_FORMAT, samples, depth)?;
        let frame = renderer.frame(&self.device, &scene_frame(scene))?;
        let strokes = batches
            .iter()
            .map(|b| renderer.strokes(&self.device, b, &style_records(curves, &speeds, b)))
            .collect::<Result<Vec<_>, _>>()?;
        let markers = renderer.markers(&self.device, &markers(curves, origin))?;
        let texture_with = |label, format, samples, usage| {
            self.checked(|| {
                self.device.create_texture(&wgpu::TextureDescriptor {
                    label: Some(label),
                    size: wgpu::Extent3d {
                        width,
                        height,
                        depth_or_array_layers: 1,
                    },
                    mip_level_count: 1,
                    sample_count: samples,
                    dimension: wgpu::TextureDimension::D2,
                    format,
                    usage,
                    view_formats: &[],
                })
            })
        };
        let texture = texture_with(
            "target",
            COLOR_FORMAT,
            1,
            wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        )?;
        let target = texture.create_view(&Default::default());
        let multisampled = match samples {
            1 => None,
            _ => Some(
                texture_with(
                    "multisampled target",
                    COLOR_FORMAT,
                    samples,
                    wgpu::TextureUsages::RENDER_ATTACHMENT,
                )?
                .create_view(&Default::default()),
            ),
        };
        let depth_view = match depth {
            Some(format) => Some(
                texture_with(
                    "depth",
                    format,
                    samples,
                    wgpu::TextureUsages::RENDER_ATTACHMENT,
                )?
                .create_view(&Default::default()),
            ),
            None => None,
        };
        // The target holds premultiplied colours.
        let [r, g, b, a] = scene.background.map(f64::from);
        let clear = wgpu::Color {
            r: r * a,
            g: g * a,
            b: b * a,
            a,
        };
        // Render passes of at most PASS_SEGMENTS segments: lavapipe bins a whole pass before it
        // rasterizes (about 470 bytes per segment quad), so one pass for millions of segments
        // would need gigabytes.
        let mut passes: Vec<Vec<(usize, std::ops::Range<usize>)>> = vec![vec![]];
        let mut in_pass = 0u64;
        for (b, s) in strokes.iter().enumerate() {
            let mut start = 0;
            for (i, n) in StrokeRenderer::segments(s).enumerate() {
                if in_pass + n as u64 > PASS_SEGMENTS && in_pass > 0 {
                    if let Some(p) = passes.last_mut() {
                        p.push((b, start..i));
                    }
                    passes.push(vec![]);
                    start = i;
                    in_pass = 0;
                }
                in_pass += n as u64;
            }
            if let Some(p) = passes.last_mut() {
                p.push((b, start..usize::MAX));
            }
        }
        self.submit_checked(|enc| {
            if !tessellated {
                for b in &batches {
                    self.tessellator.encode(enc, b);
                }
            }
            let last = passes.len() - 1;
            for (k, draws) in passes.iter().enumerate() {
                let (view, resolve_target) = match &multisampled {
                    Some(ms) => (ms, (k == last).then_some(&target)),
                    None => (&target, None),
                };
                let load = match k {
                    0 => wgpu::LoadOp::Clear(clear),
                    _ => wgpu::LoadOp::Load,
                };
                let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some("strokes"),
                    color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                        view,
                        depth_slice: None,
                        resolve_target,
                        ops: wgpu::Operations {
                            load,
                            store: wgpu::StoreOp::Store,
                        },
                    })],
                    depth_stencil_attachment: depth_view.as_ref().map(|view| {
                        wgpu::RenderPassDepthStencilAttachment {
                            view,
                            depth_ops: Some(wgpu::Operations {
                                load: match k {
                                    0 => wgpu::LoadOp::Clear(1.0),
                                    _ => wgpu::LoadOp::Load,
                                },
                                store: wgpu::StoreOp::Store,
                            }),
                            stencil_ops: None,
                        }
                    }),
                    timestamp_writes: None,
                    occlusion_query_set: None,
                    multiview_mask: None,
                });
                for (b, curves) in draws {
                    renderer.draw_curves(&mut pass, &frame, &strokes[*b], curves.clone());
                }
                if k == last {
                    renderer.draw_markers(&mut pass, &frame, &markers);
                }
            }
        })?;
        Ok(texture)
    }

    /// Copies `texture` (a single-sampled [`COLOR_FORMAT`] target) back in bands of rows.
    pub(crate) fn read_rows(
        &self,
        texture: &wgpu::Texture,
        sink: &mut dyn FnMut(&[u8]) -> Result<(), Error>,
    ) -> Result<(), Error> {
        let (width, height) = (texture.width(), texture.height());
        // Rows of a texture-to-buffer copy are padded to 256 bytes.
        let row = width * 4;
        let padded =
            row.div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let band = (READBACK_BAND_BYTES / padded as u64).clamp(1, height as u64) as u32;
        let staging = super::new_buffer(
            &self.device,
            &wgpu::BufferDescriptor {
                label: Some("image readback"),
                size: padded as u64 * band as u64,
                usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
                mapped_at_creation: false,
            },
        );
        let mut pixels = Vec::with_capacity((row * band) as usize);
        for y0 in (0..height).step_by(band as usize) {
            let rows = band.min(height - y0);
            self.submit_checked(|enc| {
                enc.copy_texture_to_buffer(
                    wgpu::TexelCopyTextureInfo {
                        texture,
                        mip_level: 0,
                        origin: wgpu::Origin3d { x: 0, y: y0, z: 0 },
                        aspect: wgpu::TextureAspect::All,
                    },
                    wgpu::TexelCopyBufferInfo {
                        buffer: &staging,
                        layout: wgpu::TexelCopyBufferLayout {
                            offset: 0,
                            bytes_per_row: Some(padded),
                            rows_per_image: Some(rows),
                        },
                    },
                    wgpu::Extent3d {
                        width,
                        height: rows,
                        depth_or_array_layers: 1,
                    },
                );
            })?;
            let slice = staging.slice(..padded as u64 * rows as u64);
            let (tx, rx) = std::sync::mpsc::channel();
            slice.map_async(wgpu::MapMode::Read, move |r| {
                let _ = tx.send(r);
            });
            self.wait()?;
            rx.recv()
                .map_err(|_| Error::Gpu("buffer map callback never ran".into()))?
                .map_err(|e| Error::Gpu(format!("mapping the image readback: {e}")))?;
            pixels.clear();
            {
                let data = slice
                    .get_mapped_range()
                    .map_err(|e| Error::Gpu(format!("reading the image readback: {e}")))?;
                for r in data.chunks_exact(padded as usize) {
                    pixels.extend_from_slice(&r[..row as usize]);
                }
            }
            staging.unmap();
            unpremultiply(&mut pixels);
            sink(&pixels)?;
        }
        Ok(())
    }
}

/// Most bytes of one band of [`Gpu::render_rows`]'s readback.
pub const READBACK_BAND_BYTES: u64 = 32 << 20;

/// Premultiplied to straight alpha, as PNG stores it (opaque pixels are unchanged).
pub(crate) fn unpremultiply(pixels: &mut [u8]) {
    for p in pixels.chunks_exact_mut(4) {
        let a = p[3] as u32;
        if a != 0 && a != 255 {
            for c in &mut p[..3] {
                *c = ((*c as u32 * 255 + a / 2) / a).min(255) as u8;
            }
        }
    }
}
