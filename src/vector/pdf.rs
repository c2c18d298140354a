//! A [`Drawing`] as a one-page PDF (written with `pdf-writer`): the page `W × H` points, one
//! point a pixel, the content flipped so that it is drawn in the image's y-down pixels;
//! quadratic segments raised to cubics (`(p₀, p₀ + ⅔(c − p₀), p₂ + ⅔(c − p₂), p₂)`, exact);
//! opacity through one graphics state per alpha pair; text in Courier, the standard monospace
//! font every reader has (its advance, 0.6 em, is the PNG font's), WinAnsi-encoded: characters
//! WinAnsi lacks are written as `?` and named in one warning ([`warnings`]).

use super::{Contour, Drawing, Item, Segment};
use crate::style::{Cap, FillRule, Join};
use crate::text::Align;
use pdf_writer::types::{LineCapStyle, LineJoinStyle};
use pdf_writer::{Content, Finish, Name, Pdf, Rect, Ref, Str};
use std::io::{self, Write};

/// Writes `d` as a PDF document.
pub fn write(d: &Drawing, w: &mut dyn Write) -> io::Result<()> {
    w.write_all(&bytes(d))
}

/// The PDF's bytes.
pub fn bytes(d: &Drawing) -> Vec<u8> {
    let (catalog, pages, page, font, content_id) = (
        Ref::new(1),
        Ref::new(2),
        Ref::new(3),
        Ref::new(4),
        Ref::new(5),
    );
    let [width, height] = d.size.map(|v| v as f32);
    let mut alphas: Vec<[u32; 2]> = Vec::new();
    let state = |fill: f32, stroke: f32, alphas: &mut Vec<[u32; 2]>| {
        let key = [fill.to_bits(), stroke.to_bits()];
        let i = alphas.iter().position(|k| *k == key).unwrap_or_else(|| {
            alphas.push(key);
            alphas.len() - 1
        });
        format!("A{i}")
    };
    let mut c = Content::new();
    // Pixels: x right, y down from the top-left corner.
    c.transform([1.0, 0.0, 0.0, -1.0, 0.0, height]);
    let bg = d.background;
    let gs = state(bg[3], 1.0, &mut alphas);
    c.set_parameters(Name(gs.as_bytes()));
    c.set_fill_rgb(bg[0], bg[1], bg[2]);
    c.rect(0.0, 0.0, width, height);
    c.fill_nonzero();
    for item in &d.items {
        match item {
            Item::Path(shape) => {
                let fa = shape.fill.map_or(1.0, |f| f.color[3]);
                let sa = shape.stroke.map_or(1.0, |s| s.color[3]);
                let gs = state(fa, sa, &mut alphas);
                c.set_parameters(Name(gs.as_bytes()));
                if let Some(f) = shape.fill {
                    c.set_fill_rgb(f.color[0], f.color[1], f.color[2]);
                }
                if let Some(s) = shape.stroke {
                    c.set_stroke_rgb(s.color[0], s.color[1], s.color[2]);
                    c.set_line_width(s.width as f32);
                    c.set_line_join(match s.join {
                        Join::Miter => LineJoinStyle::MiterJoin,
                        Join::Round => LineJoinStyle::RoundJoin,
                        Join::Bevel => LineJoinStyle::BevelJoin,
                    });
                    c.set_line_cap(match s.cap {
                        Cap::Butt => LineCapStyle::ButtCap,
                        Cap::Round => LineCapStyle::RoundCap,
                        Cap::Square => LineCapStyle::ProjectingSquareCap,
                    });
                    c.set_miter_limit(s.miter_limit as f32);
                }
                for k in &shape.contours {
                    contour(&mut c, k);
                }
                let evenodd = shape.fill.is_some_and(|f| f.rule == FillRule::Evenodd);
                match (shape.fill.is_some(), shape.stroke.is_some(), evenodd) {
                    (true, true, false) => c.fill_nonzero_and_stroke(),
                    (true, true, true) => c.fill_even_odd_and_stroke(),
                    (true, false, false) => c.fill_nonzero(),
                    (true, false, true) => c.fill_even_odd(),
                    (false, true, _) => c.stroke(),
                    (false, false, _) => c.end_path(),
                };
            }
            Item::Text(t) => {
                let gs = state(t.color[3], 1.0, &mut alphas);
                c.set_parameters(Name(gs.as_bytes()));
                // The advance at the label's size, as the PNG lays it out: 0.6 em in either font.
                let advance = 0.6 * t.size as f32 * t.text.chars().count() as f32;
                let left = match t.align {
                    Align::Left => t.x as f32,
                    Align::Center => t.x as f32 - advance / 2.0,
                    Align::Right => t.x as f32 - advance,
                };
                // The baseline where the PNG has it: the line box (ascent 0.93, descent 0.24 em)
                // centred on y, so 0.35 em below.
                let base = t.y as f32 + 0.35 * t.size as f32;
                c.set_fill_rgb(t.color[0], t.color[1], t.color[2]);
                c.begin_text();
                c.set_font(Name(b"F1"), t.size as f32);
                // Upright again inside the flipped page.
                c.set_text_matrix([1.0, 0.0, 0.0, -1.0, left, base]);
                c.show(Str(&win_ansi(&t.text)));
                c.end_text();
            }
        }
    }
    let content = c.finish();
    let mut pdf = Pdf::new();
    pdf.catalog(catalog).pages(pages);
    pdf.pages(pages).kids([page]).count(1);
    let first_state = 6;
    {
        let mut p = pdf.page(page);
        p.media_box(Rect::new(0.0, 0.0, width, height))
            .parent(pages)
            .contents(content_id);
        let mut res = p.resources();
        res.fonts().pair(Name(b"F1"), font);
        let mut states = res.ext_g_states();
        for i in 0..alphas.len() {
            let name = format!("A{i}");
            states.pair(Name(name.as_bytes()), Ref::new(first_state + i as i32));
        }
        states.finish();
        res.finish();
        p.finish();
    }
    pdf.type1_font(font)
        .base_font(Name(b"Courier"))
        .encoding_predefined(Name(b"WinAnsiEncoding"));
    pdf.stream(content_id, &content);
    for (i, [fa, sa]) in alphas.iter().enumerate() {
        pdf.ext_graphics(Ref::new(first_state + i as i32))
            .non_stroking_alpha(f32::from_bits(*fa))
            .stroking_alpha(f32::from_bits(*sa));
    }
    pdf.finish()
}

fn contour(c: &mut Content, k: &Contour) {
    let f = |p: [f64; 2]| (p[0] as f32, p[1] as f32);
    let (x, y) = f(k.start);
    c.move_to(x, y);
    let mut at = k.start;
    for s in &k.segments {
        match *s {
            Segment::Line(p) => {
                let (x, y) = f(p);
                c.line_to(x, y);
                at = p;
            }
            Segment::Quad(q, p) => {
                let lerp =
                    |a: [f64; 2], t: f64| f([a[0] + (q[0] - a[0]) * t, a[1] + (q[1] - a[1]) * t]);
                let ((x1, y1), (x2, y2), (x3, y3)) =
                    (lerp(at, 2.0 / 3.0), lerp(p, 2.0 / 3.0), f(p));
                c.cubic_to(x1, y1, x2, y2, x3, y3);
                at = p;
            }
            Segment::Cubic(a, b, p) => {
                let ((x1, y1), (x2, y2), (x3, y3)) = (f(a), f(b), f(p));
                c.cubic_to(x1, y1, x2, y2, x3, y3);
                at = p;
            }
        }
    }
    if k.closed {
        c.close_path();
    }
}

/// The characters of WinAnsiEncoding's codes 0x80–0x9F (PDF 32000-1, Annex D): where it
/// differs from Latin-1 (whose C1 controls are there). Unassigned codes are `'\0'`.
const WIN_ANSI_80: [char; 32] = [
    '€', '\0', '‚', 'ƒ', '„', '…', '†', '‡', 'ˆ', '‰', 'Š', '‹', 'Œ', '\0', 'Ž', '\0', '\0', '‘',
    '’', '“', '”', '•', '–', '—', '˜', '™', 'š', '›', 'œ', '\0', 'ž', 'Ÿ',
];

/// A character's WinAnsi code, if it has one: Latin-1's printable characters and the 27 of
/// codes 0x80–0x9F (€, ‘ ’ “ ”, –, —, …).
fn win_ansi_code(ch: char) -> Option<u8> {
    match u32::from(ch) {
        v @ (0x20..=0x7e | 0xa0..=0xff) => Some(v as u8),
        _ => WIN_ANSI_80
            .iter()
            .position(|&c| c == ch && c != '\0')
            .map(|i| 0x80 + i as u8),
    }
}

/// Text as WinAnsi; characters it lacks as `?` (named by [`warnings`]).
fn win_ansi(s: &str) -> Vec<u8> {
    s.chars()
        .map(|ch| win_ansi_code(ch).unwrap_or(b'?'))
        .collect()
}

/// One line naming the text characters the PDF's Courier cannot show (WinAnsiEncoding has 218
/// characters), written as `?`; `None` when every one is shown. The scene's text is checked
/// against the PNG's font, which draws more, so a title that renders as PNG may lose
/// characters here, and the user is told which.
pub fn warnings(d: &Drawing) -> Option<String> {
    let mut lost: Vec<char> = Vec::new();
    for item in &d.items {
        if let Item::Text(t) = item {
            for ch in t.text.chars() {
                if win_ansi_code(ch).is_none() && !lost.contains(&ch) {
                    lost.push(ch);
                }
            }
        }
    }
    if lost.is_empty() {
        return None;
    }
    let shown = lost
        .iter()
        .take(8)
        .map(|c| format!("U+{:04X} {c}", u32::from(*c)));
    let more = if lost.len() > 8 {
        format!(" and {} more", lost.len() - 8)
    } else {
        String::new()
    };
    Some(format!(
        "the PDF's font (Courier, WinAnsi) has no {}{more}: written as `?` (SVG and PNG show them)",
        shown.collect::<Vec<_>>().join(", ")
    ))
}
