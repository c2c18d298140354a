//! The blocking offscreen render of a scene (its picture composited by the GPU, or hairlines
//! through a camera's depth), with the style records and markers of the engine's stroke pass,
//! and the image's readback.

use super::buffers::GpuBatch;
use super::device::Gpu;
use crate::cpu;
use crate::error::Error;
use crate::layout::{Marker, StyleRecord};
use crate::scene::Curve;
use crate::style::{speed_extent, Paint};
use crate::vertex::Options;
use crate::view::ValidScene;
use glam::DVec3;

/// Format of offscreen images: PNG bytes equal the colours given in the scene.
pub const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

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
    crate::picture::markers(curves)
        .into_iter()
        .map(|m| Marker {
            position: (m.position - camera).as_vec3().to_array(),
            radius: m.radius as f32,
            color: m.color,
            ring: m.ring as f32,
            _pad: [0.0; 3],
        })
        .collect()
}

pub use crate::picture::far_to_near;

/// Depth format of 3D scenes.
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

impl Gpu {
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
        if !self.composites_on_gpu() {
            // Composited on the CPU: band by band straight into the sink, no texture at all
            // (a lost device is still an error: this is the GPU's render).
            self.wait()?;
            let picture = crate::picture::paint(scene)?;
            let stride = scene.width as u64 * 4;
            let band =
                (READBACK_BAND_BYTES / stride.max(1)).clamp(1, u64::from(scene.height)) as u32;
            let mut rows = Vec::new();
            for y in (0..scene.height).step_by(band as usize) {
                let end = (y + band).min(scene.height);
                rows.clear();
                for _ in 0..(end - y) as usize * scene.width as usize {
                    rows.extend_from_slice(&picture.background);
                }
                picture.composite_rows(y..end, &mut rows);
                unpremultiply(&mut rows);
                sink(&rows)?;
            }
            return Ok(());
        }
        let texture = self.render_target(scene)?;
        self.read_rows(&texture, sink)
    }

    /// Whether pictures are composited by the GPU: on real GPUs; on the CPU for CPU adapters
    /// (lavapipe, llvmpipe), which do it faster on the CPU itself (BENCHMARKS.md).
    /// `SPLINETESS_COMPOSITE=gpu|cpu` overrides, for measuring.
    fn composites_on_gpu(&self) -> bool {
        match std::env::var("SPLINETESS_COMPOSITE").as_deref() {
            Ok("gpu") => true,
            Ok("cpu") => false,
            _ => self.adapter.get_info().device_type != wgpu::DeviceType::Cpu,
        }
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
        self.picture_target(scene)
    }

    /// The scene drawn by [`crate::picture::paint`] and composited: by the GPU's
    /// [`super::StripRenderer`], or on the CPU and uploaded (pictures with depth, or strips
    /// beyond one storage binding).
    fn picture_target(&self, scene: &ValidScene) -> Result<wgpu::Texture, Error> {
        let picture = crate::picture::paint(scene)?;
        let size = wgpu::Extent3d {
            width: scene.width,
            height: scene.height,
            depth_or_array_layers: 1,
        };
        let texture = self.checked(|| {
            self.device.create_texture(&wgpu::TextureDescriptor {
                label: Some("target"),
                size,
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: COLOR_FORMAT,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                    | wgpu::TextureUsages::COPY_SRC
                    | wgpu::TextureUsages::COPY_DST,
                view_formats: &[],
            })
        })?;
        let binding = self.device.limits().max_storage_buffer_binding_size;
        let fits = [
            picture.strips.len() as u64 * 20,
            picture.alphas.len() as u64,
            picture.colors.len() as u64 * 4,
        ]
        .iter()
        .all(|&b| b <= binding);
        let gpu = self.composites_on_gpu();
        if gpu && fits && picture.depths.is_empty() {
            let renderer =
                super::composite::StripRenderer::new(&self.device, COLOR_FORMAT, 1, None);
            let strips = renderer.upload(&self.device, &picture)?;
            let view = texture.create_view(&Default::default());
            let [r, g, b, a] = picture.background.map(|c| f64::from(c) / 255.0);
            self.submit_checked(|enc| {
                let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some("composite"),
                    color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                        view: &view,
                        depth_slice: None,
                        resolve_target: None,
                        ops: wgpu::Operations {
                            load: wgpu::LoadOp::Clear(wgpu::Color { r, g, b, a }),
                            store: wgpu::StoreOp::Store,
                        },
                    })],
                    depth_stencil_attachment: None,
                    timestamp_writes: None,
                    occlusion_query_set: None,
                    multiview_mask: None,
                });
                renderer.draw(&mut pass, &strips);
            })?;
            return Ok(texture);
        }
        let pixels = picture.composite();
        self.queue.write_texture(
            wgpu::TexelCopyTextureInfo {
                texture: &texture,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            &pixels,
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(scene.width * 4),
                rows_per_image: Some(scene.height),
            },
            size,
        );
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
        let staging = super::resources::new_buffer(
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
