//! Hostile and degenerate input: empty scenes, zero-length curves, huge coordinates, missing
//! adapters, and determinism of the outputs.
//!
//! Also random bytes, a batch over the output budget, a lost device and a renderer the device
//! cannot build.

use crate::common;

use common::{bin, lit, stderr, tmp};
use splinetess::Scene;

#[test]
fn an_empty_scene_renders_the_background() {
    let Some(gpu) = common::gpu() else { return };
    let scene =
        Scene::from_json(r##"{"width": 33, "height": 17, "background": "#204060", "curves": []}"##)
            .unwrap()
            .validate()
            .unwrap();
    let img = gpu.render(&scene).unwrap();
    assert_eq!(img.dimensions(), (33, 17));
    assert_eq!(lit(&img, [0x20, 0x40, 0x60, 255]), 0);
}

#[test]
fn a_zero_length_curve_draws_a_dot_with_round_caps_only_and_errors_nowhere() {
    let Some(gpu) = common::gpu() else { return };
    // As SVG draws zero-length subpaths: nothing with butt caps, an x-aligned square of the
    // stroke's width with square caps, a disc with round caps.
    let scene_with = |cap: &str| {
        let json = r##"{"width": 64, "height": 64, "view": {"min": [0, 0], "max": [10, 10]}, "curves": [
        {"kind": "catmull-rom", "points": [[5, 5], [5, 5], [5, 5], [5, 5]], "color": "#ffffff", "width": 6, "cap": "CAP"},
        {"kind": "bspline", "points": [[3, 3], [3, 3]], "ends": "extend", "spacing": "arc-length", "color": "#ffffff", "width": 6, "cap": "CAP"},
        {"kind": "natural", "points": [[2, 8], [2, 8], [2, 8]], "tolerance": 0.5, "color": "#ffffff", "width": 6, "cap": "CAP"}]}"##;
        Scene::from_json(&json.replace("CAP", cap))
            .unwrap()
            .validate()
            .unwrap()
    };
    let img = gpu.render(&scene_with("butt")).unwrap();
    assert_eq!(
        lit(&img, [16, 16, 24, 255]),
        0,
        "a point-like curve with butt caps drew pixels"
    );
    // Three squares of 6 × 6 px (36 pixels each, their edges antialiased).
    let img = gpu.render(&scene_with("square")).unwrap();
    let n = lit(&img, [16, 16, 24, 255]);
    assert!(
        (3 * 36..=3 * 50).contains(&n),
        "{n} pixels lit by square caps"
    );
    let scene = scene_with("round");
    let img = gpu.render(&scene).unwrap();
    // Three discs of diameter 6 px: about 28 pixels each, centred on the points.
    let n = lit(&img, [16, 16, 24, 255]);
    assert!((3 * 20..=3 * 40).contains(&n), "{n} pixels lit");
    for (x, y) in [(5.0, 5.0), (3.0, 3.0), (2.0, 8.0)] {
        let (px, py) = ((x * 6.4) as u32, ((10.0 - y) * 6.4) as u32);
        assert_eq!(img.get_pixel(px, py).0, [255; 4], "no dot at ({x}, {y})");
    }
    let t = gpu
        .tessellate_with(&scene.curves, splinetess::vertex::Options { extras: true })
        .unwrap();
    assert!(t
        .vertices
        .iter()
        .all(|v| v.position.iter().all(|x| x.is_finite())));
    assert!(t.extras.iter().all(|e| e.s == 0.0));
}

#[test]
fn coordinates_beyond_f32_arithmetic_are_rejected() {
    let m = Scene::from_json(r#"{"curves": [{"kind": "linear", "points": [[0, 0], [1e19, 0]]}]}"#)
        .unwrap()
        .validate()
        .unwrap_err()
        .to_string();
    // Anywhere is fine; a curve wider than f32's squared lengths allow is not.
    assert_eq!(
        m,
        "curve 0: its points span 1e19 around their centre, more than the 1e18 that f32 evaluation holds (coordinates may be anywhere; the curve's own size is what is bounded)"
    );
    let m = Scene::from_json(r#"{"curves": [{"kind": "cardinal", "tension": -1e40, "points": [[0,0],[1,0],[2,0],[3,0]]}]}"#)
        .unwrap()
        .validate()
        .unwrap_err()
        .to_string();
    assert!(m.contains("tension is -1e40, beyond"), "{m}");
}

#[test]
fn rendering_and_tessellating_twice_give_identical_bytes() {
    if common::gpu().is_none() {
        return;
    }
    let scene = common::golden("random_10k.json");
    let mut outputs = Vec::new();
    for i in 0..2 {
        let png = tmp(&format!("twice-{i}.png"));
        let csv = tmp(&format!("twice-{i}.csv"));
        let o = bin()
            .arg("render")
            .arg(&scene)
            .arg("-o")
            .arg(&png)
            .output()
            .unwrap();
        assert!(o.status.success());
        let o = bin()
            .arg("tessellate")
            .arg(&scene)
            .arg("-o")
            .arg(&csv)
            .output()
            .unwrap();
        assert!(o.status.success());
        outputs.push((std::fs::read(&png).unwrap(), std::fs::read(&csv).unwrap()));
    }
    assert!(outputs[0].0 == outputs[1].0, "PNGs differ");
    assert!(outputs[0].1 == outputs[1].1, "CSVs differ");
}

#[test]
fn no_adapter_names_what_was_tried_and_how_to_install_lavapipe() {
    let o = bin()
        .env("SPLINETESS_BACKEND", "vulkan")
        .env("VK_ICD_FILENAMES", "/nonexistent/icd.json")
        .env("VK_DRIVER_FILES", "/nonexistent/icd.json")
        .args(["render", "-o"])
        .arg(tmp("never.png"))
        .output()
        .unwrap();
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(3), "{e}");
    assert!(e.contains("no GPU adapter found (tried: Vulkan"), "{e}");
    assert!(e.contains("apt-get install mesa-vulkan-drivers"), "{e}");
    assert!(!tmp("never.png").exists());
}

#[test]
fn random_bytes_are_a_clear_error() {
    let mut rng = splinetess::random::Rng::new(61);
    let bytes: Vec<u8> = (0..4096).map(|_| rng.next_u64() as u8).collect();
    let path = tmp("noise.json");
    std::fs::write(&path, &bytes).unwrap();
    let o = bin()
        .arg("render")
        .arg(&path)
        .arg("-o")
        .arg(tmp("noise.png"))
        .output()
        .unwrap();
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(e.starts_with("splinetess: error: "), "{e}");
    assert!(
        e.contains("stream did not contain valid UTF-8") || e.contains("line 1"),
        "{e}"
    );
}

#[test]
fn a_batch_over_the_output_budget_is_rejected_up_front() {
    // Three curves of 32 768 segments at 4 096 samples: 403 M vertices, over the 4 GiB budget.
    let points: Vec<String> = (0..32_769).map(|i| format!("[{i},0]")).collect();
    let curve = format!(
        r#"{{"kind": "linear", "samples_per_segment": 4096, "points": [{}]}}"#,
        points.join(",")
    );
    let json = format!(r#"{{"curves": [{curve}, {curve}, {curve}]}}"#);
    let scene = Scene::from_json(&json).unwrap().validate().unwrap();
    let e = splinetess::Batch::new(&scene.curves, Default::default()).unwrap_err();
    let m = e.to_string();
    assert!(
        m.contains("402653187 vertices") && m.contains("budget of 4294967296 bytes"),
        "{m}"
    );
    let path = tmp("budget.json");
    std::fs::write(&path, &json).unwrap();
    for backend in ["cpu", "gpu"] {
        let o = bin()
            .args(["tessellate", "--backend", backend])
            .arg(&path)
            .arg("-o")
            .arg(tmp("budget.csv"))
            .output()
            .unwrap();
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{backend}: {e}");
        assert!(
            e.contains("above the budget of 4294967296 bytes"),
            "{backend}: {e}"
        );
    }
}

#[test]
fn a_lost_device_is_an_error_not_a_panic() {
    if common::gpu().is_none() {
        return;
    }
    // A device of its own, destroyed before use.
    let gpu = splinetess::Gpu::new().unwrap();
    gpu.device.destroy();
    let scene = Scene::from_json(r#"{"curves": [{"kind": "linear", "points": [[0,0],[1,1]]}]}"#)
        .unwrap()
        .validate()
        .unwrap();
    assert!(gpu.render(&scene).is_err());
    assert!(gpu.tessellate(&scene.curves).is_err());
}

#[test]
fn a_renderer_the_device_cannot_build_is_an_error_and_the_device_lives_on() {
    let Some(gpu) = common::gpu() else { return };
    let three =
        splinetess::gpu::StrokeRenderer::new(&gpu.device, wgpu::TextureFormat::Rgba8Unorm, 3, None);
    let e = three.err().expect("sample count 3 accepted");
    assert!(e.to_string().to_lowercase().contains("sample"), "{e}");
    let depth_as_colour = splinetess::gpu::StrokeRenderer::new(
        &gpu.device,
        wgpu::TextureFormat::Depth32Float,
        1,
        None,
    );
    assert!(depth_as_colour.is_err());
    let scene = Scene::from_json(r#"{"width": 16, "height": 16, "curves": []}"#)
        .unwrap()
        .validate()
        .unwrap();
    assert!(gpu.render(&scene).is_ok());
}
