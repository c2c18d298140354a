//! Device requirements: what `StrokeRenderer::required_*` ask for is enough, and a device
//! without it gets a typed error. Each test runs alone in a process of its own
//! ([`common::alone`]): on the GL backend, devices created beside other tests' rendering
//! disturb them.

use crate::common;

#[test]
fn device_requirements_are_stated_and_checked() {
    if !common::alone(module_path!(), "device_requirements_are_stated_and_checked") {
        return;
    }
    use splinetess::gpu::StrokeRenderer;
    let Some(gpu) = common::gpu() else { return };
    let adapter = &gpu.adapter;
    let request = |limits: wgpu::Limits| {
        common::request_device(adapter, StrokeRenderer::required_features(adapter), limits)
    };
    // What the functions ask for is enough, with and without multisampling.
    let flags = adapter.get_downlevel_capabilities().flags;
    assert!(flags.contains(StrokeRenderer::required_downlevel_flags(4)));
    assert!(StrokeRenderer::required_downlevel_flags(4)
        .contains(wgpu::DownlevelFlags::MULTISAMPLED_SHADING));
    let (device, _queue) = request(StrokeRenderer::required_limits(adapter));
    let format = wgpu::TextureFormat::Rgba8Unorm;
    StrokeRenderer::new(&device, format, 1, None).unwrap();
    StrokeRenderer::new(&device, format, 4, None).unwrap();
    // A device with too few storage buffers per stage: a typed error that names the limit.
    let (small, _queue) = request(wgpu::Limits {
        max_storage_buffers_per_shader_stage: 2,
        ..StrokeRenderer::required_limits(adapter)
    });
    match StrokeRenderer::new(&small, format, 1, None) {
        Err(splinetess::Error::DeviceLacks { missing, .. }) => {
            assert!(
                missing.contains("max_storage_buffers_per_shader_stage ≥ 4"),
                "{missing}"
            )
        }
        other => panic!("{:?}", other.err()),
    }
}

#[test]
fn the_tessellator_states_and_checks_its_requirements_too() {
    if !common::alone(
        module_path!(),
        "the_tessellator_states_and_checks_its_requirements_too",
    ) {
        return;
    }
    use splinetess::gpu::{self, Tessellator};
    let Some(gpu) = common::gpu() else { return };
    let adapter = &gpu.adapter;
    let request = |limits: wgpu::Limits| {
        common::request_device(adapter, gpu::required_features(adapter), limits)
    };
    // The library-wide requirements are enough for both pipelines, and they tessellate.
    let flags = adapter.get_downlevel_capabilities().flags;
    assert!(flags.contains(gpu::required_downlevel_flags(4)));
    let (device, _queue) = request(gpu::required_limits(adapter));
    let tessellator = Tessellator::new(&device).unwrap();
    let line = splinetess::Curve::new(
        splinetess::KindName::Linear,
        splinetess::Ends::Open,
        vec![glam::DVec3::ZERO, glam::DVec3::X],
        vec![],
    );
    let batch = splinetess::Batch::new(&[line], Default::default()).unwrap();
    tessellator.upload(&device, &batch).unwrap();
    gpu::StrokeRenderer::new(&device, wgpu::TextureFormat::Rgba8UnormSrgb, 4, None).unwrap();
    // Seven storage buffers per stage: enough for strokes, not for the compute passes.
    let (small, _queue) = request(wgpu::Limits {
        max_storage_buffers_per_shader_stage: 7,
        ..gpu::required_limits(adapter)
    });
    match Tessellator::new(&small) {
        Err(splinetess::Error::DeviceLacks { missing, needed_by }) => {
            assert_eq!(needed_by, "Tessellator");
            assert!(
                missing.contains("max_storage_buffers_per_shader_stage ≥ 8 (it has 7)"),
                "{missing}"
            );
        }
        other => panic!("{:?}", other.err()),
    }
}
