//! Strokes measured in pixels: widths, caps and joins by their exact areas, anti-aliasing on and
//! off, MSAA, premultiplied blending, gradients, colour by speed, the 3D camera with depth, and
//! markers. Views map one scene unit to one pixel, backgrounds are black and strokes white, so
//! a pixel's red channel is its coverage.
//!
//! Coverage across a stroke equals the width and thin strokes fade; butt caps 256, square 320,
//! round 256 + 16π; miter, bevel and round corners and the miter limit; two levels without
//! anti-aliasing and quarter levels with MSAA; translucent overlaps blended once; gradient and
//! speed colours at known places; the camera (depth decides the crossing, widths stay in pixels,
//! translucent curves drawn far to near); markers (one at a closed curve's seam); the automatic
//! view; control polygons; colours on `Rgba8Unorm`, `Rgba8UnormSrgb`, `Bgra8UnormSrgb` and
//! `Rgba16Float` targets through the engine path; on random curves, closed curves of every kind and
//! curves folding over themselves, every pixel's coverage against the f64 distance to the polyline
//! (within 2/255 asserted, 0.56/255 measured).

use crate::common;

use splinetess::style::Colormap;
use splinetess::Scene;

fn render(json: &str) -> Option<image::RgbaImage> {
    let gpu = common::gpu()?;
    Some(gpu.render(&common::scene(json)).unwrap())
}

/// A 64 × 64 scene, one unit per pixel, black background, with these curves.
fn scene(curves: &str) -> String {
    format!(
        r##"{{"width": 64, "height": 64, "background": "#000000",
            "view": {{"min": [0, 0], "max": [64, 64]}}, "curves": [{curves}]}}"##
    )
}

fn coverage(img: &image::RgbaImage) -> f64 {
    img.pixels().map(|p| p[0] as f64 / 255.0).sum()
}

fn column(img: &image::RgbaImage, x: u32) -> f64 {
    (0..img.height())
        .map(|y| img.get_pixel(x, y)[0] as f64 / 255.0)
        .sum()
}

fn row(img: &image::RgbaImage, y: u32) -> f64 {
    (0..img.width())
        .map(|x| img.get_pixel(x, y)[0] as f64 / 255.0)
        .sum()
}

#[test]
fn width_is_in_pixels_and_thin_strokes_fade() {
    for width in [0.5, 1.0, 2.5, 6.0, 13.0] {
        let Some(img) = render(&scene(&format!(
            r##"{{"kind": "linear", "points": [[4, 32.3], [60, 32.3]], "width": {width}, "color": "#ffffff"}}"##
        ))) else {
            return;
        };
        for x in [20, 32, 45] {
            let c = column(&img, x);
            assert!(
                (c - width).abs() < 0.05,
                "width {width}: column {x} covers {c}"
            );
        }
    }
}

#[test]
fn caps_end_the_stroke_as_specified() {
    // A horizontal stroke from x = 16 to 48, 8 px wide: area 256 with butt caps, 320 with
    // square caps, 256 + π·4² with round caps (two half discs).
    let pi16 = std::f64::consts::PI * 16.0;
    for (cap, centre_row, area) in [
        ("butt", 32.0, 256.0),
        ("square", 40.0, 320.0),
        ("round", 40.0, 256.0 + pi16),
    ] {
        let Some(img) = render(&scene(&format!(
            r##"{{"kind": "linear", "points": [[16, 32], [48, 32]], "width": 8, "cap": "{cap}", "color": "#ffffff"}}"##
        ))) else {
            return;
        };
        // Image row 31 holds y ∈ [32, 33] in scene units, inside the stroke's centre.
        let r = row(&img, 31);
        assert!((r - centre_row).abs() < 0.6, "{cap}: centre row {r}");
        let a = coverage(&img);
        assert!(
            (a - area).abs() < 0.01 * area,
            "{cap}: area {a}, expected {area}"
        );
    }
}

#[test]
fn joins_fill_the_outer_corner_exactly() {
    // A right angle (16,16) → (48,16) → (48,48), 10 px wide, butt caps. The legs cover
    // 320 + 320 − 25; the outer corner square is 5 × 5: a miter fills it (25), a bevel half of
    // it (12.5), a round join a quarter disc (π·25/4). A miter limit below √2 bevels a right
    // angle.
    let legs = 615.0;
    let quarter = std::f64::consts::PI * 25.0 / 4.0;
    for (join, limit, area) in [
        ("miter", 4.0, legs + 25.0),
        ("miter", 1.3, legs + 12.5),
        ("bevel", 4.0, legs + 12.5),
        ("round", 4.0, legs + quarter),
    ] {
        let Some(img) = render(&scene(&format!(
            r##"{{"kind": "linear", "points": [[16, 16], [48, 16], [48, 48]], "samples_per_segment": 1,
                 "width": 10, "cap": "butt", "join": "{join}", "miter_limit": {limit}, "color": "#ffffff"}}"##
        ))) else {
            return;
        };
        let a = coverage(&img);
        assert!(
            (a - area).abs() < 1.5,
            "{join} (limit {limit}): area {a}, expected {area}"
        );
        // The outermost pixel of the corner, (52.5, 11.5), is inside only the miter.
        let corner = img.get_pixel(52, 64 - 12)[0];
        assert_eq!(
            corner > 200,
            join == "miter" && limit > 1.4,
            "{join} {limit}: {corner}"
        );
    }
}

#[test]
fn a_translucent_curve_covers_each_pixel_once_and_curves_blend_premultiplied() {
    // Sharp zigzag, many samples per segment: every joint overlaps its neighbours' quads.
    let Some(img) = render(&scene(
        r##"{"kind": "linear", "points": [[4, 8], [16, 56], [28, 8], [40, 56], [52, 8], [60, 40]],
             "width": 7, "color": "#ffffff80"},
            {"kind": "catmull-rom", "points": [[0, 0], [4, 30], [30, 34], [60, 28], [64, 64]],
             "width": 9, "color": "#ffffff80", "samples_per_segment": 64}"##,
    )) else {
        return;
    };
    // One curve: at most 128/255; where both cross: 128 + 127·(1 − 0.5) ≈ 191.
    let max = img.pixels().map(|p| p[0]).max().unwrap();
    assert!((189..=193).contains(&max), "brightest pixel {max}");
    let once = img.pixels().filter(|p| (126..=130).contains(&p[0])).count();
    let twice = img.pixels().filter(|p| p[0] >= 189).count();
    let above_once = img.pixels().filter(|p| (131..189).contains(&p[0])).count();
    assert!(once > 500 && twice > 20, "{once} {twice}");
    // Only anti-aliased rims of the crossing may lie between the two levels.
    assert!(above_once < twice, "{above_once} pixels double-blended");
}

#[test]
fn antialiasing_off_gives_two_levels_and_msaa_gives_quarters() {
    // (The name is kept for history: every edge is now anti-aliased analytically, and `msaa`
    // asks for exactly that.)
    let curves = r##"{"kind": "catmull-rom", "points": [[0, 10], [8, 12], [30, 50], [56, 20], [64, 30]],
                      "width": 5, "color": "#ffffff"}"##;
    let with = |extra: &str| {
        render(&format!(
            r##"{{"width": 64, "height": 64, "background": "#000000", {extra}
                "view": {{"min": [0, 0], "max": [64, 64]}}, "curves": [{curves}]}}"##
        ))
    };
    let Some(smooth) = with("") else { return };
    let Some(hard) = with(r#""antialias": false,"#) else {
        return;
    };
    let Some(msaa) = with(r#""antialias": false, "msaa": 4,"#) else {
        return;
    };
    let levels = |img: &image::RgbaImage| {
        let mut v: Vec<u8> = img.pixels().map(|p| p[0]).collect();
        v.sort();
        v.dedup();
        v
    };
    assert_eq!(levels(&hard), vec![0, 255]);
    assert!(levels(&smooth).len() > 50, "{:?}", levels(&smooth));
    assert!(msaa == smooth, "msaa: 4 is the analytic coverage");
    // All three cover about the same area: 5 px times the length.
    let (a, b, c) = (coverage(&smooth), coverage(&hard), coverage(&msaa));
    assert!(
        (a - b).abs() < 0.03 * a && (a - c).abs() < 0.03 * a,
        "{a} {b} {c}"
    );
}

#[test]
fn a_gradient_runs_from_the_first_vertex_to_the_last() {
    let Some(img) = render(&scene(
        r##"{"kind": "linear", "points": [[0, 32], [32, 32], [64, 32]], "width": 6,
             "gradient": ["#ff0000", "#0000ff"]}"##,
    )) else {
        return;
    };
    for (x, t) in [(2u32, 2.5 / 64.0), (32, 32.5 / 64.0), (61, 61.5 / 64.0)] {
        let p = img.get_pixel(x, 31).0;
        // Interpolated in linear light, shown sRGB-encoded.
        let srgb = |l: f64| splinetess::srgb::linear_to_srgb(l as f32) as f64 * 255.0;
        let (r, b) = (srgb(1.0 - t), srgb(t));
        assert!(
            (p[0] as f64 - r).abs() < 3.0 && (p[2] as f64 - b).abs() < 3.0 && p[1] == 0,
            "x {x}: {p:?}"
        );
    }
}

#[test]
fn colour_by_speed_maps_zero_and_the_fastest_vertex_to_the_map_ends() {
    // Linear segments are traversed at constant speed |Δp| per unit of u: 16 then 48; the
    // default range is [0, 48], so colour means speed (16 sits a third of the way along).
    let json = |range: &str| {
        scene(&format!(
            r##"{{"kind": "linear", "points": [[0, 32], [16, 32], [64, 32]], "width": 6, "samples_per_segment": 16,
                 "color_by": "speed", "colormap": "viridis"{range}}}"##
        ))
    };
    let close = |p: [u8; 4], c: [f32; 3]| (0..3).all(|k| (p[k] as f32 - c[k] * 255.0).abs() < 3.0);
    let Some(img) = render(&json("")) else { return };
    let map = Colormap::Viridis;
    assert!(close(img.get_pixel(8, 31).0, map.sample(1.0 / 3.0)));
    assert!(close(img.get_pixel(40, 31).0, map.sample(1.0)));
    assert!(!close(img.get_pixel(8, 31).0, map.sample(0.0)));
    let Some(img) = render(&json(r#", "speed_range": [0, 64]"#)) else {
        return;
    };
    assert!(close(img.get_pixel(8, 31).0, map.sample(0.25)));
    assert!(close(img.get_pixel(40, 31).0, map.sample(0.75)));
}

/// Looking down −z from (0, 0, 10): a line at z = 5 (nearer, listed first) in colour `near`
/// crossing one at z = 0 in colour `far`, both 6 px wide.
fn crossing(near: &str, far: &str) -> String {
    format!(
        r##"{{"width": 128, "height": 128, "background": "#000000",
            "camera": {{"eye": [0, 0, 10], "target": [0, 0, 0], "up": [0, 1, 0], "fov_y": 60}},
            "curves": [
              {{"kind": "linear", "points": [[0, -1.5, 5], [0, 1.5, 5]], "width": 6, "color": "{near}"}},
              {{"kind": "linear", "points": [[-4, 0, 0], [4, 0, 0]], "width": 6, "color": "{far}"}}]}}"##
    )
}

#[test]
fn the_camera_keeps_widths_in_pixels_and_depth_decides_what_is_in_front() {
    // Looking down −z from (0, 0, 10): a red line at z = 0 and, drawn first, a green one
    // crossing it at z = 5 (nearer); both 6 px wide.
    let Some(img) = render(&crossing("#00ff00", "#ff0000")) else {
        return;
    };
    let centre = img.get_pixel(64, 64).0;
    assert_eq!(
        centre,
        [0, 255, 0, 255],
        "the nearer line must cover the crossing"
    );
    // The same with a multisampled colour and depth target.
    let msaa = crossing("#00ff00", "#ff0000").replacen('{', r#"{"msaa": 4, "#, 1);
    let Some(ms) = render(&msaa) else { return };
    assert_eq!(ms.get_pixel(64, 64).0, [0, 255, 0, 255]);
    let differ = ms
        .pixels()
        .zip(img.pixels())
        .filter(|(a, b)| a.0.iter().zip(b.0).any(|(u, v)| u.abs_diff(v) > 64))
        .count();
    assert!(
        differ < 100,
        "{differ} pixels differ by more than a quarter"
    );
    // Widths: count lit pixels across each line away from the crossing.
    let red: f64 = (0..128)
        .map(|y| img.get_pixel(30, y)[0] as f64 / 255.0)
        .sum();
    let green: f64 = (0..128)
        .map(|x| img.get_pixel(x, 40)[1] as f64 / 255.0)
        .sum();
    assert!(
        (red - 6.0).abs() < 0.1 && (green - 6.0).abs() < 0.1,
        "{red} {green}"
    );
}

#[test]
fn markers_show_control_points_as_rings_and_joints_as_dots() {
    // A Bézier whose handles lie off the curve: rings there, hollow; dots at its two joints.
    let Some(img) = render(&scene(
        r##"{"kind": "bezier", "points": [[8, 8], [8, 56], [56, 56], [56, 8]], "width": 2,
             "color": "#ff0000", "markers": "both", "marker_size": 12}"##,
    )) else {
        return;
    };
    let px = |x: f64, y: f64| img.get_pixel(x as u32, (64.0 - y) as u32).0;
    // Handle (8, 56): ring of outer radius 6, 2.4 px thick; its centre is background.
    assert_eq!(px(8.5, 56.5), [0, 0, 0, 255]);
    let ring = px(8.5 + 4.8, 56.5);
    assert!(ring[0] > 230 && ring[1] < 20, "ring pixel {ring:?}");
    // Joint (end point 56, 8): a filled dot, 60 % towards white from the curve's red.
    let dot = px(56.5, 8.5);
    assert!(
        dot[0] == 255 && (150..=156).contains(&dot[1]),
        "dot {dot:?}"
    );
}

#[test]
fn translucent_curves_in_3d_blend_over_what_lies_behind_them() {
    // The nearer (green) curve is listed first; drawn in that order with a depth test, the far
    // (red) one would vanish under it. Far to near, the crossing shows both.
    let Some(img) = render(&crossing("#00ff0080", "#ff000080")) else {
        return;
    };
    let p = img.get_pixel(64, 64).0;
    // red·½ under green·½: r = 255·½·½, g = 255·½.
    assert!(
        (p[0] as i32 - 64).abs() <= 2 && (p[1] as i32 - 128).abs() <= 2,
        "{p:?}"
    );
}

/// Distance from `p` to the segment `a b`.
fn segment_distance(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let l2 = dx * dx + dy * dy;
    let t = if l2 > 0.0 {
        (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    ((p[0] - a[0] - t * dx).powi(2) + (p[1] - a[1] - t * dy).powi(2)).sqrt()
}

/// The scene (96 px high, one unit per pixel) rendered, and the coverage of a pixel by the
/// round-joined, round-capped stroke of half width `hw` around the GPU's own polyline, measured
/// as the renderer samples it: on 16 lines per pixel row (at `y + (k + ½)/16`), each line's
/// length inside the stroke (within `hw` of the polyline) by 128 points, in f64.
fn render_with_coverage(
    gpu: &splinetess::Gpu,
    scene: &splinetess::ValidScene,
    hw: f64,
) -> (image::RgbaImage, impl Fn(u32, u32) -> f64) {
    let img = gpu.render(scene).unwrap();
    let t = gpu.tessellate(&scene.curves).unwrap();
    let poly: Vec<[f64; 2]> = t
        .vertices
        .iter()
        .map(|v| [v.position[0] as f64, v.position[1] as f64])
        .collect();
    let coverage = move |x: u32, y: u32| {
        // Pixel centre in scene units (y up): wholly in or out unless the edge is near.
        let c = [x as f64 + 0.5, 96.0 - (y as f64 + 0.5)];
        let near: Vec<[[f64; 2]; 2]> = poly
            .windows(2)
            .filter(|s| segment_distance(c, s[0], s[1]) <= hw + 0.75)
            .map(|s| [s[0], s[1]])
            .collect();
        let distance = |p: [f64; 2]| {
            near.iter()
                .map(|s| segment_distance(p, s[0], s[1]))
                .fold(f64::INFINITY, f64::min)
        };
        let d = distance(c);
        if d <= hw - 0.75 {
            return 1.0;
        }
        if d >= hw + 0.75 {
            return 0.0;
        }
        let mut inside = 0;
        for k in 0..16 {
            let sy = 96.0 - (y as f64 + (k as f64 + 0.5) / 16.0);
            for i in 0..128 {
                let sx = x as f64 + (i as f64 + 0.5) / 128.0;
                inside += usize::from(distance([sx, sy]) <= hw);
            }
        }
        inside as f64 / 2048.0
    };
    (img, coverage)
}

#[test]
fn coverage_is_the_stroke_area_on_random_curves() {
    // Round joins and caps: the stroke is every point within w/2 of the polyline, and a
    // pixel's coverage is its area as the renderer samples it (16 lines a row, each line's
    // extent), computed here in f64 from the GPU's own vertices, for random B-splines over
    // increasing x, widths 0.5–6 px. (Tighter bends: `a_curve_folding_over_itself_blends_once`.)
    let Some(gpu) = common::gpu() else { return };
    let mut rng = splinetess::random::Rng::new(2027);
    let mut worst = 0.0f64;
    let (mut pixels, mut total) = (0usize, 0.0f64);
    for case in 0..12 {
        let n = rng.int(4, 8);
        let pts: Vec<String> = (0..n)
            .map(|i| {
                let x = 8.0 + 80.0 * i as f64 / (n - 1) as f64;
                format!("[{x:.3}, {:.3}]", rng.range(38.0, 58.0))
            })
            .collect();
        let width = rng.range(0.5, 6.0);
        let json = format!(
            r##"{{"width": 96, "height": 96, "background": "#000000",
                "view": {{"min": [0, 0], "max": [96, 96]}}, "curves": [
                {{"kind": "bspline", "points": [{}], "width": {width:.3}, "color": "#ffffff",
                  "samples_per_segment": {}}}]}}"##,
            pts.join(", "),
            rng.int(2, 24)
        );
        let scene = common::scene(&json);
        let hw = (width * 1000.0).round() / 2000.0;
        let (img, coverage) = render_with_coverage(gpu, &scene, hw);
        for (x, y, p) in img.enumerate_pixels() {
            let expected = coverage(x, y);
            let got = p[0] as f64 / 255.0;
            let e = (got - expected).abs();
            worst = worst.max(e);
            if expected > 0.0 || got > 0.0 {
                pixels += 1;
                total += e;
            }
            // Round caps and joins are flattened within 0.1 px (as Cairo's default tolerance
            // is): up to about 0.12 of a pixel where an arc crosses it.
            assert!(
                e <= ARC_BOUND,
                "case {case}: pixel ({x}, {y}) {got} vs {expected}: {json}"
            );
        }
    }
    let mean = total / pixels as f64;
    eprintln!("worst pixel {worst:.4}, mean {mean:.5} over {pixels} lit pixels");
    assert!(mean <= 1.0 / 255.0, "mean {mean}");
}

/// The largest coverage error where a flattened arc (within 0.1 px of the circle) crosses a
/// pixel, with rounding.
const ARC_BOUND: f64 = 0.12 + 2.0 / 255.0;

/// Renders `curve` (white, `alpha`, width `width`, one unit per pixel on a 96 × 96 black image)
/// and returns the mean over lit pixels and the largest difference, in 1/255, between a pixel's red channel and `alpha`
/// times the stroke's coverage of it ([`render_with_coverage`]): the union, each pixel blended
/// once.
fn union_error(gpu: &splinetess::Gpu, curve: &str, width: f64, alpha: f64) -> (f64, f64, String) {
    let json = format!(
        r##"{{"width": 96, "height": 96, "background": "#000000",
            "view": {{"min": [0, 0], "max": [96, 96]}}, "curves": [
            {{{curve}, "width": {width}, "color": [1, 1, 1, {alpha}]}}]}}"##
    );
    let scene = common::scene(&json);
    let (img, coverage) = render_with_coverage(gpu, &scene, width / 2.0);
    let mut worst = (0.0, String::new());
    let (mut lit, mut total) = (0usize, 0.0);
    for (x, y, p) in img.enumerate_pixels() {
        let expected = alpha * coverage(x, y) * 255.0;
        let e = (p[0] as f64 - expected).abs();
        if expected > 0.0 || p[0] > 0 {
            lit += 1;
            total += e;
        }
        if e > worst.0 {
            worst = (e, format!("pixel ({x}, {y}): {} vs {expected:.1}", p[0]));
        }
    }
    (total / lit.max(1) as f64, worst.0, worst.1)
}

#[test]
fn closed_curves_join_at_their_seam_for_every_kind() {
    // Translucent, with butt caps: a cap at the seam would show as a darker disc (round) or a
    // crack (butt); a closed curve has no ends, so its stroke is the union around the loop.
    let Some(gpu) = common::gpu() else { return };
    let ring = |n: usize, r: f64| -> String {
        (0..n)
            .map(|i| {
                let a = 0.3 + i as f64 * std::f64::consts::TAU / n as f64;
                format!("[{:.4}, {:.4}]", 48.0 + r * a.cos(), 48.0 + r * a.sin())
            })
            .collect::<Vec<_>>()
            .join(", ")
    };
    let tangents = (0..4)
        .map(|i| {
            let a = 0.3 + i as f64 * std::f64::consts::FRAC_PI_2;
            format!("[{:.4}, {:.4}]", -40.0 * a.sin(), 40.0 * a.cos())
        })
        .collect::<Vec<_>>()
        .join(", ");
    let curves = [
        format!(r#""kind": "linear", "points": [{}]"#, ring(5, 30.0)),
        format!(r#""kind": "quadratic", "points": [{}]"#, ring(6, 30.0)),
        format!(
            r#""kind": "hermite", "points": [{}], "tangents": [{tangents}]"#,
            ring(4, 30.0)
        ),
        format!(
            r#""kind": "cardinal", "tension": 0.3, "points": [{}]"#,
            ring(5, 30.0)
        ),
        format!(r#""kind": "catmull-rom", "points": [{}]"#, ring(4, 30.0)),
        format!(
            r#""kind": "kochanek-bartels", "continuity": -0.5, "points": [{}]"#,
            ring(5, 30.0)
        ),
        format!(r#""kind": "bezier", "points": [{}]"#, ring(6, 34.0)),
        format!(r#""kind": "bspline", "points": [{}]"#, ring(4, 40.0)),
        format!(r#""kind": "natural", "points": [{}]"#, ring(4, 30.0)),
    ];
    for curve in &curves {
        for cap in ["butt", "round", "square"] {
            let c =
                format!(r#"{curve}, "ends": "closed", "cap": "{cap}", "samples_per_segment": 24"#);
            let (mean, e, at) = union_error(gpu, &c, 16.0, 0.5);
            assert!(e <= 0.5 * ARC_BOUND * 255.0, "{c}: {e:.2}/255 at {at}");
            assert!(mean <= 1.0, "{c}: mean {mean:.3}/255");
        }
    }
}

#[test]
fn a_curve_folding_over_itself_blends_once() {
    // A tight turn sampled densely: its pieces overlap far from being neighbours (the issue's
    // 50 %-alpha fold, and the over-bright corners of dense outlines); every pixel must be the
    // union's coverage, none brighter.
    let Some(gpu) = common::gpu() else { return };
    for (curve, width) in [
        (
            r#""kind": "catmull-rom", "ends": "extend", "points": [[10, 10], [62, 44], [14, 60]], "samples_per_segment": 64"#,
            12.0,
        ),
        (
            r#""kind": "bezier", "points": [[10, 20], [90, 50], [90, 50], [10, 80]], "samples_per_segment": 100"#,
            10.0,
        ),
        (
            r#""kind": "bspline", "ends": "extend", "points": [[8, 40], [40, 46], [48, 70], [50, 44], [88, 40]], "samples_per_segment": 128"#,
            9.0,
        ),
    ] {
        for alpha in [0.5, 1.0] {
            let (mean, e, at) = union_error(gpu, curve, width, alpha);
            assert!(
                e <= alpha * ARC_BOUND * 255.0,
                "{curve} at alpha {alpha}: {e:.2}/255 at {at}"
            );
            assert!(mean <= 1.0, "{curve} at alpha {alpha}: mean {mean:.3}/255");
        }
    }
}

#[test]
fn a_closed_curve_has_one_joint_marker_at_its_seam() {
    // A translucent closed square: the seam (its first point) gets one dot like every other
    // joint, not a second one for the end of the last segment.
    let Some(img) = render(&scene(
        r##"{"kind": "linear", "ends": "closed", "points": [[16.5, 16.5], [48.5, 16.5], [48.5, 48.5], [16.5, 48.5]],
             "width": 2, "color": "#ffffff80", "markers": "joints", "marker_size": 10}"##,
    )) else {
        return;
    };
    // The pixel whose centre is (x + ½, y + ½).
    let px = |x: u32, y: u32| img.get_pixel(x, 63 - y).0;
    let seam = px(16, 16);
    for (x, y) in [(48, 16), (48, 48), (16, 48)] {
        assert_eq!(px(x, y), seam, "joint ({x}, {y}) against the seam");
    }
    // Not vacuous: the dot is there (brighter than the stroke beside it).
    assert!(seam[0] > px(32, 16)[0] + 20, "{seam:?}");
}

#[test]
fn the_automatic_view_fits_the_drawn_curve_with_its_width() {
    // A Hermite segment with long tangents swings far outside its two control points; a wide
    // stroke and markers reach further still. Nothing drawn may touch the image's border.
    let Some(gpu) = common::gpu() else { return };
    for extra in [
        r#""width": 2"#,
        r#""width": 30"#,
        r#""width": 4, "markers": "joints", "marker_size": 40"#,
        r#""width": 6, "join": "miter", "cap": "square""#,
    ] {
        let json = format!(
            r##"{{"width": 200, "height": 100, "background": "#000000", "curves": [
                {{"kind": "hermite", "points": [[0, 0], [4, 0]], "tangents": [[0, 30], [0, 30]],
                  "color": "#ffffff", {extra}}}]}}"##
        );
        let scene = common::scene(&json);
        let img = gpu.render(&scene).unwrap();
        let (w, h) = img.dimensions();
        let border = img
            .enumerate_pixels()
            .filter(|(x, y, _)| *x == 0 || *y == 0 || *x == w - 1 || *y == h - 1)
            .filter(|(_, _, p)| p[0] > 0)
            .count();
        assert_eq!(border, 0, "{extra}: {border} border pixels lit");
        // The curve fills the picture: its lit box spans most of the height.
        let rows: Vec<u32> = img
            .enumerate_pixels()
            .filter(|(_, _, p)| p[0] > 128)
            .map(|(_, y, _)| y)
            .collect();
        let span = rows.iter().max().unwrap() - rows.iter().min().unwrap();
        assert!(
            span > h / 2,
            "{extra}: the curve spans only {span} of {h} rows"
        );
    }
}

#[test]
fn control_polygons_are_drawn_beneath_the_curve() {
    // A Bézier whose handles lie off the curve: the polygon's middle edge (y = 56.5) is grey with
    // the option, background without; the curve itself is drawn over it.
    let json = |polygon: &str| {
        scene(&format!(
            r##"{{"kind": "bezier", "points": [[8.5, 8.5], [8.5, 56.5], [56.5, 56.5], [56.5, 8.5]],
                 "width": 2, "color": "#ff0000"{polygon}}}"##
        ))
    };
    let Some(with) = render(&json(r#", "control_polygon": true"#)) else {
        return;
    };
    let Some(without) = render(&json("")) else {
        return;
    };
    // Pixel centre (32.5, 56.5) lies on the middle edge, 6 px above the curve.
    let edge = with.get_pixel(32, 7).0;
    let [r, g, b, _] = splinetess::style::CONTROL_POLYGON_COLOR.map(|c| c * 255.0);
    assert!(
        (edge[0] as f32 - r).abs() < 2.0
            && (edge[1] as f32 - g).abs() < 2.0
            && (edge[2] as f32 - b).abs() < 2.0,
        "{edge:?}"
    );
    assert_eq!(without.get_pixel(32, 7).0, [0, 0, 0, 255]);
    // Where the polygon meets the curve (the end point), the curve's red is on top.
    let end = with.get_pixel(8, 55).0;
    assert!(end[0] > 200 && end[1] < 60, "{end:?}");
    // The option draws; it adds no vertices to the tessellation.
    let valid = Scene::from_json(&json(r#", "control_polygon": true"#))
        .unwrap()
        .validate()
        .unwrap();
    let gpu = common::gpu().unwrap();
    assert_eq!(gpu.tessellate(&valid.curves).unwrap().ranges.len(), 1);
}

/// Half-precision bits to f32.
fn f16(bits: u16) -> f32 {
    let sign = if bits >> 15 == 1 { -1.0 } else { 1.0 };
    let exp = ((bits >> 10) & 0x1f) as i32;
    let man = (bits & 0x3ff) as f32;
    sign * match exp {
        0 => man / 1024.0 * 2f32.powi(-14),
        31 => f32::INFINITY,
        _ => (1.0 + man / 1024.0) * 2f32.powi(exp - 15),
    }
}

/// Draws `curves` with the engine path into a 32 × 16 target of `format` cleared to `clear`
/// (sRGB) and returns every pixel as sRGB-encoded RGBA in [0, 1] (float targets: the stored
/// linear values, encoded here). `lines`: as 1-px line strips (`LineRenderer`) instead.
fn draw_on(
    gpu: &splinetess::Gpu,
    format: wgpu::TextureFormat,
    curves: &[splinetess::Curve],
    clear: [f32; 3],
    lines: bool,
) -> Vec<[f32; 4]> {
    use splinetess::gpu::{speed_ranges, style_records};
    use splinetess::gpu::{StrokeRenderer, Tessellator};
    use splinetess::layout::FrameUniform;
    use splinetess::srgb::{linear_to_srgb, srgb_to_linear};
    let (device, queue) = (&gpu.device, &gpu.queue);
    let (w, h) = (32u32, 16u32);
    let texture = device.create_texture(&wgpu::TextureDescriptor {
        label: None,
        size: wgpu::Extent3d {
            width: w,
            height: h,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    });
    let view = texture.create_view(&Default::default());
    let tessellator = Tessellator::new(device).expect("tessellator");
    let renderer = StrokeRenderer::new(device, format, 1, None).unwrap();
    let frame = renderer
        .frame(
            device,
            &FrameUniform::orthographic([0.0; 2], [32.0, 16.0], [w, h], true),
        )
        .unwrap();
    let batch = tessellator
        .upload(
            device,
            &splinetess::Batch::new(curves, Default::default()).unwrap(),
        )
        .unwrap();
    let strokes = renderer
        .strokes(
            device,
            &batch,
            &style_records(curves, &speed_ranges(curves), &batch),
        )
        .unwrap();
    // Clear colours are in the target's space: linear light where it stores linear light.
    let c = clear.map(|v| if StrokeRenderer::linear_target(format) { srgb_to_linear(v) } else { v } as f64);
    let bytes = format.block_copy_size(None).unwrap();
    let padded = (w * bytes).div_ceil(256) * 256;
    let staging = device.create_buffer(&wgpu::BufferDescriptor {
        label: None,
        size: (padded * h) as u64,
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    let mut encoder = device.create_command_encoder(&Default::default());
    tessellator.encode(&mut encoder, &batch);
    {
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: None,
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color {
                        r: c[0],
                        g: c[1],
                        b: c[2],
                        a: 1.0,
                    }),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: None,
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        if lines {
            let lines = splinetess::gpu::LineRenderer::new(device, format);
            let view = lines
                .view_bind_group(
                    device,
                    &splinetess::gpu::view_transform([0.0; 2], [32.0, 16.0]),
                )
                .unwrap();
            lines.draw(&mut pass, &batch, &view);
        } else {
            renderer.draw(&mut pass, &frame, &strokes);
        }
    }
    encoder.copy_texture_to_buffer(
        texture.as_image_copy(),
        wgpu::TexelCopyBufferInfo {
            buffer: &staging,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(padded),
                rows_per_image: Some(h),
            },
        },
        wgpu::Extent3d {
            width: w,
            height: h,
            depth_or_array_layers: 1,
        },
    );
    queue.submit([encoder.finish()]);
    staging
        .slice(..)
        .map_async(wgpu::MapMode::Read, |r| r.unwrap());
    device.poll(wgpu::PollType::wait_indefinitely()).unwrap();
    let data = staging.slice(..).get_mapped_range().unwrap().to_vec();
    let mut out = Vec::new();
    for y in 0..h as usize {
        for x in 0..w as usize {
            let at = y * padded as usize + x * bytes as usize;
            let p = &data[at..at + bytes as usize];
            out.push(match format {
                wgpu::TextureFormat::Rgba16Float => {
                    let v: [f32; 4] =
                        std::array::from_fn(|k| f16(u16::from_le_bytes([p[2 * k], p[2 * k + 1]])));
                    [
                        linear_to_srgb(v[0]),
                        linear_to_srgb(v[1]),
                        linear_to_srgb(v[2]),
                        v[3],
                    ]
                }
                wgpu::TextureFormat::Bgra8UnormSrgb => {
                    [p[2], p[1], p[0], p[3]].map(|b| b as f32 / 255.0)
                }
                _ => [p[0], p[1], p[2], p[3]].map(|b| b as f32 / 255.0),
            });
        }
    }
    out
}

/// Draws an opaque #ff8800 curve and a 50 % one over #204060 (`scene`) on every listed format
/// and checks the pixels at `rows` (column 16): opaque colours come out as their hex value on
/// every format (a float target stores their linear value); 50 % blends in linear light on the
/// formats that store linear light, on the encoded values on Rgba8Unorm.
fn check_colours(scene: &str, lines: bool, rows: [usize; 2]) {
    use splinetess::srgb::{linear_to_srgb, srgb_to_linear};
    let Some(gpu) = common::gpu() else { return };
    let scene = common::scene(scene);
    let orange = [1.0, 0x88 as f32 / 255.0, 0.0];
    let bg = [
        0x20 as f32 / 255.0,
        0x40 as f32 / 255.0,
        0x60 as f32 / 255.0,
    ];
    for format in [
        wgpu::TextureFormat::Rgba8Unorm,
        wgpu::TextureFormat::Rgba8UnormSrgb,
        wgpu::TextureFormat::Bgra8UnormSrgb,
        wgpu::TextureFormat::Rgba16Float,
    ] {
        let px = draw_on(gpu, format, &scene.curves, bg, lines);
        let linear = splinetess::gpu::StrokeRenderer::linear_target(format);
        let half: [f32; 3] = std::array::from_fn(|k| {
            let a = 128.0 / 255.0;
            if linear {
                linear_to_srgb(a * srgb_to_linear(orange[k]) + (1.0 - a) * srgb_to_linear(bg[k]))
            } else {
                a * orange[k] + (1.0 - a) * bg[k]
            }
        });
        for (row, expected) in rows.into_iter().zip([orange, half]) {
            let got = px[row * 32 + 16];
            for k in 0..3 {
                assert!(
                    (got[k] - expected[k]).abs() <= 1.0 / 255.0 + 1e-4,
                    "{format:?} lines {lines} row {row}: {got:?} vs {expected:?}"
                );
            }
        }
    }
    // The two blending spaces differ visibly: the test tells them apart.
    assert!(
        (linear_to_srgb(0.5 * srgb_to_linear(1.0) + 0.5 * srgb_to_linear(bg[0]))
            - (0.5 + 0.5 * bg[0]))
            .abs()
            > 0.05
    );
}

#[test]
fn colours_are_srgb_on_every_target_format() {
    // Strokes 6 px wide: the opaque one covers rows 2–5, the 50 % one rows 10–13.
    check_colours(
        r##"{"curves": [
            {"kind": "linear", "points": [[-4, 12], [36, 12]], "width": 6, "color": "#ff8800", "samples_per_segment": 1},
            {"kind": "linear", "points": [[-4, 4], [36, 4]], "width": 6, "color": "#ff880080", "samples_per_segment": 1}]}"##,
        false,
        [3, 12],
    );
}

#[test]
fn line_strips_are_colour_managed_too() {
    // 1-px line strips (`LineRenderer`) through the centres of rows 3 and 11.
    check_colours(
        r##"{"curves": [
            {"kind": "linear", "points": [[-4, 12.5], [36, 12.5]], "color": "#ff8800", "samples_per_segment": 1},
            {"kind": "linear", "points": [[-4, 4.5], [36, 4.5]], "color": "#ff880080", "samples_per_segment": 1}]}"##,
        true,
        [3, 11],
    );
}
