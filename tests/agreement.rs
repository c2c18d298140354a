//! The GPU compute shader and the CPU reference compute the same vertices.

mod common;

use splinetess::cpu::{self, Tessellation};
use splinetess::scene::{Curve, Rng};
use splinetess::Vertex;

/// Largest distance between corresponding vertices, and the extent (bounding-box diagonal) of
/// the reference.
fn compare(gpu: &Tessellation, cpu: &Tessellation) -> (f64, f64) {
    assert_eq!(gpu.ranges, cpu.ranges);
    assert_eq!(gpu.vertices.len(), cpu.vertices.len());
    let (mut lo, mut hi) = ([f64::MAX; 3], [f64::MIN; 3]);
    let mut worst: f64 = 0.0;
    for (g, c) in gpu.vertices.iter().zip(&cpu.vertices) {
        let mut d2 = 0.0;
        for k in 0..3 {
            let cv = c.position[k] as f64;
            lo[k] = lo[k].min(cv);
            hi[k] = hi[k].max(cv);
            d2 += (g.position[k] as f64 - cv).powi(2);
        }
        worst = worst.max(d2.sqrt());
        assert!((g.param - c.param).abs() < 1e-5, "{g:?} vs {c:?}");
    }
    let extent = (0..3).map(|k| (hi[k] - lo[k]).powi(2)).sum::<f64>().sqrt();
    (worst, extent)
}

#[test]
fn random_batches_of_every_kind_and_ends_agree() {
    let Some(gpu) = common::gpu() else { return };
    let mut rng = Rng::new(21);
    for (kind, ends) in common::kind_ends() {
        let curves: Vec<Curve> = (0..300)
            .map(|_| common::curve_with(&mut rng, kind, ends))
            .collect();
        let g = gpu.tessellate(&curves).unwrap();
        let c = cpu::tessellate(&curves);
        let (worst, extent) = compare(&g, &c);
        assert!(
            worst <= 1e-5 * extent,
            "{kind} {ends:?}: worst {worst:e} > 1e-5 × extent {extent}"
        );
    }
}

#[test]
fn mixed_batch_agrees() {
    let Some(gpu) = common::gpu() else { return };
    let scene = splinetess::scene::random_scene(5000, 22, 4.0, 512)
        .validate()
        .unwrap();
    let (worst, extent) = compare(
        &gpu.tessellate(&scene.curves).unwrap(),
        &cpu::tessellate(&scene.curves),
    );
    assert!(worst <= 1e-5 * extent, "worst {worst:e}, extent {extent}");
}

#[test]
fn empty_batch_gives_no_vertices() {
    let Some(gpu) = common::gpu() else { return };
    let t = gpu.tessellate(&[]).unwrap();
    assert!(t.vertices.is_empty() && t.ranges.is_empty());
}

/// More segments than one dispatch dimension holds (65535 workgroups × 64): the shader's 2D
/// indexing must reach every segment exactly once.
#[test]
fn batch_beyond_one_dispatch_dimension() {
    let Some(gpu) = common::gpu() else { return };
    let limit = gpu.device.limits().max_compute_workgroups_per_dimension as usize * 64;
    let mut rng = Rng::new(23);
    let curve = |rng: &mut Rng| {
        let pts: Vec<Vec<f64>> = (0..9)
            .map(|_| vec![rng.range(0.0, 10.0), rng.range(0.0, 10.0)])
            .collect();
        let mut spec = splinetess::scene::CurveSpec::new(splinetess::KindName::Linear, pts);
        spec.samples_per_segment = Some(1);
        spec.validate(0).unwrap()
    };
    let curves: Vec<Curve> = (0..limit / 8 + 1000).map(|_| curve(&mut rng)).collect();
    let g = gpu.tessellate(&curves).unwrap();
    assert!(curves.len() * 8 > limit);
    let c = cpu::tessellate(&curves);
    let (worst, extent) = compare(&g, &c);
    assert!(worst <= 1e-5 * extent);
    // Not a single vertex left at the buffer's initial zero.
    let zero = Vertex {
        position: [0.0; 3],
        param: 0.0,
    };
    assert_eq!(g.vertices.iter().skip(1).filter(|v| **v == zero).count(), 0);
}
