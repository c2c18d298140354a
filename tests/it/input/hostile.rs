//! Property-based hostile scenes (proptest): every kind and `ends`, huge, tiny and duplicate
//! coordinates, degenerate windows, wrong counts, odd parameters, styles and cameras. Whatever
//! comes in, validation gives a typed error or the scene renders and the curves tessellate, and
//! then GPU and CPU agree.

use crate::common;

use proptest::prelude::*;
use proptest::strategy::ValueTree;
use splinetess::camera::Camera;
use splinetess::cpu;
use splinetess::kind::{Ends, KindName};
use splinetess::scene::{ColorBy, ColorSpec, CurveSpec, Ease, SpacingName};
use splinetess::style::{Cap, Join, Markers};
use splinetess::vertex::Options;

fn coordinate() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -1e3..1e3f64,
        1 => -1e-20..1e-20f64,
        1 => prop_oneof![1e15..1e18f64, -1e18..-1e15f64],
        1 => Just(1e31),
        2 => prop_oneof![Just(0.0), Just(1.0), Just(-1.0)],
    ]
}

fn point() -> impl Strategy<Value = Vec<f64>> {
    prop_oneof![
        8 => prop::collection::vec(coordinate(), 2..=3),
        1 => prop::collection::vec(coordinate(), 0..=5),
    ]
}

/// How a generated curve's coordinates are distorted.
#[derive(Debug, Clone, Copy)]
enum Coordinates {
    Plain,
    Huge,
    TooHuge,
    Tiny,
    Duplicate,
    Collinear,
    Offset,
}

fn coordinates() -> impl Strategy<Value = Coordinates> {
    prop::sample::select(vec![
        Coordinates::Plain,
        Coordinates::Huge,
        Coordinates::TooHuge,
        Coordinates::Tiny,
        Coordinates::Duplicate,
        Coordinates::Collinear,
        Coordinates::Offset,
    ])
}

/// A curve that is valid for its kind (random ends, counts, parameters, times), then distorted:
/// hostile coordinates always, and with some probability a broken field.
fn curve() -> impl Strategy<Value = CurveSpec> {
    (
        prop::sample::select(KindName::ALL.to_vec()),
        any::<u64>(),
        coordinates(),
        prop::option::weighted(0.15, 0usize..6),
        prop::option::weighted(0.3, point()),
        prop::option::weighted(0.1, -1.0..5.0f64),
        prop::option::weighted(0.15, prop::bool::ANY),
        prop::option::weighted(
            0.1,
            prop::sample::select(vec![
                Ends::Open,
                Ends::Extend,
                Ends::Closed,
                Ends::Natural,
                Ends::Clamped,
            ]),
        ),
        prop::option::weighted(0.1, 0u32..5000),
    )
        .prop_map(
            |(kind, seed, coords, broken, odd_point, tolerance, arc, ends, samples)| {
                let mut rng = splinetess::random::Rng::new(seed);
                let mut c = splinetess::random::random_curve(&mut rng, kind, [0.0, 0.0], 10.0);
                let first = c.points.first().map_or(vec![], |p| p.to_vec());
                for (i, p) in c.points.iter_mut().enumerate() {
                    for x in p.iter_mut() {
                        *x = match coords {
                            Coordinates::Plain => *x,
                            Coordinates::Huge => *x * 1e16,
                            Coordinates::TooHuge => *x * 1e28,
                            Coordinates::Tiny => *x * 1e-25,
                            Coordinates::Offset => *x + 1e7,
                            Coordinates::Duplicate => first.first().copied().unwrap_or(0.0),
                            Coordinates::Collinear => i as f64,
                        };
                    }
                }
                if let Some(drop) = broken {
                    // A wrong count: one point fewer, or a tangent list of the wrong length.
                    if drop < c.points.len() {
                        c.points.remove(drop);
                    }
                }
                if let Some(p) = odd_point {
                    c.points.push(p.into());
                }
                if let Some(t) = tolerance {
                    c.samples_per_segment = None;
                    c.tolerance = Some(t);
                }
                if let Some(ease) = arc {
                    c.spacing = Some(SpacingName::ArcLength);
                    c.ease = Some(if ease { Ease::InOut } else { Ease::Linear });
                }
                if ends.is_some() {
                    c.ends = ends;
                }
                if samples.is_some() {
                    c.samples_per_segment = samples;
                }
                c
            },
        )
}

/// Style fields, hostile ones among them: widths and sizes out of range, conflicting paints.
fn style() -> impl Strategy<Value = (Option<f64>, Join, Cap, Option<f64>, u8)> {
    let number = prop_oneof![
        4 => 0.2..40.0f64,
        1 => prop_oneof![Just(0.0), Just(-3.0), Just(1e9), Just(600.0), Just(1e-300)],
    ];
    (
        prop::option::weighted(0.7, number.clone()),
        prop::sample::select(vec![Join::Miter, Join::Bevel, Join::Round]),
        prop::sample::select(vec![Cap::Butt, Cap::Square, Cap::Round]),
        prop::option::weighted(0.3, prop_oneof![Just(0.5), 1.0..40.0f64]),
        0u8..5,
    )
}

fn camera() -> impl Strategy<Value = Camera> {
    let v =
        || prop::array::uniform3(prop_oneof![4 => -20.0..20.0f64, 1 => Just(0.0), 1 => Just(1e30)]);
    (
        v(),
        v(),
        v(),
        prop_oneof![4 => 1.0..170.0f64, 1 => Just(0.0), 1 => Just(180.0)],
        prop_oneof![4 => 0.5..60.0f64, 1 => Just(0.0), 1 => Just(1e40)],
        0u8..4,
    )
        .prop_map(|(eye, target, up, fov_y, height, form)| match form {
            0 | 1 => Camera::perspective(eye, target, up, fov_y),
            2 => Camera::orthographic(eye, target, up, height),
            // Both fields given: refused whichever the projection.
            _ => Camera {
                fov_y: Some(fov_y),
                ..Camera::orthographic(eye, target, up, height)
            },
        })
}

fn scene() -> impl Strategy<Value = splinetess::Scene> {
    (
        prop::collection::vec((curve(), style()), 0..4),
        prop::option::weighted(0.2, camera()),
        prop::option::weighted(0.2, prop_oneof![Just(1u32), Just(4), Just(2), Just(0)]),
        prop::option::weighted(0.2, prop::bool::ANY),
    )
        .prop_map(|(curves, camera, msaa, antialias)| splinetess::Scene {
            width: Some(64),
            height: Some(64),
            camera,
            msaa,
            antialias,
            curves: curves
                .into_iter()
                .map(|(mut c, (width, join, cap, miter_limit, paint))| {
                    c.width = width;
                    c.join = Some(join);
                    c.cap = Some(cap);
                    c.miter_limit = miter_limit;
                    match paint {
                        1 => {
                            c.color = None;
                            c.gradient = Some(vec![ColorSpec::Hex("#ff0000".into()); 2]);
                        }
                        2 | 4 => {
                            c.color = None;
                            c.color_by = Some(ColorBy::Speed);
                            // An empty range: rejected.
                            c.speed_range = (paint == 4).then_some([1.0, 0.5]);
                        }
                        3 => c.markers = Some(Markers::Both),
                        _ => {}
                    }
                    c
                })
                .collect(),
            ..Default::default()
        })
}

proptest! {
    // A fixed seed in CI (reproducible runs), a fresh one elsewhere (new cases each time);
    // failures are kept in hostile.proptest-regressions and replayed first (beside this file:
    // proptest's default would be tests/proptest-regressions/, as tests/it has a main.rs).
    #![proptest_config(ProptestConfig {
        cases: 300,
        rng_seed: if std::env::var_os("CI").is_some() {
            proptest::test_runner::RngSeed::Fixed(2026)
        } else {
            proptest::test_runner::RngSeed::Random
        },
        failure_persistence: Some(Box::new(
            proptest::test_runner::FileFailurePersistence::WithSource("proptest-regressions"),
        )),
        ..ProptestConfig::default()
    })]

    #[test]
    fn hostile_scenes_give_a_typed_error_or_agreeing_output(s in scene()) {
        let valid = match s.validate() {
            Err(e) => {
                prop_assert!(!e.to_string().is_empty());
                return Ok(());
            }
            Ok(v) => v,
        };
        let plans: Vec<_> = valid.curves.iter().map(splinetess::lower::Plan::new).collect();
        let total: usize = plans.iter().map(|p| p.vertex_count).sum();
        prop_assume!(total < 200_000);
        let options = Options { extras: true };
        let c = cpu::tessellate_with(&valid.curves, options);
        prop_assert!(c.vertices.iter().all(|v| v.position.iter().all(|x| x.is_finite())));
        let Some(gpu) = common::gpu() else { return Ok(()) };
        // Every valid scene renders, whatever its style and camera.
        let image = gpu.render(&valid);
        prop_assert!(image.is_ok(), "{:?}", image.err());
        let g = gpu.tessellate_with(&valid.curves, options).unwrap();
        prop_assert_eq!(g.ranges.len(), c.ranges.len());
        for (i, (curve, plan)) in valid.curves.iter().zip(&plans).enumerate() {
            let (a, b) = (g.curve(i), c.curve(i));
            if matches!(curve.sampling, splinetess::scene::Sampling::Tolerance(_)) {
                // Adaptive counts: f32 on the GPU, so each segment's may differ by one; the
                // geometry is checked against the tolerance in kinds/adaptive.rs.
                prop_assert!(a.len().abs_diff(b.len()) <= plan.segments);
                prop_assert!(a.iter().all(|v| v.position.iter().all(|x| x.is_finite())));
                continue;
            }
            prop_assert_eq!(a.len(), b.len());
            let scale = b
                .iter()
                .flat_map(|v| v.position)
                .fold(1e-30f32, |m, x| m.max(x.abs())) as f64;
            for (x, y) in a.iter().zip(b) {
                prop_assert!(x.position.iter().all(|v| v.is_finite()), "{:?}", x);
                let d = (glam::Vec3::from(x.position) - glam::Vec3::from(y.position)).as_dvec3().length();
                prop_assert!(d <= 1e-3 * scale, "curve {} ({:?}): {:?} vs {:?}", i, curve.kind, x, y);
            }
        }
    }
}

/// The generator must reach the tessellators, not only the validator.
#[test]
fn hostile_generator_produces_valid_curves_too() {
    let mut runner = proptest::test_runner::TestRunner::deterministic();
    let (mut valid, mut total) = (0, 0);
    for _ in 0..300 {
        let c = curve().new_tree(&mut runner).unwrap().current();
        total += 1;
        valid += usize::from(c.validate(0).is_ok());
    }
    assert!(
        valid * 3 > total,
        "only {valid} of {total} generated curves are valid"
    );
    assert!(valid < total, "no invalid curves generated");
}

/// Whole scenes (styles and cameras included) must reach the renderer often enough.
#[test]
fn hostile_scenes_are_valid_often_enough_to_render() {
    let mut runner = proptest::test_runner::TestRunner::deterministic();
    let (mut valid, mut styled) = (0, 0);
    for _ in 0..300 {
        let s = scene().new_tree(&mut runner).unwrap().current();
        if let Ok(v) = s.validate() {
            valid += 1;
            styled += usize::from(v.camera.is_some() || v.msaa > 1 || !v.antialias);
        }
    }
    eprintln!("{valid} of 300 hostile scenes valid, {styled} of them with camera, msaa or no AA");
    assert!(
        valid >= 60 && styled >= 10,
        "{valid} valid, {styled} styled"
    );
}
