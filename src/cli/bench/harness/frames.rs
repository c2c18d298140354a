//! The frame benchmark of `splinetess bench`: an engine's frame loop of moving curves.

use super::*;

/// Image size of `bench --frames`.
pub const FRAME_SIZE: [u32; 2] = [1920, 1080];

/// `bench --frames`: an animation as an engine runs it, on `cfg.workload.curves` curves moving every
/// frame. Rows (`ms` per frame, the median of `cfg.runs` frames):
/// - `frame-host-update`: host time to move every curve in place ([`splinetess::Batch::update_curves`]
///   and [`splinetess::gpu::Tessellator::write_changed`]);
/// - `frame-host-repack`: the same by packing a new batch and [`splinetess::gpu::Tessellator::update`];
/// - `frame-lines`, `frame-strokes`, `frame-strokes-msaa4`: a whole frame at [`FRAME_SIZE`]
///   (update, compute pass, render pass, submit, wait for the GPU).
pub fn bench_frames(gpu: &Gpu, cfg: &BenchConfig) -> Result<Vec<Measurement>, Error> {
    use splinetess::gpu::{speed_ranges, style_records, COLOR_FORMAT};
    use splinetess::layout::FrameUniform;
    // Curves of about 40 × 40 units of the [0, 1000]² field (~40 px): each the benchmark's
    // random curve shrunk about its first point.
    let mut base = cfg.workload.generate()?;
    for c in base.iter_mut() {
        let p0 = c.points[0];
        c.points.iter_mut().for_each(|p| *p = p0 + (*p - p0) * 0.04);
        c.tangents.iter_mut().for_each(|t| *t *= 0.04);
    }
    // Frame k: every curve shifted along a circle of radius 5 (the caller's own work, untimed).
    let frame_curves = |k: usize, out: &mut Vec<Curve>| {
        out.clone_from(&base);
        let a = k as f64 * 0.1;
        let d = glam::DVec3::new(5.0 * a.cos(), 5.0 * a.sin(), 0.0);
        for c in out.iter_mut() {
            c.points.iter_mut().for_each(|p| *p += d);
        }
    };
    let mut batch = splinetess::Batch::new(&base, Options::default())?;
    let mut uploaded = gpu.checked(|| gpu.tessellator.upload(&gpu.device, &batch))??;
    let vertices = batch.vertex_count as usize;
    let mut moved = Vec::new();
    let mut rows = Vec::new();
    let frames = cfg.warmup + cfg.runs;
    for path in ["frame-host-update", "frame-host-repack"] {
        let mut times = Vec::new();
        for k in 0..frames {
            frame_curves(k, &mut moved);
            let t = Instant::now();
            if path == "frame-host-update" {
                let changed = batch.update_curves(0, &moved)?;
                gpu.tessellator
                    .write_changed(&gpu.queue, &mut uploaded, &batch, &changed)?;
            } else {
                let fresh = splinetess::Batch::new(&moved, Options::default())?;
                gpu.tessellator.update(&gpu.queue, &mut uploaded, &fresh)?;
            }
            if k >= cfg.warmup {
                times.push(ms(t.elapsed()));
            }
            // The end of an engine's frame (untimed): the writes are submitted, so their staging
            // memory is recycled rather than piling up over the frames.
            gpu.queue.submit([]);
            gpu.wait()?;
        }
        let mut m = finish(path.into(), cfg, vertices, median(times));
        m.device = "host time per frame".into();
        rows.push(m);
    }
    let [w, h] = FRAME_SIZE;
    let target = |samples: u32| {
        gpu.device
            .create_texture(&wgpu::TextureDescriptor {
                label: Some("bench frame"),
                size: wgpu::Extent3d {
                    width: w,
                    height: h,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: samples,
                dimension: wgpu::TextureDimension::D2,
                format: COLOR_FORMAT,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
                view_formats: &[],
            })
            .create_view(&Default::default())
    };
    let single = target(1);
    let multi = target(4);
    let speeds = speed_ranges(&base);
    let uniform = FrameUniform::orthographic([0.0, 0.0], [1000.0, 1000.0], FRAME_SIZE, true);
    let lines = gpu.renderer(COLOR_FORMAT);
    let view = lines.view_bind_group(
        &gpu.device,
        &splinetess::gpu::view_transform([0.0, 0.0], [1000.0, 1000.0]),
    )?;
    for (path, samples) in [
        ("frame-lines", 0u32),
        ("frame-strokes", 1),
        ("frame-strokes-msaa4", 4),
    ] {
        let renderer = gpu.stroke_renderer(COLOR_FORMAT, samples.max(1), None)?;
        let frame = renderer.frame(&gpu.device, &uniform)?;
        let strokes = renderer.strokes(
            &gpu.device,
            &uploaded,
            &style_records(&base, &speeds, &uploaded),
        )?;
        // Whole frames are slow on a CPU adapter: one warm-up frame and at most five measured.
        let (warmup, measured) = (1, cfg.runs.min(5));
        let mut times = Vec::new();
        for k in 0..warmup + measured {
            frame_curves(k, &mut moved);
            let t = Instant::now();
            let changed = batch.update_curves(0, &moved)?;
            gpu.tessellator
                .write_changed(&gpu.queue, &mut uploaded, &batch, &changed)?;
            gpu.submit_checked(|enc| {
                gpu.tessellator.encode(enc, &uploaded);
                let (view_target, resolve) = match samples {
                    4 => (&multi, Some(&single)),
                    _ => (&single, None),
                };
                let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some("bench frame"),
                    color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                        view: view_target,
                        depth_slice: None,
                        resolve_target: resolve,
                        ops: wgpu::Operations {
                            load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                            store: wgpu::StoreOp::Store,
                        },
                    })],
                    depth_stencil_attachment: None,
                    timestamp_writes: None,
                    occlusion_query_set: None,
                    multiview_mask: None,
                });
                if samples == 0 {
                    lines.draw(&mut pass, &uploaded, &view);
                } else {
                    renderer.draw(&mut pass, &frame, &strokes);
                }
            })?;
            if k >= warmup {
                times.push(ms(t.elapsed()));
            }
        }
        let mut m = finish(path.into(), cfg, vertices, median(times));
        m.timer = "wall".into();
        m.device = format!("{}, {w}x{h}, {:.1} frames/s", gpu.describe(), 1e3 / m.ms);
        rows.push(m);
    }
    Ok(rows)
}
