//! What every pipeline of the GPU side makes its resources with: buffers (counted), uniform
//! layouts, the limits both pipelines ask for, error scopes around creation and the cache of
//! pipelines made once per key. It imports no other GPU file, so all of them can import it.

use crate::error::Error;

/// WebGPU's default limits with the adapter's own storage-binding and buffer sizes, so that large
/// batches fit in one binding: what both pipelines ask for.
pub(crate) fn binding_limits(adapter: &wgpu::Adapter) -> wgpu::Limits {
    let have = adapter.limits();
    wgpu::Limits {
        max_storage_buffer_binding_size: have.max_storage_buffer_binding_size,
        max_buffer_size: have.max_buffer_size,
        ..wgpu::Limits::default()
    }
}

/// The first of `limits` (name, needed, the device's) that the device does not meet, as
/// [`Error::DeviceLacks`] for `needed_by`.
pub(super) fn check_limits(
    limits: &[(&str, u32, u32)],
    needed_by: &'static str,
) -> Result<(), Error> {
    match limits.iter().find(|(_, need, got)| got < need) {
        Some((name, need, got)) => Err(Error::DeviceLacks {
            missing: format!("the limit {name} ≥ {need} (it has {got})"),
            needed_by,
        }),
        None => Ok(()),
    }
}

static BUFFERS_CREATED: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

/// Buffers the library has created so far, on any device (a frame loop that only updates
/// batches in place leaves it unchanged).
pub fn buffers_created() -> u64 {
    BUFFERS_CREATED.load(std::sync::atomic::Ordering::Relaxed)
}

/// `device.create_buffer`, counted by [`buffers_created`].
pub(crate) fn new_buffer(device: &wgpu::Device, desc: &wgpu::BufferDescriptor<'_>) -> wgpu::Buffer {
    BUFFERS_CREATED.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    device.create_buffer(desc)
}

/// A buffer filled with `contents` at creation, at least 64 bytes (wgpu rejects zero-sized
/// bindings, so an empty batch still binds) and rounded up to 4. Unlike wgpu's
/// `create_buffer_init`, a lost or failed device gives an error instead of a panic.
pub fn buffer_with(
    device: &wgpu::Device,
    label: &str,
    contents: &[u8],
    usage: wgpu::BufferUsages,
) -> Result<wgpu::Buffer, Error> {
    let size = (contents.len() as u64).div_ceil(4).max(16) * 4;
    let buffer = new_buffer(
        device,
        &wgpu::BufferDescriptor {
            label: Some(label),
            size,
            usage,
            mapped_at_creation: true,
        },
    );
    {
        let mut view = buffer
            .get_mapped_range_mut(..)
            .map_err(|e| Error::Gpu(format!("filling buffer {label}: {e}")))?;
        view.slice(..contents.len()).copy_from_slice(contents);
    }
    buffer.unmap();
    Ok(buffer)
}

/// Runs `f` on `device` in error scopes for validation and out-of-memory errors.
pub(super) fn checked<T>(device: &wgpu::Device, f: impl FnOnce() -> T) -> Result<T, Error> {
    let oom = device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
    let validation = device.push_error_scope(wgpu::ErrorFilter::Validation);
    let out = f();
    let v = pollster::block_on(validation.pop());
    let o = pollster::block_on(oom.pop());
    match v.or(o) {
        Some(e) => Err(Error::Gpu(e.to_string())),
        None => Ok(out),
    }
}

/// The entry of `cache` for `key`, made on first use (a failure is not cached).
pub(super) fn cached<K: PartialEq, R, E>(
    cache: &std::sync::Mutex<Vec<(K, std::sync::Arc<R>)>>,
    key: K,
    make: impl FnOnce() -> Result<R, E>,
) -> Result<std::sync::Arc<R>, E> {
    let mut cache = cache
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    if let Some((_, r)) = cache.iter().find(|(k, _)| *k == key) {
        return Ok(r.clone());
    }
    let r = std::sync::Arc::new(make()?);
    cache.push((key, r.clone()));
    Ok(r)
}

/// A uniform buffer at `binding`, visible to `visibility`.
pub(crate) fn uniform_entry(
    binding: u32,
    visibility: wgpu::ShaderStages,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

/// Layout of one uniform buffer at binding 0, visible to `visibility`.
pub(crate) fn uniform_layout(
    device: &wgpu::Device,
    label: &str,
    visibility: wgpu::ShaderStages,
) -> wgpu::BindGroupLayout {
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some(label),
        entries: &[uniform_entry(0, visibility)],
    })
}
