//! SVG drawings (read with `usvg`, which resolves transforms, `use`, styles, shapes and arcs
//! into paths of lines, quadratic and cubic Béziers): every subpath of every visible path
//! becomes one curve, with the segments as they are.
//!
//! - A subpath of lines only is `linear`; of quadratic Béziers only, `quadratic` through
//!   `(p₀, f(½), p₂)` with `f(½) = (p₀ + 2c + p₂)/4`; anything else is `bezier`, a line
//!   `p₀p₁` written as the cubic `(p₀, p₀ + d/3, p₀ + 2d/3, p₁)` (`d = p₁ − p₀`) and a
//!   quadratic `(p₀, c, p₂)` raised to `(p₀, p₀ + ⅔(c − p₀), p₂ + ⅔(c − p₂), p₂)`: the same
//!   polynomials, exactly. A closed subpath is `ends: closed` (its closing line added where
//!   its end is not its start).
//! - Points are in the SVG's user units, `y` negated: scene `y` points up, SVG's down, so the
//!   picture stands as drawn. The `view` is the whole image seen through the `viewBox` and
//!   `preserveAspectRatio`, the image size the SVG's `width` and `height`.
//! - Stroke colour × opacity, width (in pixels of that image), joins, caps, miter limit;
//!   fill colour × opacity and rule (a width through a transform that scales unequally is
//!   `w·√|det|`, the geometric mean of its stretches, listed in the warning); a path's subpaths share one `fill_group`. Group opacity
//!   multiplies its paths' paints.
//! - A first path that is an opaque rectangle over the whole image (a drawing program's page,
//!   a plot's figure patch, the background `render -o x.svg` writes) is the scene's
//!   `background`; without one the background is white, as SVG viewers show a canvas.
//! - What the renderer does not draw is listed in one warning line: text, images, gradients
//!   (drawn in the mean colour of their stops), patterns, filters, clip paths, masks, dashes.

use super::Options;
use crate::error::{Error, ImportError};
use crate::kind::{Ends, KindName};
use crate::scene::{ColorSpec, CurveSpec, Scene, StrokeSpec, ViewSpec, MAX_IMAGE_SIDE};
use crate::style::{Cap, FillRule, Join, MAX_MITER_LIMIT, MAX_WIDTH};
use std::collections::BTreeMap;
use usvg::tiny_skia_path::PathSegment;

/// Most curves an SVG becomes (its visible paths' subpaths): a drawing of more is refused
/// before its curves are made, as each takes about [`CURVE_BYTES`] imported and
/// [`RENDER_BYTES`] more rendered (a scene's curve form is large; `tests/it/import/tracks.rs`
/// measures both), so a drawing stays within about 2 GB.
pub const MAX_CURVES: usize = 500_000;
/// Memory of one imported subpath, at most, in bytes (the scene's form of a short curve).
pub const CURVE_BYTES: usize = 2_000;
/// Memory of one more curve rendered, at most, in bytes (validated, tessellated, painted thin).
pub const RENDER_BYTES: usize = 2_000;

/// The subpaths of the visible paths under `g`, as [`subpaths`] makes them (one per move, one
/// after a close that no move follows); an upper bound of the curves.
fn count_subpaths(g: &usvg::Group) -> usize {
    g.children()
        .iter()
        .map(|node| match node {
            usvg::Node::Group(g) => count_subpaths(g),
            usvg::Node::Path(p) if p.is_visible() => {
                let (mut n, mut closed) = (0, false);
                for s in p.data().segments() {
                    match s {
                        PathSegment::MoveTo(_) => (n, closed) = (n + 1, false),
                        PathSegment::Close => closed = true,
                        _ if closed => (n, closed) = (n + 1, false),
                        _ => {}
                    }
                }
                n
            }
            _ => 0,
        })
        .sum()
}

/// The background of an imported drawing: white, as SVG viewers show a transparent canvas.
pub const BACKGROUND: &str = "#ffffff";

/// A 2D affine map `p ↦ (a·x + c·y + e, b·x + d·y + f)`, in f64.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Affine([f64; 6]);

impl Affine {
    fn of(t: usvg::Transform) -> Affine {
        Affine([t.sx, t.ky, t.kx, t.sy, t.tx, t.ty].map(f64::from))
    }

    fn apply(&self, x: f64, y: f64) -> [f64; 2] {
        let [a, b, c, d, e, f] = self.0;
        [a * x + c * y + e, b * x + d * y + f]
    }

    /// `self ∘ other`.
    fn then_after(&self, other: &Affine) -> Affine {
        let [a, b, c, d, e, f] = self.0;
        let [a2, b2, c2, d2, e2, f2] = other.0;
        Affine([
            a * a2 + c * b2,
            b * a2 + d * b2,
            a * c2 + c * d2,
            b * c2 + d * d2,
            a * e2 + c * f2 + e,
            b * e2 + d * f2 + f,
        ])
    }

    /// The scale a width takes through the map: `√|det|`, the geometric mean of its stretches.
    fn scale(&self) -> f64 {
        let [a, b, c, d, ..] = self.0;
        (a * d - b * c).abs().sqrt()
    }

    /// Whether the map stretches some direction more than another (by over 0.1 %): its
    /// singular values `σ² = (q ± √(q² − 4·det²))/2`, `q = a² + b² + c² + d²`, differ.
    fn unequal(&self) -> bool {
        let [a, b, c, d, ..] = self.0;
        let q = a * a + b * b + c * c + d * d;
        let det = a * d - b * c;
        let root = (q * q - 4.0 * det * det).max(0.0).sqrt();
        let (hi, lo) = (
            ((q + root) / 2.0).sqrt(),
            ((q - root) / 2.0).max(0.0).sqrt(),
        );
        hi > lo * 1.001
    }
}

/// The map from user units to the image's pixels by the root's `viewBox` and
/// `preserveAspectRatio` (SVG 1.1 §7.8): scales `W/w`, `H/h` (`none`), or their smaller
/// (`meet`, the default) or larger (`slice`) for both, the box aligned by `xMin|xMid|xMax` and
/// `YMin|YMid|YMax` in the image.
fn viewbox_map(root: usvg::roxmltree::Node, size: [f64; 2]) -> Affine {
    let numbers: Vec<f64> = root
        .attribute("viewBox")
        .unwrap_or("")
        .split(|c: char| c.is_ascii_whitespace() || c == ',')
        .filter(|s| !s.is_empty())
        .map_while(|s| s.parse().ok())
        .collect();
    let [x, y, w, h] = match numbers[..] {
        [x, y, w, h] if w > 0.0 && h > 0.0 && [x, y, w, h].iter().all(|v| v.is_finite()) => {
            [x, y, w, h]
        }
        _ => return Affine([1.0, 0.0, 0.0, 1.0, 0.0, 0.0]),
    };
    let aspect = root.attribute("preserveAspectRatio").unwrap_or("");
    let mut words = aspect.split_ascii_whitespace().filter(|w| *w != "defer");
    let align = words.next().unwrap_or("xMidYMid");
    let slice = words.next() == Some("slice");
    let (mut sx, mut sy) = (size[0] / w, size[1] / h);
    let (mut fx, mut fy) = (0.5, 0.5);
    if align != "none" {
        let s = if slice { sx.max(sy) } else { sx.min(sy) };
        (sx, sy) = (s, s);
        let at = |name: &str, min: &str, max: &str| {
            if name.contains(min) {
                0.0
            } else if name.contains(max) {
                1.0
            } else {
                0.5
            }
        };
        fx = at(align, "xMin", "xMax");
        fy = at(align, "YMin", "YMax");
    }
    let tx = (size[0] - w * sx) * fx - x * sx;
    let ty = (size[1] - h * sy) * fy - y * sy;
    Affine([sx, 0.0, 0.0, sy, tx, ty])
}

/// One segment of a subpath, in user units.
#[derive(Debug, Clone, Copy)]
enum Seg {
    Line([f64; 2]),
    Quad([f64; 2], [f64; 2]),
    Cubic([f64; 2], [f64; 2], [f64; 2]),
}

impl Seg {
    fn end(&self) -> [f64; 2] {
        match *self {
            Seg::Line(p) | Seg::Quad(_, p) | Seg::Cubic(_, _, p) => p,
        }
    }
}

#[derive(Debug, Default)]
struct Subpath {
    start: [f64; 2],
    segs: Vec<Seg>,
    closed: bool,
}

/// What was left out or drawn otherwise, counted for the warning line: `(how, one, many)`.
#[derive(Default)]
struct Notes(BTreeMap<(&'static str, &'static str, &'static str), usize>);

const LEFT_OUT: &str = "left out";
const MEAN: &str = "drawn in the mean colour of their stops";

impl Notes {
    fn add(&mut self, how: &'static str, one: &'static str, many: &'static str) {
        *self.0.entry((how, one, many)).or_default() += 1;
    }

    /// `PATH: not drawn as in the SVG: 2 text elements, 1 image (left out); 5 gradients (…)`.
    fn line(&self, path: &str) -> Option<String> {
        let mut groups: Vec<(&str, Vec<String>)> = Vec::new();
        for (&(how, one, many), &n) in &self.0 {
            let item = format!("{n} {}", if n == 1 { one } else { many });
            match groups.iter_mut().find(|(h, _)| *h == how) {
                Some((_, items)) => items.push(item),
                None => groups.push((how, vec![item])),
            }
        }
        if groups.is_empty() {
            return None;
        }
        let parts: Vec<String> = groups
            .into_iter()
            .map(|(how, items)| format!("{} ({how})", items.join(", ")))
            .collect();
        Some(format!(
            "{path}: not drawn as in the SVG: {}",
            parts.join("; ")
        ))
    }
}

/// An imported drawing and its warning line (what is not a path, or not drawn as in the SVG).
pub struct Drawing {
    /// The scene.
    pub scene: Scene,
    /// One line, or `None` when every element became curves as it is.
    pub warning: Option<String>,
}

/// Reads SVG `text` (`path` names it in errors and the warning).
pub fn read(text: &str, path: &str, options: &Options) -> Result<Drawing, Error> {
    if options.kind.is_some() || options.alpha.is_some() {
        return Err(Error::Usage(
            "--kind and --alpha apply to point data (GPX, CSV, GeoJSON): an SVG path keeps its \
             own segments"
                .into(),
        ));
    }
    let syntax = |why: String| ImportError::Syntax {
        path: path.to_string(),
        format: "SVG",
        why,
    };
    let xml_options = usvg::roxmltree::ParsingOptions {
        allow_dtd: true,
        ..Default::default()
    };
    let doc = usvg::roxmltree::Document::parse_with_options(text, xml_options)
        .map_err(|e| syntax(e.to_string()))?;
    let mut notes = Notes::default();
    // usvg without its text feature drops text silently: counted here, from the XML.
    for n in doc.descendants().filter(|n| n.is_element()) {
        match n.tag_name().name() {
            "text" => notes.add(LEFT_OUT, "text element", "text elements"),
            "foreignObject" => notes.add(LEFT_OUT, "foreign object", "foreign objects"),
            _ => {}
        }
    }
    let resolvers = usvg::Resolvers {
        // Linked image files are never read: images are not drawn.
        image_href: usvg::ImageHrefResolver {
            resolve_string: Box::new(|_, _, _| None),
            ..Default::default()
        },
    };
    let tree = usvg::Tree::from_xmltree(&doc, &usvg::Options::default(), &resolvers)
        .map_err(|e| syntax(e.to_string()))?;
    let subpaths = count_subpaths(tree.root());
    if subpaths > MAX_CURVES {
        return Err(super::at(
            path,
            "the drawing",
            format!(
                "{subpaths} subpaths would be {subpaths} curves, about {} MB to import and \
                 {} MB more to render: more than the {MAX_CURVES} curves an SVG may become",
                subpaths * CURVE_BYTES / 1_000_000,
                subpaths * RENDER_BYTES / 1_000_000
            ),
        ));
    }
    let size = [
        f64::from(tree.size().width()),
        f64::from(tree.size().height()),
    ];
    let side = |v: f64, what: &str| -> Result<u32, Error> {
        let px = v.round();
        if (1.0..=f64::from(MAX_IMAGE_SIDE)).contains(&px) {
            Ok(px as u32)
        } else {
            Err(super::at(
                path,
                "the svg element",
                format!("its {what} {v} is outside 1 to {MAX_IMAGE_SIDE} pixels"),
            ))
        }
    };
    let (width, height) = (side(size[0], "width")?, side(size[1], "height")?);
    let to_pixels = viewbox_map(doc.root_element(), size);
    // The XML tree is read: its nodes need not stay beside the curves.
    drop(doc);
    let [a, _, _, d, e, f] = to_pixels.0;
    // User units of the image's corners, y negated.
    let (x0, x1) = ((0.0 - e) / a, (size[0] - e) / a);
    let (y0, y1) = ((0.0 - f) / d, (size[1] - f) / d);
    let to_user = Affine([1.0 / a, 0.0, 0.0, 1.0 / d, -e / a, -f / d]);
    let mut reader = Reader {
        options,
        to_user,
        size,
        notes,
        curves: Vec::new(),
        groups: 0,
        background: None,
        first: true,
    };
    reader.group(tree.root(), 1.0);
    // Every curve's form is about 700 bytes: no doubling's slack kept beside them.
    reader.curves.shrink_to_fit();
    if reader.curves.is_empty() {
        return Err(ImportError::Empty {
            path: path.to_string(),
            what: "no path with a visible stroke or fill".into(),
        }
        .into());
    }
    let scene = Scene {
        width: Some(width),
        height: Some(height),
        background: Some(match reader.background {
            Some(c) => ColorSpec::Floats(c.to_vec()),
            None => ColorSpec::Hex(BACKGROUND.into()),
        }),
        view: Some(ViewSpec {
            min: [x0, -y1],
            max: [x1, -y0],
        }),
        curves: reader.curves,
        ..Scene::default()
    };
    Ok(Drawing {
        warning: reader.notes.line(path),
        scene,
    })
}

struct Reader<'a> {
    options: &'a Options,
    /// Pixels of the image to user units.
    to_user: Affine,
    notes: Notes,
    /// The image's size in pixels.
    size: [f64; 2],
    curves: Vec<CurveSpec>,
    groups: i64,
    /// The first path's colour where it is an opaque rectangle over the whole image.
    background: Option<[f64; 4]>,
    /// No painted path seen yet.
    first: bool,
}

impl Reader<'_> {
    /// Whether `p`, the first painted path, is a background: one closed rectangle of lines
    /// whose corners are the image's, filled opaque, not stroked.
    fn is_background(&self, p: &usvg::Path, to_pixels: &Affine, fill: Option<[f64; 4]>) -> bool {
        if !fill.is_some_and(|c| c[3] >= 1.0) || p.stroke().is_some() {
            return false;
        }
        let mut corners = Vec::new();
        for seg in p.data().segments() {
            match seg {
                PathSegment::MoveTo(q) | PathSegment::LineTo(q) => {
                    corners.push(to_pixels.apply(f64::from(q.x), f64::from(q.y)))
                }
                PathSegment::Close => {}
                _ => return false,
            }
        }
        let [w, h] = self.size;
        let near = |a: f64, b: f64| (a - b).abs() <= 1e-6 * w.max(h);
        let at_corner =
            |q: &[f64; 2]| (near(q[0], 0.0) || near(q[0], w)) && (near(q[1], 0.0) || near(q[1], h));
        let distinct = |a: f64, b: f64| corners.iter().any(|q| near(q[0], a) && near(q[1], b));
        (4..=5).contains(&corners.len())
            && corners.iter().all(at_corner)
            && [[0.0, 0.0], [w, 0.0], [w, h], [0.0, h]]
                .iter()
                .all(|c| distinct(c[0], c[1]))
    }

    fn group(&mut self, g: &usvg::Group, opacity: f64) {
        let opacity = opacity * f64::from(g.opacity().get());
        if !g.filters().is_empty() {
            self.notes.add(LEFT_OUT, "filter", "filters");
        }
        if g.clip_path().is_some() {
            self.notes.add(LEFT_OUT, "clip path", "clip paths");
        }
        if g.mask().is_some() {
            self.notes.add(LEFT_OUT, "mask", "masks");
        }
        for node in g.children() {
            match node {
                usvg::Node::Group(g) => self.group(g, opacity),
                usvg::Node::Path(p) => self.path(p, opacity),
                usvg::Node::Image(_) => self.notes.add(LEFT_OUT, "image", "images"),
                usvg::Node::Text(_) => self.notes.add(LEFT_OUT, "text element", "text elements"),
            }
        }
    }

    /// A paint as a colour: a gradient by the mean of its stops.
    fn paint(&mut self, paint: &usvg::Paint, opacity: f64) -> Option<[f64; 4]> {
        let rgb = |c: usvg::Color| [c.red, c.green, c.blue].map(|v| f64::from(v) / 255.0);
        let mean = |stops: &[usvg::Stop]| {
            let n = stops.len().max(1) as f64;
            let mut m = [0.0; 4];
            for s in stops {
                let [r, g, b] = rgb(s.color());
                let a = f64::from(s.opacity().get());
                for (mi, v) in m.iter_mut().zip([r, g, b, a]) {
                    *mi += v / n;
                }
            }
            m
        };
        let [r, g, b, a] = match paint {
            usvg::Paint::Color(c) => {
                let [r, g, b] = rgb(*c);
                [r, g, b, 1.0]
            }
            usvg::Paint::LinearGradient(l) => {
                self.notes.add(MEAN, "gradient paint", "gradient paints");
                mean(l.stops())
            }
            usvg::Paint::RadialGradient(r) => {
                self.notes.add(MEAN, "gradient paint", "gradient paints");
                mean(r.stops())
            }
            usvg::Paint::Pattern(_) => {
                self.notes.add(LEFT_OUT, "pattern paint", "pattern paints");
                return None;
            }
        };
        let a = a * opacity;
        (a > 0.0).then_some([r, g, b, a])
    }

    fn path(&mut self, p: &usvg::Path, opacity: f64) {
        if !p.is_visible() {
            return;
        }
        let to_pixels = Affine::of(p.abs_transform());
        let map = self.to_user.then_after(&to_pixels);
        let fill = p.fill().and_then(|f| {
            let color = self.paint(f.paint(), opacity * f64::from(f.opacity().get()))?;
            let rule = match f.rule() {
                usvg::FillRule::NonZero => FillRule::Nonzero,
                usvg::FillRule::EvenOdd => FillRule::Evenodd,
            };
            Some((color, rule))
        });
        let stroke = p.stroke().and_then(|s| {
            let color = self.paint(s.paint(), opacity * f64::from(s.opacity().get()))?;
            let width = f64::from(s.width().get()) * to_pixels.scale();
            (width > 0.0).then_some((color, width, s))
        });
        if fill.is_none() && stroke.is_none() {
            return;
        }
        if std::mem::take(&mut self.first) && self.is_background(p, &to_pixels, fill.map(|f| f.0)) {
            self.background = fill.map(|f| f.0);
            return;
        }
        if stroke.is_some() && to_pixels.unequal() {
            self.notes.add(
                "drawn at the geometric mean width",
                "stroke under an unequal scale",
                "strokes under unequal scales",
            );
        }
        if stroke.as_ref().is_some_and(|s| s.2.dasharray().is_some()) {
            self.notes
                .add("drawn solid", "dashed stroke", "dashed strokes");
        }
        if fill.is_some() && stroke.is_some() && p.paint_order() == usvg::PaintOrder::StrokeAndFill
        {
            self.notes.add(
                "drawn after the fill",
                "stroke painted first",
                "strokes painted first",
            );
        }
        let group = fill.is_some().then(|| {
            self.groups += 1;
            self.groups
        });
        for sub in subpaths(p.data(), &map) {
            let Some(mut c) = curve(&sub) else { continue };
            self.options.finish(&mut c);
            if let Some((color, rule)) = fill {
                c.fill = Some(ColorSpec::Floats(color.to_vec()));
                c.fill_rule = Some(rule);
                c.fill_group = group;
            }
            match &stroke {
                Some((color, width, s)) => {
                    c.color = Some(ColorSpec::Floats(color.to_vec()));
                    if self.options.line_width.is_none() {
                        if *width > MAX_WIDTH {
                            self.notes
                                .add("drawn 512 px wide", "wider stroke", "wider strokes");
                        }
                        c.width = Some(width.min(MAX_WIDTH));
                    }
                    c.join = Some(match s.linejoin() {
                        usvg::LineJoin::Miter | usvg::LineJoin::MiterClip => Join::Miter,
                        usvg::LineJoin::Round => Join::Round,
                        usvg::LineJoin::Bevel => Join::Bevel,
                    });
                    c.cap = Some(match s.linecap() {
                        usvg::LineCap::Butt => Cap::Butt,
                        usvg::LineCap::Round => Cap::Round,
                        usvg::LineCap::Square => Cap::Square,
                    });
                    c.miter_limit =
                        Some(f64::from(s.miterlimit().get()).clamp(1.0, MAX_MITER_LIMIT));
                }
                None => {
                    // No stroke, so no width (`--line-width` sets every curve's).
                    c.stroke = Some(StrokeSpec::None);
                    c.width = None;
                }
            }
            self.curves.push(c);
        }
    }
}

/// The subpaths of `data`, mapped by `map` and `y` negated.
fn subpaths(data: &usvg::tiny_skia_path::Path, map: &Affine) -> Vec<Subpath> {
    let pt = |p: usvg::tiny_skia_path::Point| {
        let [x, y] = map.apply(f64::from(p.x), f64::from(p.y));
        [x, -y]
    };
    let mut out: Vec<Subpath> = Vec::new();
    let mut current: Option<Subpath> = None;
    for seg in data.segments() {
        let s = match seg {
            PathSegment::MoveTo(p) => {
                out.extend(current.take());
                current = Some(Subpath {
                    start: pt(p),
                    ..Subpath::default()
                });
                continue;
            }
            PathSegment::Close => {
                if let Some(mut c) = current.take() {
                    c.closed = true;
                    let start = c.start;
                    out.push(c);
                    // A segment after a close without a move starts at the closed start.
                    current = Some(Subpath {
                        start,
                        ..Subpath::default()
                    });
                }
                continue;
            }
            PathSegment::LineTo(p) => Seg::Line(pt(p)),
            PathSegment::QuadTo(c, p) => Seg::Quad(pt(c), pt(p)),
            PathSegment::CubicTo(c1, c2, p) => Seg::Cubic(pt(c1), pt(c2), pt(p)),
        };
        current
            .get_or_insert_with(|| Subpath {
                start: s.end(),
                ..Subpath::default()
            })
            .segs
            .push(s);
    }
    out.extend(current);
    out.retain(|s| !s.segs.is_empty());
    out
}

/// The curve of one subpath: the kind its segments need, closed where it is (see the module
/// documentation), every optional field but `points`, `kind` and `ends` unset.
fn curve(sub: &Subpath) -> Option<CurveSpec> {
    let mut segs = sub.segs.clone();
    let last = segs.last()?.end();
    if sub.closed && last != sub.start {
        segs.push(Seg::Line(sub.start));
    }
    let all = |f: fn(&Seg) -> bool| segs.iter().all(f);
    let mut kind = if all(|s| matches!(s, Seg::Line(_))) {
        KindName::Linear
    } else if all(|s| matches!(s, Seg::Quad(..))) {
        KindName::Quadratic
    } else {
        KindName::Bezier
    };
    // A closed quadratic needs two segments; one is a closed bezier.
    if sub.closed && kind == KindName::Quadratic && segs.len() < 2 {
        kind = KindName::Bezier;
    }
    let mut points = vec![sub.start];
    let mut from = sub.start;
    let lerp =
        |a: [f64; 2], b: [f64; 2], t: f64| [a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t];
    for s in &segs {
        match (kind, *s) {
            (KindName::Linear, Seg::Line(p)) => points.push(p),
            (KindName::Quadratic, Seg::Quad(c, p)) => {
                let mid = [0, 1].map(|i| (from[i] + 2.0 * c[i] + p[i]) / 4.0);
                points.extend([mid, p]);
            }
            (_, Seg::Line(p)) => {
                points.extend([lerp(from, p, 1.0 / 3.0), lerp(from, p, 2.0 / 3.0), p]);
            }
            (_, Seg::Quad(c, p)) => {
                points.extend([lerp(from, c, 2.0 / 3.0), lerp(p, c, 2.0 / 3.0), p]);
            }
            (_, Seg::Cubic(c1, c2, p)) => points.extend([c1, c2, p]),
        }
        from = s.end();
    }
    let mut ends = None;
    // Closed: the last point is the first again, which the wrap-around joins.
    let closable = match kind {
        KindName::Linear => segs.len() >= 3,
        _ => true,
    };
    if sub.closed && closable {
        points.pop();
        ends = Some(Ends::Closed);
    }
    Some(CurveSpec::new(kind, points.into_iter().map(|p| p.to_vec()))).map(|mut c| {
        c.ends = ends;
        c
    })
}
