//! Keyframe animation (issue 13): the mover's rule against the tessellation at the same times,
//! movers in scenes, and the `animate` command's GIF, APNG and frame folders.
//!
//! The mover's rule for every kind: segment + u, keyframe times against `frame_step` vertices,
//! arc-length and eased vertices; derivatives, and arc-length derivatives against central
//! differences; holding still outside the span. Every mover's rendered centre within half a pixel
//! of the tessellated position at each frame's time (measured 0.04 px) and the arrow pointing along
//! the path; the GPU's batched evaluation against the CPU call (40 000 queries, every kind but
//! Lagrange, inside and outside the span); the GIF's and APNG's frame counts, delays and loop
//! decoded with the image crate, APNG frames equal to the frame folder's PNGs, GIF frames within
//! the palette's error of them; byte-identical reruns; bad input and failed writes; `frame_step`
//! with arc-length spacing against the mover at every frame (CPU and GPU).

use crate::common;

use glam::DVec3;
use splinetess::anim::Motion;
use splinetess::kind::KindName;
use splinetess::random::{random_curve, Rng};
use splinetess::scene::{Ease, Sampling, Spacing};
use splinetess::vertex::Options;
use splinetess::{cpu, Curve};

fn close(a: DVec3, b: [f32; 3], tol: f64, what: &str) {
    let d = (a - DVec3::from(b.map(f64::from))).length();
    assert!(
        d <= tol,
        "{what}: {a} vs {b:?} (off by {d:e}, tolerance {tol:e})"
    );
}

/// `a` against vertex `j` of curve `i` in scene coordinates.
fn close_at(a: DVec3, t: &splinetess::Tessellation, i: usize, j: usize, tol: f64, what: &str) {
    let b = t.position(i, j);
    let d = (a - b).length();
    assert!(
        d <= tol,
        "{what}: {a} vs {b} (off by {d:e}, tolerance {tol:e})"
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
    // Random curves of some kinds that take times never have them (linear: random scenes
    // stay as they were before linear took times).
    for _ in 0..200 {
        let spec = random_curve(rng, kind, [0.0, 0.0], 50.0);
        if spec.times.is_some() {
            return Some(spec.validate(0).expect("random curves are valid"));
        }
    }
    None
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
        for (j, x) in t.extras.iter().enumerate() {
            // Vertex j is segment j / S at u = (j mod S) / S.
            let time = (j / s) as f64 + (j % s) as f64 / s as f64;
            let st = m.at(time);
            let what = format!("{kind} {ends:?} vertex {j} at t = {time}");
            close_at(st.position, &t, 0, j, 1e-4, &what);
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
            for (k, x) in t.extras.iter().enumerate() {
                let time = m.span()[0] + k as f64 * step;
                let st = m.at(time);
                let what = format!("{kind} {:?} frame {k} at t = {time}", c.ends);
                close_at(st.position, &t, 0, k, 1e-4, &what);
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
            for j in 0..t.vertices.len() {
                let time = t0 + (t1 - t0) * j as f64 / last;
                let what = format!("{kind} {ends:?} {ease:?} vertex {j}");
                close_at(m.at(time).position, &t, 0, j, 1e-4, &what);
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
    for j in 0..t.vertices.len() {
        let time = t0 + (t1 - t0) * j as f64 / last;
        close_at(m.at(time).position, &t, 0, j, 1e-4, &format!("vertex {j}"));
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
        let last = t.vertices.len() - 1;
        for (time, end) in [(t0 - 5.0, 0), (t1 + 0.5, last), (f64::NAN, 0)] {
            let st = m.at(time);
            close_at(
                st.position,
                &t,
                0,
                end,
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

// ---- Movers on the GPU and the `animate` command ----

use common::{assert_error, golden, run, scene, stderr, tmp};
use image::RgbaImage;
use splinetess::{anim, Scene, ValidScene};

/// Frames of `scene` at `times` as images.
fn frames(scene: &ValidScene, times: &[f64]) -> Vec<RgbaImage> {
    let gpu = common::gpu().expect("checked by the caller");
    let mut out = Vec::new();
    anim::render_frames(gpu, scene, times, &mut |rgba| {
        out.push(RgbaImage::from_raw(scene.width, scene.height, rgba).unwrap());
        Ok(())
    })
    .unwrap();
    out
}

/// Three movers in pure red, green and blue over black, their paths transparent: a keyed
/// Catmull-Rom dot sampled one vertex per frame (`frame_step`), an eased arc-length B-spline
/// arrow whose 31 vertices are the 31 frames' positions at 10 fps, and a keyed Hermite dot.
const CENTRES: &str = r##"{
  "width": 400, "height": 300, "background": "#000000", "view": {"min": [-1, -3], "max": [15, 11]},
  "curves": [
    {"kind": "catmull-rom", "points": [[0, 8], [3, 10], [7, 7], [11, 10], [13, 8]], "ends": "extend",
     "times": [0, 0.4, 1.7, 2.2, 3], "frame_step": 0.1, "color": "#00000000",
     "mover": {"color": "#ff0000", "size": 10}},
    {"kind": "bspline", "points": [[0, 4], [4, 7], [8, 2], [13, 5]], "ends": "extend",
     "samples_per_segment": 10, "spacing": "arc-length", "ease": "in-out",
     "color": "#00000000", "mover": {"color": "#00ff00", "size": 18, "shape": "arrow"}},
    {"kind": "hermite", "points": [[0, 0], [6, 1], [13, 0]], "tangents": [[9, 6], [4, -6], [9, 6]],
     "times": [0, 2, 3], "frame_step": 0.1, "color": "#00000000",
     "mover": {"color": "#0000ff", "size": 10}}
  ]
}"##;

/// The coverage-weighted centre of channel `c` (pixel centres at `i + ½`) and the farthest
/// pixel lit more than half from it.
fn centroid(img: &RgbaImage, c: usize) -> (glam::DVec2, glam::DVec2) {
    let (mut sum, mut weight) = (glam::DVec2::ZERO, 0.0);
    for (x, y, p) in img.enumerate_pixels() {
        let w = p.0[c] as f64;
        sum += w * glam::DVec2::new(x as f64 + 0.5, y as f64 + 0.5);
        weight += w;
    }
    assert!(weight > 0.0, "channel {c}: no mover in the frame");
    let centre = sum / weight;
    let far = img
        .enumerate_pixels()
        .filter(|(_, _, p)| p.0[c] > 128)
        .map(|(x, y, _)| glam::DVec2::new(x as f64 + 0.5, y as f64 + 0.5))
        .max_by(|a, b| (*a - centre).length().total_cmp(&(*b - centre).length()))
        .unwrap();
    (centre, far)
}

#[test]
fn each_mover_centre_is_within_half_a_pixel_of_the_tessellated_position() {
    if common::gpu().is_none() {
        return;
    }
    let s = scene(CENTRES);
    let times = anim::frame_times(&s, 10, None).unwrap();
    assert_eq!(times.len(), 31);
    let t = cpu::tessellate(&s.curves);
    let (min, max) = s.view;
    let pixel = |p: DVec3| {
        glam::DVec2::new(
            (p.x - min[0]) / (max[0] - min[0]) * s.width as f64,
            (max[1] - p.y) / (max[1] - min[1]) * s.height as f64,
        )
    };
    for c in 0..3 {
        assert_eq!(t.curve(c).len(), 31, "curve {c}: one vertex per frame");
    }
    let mut worst: f64 = 0.0;
    for (k, img) in frames(&s, &times).iter().enumerate() {
        for c in 0..3 {
            let (centre, far) = centroid(img, c);
            let want = pixel(t.position(c, k));
            let off = (centre - want).length();
            worst = worst.max(off);
            assert!(
                off <= 0.5,
                "frame {k}, mover {c}: centre {centre} vs {want}, {off} px"
            );
            if c == 1 {
                // The arrow's tip leads, along the tessellated path's direction of travel.
                let next = t.position(1, (k + 1).min(30));
                let prev = t.position(1, k.saturating_sub(1));
                let travel = (pixel(next) - pixel(prev)).normalize();
                let tip = (far - centre).normalize();
                assert!(
                    tip.dot(travel) > 0.9,
                    "frame {k}: arrow points {tip}, path {travel}"
                );
            }
        }
    }
    eprintln!("worst mover centre offset: {worst:.3} px");
}

/// Decodes the GIF and APNG of `animate` and checks each against the frames folder.
#[test]
fn gif_and_apng_have_every_frame_with_its_delay_and_loop() {
    if common::gpu().is_none() {
        return;
    }
    let scene_path = golden("anim.json");
    let s = common::load(&scene_path);
    let n = anim::frame_times(&s, 30, None).unwrap().len();
    assert_eq!(n, 91, "3 s at 30 fps, both ends");
    let dir = tmp("frames");
    let _ = std::fs::remove_dir_all(&dir);
    let (gif, png) = (tmp("anim.gif"), tmp("anim.png"));
    for out in [&gif, &png] {
        let o = run([
            "animate",
            scene_path.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--frames-dir",
            dir.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let files: Vec<RgbaImage> = (0..n)
        .map(|k| common::read_png(&dir.join(format!("frame_{k:05}.png"))))
        .collect();
    assert!(!dir.join(format!("frame_{n:05}.png")).exists());
    // APNG: full colour, every frame equal to its file, 1/30 s each, looping forever.
    let bytes = std::fs::read(&png).unwrap();
    let apng = common::apng_frames(&bytes);
    assert_eq!(apng.len(), n);
    for (k, f) in apng.iter().enumerate() {
        let (num, den) = f.delay().numer_denom_ms();
        assert_eq!(num * 30, den * 1000, "frame {k}: {num}/{den} ms");
        assert!(
            f.buffer() == &files[k],
            "APNG frame {k} differs from frame_{k:05}.png"
        );
    }
    let actl = bytes.windows(4).position(|w| w == b"acTL").unwrap();
    assert_eq!(
        &bytes[actl + 4..actl + 12],
        &[0, 0, 0, n as u8, 0, 0, 0, 0],
        "acTL: n frames, loop"
    );
    // GIF: the same frames through a 256-colour palette, delays adding up to n/30 s.
    let bytes = std::fs::read(&gif).unwrap();
    let frames = common::gif_frames(&bytes);
    assert_eq!(frames.len(), n);
    let (mut total, mut worst_mean) = (0, 0.0f64);
    for (k, f) in frames.iter().enumerate() {
        let (num, den) = f.delay().numer_denom_ms();
        let ms = num / den;
        assert!(ms == 30 || ms == 40, "frame {k}: {ms} ms");
        total += ms;
        // The palette keeps every pixel near its colour.
        let (a, b) = (f.buffer(), &files[k]);
        let mean = common::mean_error(a, b);
        assert!(mean < 1.0, "GIF frame {k}: mean error {mean}/255");
        let worst = a
            .pixels()
            .zip(b.pixels())
            .map(|(p, q)| (0..3).map(|i| p.0[i].abs_diff(q.0[i])).max().unwrap())
            .max()
            .unwrap();
        assert!(worst <= 64, "GIF frame {k}: a pixel {worst}/255 off");
        worst_mean = worst_mean.max(mean);
    }
    assert_eq!(
        total,
        (n as f64 * 100.0 / 30.0).round() as u32 * 10,
        "delays add up"
    );
    eprintln!("GIF: worst mean error of a frame {worst_mean:.3}/255");
    let netscape = bytes.windows(11).position(|w| w == b"NETSCAPE2.0").unwrap();
    assert_eq!(
        &bytes[netscape + 11..netscape + 15],
        &[3, 1, 0, 0],
        "loops forever"
    );
}

#[test]
fn reruns_write_the_same_bytes() {
    if common::gpu().is_none() {
        return;
    }
    let scene_path = golden("anim.json");
    for ext in ["gif", "png"] {
        let outs: Vec<Vec<u8>> = (0..2)
            .map(|i| {
                let out = tmp(&format!("rerun{i}.{ext}"));
                let o = run([
                    "animate",
                    scene_path.to_str().unwrap(),
                    "-o",
                    out.to_str().unwrap(),
                    "--fps",
                    "12",
                ]);
                assert!(o.status.success(), "{}", stderr(&o));
                std::fs::read(out).unwrap()
            })
            .collect();
        assert!(outs[0] == outs[1], "{ext}: two runs differ");
        assert!(outs[0].len() > 1000);
    }
}

#[test]
fn animate_refuses_bad_input_with_one_line() {
    let no_movers = tmp("no_movers.json");
    std::fs::write(
        &no_movers,
        r#"{"curves": [{"kind": "linear", "points": [[0, 0], [1, 1]]}]}"#,
    )
    .unwrap();
    let scene = golden("anim.json");
    let scene = scene.to_str().unwrap();
    let out = tmp("refused.gif");
    let out = out.to_str().unwrap();
    std::fs::write(out, b"keep me").unwrap();
    assert_error(
        &run(["animate", no_movers.to_str().unwrap(), "-o", out]),
        2,
        "no curve of the scene has a `mover`",
    );
    assert_error(
        &run(["animate", scene, "-o", out, "--fps", "0"]),
        2,
        "--fps must be in 1..=240",
    );
    assert_error(
        &run(["animate", scene, "-o", out, "--duration", "-1"]),
        2,
        "--duration must be a positive",
    );
    assert_error(
        &run([
            "animate",
            scene,
            "-o",
            out,
            "--duration",
            "10000",
            "--fps",
            "240",
        ]),
        2,
        "at most 100000",
    );
    assert_error(
        &run(["animate", scene, "-o", "out.mp4"]),
        2,
        "unknown output extension `.mp4`",
    );
    for (mover, needle) in [
        (r#"{"size": 0}"#, "mover.size"),
        (r#"{"trail": -1}"#, "mover.trail"),
        (r#"{"color": "red"}"#, "curve 0 mover"),
        (r#"{"shape": "square"}"#, "unknown variant `square`"),
        (r#"{"ghost": true}"#, "did you mean `ghosts`?"),
    ] {
        let bad = tmp("bad_mover.json");
        let text = format!(
            r#"{{"curves": [{{"kind": "linear", "points": [[0, 0], [1, 1]], "mover": {mover}}}]}}"#
        );
        std::fs::write(&bad, text).unwrap();
        assert_error(
            &run(["animate", bad.to_str().unwrap(), "-o", out]),
            2,
            needle,
        );
    }
    assert_eq!(
        std::fs::read(out).unwrap(),
        b"keep me",
        "a refused run changes nothing"
    );
}

#[test]
fn a_failed_write_is_a_runtime_error_and_leaves_nothing() {
    if common::gpu().is_none() {
        return;
    }
    let scene = golden("anim.json");
    let scene = scene.to_str().unwrap();
    for ext in ["gif", "png"] {
        let o = run(["animate", scene, "-o", "/dev/full", "--format", ext]);
        assert_error(&o, 3, "No space left on device");
    }
    // A frames folder that cannot be made.
    let blocker = tmp("blocker");
    std::fs::write(&blocker, b"a file").unwrap();
    let out = tmp("blocked.gif");
    let _ = std::fs::remove_file(&out);
    let dir = blocker.join("frames");
    let o = run([
        "animate",
        scene,
        "-o",
        out.to_str().unwrap(),
        "--frames-dir",
        dir.to_str().unwrap(),
    ]);
    assert_error(&o, 3, "blocker");
    assert!(
        !out.exists(),
        "no animation written when its frames cannot be"
    );
}

/// The golden tests' rule ([`common::golden_rule`]) between frames of the same size.
fn unmatched(actual: &RgbaImage, expected: &RgbaImage, background: [u8; 4]) -> (usize, usize) {
    assert_eq!(actual.dimensions(), expected.dimensions());
    common::golden_rule(actual, expected, background)
}

/// The golden animation's first, middle and last frames match `golden/anim_{first,middle,last}.png`
/// (`SPLINETESS_BLESS=1` rewrites them), and the README's `golden/anim.gif` is that animation.
#[test]
fn golden_animation_frames_match_their_references() {
    if common::gpu().is_none() {
        return;
    }
    let s = common::load(&golden("anim.json"));
    let times = anim::frame_times(&s, 30, None).unwrap();
    let n = times.len();
    let picked = [0, n / 2, n - 1];
    let got = frames(&s, &picked.map(|k| times[k]));
    let bg = common::background(&s);
    for (img, name) in got.iter().zip(["first", "middle", "last"]) {
        let reference = golden(&format!("anim_{name}.png"));
        if std::env::var_os("SPLINETESS_BLESS").is_some() {
            img.save(&reference).unwrap();
            continue;
        }
        let expected = common::read_png(&reference);
        let (bad, allowed) = unmatched(img, &expected, bg);
        if bad > allowed {
            img.save(tmp(&format!("anim_{name}-actual.png"))).unwrap();
        }
        assert!(
            bad <= allowed,
            "anim_{name}: {bad} pixels unmatched, allowed {allowed}"
        );
    }
    // The README's GIF: every frame, the picked ones within the palette's error.
    let bytes = std::fs::read(golden("anim.gif")).unwrap();
    let gif = common::gif_frames(&bytes);
    assert_eq!(
        gif.len(),
        n,
        "golden/anim.gif is `animate golden/anim.json -o golden/anim.gif`"
    );
    for (k, img) in picked.iter().zip(&got) {
        let mean = common::mean_error(gif[*k].buffer(), img);
        assert!(
            mean < 1.0,
            "golden/anim.gif frame {k}: mean error {mean}/255"
        );
    }
}

/// A mover moved by two pixels fails the frame comparison.
#[test]
fn frame_comparison_catches_a_moved_mover() {
    if common::gpu().is_none() {
        return;
    }
    let s = common::load(&golden("anim.json"));
    let times = anim::frame_times(&s, 30, None).unwrap();
    let mid = times[times.len() / 2];
    // Two pixels of this view, in time: the keyed mover's speed there is about 40 px/s.
    let got = frames(&s, &[mid, mid + 0.05]);
    let bg = common::background(&s);
    let (bad, allowed) = unmatched(&got[1], &got[0], bg);
    assert!(bad > allowed, "{bad} unmatched, allowed {allowed}");
}

/// The GPU's batched evaluation against the CPU call: every kind but Lagrange, with and
/// without times, parameter and (eased) arc-length spacing, at times inside and outside the
/// span, 40 000 queries in one dispatch.
#[test]
fn gpu_batched_evaluation_matches_the_cpu_call() {
    let Some(gpu) = common::gpu() else {
        return;
    };
    let mut rng = Rng::new(18);
    let mut curves = Vec::new();
    for (kind, ends) in common::kind_ends() {
        if kind == KindName::Lagrange {
            continue;
        }
        for spacing in [
            Spacing::Parameter,
            Spacing::ArcLength(Ease::Linear),
            Spacing::ArcLength(Ease::InOut),
        ] {
            let mut c = common::curve_with(&mut rng, kind, ends);
            c.spacing = spacing;
            // GPU evaluation at times takes polynomial segments: rational NURBS move on the
            // CPU (`anim::Motion`), their own test in kinds/nurbs.rs.
            if c.nurbs.as_ref().is_none_or(|n| n.weights.is_none()) {
                curves.push(c);
            }
            if let Some(mut c) = timed(&mut rng, kind) {
                c.spacing = spacing;
                curves.push(c);
            }
        }
    }
    let motions: Vec<Motion> = curves.iter().map(Motion::new).collect();
    let queries: Vec<splinetess::layout::Query> = (0..40_000)
        .map(|i| {
            let curve = i % curves.len();
            let [t0, t1] = motions[curve].span();
            let t = rng.range(t0 - 0.1 * (t1 - t0), t1 + 0.1 * (t1 - t0));
            splinetess::layout::Query {
                curve: curve as u32,
                t: t as f32,
            }
        })
        .collect();
    let got = anim::GpuMotions::new(gpu, &curves)
        .unwrap()
        .evaluate(gpu, &queries)
        .unwrap();
    assert_eq!(got.len(), queries.len());
    let (mut worst_p, mut worst_v) = (0.0f64, 0.0f64);
    for (q, g) in queries.iter().zip(&got) {
        let m = &motions[q.curve as usize];
        let want = m.at(q.t as f64);
        // Scale: the curve's extent and its largest speed and acceleration at a few times.
        let samples: Vec<_> = (0..=64)
            .map(|k| {
                let [t0, t1] = m.span();
                m.at(t0 + (t1 - t0) * k as f64 / 64.0)
            })
            .collect();
        let extent = samples
            .iter()
            .map(|s| s.position.length())
            .fold(1.0, f64::max);
        let vmax = samples
            .iter()
            .map(|s| s.velocity.length())
            .fold(1.0, f64::max);
        let amax = samples
            .iter()
            .map(|s| s.acceleration.length())
            .fold(1.0, f64::max);
        let p = (want.position - glam::Vec4::from(g.position).truncate().as_dvec3()).length();
        // At a joint, f32 time or arc length may land on either side: derivatives of C⁰ and
        // C¹ kinds jump there, so the nearest of the CPU's values just before and after counts.
        let [t0, t1] = m.span();
        let near = [0.0, -1e-4, 1e-4].map(|dt| m.at(q.t as f64 + dt * (t1 - t0)));
        let off = |f: &dyn Fn(&anim::State) -> DVec3, got: [f32; 4]| {
            let got = glam::Vec4::from(got).truncate().as_dvec3();
            near.iter()
                .map(|s| (f(s) - got).length())
                .fold(f64::INFINITY, f64::min)
        };
        let v = off(&|s| s.velocity, g.velocity);
        let a = off(&|s| s.acceleration, g.acceleration);
        let what = format!(
            "curve {} {:?} {:?} at t = {}",
            q.curve, curves[q.curve as usize].kind, curves[q.curve as usize].spacing, q.t
        );
        // Arc-length spacing: within 1e-4 of the curve's length, the tessellator's accuracy.
        let scale = extent.max(m.length().unwrap_or(0.0));
        assert!(
            p <= 1e-4 * scale,
            "{what}: position off by {p} of {scale}: cpu {} gpu {:?} span {:?}",
            want.position,
            g.position,
            m.span()
        );
        // Near a cusp the curvature term is huge and sensitive: relative to the value too.
        let (vtol, atol) = (
            1e-3 * (vmax + want.velocity.length()),
            1e-2 * (amax + want.acceleration.length()),
        );
        assert!(v <= vtol, "{what}: velocity off by {v} of {vmax}");
        assert!(a <= atol, "{what}: acceleration off by {a} of {amax}");
        worst_p = worst_p.max(p / scale);
        worst_v = worst_v.max(v / vmax);
    }
    eprintln!("GPU evaluation: worst position {worst_p:e} of the extent, velocity {worst_v:e}");
    // Lagrange has no cubic segments: a typed error pointing at the CPU call.
    let lagrange = common::curve_with(&mut rng, KindName::Lagrange, KindName::Lagrange.ends()[0]);
    let e = anim::GpuMotions::new(gpu, &[lagrange])
        .err()
        .expect("refused");
    assert!(e.to_string().contains("anim::Motion"), "{e}");
}

/// `frame_step` with `spacing: arc-length`: vertex j at arc length `L·ease(j·Δ/T)`, exactly
/// where the mover is at frame j, on the CPU and on the GPU (every kind, with and without
/// times, spans that are and are not a whole number of frames).
#[test]
fn frame_step_with_arc_length_is_the_movers_path_frame_by_frame() {
    let mut rng = Rng::new(19);
    let mut curves = Vec::new();
    for (kind, ends) in common::kind_ends() {
        for (ease, step) in [(Ease::Linear, 0.05), (Ease::InOut, 0.0731)] {
            let mut c = match timed(&mut rng, kind) {
                Some(c) if rng.int(0, 1) == 0 => c,
                _ => common::curve_with(&mut rng, kind, ends),
            };
            c.spacing = Spacing::ArcLength(ease);
            c.sampling = Sampling::FrameStep(step);
            curves.push(c);
        }
    }
    let t = cpu::tessellate(&curves);
    for (i, c) in curves.iter().enumerate() {
        let m = Motion::new(c);
        let [t0, t1] = m.span();
        let Sampling::FrameStep(step) = c.sampling else {
            unreachable!()
        };
        let frames = ((t1 - t0) / step * (1.0 + 1e-12)).floor() as usize + 1;
        assert_eq!(
            t.curve(i).len(),
            frames,
            "curve {i} {:?}: one vertex per frame",
            c.kind
        );
        for j in 0..t.curve(i).len() {
            let what = format!("curve {i} {:?} frame {j}", c.kind);
            close_at(m.at(t0 + j as f64 * step).position, &t, i, j, 1e-4, &what);
        }
    }
    // The GPU writes the same vertices (within the arc-length tables' accuracy).
    let Some(gpu) = common::gpu() else {
        return;
    };
    let g = gpu.tessellate(&curves).unwrap();
    assert_eq!(g.ranges, t.ranges);
    for (i, c) in curves.iter().enumerate() {
        let length = Motion::new(c).length().unwrap();
        for j in 0..t.curve(i).len() {
            let d = (g.position(i, j) - t.position(i, j)).length();
            assert!(
                d <= 2e-4 * length.max(1.0),
                "curve {i} frame {j}: GPU off by {d} of {length}"
            );
        }
    }
}

#[test]
fn frame_step_with_arc_length_keeps_inside_the_loop_budget() {
    let text = r#"{"curves": [{"kind": "linear", "points": [[0, 0], [1, 1]], "spacing": "arc-length", "frame_step": 0.001}]}"#;
    let e = Scene::from_json(text)
        .unwrap()
        .validate()
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("1001 frames per segment with arc-length spacing, more than the 256"),
        "{e}"
    );
    let text = r#"{"curves": [{"kind": "linear", "points": [[0, 0], [1, 1]], "spacing": "arc-length", "tolerance": 1}]}"#;
    let e = Scene::from_json(text)
        .unwrap()
        .validate()
        .unwrap_err()
        .to_string();
    assert!(e.contains("cannot be combined with tolerance"), "{e}");
}

/// Far from the scene origin (world coordinates: curves are evaluated relative to their own
/// origin), the mover is where the tessellation is, in scene coordinates, on the CPU and GPU.
#[test]
fn movers_far_from_the_origin_keep_their_precision() {
    let far = DVec3::new(3.0e7, -2.0e7, 0.0);
    let points = [[0.0, 0.0], [1.0, 2.0], [3.0, 2.0], [4.0, 0.0], [6.0, 1.0]]
        .map(|p| far + DVec3::new(p[0], p[1], 0.0))
        .to_vec();
    let mut c = Curve::new(
        KindName::CatmullRom,
        splinetess::Ends::Extend,
        points,
        vec![],
    );
    c.times = Some(vec![0.0, 0.5, 1.5, 2.0, 3.0]);
    c.sampling = Sampling::FrameStep(0.1);
    let t = cpu::tessellate(std::slice::from_ref(&c));
    let m = Motion::new(&c);
    for j in 0..t.vertices.len() {
        close_at(
            m.at(j as f64 * 0.1).position,
            &t,
            0,
            j,
            1e-6,
            &format!("frame {j}"),
        );
    }
    let Some(gpu) = common::gpu() else {
        return;
    };
    let got = anim::GpuMotions::new(gpu, std::slice::from_ref(&c))
        .unwrap()
        .evaluate(gpu, &[splinetess::layout::Query { curve: 0, t: 1.25 }])
        .unwrap();
    let want = m.at(1.25).position;
    let p = glam::Vec4::from(got[0].position).truncate().as_dvec3();
    // f32 output: within a few of its steps at 3e7 (2 units), not thousands.
    assert!((p - want).length() <= 8.0, "GPU {p} vs {want}");
    assert!(
        (glam::Vec4::from(got[0].velocity).truncate().as_dvec3() - m.at(1.25).velocity).length()
            < 1e-3 * m.at(1.25).velocity.length()
    );
}

/// An engine's path: queries in its own buffer, answers kept in its own, recorded into its own
/// encoder; the answers (relative to each curve's origin) equal `evaluate`'s.
#[test]
fn gpu_evaluation_records_into_the_callers_encoder() {
    let Some(gpu) = common::gpu() else {
        return;
    };
    let mut rng = Rng::new(20);
    let mut curves: Vec<Curve> = (0..5)
        .map(|_| common::curve_with(&mut rng, KindName::CatmullRom, splinetess::Ends::Extend))
        .collect();
    curves[1].spacing = Spacing::ArcLength(Ease::InOut);
    let queries: Vec<splinetess::layout::Query> = (0..1000)
        .map(|i| splinetess::layout::Query {
            curve: (i % 5) as u32,
            t: i as f32 * 0.004,
        })
        .collect();
    let motions = anim::GpuMotions::new(gpu, &curves).unwrap();
    let want = motions.evaluate(gpu, &queries).unwrap();
    use wgpu::util::DeviceExt;
    let device = &gpu.device;
    let input = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: None,
        contents: bytemuck::cast_slice(&queries),
        usage: wgpu::BufferUsages::STORAGE,
    });
    let size = (queries.len() * std::mem::size_of::<splinetess::layout::Evaluated>()) as u64;
    let answers = device.create_buffer(&wgpu::BufferDescriptor {
        label: None,
        size,
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
        mapped_at_creation: false,
    });
    let mut encoder = device.create_command_encoder(&Default::default());
    motions.encode(device, &mut encoder, &input, &answers);
    gpu.queue.submit([encoder.finish()]);
    let got: Vec<splinetess::layout::Evaluated> =
        bytemuck::pod_collect_to_vec(&gpu.read_buffer(&answers, size).unwrap());
    for (k, (g, w)) in got.iter().zip(&want).enumerate() {
        let origin = motions.origin(queries[k].curve as usize);
        let p = glam::Vec4::from(g.position).truncate().as_dvec3() + origin;
        let q = glam::Vec4::from(w.position).truncate().as_dvec3();
        assert!(
            (p - q).length() <= 1e-5 * (1.0 + q.length()),
            "query {k}: {p} vs {q}"
        );
        assert_eq!(g.velocity, w.velocity, "query {k}");
    }
}

/// `--width`, `--height` and `--background` replace the scene's, as for `render`.
#[test]
fn canvas_flags_size_the_frames() {
    if common::gpu().is_none() {
        return;
    }
    let out = tmp("canvas.gif");
    let o = run([
        "animate",
        golden("anim.json").to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--fps",
        "2",
        "--width",
        "160",
        "--height",
        "90",
        "--background",
        "#204060",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let frames = common::gif_frames(&std::fs::read(&out).unwrap());
    assert_eq!(frames.len(), 7);
    for f in &frames {
        assert_eq!(f.buffer().dimensions(), (160, 90));
        let p = f.buffer().get_pixel(1, 89).0;
        assert!(
            p[0].abs_diff(0x20) <= 2 && p[1].abs_diff(0x40) <= 2 && p[2].abs_diff(0x60) <= 2,
            "{p:?}"
        );
    }
}
