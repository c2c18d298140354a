//! The engine example, run as a test so it cannot rot: one render pass with the engine's own
//! triangle and the curves, in-place updates for every frame, no new buffers (wgpu's counters
//! are process-wide: the test runs alone in a process of its own, [`common::alone`]).

use crate::common;

#[path = "../../../examples/engine.rs"]
mod engine;

#[test]
fn the_engine_example_draws_its_geometry_and_the_curves() {
    if !common::alone(
        module_path!(),
        "the_engine_example_draws_its_geometry_and_the_curves",
    ) {
        return;
    }
    let Some(gpu) = common::gpu() else { return };
    let frames = engine::run(&gpu.device, &gpu.queue, 5);
    assert!(frames.same_buffers, "a frame allocated a new vertex buffer");
    // No frame after the first creates a buffer (wgpu's counters of live buffers).
    let live = &frames.live_buffers;
    assert!(live[0] > 0, "counters off? {live:?}");
    assert!(live.iter().all(|&n| n == live[0]), "{live:?}");
    // Nor one that is dropped again within the frame. (The counter is process-wide: this test
    // runs alone in a process of its own, so no other test creates buffers meanwhile.)
    assert!(
        frames.created.iter().all(|&n| n == 0),
        "{:?}",
        frames.created
    );
    // The last frame's vertices are the reference tessellation of frame 4's control points.
    let reference = splinetess::cpu::tessellate(&engine::curves(4));
    assert_eq!(frames.vertices.len(), reference.vertices.len());
    for (g, c) in frames.vertices.iter().zip(&reference.vertices) {
        let d = (glam::Vec3::from(g.position) - glam::Vec3::from(c.position)).length();
        assert!(d < 1e-4, "{g:?} vs {c:?}");
    }
    // The triangle's colour and the curves' colours are both in the picture.
    let img = &frames.image;
    // Colours within one step of rounding of the unorm conversion.
    let count = |c: [u8; 3]| {
        img.pixels()
            .filter(|p| p.0[..3].iter().zip(c).all(|(a, b)| a.abs_diff(b) <= 1))
            .count()
    };
    // The triangle writes linear (0.15, 0.15, 0.3), stored sRGB-encoded; the curve's sRGB
    // colour (1, 0.53, 0) comes out as its own bytes on the sRGB target.
    assert!(count([108, 108, 149]) > 10_000, "triangle missing");
    assert!(count([255, 135, 0]) > 100, "orange curve missing");

    // Without INDIRECT_FIRST_INSTANCE the strokes are drawn one draw per curve: same picture.
    let (device, queue) = pollster::block_on(gpu.adapter.request_device(&Default::default()))
        .expect("a second device without optional features");
    assert!(!device
        .features()
        .contains(wgpu::Features::INDIRECT_FIRST_INSTANCE));
    let direct = engine::run(&device, &queue, 5);
    assert!(
        direct.image == frames.image,
        "direct draws and multi_draw_indirect differ"
    );

    // An update of another shape is an error, not a reallocation.
    let batch = splinetess::Batch::new(&engine::curves(0), Default::default()).unwrap();
    let mut uploaded = gpu.tessellator.upload(&gpu.device, &batch).unwrap();
    let fewer = splinetess::Batch::new(&engine::curves(0)[..2], Default::default()).unwrap();
    let e = gpu
        .tessellator
        .update(&gpu.queue, &mut uploaded, &fewer)
        .unwrap_err();
    assert!(e.to_string().contains("same shape"), "{e}");
}
