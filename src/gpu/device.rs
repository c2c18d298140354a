//! The headless device ([`Gpu`]): its adapter, queue and pipelines (made once each), error
//! scopes that turn wgpu's failures into errors, and blocking readback of buffers.

use super::buffers::GpuBatch;
use super::lines::LineRenderer;
use super::resources::{binding_limits, cached, checked, new_buffer};
use super::stroke::StrokeRenderer;
use super::tessellate::Tessellator;
use crate::error::Error;

/// Features an engine asks for in `request_device` for both the [`Tessellator`] and the
/// [`StrokeRenderer`] (each is optional: without them the library takes a slower path).
///
/// ```no_run
/// # fn demo(adapter: &splinetess::wgpu::Adapter) {
/// use splinetess::gpu;
/// let descriptor = splinetess::wgpu::DeviceDescriptor {
///     required_features: gpu::required_features(adapter),
///     required_limits: gpu::required_limits(adapter),
///     ..Default::default()
/// };
/// let caps = adapter.get_downlevel_capabilities();
/// assert!(caps.flags.contains(gpu::required_downlevel_flags(4)));
/// let (device, queue) = pollster::block_on(adapter.request_device(&descriptor)).unwrap();
/// # }
/// ```
pub fn required_features(adapter: &wgpu::Adapter) -> wgpu::Features {
    Tessellator::required_features(adapter) | StrokeRenderer::required_features(adapter)
}

/// Limits an engine asks for in `request_device` (the tessellator and the stroke pipelines ask
/// for the same); devices below them get [`Error::DeviceLacks`] from
/// [`Tessellator::new`] and [`StrokeRenderer::new`].
pub fn required_limits(adapter: &wgpu::Adapter) -> wgpu::Limits {
    binding_limits(adapter)
}

/// Downlevel capabilities the adapter must have for tessellation and strokes with
/// `sample_count` samples per pixel.
pub fn required_downlevel_flags(sample_count: u32) -> wgpu::DownlevelFlags {
    Tessellator::required_downlevel_flags() | StrokeRenderer::required_downlevel_flags(sample_count)
}

/// Backends that [`Gpu::new`] may pick, from `SPLINETESS_BACKEND` (`vulkan`, `gl`) or both.
fn requested_backends() -> Result<Vec<wgpu::Backends>, Error> {
    // Any case: `Vulkan` and `GL` as the adapter line spells them.
    let asked = std::env::var("SPLINETESS_BACKEND")
        .ok()
        .map(|v| v.to_ascii_lowercase());
    match asked.as_deref() {
        None | Some("") | Some("auto") => Ok(vec![wgpu::Backends::VULKAN, wgpu::Backends::GL]),
        Some("vulkan") => Ok(vec![wgpu::Backends::VULKAN]),
        Some("gl") => Ok(vec![wgpu::Backends::GL]),
        Some(_) => Err(Error::Usage(format!(
            "SPLINETESS_BACKEND={}: expected vulkan, gl or auto (any case)",
            crate::display::quoted(&std::env::var("SPLINETESS_BACKEND").unwrap_or_default())
        ))),
    }
}

fn backend_name(b: wgpu::Backends) -> &'static str {
    if b == wgpu::Backends::VULKAN {
        "Vulkan"
    } else {
        "GL"
    }
}

type StrokeKey = (wgpu::TextureFormat, u32, Option<wgpu::TextureFormat>);

/// A headless device with the library's pipelines.
///
/// ```no_run
/// let scene = splinetess::Scene::from_json(&std::fs::read_to_string("scene.json")?)?.validate()?;
/// let gpu = splinetess::Gpu::new()?; // Vulkan (lavapipe will do), else GL
/// gpu.render(&scene)?.save("out.png")?;
/// let vertices = gpu.tessellate(&scene.curves)?;
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub struct Gpu {
    /// The adapter the device came from.
    pub adapter: wgpu::Adapter,
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// The compute pipeline.
    pub tessellator: Tessellator,
    renderers: std::sync::Mutex<Vec<(wgpu::TextureFormat, std::sync::Arc<LineRenderer>)>>,
    strokes: std::sync::Mutex<Vec<(StrokeKey, std::sync::Arc<StrokeRenderer>)>>,
    /// The last [`Gpu::tessellate_into`]'s batches, reused by the next call of the same shape.
    /// [`Gpu::tessellate_into`]'s packed batches and their GPU buffers, for its next call.
    pub(super) kept: std::sync::Mutex<(Vec<crate::batch::Batch>, Vec<GpuBatch>)>,
    /// The first error that escaped every error scope, or the device-lost message: reported by
    /// the next call instead of a panic in wgpu's default handler.
    failure: std::sync::Arc<std::sync::Mutex<Option<String>>>,
}

impl Gpu {
    /// Opens a headless adapter: Vulkan first (lavapipe on CPU-only machines), then GL (llvmpipe
    /// through EGL). `SPLINETESS_BACKEND=vulkan|gl` forces one.
    pub fn new() -> Result<Gpu, Error> {
        Gpu::with_backends(&requested_backends()?)
    }

    /// Opens the first headless adapter found on `backends`, tried in order.
    pub fn with_backends(backends: &[wgpu::Backends]) -> Result<Gpu, Error> {
        let mut tried = Vec::new();
        for &backends in backends {
            let instance = wgpu::Instance::new(wgpu::InstanceDescriptor {
                backends,
                ..wgpu::InstanceDescriptor::new_without_display_handle()
            });
            let adapter =
                pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
                    power_preference: wgpu::PowerPreference::HighPerformance,
                    ..Default::default()
                }));
            match adapter {
                Ok(adapter) => return Gpu::from_adapter(adapter),
                Err(e) => tried.push(format!("{}: {e}", backend_name(backends))),
            }
        }
        Err(Error::NoAdapter {
            tried: tried.join("; "),
        })
    }

    /// Requests a device from `adapter` with the adapter's own limits.
    pub fn from_adapter(adapter: wgpu::Adapter) -> Result<Gpu, Error> {
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("splinetess"),
            // Timestamps let `bench` time the compute pass itself; on a CPU adapter (lavapipe),
            // whose buffers are host memory, mappable output buffers are read back in place
            // instead of through a staging copy.
            required_features: required_features(&adapter)
                | adapter.features() & wgpu::Features::TIMESTAMP_QUERY,
            required_limits: adapter.limits(),
            ..Default::default()
        }))
        .map_err(|e| Error::Gpu(format!("device request failed: {e}")))?;
        let failure: std::sync::Arc<std::sync::Mutex<Option<String>>> = Default::default();
        let record = |failure: &std::sync::Arc<std::sync::Mutex<Option<String>>>, msg: String| {
            let mut f = failure
                .lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner);
            f.get_or_insert(msg);
        };
        let f = failure.clone();
        device.on_uncaptured_error(std::sync::Arc::new(move |e| record(&f, e.to_string())));
        let f = failure.clone();
        device.set_device_lost_callback(move |reason, msg| {
            record(&f, format!("device lost ({reason:?}): {msg}"))
        });
        let tessellator = Tessellator::new(&device)?;
        Ok(Gpu {
            adapter,
            device,
            queue,
            tessellator,
            renderers: Default::default(),
            strokes: Default::default(),
            kept: Default::default(),
            failure,
        })
    }

    /// The error that escaped the error scopes or the device loss, if any.
    fn failed(&self) -> Result<(), Error> {
        let f = self
            .failure
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        match f.as_ref() {
            Some(msg) => Err(Error::Gpu(msg.clone())),
            None => Ok(()),
        }
    }

    /// One line naming the adapter and backend.
    pub fn describe(&self) -> String {
        let i = self.adapter.get_info();
        format!("{} ({:?}, {:?})", i.name, i.backend, i.device_type)
    }

    /// The stroke renderer for a colour format, sample count and depth format, created once.
    pub fn stroke_renderer(
        &self,
        format: wgpu::TextureFormat,
        samples: u32,
        depth: Option<wgpu::TextureFormat>,
    ) -> Result<std::sync::Arc<StrokeRenderer>, Error> {
        self.failed()?;
        cached(&self.strokes, (format, samples, depth), || {
            StrokeRenderer::new(&self.device, format, samples, depth)
        })
    }

    /// The hairline renderer for `format`, created once.
    pub fn renderer(&self, format: wgpu::TextureFormat) -> std::sync::Arc<LineRenderer> {
        let made = cached(&self.renderers, format, || {
            Ok::<_, std::convert::Infallible>(LineRenderer::new(&self.device, format))
        });
        match made {
            Ok(r) => r,
            Err(never) => match never {},
        }
    }

    /// Runs `record` in an error scope that catches validation and out-of-memory errors, submits
    /// its commands and waits for them.
    pub fn submit_checked(
        &self,
        record: impl FnOnce(&mut wgpu::CommandEncoder),
    ) -> Result<(), Error> {
        self.checked(|| {
            let mut encoder = self
                .device
                .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
            record(&mut encoder);
            self.queue.submit([encoder.finish()]);
        })?;
        self.wait()
    }

    /// Runs `f` (which creates GPU objects) in error scopes for validation and out-of-memory
    /// errors, returning the first as an error.
    pub fn checked<T>(&self, f: impl FnOnce() -> T) -> Result<T, Error> {
        self.failed()?;
        checked(&self.device, f)
    }

    /// Blocks until the queue is idle.
    pub fn wait(&self) -> Result<(), Error> {
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map(|_| ())
            .map_err(|e| Error::Gpu(format!("waiting for the GPU: {e}")))?;
        self.failed()
    }

    /// Copies `size` bytes of `buffer` (which needs `COPY_SRC`, or `MAP_READ`) back to the CPU.
    pub fn read_buffer(&self, buffer: &wgpu::Buffer, size: u64) -> Result<Vec<u8>, Error> {
        self.read_with(buffer, size, <[u8]>::to_vec)
    }

    /// Hands the first `size` bytes of `buffer` to `f`: from a mapping of the buffer itself when
    /// it has `MAP_READ` (on CPU adapters, [`Tessellator`]'s outputs do), else from a staging
    /// copy (`buffer` needs `COPY_SRC`).
    pub fn read_with<R>(
        &self,
        buffer: &wgpu::Buffer,
        size: u64,
        f: impl FnOnce(&[u8]) -> R,
    ) -> Result<R, Error> {
        if size == 0 {
            return Ok(f(&[]));
        }
        if size > buffer.size() {
            return Err(Error::Gpu(format!(
                "reading {size} bytes of a buffer of {}",
                buffer.size()
            )));
        }
        if buffer.usage().contains(wgpu::BufferUsages::MAP_READ) {
            return self.mapped(buffer, size, f);
        }
        let staging = new_buffer(
            &self.device,
            &wgpu::BufferDescriptor {
                label: Some("readback"),
                size,
                usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
                mapped_at_creation: false,
            },
        );
        self.submit_checked(|enc| enc.copy_buffer_to_buffer(buffer, 0, &staging, 0, size))?;
        self.mapped(&staging, size, f)
    }

    /// Maps a `MAP_READ` buffer and copies its contents out.
    pub fn map_read(&self, staging: &wgpu::Buffer) -> Result<Vec<u8>, Error> {
        self.mapped(staging, staging.size(), <[u8]>::to_vec)
    }

    /// Maps `..size` of a `MAP_READ` buffer, runs `f` on it, unmaps.
    fn mapped<R>(
        &self,
        buffer: &wgpu::Buffer,
        size: u64,
        f: impl FnOnce(&[u8]) -> R,
    ) -> Result<R, Error> {
        let (tx, rx) = std::sync::mpsc::channel();
        buffer.map_async(wgpu::MapMode::Read, ..size, move |r| {
            let _ = tx.send(r);
        });
        self.wait()?;
        rx.recv()
            .map_err(|_| Error::Gpu("buffer map callback never ran".into()))?
            .map_err(|e| Error::Gpu(format!("mapping a readback buffer: {e}")))?;
        let out = {
            let view = buffer
                .get_mapped_range(..size)
                .map_err(|e| Error::Gpu(format!("reading a mapped buffer: {e}")))?;
            f(&view)
        };
        buffer.unmap();
        Ok(out)
    }
}
