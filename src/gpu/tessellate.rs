//! The compute pass: one invocation per segment evaluates `[1 u u² u³]·B·G` into the vertex
//! buffer.

use super::Gpu;
use crate::batch::{Batch, Vertex};
use crate::cpu::Tessellation;
use crate::error::Error;
use crate::scene::Curve;
use std::ops::Range;
use wgpu::util::DeviceExt;

/// WGSL source of the compute stage.
pub const SHADER: &str = include_str!("../../shaders/tessellate.wgsl");
/// Invocations per workgroup (`WORKGROUP` in the shader).
pub const WORKGROUP_SIZE: u32 = 64;

/// The compute pipeline; create once per device.
pub struct Tessellator {
    pipeline: wgpu::ComputePipeline,
    layout: wgpu::BindGroupLayout,
    max_groups: u32,
}

/// A batch uploaded to the GPU, with its output vertex buffer.
pub struct GpuBatch {
    /// Output: [`Vertex`] records (16 bytes: `vec4<f32>`), usage `STORAGE | VERTEX | COPY_SRC`.
    pub vertices: wgpu::Buffer,
    /// Per-curve colours (`vec4<f32>`), usage `VERTEX`, one per curve (instance step).
    pub colors: wgpu::Buffer,
    /// Vertex range of each curve in `vertices`.
    pub ranges: Vec<Range<u32>>,
    /// Total vertices.
    pub vertex_count: u32,
    segment_count: u32,
    bind_group: wgpu::BindGroup,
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

/// wgpu rejects zero-sized bindings: pad to 64 bytes so that an empty batch still binds.
fn non_empty(bytes: &[u8]) -> Vec<u8> {
    let mut v = bytes.to_vec();
    if v.len() < 64 {
        v.resize(64, 0);
    }
    v
}

impl Tessellator {
    /// Compiles the compute pipeline on `device`.
    pub fn new(device: &wgpu::Device) -> Tessellator {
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
                storage_entry(4, false),
            ],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("tessellate"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some("tessellate"),
            layout: Some(&pipeline_layout),
            module: &module,
            entry_point: Some("tessellate"),
            compilation_options: Default::default(),
            cache: None,
        });
        Tessellator {
            pipeline,
            layout,
            max_groups: device.limits().max_compute_workgroups_per_dimension,
        }
    }

    /// Creates the batch's buffers and uploads its curves.
    pub fn upload(&self, device: &wgpu::Device, batch: &Batch) -> GpuBatch {
        let init = |label: &str, contents: &[u8], usage: wgpu::BufferUsages| {
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents: &non_empty(contents),
                usage,
            })
        };
        let storage = wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST;
        let params = init(
            "params",
            bytemuck::bytes_of(&batch.params()),
            wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        );
        let headers = init("headers", bytemuck::cast_slice(&batch.headers), storage);
        let control = init("control", bytemuck::cast_slice(&batch.control), storage);
        let bases = init("bases", bytemuck::cast_slice(&batch.bases), storage);
        let colors = init(
            "colors",
            bytemuck::cast_slice(&batch.colors),
            wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
        );
        let vertices = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("vertices"),
            size: (batch.vertex_count as u64 * std::mem::size_of::<Vertex>() as u64).max(64),
            usage: wgpu::BufferUsages::STORAGE
                | wgpu::BufferUsages::VERTEX
                | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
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
                    resource: vertices.as_entire_binding(),
                },
            ],
        });
        GpuBatch {
            vertices,
            colors,
            ranges: batch.ranges.clone(),
            vertex_count: batch.vertex_count,
            segment_count: batch.segment_count,
            bind_group,
        }
    }

    /// Records the compute pass that fills `batch.vertices`.
    pub fn encode(&self, encoder: &mut wgpu::CommandEncoder, batch: &GpuBatch) {
        if batch.segment_count == 0 {
            return;
        }
        let groups = batch.segment_count.div_ceil(WORKGROUP_SIZE);
        let x = groups.min(self.max_groups);
        let y = groups.div_ceil(x);
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("tessellate"),
            timestamp_writes: None,
        });
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &batch.bind_group, &[]);
        pass.dispatch_workgroups(x, y, 1);
    }
}

impl Gpu {
    /// Uploads curves and records their tessellation (no wait).
    pub fn prepare(&self, curves: &[Curve]) -> Result<GpuBatch, Error> {
        let batch = Batch::new(curves)?;
        self.check_batch(&batch)?;
        Ok(self.tessellator.upload(&self.device, &batch))
    }

    /// Rejects batches whose buffers exceed this device's limits.
    fn check_batch(&self, batch: &Batch) -> Result<(), Error> {
        let limits = self.device.limits();
        let max = limits
            .max_storage_buffer_binding_size
            .min(limits.max_buffer_size);
        let sizes = [
            ("vertex", batch.vertex_count as u64 * 16),
            ("control", batch.control.len() as u64 * 16),
            ("header", batch.headers.len() as u64 * 32),
        ];
        for (what, bytes) in sizes {
            if bytes > max {
                return Err(Error::Gpu(format!(
                    "the batch's {what} buffer needs {bytes} bytes; this device binds at most {max}"
                )));
            }
        }
        let groups = batch.segment_count.div_ceil(WORKGROUP_SIZE) as u64;
        if groups > limits.max_compute_workgroups_per_dimension as u64 * 65535 {
            return Err(Error::Gpu(format!(
                "{groups} workgroups exceed this device's limit"
            )));
        }
        Ok(())
    }

    /// Tessellates on the GPU and reads the vertices back.
    pub fn tessellate(&self, curves: &[Curve]) -> Result<Tessellation, Error> {
        let batch = self.prepare(curves)?;
        self.submit_checked(|enc| self.tessellator.encode(enc, &batch))?;
        let bytes = self.read_buffer(&batch.vertices, batch.vertex_count as u64 * 16)?;
        Ok(Tessellation {
            vertices: bytemuck::pod_collect_to_vec(&bytes),
            ranges: batch.ranges,
        })
    }
}
