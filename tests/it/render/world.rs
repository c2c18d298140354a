//! World coordinates and long tracks: a curve's accuracy depends on its own size, not on where
//! it lies (each curve is evaluated relative to its own f64 origin and drawn relative to the
//! camera), and one curve may have as many segments as memory allows.

use crate::common;

use glam::DVec3;
use image::RgbaImage;
use splinetess::io::{write_csv, write_npy, Column};
use splinetess::kind::KindName;
use splinetess::random::Rng;
use splinetess::scene::{Curve, Sampling, Spacing};
use splinetess::vertex::Options;
use splinetess::{cpu, Gpu, Scene, Tessellation};

use common::{golden_rule, serial_gpus};

fn render(gpu: &Gpu, json: &str) -> (RgbaImage, [u8; 4]) {
    let scene = common::scene(json);
    let bg = common::background(&scene);
    (gpu.render(&scene).unwrap(), bg)
}

/// The issue's circle: closed Catmull-Rom through 8 points, radius 10 m, seen ±12 m around its
/// centre at 512 × 512 with 2-px strokes.
fn circle(cx: f64, cy: f64) -> String {
    shifted_circle(cx, cy, 0.0)
}

/// The circle moved by `dx` within the same view.
fn shifted_circle(cx: f64, cy: f64, dx: f64) -> String {
    let pts: Vec<String> = (0..8)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / 8.0;
            format!("[{}, {}]", cx + dx + 10.0 * a.cos(), cy + 10.0 * a.sin())
        })
        .collect();
    format!(
        r#"{{"width": 512, "height": 512,
            "view": {{"min": [{}, {}], "max": [{}, {}]}},
            "curves": [{{"kind": "catmull-rom", "ends": "closed", "width": 2,
                         "points": [{}]}}]}}"#,
        cx - 12.0,
        cy - 12.0,
        cx + 12.0,
        cy + 12.0,
        pts.join(", ")
    )
}

#[test]
fn a_circle_at_utm_coordinates_renders_as_at_the_origin() {
    let (_gl, all) = serial_gpus();
    assert!(!all.is_empty() || std::env::var_os("CI").is_none());
    for (name, gpu) in all {
        let (near, bg) = render(gpu, &circle(0.0, 0.0));
        let (far, _) = render(gpu, &circle(512_345.0, 4_123_456.0));
        let (over, allowed) = golden_rule(&far, &near, bg);
        assert!(
            over <= allowed,
            "{name}: {over} pixels differ, {allowed} allowed"
        );
        // The automatic view (fitted to the curve) frames it alike.
        // (The view is the scene's first field: cut it out.)
        let auto = |json: String| {
            let (a, b) = (
                json.find(r#""view""#).unwrap(),
                json.find(r#""curves""#).unwrap(),
            );
            format!("{}{}", &json[..a], &json[b..])
        };
        let (near_auto, _) = render(gpu, &auto(circle(0.0, 0.0)));
        let (far_auto, _) = render(gpu, &auto(circle(512_345.0, 4_123_456.0)));
        let (over, allowed) = golden_rule(&far_auto, &near_auto, bg);
        assert!(
            over <= allowed && allowed >= 4,
            "{name}: automatic view: {over} > {allowed}"
        );
        // The comparison can fail: the same circle moved by one pixel (24 m / 512 px).
        let (moved, _) = render(gpu, &shifted_circle(0.0, 0.0, 24.0 / 512.0));
        let (over, allowed) = golden_rule(&moved, &near, bg);
        assert!(
            over > allowed,
            "{name}: a moved circle passes ({over} ≤ {allowed})"
        );
    }
}

/// A helix around `centre` seen by a camera 30 m away from it.
fn helix(centre: DVec3) -> String {
    let pts: Vec<String> = (0..40)
        .map(|k| {
            let a = k as f64 * 0.5;
            let p = centre + DVec3::new(10.0 * a.cos(), 10.0 * a.sin(), k as f64 * 0.5);
            format!("[{}, {}, {}]", p.x, p.y, p.z)
        })
        .collect();
    let eye = centre + DVec3::new(30.0, -20.0, 25.0);
    let target = centre + DVec3::new(0.0, 0.0, 10.0);
    format!(
        r##"{{"width": 384, "height": 384,
            "camera": {{"eye": [{}, {}, {}], "target": [{}, {}, {}], "up": [0, 0, 1]}},
            "curves": [{{"kind": "catmull-rom", "width": 3, "color": "#ffd000",
                         "markers": "points", "points": [{}]}}]}}"##,
        eye.x,
        eye.y,
        eye.z,
        target.x,
        target.y,
        target.z,
        pts.join(", ")
    )
}

#[test]
fn a_helix_at_ecef_coordinates_renders_as_at_the_origin() {
    let (_gl, all) = serial_gpus();
    assert!(!all.is_empty() || std::env::var_os("CI").is_none());
    for (name, gpu) in all {
        let (near, bg) = render(gpu, &helix(DVec3::ZERO));
        let (far, _) = render(gpu, &helix(DVec3::new(4_510_023.0, 812_345.0, 4_414_567.0)));
        let (over, allowed) = golden_rule(&far, &near, bg);
        assert!(
            over <= allowed,
            "{name}: {over} pixels differ, {allowed} allowed"
        );
    }
}

/// Random curves of every kind (with times, tcb, adaptive and arc-length curves among them),
/// and the same curves translated by `offset`.
fn translated(offset: DVec3, seed: u64) -> (Vec<Curve>, Vec<Curve>) {
    let mut rng = Rng::new(seed);
    let mut near = Vec::new();
    for kind in KindName::ALL {
        for _ in 0..3 {
            let spec = splinetess::random::random_curve(&mut rng, kind, [0.0, 0.0], 20.0);
            near.push(spec);
        }
    }
    let far = near
        .iter()
        .map(|s| {
            let mut s = s.clone();
            // Positions move; quadratic-derivatives' derivative entries do not.
            let step = splinetess::origin::position_step(s.kind);
            for p in s.points.iter_mut().step_by(step) {
                p[0] += offset.x;
                p[1] += offset.y;
            }
            s
        })
        .collect::<Vec<_>>();
    let valid = |specs: &[splinetess::scene::CurveSpec]| {
        specs
            .iter()
            .enumerate()
            .map(|(i, s)| s.validate(i).unwrap())
            .collect::<Vec<_>>()
    };
    (valid(&near), valid(&far))
}

/// Largest side of the bounding box of the curve's vertices.
fn extent(t: &Tessellation, c: usize) -> f64 {
    let n = t.curve(c).len();
    let (mut lo, mut hi) = (DVec3::splat(f64::MAX), DVec3::splat(f64::MIN));
    for v in 0..n {
        let p = t.position(c, v);
        lo = lo.min(p);
        hi = hi.max(p);
    }
    (hi - lo).max_element().max(1e-3)
}

/// `far` (curves translated by `offset`) against `near`, the f64 reference of the untranslated
/// curves: the same vertex counts where both sample alike, parameters, and every position within
/// 1e-6 of the curve's extent of the reference's plus the offset (1e-5 with arc-length spacing,
/// whose f32 inversion on the GPU is that accurate at the origin too); derivatives and arc
/// lengths as at the origin.
fn assert_translated(
    curves: &[Curve],
    near: &Tessellation,
    far: &Tessellation,
    offset: DVec3,
    what: &str,
) {
    assert_eq!(near.ranges.len(), far.ranges.len(), "{what}");
    for (c, curve) in curves.iter().enumerate() {
        if near.curve(c).len() != far.curve(c).len() {
            // Adaptive curves: f32 counts on the GPU may exceed the f64 ones by one per segment.
            assert!(
                matches!(curve.sampling, Sampling::Tolerance(_)),
                "{what}: curve {c}"
            );
            continue;
        }
        let e = extent(near, c);
        let tol = match curve.spacing {
            Spacing::ArcLength(_) => 1e-5 * e,
            Spacing::Parameter => 1e-6 * e,
        };
        for v in 0..near.curve(c).len() {
            let (a, b) = (near.position(c, v) + offset, far.position(c, v));
            assert!(
                (a - b).abs().max_element() <= tol,
                "{what}: curve {c} ({:?}) vertex {v}: {b} vs {a} (extent {e})",
                curve.kind
            );
            let (p, q) = (near.curve(c)[v].param, far.curve(c)[v].param);
            assert!(
                (p - q).abs() <= 1e-6 * p.abs().max(1.0),
                "{what}: t {p} vs {q}"
            );
        }
        // The GPU's arc-length tables are within 1e-4 of the curve's length of the reference.
        let length = near.curve_extras(c).last().map_or(0.0, |x| x.s as f64);
        for (x, y) in near.curve_extras(c).iter().zip(far.curve_extras(c)) {
            let speed = x.speed().max(1.0) as f64;
            let ds = ((x.s - y.s) as f64).abs();
            assert!(ds <= 1e-4 * length.max(e), "{what}: s {} vs {}", x.s, y.s);
            for k in 0..3 {
                let d = (x.velocity[k] - y.velocity[k]) as f64;
                assert!(d.abs() <= 1e-4 * speed, "{what}: velocity {x:?} vs {y:?}");
            }
        }
    }
}

#[test]
fn translated_curves_tessellate_to_the_same_curves_plus_the_offset() {
    for (seed, offset) in [
        (1, DVec3::new(1.0e6, -3.0e6, 0.0)),
        (2, DVec3::new(512_345.0, 4_123_456.0, 0.0)),
        (3, DVec3::new(-7.3e7, 1.0e8, 0.0)),
    ] {
        let (near, far) = translated(offset, seed);
        // The far curves really are evaluated from an origin.
        assert!(far.iter().all(|c| c.origin() != DVec3::ZERO));
        let options = Options { extras: true };
        let reference = cpu::tessellate_with(&near, options);
        let b = cpu::tessellate_with(&far, options);
        assert_translated(&far, &reference, &b, offset, "reference");
        let b = cpu::try_tessellate_with(&far, options).unwrap();
        assert_translated(&far, &reference, &b, offset, "cpu");
        let fast = cpu::tessellate_fast(&far, 2);
        let plain: Vec<usize> = (0..far.len())
            .filter(|&c| {
                matches!(far[c].sampling, Sampling::PerSegment(_))
                    && far[c].spacing == Spacing::Parameter
                    && far[c].times.is_none()
            })
            .collect();
        for &c in &plain {
            let e = extent(&reference, c);
            for v in 0..fast.curve(c).len() {
                let d = (fast.position(c, v) - reference.position(c, v) - offset)
                    .abs()
                    .max_element();
                assert!(
                    d <= 1e-6 * e,
                    "fast: curve {c} vertex {v}: {d} (extent {e})"
                );
            }
        }
        let (_gl, all) = serial_gpus();
        for (name, gpu) in all {
            let a = gpu.tessellate_with(&near, options).unwrap();
            let b = gpu.tessellate_with(&far, options).unwrap();
            assert_translated(&far, &reference, &b, offset, name);
            // Adaptive counts are those of the untranslated curves.
            assert_eq!(a.ranges, b.ranges, "{name}: vertex counts");
        }
    }
}

#[test]
fn vertex_files_carry_world_coordinates_at_full_precision() {
    let offset = DVec3::new(512_345.0, 4_123_456.0, 0.0);
    let (near, far) = translated(offset, 7);
    let options = Options { extras: true };
    let (a, b) = (
        cpu::try_tessellate_with(&near, options).unwrap(),
        cpu::try_tessellate_with(&far, options).unwrap(),
    );
    // CSV: the x and y columns read back to the scene coordinates.
    let mut csv = Vec::new();
    write_csv(&mut csv, &b, Column::of(&b)).unwrap();
    let text = String::from_utf8(csv).unwrap();
    let rows: Vec<Vec<f64>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|f| f.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), b.vertices.len());
    // .npy: x, y, z are <f8.
    let mut npy = Vec::new();
    write_npy(&mut npy, &b, &[Column::X, Column::Y]).unwrap();
    let header_len = u16::from_le_bytes([npy[8], npy[9]]) as usize;
    let header = std::str::from_utf8(&npy[10..10 + header_len]).unwrap();
    assert!(
        header.starts_with("{'descr': [('x', '<f8'), ('y', '<f8')]"),
        "{header}"
    );
    let data = &npy[10 + header_len..];
    assert_eq!(data.len(), b.vertices.len() * 16);
    let mut row = 0;
    for c in 0..a.ranges.len() {
        let e = extent(&a, c);
        for v in 0..a.curve(c).len() {
            let want = a.position(c, v) + offset;
            let rec = &data[row * 16..row * 16 + 16];
            let x = f64::from_le_bytes(rec[..8].try_into().unwrap());
            let y = f64::from_le_bytes(rec[8..].try_into().unwrap());
            for (got, want) in [
                (rows[row][3], want.x),
                (rows[row][4], want.y),
                (x, want.x),
                (y, want.y),
            ] {
                assert!(
                    (got - want).abs() <= 1e-6 * e,
                    "curve {c} vertex {v}: {got} vs {want}"
                );
            }
            row += 1;
        }
    }
}

#[test]
fn coordinates_anywhere_but_curves_no_wider_than_f32_holds() {
    let json = |a: f64, b: f64| {
        format!(r#"{{"curves": [{{"kind": "linear", "points": [[{a}, 0], [{b}, 1]]}}]}}"#)
    };
    // Far away but small: valid.
    assert!(Scene::from_json(&json(1e200, 1e200))
        .unwrap()
        .validate()
        .is_ok());
    // Wider than f32's squared lengths allow: an error naming the curve and the bound.
    let e = Scene::from_json(&json(-1e19, 1e19))
        .unwrap()
        .validate()
        .unwrap_err();
    let msg = e.to_string();
    assert!(msg.contains("curve 0") && msg.contains("1e18"), "{msg}");
    let e = Scene::from_json(&json(0.0, 1e301))
        .unwrap()
        .validate()
        .unwrap_err();
    assert!(e.to_string().contains("1e300"), "{e}");
}

/// A random walk of `n` points (steps of about 1 m), as one Catmull-Rom curve.
fn track(n: usize, spacing: Spacing) -> Curve {
    let mut rng = Rng::new(11);
    let mut p = DVec3::new(512_000.0, 4_123_000.0, 0.0);
    let mut heading: f64 = 0.0;
    let points = (0..n)
        .map(|_| {
            heading += rng.range(-0.3, 0.3);
            p += DVec3::new(heading.cos(), heading.sin(), 0.0);
            p
        })
        .collect();
    let mut c = Curve::new(KindName::CatmullRom, splinetess::Ends::Open, points, vec![]);
    c.sampling = Sampling::PerSegment(2);
    c.spacing = spacing;
    c
}

#[test]
fn a_track_of_a_million_points_is_one_curve() {
    let n = 1_000_000;
    let options = Options { extras: true };
    // Arc-length spacing: the per-curve length scan, the inversion and the `s` column at once.
    {
        let spacing = Spacing::ArcLength(Default::default());
        let curve = [track(n, spacing)];
        let cpu = cpu::try_tessellate_with(&curve, options).unwrap();
        let verts = cpu.vertices.len();
        assert_eq!(verts, 2 * (n - 3) + 1);
        let length = cpu.extras[verts - 1].s as f64;
        assert!(length > 0.9 * n as f64, "length {length}");
        if matches!(spacing, Spacing::ArcLength(_)) {
            // Uniform in arc length: each step is L / (N − 1) within the quadrature's accuracy.
            let step = length / (verts - 1) as f64;
            // s is f32: at 10⁶ m its values lie 0.0625 m apart.
            let ulp = (length as f32).next_up() as f64 - length;
            for w in cpu.extras.windows(2) {
                let d = (w[1].s - w[0].s) as f64;
                assert!((d - step).abs() <= 1e-3 * step + 2.0 * ulp, "{d} vs {step}");
            }
        }
        let (_gl, all) = serial_gpus();
        for (name, gpu) in all {
            let g = gpu.tessellate_with(&curve, options).unwrap();
            assert_eq!(g.vertices.len(), verts, "{name}");
            // Parameter spacing: the same points within f32 rounding of the track's size. Arc
            // length: f32 sums of a million segment lengths hold the length along the track
            // within ACCURACY of it, and the vertices sit that far along it.
            const ACCURACY: f64 = 1e-5;
            let slack = match spacing {
                Spacing::Parameter => 2e-3,
                _ => ACCURACY * length,
            };
            let mut worst = (0.0f64, 0.0f64);
            for v in (0..verts).step_by(97).chain([verts - 1]) {
                let d = (g.position(0, v) - cpu.position(0, v)).length();
                let (s, t) = (g.extras[v].s as f64, cpu.extras[v].s as f64);
                worst = (worst.0.max(d), worst.1.max((s - t).abs()));
                assert!(d <= slack, "{name} {spacing:?}: vertex {v} {d} m apart");
                assert!((s - t).abs() <= ACCURACY * length, "{name}: s {s} vs {t}");
            }
            eprintln!(
                "{name} {spacing:?}: worst {:.4} m apart, s within {:.4} m",
                worst.0, worst.1
            );
        }
    }
}
