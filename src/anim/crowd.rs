//! Batched evaluation at times on the GPU (`shaders/eval.wgsl`): N (curve, time) pairs in one
//! dispatch, for crowds of objects each following its own trajectory every frame.

use crate::cpu::Evaluator;
use crate::error::{Error, SceneError};
use crate::gpu::Gpu;
use crate::layout::{EvalHeader, EvalSegment, Evaluated, Query};
use crate::lower::{coefficients, Form, Plan};
use crate::scene::{Curve, Ease, Spacing};
use bytemuck::Zeroable;

/// WGSL source of the evaluation kernel.
pub const SHADER: &str = crate::layout::shader_source!("eval.wgsl");

/// Pieces of each segment's arc-length table in the kernel.
const PIECES: usize = 16;

/// Curves uploaded for evaluation at times on the GPU.
///
/// ```no_run
/// # fn demo(gpu: &splinetess::Gpu, curves: &[splinetess::Curve]) -> Result<(), splinetess::Error> {
/// use splinetess::anim::GpuMotions;
/// use splinetess::layout::Query;
/// let motions = GpuMotions::new(gpu, curves)?;
/// let crowd: Vec<Query> = (0..10_000).map(|i| Query { curve: i % 2, t: i as f32 * 1e-3 }).collect();
/// let states = motions.evaluate(gpu, &crowd)?; // one dispatch
/// # Ok(()) }
/// ```
pub struct GpuMotions {
    pipeline: wgpu::ComputePipeline,
    headers: wgpu::Buffer,
    segments: wgpu::Buffer,
    tables: wgpu::Buffer,
    /// Each curve's origin: the kernel evaluates relative to it.
    origins: Vec<glam::DVec3>,
}

/// What the kernel reads about a batch of curves.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct EvalRecords {
    /// One per curve.
    pub headers: Vec<EvalHeader>,
    /// Every curve's segments, curve after curve.
    pub segments: Vec<EvalSegment>,
    /// Per segment, the arc length from its start to the end of each of its 16 pieces.
    pub tables: Vec<f32>,
    /// Each curve's origin ([`Plan::origin`]): segments are relative to it.
    pub origins: Vec<glam::DVec3>,
}

/// The kernel's records of `curves`: headers, segments and length tables.
pub fn eval_records(curves: &[Curve]) -> Result<EvalRecords, Error> {
    let (mut headers, mut segments, mut tables) = (Vec::new(), Vec::new(), Vec::new());
    let mut origins = Vec::with_capacity(curves.len());
    for (i, c) in curves.iter().enumerate() {
        let plan = Plan::new(c);
        let Form::Cubic { basis, stride } = &plan.form else {
            return Err(Error::Scene(SceneError::FieldNotForKind {
                curve: i,
                field: "GPU evaluation at times (use anim::Motion on the CPU)",
                kind: c.kind,
            }));
        };
        origins.push(plan.origin);
        let e = Evaluator::new(&plan);
        let arc = matches!(plan.spacing, Spacing::ArcLength(_));
        let first = segments.len() as u32;
        let mut s = 0.0;
        for seg in 0..plan.segments {
            let [start, duration] = plan.segment_time(seg);
            let a = coefficients(basis, *stride, &plan.control, seg);
            let w = [start, duration, s, 0.0];
            segments.push(EvalSegment {
                a: std::array::from_fn(|k| {
                    let v = a[k].as_vec3();
                    [v.x, v.y, v.z, w[k] as f32]
                }),
            });
            let mut acc = 0.0;
            for q in 0..PIECES {
                if arc {
                    let (lo, hi) = (q as f64 / PIECES as f64, (q + 1) as f64 / PIECES as f64);
                    acc += e.length_between(seg, lo, hi);
                }
                tables.push(acc as f32);
            }
            s += acc;
        }
        let (t0, t1) = match plan.segments {
            0 => (0.0, 0.0),
            n => {
                let [a, _] = plan.segment_time(0);
                let [b, d] = plan.segment_time(n - 1);
                (a, b + d)
            }
        };
        let flags = u32::from(plan.timing.is_some())
            | if arc { 2 } else { 0 }
            | if plan.spacing == Spacing::ArcLength(Ease::InOut) {
                4
            } else {
                0
            };
        headers.push(EvalHeader {
            first,
            segments: plan.segments as u32,
            flags,
            _pad: 0,
            t0: t0 as f32,
            t1: t1 as f32,
            length: s as f32,
            _pad2: 0.0,
        });
    }
    Ok(EvalRecords {
        headers,
        segments,
        tables,
        origins,
    })
}

impl GpuMotions {
    /// Lowers `curves` (every kind but Lagrange, which is an error: evaluate it with
    /// [`super::Motion`]) and uploads them.
    pub fn new(gpu: &Gpu, curves: &[Curve]) -> Result<GpuMotions, Error> {
        let EvalRecords {
            headers,
            segments,
            tables,
            origins,
        } = eval_records(curves)?;
        let storage = wgpu::BufferUsages::STORAGE;
        let buffer =
            |label, bytes: &[u8]| crate::gpu::buffer_with(&gpu.device, label, bytes, storage);
        let headers = buffer("eval headers", bytemuck::cast_slice(&headers))?;
        let segments = buffer("eval segments", bytemuck::cast_slice(&segments))?;
        let tables = buffer("eval tables", bytemuck::cast_slice(&tables))?;
        let pipeline = gpu.checked(|| {
            let module = gpu
                .device
                .create_shader_module(wgpu::ShaderModuleDescriptor {
                    label: Some("eval.wgsl"),
                    source: wgpu::ShaderSource::Wgsl(SHADER.into()),
                });
            gpu.device
                .create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                    label: Some("eval_at"),
                    layout: None,
                    module: &module,
                    entry_point: Some("eval_at"),
                    compilation_options: Default::default(),
                    cache: None,
                })
        })?;
        Ok(GpuMotions {
            pipeline,
            headers,
            segments,
            tables,
            origins,
        })
    }

    /// Records the evaluation into the caller's encoder, for engines that keep the answers on
    /// the GPU (to draw instances from them, say): `queries` holds [`Query`]s and `answers` room
    /// for as many [`Evaluated`]s (both `STORAGE`). Nothing blocks, nothing is created but a bind
    /// group. Positions in `answers` are
    /// relative to each curve's origin ([`GpuMotions::origin`]); [`GpuMotions::evaluate`] adds
    /// it back.
    pub fn encode(
        &self,
        device: &wgpu::Device,
        encoder: &mut wgpu::CommandEncoder,
        queries: &wgpu::Buffer,
        answers: &wgpu::Buffer,
    ) {
        // Padding past the last query is answered as queries of zeros, answers past the
        // buffer's end are not written.
        let n = queries.size() / std::mem::size_of::<Query>() as u64;
        if n == 0 || self.origins.is_empty() {
            return;
        }
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("eval"),
            layout: &self.pipeline.get_bind_group_layout(0),
            entries: &[
                (0, &self.headers),
                (1, &self.segments),
                (2, &self.tables),
                (3, queries),
                (4, answers),
            ]
            .map(|(binding, b)| wgpu::BindGroupEntry {
                binding,
                resource: b.as_entire_binding(),
            }),
        });
        // 64 invocations a workgroup, rows of at most 65535 workgroups.
        let groups = n.div_ceil(64) as u32;
        let (x, y) = (groups.min(65535), groups.div_ceil(65535));
        let mut pass = encoder.begin_compute_pass(&Default::default());
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &bind_group, &[]);
        pass.dispatch_workgroups(x, y, 1);
    }

    /// The origin of curve `i` (its answers' positions from [`GpuMotions::encode`] are relative
    /// to it).
    pub fn origin(&self, i: usize) -> glam::DVec3 {
        self.origins.get(i).copied().unwrap_or_default()
    }

    /// Evaluates every query in one dispatch and reads the answers back, in query order.
    /// A query naming no curve gets zeros.
    pub fn evaluate(&self, gpu: &Gpu, queries: &[Query]) -> Result<Vec<Evaluated>, Error> {
        if queries.is_empty() || self.origins.is_empty() {
            return Ok(vec![Evaluated::zeroed(); queries.len()]);
        }
        let device = &gpu.device;
        let input = crate::gpu::buffer_with(
            device,
            "eval queries",
            bytemuck::cast_slice(queries),
            wgpu::BufferUsages::STORAGE,
        )?;
        let size = (queries.len() * std::mem::size_of::<Evaluated>()) as u64;
        let output = crate::gpu::new_buffer(
            device,
            &wgpu::BufferDescriptor {
                label: Some("eval answers"),
                size,
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            },
        );
        gpu.submit_checked(|enc| self.encode(device, enc, &input, &output))?;
        let bytes = gpu.read_buffer(&output, size)?;
        let mut out: Vec<Evaluated> = bytemuck::pod_collect_to_vec(&bytes);
        // Positions back in scene coordinates: origin + offset, added in f64.
        for (o, q) in out.iter_mut().zip(queries) {
            if let Some(origin) = self.origins.get(q.curve as usize) {
                let p = glam::Vec4::from(o.position).truncate().as_dvec3() + *origin;
                o.position = p.as_vec3().extend(0.0).into();
            }
        }
        Ok(out)
    }
}
