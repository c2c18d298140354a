//! A [`Drawing`] as SVG 1.1: `viewBox="0 0 W H"` in pixels, the background as a full-size
//! rectangle, each item a `<path>` (coordinates rounded to 10⁻⁷ px, in
//! their shortest form) or a `<text>` in DejaVu Sans Mono, the PNG's font.

use super::{hex, Contour, Drawing, Item, Segment};
use crate::style::{Cap, FillRule, Join};
use crate::text::Align;
use std::fmt::Write as _;
use std::io::{self, Write};

/// Writes `d` as an SVG document.
pub fn write(d: &Drawing, w: &mut dyn Write) -> io::Result<()> {
    let [width, height] = d.size;
    writeln!(
        w,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" viewBox="0 0 {width} {height}">"#
    )?;
    writeln!(
        w,
        r#"<rect width="{width}" height="{height}" fill="{}"{}/>"#,
        hex(d.background),
        opacity("fill-opacity", d.background[3])
    )?;
    for item in &d.items {
        match item {
            Item::Path(shape) => {
                let mut attrs = String::new();
                match shape.fill {
                    Some(f) => {
                        let _ = write!(attrs, r#" fill="{}""#, hex(f.color));
                        attrs += &opacity("fill-opacity", f.color[3]);
                        if f.rule == FillRule::Evenodd {
                            attrs += r#" fill-rule="evenodd""#;
                        }
                    }
                    None => attrs += r#" fill="none""#,
                }
                if let Some(s) = shape.stroke {
                    let join = match s.join {
                        Join::Miter => "miter",
                        Join::Bevel => "bevel",
                        Join::Round => "round",
                    };
                    let cap = match s.cap {
                        Cap::Butt => "butt",
                        Cap::Square => "square",
                        Cap::Round => "round",
                    };
                    let _ = write!(
                        attrs,
                        r#" stroke="{}" stroke-width="{}" stroke-linejoin="{join}" stroke-linecap="{cap}" stroke-miterlimit="{}""#,
                        hex(s.color),
                        Num(s.width),
                        Num(s.miter_limit)
                    );
                    attrs += &opacity("stroke-opacity", s.color[3]);
                }
                write!(w, "<path{attrs} d=\"")?;
                for c in &shape.contours {
                    w.write_all(path_data(c).as_bytes())?;
                }
                writeln!(w, "\"/>")?;
            }
            Item::Text(t) => {
                let anchor = match t.align {
                    Align::Left => "start",
                    Align::Center => "middle",
                    Align::Right => "end",
                };
                writeln!(
                    w,
                    r#"<text x="{}" y="{}" font-family="DejaVu Sans Mono, monospace" font-size="{}" text-anchor="{anchor}" dominant-baseline="central" fill="{}"{}>{}</text>"#,
                    Num(t.x),
                    Num(t.y),
                    Num(t.size),
                    hex(t.color),
                    opacity("fill-opacity", t.color[3]),
                    escape(&t.text)
                )?;
            }
        }
    }
    writeln!(w, "</svg>")
}

/// ` NAME="a"` when `a` is below 1.
fn opacity(name: &str, a: f32) -> String {
    if a < 1.0 {
        format!(r#" {name}="{a}""#)
    } else {
        String::new()
    }
}

/// `M x y` then `L`, `Q`, `C` per segment, `Z` when closed.
fn path_data(c: &Contour) -> String {
    let n = Num;
    let mut d = format!("M{} {}", n(c.start[0]), n(c.start[1]));
    for s in &c.segments {
        let _ = match s {
            Segment::Line(p) => write!(d, "L{} {}", n(p[0]), n(p[1])),
            Segment::Quad(a, p) => write!(d, "Q{} {} {} {}", n(a[0]), n(a[1]), n(p[0]), n(p[1])),
            Segment::Cubic(a, b, p) => write!(
                d,
                "C{} {} {} {} {} {}",
                n(a[0]),
                n(a[1]),
                n(b[0]),
                n(b[1]),
                n(p[0]),
                n(p[1])
            ),
        };
    }
    if c.closed {
        d.push('Z');
    }
    d
}

/// Digits after the point of a pixel coordinate: 10⁻⁷ px, far below what any renderer shows.
pub const DECIMALS: i32 = 7;

/// A pixel coordinate rounded to [`DECIMALS`] and written in its shortest form: a vector
/// item's coordinates lie within the guard box (`super::GUARD_PX` around the image), so at most
/// 7 + 1 + 7 digits, never the 300 that `{}` writes for 1e-300 or 1e300.
struct Num(f64);

impl std::fmt::Display for Num {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let k = 10f64.powi(DECIMALS);
        let r = (self.0 * k).round() / k;
        // No `-0`.
        write!(f, "{}", if r == 0.0 { 0.0 } else { r })
    }
}

/// Text with `&`, `<`, `>` and `"` as XML entities.
fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for ch in s.chars() {
        match ch {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            c => out.push(c),
        }
    }
    out
}
