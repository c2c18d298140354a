//! Every scene in `golden/` renders to its reference PNG.
//!
//! Strokes are computed analytically in the fragment shader (coverage from the distance to the
//! centre line), so the two CPU drivers agree nearly exactly: measured lavapipe (Vulkan) vs
//! llvmpipe (GL) over every golden scene, the largest channel difference is 1/255 but for one
//! pixel of `random_10k` (6/255). The comparison is the library's ([`splinetess::compare`], the
//! one `render --expect` uses): a pixel matches when every channel is within 16/255 of the
//! reference's pixel at the same place; at most 0.2 % of the reference's lit (non-background)
//! pixels may be unmatched, which leaves room for a real GPU's arithmetic while a missing curve
//! or one moved by a pixel fails (`comparison_catches_a_missing_curve`). On failure
//! `target/tmp/golden/NAME-actual.png` and `NAME-difference.png` (unmatched pixels in red) are
//! written. `SPLINETESS_BLESS=1` rewrites the references instead.
//!
//! The `plot-basis` pictures are compared the same way. `SPLINETESS_BLESS=1 cargo test --test it
//! golden` rewrites the references (look at them before committing).

use crate::common;

use image::RgbaImage;
use splinetess::compare::{self, Tolerance};
use std::path::Path;

/// The golden rule against the scene's background: [`splinetess::compare`]'s defaults.
fn golden_rule(background: [f32; 4]) -> Tolerance {
    Tolerance {
        background: Some(compare::background_pixel(background)),
        ..Tolerance::default()
    }
}

fn check(scene_path: &Path) -> Result<(), String> {
    let name = scene_path
        .file_stem()
        .unwrap()
        .to_string_lossy()
        .to_string();
    check_scene(
        &name,
        &common::load(scene_path),
        &[],
        &scene_path.with_extension("png"),
    )
}

/// Renders `scene` with its title, legend and `labels` and compares it with `reference`.
fn check_scene(
    name: &str,
    scene: &splinetess::ValidScene,
    labels: &[splinetess::text::Label],
    reference: &Path,
) -> Result<(), String> {
    let gpu = common::gpu().expect("checked by the caller");
    let actual = splinetess::legend::render(gpu, scene, labels).unwrap();
    if std::env::var_os("SPLINETESS_BLESS").is_some() {
        actual.save(reference).unwrap();
        eprintln!("blessed {}", reference.display());
        return Ok(());
    }
    let expected = image::open(reference)
        .map_err(|e| format!("{name}: no reference {}: {e}", reference.display()))?
        .to_rgba8();
    if expected.dimensions() != actual.dimensions() {
        return Err(format!(
            "{name}: size {:?} vs reference {:?}",
            actual.dimensions(),
            expected.dimensions()
        ));
    }
    let rule = golden_rule(scene.background);
    let c = compare::compare(&actual, &expected, &rule).unwrap();
    if c.passed {
        eprintln!("{name}: {}", c.summary(&rule));
        return Ok(());
    }
    let out = common::tmp_dir();
    actual.save(out.join(format!("{name}-actual.png"))).unwrap();
    c.difference
        .save(out.join(format!("{name}-difference.png")))
        .unwrap();
    Err(format!(
        "{name}: {}; see {}",
        c.summary(&rule),
        out.display()
    ))
}

#[test]
fn golden_scenes_match_their_references() {
    if common::gpu().is_none() {
        return;
    }
    let scenes = common::golden_scenes();
    for required in [
        "hermite_magnitude",
        "hermite_direction",
        "compare_kinds",
        "cardinal_tension",
        "random_10k",
        "demo",
    ] {
        assert!(
            scenes.iter().any(|p| p.file_stem().unwrap() == required),
            "golden/{required}.json is missing"
        );
    }
    let failures: Vec<String> = scenes.iter().filter_map(|p| check(p).err()).collect();
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn plot_basis_matches_its_references() {
    if common::gpu().is_none() {
        return;
    }
    use splinetess::kind::{KindName, Tcb};
    let mut failures = Vec::new();
    for kind in [
        KindName::Hermite,
        KindName::Bezier,
        KindName::Bspline,
        KindName::CatmullRom,
        KindName::Lagrange,
        KindName::Natural,
    ] {
        let name = format!("basis-{kind}");
        let figure = splinetess::plot::basis_figure(kind, Tcb::default(), 4, 640, 400);
        let scene = figure.scene.validate().unwrap();
        let reference = common::golden(&format!("{name}.png"));
        if let Err(e) = check_scene(&name, &scene, &figure.labels, &reference) {
            failures.push(e);
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn comparison_catches_a_moved_curve() {
    // The tolerance must not hide real changes: a line moved by 1 px is a mismatch, a change
    // of the colour by 8/255 is not.
    let mut a = RgbaImage::from_pixel(64, 64, image::Rgba([16, 16, 24, 255]));
    let mut b = a.clone();
    let mut c = a.clone();
    for x in 0..64 {
        a.put_pixel(x, 20, image::Rgba([255, 136, 0, 255]));
        b.put_pixel(x, 21, image::Rgba([255, 136, 0, 255]));
        c.put_pixel(x, 20, image::Rgba([247, 144, 8, 255]));
    }
    let rule = golden_rule([16.0 / 255.0, 16.0 / 255.0, 24.0 / 255.0, 1.0]);
    let moved = compare::compare(&a, &b, &rule).unwrap();
    assert_eq!((moved.pixels_over, moved.worst, moved.lit), (128, 239, 64));
    assert!(!moved.passed);
    // The difference image marks exactly the two rows.
    for (x, y, p) in moved.difference.enumerate_pixels() {
        assert_eq!(
            p.0 == [255, 0, 0, 255],
            y == 20 || y == 21,
            "pixel {x}, {y}"
        );
    }
    let recoloured = compare::compare(&a, &c, &rule).unwrap();
    assert_eq!((recoloured.pixels_over, recoloured.worst), (0, 8));
    assert!(recoloured.passed);
    // Without a background given, the reference's most frequent colour is the background.
    let found = compare::compare(&a, &b, &Tolerance::default()).unwrap();
    assert_eq!((found.lit, found.background), (64, [16, 16, 24, 255]));
}

#[test]
fn comparison_catches_a_missing_curve() {
    let Some(gpu) = common::gpu() else { return };
    let path = common::golden("compare_kinds.json");
    let expected = common::read_png(&path.with_extension("png"));
    let mut scene = common::load(&path);
    // Each curve of the figure on its own must be missed.
    for drop in 0..scene.curves.len() {
        let mut fewer = scene.clone();
        fewer.curves.remove(drop);
        let actual = gpu.render(&fewer).unwrap();
        assert!(
            !compare::compare(&actual, &expected, &golden_rule(scene.background))
                .unwrap()
                .passed,
            "dropping curve {drop} passed"
        );
    }
    // And a curve moved by one pixel's worth of scene units.
    let (min, max) = scene.view;
    let shift = (max[0] - min[0]) / scene.width as f64;
    for p in &mut scene.curves[2].points {
        p.x += shift;
    }
    let actual = gpu.render(&scene).unwrap();
    assert!(
        !compare::compare(&actual, &expected, &golden_rule(scene.background))
            .unwrap()
            .passed,
        "moved curve passed"
    );
}
