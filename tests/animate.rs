//! Keyframe animation (issue 13): the mover's rule against the tessellation at the same times,
//! movers in scenes, and the `animate` command's GIF, APNG and frame folders.

mod common;

use glam::DVec3;
use splinetess::anim::Motion;
use splinetess::batch::Options;
use splinetess::kind::KindName;
use splinetess::scene::{random_curve, Ease, Rng, Sampling, Spacing};
use splinetess::{cpu, Curve};

fn close(a: DVec3, b: [f32; 3], tol: f64, what: &str) {
    let d = (a - DVec3::from(b.map(f64::from))).length();
    assert!(
        d <= tol,
        "{what}: {a} vs {b:?} (off by {d:e}, tolerance {tol:e})"
    );
}

fn largest(v: impl Iterator<Item = [f32; 3]>) -> f64 {
    v.map(|x| DVec3::from(x.map(f64::from)).length())
        .fold(0.0, f64::max)
}

/// A random curve of `kind` with keyframe times, or `None` for kinds without times.
fn timed(rng: &mut Rng, kind: KindName) -> Option<Curve> {
    if !kind.takes_times() {
        return None;
    }
    loop {
        let spec = random_curve(rng, kind, [0.0, 0.0], 50.0);
        if spec.times.is_some() {
            return Some(spec.validate(0).expect("random curves are valid"));
        }
    }
}

#[test]
fn parameter_time_is_segment_plus_u_for_every_kind() {
    let mut rng = Rng::new(13);
    for (kind, ends) in common::kind_ends() {
        let c = common::curve_with(&mut rng, kind, ends);
        let t = cpu::tessellate_with(std::slice::from_ref(&c), Options { extras: true });
        let s = common::samples(&c);
        let m = Motion::new(&c);
        let vmax = 1.0 + largest(t.extras.iter().map(|e| e.velocity));
        let amax = 1.0 + largest(t.extras.iter().map(|e| e.acceleration));
        for (j, (v, x)) in t.vertices.iter().zip(&t.extras).enumerate() {
            // Vertex j is segment j / S at u = (j mod S) / S.
            let time = (j / s) as f64 + (j % s) as f64 / s as f64;
            let st = m.at(time);
            let what = format!("{kind} {ends:?} vertex {j} at t = {time}");
            close(st.position, v.position, 1e-4, &what);
            close(st.velocity, x.velocity, 1e-5 * vmax, &what);
            close(st.acceleration, x.acceleration, 1e-5 * amax, &what);
        }
        assert_eq!(
            m.span(),
            [0.0, (t.vertices.len() - 1) as f64 / s as f64],
            "{kind}"
        );
    }
}

#[test]
fn keyframe_time_matches_frame_step_tessellation() {
    let mut rng = Rng::new(14);
    for kind in KindName::ALL {
        for _ in 0..4 {
            let Some(mut c) = timed(&mut rng, kind) else {
                continue;
            };
            let step = 0.037;
            c.sampling = Sampling::FrameStep(step);
            let t = cpu::tessellate_with(std::slice::from_ref(&c), Options { extras: true });
            let m = Motion::new(&c);
            let keys = c.times.as_ref().unwrap();
            assert!(m.span()[1] <= keys[keys.len() - 1] && m.span()[0] >= keys[0]);
            let vmax = 1.0 + largest(t.extras.iter().map(|e| e.velocity));
            let amax = 1.0 + largest(t.extras.iter().map(|e| e.acceleration));
            for (k, (v, x)) in t.vertices.iter().zip(&t.extras).enumerate() {
                let time = m.span()[0] + k as f64 * step;
                let st = m.at(time);
                let what = format!("{kind} {:?} frame {k} at t = {time}", c.ends);
                close(st.position, v.position, 1e-4, &what);
                close(st.velocity, x.velocity, 1e-5 * vmax, &what);
                close(st.acceleration, x.acceleration, 1e-5 * amax, &what);
            }
        }
    }
}

#[test]
fn arc_length_movers_are_where_the_arc_length_vertices_are() {
    let mut rng = Rng::new(15);
    for (kind, ends) in common::kind_ends() {
        for ease in [Ease::Linear, Ease::InOut] {
            let mut c = common::curve_with(&mut rng, kind, ends);
            c.spacing = Spacing::ArcLength(ease);
            c.sampling = Sampling::PerSegment(8);
            let t = cpu::tessellate(std::slice::from_ref(&c));
            let m = Motion::new(&c);
            let [t0, t1] = m.span();
            let last = (t.vertices.len() - 1) as f64;
            for (j, v) in t.vertices.iter().enumerate() {
                let time = t0 + (t1 - t0) * j as f64 / last;
                let what = format!("{kind} {ends:?} {ease:?} vertex {j}");
                close(m.at(time).position, v.position, 1e-4, &what);
            }
        }
    }
    // With keyframe times the span is the keys'.
    let mut c = timed(&mut rng, KindName::CatmullRom).unwrap();
    c.spacing = Spacing::ArcLength(Ease::InOut);
    let keys = c.times.clone().unwrap();
    let m = Motion::new(&c);
    let t = cpu::tessellate(std::slice::from_ref(&c));
    let [t0, t1] = m.span();
    assert!(t0 >= keys[0] && t1 <= keys[keys.len() - 1] && t1 > t0);
    let last = (t.vertices.len() - 1) as f64;
    for (j, v) in t.vertices.iter().enumerate() {
        let time = t0 + (t1 - t0) * j as f64 / last;
        close(
            m.at(time).position,
            v.position,
            1e-4,
            &format!("vertex {j}"),
        );
    }
}

/// The arc-length mover's velocity and acceleration are the time derivatives of its position
/// (central differences), and its speed is `L·ease′(x)/T`. Smooth curves without cusps (near a
/// cusp the quadrature's own error shows in the differences) of C² kinds (the acceleration of a
/// C¹ curve jumps at its joints).
#[test]
fn arc_length_derivatives_are_those_of_the_motion() {
    let points: Vec<DVec3> = [
        [0.0, 0.0],
        [10.0, 30.0],
        [40.0, -20.0],
        [50.0, 10.0],
        [20.0, 40.0],
    ]
    .iter()
    .map(|p| DVec3::new(p[0], p[1], 0.0))
    .collect();
    for kind in [KindName::Bspline, KindName::Natural, KindName::Lagrange] {
        for ease in [Ease::Linear, Ease::InOut] {
            let mut c = Curve::new(kind, kind.ends()[0], points.clone(), vec![]);
            c.spacing = Spacing::ArcLength(ease);
            let m = Motion::new(&c);
            let [t0, t1] = m.span();
            let length = m.length().unwrap();
            for k in 1..20 {
                let time = t0 + (t1 - t0) * (k as f64 + 0.31) / 20.5;
                // Position to velocity, velocity to acceleration.
                let h = 1e-5 * (t1 - t0);
                let mid = m.at(time);
                let (a, b) = (m.at(time - h), m.at(time + h));
                let v = (b.position - a.position) / (2.0 * h);
                let acc = (b.velocity - a.velocity) / (2.0 * h);
                let scale = length / (t1 - t0);
                let what = format!("{kind} {ease:?} t = {time}");
                let dv = (v - mid.velocity).length();
                assert!(dv <= 1e-6 * scale, "{what}: v {v} vs {}", mid.velocity);
                let da = (acc - mid.acceleration).length();
                let tol = 1e-4 * (scale + mid.acceleration.length());
                assert!(da <= tol, "{what}: a {acc} vs {}", mid.acceleration);
                let x = (time - t0) / (t1 - t0);
                let ds = match ease {
                    Ease::Linear => 1.0,
                    Ease::InOut => 6.0 * x * (1.0 - x),
                } * scale;
                assert!((mid.velocity.length() - ds).abs() <= 1e-9 * scale, "{what}");
            }
        }
    }
}

#[test]
fn movers_hold_still_outside_the_span() {
    let mut rng = Rng::new(17);
    for spacing in [Spacing::Parameter, Spacing::ArcLength(Ease::InOut)] {
        let mut c = timed(&mut rng, KindName::Hermite).unwrap();
        c.spacing = spacing;
        let t = cpu::tessellate(std::slice::from_ref(&c));
        let m = Motion::new(&c);
        let [t0, t1] = m.span();
        let (first, last) = (t.vertices[0], t.vertices[t.vertices.len() - 1]);
        for (time, end) in [(t0 - 5.0, first), (t1 + 0.5, last), (f64::NAN, first)] {
            let st = m.at(time);
            close(
                st.position,
                end.position,
                1e-4,
                &format!("{spacing:?} at {time}"),
            );
            assert_eq!((st.velocity, st.acceleration), (DVec3::ZERO, DVec3::ZERO));
            assert!((st.heading.length() - 1.0).abs() < 1e-12, "{spacing:?}");
        }
        // Inside, the mover moves.
        assert!(m.at(0.5 * (t0 + t1)).velocity.length() > 0.0);
    }
}
