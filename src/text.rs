//! Text in pictures: titles, legends and axis numbers, rasterised on the CPU (ab_glyph, the
//! bundled DejaVu Sans Mono) and blended into the rendered image, so that a picture with text
//! is the same on every backend.
//!
//! The band a scene's title and legend take ([`top_band`]) is laid out here, without knowing
//! scenes: the default view leaves it free of curves, and `crate::legend` fills it. Plots add
//! their axis numbers and names as [`Label`]s of their own.

use ab_glyph::{Font, FontRef, PxScale, ScaleFont};
use image::RgbaImage;

/// DejaVu Sans Mono (Bitstream Vera licence, `fonts/LICENSE-DejaVu.txt`).
const FONT: &[u8] = include_bytes!("../fonts/DejaVuSansMono.ttf");
/// Title size in pixels (the em box).
pub const TITLE_SIZE: f32 = 16.0;
/// Legend and axis text size in pixels.
pub const TEXT_SIZE: f32 = 13.0;

/// The bundled face; it parses (tested), and were it not, text would be left out, not panic.
fn font() -> Option<FontRef<'static>> {
    FontRef::try_from_slice(FONT).ok()
}

/// Where a label's `x` is: its left edge, centre or right edge.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Align {
    /// `x` is the left edge.
    Left,
    /// `x` is the centre.
    Center,
    /// `x` is the right edge.
    Right,
}

/// A line of text, or a filled rectangle (`text` empty, `size` its height, `width` its width).
#[derive(Debug, Clone, PartialEq)]
pub struct Label {
    /// The text (one line).
    pub text: String,
    /// Horizontal position in pixels, by `align`.
    pub x: f32,
    /// Vertical centre of the line in pixels (y down).
    pub y: f32,
    /// Em size in pixels.
    pub size: f32,
    /// Straight RGBA.
    pub color: [f32; 4],
    /// What `x` is.
    pub align: Align,
    /// For a rectangle: its width in pixels (0 for text).
    pub width: f32,
}

impl Label {
    /// Text at `(x, y)`.
    pub fn text(text: &str, x: f32, y: f32, size: f32, color: [f32; 4], align: Align) -> Label {
        Label {
            text: text.to_string(),
            x,
            y,
            size,
            color,
            align,
            width: 0.0,
        }
    }

    /// A filled rectangle with its left edge at `x`, centred on `y`.
    pub fn rect(x: f32, y: f32, width: f32, height: f32, color: [f32; 4]) -> Label {
        Label {
            text: String::new(),
            x,
            y,
            size: height,
            color,
            align: Align::Left,
            width,
        }
    }
}

/// The width of `text` at `size` pixels.
pub fn text_width(text: &str, size: f32) -> f32 {
    let Some(font) = font() else { return 0.0 };
    let sf = font.as_scaled(PxScale::from(size));
    let mut w = 0.0;
    let mut prev = None;
    for c in text.chars() {
        let id = sf.glyph_id(c);
        if let Some(p) = prev {
            w += sf.kern(p, id);
        }
        w += sf.h_advance(id);
        prev = Some(id);
    }
    w
}

/// Why `c` cannot be drawn by [`Overlay`], which places one glyph of the bundled face per
/// character, left to right, without shaping: `None` when it can.
fn undrawable_char(c: char) -> Option<&'static str> {
    let u = c as u32;
    let format = matches!(u, 0xAD | 0x034F | 0x061C | 0x115F | 0x1160 | 0x180E
        | 0x200B..=0x200F | 0x2028..=0x202E | 0x2060..=0x206F | 0xFEFF | 0xFFF9..=0xFFFB);
    let combining = matches!(u, 0x0300..=0x036F | 0x0483..=0x0489 | 0x1AB0..=0x1AFF
        | 0x1DC0..=0x1DFF | 0x20D0..=0x20FF | 0xFE00..=0xFE0F | 0xFE20..=0xFE2F);
    let right_to_left = matches!(u, 0x0590..=0x08FF | 0xFB1D..=0xFDFF | 0xFE70..=0xFEFC
        | 0x10800..=0x10FFF | 0x1E800..=0x1EFFF);
    if c.is_control() || format {
        Some("an invisible control or format character")
    } else if combining {
        Some("a combining mark, which needs text shaping")
    } else if right_to_left {
        Some("in a right-to-left script, which needs text shaping")
    } else if font().is_some_and(|f| f.glyph_id(c).0 == 0) {
        Some("not in the bundled font (DejaVu Sans Mono)")
    } else {
        None
    }
}

/// The first character of `text` that [`Overlay`] cannot draw as it is meant to look, as
/// `U+XXXX is …` (the character itself is not echoed: it may be invisible or reorder the
/// line it is printed in).
pub fn undrawable(text: &str) -> Option<String> {
    text.chars()
        .find_map(|c| undrawable_char(c).map(|why| format!("U+{:04X} is {why}", c as u32)))
}

/// The em size of a label `size` pixels high: labels are scaled by their line height,
/// `ascent − descent`, which vector formats' font sizes are not
/// (`em = size · units_per_em / (ascent − descent)`).
pub fn em_size(size: f32) -> f32 {
    let Some(font) = font() else { return size };
    let height = font.ascent_unscaled() - font.descent_unscaled();
    match font.units_per_em() {
        Some(upm) if height > 0.0 => size * upm / height,
        _ => size,
    }
}

/// Rasterised labels: coverage per pixel, blended into an image or into bands of its rows.
#[derive(Debug, Clone, Default)]
pub struct Overlay {
    /// `(x, y, colour, alpha)`, in drawing order.
    pixels: Vec<(u32, u32, [f32; 3], f32)>,
    /// The rows touched, `first..end` (empty when there is nothing to draw).
    rows: std::ops::Range<u32>,
}

impl Overlay {
    /// Rasterises `labels` for an image of `width × height`.
    pub fn new(labels: &[Label], width: u32, height: u32) -> Overlay {
        let Some(font) = font() else {
            return Overlay::default();
        };
        let mut pixels = Vec::new();
        let mut put = |x: i64, y: i64, c: [f32; 4], cov: f32| {
            if x >= 0 && y >= 0 && (x as u64) < width as u64 && (y as u64) < height as u64 {
                let a = (cov.clamp(0.0, 1.0) * c[3]).clamp(0.0, 1.0);
                if a > 0.0 {
                    pixels.push((x as u32, y as u32, [c[0], c[1], c[2]], a));
                }
            }
        };
        for l in labels {
            if l.text.is_empty() {
                let (x0, y0) = (l.x.round() as i64, (l.y - l.size / 2.0).round() as i64);
                for y in y0..y0 + l.size.round() as i64 {
                    for x in x0..x0 + l.width.round() as i64 {
                        put(x, y, l.color, 1.0);
                    }
                }
                continue;
            }
            let sf = font.as_scaled(PxScale::from(l.size));
            let w = text_width(&l.text, l.size);
            let left = match l.align {
                Align::Left => l.x,
                Align::Center => l.x - w / 2.0,
                Align::Right => l.x - w,
            };
            // Centre the line's ink box (ascent to descent) on y, on whole pixels.
            let baseline = (l.y + (sf.ascent() + sf.descent()) / 2.0).round();
            let mut caret = left.round();
            let mut prev = None;
            for c in l.text.chars() {
                let id = sf.glyph_id(c);
                if let Some(p) = prev {
                    caret += sf.kern(p, id);
                }
                let glyph = id.with_scale_and_position(l.size, ab_glyph::point(caret, baseline));
                caret += sf.h_advance(id);
                prev = Some(id);
                if let Some(outline) = font.outline_glyph(glyph) {
                    let b = outline.px_bounds();
                    outline.draw(|gx, gy, cov| {
                        put(
                            b.min.x as i64 + gx as i64,
                            b.min.y as i64 + gy as i64,
                            l.color,
                            cov,
                        )
                    });
                }
            }
        }
        let first = pixels.iter().map(|p| p.1).min().unwrap_or(0);
        let end = pixels.iter().map(|p| p.1 + 1).max().unwrap_or(0);
        Overlay {
            pixels,
            rows: first..end,
        }
    }

    /// Whether there is nothing to draw.
    pub fn is_empty(&self) -> bool {
        self.pixels.is_empty()
    }

    /// Blends into a whole image.
    pub fn apply(&self, image: &mut RgbaImage) {
        let width = image.width();
        self.apply_rows(image.as_mut(), width, 0);
    }

    /// Blends into `rows`: tightly packed RGBA rows of an image `width` pixels wide, the first
    /// being row `first_row` (a band of a streamed image).
    pub fn apply_rows(&self, rows: &mut [u8], width: u32, first_row: u32) {
        let stride = width as usize * 4;
        if stride == 0 {
            return;
        }
        let end_row = first_row + (rows.len() / stride) as u32;
        if self.rows.end <= first_row || self.rows.start >= end_row {
            return;
        }
        for &(x, y, c, a) in &self.pixels {
            if y < first_row || y >= end_row || x >= width {
                continue;
            }
            let i = (y - first_row) as usize * stride + x as usize * 4;
            for k in 0..3 {
                let dst = rows[i + k] as f32 / 255.0;
                let v = dst * (1.0 - a) + c[k] * a;
                rows[i + k] = (v * 255.0).round().clamp(0.0, 255.0) as u8;
            }
            let dst = rows[i + 3] as f32 / 255.0;
            rows[i + 3] = ((dst + a * (1.0 - dst)) * 255.0).round().clamp(0.0, 255.0) as u8;
        }
    }
}

/// Light text on a dark background, dark on a light one.
pub fn ink(background: [f32; 4]) -> [f32; 4] {
    let luma = 0.2126 * background[0] + 0.7152 * background[1] + 0.0722 * background[2];
    if luma < 0.5 {
        [0.88, 0.88, 0.92, 1.0]
    } else {
        [0.1, 0.1, 0.14, 1.0]
    }
}

/// Space around the title and between legend entries, in pixels.
pub const PAD: f32 = 6.0;
/// Width of a legend entry's colour swatch, in pixels.
pub const SWATCH: f32 = 18.0;
/// Height of one legend row, in pixels.
pub const ROW: f32 = TEXT_SIZE + 5.0;

/// The legend's rows: entries left to right, wrapped at `width`, each row centred. Returns each
/// entry's left edge and row, and the number of rows.
pub fn legend_rows(labels: &[&str], width: f32) -> (Vec<(f32, usize)>, usize) {
    let widths: Vec<f32> = labels.iter().map(|l| entry_width(l)).collect();
    rows_of(&widths, width)
}

/// Most rows a legend takes: a scene of more labels than fit shows the first ones and ends in
/// `… and K more` ([`legend_layout`]), so that the legend never covers the picture.
pub const MAX_LEGEND_ROWS: usize = 4;

/// A legend's entries as drawn: the first `shown` labels at `place` (left edge, row), then,
/// where labels are left out, the text `… and K more` at its place; `rows` in all, at most
/// [`MAX_LEGEND_ROWS`].
#[derive(Debug, Clone, PartialEq)]
pub struct LegendLayout {
    /// Left edge and row of each shown entry.
    pub place: Vec<(f32, usize)>,
    /// How many of the labels are shown (the first ones).
    pub shown: usize,
    /// `(text, left edge, row)` of the entry that counts the labels left out.
    pub more: Option<(String, f32, usize)>,
    /// Rows in all.
    pub rows: usize,
}

/// The legend of `labels` in an image `width` pixels wide: [`legend_rows`] where they fit
/// in [`MAX_LEGEND_ROWS`]; else the longest first part of them that fits there together with
/// `… and K more` (K the labels left out).
pub fn legend_layout(labels: &[&str], width: f32) -> LegendLayout {
    // The greedy rows of a prefix are the prefix of the rows: lay out until a row too many.
    let mut widths = Vec::new();
    let mut fits = labels.len();
    for (i, l) in labels.iter().enumerate() {
        widths.push(entry_width(l));
        if rows_of(&widths, width).1 > MAX_LEGEND_ROWS {
            widths.pop();
            fits = i;
            break;
        }
    }
    if fits == labels.len() {
        let (place, rows) = rows_of(&widths, width);
        return LegendLayout {
            place,
            shown: fits,
            more: None,
            rows,
        };
    }
    let mut shown = fits;
    loop {
        let text = format!("… and {} more", labels.len() - shown);
        let mut w = widths[..shown].to_vec();
        w.push(text_width(&text, TEXT_SIZE));
        let (mut place, rows) = rows_of(&w, width);
        if rows <= MAX_LEGEND_ROWS || shown == 0 {
            let (x, row) = place.pop().unwrap_or((PAD, 0));
            return LegendLayout {
                place,
                shown,
                more: Some((text, x, row)),
                rows,
            };
        }
        shown -= 1;
    }
}

/// The width of a legend entry: its swatch, a gap, its label.
fn entry_width(label: &str) -> f32 {
    SWATCH + PAD + text_width(label, TEXT_SIZE)
}

/// Entries of `widths` left to right, wrapped at `width`, each row centred: each entry's left
/// edge and row, and the number of rows.
fn rows_of(widths: &[f32], width: f32) -> (Vec<(f32, usize)>, usize) {
    let mut rows: Vec<Vec<usize>> = vec![];
    let mut used = f32::INFINITY;
    for (i, w) in widths.iter().enumerate() {
        if used + 3.0 * PAD + w > width - 2.0 * PAD {
            rows.push(vec![]);
            used = -3.0 * PAD;
        }
        used += 3.0 * PAD + w;
        if let Some(r) = rows.last_mut() {
            r.push(i);
        }
    }
    let mut place = vec![(0.0, 0); widths.len()];
    for (r, row) in rows.iter().enumerate() {
        let total: f32 = row.iter().map(|&i| widths[i]).sum::<f32>()
            + 3.0 * PAD * (row.len().saturating_sub(1)) as f32;
        let mut x = ((width - total) / 2.0).max(PAD);
        for &i in row {
            place[i] = (x, r);
            x += widths[i] + 3.0 * PAD;
        }
    }
    (place, rows.len())
}

/// The smallest size a title shrinks to before it wraps onto more lines, in pixels.
pub const TITLE_MIN_SIZE: f32 = 11.0;

/// A title laid out to fit an image's width: its lines and their em size.
#[derive(Debug, Clone, PartialEq)]
pub struct TitleLayout {
    /// The lines, top to bottom.
    pub lines: Vec<String>,
    /// Em size of every line, in pixels.
    pub size: f32,
    /// Whether some line still overflows the width (a word too long for it): drawn cut at
    /// the image's edges; `check` warns.
    pub overflows: bool,
}

/// Words of `text` greedily wrapped into lines no wider than `room` at `size` (a word wider
/// than `room` stands on a line of its own).
fn wrap(text: &str, size: f32, room: f32) -> Vec<String> {
    let mut lines: Vec<String> = vec![];
    for word in text.split_whitespace() {
        match lines.last_mut() {
            Some(line) if text_width(&format!("{line} {word}"), size) <= room => {
                line.push(' ');
                line.push_str(word);
            }
            _ => lines.push(word.to_string()),
        }
    }
    lines
}

/// The title of an image `width` pixels wide: on one line at [`TITLE_SIZE`] when it fits
/// within the width less [`PAD`] either side; else wrapped onto two lines, shrinking from
/// [`TITLE_SIZE`] to [`TITLE_MIN_SIZE`] until the lines fit; else wrapped at
/// [`TITLE_MIN_SIZE`] onto as many lines as it takes.
pub fn title_layout(title: &str, width: u32) -> TitleLayout {
    let room = width as f32 - 2.0 * PAD;
    let fits = |lines: &[String], size: f32| lines.iter().all(|l| text_width(l, size) <= room);
    let one = vec![title.trim().to_string()];
    if fits(&one, TITLE_SIZE) {
        return TitleLayout {
            lines: one,
            size: TITLE_SIZE,
            overflows: false,
        };
    }
    let mut size = TITLE_SIZE;
    while size >= TITLE_MIN_SIZE {
        let lines = wrap(title, size, room);
        if lines.len() <= 2 && fits(&lines, size) {
            return TitleLayout {
                lines,
                size,
                overflows: false,
            };
        }
        size -= 1.0;
    }
    let lines = wrap(title, TITLE_MIN_SIZE, room);
    let overflows = !fits(&lines, TITLE_MIN_SIZE);
    TitleLayout {
        lines,
        size: TITLE_MIN_SIZE,
        overflows,
    }
}

/// The height a title's lines take: `size` each and a fifth of it between them.
pub fn title_height(layout: &TitleLayout) -> f32 {
    let n = layout.lines.len() as f32;
    n * layout.size + (n - 1.0).max(0.0) * layout.size * 0.2
}

/// Whether a legend entry of `label` fits an image `width` pixels wide (its swatch and text
/// within the width less [`PAD`] either side); one that does not is drawn cut at the edge.
pub fn legend_label_fits(label: &str, width: u32) -> bool {
    SWATCH + PAD + text_width(label, TEXT_SIZE) <= width as f32 - 2.0 * PAD
}

/// The height of the band at the top of an image `width` pixels wide that a title and a legend
/// of `labels` take (0 with neither): an automatic view leaves it free of curves, and plots put
/// their frame below it.
pub fn top_band(title: Option<&str>, labels: &[&str], width: u32) -> f32 {
    let mut h = 0.0;
    if let Some(t) = title.filter(|t| !t.trim().is_empty()) {
        h += PAD + title_height(&title_layout(t, width));
    }
    if !labels.is_empty() {
        h += PAD + legend_layout(labels, width as f32).rows as f32 * ROW;
    }
    if h > 0.0 {
        h + PAD
    } else {
        0.0
    }
}

/// What of a title and legend labels cannot fit an image `width` pixels wide, one line each
/// (`check`'s warnings): a title that overflows even wrapped at [`TITLE_MIN_SIZE`], and legend
/// entries wider than the image (drawn cut at its edges), and labels beyond the legend's
/// [`MAX_LEGEND_ROWS`] (counted as `… and K more`).
pub fn fit_warnings(title: Option<&str>, labels: &[(usize, &str)], width: u32) -> Vec<String> {
    let mut out = vec![];
    if let Some(t) = title.filter(|t| !t.trim().is_empty()) {
        if title_layout(t, width).overflows {
            out.push(format!(
                "title: a word is wider than {width} px even at {TITLE_MIN_SIZE} px: it is cut \
                 at the edges"
            ));
        }
    }
    for &(i, l) in labels {
        if !legend_label_fits(l, width) {
            out.push(format!(
                "curves[{i}].label: wider than {width} px with its swatch: it is cut at the edge"
            ));
        }
    }
    let names: Vec<&str> = labels.iter().map(|&(_, l)| l).collect();
    let layout = legend_layout(&names, width as f32);
    if layout.more.is_some() {
        out.push(format!(
            "legend: {} of the {} labels fit in its {MAX_LEGEND_ROWS} rows at {width} px; the \
             rest are counted as `… and {} more`",
            layout.shown,
            names.len(),
            names.len() - layout.shown
        ));
    }
    out
}
