//! The compute pass: one invocation per segment evaluates `[1 u u² u³]·B·G` into the vertex
//! buffer.

use super::Gpu;
use crate::batch::{Batch, LENGTH_PIECES};
use crate::vertex::{Extra, Options, Tessellation, Vertex};
use crate::error::Error;
use crate::scene::Curve;
use std::ops::Range;

/// WGSL source of the compute stage.
pub const SHADER: &str = include_str!("../../shaders/tessellate.wgsl");
/// Invocations per workgroup (`WORKGROUP` in the shader).
pub const WORKGROUP_SIZE: u32 = 64;
/// Segments per block of the prefix scan (`SCAN_BLOCK` in the shader).
pub const SCAN_BLOCK: u32 = 1024;

/// The compute shader and its specialised pipelines; create once per device.
///
/// ```no_run
/// # fn demo(device: &wgpu::Device, queue: &wgpu::Queue, curves: &[splinetess::Curve])
/// #     -> Result<(), splinetess::Error> {
/// use splinetess::{gpu::Tessellator, Batch};
/// let tessellator = Tessellator::new(device)?;
/// let batch = tessellator.upload(device, &Batch::new(curves, Default::default())?)?;
/// let mut encoder = device.create_command_encoder(&Default::default());
/// tessellator.encode(&mut encoder, &batch); // fills batch.vertices
/// queue.submit([encoder.finish()]);
/// # Ok(()) }
/// ```
pub struct Tessellator {
    module: wgpu::ShaderModule,
    pipeline_layout: wgpu::PipelineLayout,
    layout: wgpu::BindGroupLayout,
    variants: std::sync::Mutex<Vec<(Variant, std::sync::Arc<Pipelines>)>>,
    max_groups: u32,
}

/// What a batch needs of the compute shader: the pipeline-overridable constants of
/// `shaders/tessellate.wgsl` (`CURVE_FLAGS`, `BATCH_FLAGS`, `UNIFORM_SHAPE`). Each variant is
/// compiled once per [`Tessellator`], on first use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Variant {
    /// Union of the curves' header flags.
    pub curve_flags: u32,
    /// Params flags (derivatives, GPU-placed outputs).
    pub batch_flags: u32,
    /// Every curve shares one header ([`Batch::uniform_shape`]).
    pub uniform_shape: bool,
}

impl Variant {
    /// Every feature: one pipeline that runs any batch (the unspecialised kernel; an engine
    /// that wants no compilation after start-up can use it for everything, at its cost).
    pub const GENERAL: Variant = Variant {
        curve_flags: u32::MAX,
        batch_flags: u32::MAX,
        uniform_shape: false,
    };

    /// Whether this variant's pipelines run batches that need `other`.
    pub fn covers(&self, other: Variant) -> bool {
        other.curve_flags & !self.curve_flags == 0
            && other.batch_flags & !self.batch_flags == 0
            && (other.uniform_shape || !self.uniform_shape)
    }

    /// The variant `batch` needs.
    pub fn of(batch: &Batch) -> Variant {
        Variant {
            curve_flags: batch.curve_flags(),
            batch_flags: batch.params_flags(),
            uniform_shape: batch.uniform_shape().is_some(),
        }
    }

    /// Whether the arc-length passes run (derivatives or arc-length spacing).
    fn needs_lengths(&self) -> bool {
        self.batch_flags & crate::batch::WANT_EXTRAS != 0
            || self.curve_flags & crate::batch::FLAG_ARC_LENGTH != 0
    }
}

/// The compute pipelines of one [`Variant`]; passes the variant never runs are not compiled.
struct Pipelines {
    variant: Variant,
    lengths: Option<[wgpu::ComputePipeline; 3]>,
    scan: Option<[wgpu::ComputePipeline; 4]>,
    tessellate: wgpu::ComputePipeline,
}

/// `origin − camera` per curve, rounded to f32 after the subtraction in f64: small wherever the
/// curve is near the camera origin, which is where precision shows.
pub fn placements(origins: &[glam::DVec3], camera: glam::DVec3) -> Vec<[f32; 4]> {
    origins
        .iter()
        .map(|o| (*o - camera).as_vec3().extend(0.0).into())
        .collect()
}

impl GpuBatch {
    /// Places the curves relative to `camera` (a floating origin: the view centre, the eye):
    /// one `write_buffer` of 16 bytes per curve. The renderers then need a view-projection
    /// matrix that maps positions relative to `camera` (`P·V·T(camera)`, composed in f64), so
    /// that the vertex shaders only see small numbers.
    pub fn place(&mut self, queue: &wgpu::Queue, camera: glam::DVec3) {
        self.camera_origin = camera;
        if !self.origins.is_empty() {
            queue.write_buffer(
                &self.placements,
                0,
                bytemuck::cast_slice(&placements(&self.origins, camera)),
            );
        }
    }
}

/// A batch uploaded to the GPU, with its output vertex buffer.
///
/// The vertices are usable by the caller's own pipelines, as vertex input
/// (`Float32x4`, stride 16) or as `array<vec4<f32>>` storage:
///
/// ```no_run
/// # fn demo(pass: &mut wgpu::RenderPass<'_>, batch: &splinetess::gpu::GpuBatch) {
/// pass.set_vertex_buffer(0, batch.vertices.slice(..));
/// for range in &batch.ranges {
///     pass.draw(range.clone(), 0..1); // one line strip per curve
/// }
/// # }
/// ```
///
/// Positions are relative to each curve's origin ([`GpuBatch::origins`]); draw them at
/// [`GpuBatch::placements`] from the camera origin, as [`crate::gpu::StrokeRenderer`] and
/// [`crate::gpu::LineRenderer`] do.
pub struct GpuBatch {
    /// Output: [`Vertex`] records (16 bytes: `vec4<f32>`), usage `STORAGE | VERTEX | COPY_SRC`.
    pub vertices: wgpu::Buffer,
    /// Per-curve colours (`vec4<f32>`), usage `VERTEX`, one per curve (instance step).
    pub colors: wgpu::Buffer,
    /// Per-curve placements (`vec4<f32>`: the curve's origin minus the camera origin, in f32;
    /// w unused), usage `VERTEX | STORAGE`, one per curve: the renderers draw vertex `p` of curve
    /// `i` at `placements[i] + p` relative to the camera origin ([`GpuBatch::place`]).
    pub placements: wgpu::Buffer,
    /// Per-curve origins in f64 (the batch's [`Batch::origins`]).
    pub origins: Vec<glam::DVec3>,
    /// The camera origin the placements are relative to (zero until [`GpuBatch::place`]).
    pub camera_origin: glam::DVec3,
    /// Vertex range of each curve in `vertices`.
    pub ranges: Vec<Range<u32>>,
    /// Derivatives and arc length ([`Extra`], 32 bytes per vertex, `STORAGE | COPY_SRC`), when
    /// the batch was packed with `Options { extras: true }`.
    pub extras: Option<wgpu::Buffer>,
    /// Total vertices (an upper bound until [`Gpu::read_back`] or [`Gpu::resolve_ranges`] has
    /// read the scan of a batch with adaptive curves).
    pub vertex_count: u32,
    /// Index of this chunk's first curve in the caller's list.
    pub first_curve: usize,
    /// Per-segment counts, then exclusive offsets (`STORAGE | COPY_SRC`), for batches whose
    /// outputs the GPU places (adaptive curves).
    pub offsets: Option<wgpu::Buffer>,
    /// First segment of each curve, and the total (to turn offsets into vertex ranges).
    segment_bases: Vec<u32>,
    /// Inputs, kept for in-place updates ([`Tessellator::update`]).
    inputs: [wgpu::Buffer; 5],
    /// Sizes of the packed inputs (headers, control values, bases, sampling records).
    layout: [usize; 4],
    segment_count: u32,
    needs_lengths: bool,
    /// Outputs placed by the GPU (adaptive curves): not reusable by [`Tessellator::update`].
    scan: bool,
    bind_group: wgpu::BindGroup,
    pipelines: std::sync::Arc<Pipelines>,
}

fn storage_entry(binding: u32, read_only: bool) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only },
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

impl Tessellator {
    /// Features to ask for in `request_device`: none are needed; on CPU adapters (lavapipe)
    /// `MAPPABLE_PRIMARY_BUFFERS` lets outputs be read back in place, without a staging copy.
    pub fn required_features(adapter: &wgpu::Adapter) -> wgpu::Features {
        if adapter.get_info().device_type == wgpu::DeviceType::Cpu {
            adapter.features() & wgpu::Features::MAPPABLE_PRIMARY_BUFFERS
        } else {
            wgpu::Features::empty()
        }
    }

    /// Limits to ask for in `request_device`: WebGPU's defaults (8 storage buffers per stage,
    /// 256 invocations per workgroup) with the adapter's own storage-binding and buffer sizes, so
    /// that large batches fit in one binding.
    pub fn required_limits(adapter: &wgpu::Adapter) -> wgpu::Limits {
        super::binding_limits(adapter)
    }

    /// Downlevel capabilities the adapter must have: compute shaders.
    pub fn required_downlevel_flags() -> wgpu::DownlevelFlags {
        wgpu::DownlevelFlags::COMPUTE_SHADERS
    }

    /// The limits of `device` below what the compute passes need, as a typed error.
    fn check_device(device: &wgpu::Device) -> Result<(), Error> {
        let have = device.limits();
        super::check_limits(
            &[
                (
                    "max_storage_buffers_per_shader_stage",
                    8,
                    have.max_storage_buffers_per_shader_stage,
                ),
                (
                    "max_compute_invocations_per_workgroup",
                    256,
                    have.max_compute_invocations_per_workgroup,
                ),
                (
                    "max_compute_workgroup_size_x",
                    256,
                    have.max_compute_workgroup_size_x,
                ),
                (
                    "max_compute_workgroups_per_dimension",
                    1,
                    have.max_compute_workgroups_per_dimension,
                ),
            ],
            "Tessellator",
        )
    }

    /// Prepares the compute shader on `device` (pipelines are compiled per [`Variant`] when a
    /// batch first needs them). A device below [`Tessellator::required_limits`] is an
    /// [`Error::DeviceLacks`] naming the limit.
    pub fn new(device: &wgpu::Device) -> Result<Tessellator, Error> {
        Tessellator::check_device(device)?;
        super::checked(device, || Tessellator::build(device))
    }

    fn build(device: &wgpu::Device) -> Tessellator {
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("tessellate.wgsl"),
            source: wgpu::ShaderSource::Wgsl(SHADER.into()),
        });
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("tessellate"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::COMPUTE,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Uniform,
                        has_dynamic_offset: false,
                        min_binding_size: None,
                    },
                    count: None,
                },
                storage_entry(1, true),
                storage_entry(2, true),
                storage_entry(3, true),
                storage_entry(4, true),
                storage_entry(5, false),
                storage_entry(6, false),
                storage_entry(7, false),
                storage_entry(8, false),
            ],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("tessellate"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        Tessellator {
            module,
            pipeline_layout,
            layout,
            variants: Default::default(),
            max_groups: device.limits().max_compute_workgroups_per_dimension,
        }
    }

    /// The pipelines of `variant`, compiled on first use.
    fn pipelines(&self, device: &wgpu::Device, variant: Variant) -> std::sync::Arc<Pipelines> {
        let made = super::cached(&self.variants, variant, || {
            let constants = [
                ("CURVE_FLAGS", variant.curve_flags as f64),
                ("BATCH_FLAGS", variant.batch_flags as f64),
                (
                    "UNIFORM_SHAPE",
                    if variant.uniform_shape { 1.0 } else { 0.0 },
                ),
            ];
            let pipeline = |entry: &str| {
                device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                    label: Some(entry),
                    layout: Some(&self.pipeline_layout),
                    module: &self.module,
                    entry_point: Some(entry),
                    compilation_options: wgpu::PipelineCompilationOptions {
                        constants: &constants,
                        ..Default::default()
                    },
                    cache: None,
                })
            };
            let scan = variant.batch_flags & crate::batch::SCAN != 0;
            Ok::<_, std::convert::Infallible>(Pipelines {
                variant,
                lengths: variant.needs_lengths().then(|| {
                    [
                        pipeline("measure"),
                        pipeline("accumulate"),
                        pipeline("accumulate_blocks"),
                    ]
                }),
                scan: scan.then(|| {
                    [
                        pipeline("count"),
                        pipeline("scan_reduce"),
                        pipeline("scan_blocks"),
                        pipeline("scan_apply"),
                    ]
                }),
                tessellate: pipeline("tessellate"),
            })
        });
        match made {
            Ok(p) => p,
            Err(never) => match never {},
        }
    }

    /// Creates the batch's buffers and uploads its curves (compiling the pipelines of its
    /// [`Variant`] when no earlier batch needed them).
    pub fn upload(&self, device: &wgpu::Device, batch: &Batch) -> Result<GpuBatch, Error> {
        self.upload_as(device, batch, Variant::of(batch))
    }

    /// As [`Tessellator::upload`], run by the pipelines of `variant`, which must cover what the
    /// batch needs ([`Variant::covers`]; [`Variant::GENERAL`] covers every batch).
    pub fn upload_as(
        &self,
        device: &wgpu::Device,
        batch: &Batch,
        variant: Variant,
    ) -> Result<GpuBatch, Error> {
        if !variant.covers(Variant::of(batch)) {
            return Err(Error::BatchShape(format!(
                "pipeline variant {variant:?} does not cover the batch's {:?}",
                Variant::of(batch)
            )));
        }
        let pipelines = self.pipelines(device, variant);
        let init = |label: &str, contents: &[u8], usage: wgpu::BufferUsages| {
            super::buffer_with(device, label, contents, usage)
        };
        let storage = wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST;
        let params = init(
            "params",
            bytemuck::bytes_of(&batch.params()),
            wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        )?;
        let headers = init("headers", bytemuck::cast_slice(&batch.headers), storage)?;
        let control = init("control", bytemuck::cast_slice(&batch.control), storage)?;
        let bases = init("bases", bytemuck::cast_slice(&batch.bases), storage)?;
        let sampling = init("sampling", bytemuck::cast_slice(&batch.sampling), storage)?;
        // Where storage buffers can be mapped (CPU adapters), outputs are read back in place.
        let mappable = if device
            .features()
            .contains(wgpu::Features::MAPPABLE_PRIMARY_BUFFERS)
        {
            wgpu::BufferUsages::MAP_READ
        } else {
            wgpu::BufferUsages::empty()
        };
        let output = |label: &str, bytes: u64, usage: wgpu::BufferUsages| {
            super::new_buffer(
                device,
                &wgpu::BufferDescriptor {
                    label: Some(label),
                    size: bytes.max(64),
                    usage: wgpu::BufferUsages::STORAGE
                        | wgpu::BufferUsages::COPY_SRC
                        | mappable
                        | usage,
                    mapped_at_creation: false,
                },
            )
        };
        let vertex_count = batch.vertex_count as u64;
        let extras_size = if batch.options.extras {
            vertex_count * std::mem::size_of::<Extra>() as u64
        } else {
            0
        };
        let extras = output("extras", extras_size, wgpu::BufferUsages::empty());
        let blocks = (batch.segment_count as u64).div_ceil(SCAN_BLOCK as u64);
        // Tables, the length at each segment's start, and each scan block's carry and flag.
        let lengths_size = if batch.needs_lengths {
            (batch.segment_count as u64 * (LENGTH_PIECES as u64 + 1) + 2 * blocks) * 4
        } else {
            0
        };
        let lengths = output("lengths", lengths_size, wgpu::BufferUsages::empty());
        let offsets_size = if batch.scan {
            (batch.segment_count as u64 + 1 + blocks) * 4
        } else {
            0
        };
        let offsets = output("offsets", offsets_size, wgpu::BufferUsages::empty());
        let colors = init(
            "colors",
            bytemuck::cast_slice(&batch.colors),
            wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
        )?;
        let placements = init(
            "placements",
            bytemuck::cast_slice(&placements(&batch.origins, glam::DVec3::ZERO)),
            wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
        )?;
        let vertices = output(
            "vertices",
            vertex_count * std::mem::size_of::<Vertex>() as u64,
            wgpu::BufferUsages::VERTEX,
        );
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("tessellate"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: params.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: headers.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: control.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 3,
                    resource: bases.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 4,
                    resource: sampling.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 5,
                    resource: vertices.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 6,
                    resource: extras.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 7,
                    resource: lengths.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 8,
                    resource: offsets.as_entire_binding(),
                },
            ],
        });
        let mut segment_bases: Vec<u32> = batch.headers.iter().map(|h| h.segment_base).collect();
        segment_bases.push(batch.segment_count);
        let inputs = [params, headers, control, bases, sampling];
        Ok(GpuBatch {
            inputs,
            layout: [
                batch.headers.len(),
                batch.control.len(),
                batch.bases.len(),
                batch.sampling.len(),
            ],
            vertices,
            colors,
            placements,
            origins: batch.origins.clone(),
            camera_origin: glam::DVec3::ZERO,
            extras: batch.options.extras.then_some(extras),
            ranges: batch.ranges.clone(),
            vertex_count: batch.vertex_count,
            first_curve: 0,
            offsets: batch.scan.then_some(offsets),
            segment_bases,
            segment_count: batch.segment_count,
            needs_lengths: batch.needs_lengths,
            scan: batch.scan,
            bind_group,
            pipelines,
        })
    }

    /// Replaces the inputs of `gpu` (uploaded from a batch of the same shape) with `batch`'s:
    /// new control points for the same curves, as an animation sends each frame. It costs
    /// `write_buffer` calls only: no buffer, bind group or pipeline is created. A batch of
    /// another shape (other counts of curves, control values, segments or vertices) is an error.
    pub fn update(
        &self,
        queue: &wgpu::Queue,
        gpu: &mut GpuBatch,
        batch: &Batch,
    ) -> Result<(), Error> {
        let layout = [
            batch.headers.len(),
            batch.control.len(),
            batch.bases.len(),
            batch.sampling.len(),
        ];
        if layout != gpu.layout
            || batch.vertex_count != gpu.vertex_count
            || batch.segment_count != gpu.segment_count
            || batch.scan
            || batch.needs_lengths != gpu.needs_lengths
            || !gpu.pipelines.variant.covers(Variant::of(batch))
        {
            return Err(Error::BatchShape(format!(
                "update needs a batch of the same shape: (headers, control, bases, sampling) {:?} vs {:?}, vertices {} vs {}",
                layout, gpu.layout, batch.vertex_count, gpu.vertex_count
            )));
        }
        let [params, headers, control, bases, sampling] = &gpu.inputs;
        queue.write_buffer(params, 0, bytemuck::bytes_of(&batch.params()));
        for (buffer, bytes) in [
            (headers, bytemuck::cast_slice::<_, u8>(&batch.headers)),
            (control, bytemuck::cast_slice(&batch.control)),
            (bases, bytemuck::cast_slice(&batch.bases)),
            (sampling, bytemuck::cast_slice(&batch.sampling)),
            (&gpu.colors, bytemuck::cast_slice(&batch.colors)),
        ] {
            if !bytes.is_empty() {
                queue.write_buffer(buffer, 0, bytes);
            }
        }
        gpu.ranges.clone_from(&batch.ranges);
        gpu.origins.clone_from(&batch.origins);
        let at = gpu.camera_origin;
        gpu.place(queue, at);
        Ok(())
    }

    /// Writes what [`Batch::update_curves`] changed in `batch` into `gpu` (uploaded from a batch of
    /// the same shape): only those curves' control values, sampling records and colours, by
    /// `write_buffer`. Control values are written as bytes of `[f32; 4]`, so an engine moving a
    /// few curves of a large batch writes a few hundred bytes a frame.
    pub fn write_changed(
        &self,
        queue: &wgpu::Queue,
        gpu: &mut GpuBatch,
        batch: &Batch,
        changed: &crate::batch::Changed,
    ) -> Result<(), Error> {
        let [_, _, control, _, sampling] = &gpu.inputs;
        if [
            batch.headers.len(),
            batch.control.len(),
            batch.bases.len(),
            batch.sampling.len(),
        ] != gpu.layout
        {
            return Err(Error::BatchShape(
                "write_changed needs the batch this GpuBatch was uploaded from".into(),
            ));
        }
        let write = |buffer: &wgpu::Buffer, at: usize, bytes: &[u8]| {
            if !bytes.is_empty() {
                queue.write_buffer(buffer, at as u64, bytes);
            }
        };
        let r = &changed.control;
        write(
            control,
            r.start * 16,
            bytemuck::cast_slice(&batch.control[r.clone()]),
        );
        let r = &changed.sampling;
        write(
            sampling,
            r.start * 16,
            bytemuck::cast_slice(&batch.sampling[r.clone()]),
        );
        let r = &changed.curves;
        write(
            &gpu.colors,
            r.start * 16,
            bytemuck::cast_slice(&batch.colors[r.clone()]),
        );
        // Placements change only where a curve's origin moved (near the scene origin it stays 0).
        let origins = &batch.origins[r.clone()];
        if gpu.origins[r.clone()] != *origins {
            gpu.origins[r.clone()].copy_from_slice(origins);
            write(
                &gpu.placements,
                r.start * 16,
                bytemuck::cast_slice(&placements(origins, gpu.camera_origin)),
            );
        }
        Ok(())
    }

    /// Workgroup grid covering `items` invocations (2D beyond one dimension's limit).
    pub(crate) fn grid(&self, items: u32) -> (u32, u32) {
        let groups = items.div_ceil(WORKGROUP_SIZE);
        let x = groups.min(self.max_groups).max(1);
        (x, groups.div_ceil(x))
    }

    /// Records the compute pass that fills `batch.vertices` (and `batch.extras`): the arc-length
    /// passes first when the batch needs them.
    pub fn encode(&self, encoder: &mut wgpu::CommandEncoder, batch: &GpuBatch) {
        self.encode_timed(encoder, batch, None);
    }

    /// As [`Tessellator::encode`], writing timestamps `index` and `index + 1` of `queries` at
    /// the beginning and end of the compute pass.
    pub fn encode_timed(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        batch: &GpuBatch,
        queries: Option<(&wgpu::QuerySet, u32)>,
    ) {
        if batch.segment_count == 0 {
            return;
        }
        let timestamp_writes = queries.map(|(query_set, i)| wgpu::ComputePassTimestampWrites {
            query_set,
            beginning_of_pass_write_index: Some(i),
            end_of_pass_write_index: Some(i + 1),
        });
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("tessellate"),
            timestamp_writes,
        });
        pass.set_bind_group(0, &batch.bind_group, &[]);
        let (sx, sy) = self.grid(batch.segment_count);
        let p = &batch.pipelines;
        let blocks = batch.segment_count.div_ceil(SCAN_BLOCK);
        let bx = blocks.min(self.max_groups).max(1);
        let by = blocks.div_ceil(bx);
        if let (true, Some([measure, accumulate, carries])) = (batch.needs_lengths, &p.lengths) {
            pass.set_pipeline(measure);
            pass.dispatch_workgroups(sx, sy, 1);
            pass.set_pipeline(accumulate);
            pass.dispatch_workgroups(bx, by, 1);
            pass.set_pipeline(carries);
            pass.dispatch_workgroups(1, 1, 1);
        }
        if let (Some(_), Some([count, reduce, blocks_pass, apply])) = (&batch.offsets, &p.scan) {
            pass.set_pipeline(count);
            pass.dispatch_workgroups(sx, sy, 1);
            pass.set_pipeline(reduce);
            pass.dispatch_workgroups(bx, by, 1);
            pass.set_pipeline(blocks_pass);
            pass.dispatch_workgroups(1, 1, 1);
            pass.set_pipeline(apply);
            pass.dispatch_workgroups(bx, by, 1);
        }
        pass.set_pipeline(&p.tessellate);
        pass.dispatch_workgroups(sx, sy, 1);
    }
}

/// Appends `src` to `dst`: one copy, on every thread when it is large (one core does not reach
/// the memory's bandwidth), into `dst`'s spare capacity (nothing is zeroed first).
fn extend_on_threads<T: Copy + Send + Sync>(dst: &mut Vec<T>, src: &[T]) {
    let threads = crate::parallel::threads();
    if threads < 2 || std::mem::size_of_val(src) < 1 << 22 {
        dst.extend_from_slice(src);
        return;
    }
    dst.reserve(src.len());
    let per = src.len().div_ceil(threads);
    let spare = &mut dst.spare_capacity_mut()[..src.len()];
    std::thread::scope(|scope| {
        let mut parts = spare.chunks_mut(per).zip(src.chunks(per));
        let here = parts.next();
        // An element-wise copy into uninitialised memory, which the compiler makes a memcpy.
        let copy = |to: &mut [std::mem::MaybeUninit<T>], from: &[T]| {
            to.iter_mut().zip(from).for_each(|(to, from)| {
                to.write(*from);
            })
        };
        for (to, from) in parts {
            scope.spawn(move || copy(to, from));
        }
        if let Some((to, from)) = here {
            copy(to, from);
        }
    });
    // SAFETY: the copies above initialised all `src.len()` elements after the old length (the
    // scope has joined every thread, and a panic would have left before this line).
    unsafe { dst.set_len(dst.len() + src.len()) };
}

impl Gpu {
    /// Packs curves into batches that fit this device's buffer-binding and dispatch limits
    /// (one batch unless the curves need more).
    pub fn pack(&self, curves: &[Curve], options: Options) -> Result<Vec<Batch>, Error> {
        let threads = crate::parallel::threads();
        let lowered = crate::lower::lower(curves, threads);
        let limits = self.device.limits();
        let max_binding = limits
            .max_storage_buffer_binding_size
            .min(limits.max_buffer_size);
        let max_segments =
            limits.max_compute_workgroups_per_dimension as u64 * 65535 * WORKGROUP_SIZE as u64;
        let ranges = crate::batch::chunks_lowered(
            &lowered,
            options,
            max_binding,
            max_segments.min(u32::MAX as u64 / 32),
        )?;
        ranges
            .into_iter()
            .map(|r| {
                Ok(Batch::from_lowered(
                    &curves[r.clone()],
                    &lowered[r],
                    options,
                    threads,
                )?)
            })
            .collect()
    }

    /// Uploads packed batches; `first_curve` of each is the index of its first curve.
    pub fn upload(&self, batches: &[Batch]) -> Result<Vec<GpuBatch>, Error> {
        let mut first = 0;
        batches
            .iter()
            .map(|b| {
                let mut g = self.tessellator.upload(&self.device, b)?;
                g.first_curve = first;
                first += b.headers.len();
                Ok(g)
            })
            .collect()
    }

    /// Packs and uploads curves for tessellation (records nothing). Buffer creation runs in error
    /// scopes: running out of GPU memory is an error, not a panic.
    pub fn prepare(&self, curves: &[Curve], options: Options) -> Result<Vec<GpuBatch>, Error> {
        let packed = self.pack(curves, options)?;
        self.checked(|| self.upload(&packed))?
    }

    /// For batches whose outputs the GPU placed (adaptive curves): reads the scan's offsets and
    /// replaces the provisional `ranges` and `vertex_count` with the actual ones. Call after the
    /// compute work has been submitted; a no-op for other batches.
    pub fn resolve_ranges(&self, batches: &mut [GpuBatch]) -> Result<(), Error> {
        for b in batches.iter_mut() {
            let Some(buf) = &b.offsets else { continue };
            let n = b.segment_count as usize;
            let raw = self.read_buffer(buf, (n as u64 + 1) * 4)?;
            let offsets: &[u32] = bytemuck::cast_slice(&raw);
            b.ranges = b
                .segment_bases
                .windows(2)
                .map(|w| offsets[w[0] as usize]..offsets[w[1] as usize])
                .collect();
            // The reserve allows one vertex per segment more than the f64 counts; a GPU count
            // beyond it (degenerate tolerances) would have been written past the buffer's end.
            let capacity = b.vertices.size() / 16;
            if offsets[n] as u64 > capacity {
                return Err(Error::Gpu(format!(
                    "the GPU placed {} vertices, more than the {capacity} reserved for the batch",
                    offsets[n]
                )));
            }
            b.vertex_count = offsets[n];
            b.offsets = None;
        }
        Ok(())
    }

    /// Reads tessellated chunks back as one tessellation with global vertex ranges.
    pub fn read_back(&self, batches: &mut [GpuBatch]) -> Result<Tessellation, Error> {
        let mut t = Tessellation::default();
        self.read_back_into(batches, &mut t)?;
        Ok(t)
    }

    /// As [`Gpu::read_back`], into `t`, whose buffers are reused: each output is copied once,
    /// from a mapping of the GPU buffer (CPU adapters) or of one staging copy.
    pub fn read_back_into(
        &self,
        batches: &mut [GpuBatch],
        t: &mut Tessellation,
    ) -> Result<(), Error> {
        self.resolve_ranges(batches)?;
        t.vertices.clear();
        t.extras.clear();
        t.ranges.clear();
        t.origins.clear();
        for b in batches.iter() {
            let n = b.vertex_count as u64;
            let base = t.vertices.len() as u32;
            self.read_with(&b.vertices, n * 16, |bytes| {
                extend_on_threads(&mut t.vertices, bytemuck::cast_slice(bytes))
            })?;
            if let Some(e) = &b.extras {
                self.read_with(e, n * 32, |bytes| {
                    extend_on_threads(&mut t.extras, bytemuck::cast_slice(bytes))
                })?;
            }
            t.ranges
                .extend(b.ranges.iter().map(|r| r.start + base..r.end + base));
            t.origins.extend_from_slice(&b.origins);
        }
        Ok(())
    }

    /// Hands each batch's vertices to `f` where they lie once computed, in scene order, with no
    /// copy: from a mapping of the GPU buffers (CPU adapters) or of one staging copy. A vertex
    /// file written this way ([`crate::io::VertexWriter`]) never holds the whole tessellation.
    /// The batches are used up: their inputs and arc-length tables are freed before the outputs
    /// are mapped.
    pub fn read_back_with(
        &self,
        mut batches: Vec<GpuBatch>,
        mut f: impl FnMut(crate::vertex::Rows<'_>) -> Result<(), Error>,
    ) -> Result<(), Error> {
        self.resolve_ranges(&mut batches)?;
        let outputs: Vec<_> = batches
            .into_iter()
            .map(|b| {
                let GpuBatch {
                    vertices,
                    extras,
                    vertex_count,
                    ranges,
                    origins,
                    inputs,
                    ..
                } = b;
                // The bind group goes with the rest of the batch, and the tables with it.
                inputs.iter().for_each(wgpu::Buffer::destroy);
                (vertices, extras, vertex_count as u64, ranges, origins)
            })
            .collect();
        for (vertices, extras, n, ranges, origins) in &outputs {
            self.read_with(vertices, n * 16, |vertices| {
                let mut with = |extras: &[u8]| {
                    f(crate::vertex::Rows {
                        vertices: bytemuck::cast_slice(vertices),
                        extras: bytemuck::cast_slice(extras),
                        ranges,
                        origins,
                        first_vertex: 0,
                    })
                };
                match extras {
                    Some(e) => self.read_with(e, n * 32, with)?,
                    None => with(&[]),
                }
            })??;
        }
        Ok(())
    }

    /// Vertices the batches hold once computed ([`Gpu::resolve_ranges`] first for adaptive
    /// ones).
    pub fn vertex_total(&self, batches: &mut [GpuBatch]) -> Result<usize, Error> {
        self.resolve_ranges(batches)?;
        Ok(batches
            .iter()
            .flat_map(|b| &b.ranges)
            .map(|r| r.len())
            .sum())
    }

    /// Tessellates on the GPU and reads the vertices back.
    pub fn tessellate(&self, curves: &[Curve]) -> Result<Tessellation, Error> {
        self.tessellate_with(curves, Options::default())
    }

    /// Tessellates on the GPU with `options` and reads the results back.
    pub fn tessellate_with(
        &self,
        curves: &[Curve],
        options: Options,
    ) -> Result<Tessellation, Error> {
        let mut batches = self.prepare(curves, options)?;
        self.submit_checked(|enc| {
            for b in &batches {
                self.tessellator.encode(enc, b);
            }
        })?;
        self.read_back(&mut batches)
    }

    /// As [`Gpu::tessellate_with`], into `t`, whose buffers are reused (a loop that tessellates
    /// every frame allocates no output after the first). The packed batches and their GPU
    /// buffers are kept too: when the next call's curves have the same shapes (same kinds,
    /// point counts and sampling, no adaptive curves), their control values are rewritten in
    /// place ([`Batch::update_curves`]) and written into the same buffers
    /// ([`Tessellator::write_changed`]): no allocation, no first touch of any page.
    /// [`Gpu::release_buffers`] frees them.
    pub fn tessellate_into(
        &self,
        curves: &[Curve],
        options: Options,
        t: &mut Tessellation,
    ) -> Result<(), Error> {
        let mut kept = self
            .kept
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        let (batches, gpu) = &mut *kept;
        let total: usize = batches.iter().map(|b| b.headers.len()).sum();
        let mut first = 0;
        let reused = total == curves.len()
            && !batches.is_empty()
            && batches.len() == gpu.len()
            && batches.iter_mut().zip(gpu.iter_mut()).all(|(b, g)| {
                let part = &curves[first..first + b.headers.len()];
                first += part.len();
                b.options == options
                    && b.update_curves(0, part).is_ok_and(|changed| {
                        self.tessellator
                            .write_changed(&self.queue, g, b, &changed)
                            .is_ok()
                    })
            });
        if !reused {
            batches.clear();
            gpu.clear();
            *batches = self.pack(curves, options)?;
            *gpu = self.checked(|| self.upload(batches))??;
        }
        self.submit_checked(|enc| {
            for g in gpu.iter() {
                self.tessellator.encode(enc, g);
            }
        })?;
        let result = self.read_back_into(gpu, t);
        if result.is_err() || gpu.iter().any(|g| g.scan) {
            batches.clear();
            gpu.clear();
        }
        result
    }

    /// Frees the batches and GPU buffers [`Gpu::tessellate_into`] keeps for its next call.
    pub fn release_buffers(&self) {
        let mut kept = self
            .kept
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        kept.0.clear();
        kept.1.clear();
    }
}
