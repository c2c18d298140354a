//! SVG import (issue 26 item 4): every subpath's segments as they are, in user units with y
//! up, the view and size of the SVG; styles; the warning line; and every committed SVG's paths
//! rendered within the golden rule of resvg's rendering of the same paths.
//!
//! The reference: the test walks usvg's tree itself and writes each visible path again, with
//! its own data and absolute transform, its stroke and fill as a solid colour (a gradient as
//! the mean of its stops, the importer's stated rule) and its groups' opacity multiplied in,
//! without filters, clips or masks; resvg (tiny-skia) renders that over white.
//!
//! The committed SVGs are `tests/data/svg/` (Tango icons, public domain; a matplotlib plot): every
//! subpath equal to usvg's segments within 10⁻⁹ of the image. A hand-written SVG's kinds, closing,
//! styles, fill group, view and its one warning line; bad SVGs one line and exit 2.

use crate::common;

use common::*;
use image::RgbaImage;
use resvg::tiny_skia;
use resvg::usvg;
use splinetess::kind::{Ends, KindName};
use splinetess::scene::{ColorSpec, CurveSpec};
use splinetess::Scene;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

type P = [f64; 2];

fn svg_files() -> Vec<PathBuf> {
    let v = files_with("tests/data/svg", "svg");
    assert!(v.len() >= 5, "{v:?}");
    v
}

/// `import FILE`: the scene and standard error.
fn import(file: &Path) -> (Scene, String) {
    let o = run(["import".as_ref(), file.as_os_str()]);
    assert!(o.status.success(), "{}", stderr(&o));
    (Scene::from_json(&stdout(&o)).unwrap(), stderr_clean(&o))
}

fn tree(file: &Path) -> usvg::Tree {
    let text = std::fs::read_to_string(file).unwrap();
    usvg::Tree::from_str(&text, &usvg::Options::default(), &Default::default()).unwrap()
}

// ---- Segments as cubics, in pixels ----

/// A subpath as cubic Béziers `(p0, c1, c2, p3)` and whether it is closed.
type Cubics = (Vec<[P; 4]>, bool);

fn lerp(a: P, b: P, t: f64) -> P {
    [a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t]
}

fn line(a: P, b: P) -> [P; 4] {
    [a, lerp(a, b, 1.0 / 3.0), lerp(a, b, 2.0 / 3.0), b]
}

fn quad(a: P, c: P, b: P) -> [P; 4] {
    [a, lerp(a, c, 2.0 / 3.0), lerp(b, c, 2.0 / 3.0), b]
}

/// usvg's subpaths of every visible path with a paint, in pixels (the absolute transform),
/// closing lines added, zero-length closing lines left out.
fn usvg_subpaths(g: &usvg::Group, out: &mut Vec<Cubics>) {
    for n in g.children() {
        match n {
            usvg::Node::Group(g) => usvg_subpaths(g, out),
            usvg::Node::Path(p)
                if p.is_visible() && (p.fill().is_some() || p.stroke().is_some()) =>
            {
                let t = p.abs_transform();
                let map = |q: tiny_skia::Point| {
                    let (x, y) = (f64::from(q.x), f64::from(q.y));
                    [
                        f64::from(t.sx) * x + f64::from(t.kx) * y + f64::from(t.tx),
                        f64::from(t.ky) * x + f64::from(t.sy) * y + f64::from(t.ty),
                    ]
                };
                let mut cur: Vec<[P; 4]> = Vec::new();
                let (mut start, mut at) = ([0.0; 2], [0.0; 2]);
                let mut flush = |cur: &mut Vec<[P; 4]>, closed: bool| {
                    if !cur.is_empty() {
                        out.push((std::mem::take(cur), closed));
                    }
                };
                for s in p.data().segments() {
                    use tiny_skia::PathSegment::*;
                    match s {
                        MoveTo(q) => {
                            flush(&mut cur, false);
                            start = map(q);
                            at = start;
                        }
                        LineTo(q) => {
                            cur.push(line(at, map(q)));
                            at = map(q);
                        }
                        QuadTo(c, q) => {
                            cur.push(quad(at, map(c), map(q)));
                            at = map(q);
                        }
                        CubicTo(c1, c2, q) => {
                            cur.push([at, map(c1), map(c2), map(q)]);
                            at = map(q);
                        }
                        Close => {
                            if !cur.is_empty() && at != start {
                                cur.push(line(at, start));
                            }
                            flush(&mut cur, true);
                            at = start;
                        }
                    }
                }
                flush(&mut cur, false);
            }
            _ => {}
        }
    }
}

/// A scene's curve as cubics in pixels, by the scene's view and size: `linear` and `bezier` by
/// their points, `quadratic` through `(p0, m, p2)` by its Bézier control `c = (4m − p0 − p2)/2`.
fn scene_cubics(scene: &Scene, c: &CurveSpec) -> Cubics {
    let v = scene.view.unwrap();
    let (w, h) = (scene.width.unwrap() as f64, scene.height.unwrap() as f64);
    let px = |p: &[f64]| {
        [
            (p[0] - v.min[0]) * w / (v.max[0] - v.min[0]),
            h - (p[1] - v.min[1]) * h / (v.max[1] - v.min[1]),
        ]
    };
    let closed = c.ends == Some(Ends::Closed);
    let mut pts: Vec<P> = c.points.iter().map(|p| px(p)).collect();
    if closed {
        pts.push(pts[0]);
    }
    let segs = match c.kind {
        KindName::Linear => pts.windows(2).map(|w| line(w[0], w[1])).collect(),
        KindName::Quadratic => pts
            .windows(3)
            .step_by(2)
            .map(|w| {
                let c = [0, 1].map(|i| (4.0 * w[1][i] - w[0][i] - w[2][i]) / 2.0);
                quad(w[0], c, w[2])
            })
            .collect(),
        KindName::Bezier => pts
            .windows(4)
            .step_by(3)
            .map(|w| [w[0], w[1], w[2], w[3]])
            .collect(),
        k => panic!("an SVG imports as linear, quadratic or bezier, not {k:?}"),
    };
    (segs, closed)
}

#[test]
fn every_subpath_of_the_committed_svgs_is_its_segments_exactly() {
    for file in svg_files() {
        let (scene, _) = import(&file);
        let mut expected = Vec::new();
        usvg_subpaths(tree(&file).root(), &mut expected);
        let got: Vec<Cubics> = scene
            .curves
            .iter()
            .map(|c| scene_cubics(&scene, c))
            .collect();
        // A first rectangle over the whole image is the scene's background.
        if got.len() + 1 == expected.len() {
            let (rect, closed) = expected.remove(0);
            let (w, h) = (scene.width.unwrap() as f64, scene.height.unwrap() as f64);
            let near = |a: f64, b: &f64| (a - b).abs() < 1e-4;
            let corner = |p: P| {
                [0.0, w].iter().any(|v| near(p[0], v)) && [0.0, h].iter().any(|v| near(p[1], v))
            };
            assert!(closed && rect.len() == 4 && rect.iter().all(|s| corner(s[0]) && corner(s[3])));
            assert_ne!(scene.background, None);
        }
        assert_eq!(got.len(), expected.len(), "{}", file.display());
        let size = scene.width.unwrap().max(scene.height.unwrap()) as f64;
        for (i, ((g, gc), (e, ec))) in got.iter().zip(&expected).enumerate() {
            let closed_as_open = !*gc && *ec && g.len() == e.len();
            assert!(gc == ec || closed_as_open, "{} subpath {i}", file.display());
            assert_eq!(g.len(), e.len(), "{} subpath {i}", file.display());
            for (a, b) in g.iter().flatten().zip(e.iter().flatten()) {
                let d = (a[0] - b[0]).hypot(a[1] - b[1]);
                assert!(
                    d <= 1e-9 * size,
                    "{} subpath {i}: {a:?} vs {b:?}",
                    file.display()
                );
            }
        }
    }
}

#[test]
fn a_hand_written_svg_becomes_its_curves_styles_view_and_one_warning() {
    let svg = r##"<svg xmlns="http://www.w3.org/2000/svg" width="200" height="100"
        viewBox="0 0 100 50">
      <defs><linearGradient id="g"><stop offset="0" stop-color="#000000"/>
        <stop offset="1" stop-color="#ffffff"/></linearGradient></defs>
      <path d="M 10 20 L 30 20 Q 40 40 50 20 C 60 0 70 0 80 20 Z" fill="none" stroke="#ff0000"
        stroke-opacity="0.5" stroke-width="2" stroke-linejoin="bevel" stroke-linecap="square"/>
      <g opacity="0.5"><path d="M 0 0 H 40 V 40 H 0 Z M 10 10 H 30 V 30 H 10 Z" fill="#0000ff"
        fill-rule="evenodd"/></g>
      <path d="M 0 50 Q 10 40 20 50 Q 30 60 40 50" stroke="url(#g)" fill="none"/>
      <text x="5" y="5">hello</text>
    </svg>"##;
    let file = tmp("hand.svg");
    std::fs::write(&file, svg).unwrap();
    let (scene, err) = import(&file);
    assert_eq!((scene.width, scene.height), (Some(200), Some(100)));
    let v = scene.view.unwrap();
    assert_eq!((v.min, v.max), ([0.0, -50.0], [100.0, 0.0]));
    assert_eq!(scene.curves.len(), 4);
    let c = &scene.curves[0];
    assert_eq!((c.kind, c.ends), (KindName::Bezier, Some(Ends::Closed)));
    let third = |a: f64, b: f64, t: f64| a + (b - a) * t;
    let want = [
        [10.0, -20.0],
        [third(10.0, 30.0, 1.0 / 3.0), -20.0],
        [third(10.0, 30.0, 2.0 / 3.0), -20.0],
        [30.0, -20.0],
        [30.0 + 20.0 / 3.0, -20.0 - 40.0 / 3.0],
        [50.0 - 20.0 / 3.0, -20.0 - 40.0 / 3.0],
        [50.0, -20.0],
        [60.0, 0.0],
        [70.0, 0.0],
        [80.0, -20.0],
        [third(80.0, 10.0, 1.0 / 3.0), -20.0],
        [third(80.0, 10.0, 2.0 / 3.0), -20.0],
    ];
    assert_eq!(c.points.len(), want.len());
    for (p, q) in c.points.iter().zip(want) {
        assert!(
            (p[0] - q[0]).abs() < 1e-5 && (p[1] - q[1]).abs() < 1e-5,
            "{p:?} {q:?}"
        );
    }
    assert_eq!(c.color, Some(ColorSpec::Floats(vec![1.0, 0.0, 0.0, 0.5])));
    assert_eq!(c.width, Some(4.0), "2 user units at 2 px a unit");
    assert_eq!(serde_json::to_string(&c.join).unwrap(), "\"bevel\"");
    assert_eq!(serde_json::to_string(&c.cap).unwrap(), "\"square\"");
    assert!(c.fill.is_none());
    // The square with a hole: two closed linear subpaths of one fill group, no stroke.
    let (a, b) = (&scene.curves[1], &scene.curves[2]);
    for s in [a, b] {
        assert_eq!(
            (s.kind, s.ends, s.points.len()),
            (KindName::Linear, Some(Ends::Closed), 4)
        );
        assert_eq!(s.fill, Some(ColorSpec::Floats(vec![0.0, 0.0, 1.0, 0.5])));
        assert_eq!(serde_json::to_string(&s.fill_rule).unwrap(), "\"evenodd\"");
        assert_eq!(serde_json::to_string(&s.stroke).unwrap(), "\"none\"");
    }
    assert!(a.fill_group.is_some() && a.fill_group == b.fill_group);
    assert_eq!(a.points[2].to_vec(), vec![40.0, -40.0]);
    // Quadratics only: `quadratic` through f(½) = (p0 + 2c + p2)/4.
    let q = &scene.curves[3];
    assert_eq!(q.kind, KindName::Quadratic);
    let pts: Vec<Vec<f64>> = q.points.iter().map(|p| p.to_vec()).collect();
    assert_eq!(pts[1], vec![10.0, -45.0]);
    assert_eq!(pts[3], vec![30.0, -55.0]);
    assert_eq!(q.color, Some(ColorSpec::Floats(vec![0.5, 0.5, 0.5, 1.0])));
    assert_eq!(q.width, Some(2.0));
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.len(), 1, "{err}");
    assert!(
        lines[0].starts_with("warning: ")
            && lines[0].contains("1 text element (left out)")
            && lines[0].contains("1 gradient paint (drawn in the mean colour of their stops)"),
        "{err}"
    );
    // Validates, and tessellates to .npy as the README shows.
    let npy = tmp("hand.npy");
    run_to("tessellate", &file, &npy);
    assert!(!read_npy(&npy).data.is_empty());
}

#[test]
fn bad_svgs_exit_2_with_one_line() {
    let cases = [
        (
            "empty.svg",
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="10" height="10"><text>x</text></svg>"#,
            "no path with a visible stroke or fill",
        ),
        (
            "broken.svg",
            "<svg xmlns=\"http://www.w3.org/2000/svg\"><path d=\"M0 0 L1 1\"",
            "not a valid SVG file",
        ),
        (
            "huge.svg",
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="100000" height="10"><path d="M0 0 L1 1" stroke="red"/></svg>"#,
            "outside 1 to 16384 pixels",
        ),
    ];
    for (name, text, needle) in cases {
        let file = tmp(name);
        std::fs::write(&file, text).unwrap();
        let png = tmp("bad-svg.png");
        let o = run(["import".as_ref(), file.as_os_str()]);
        assert_error(&o, 2, needle);
        let o = run([
            "render".as_ref(),
            file.as_os_str(),
            "-o".as_ref(),
            png.as_os_str(),
        ]);
        assert_error(&o, 2, needle);
    }
}

// ---- The reference rendering ----

/// A paint as the test's solid colour: a gradient by the mean of its stops.
fn solid(p: &usvg::Paint, opacity: f64) -> Option<(String, f64)> {
    let mean = |stops: &[usvg::Stop]| {
        let n = stops.len() as f64;
        let mut m = [0.0; 4];
        for s in stops {
            let c = s.color();
            m[0] += f64::from(c.red) / n;
            m[1] += f64::from(c.green) / n;
            m[2] += f64::from(c.blue) / n;
            m[3] += f64::from(s.opacity().get()) / n;
        }
        (
            format!("rgb({:.6},{:.6},{:.6})", m[0], m[1], m[2]),
            m[3] * opacity,
        )
    };
    match p {
        usvg::Paint::Color(c) => Some((format!("rgb({},{},{})", c.red, c.green, c.blue), opacity)),
        usvg::Paint::LinearGradient(g) => Some(mean(g.stops())),
        usvg::Paint::RadialGradient(g) => Some(mean(g.stops())),
        usvg::Paint::Pattern(_) => None,
    }
}

fn data(p: &tiny_skia::Path) -> String {
    use tiny_skia::PathSegment::*;
    let mut d = String::new();
    for s in p.segments() {
        match s {
            MoveTo(a) => write!(d, "M{} {} ", a.x, a.y),
            LineTo(a) => write!(d, "L{} {} ", a.x, a.y),
            QuadTo(a, b) => write!(d, "Q{} {} {} {} ", a.x, a.y, b.x, b.y),
            CubicTo(a, b, c) => write!(d, "C{} {} {} {} {} {} ", a.x, a.y, b.x, b.y, c.x, c.y),
            Close => write!(d, "Z "),
        }
        .unwrap();
    }
    d
}

fn reference_paths(g: &usvg::Group, opacity: f64, out: &mut String) {
    let opacity = opacity * f64::from(g.opacity().get());
    for n in g.children() {
        match n {
            usvg::Node::Group(g) => reference_paths(g, opacity, out),
            usvg::Node::Path(p) if p.is_visible() => {
                let t = p.abs_transform();
                let [sx, sy, kx, ky] = [t.sx, t.sy, t.kx, t.ky].map(f64::from);
                let scale = (sx * sy - kx * ky).abs().sqrt();
                let mut attrs = String::new();
                match p
                    .fill()
                    .and_then(|f| solid(f.paint(), opacity * f64::from(f.opacity().get())))
                {
                    Some((c, a)) => {
                        let rule = match p.fill().unwrap().rule() {
                            usvg::FillRule::NonZero => "nonzero",
                            usvg::FillRule::EvenOdd => "evenodd",
                        };
                        write!(
                            attrs,
                            r#"fill="{c}" fill-opacity="{a}" fill-rule="{rule}" "#
                        )
                    }
                    None => write!(attrs, r#"fill="none" "#),
                }
                .unwrap();
                if let Some(s) = p.stroke() {
                    if let Some((c, a)) = solid(s.paint(), opacity * f64::from(s.opacity().get())) {
                        let join = match s.linejoin() {
                            usvg::LineJoin::Miter | usvg::LineJoin::MiterClip => "miter",
                            usvg::LineJoin::Round => "round",
                            usvg::LineJoin::Bevel => "bevel",
                        };
                        let cap = match s.linecap() {
                            usvg::LineCap::Butt => "butt",
                            usvg::LineCap::Round => "round",
                            usvg::LineCap::Square => "square",
                        };
                        write!(
                            attrs,
                            r#"stroke="{c}" stroke-opacity="{a}" stroke-width="{}" stroke-linejoin="{join}" stroke-linecap="{cap}" stroke-miterlimit="{}" "#,
                            f64::from(s.width().get()) * scale,
                            s.miterlimit().get()
                        )
                        .unwrap();
                    }
                }
                // The data through the absolute transform, the stroke width by the importer's
                // stated rule for unequal scales: w·√|det|.
                let data_px = p.data().clone().transform(t).unwrap();
                writeln!(out, r#"<path {attrs}d="{}"/>"#, data(&data_px)).unwrap();
            }
            _ => {}
        }
    }
}

/// resvg's rendering over white, `k` times the SVG's size, of the same paths in solid paints.
fn reference(file: &Path, k: u32) -> RgbaImage {
    let t = tree(file);
    let (w, h) = (t.size().width(), t.size().height());
    let mut svg = format!(
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}">"#
    );
    reference_paths(t.root(), 1.0, &mut svg);
    svg += "</svg>";
    let solid_tree =
        usvg::Tree::from_str(&svg, &usvg::Options::default(), &Default::default()).unwrap();
    let (pw, ph) = ((w.round() as u32) * k, (h.round() as u32) * k);
    let mut pixmap = tiny_skia::Pixmap::new(pw, ph).unwrap();
    pixmap.fill(tiny_skia::Color::WHITE);
    let s = pw as f32 / w.round();
    resvg::render(
        &solid_tree,
        tiny_skia::Transform::from_scale(s, s),
        &mut pixmap.as_mut(),
    );
    RgbaImage::from_raw(pw, ph, pixmap.take()).unwrap()
}

#[test]
fn every_committed_svg_renders_within_the_golden_rule_of_resvg() {
    gpu();
    let white = [255, 255, 255, 255];
    let mut report = String::new();
    let mut failed = false;
    for file in svg_files() {
        let (mut scene, _) = import(&file);
        // Icons are 48 px: compared 8 times larger, where a pixel is not most of a stroke;
        // both rendered 4 times larger again and box-filtered down, 16 samples a pixel, so
        // that tiny-skia's coverage (4 sub-rows a pixel) and ours (exact areas) meet.
        let k = 4 * (384 / scene.width.unwrap().max(scene.height.unwrap())).max(1);
        scene.width = scene.width.map(|w| w * k);
        scene.height = scene.height.map(|h| h * k);
        for c in &mut scene.curves {
            c.width = c.width.map(|w| w * k as f64);
        }
        let name = file.file_stem().unwrap().to_string_lossy().to_string();
        let json = tmp(&format!("svg-{name}.json"));
        std::fs::write(&json, serde_json::to_string(&scene).unwrap()).unwrap();
        let png = tmp(&format!("svg-{name}.png"));
        run_to("render", &json, &png);
        let ours = shrink(&read_png(&png), 4);
        let theirs = shrink(&reference(&file, k), 4);
        ours.save(tmp(&format!("svg-{name}-ours.png"))).unwrap();
        theirs.save(tmp(&format!("svg-{name}-resvg.png"))).unwrap();
        let (over, allowed) = golden_rule(&ours, &theirs, white);
        writeln!(
            report,
            "{name}: {over} pixels over 16/255, {allowed} allowed, mean {:.3}",
            mean_error(&ours, &theirs)
        )
        .unwrap();
        failed |= over > allowed;
    }
    println!("{report}");
    assert!(!failed, "{report}");
}
