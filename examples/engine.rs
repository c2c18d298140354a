//! An engine that owns its device: on a `Bgra8UnormSrgb` target (the usual swapchain format)
//! with MSAA 4 and a `Depth24Plus` buffer, it draws its own triangle and splinetess's curves
//! (wide, anti-aliased strokes) in one render pass, animating the curves' control points for a
//! few frames with in-place updates, and saves the last frame as `engine.png`.
//! `tests/it/gpu/engine_example.rs` runs the same code. It names no wgpu version of its own:
//! `splinetess::wgpu`.

use splinetess::gpu::{speed_ranges, style_records, StrokeRenderer, Tessellator};

use splinetess::layout::FrameUniform;
use splinetess::style::Paint;
use splinetess::wgpu;
use splinetess::{Batch, Curve, Ends, KindName};

const WIDTH: u32 = 320;
const HEIGHT: u32 = 200;
const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Bgra8UnormSrgb;
const SAMPLES: u32 = 4;
const DEPTH: wgpu::TextureFormat = wgpu::TextureFormat::Depth24Plus;

/// The animated curves at `frame`: the same curves, with moving control points.
pub fn curves(frame: u32) -> Vec<Curve> {
    let t = frame as f64 * 0.3;
    (0..3)
        .map(|i| {
            let pts = (0..6)
                .map(|k| {
                    let x = k as f64 * 2.0;
                    let y = i as f64 * 3.0 + (x * 0.8 + t + i as f64).sin();
                    glam::DVec3::new(x, y, 0.0)
                })
                .collect();
            let mut c = Curve::new(KindName::CatmullRom, Ends::Extend, pts, vec![]);
            c.color = [
                [1.0, 0.53, 0.0, 1.0],
                [0.26, 0.65, 0.96, 1.0],
                [0.4, 0.73, 0.42, 1.0],
            ][i];
            c.style.width = 5.0;
            if i == 2 {
                c.style.paint = Paint::Gradient {
                    from: c.color,
                    to: [1.0, 1.0, 1.0, 0.3],
                };
            }
            c
        })
        .collect()
}

/// What a frame loop reports: the image of the last frame, whether the vertex buffer was the
/// same buffer in every frame, and the device's live buffers after each frame.
pub struct Frames {
    /// The last frame.
    pub image: image::RgbaImage,
    /// The batch's vertex buffer never changed.
    pub same_buffers: bool,
    /// Buffers alive on the device after each frame (wgpu's internal counters).
    pub live_buffers: Vec<isize>,
    /// Buffers splinetess created during each frame.
    pub created: Vec<u64>,
    /// The last frame's vertices, read back.
    pub vertices: Vec<splinetess::Vertex>,
}

/// Renders `frames` frames on the caller's device.
pub fn run(device: &wgpu::Device, queue: &wgpu::Queue, frames: u32) -> Frames {
    // The engine's own pipeline: one triangle.
    let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("engine"),
        source: wgpu::ShaderSource::Wgsl(
            "@vertex fn vs(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
                 let p = array(vec2(-0.9, -0.9), vec2(0.9, -0.9), vec2(0.0, 0.9));
                 return vec4(p[i], 0.5, 1.0);
             }
             @fragment fn fs() -> @location(0) vec4<f32> { return vec4(0.15, 0.15, 0.3, 1.0); }"
                .into(),
        ),
    });
    let triangle = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("triangle"),
        layout: None,
        vertex: wgpu::VertexState {
            module: &shader,
            entry_point: Some("vs"),
            compilation_options: Default::default(),
            buffers: &[],
        },
        primitive: Default::default(),
        depth_stencil: Some(wgpu::DepthStencilState {
            format: DEPTH,
            depth_write_enabled: Some(true),
            depth_compare: Some(wgpu::CompareFunction::Less),
            stencil: Default::default(),
            bias: Default::default(),
        }),
        multisample: wgpu::MultisampleState {
            count: SAMPLES,
            ..Default::default()
        },
        fragment: Some(wgpu::FragmentState {
            module: &shader,
            entry_point: Some("fs"),
            compilation_options: Default::default(),
            targets: &[Some(FORMAT.into())],
        }),
        multiview_mask: None,
        cache: None,
    });
    let target = device.create_texture(&wgpu::TextureDescriptor {
        label: Some("engine target"),
        size: wgpu::Extent3d {
            width: WIDTH,
            height: HEIGHT,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: FORMAT,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    });
    let view = target.create_view(&Default::default());
    let attachment = |label, format| {
        device
            .create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: target.size(),
                mip_level_count: 1,
                sample_count: SAMPLES,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
                view_formats: &[],
            })
            .create_view(&Default::default())
    };
    let multisampled = attachment("engine target, 4 samples", FORMAT);
    let depth = attachment("engine depth", DEPTH);

    // splinetess on the engine's device: pipelines once, buffers once.
    let tessellator = Tessellator::new(device).expect("tessellator");
    let renderer =
        StrokeRenderer::new(device, FORMAT, SAMPLES, Some(DEPTH)).expect("stroke pipelines");
    let camera = renderer
        .frame(
            device,
            &FrameUniform::orthographic([-1.0, -2.0], [11.0, 9.0], [WIDTH, HEIGHT], true),
        )
        .expect("frame uniform");
    let first = curves(0);
    // The packed batch stays on the host: each frame rewrites its curves in place.
    let mut packed = Batch::new(&first, Default::default()).expect("batch");
    let mut batch = tessellator.upload(device, &packed).expect("upload");
    let speeds = speed_ranges(&first);
    let mut strokes = renderer
        .strokes(device, &batch, &style_records(&first, &speeds, &batch))
        .expect("strokes");
    let first_buffer = batch.vertices.clone();
    let mut same_buffers = true;
    let mut live_buffers = Vec::new();
    let mut created = Vec::new();

    for frame in 0..frames {
        // Each frame: new control points and styles, written in place.
        let before = splinetess::gpu::buffers_created();
        let now = curves(frame);
        // Only the moved curves' control values are repacked and written (no allocation for
        // matrix kinds such as these Catmull-Rom curves).
        let changed = packed.update_curves(0, &now).expect("same shape");
        tessellator
            .write_changed(queue, &mut batch, &packed, &changed)
            .expect("same batch");
        strokes
            .update(queue, &style_records(&now, &speeds, &batch))
            .expect("same curves");
        same_buffers &= batch.vertices == first_buffer;
        let mut encoder = device.create_command_encoder(&Default::default());
        tessellator.encode(&mut encoder, &batch);
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("frame"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &multisampled,
                    depth_slice: None,
                    resolve_target: Some(&view),
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color {
                            r: 0.06,
                            g: 0.06,
                            b: 0.09,
                            a: 1.0,
                        }),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &depth,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        store: wgpu::StoreOp::Discard,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(&triangle);
            pass.draw(0..3, 0..1);
            renderer.draw(&mut pass, &camera, &strokes);
        }
        queue.submit([encoder.finish()]);
        // Only to count buffers: an engine would present here instead of waiting.
        device
            .poll(wgpu::PollType::wait_indefinitely())
            .expect("poll");
        live_buffers.push(device.get_internal_counters().hal.buffers.read());
        created.push(splinetess::gpu::buffers_created() - before);
    }

    // The engine's own readback of the last frame and of the vertices.
    let padded = (WIDTH * 4).div_ceil(256) * 256;
    let pixels = device.create_buffer(&wgpu::BufferDescriptor {
        label: None,
        size: (padded * HEIGHT) as u64,
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    let bytes = batch.vertex_count as u64 * 16;
    let verts = device.create_buffer(&wgpu::BufferDescriptor {
        label: None,
        size: bytes,
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    let mut encoder = device.create_command_encoder(&Default::default());
    encoder.copy_texture_to_buffer(
        target.as_image_copy(),
        wgpu::TexelCopyBufferInfo {
            buffer: &pixels,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(padded),
                rows_per_image: None,
            },
        },
        target.size(),
    );
    encoder.copy_buffer_to_buffer(&batch.vertices, 0, &verts, 0, bytes);
    queue.submit([encoder.finish()]);
    pixels.map_async(wgpu::MapMode::Read, .., |_| {});
    verts.map_async(wgpu::MapMode::Read, .., |_| {});
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .expect("poll");
    let data = pixels.get_mapped_range(..).expect("mapped");
    let mut rgba = Vec::with_capacity((WIDTH * HEIGHT * 4) as usize);
    // BGRA to RGBA; the bytes are sRGB-encoded, as a PNG's.
    for row in data.chunks(padded as usize) {
        for p in row[..(WIDTH * 4) as usize].chunks(4) {
            rgba.extend_from_slice(&[p[2], p[1], p[0], p[3]]);
        }
    }
    let vertices = bytemuck::pod_collect_to_vec(&verts.get_mapped_range(..).expect("mapped"));
    Frames {
        image: image::RgbaImage::from_raw(WIDTH, HEIGHT, rgba).expect("size"),
        same_buffers,
        live_buffers,
        created,
        vertices,
    }
}

#[allow(dead_code)]
fn main() {
    // The engine's own instance, adapter and device, asking for what splinetess needs.
    let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle());
    let adapter = pollster::block_on(instance.request_adapter(&Default::default()))
        .expect("a GPU adapter (lavapipe will do)");
    let caps = adapter.get_downlevel_capabilities();
    let needed = splinetess::gpu::required_downlevel_flags(SAMPLES);
    assert!(caps.flags.contains(needed), "the adapter lacks {needed:?}");
    let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
        label: Some("engine"),
        required_features: splinetess::gpu::required_features(&adapter),
        required_limits: splinetess::gpu::required_limits(&adapter),
        ..Default::default()
    }))
    .expect("device");
    let frames = run(&device, &queue, 10);
    frames.image.save("engine.png").expect("write engine.png");
    println!(
        "wrote engine.png (10 frames, vertex buffer reused: {})",
        frames.same_buffers
    );
}
