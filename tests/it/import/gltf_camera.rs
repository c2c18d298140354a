//! `--camera NAME` (issue 26) and orthographic cameras: a glTF camera under a rotated, scaled,
//! translated parent against its pose worked out by hand (quaternions in f64), points at known
//! angles off the view axis at the pixels `tan(angle)/tan(fov/2)` predicts, an orthographic
//! square at its size in pixels (and a mover at its place), depth order along the view
//! direction, and every refusal as one line, exit 2.
//!
//! Also the tolerance, exact Béziers in the SVG, and unknown camera names and other formats
//! refused.

use crate::common;

use common::*;
use glam::DVec3;
use image::RgbaImage;
use splinetess::camera::{Camera, CameraProjection};
use splinetess::kind::KindName;
use splinetess::Scene;
use std::path::PathBuf;

// ---- The file ----

/// The rig's rotation: 90° about z; its translation and uniform scale.
const RIG_Q: [f64; 4] = [
    0.0,
    0.0,
    std::f64::consts::FRAC_1_SQRT_2,
    std::f64::consts::FRAC_1_SQRT_2,
];
const RIG_T: [f64; 3] = [1.0, 2.0, 3.0];
const RIG_S: f64 = 2.0;
/// The perspective camera node's own pose (under the rig): 30° about x.
const EYE_T: [f64; 3] = [0.0, -1.0, 0.5];
const YFOV: f32 = 0.8;
const ASPECT: f32 = 1.5;
/// The orthographic camera node (under the rig): no rotation.
const TOP_T: [f64; 3] = [0.0, 0.0, 20.0];
const XMAG: f32 = 4.0;
const YMAG: f32 = 2.0;

fn eye_q() -> [f64; 4] {
    let h = 15f64.to_radians();
    [h.sin(), 0.0, 0.0, h.cos()]
}

/// Rotates `v` by the unit quaternion `q = [x, y, z, w]`: `v + 2w(q⃗×v) + 2q⃗×(q⃗×v)`.
fn rotate(q: [f64; 4], v: DVec3) -> DVec3 {
    let u = DVec3::new(q[0], q[1], q[2]);
    let t = 2.0 * u.cross(v);
    v + q[3] * t + u.cross(t)
}

/// A node's world point under the rig: `T_rig + R_rig·(s·(T + R·p))`.
fn under_rig(t: [f64; 3], q: [f64; 4], p: DVec3) -> DVec3 {
    DVec3::from(RIG_T) + rotate(RIG_Q, RIG_S * (DVec3::from(t) + rotate(q, p)))
}

/// A glTF with an animated node (a curve to import), a rig holding the perspective camera
/// `wide` (node `eye node`) and the orthographic `plan` (node `top node`), and an unnamed
/// perspective camera on the node `side`; `cameras: false` leaves the cameras and the rig out.
fn gltf(dir: &str, cameras: bool) -> PathBuf {
    let dir = fresh_dir(dir);
    let mut bin = Vec::new();
    for k in [0f32, 1.0] {
        bin.extend(k.to_le_bytes());
    }
    for v in [0f32, 0.0, 0.0, 1.0, 0.0, 0.0] {
        bin.extend(v.to_le_bytes());
    }
    std::fs::write(dir.join("cam.bin"), &bin).unwrap();
    let f = |a: &[f64]| {
        a.iter()
            .map(|x| format!("{x:?}"))
            .collect::<Vec<_>>()
            .join(",")
    };
    // The perspective camera's node is animated too: the camera keeps its rest pose.
    let (nodes, cams, moving) = if cameras {
        (
            format!(
                r#",{{"name":"rig","translation":[{}],"rotation":[{}],"scale":[{s},{s},{s}],"children":[2,3]}},
                {{"name":"eye node","translation":[{}],"rotation":[{}],"camera":0}},
                {{"name":"top node","translation":[{}],"camera":1}},
                {{"name":"side","translation":[0,-30,0],"rotation":[{}],"camera":2}}"#,
                f(&RIG_T),
                f(&RIG_Q),
                f(&EYE_T),
                f(&eye_q()),
                f(&TOP_T),
                f(&[
                    std::f64::consts::FRAC_1_SQRT_2,
                    0.0,
                    0.0,
                    std::f64::consts::FRAC_1_SQRT_2
                ]),
                s = RIG_S
            ),
            format!(
                r#","cameras":[
                {{"name":"wide","type":"perspective","perspective":{{"yfov":{YFOV},"aspectRatio":{ASPECT},"znear":0.1,"zfar":100}}}},
                {{"name":"plan","type":"orthographic","orthographic":{{"xmag":{XMAG},"ymag":{YMAG},"znear":0.1,"zfar":100}}}},
                {{"type":"perspective","perspective":{{"yfov":1.0,"znear":0.1}}}}]"#
            ),
            r#",{"sampler":0,"target":{"node":2,"path":"translation"}}"#,
        )
    } else {
        (String::new(), String::new(), "")
    };
    let json = format!(
        r#"{{"asset":{{"version":"2.0"}},
        "buffers":[{{"uri":"cam.bin","byteLength":{}}}],
        "bufferViews":[{{"buffer":0,"byteOffset":0,"byteLength":8}},{{"buffer":0,"byteOffset":8,"byteLength":24}}],
        "accessors":[{{"bufferView":0,"componentType":5126,"count":2,"type":"SCALAR","min":[0],"max":[1]}},
                     {{"bufferView":1,"componentType":5126,"count":2,"type":"VEC3"}}],
        "nodes":[{{"name":"mover"}}{nodes}],
        "animations":[{{"channels":[{{"sampler":0,"target":{{"node":0,"path":"translation"}}}}{moving}],
                        "samplers":[{{"input":0,"output":1,"interpolation":"LINEAR"}}]}}]{cams}}}"#,
        bin.len()
    );
    let path = dir.join("cam.gltf");
    std::fs::write(&path, json).unwrap();
    path
}

/// The eye, unit view direction and unit up of a camera.
fn frame(c: &Camera) -> (DVec3, DVec3, DVec3) {
    let eye = DVec3::from(c.eye);
    (
        eye,
        (DVec3::from(c.target) - eye).normalize(),
        DVec3::from(c.up).normalize(),
    )
}

fn close(a: DVec3, b: DVec3, tol: f64) -> bool {
    (a - b).length() <= tol
}

// ---- The pose ----

#[test]
fn a_perspective_camera_takes_its_nodes_world_pose_and_field_of_view() {
    let scene = import(&gltf("pose", true), &["--camera", "wide"]);
    let cam = scene.camera.expect("a camera");
    assert_eq!(cam.projection, CameraProjection::Perspective);
    assert_eq!(cam.height, None);
    let (eye, dir, up) = frame(&cam);
    // glTF cameras look down −z with +y up; the file's values are f32.
    let want_eye = under_rig(EYE_T, eye_q(), DVec3::ZERO);
    let want_dir = rotate(RIG_Q, rotate(eye_q(), DVec3::NEG_Z));
    let want_up = rotate(RIG_Q, rotate(eye_q(), DVec3::Y));
    assert!(close(eye, want_eye, 1e-6), "{eye} vs {want_eye}");
    assert!(close(dir, want_dir, 1e-6), "{dir} vs {want_dir}");
    assert!(close(up, want_up, 1e-6), "{up} vs {want_up}");
    assert!(
        (DVec3::from(cam.up).length() - 1.0).abs() < 1e-12,
        "up is a unit vector"
    );
    // The target is one unit ahead on the view axis.
    assert!((DVec3::from(cam.target) - eye).length() - 1.0 < 1e-12);
    let fov = cam.fov_y.expect("fov_y");
    assert!((fov - f64::from(YFOV).to_degrees()).abs() < 1e-9, "{fov}");
    // aspectRatio 1.5 sets the image: the default height, the width by the aspect.
    assert_eq!((scene.width, scene.height), (Some(768), Some(512)));
    // The curves are imported as without --camera: the mover's and the camera node's own
    // (its animation moves it from its rest pose; the camera stays there).
    assert_eq!(scene.curves.len(), 2);
    assert_eq!(scene.curves[1].label.as_deref(), Some("eye node"));
    assert_eq!(
        import(&gltf("pose-plain", true), &[]).camera,
        None,
        "no camera unless asked"
    );
}

#[test]
fn a_camera_is_found_by_its_nodes_name_and_an_orthographic_one_by_its_magnification() {
    let file = gltf("names", true);
    let side = import(&file, &["--camera", "side"]);
    let cam = side.camera.unwrap();
    assert!((cam.fov_y.unwrap() - 1f64.to_degrees()).abs() < 1e-9);
    // Without an aspectRatio the image keeps the scene's size.
    assert_eq!((side.width, side.height), (None, None));
    let (eye, dir, _) = frame(&cam);
    let q = [
        std::f64::consts::FRAC_1_SQRT_2,
        0.0,
        0.0,
        std::f64::consts::FRAC_1_SQRT_2,
    ];
    assert!(close(eye, DVec3::new(0.0, -30.0, 0.0), 1e-9), "{eye}");
    assert!(close(dir, rotate(q, DVec3::NEG_Z), 1e-6), "{dir}");

    let plan = import(&file, &["--camera", "plan"]);
    let cam = plan.camera.unwrap();
    assert_eq!(cam.projection, CameraProjection::Orthographic);
    assert_eq!(cam.fov_y, None);
    assert_eq!(cam.height, Some(2.0 * f64::from(YMAG)));
    assert_eq!((plan.width, plan.height), (Some(1024), Some(512)));
    let (eye, dir, up) = frame(&cam);
    assert!(close(
        eye,
        under_rig(TOP_T, [0.0, 0.0, 0.0, 1.0], DVec3::ZERO),
        1e-6
    ));
    assert!(close(dir, DVec3::NEG_Z, 1e-6) && close(up, rotate(RIG_Q, DVec3::Y), 1e-6));
    // The camera node's own name finds the same camera.
    assert_eq!(import(&file, &["--camera", "top node"]).camera, Some(cam));
}

// ---- Pixels ----

/// Each channel's ink centroid (pixel centres at +½) and its total coverage in pixels.
fn ink(img: &RgbaImage, channel: usize) -> ([f64; 2], f64) {
    let (mut sx, mut sy, mut s) = (0.0, 0.0, 0.0);
    for (x, y, p) in img.enumerate_pixels() {
        let w = p[channel] as f64 / 255.0;
        sx += w * (x as f64 + 0.5);
        sy += w * (y as f64 + 0.5);
        s += w;
    }
    assert!(s > 0.0, "no ink in channel {channel}");
    ([sx / s, sy / s], s)
}

/// Renders `camera` with `curves` (JSON objects) on black at `size`.
fn render(name: &str, camera: &Camera, size: [u32; 2], curves: &[String]) -> RgbaImage {
    let json = format!(
        r##"{{"width": {}, "height": {}, "background": "#000000", "camera": {},
            "curves": [{}]}}"##,
        size[0],
        size[1],
        serde_json::to_string(camera).unwrap(),
        curves.join(",")
    );
    let scene = tmp(&format!("{name}.json"));
    std::fs::write(&scene, json).unwrap();
    let png = tmp(&format!("{name}.png"));
    run_to("render", &scene, &png);
    read_png(&png)
}

/// A straight stroke from `a` to `b`, 3 px wide, in `color`.
fn line(a: DVec3, b: DVec3, color: &str) -> String {
    format!(
        r#"{{"kind": "linear", "points": [[{}, {}, {}], [{}, {}, {}]], "width": 3, "color": "{color}"}}"#,
        a.x, a.y, a.z, b.x, b.y, b.z
    )
}

#[test]
fn points_off_the_view_axis_land_where_the_tangent_of_their_angle_says() {
    let cam = import(&gltf("pixels", true), &["--camera", "wide"])
        .camera
        .unwrap();
    let (eye, dir, up) = frame(&cam);
    let right = dir.cross(up).normalize();
    let up = right.cross(dir);
    let (w, h) = (240.0, 160.0);
    let t = (f64::from(YFOV) / 2.0).tan();
    // Short segments across the view axis (each at one depth, so mapped without distortion):
    // red on the axis, green 15° above it, blue 20° right of it, 10 units away.
    let at = |a: f64, b: f64| {
        eye + 10.0 * (dir + a.to_radians().tan() * up + b.to_radians().tan() * right)
    };
    let across = |p: DVec3, v: DVec3| (p - 0.3 * v, p + 0.3 * v);
    let (r0, r1) = across(at(0.0, 0.0), right);
    let (g0, g1) = across(at(15.0, 0.0), right);
    let (b0, b1) = across(at(0.0, 20.0), up);
    let img = render(
        "perspective",
        &cam,
        [240, 160],
        &[
            line(r0, r1, "#ff0000"),
            line(g0, g1, "#00ff00"),
            line(b0, b1, "#0000ff"),
        ],
    );
    let want = [
        [w / 2.0, h / 2.0],
        [w / 2.0, h / 2.0 - 15f64.to_radians().tan() / t * h / 2.0],
        [w / 2.0 + 20f64.to_radians().tan() / t * h / 2.0, h / 2.0],
    ];
    for (channel, want) in want.iter().enumerate() {
        let (got, _) = ink(&img, channel);
        assert!(
            (got[0] - want[0]).abs() < 0.5 && (got[1] - want[1]).abs() < 0.5,
            "channel {channel}: ink centre {got:?}, predicted {want:?}"
        );
    }
}

/// A filled square of side `side` centred at `c`, spanned by `u` and `v`, in `color`.
fn square(c: DVec3, u: DVec3, v: DVec3, side: f64, color: &str) -> String {
    let p = |a: f64, b: f64| {
        let q = c + 0.5 * side * (a * u + b * v);
        format!("[{}, {}, {}]", q.x, q.y, q.z)
    };
    format!(
        r#"{{"kind": "linear", "ends": "closed", "points": [{}, {}, {}, {}], "fill": "{color}", "stroke": "none"}}"#,
        p(-1.0, -1.0),
        p(1.0, -1.0),
        p(1.0, 1.0),
        p(-1.0, 1.0)
    )
}

#[test]
fn an_orthographic_square_covers_its_size_in_pixels_in_front_of_and_behind_the_eye() {
    let cam = import(&gltf("ortho", true), &["--camera", "plan"])
        .camera
        .unwrap();
    let (eye, dir, up) = frame(&cam);
    let right = dir.cross(up).normalize();
    let up = right.cross(dir);
    // 200 × 100 px over a view 4 units high: 25 px per unit at every depth.
    let per_unit = 100.0 / cam.height.unwrap();
    assert_eq!(per_unit, 25.0);
    let img = render(
        "orthographic",
        &cam,
        [200, 100],
        &[
            // Red: 1 unit, on the axis 5 units ahead; green: 0.8 units, 1.5 units to the
            // right and 3 units behind the eye (an orthographic view keeps it).
            square(eye + 5.0 * dir, right, up, 1.0, "#ff0000"),
            square(eye - 3.0 * dir + 1.5 * right, right, up, 0.8, "#00ff00"),
        ],
    );
    let (centre, area) = ink(&img, 0);
    assert!(
        (centre[0] - 100.0).abs() < 0.25 && (centre[1] - 50.0).abs() < 0.25,
        "{centre:?}"
    );
    assert!(
        (area - 625.0).abs() < 625.0 * 0.02,
        "red area {area} px², not 25²"
    );
    let (centre, area) = ink(&img, 1);
    assert!(
        (centre[0] - 137.5).abs() < 0.25 && (centre[1] - 50.0).abs() < 0.25,
        "{centre:?}"
    );
    assert!(
        (area - 400.0).abs() < 400.0 * 0.02,
        "green area {area} px², not 20²"
    );
}

#[test]
fn an_orthographic_view_sorts_by_depth_tolerates_by_height_and_writes_exact_beziers() {
    // Looking down −z from the origin: `far` lies 4 units ahead on the axis, `near` 1 unit
    // ahead but 10 units aside, so it is farther from the eye yet nearer along the view.
    let json = r##"{"width": 100, "height": 50,
        "camera": {"eye": [0, 0, 0], "target": [0, 0, -1], "up": [0, 1, 0],
                   "projection": "orthographic", "height": 20},
        "curves": [
          {"kind": "linear", "points": [[9, 0, -1], [11, 0, -1]], "color": "#ff0000", "label": "near"},
          {"kind": "bezier", "points": [[-1, 0, -4], [0, 3, -4], [2, 1, -4], [2, 0, -4]], "label": "far"}]}"##;
    let scene = common::scene(json);
    let order: Vec<_> = splinetess::picture::drawn_curves(&scene)
        .iter()
        .map(|c| c.kind)
        .collect();
    // `far` (the Bézier) first: farthest along the view (by the distance to the eye, `near`
    // would be).
    assert_eq!(order, [KindName::Bezier, KindName::Linear]);
    // Tolerances are pixels of the view: 20 units over 50 px, at any depth.
    for c in &scene.curves {
        assert_eq!(
            c.sampling,
            splinetess::scene::Sampling::Tolerance(0.1 * (20.0 / 50.0))
        );
    }
    // The map to pixels is affine: the Bézier is written as one.
    let file = tmp("exact.json");
    std::fs::write(&file, json).unwrap();
    let svg = tmp("exact.svg");
    run_to("render", &file, &svg);
    let text = std::fs::read_to_string(&svg).unwrap();
    // P₁ = (0, 3) is 2.5 px per unit from the centre (50, 25): (50, 17.5).
    assert!(
        text.contains(r#"d="M47.5 25C50 17.5 55"#),
        "no cubic Bézier in {text}"
    );
}

// ---- The scene format ----

#[test]
fn orthographic_fields_are_checked_and_old_cameras_mean_what_they_meant() {
    let with = |camera: &str| {
        format!(
            r#"{{"camera": {{"eye": [0, 0, 5], "target": [0, 0, 0], "up": [0, 1, 0]{camera}}},
                "curves": [{{"kind": "linear", "points": [[0, 0], [1, 1]]}}]}}"#
        )
    };
    let check = |camera: &str, needle: &str| {
        let file = tmp("bad-camera.json");
        std::fs::write(&file, with(camera)).unwrap();
        let o = run([
            "render".as_ref(),
            file.as_os_str(),
            "-o".as_ref(),
            tmp("bad.png").as_os_str(),
        ]);
        assert_error(&o, 2, needle);
    };
    check(
        r#", "projection": "orthographic""#,
        "an orthographic camera needs `height`",
    );
    check(
        r#", "projection": "orthographic", "height": 0"#,
        "height must be a finite number of scene units above 0",
    );
    check(
        r#", "projection": "orthographic", "height": 2, "fov_y": 30"#,
        "fov_y is for a perspective camera",
    );
    check(r#", "height": 2"#, "height is for an orthographic camera");
    check(r#", "projection": "fisheye""#, "fisheye");
    // A camera without `projection` is the perspective one it always was, fov_y 45 by default.
    let old = Scene::from_json(&with("")).unwrap();
    let cam = old.camera.unwrap();
    assert_eq!(cam.projection, CameraProjection::Perspective);
    assert_eq!(cam.fov_y(), 45.0);
    assert_eq!(
        cam.view_projection(1.0, DVec3::ZERO, 1.0),
        Camera::perspective([0.0, 0.0, 5.0], [0.0; 3], [0.0, 1.0, 0.0], 45.0).view_projection(
            1.0,
            DVec3::ZERO,
            1.0
        )
    );
    // And it is written back as it was read: no new fields.
    let back = serde_json::to_value(Scene::from_json(&with(r#", "fov_y": 30"#)).unwrap()).unwrap();
    assert_eq!(
        back["camera"],
        serde_json::json!({"eye": [0.0, 0.0, 5.0], "target": [0.0, 0.0, 0.0], "up": [0.0, 1.0, 0.0], "fov_y": 30.0})
    );
}

// ---- Refusals ----

#[test]
fn unknown_names_missing_cameras_and_other_formats_are_one_line() {
    let file = gltf("refusals", true);
    let o = run([
        "import".as_ref(),
        file.as_os_str(),
        "--camera".as_ref(),
        "nope".as_ref(),
    ]);
    assert_error(&o, 2, "no camera named `nope`");
    let e = stderr_clean(&o);
    for name in ["`wide`", "`eye node`", "`plan`", "`top node`", "`side`"] {
        assert!(e.contains(name), "{name} not listed: {e}");
    }
    // The commands that read the file directly take the flag too (`check` lists the problem
    // on standard output).
    let png = tmp("refused.png");
    let o = run([
        "render".as_ref(),
        file.as_os_str(),
        "--camera".as_ref(),
        "nope".as_ref(),
        "-o".as_ref(),
        png.as_os_str(),
    ]);
    assert_error(&o, 2, "no camera named `nope`");
    let o = run([
        "check".as_ref(),
        file.as_os_str(),
        "--camera".as_ref(),
        "nope".as_ref(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stdout(&o).contains("no camera named `nope`"),
        "{}",
        stdout(&o)
    );

    let bare = gltf("no-cameras", false);
    let o = run([
        "import".as_ref(),
        bare.as_os_str(),
        "--camera".as_ref(),
        "wide".as_ref(),
    ]);
    assert_error(&o, 2, "the file has no cameras");

    let gpx = tmp("track.gpx");
    std::fs::write(
        &gpx,
        r#"<gpx version="1.1"><trk><trkseg><trkpt lat="1" lon="2"/><trkpt lat="1.001" lon="2"/></trkseg></trk></gpx>"#,
    )
    .unwrap();
    let o = run([
        "import".as_ref(),
        gpx.as_os_str(),
        "--camera".as_ref(),
        "wide".as_ref(),
    ]);
    assert_error(&o, 2, "--camera picks a camera of a glTF file");
    // A scene JSON refuses import flags, --camera among them.
    let json = tmp("plain.json");
    std::fs::write(
        &json,
        r#"{"curves": [{"kind": "linear", "points": [[0, 0], [1, 1]]}]}"#,
    )
    .unwrap();
    let o = run([
        "render".as_ref(),
        json.as_os_str(),
        "--camera".as_ref(),
        "wide".as_ref(),
        "-o".as_ref(),
        png.as_os_str(),
    ]);
    assert_error(&o, 2, "import flags");
}

#[test]
fn a_mover_seen_orthographically_is_where_the_view_puts_it() {
    // 2.5 px per unit around the image centre (50, 25); the mover starts at (−5, 2, −3).
    let scene = tmp("ortho-mover.json");
    std::fs::write(
        &scene,
        r##"{"width": 100, "height": 50, "background": "#000000",
            "camera": {"eye": [0, 0, 0], "target": [0, 0, -1], "up": [0, 1, 0],
                       "projection": "orthographic", "height": 20},
            "curves": [{"kind": "linear", "points": [[-5, 2, -3], [5, 2, -3]], "times": [0, 1],
                        "color": "#0000ff", "mover": {"color": "#ff0000"}}]}"##,
    )
    .unwrap();
    let frames = fresh_dir("ortho-mover-frames");
    let o = run([
        "animate".as_ref(),
        scene.as_os_str(),
        "-o".as_ref(),
        tmp("ortho-mover.gif").as_os_str(),
        "--fps".as_ref(),
        "2".as_ref(),
        "--frames-dir".as_ref(),
        frames.as_os_str(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let first = read_png(&frames.join("frame_00000.png"));
    let (centre, _) = ink(&first, 0);
    assert!(
        (centre[0] - 37.5).abs() < 0.5 && (centre[1] - 20.0).abs() < 0.5,
        "the mover at {centre:?}, not (37.5, 20)"
    );
}
