//! The renderer by the fill rule, through the binary: a curve covers its pixels once however it
//! overlaps itself, fills follow their rule, and the bytes are the same on every backend and
//! with either compositor.
//!
//! A 50 % white curve is 128 and never brighter where it turns back on itself, crosses itself 4000
//! segments later or closes its seam; a star's centre filled by `nonzero` and empty by `evenodd`; a
//! ring of two circles in one `fill_group` with a hole by either rule as the contours run; a fill
//! under its stroke; Vulkan and GL the same bytes, the CPU and GPU compositors within 1/255;
//! `check` naming fill mistakes. (The exact areas of caps, corners and seams are `raster`'s unit
//! tests.)

use crate::common;

use common::*;
use image::RgbaImage;

/// Renders `json` with `env` set, or `None` without a GPU.
fn render_env(name: &str, json: &str, env: &[(&str, &str)]) -> Option<RgbaImage> {
    gpu()?;
    let scene = tmp(&format!("{name}.json"));
    std::fs::write(&scene, json).unwrap();
    let png = tmp(&format!("{name}.png"));
    let mut cmd = bin();
    cmd.args(["render"]).arg(&scene).arg("-o").arg(&png);
    for (k, v) in env {
        cmd.env(k, v);
    }
    let out = cmd.output().unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    Some(read_png(&png))
}

fn render(name: &str, json: &str) -> Option<RgbaImage> {
    render_env(name, json, &[])
}

/// A 2D scene of `size` pixels showing `[0, size/4]²` over black (4 px a unit).
fn scene(size: u32, curves: &str) -> String {
    let u = size as f64 / 4.0;
    format!(
        r##"{{"width": {size}, "height": {size}, "background": "#000000",
            "view": {{"min": [0, 0], "max": [{u}, {u}]}}, "curves": [{curves}]}}"##
    )
}

fn points(pts: &[[f64; 2]]) -> String {
    let p: Vec<String> = pts
        .iter()
        .map(|p| format!("[{}, {}]", p[0], p[1]))
        .collect();
    format!("[{}]", p.join(", "))
}

/// The brightest red value in the image.
fn brightest(img: &RgbaImage) -> u8 {
    img.pixels().map(|p| p[0]).max().unwrap_or(0)
}

/// A white curve at 50 % over black is 128 wherever it covers a pixel wholly, and never more,
/// where it turns back on itself, crosses itself far along, or closes its seam.
#[test]
fn a_translucent_curve_covers_each_pixel_once_however_it_overlaps_itself() {
    let hairpin = points(&[[4.0, 32.0], [60.0, 32.0], [4.0, 33.0]]);
    // A zigzag of 4000 segments rightwards, then one straight line back across all of them.
    let mut zig: Vec<[f64; 2]> = (0..4000)
        .map(|i| [4.0 + 56.0 * i as f64 / 3999.0, 20.0 + 4.0 * (i % 2) as f64])
        .collect();
    zig.push([60.0, 44.0]);
    zig.push([4.0, 22.0]);
    let far = points(&zig);
    let ring: Vec<[f64; 2]> = (0..40)
        .map(|i| {
            let a = std::f64::consts::TAU * i as f64 / 40.0;
            [32.0 + 20.0 * a.cos(), 32.0 + 20.0 * a.sin()]
        })
        .collect();
    let seam = points(&ring);
    let cases = [
        ("hairpin", "linear", hairpin, "open"),
        ("far", "linear", far, "open"),
        ("seam", "catmull-rom", seam, "closed"),
    ];
    for (name, kind, pts, ends) in cases {
        let curve = format!(
            r##"{{"kind": "{kind}", "points": {pts}, "ends": "{ends}", "width": 12,
                "color": "#ffffff80"}}"##
        );
        let Some(img) = render(name, &scene(256, &curve)) else {
            return;
        };
        let top = brightest(&img);
        assert!(
            (127..=129).contains(&top),
            "{name}: brightest {top}, want 128"
        );
        let solid = img.pixels().filter(|p| p[0] >= 127).count();
        assert!(solid > 1000, "{name}: {solid} pixels wholly covered");
    }
}

/// A five-pointed star's centre is inside by the nonzero rule and outside by the even-odd
/// rule; a ring made of two circles in one fill group has a hole by even-odd, and by nonzero
/// when the inner circle runs the other way.
#[test]
fn fills_follow_their_rule_and_groups_make_holes() {
    let star: Vec<[f64; 2]> = (0..5)
        .map(|k| {
            let a = std::f64::consts::FRAC_PI_2 + k as f64 * 4.0 * std::f64::consts::PI / 5.0;
            [32.0 + 28.0 * a.cos(), 32.0 + 28.0 * a.sin()]
        })
        .collect();
    let circle = |r: f64, reverse: bool| {
        let mut c: Vec<[f64; 2]> = (0..64)
            .map(|i| {
                let a = std::f64::consts::TAU * i as f64 / 64.0;
                [32.0 + r * a.cos(), 32.0 + r * a.sin()]
            })
            .collect();
        if reverse {
            c.reverse();
        }
        points(&c)
    };
    let centre = |img: &RgbaImage| img.get_pixel(128, 128)[2];
    let rim = |img: &RgbaImage| img.get_pixel(128, 128 - 90)[2];
    for (rule, filled) in [("nonzero", true), ("evenodd", false)] {
        let curve = format!(
            r##"{{"kind": "linear", "points": {}, "ends": "closed", "fill": "#0000ff",
                "fill_rule": "{rule}", "stroke": "none"}}"##,
            points(&star)
        );
        let Some(img) = render(&format!("star-{rule}"), &scene(256, &curve)) else {
            return;
        };
        assert_eq!(centre(&img) == 255, filled, "star by {rule}");
        // A point of the star is inside by either rule.
        assert_eq!(
            img.get_pixel(128, 128 - 100)[2],
            255,
            "star point by {rule}"
        );
    }
    for (rule, reverse, hole) in [
        ("evenodd", false, true),
        ("nonzero", false, false),
        ("nonzero", true, true),
    ] {
        let curves = format!(
            r##"{{"kind": "linear", "points": {}, "ends": "closed", "fill": "#0000ff",
                 "fill_rule": "{rule}", "fill_group": 7, "stroke": "none"}},
               {{"kind": "linear", "points": {}, "ends": "closed", "fill_group": 7,
                 "stroke": "none"}}"##,
            circle(24.0, false),
            circle(10.0, reverse)
        );
        let Some(img) = render(&format!("ring-{rule}-{reverse}"), &scene(256, &curves)) else {
            return;
        };
        assert_eq!(
            centre(&img) == 0,
            hole,
            "ring by {rule}, inner reversed {reverse}"
        );
        assert_eq!(rim(&img), 255, "ring by {rule}");
    }
}

/// The fill lies under the curve's stroke, and a later curve over both.
#[test]
fn a_fill_lies_under_its_stroke() {
    let square = points(&[[12.0, 12.0], [52.0, 12.0], [52.0, 52.0], [12.0, 52.0]]);
    let curves = format!(
        r##"{{"kind": "linear", "points": {square}, "ends": "closed", "fill": "#0000ff",
             "color": "#ff0000", "width": 8}}"##
    );
    let Some(img) = render("under", &scene(256, &curves)) else {
        return;
    };
    // On the edge: the stroke's red; inside: the fill's blue.
    assert_eq!(img.get_pixel(48, 128).0, [255, 0, 0, 255]);
    assert_eq!(img.get_pixel(128, 128).0, [0, 0, 255, 255]);
}

/// Coverage is the project's own: Vulkan (lavapipe) and GL (llvmpipe) give the same bytes, and
/// so do the CPU and GPU compositors (within one level of rounding).
#[test]
fn backends_and_compositors_give_the_same_picture() {
    let golden = ["random_10k", "translucent", "gradient", "strokes", "helix"];
    for name in golden {
        let json = std::fs::read_to_string(repo_file(&format!("golden/{name}.json"))).unwrap();
        let Some(vulkan) = render_env(
            &format!("{name}-vk"),
            &json,
            &[("SPLINETESS_BACKEND", "vulkan")],
        ) else {
            return;
        };
        if let Some(gl) = render_env(
            &format!("{name}-gl"),
            &json,
            &[("SPLINETESS_BACKEND", "gl")],
        ) {
            assert!(vulkan == gl, "{name}: Vulkan and GL differ");
        }
        let gpu = render_env(
            &format!("{name}-gpu"),
            &json,
            &[("SPLINETESS_COMPOSITE", "gpu")],
        )
        .unwrap();
        let worst = vulkan
            .as_raw()
            .iter()
            .zip(gpu.as_raw())
            .map(|(a, b)| a.abs_diff(*b))
            .max()
            .unwrap_or(0);
        assert!(worst <= 1, "{name}: the compositors differ by {worst}/255");
    }
}

/// `fill_rule` or `stroke: none` on a curve without a fill is a mistake `check` names.
#[test]
fn check_names_fill_mistakes() {
    let bad = [
        (
            r##"{"kind": "linear", "points": [[0, 0], [1, 1]], "fill_rule": "evenodd"}"##,
            "fill_rule",
        ),
        (
            r##"{"kind": "linear", "points": [[0, 0], [1, 1]], "stroke": "none"}"##,
            "stroke",
        ),
        (
            r##"{"kind": "linear", "points": [[0, 0], [1, 1]], "fill": "#12345"}"##,
            "fill",
        ),
        (
            r##"{"kind": "linear", "points": [[0, 0], [1, 1]], "fill": "#123456", "fill_rule": "odd"}"##,
            "fill_rule",
        ),
    ];
    for (i, (curve, field)) in bad.iter().enumerate() {
        let path = tmp(&format!("bad-fill-{i}.json"));
        std::fs::write(&path, scene(64, curve)).unwrap();
        let out = run([std::ffi::OsStr::new("check"), path.as_os_str()]);
        assert_eq!(out.status.code(), Some(2), "{curve}");
        let text = stdout(&out) + &stderr(&out);
        assert!(text.contains(field), "{curve}: {text}");
    }
}

/// Pixels that differ by more than 40/255 from both their upper and lower neighbours while
/// those two agree (within 10/255): one-pixel horizontal streaks across a wide stroke.
fn streaks(img: &RgbaImage) -> usize {
    let d = |p: &image::Rgba<u8>, q: &image::Rgba<u8>| {
        (0..3).map(|i| p.0[i].abs_diff(q.0[i])).max().unwrap()
    };
    let mut n = 0;
    for y in 1..img.height() - 1 {
        for x in 0..img.width() {
            let (a, b, c) = (
                img.get_pixel(x, y - 1),
                img.get_pixel(x, y),
                img.get_pixel(x, y + 1),
            );
            if d(a, c) <= 10 && d(b, a) > 40 && d(b, c) > 40 {
                n += 1;
            }
        }
    }
    n
}

#[test]
fn where_a_gradient_curve_crosses_itself_each_pixel_shows_one_pass() {
    // The trefoil knot through a camera, a gradient along it: where it passes in front of
    // itself, the crossings of two passes on a sample line were paired as one piece and the
    // places between them (other parts of the curve) streaked across: 93 such pixels.
    let json = std::fs::read_to_string(golden("knot.json")).unwrap();
    let Some(img) = render("knot-streaks", &json) else {
        return;
    };
    let n = streaks(&img);
    assert!(n <= 4, "{n} pixels of horizontal streaks");
}
