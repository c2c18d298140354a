//! `render -o x.svg` and `-o x.pdf` (issue 26 item 6): every polynomial segment written as its
//! exact Bézier, checked against the Bézier that interpolates the f64 reference evaluator at
//! u = 0, ⅓, ⅔, 1 (an independent route from the power coefficients); read back by `import`;
//! rasterised by resvg within the golden rule of the PNG render; the PDF's structure.
//!
//! Title and legend as text, a camera as polylines.

use crate::common;

use common::*;
use glam::DVec3;
use resvg::{tiny_skia, usvg};
use splinetess::cpu::Evaluator;
use splinetess::kind::{Ends, KindName};
use splinetess::lower::Plan;
use splinetess::Scene;
use std::path::{Path, PathBuf};

type P = [f64; 2];

/// Curves of many kinds and forms, with fills, a fill group, joins and caps, in a 2D view.
const SCENE: &str = r##"{"width": 480, "height": 360, "background": "#101018",
  "view": {"min": [-1, -1], "max": [11, 8]}, "curves": [
  {"kind": "linear", "points": [[0, 0], [2, 1], [3, 0], [4, 2]], "width": 3, "join": "miter", "cap": "butt", "color": "#ff8800"},
  {"kind": "quadratic", "points": [[0, 3], [1, 4.5], [2, 3], [3, 1.5], [4, 3]], "width": 2.5},
  {"kind": "bezier", "points": [[5, 0], [5, 2], [7, 2], [7, 0], [8, -0.5], [9, 1], [10, 0]], "width": 4, "cap": "square"},
  {"kind": "catmull-rom", "points": [[0, 5], [1, 6], [2, 5], [3, 7], [4, 6]], "alpha": 0.5, "ends": "extend", "width": 2},
  {"kind": "hermite", "points": [[5, 3], [7, 4], [9, 3]], "tangents": [[2, 3], [2, 0], [2, -3]], "width": 2},
  {"kind": "natural", "points": [[5, 5], [6, 7], [7, 5.5], [8, 7], [9, 5]], "width": 2, "color": "#66bb6a"},
  {"kind": "kochanek-bartels", "points": [[0.5, 7.5], [2, 6.8], [3.5, 7.5]], "tension": 0.3, "bias": 0.2,
   "ends": "extend", "times": [0, 1, 3], "width": 2},
  {"kind": "cardinal", "points": [[6, 1], [8, 1.5], [9, 2.5], [7, 2.8]], "ends": "closed", "tension": 0.2,
   "fill": "#4242ff80", "width": 1.5},
  {"kind": "bspline", "points": [[9.5, 4], [10.5, 5], [10.5, 7], [9.5, 7.5], [9, 6]], "width": 2},
  {"kind": "linear", "points": [[1, 1.5], [3.5, 1.5], [3.5, 2.6], [1, 2.6]], "ends": "closed",
   "fill": "#ef5350", "fill_group": 1, "fill_rule": "evenodd", "stroke": "none"},
  {"kind": "linear", "points": [[1.5, 1.8], [2.5, 1.8], [2.5, 2.3], [1.5, 2.3]], "ends": "closed",
   "fill_group": 1, "stroke": "none"}
]}"##;

fn scene_file(name: &str, json: &str) -> PathBuf {
    let p = tmp(name);
    std::fs::write(&p, json).unwrap();
    p
}

fn render(scene: &Path, out: &Path) {
    run_to("render", scene, out);
}

/// The Bézier segments `(p0, c1, c2, p3)` of every curve of `scene`, in pixels: through the
/// reference evaluator's `f(0), f(⅓), f(⅔), f(1)` per segment,
/// `B₁ = (2r₁ − r₂)/18`, `B₂ = (2r₂ − r₁)/18` with `r₁ = 27f(⅓) − 8f(0) − f(1)` and
/// `r₂ = 27f(⅔) − f(0) − 8f(1)` (the Bernstein collocation at ⅓ and ⅔ inverted).
fn expected(scene: &Scene) -> Vec<Vec<[P; 4]>> {
    let valid = scene.validate().unwrap();
    let (min, max) = valid.view;
    let (w, h) = (valid.width as f64, valid.height as f64);
    let px = |p: DVec3| {
        [
            (p.x - min[0]) * w / (max[0] - min[0]),
            h - (p.y - min[1]) * h / (max[1] - min[1]),
        ]
    };
    valid
        .curves
        .iter()
        .map(|c| {
            let plan = Plan::new(c);
            let e = Evaluator::new(&plan);
            (0..plan.segments)
                .map(|s| {
                    let f = |u: f64| plan.origin + e.eval(s, u).p;
                    let (b0, b3) = (f(0.0), f(1.0));
                    let r1 = 27.0 * f(1.0 / 3.0) - 8.0 * b0 - b3;
                    let r2 = 27.0 * f(2.0 / 3.0) - b0 - 8.0 * b3;
                    let b1 = (2.0 * r1 - r2) / 18.0;
                    let b2 = (2.0 * r2 - r1) / 18.0;
                    [px(b0), px(b1), px(b2), px(b3)]
                })
                .collect()
        })
        .collect()
}

fn lerp(a: P, b: P, t: f64) -> P {
    [a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t]
}

/// The `d` attributes of a written SVG's `<path>`s, parsed in f64: per path, its segments
/// raised to cubics and whether the last subpath closes.
fn written_paths(svg: &str) -> Vec<(Vec<[P; 4]>, bool)> {
    let mut out = Vec::new();
    for part in svg.split("<path").skip(1) {
        let d = part
            .split(" d=\"")
            .nth(1)
            .unwrap()
            .split('"')
            .next()
            .unwrap();
        let mut tokens: Vec<String> = Vec::new();
        let mut cur = String::new();
        for ch in d.chars() {
            if "MLQCZ".contains(ch) {
                if !cur.trim().is_empty() {
                    tokens.push(cur.trim().to_string());
                }
                tokens.push(ch.to_string());
                cur.clear();
            } else {
                cur.push(ch);
            }
        }
        if !cur.trim().is_empty() {
            tokens.push(cur.trim().to_string());
        }
        let mut segs = Vec::new();
        let (mut at, mut closed) = ([0.0; 2], false);
        let mut i = 0;
        while i < tokens.len() {
            let cmd = tokens[i].clone();
            if cmd == "Z" {
                closed = true;
                i += 1;
                continue;
            }
            let n: Vec<f64> = tokens[i + 1]
                .split_whitespace()
                .map(|s| s.parse().unwrap())
                .collect();
            let p = |k: usize| [n[2 * k], n[2 * k + 1]];
            match cmd.as_str() {
                "M" => at = p(0),
                "L" => {
                    segs.push([
                        at,
                        lerp(at, p(0), 1.0 / 3.0),
                        lerp(at, p(0), 2.0 / 3.0),
                        p(0),
                    ]);
                    at = p(0);
                }
                "Q" => {
                    segs.push([
                        at,
                        lerp(at, p(0), 2.0 / 3.0),
                        lerp(p(1), p(0), 2.0 / 3.0),
                        p(1),
                    ]);
                    at = p(1);
                }
                "C" => {
                    segs.push([at, p(0), p(1), p(2)]);
                    at = p(2);
                }
                c => panic!("unexpected command {c}"),
            }
            i += 2;
        }
        out.push((segs, closed));
    }
    out
}

fn d_attributes(svg: &str) -> Vec<String> {
    svg.split(" d=\"")
        .skip(1)
        .map(|p| p.split('"').next().unwrap().to_string())
        .collect()
}

fn close(a: &[[P; 4]], b: &[[P; 4]], tol: f64, what: &str) {
    assert_eq!(a.len(), b.len(), "{what}: segment counts");
    for (i, (s, t)) in a.iter().zip(b).enumerate() {
        for (p, q) in s.iter().zip(t) {
            let d = (p[0] - q[0]).hypot(p[1] - q[1]);
            assert!(d <= tol, "{what} segment {i}: {p:?} vs {q:?} ({d:e})");
        }
    }
}

#[test]
fn svg_segments_are_the_exact_beziers_and_import_reads_them_back() {
    let scene = Scene::from_json(SCENE).unwrap();
    let want = expected(&scene);
    let file = scene_file("vector.json", SCENE);
    let svg = tmp("vector.svg");
    render(&file, &svg);
    let text = std::fs::read_to_string(&svg).unwrap();
    let paths = written_paths(&text);
    let size = 480.0;
    // The filled closed cardinal is one path (fill and stroke); the group's fill one path of
    // both contours; its members have no stroke.
    let stroked: Vec<usize> = (0..9).collect();
    assert_eq!(paths.len(), stroked.len() + 1, "{text}");
    for (k, &i) in stroked.iter().enumerate() {
        close(&paths[k].0, &want[i], 1e-9 * size, &format!("curve {i}"));
        assert_eq!(paths[k].1, i == 7, "curve {i} closed");
    }
    let group: Vec<[P; 4]> = want[9].iter().chain(&want[10]).copied().collect();
    close(&paths[9].0, &group, 1e-9 * size, "the fill group");
    assert!(text.contains(r#"fill-rule="evenodd""#));
    assert!(text.contains(r#"stroke-linejoin="miter" stroke-linecap="butt""#));
    // Read back: the same curves (usvg holds path data in f32: 2·10⁻⁷ of the image).
    let o = run(["import".as_ref(), svg.as_os_str()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let back = Scene::from_json(&stdout(&o)).unwrap();
    assert_eq!(back.width, Some(480));
    assert_eq!(
        back.curves.len(),
        11,
        "the background rectangle is the background again"
    );
    let Some(splinetess::scene::ColorSpec::Floats(bg)) = &back.background else {
        panic!("{:?}", back.background)
    };
    for (a, b) in bg
        .iter()
        .zip([16.0 / 255.0, 16.0 / 255.0, 24.0 / 255.0, 1.0])
    {
        assert!((a - b).abs() < 1e-6, "{bg:?}");
    }
    let got = expected_in_pixels(&back);
    let order = [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10];
    for (k, &i) in order.iter().enumerate() {
        close(
            &got[k],
            &want[i],
            2e-7 * size,
            &format!("imported curve {i}"),
        );
    }
    assert_eq!(back.curves[7].ends, Some(Ends::Closed));
    assert_eq!(back.curves[0].kind, KindName::Linear);
    assert_eq!(back.curves[1].kind, KindName::Quadratic);
    assert_eq!(back.curves[2].kind, KindName::Bezier);
    assert_eq!(back.curves[9].fill_group, back.curves[10].fill_group);
}

/// An imported scene's curves (linear, quadratic, bezier) as cubics in pixels.
fn expected_in_pixels(scene: &Scene) -> Vec<Vec<[P; 4]>> {
    let v = scene.view.unwrap();
    let (w, h) = (scene.width.unwrap() as f64, scene.height.unwrap() as f64);
    let px = |p: &[f64]| {
        [
            (p[0] - v.min[0]) * w / (v.max[0] - v.min[0]),
            h - (p[1] - v.min[1]) * h / (v.max[1] - v.min[1]),
        ]
    };
    scene
        .curves
        .iter()
        .map(|c| {
            let mut pts: Vec<P> = c.points.iter().map(|p| px(p)).collect();
            if c.ends == Some(Ends::Closed) {
                pts.push(pts[0]);
            }
            match c.kind {
                KindName::Linear => pts
                    .windows(2)
                    .map(|s| {
                        [
                            s[0],
                            lerp(s[0], s[1], 1.0 / 3.0),
                            lerp(s[0], s[1], 2.0 / 3.0),
                            s[1],
                        ]
                    })
                    .collect(),
                KindName::Quadratic => pts
                    .windows(3)
                    .step_by(2)
                    .map(|s| {
                        let c = [0, 1].map(|i| (4.0 * s[1][i] - s[0][i] - s[2][i]) / 2.0);
                        [
                            s[0],
                            lerp(s[0], c, 2.0 / 3.0),
                            lerp(s[2], c, 2.0 / 3.0),
                            s[2],
                        ]
                    })
                    .collect(),
                _ => pts
                    .windows(4)
                    .step_by(3)
                    .map(|s| [s[0], s[1], s[2], s[3]])
                    .collect(),
            }
        })
        .collect()
}

fn rasterise(svg: &Path) -> image::RgbaImage {
    let text = std::fs::read_to_string(svg).unwrap();
    let tree = usvg::Tree::from_str(&text, &usvg::Options::default(), &Default::default()).unwrap();
    let (w, h) = (tree.size().width() as u32, tree.size().height() as u32);
    let mut pixmap = tiny_skia::Pixmap::new(w, h).unwrap();
    resvg::render(
        &tree,
        tiny_skia::Transform::identity(),
        &mut pixmap.as_mut(),
    );
    image::RgbaImage::from_raw(w, h, pixmap.take()).unwrap()
}

#[test]
fn the_svg_rasterised_by_resvg_is_within_the_golden_rule_of_the_png() {
    gpu();
    // Both at 4 times the size and box-filtered down, 16 samples a pixel: tiny-skia's coverage
    // takes 4 sub-rows a pixel, ours exact areas, and their edges meet only so.
    let mut scene = Scene::from_json(SCENE).unwrap();
    scene.width = scene.width.map(|w| w * 4);
    scene.height = scene.height.map(|h| h * 4);
    // Stroked curves only: `stroke: none` with a width is refused.
    for c in scene.curves.iter_mut().filter(|c| c.stroke.is_none()) {
        c.width = Some(4.0 * c.width.unwrap_or(1.5));
    }
    let file = scene_file(
        "vector-raster.json",
        &serde_json::to_string(&scene).unwrap(),
    );
    let (svg, png) = (tmp("vector-raster.svg"), tmp("vector-raster.png"));
    render(&file, &svg);
    render(&file, &png);
    let ours = shrink(&read_png(&png), 4);
    let theirs = shrink(&rasterise(&svg), 4);
    ours.save(tmp("vector-raster-ours.png")).unwrap();
    theirs.save(tmp("vector-raster-resvg.png")).unwrap();
    let bg = background(&load(&file));
    let (over, allowed) = golden_rule(&theirs, &ours, bg);
    assert!(
        over <= allowed,
        "{over} pixels over 16/255, {allowed} allowed"
    );
}

#[test]
fn title_and_legend_are_text_and_a_camera_is_flattened() {
    let json = r##"{"title": "Waves & <arcs>", "camera": {"eye": [0, -6, 3], "target": [0, 0, 0]},
      "curves": [{"kind": "catmull-rom", "points": [[-1, 0, 0], [0, 1, 1], [1, 0, 0], [2, 1, 0]],
        "label": "first"}, {"kind": "lagrange", "points": [[0, 0, 0], [1, 1, 0], [2, 0, 1]], "label": "second"}]}"##;
    let file = scene_file("vector-text.json", json);
    let svg = tmp("vector-text.svg");
    render(&file, &svg);
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.contains(">Waves &amp; &lt;arcs&gt;</text>"), "{text}");
    assert!(text.contains(">first</text>") && text.contains(">second</text>"));
    // Through a perspective camera: polylines (M and L only), one per curve at least.
    let ds = d_attributes(&text);
    assert!(ds.len() >= 2, "{text}");
    assert!(ds
        .iter()
        .all(|d| d.starts_with('M') && !d.contains('C') && !d.contains('Q')));
    assert!(usvg::Tree::from_str(&text, &usvg::Options::default(), &Default::default()).is_ok());
}

#[test]
fn pdf_is_one_page_with_the_curves_and_text() {
    let json = SCENE.replacen(
        "{\"width\": 480",
        "{\"title\": \"Kinds\", \"width\": 480",
        1,
    );
    let file = scene_file("vector-pdf.json", &json);
    let pdf = tmp("vector.pdf");
    render(&file, &pdf);
    let bytes = std::fs::read(&pdf).unwrap();
    let text = String::from_utf8_lossy(&bytes);
    assert!(text.starts_with("%PDF-"), "{}", &text[..20]);
    assert!(text.trim_end().ends_with("%%EOF"));
    assert!(text.contains("/MediaBox [0 0 480 360]"), "{text}");
    assert!(text.contains("/Type /Page") && text.contains("/Count 1"));
    assert!(text.contains("/BaseFont /Courier"));
    assert!(text.contains("(Kinds) Tj"));
    // Every cubic and quadratic segment is one `c`: as many as the SVG's Q and C.
    let svg = tmp("vector-pdf.svg");
    render(&file, &svg);
    let svg_text = std::fs::read_to_string(&svg).unwrap();
    let curved: usize = d_attributes(&svg_text)
        .iter()
        .map(|d| d.matches('C').count() + d.matches('Q').count())
        .sum();
    assert!(curved > 20);
    let c_ops = text.lines().filter(|l| l.ends_with(" c")).count();
    assert_eq!(c_ops, curved);
    // Bad output names stay one line, exit 2.
    let o = run([
        "render".as_ref(),
        file.as_os_str(),
        "-o".as_ref(),
        tmp("x.pdf").as_os_str(),
        "--expect".as_ref(),
        tmp("ref.png").as_os_str(),
    ]);
    assert_error(&o, 2, "--expect compares PNG renders");
}

#[test]
fn a_gradient_is_pieces_from_its_first_colour_to_its_last() {
    let json = r##"{"width": 200, "height": 100, "view": {"min": [0, 0], "max": [4, 2]}, "curves": [
      {"kind": "linear", "points": [[0.5, 1], [3.5, 1]], "samples_per_segment": 8,
       "gradient": ["#ff0000", "#0000ff"], "width": 6}]}"##;
    let file = scene_file("vector-gradient.json", json);
    let svg = tmp("vector-gradient.svg");
    render(&file, &svg);
    let text = std::fs::read_to_string(&svg).unwrap();
    let strokes: Vec<&str> = text.split(" stroke=\"#").skip(1).map(|s| &s[..6]).collect();
    // 9 vertices, 8 pieces: the first nearly red, the last nearly blue, in order of red.
    assert_eq!(strokes.len(), 8, "{text}");
    let red = |h: &str| u8::from_str_radix(&h[..2], 16).unwrap();
    let blue = |h: &str| u8::from_str_radix(&h[4..], 16).unwrap();
    assert!(
        red(strokes[0]) > 230 && blue(strokes[0]) < 120,
        "{strokes:?}"
    );
    assert!(
        red(strokes[7]) < 120 && blue(strokes[7]) > 230,
        "{strokes:?}"
    );
    assert!(
        strokes.windows(2).all(|w| red(w[0]) >= red(w[1])),
        "{strokes:?}"
    );
}
