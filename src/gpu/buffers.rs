//! A batch on the GPU: its storage buffers uploaded, rewritten in place for curves of the same
//! shapes, and its curves placed relative to a camera origin.

use super::tessellate::{Pipelines, Tessellator, Variant, SCAN_BLOCK};
use crate::batch::{Batch, LENGTH_PIECES};
use crate::error::Error;
use crate::layout::{Extra, Vertex};
use std::ops::Range;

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
/// [`GpuBatch::placements`] from the camera origin, as `StrokeRenderer` and
/// `LineRenderer` do.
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
    /// Total vertices (an upper bound until [`Gpu::read_back`](crate::Gpu::read_back) or [`Gpu::resolve_ranges`](crate::Gpu::resolve_ranges) has
    /// read the scan of a batch with adaptive curves).
    pub vertex_count: u32,
    /// Index of this chunk's first curve in the caller's list.
    pub first_curve: usize,
    /// Per-segment counts, then exclusive offsets (`STORAGE | COPY_SRC`), for batches whose
    /// outputs the GPU places (adaptive curves).
    pub offsets: Option<wgpu::Buffer>,
    /// First segment of each curve, and the total (to turn offsets into vertex ranges).
    pub(super) segment_bases: Vec<u32>,
    /// Inputs, kept for in-place updates ([`Tessellator::update`]).
    pub(super) inputs: [wgpu::Buffer; 5],
    /// Sizes of the packed inputs (headers, control values, bases, sampling records).
    pub(super) layout: [usize; 4],
    pub(super) segment_count: u32,
    pub(super) needs_lengths: bool,
    /// Outputs placed by the GPU (adaptive curves): not reusable by [`Tessellator::update`].
    pub(super) scan: bool,
    pub(super) bind_group: wgpu::BindGroup,
    pub(super) pipelines: std::sync::Arc<Pipelines>,
}

impl Tessellator {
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
            super::resources::buffer_with(device, label, contents, usage)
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
            super::resources::new_buffer(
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
}
