//! The compute pass: one invocation per segment evaluates `[1 u u² u³]·B·G` into the vertex
//! buffer.

use crate::batch::Batch;
use crate::error::Error;

/// WGSL source of the compute stage.
pub const SHADER: &str = crate::layout::shader_source!("tessellate.wgsl");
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
    pub(super) module: wgpu::ShaderModule,
    pub(super) pipeline_layout: wgpu::PipelineLayout,
    pub(super) layout: wgpu::BindGroupLayout,
    pub(super) variants: std::sync::Mutex<Vec<(Variant, std::sync::Arc<Pipelines>)>>,
    pub(super) max_groups: u32,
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
pub(super) struct Pipelines {
    pub(super) variant: Variant,
    pub(super) lengths: Option<[wgpu::ComputePipeline; 3]>,
    pub(super) scan: Option<[wgpu::ComputePipeline; 4]>,
    pub(super) tessellate: wgpu::ComputePipeline,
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
        super::resources::binding_limits(adapter)
    }

    /// Downlevel capabilities the adapter must have: compute shaders.
    pub fn required_downlevel_flags() -> wgpu::DownlevelFlags {
        wgpu::DownlevelFlags::COMPUTE_SHADERS
    }

    /// The limits of `device` below what the compute passes need, as a typed error.
    fn check_device(device: &wgpu::Device) -> Result<(), Error> {
        let have = device.limits();
        super::resources::check_limits(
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
        super::resources::checked(device, || Tessellator::build(device))
    }

    fn build(device: &wgpu::Device) -> Tessellator {
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("tessellate.wgsl"),
            source: wgpu::ShaderSource::Wgsl(SHADER.into()),
        });
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("tessellate"),
            entries: &[
                super::resources::uniform_entry(0, wgpu::ShaderStages::COMPUTE),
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
    pub(super) fn pipelines(
        &self,
        device: &wgpu::Device,
        variant: Variant,
    ) -> std::sync::Arc<Pipelines> {
        let made = super::resources::cached(&self.variants, variant, || {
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
}

impl Tessellator {
    /// Workgroup grid covering `items` invocations (2D beyond one dimension's limit).
    pub fn grid(&self, items: u32) -> (u32, u32) {
        let groups = items.div_ceil(WORKGROUP_SIZE);
        let x = groups.min(self.max_groups).max(1);
        (x, groups.div_ceil(x))
    }
}
