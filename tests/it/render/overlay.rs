//! Titles, legends and the text overlay: titles that fit, swatches that show the paint, text the
//! font cannot draw refused, the overlay on animation frames, GIF trails, and the demo scene's
//! names (issue 28 items 11, 12, 13, 22, 23, 25).
//!
//! `plot-basis` titles within the image and its `--width`/`--height`; the title and legend on every
//! animation frame equal to `render`'s; GIF movers and trails within 40/255 (mean 4/255) of the
//! APNG's frames.

use crate::common;

use common::{gpu, read_png, run, stderr, tmp};
use image::RgbaImage;
use splinetess::text::{self, TITLE_MIN_SIZE, TITLE_SIZE};

const BG: [u8; 3] = [16, 16, 24];

/// Rows `rows` of `img` with any pixel off the background, and the leftmost and rightmost
/// column of those pixels.
fn ink_extent(img: &RgbaImage, rows: std::ops::Range<u32>) -> Option<(u32, u32)> {
    let mut x = None::<(u32, u32)>;
    for y in rows {
        for px in 0..img.width() {
            let p = img.get_pixel(px, y).0;
            if (0..3).any(|i| p[i].abs_diff(BG[i]) > 8) {
                x = Some(x.map_or((px, px), |(a, b)| (a.min(px), b.max(px))));
            }
        }
    }
    x
}

/// The rows with ink in `rows`, as runs `(first, last)`.
fn ink_runs(img: &RgbaImage, rows: std::ops::Range<u32>) -> Vec<(u32, u32)> {
    let mut runs: Vec<(u32, u32)> = vec![];
    for y in rows {
        if ink_extent(img, y..y + 1).is_some() {
            match runs.last_mut() {
                Some(r) if r.1 + 1 == y => r.1 = y,
                _ => runs.push((y, y)),
            }
        }
    }
    runs
}

fn render_json(json: &str, name: &str) -> RgbaImage {
    let scene = tmp(&format!("{name}.json"));
    std::fs::write(&scene, json).unwrap();
    let out = tmp(&format!("{name}.png"));
    common::run_to("render", &scene, &out);
    read_png(&out)
}

const LONG_TITLE: &str =
    "Spline trajectories, uniform vs centripetal vs chordal, and a natural spline";

#[test]
fn a_long_title_wraps_within_the_image() {
    assert!(LONG_TITLE.len() > 70);
    let wide = text::title_layout(LONG_TITLE, 1600);
    assert_eq!((wide.lines.len(), wide.size), (1, TITLE_SIZE));
    let narrow = text::title_layout(LONG_TITLE, 512);
    assert_eq!(narrow.lines.len(), 2, "{narrow:?}");
    assert!(!narrow.overflows);
    assert_eq!(
        narrow.lines.join(" "),
        LONG_TITLE,
        "every word kept, in order"
    );
    for l in &narrow.lines {
        assert!(text::text_width(l, narrow.size) <= 512.0 - 2.0 * text::PAD);
    }
    // Rendered: the ink of the title band stays off the image's edges, on two lines.
    if gpu().is_none() {
        return;
    }
    let json = format!(
        r##"{{"width": 512, "height": 256, "background": "#101018", "title": "{LONG_TITLE}",
        "curves": [{{"kind": "linear", "points": [[0, 0], [1, 1]]}}]}}"##
    );
    let img = render_json(&json, "long-title");
    let band = text::top_band(Some(LONG_TITLE), &[], 512) as u32;
    let (left, right) = ink_extent(&img, 0..band).expect("the title is drawn");
    assert!(left >= 3 && right <= 508, "title ink spans {left}..{right}");
    assert_eq!(ink_runs(&img, 0..band).len(), 2, "two lines of title");
}

#[test]
fn a_title_too_long_for_any_line_is_warned_about_by_check() {
    let word = "x".repeat(60);
    let layout = text::title_layout(&word, 256);
    assert_eq!(layout.size, TITLE_MIN_SIZE);
    assert!(layout.overflows);
    let scene = tmp("overflowing-title.json");
    std::fs::write(
        &scene,
        format!(
            r#"{{"width": 256, "title": "{word}", "curves": [
            {{"kind": "linear", "points": [[0, 0], [1, 1]], "label": "{word}"}}]}}"#
        ),
    )
    .unwrap();
    let o = run(["check", scene.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "a warning is not a problem");
    let err = stderr(&o);
    assert!(err.contains("warning") && err.contains("title:"), "{err}");
    assert!(err.contains("curves[0].label:"), "{err}");
    // A title that fits says nothing.
    std::fs::write(
        &scene,
        r#"{"width": 256, "title": "short", "curves": [{"kind": "linear", "points": [[0, 0], [1, 1]]}]}"#,
    )
    .unwrap();
    let o = run(["check", scene.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0));
    assert!(!stderr(&o).contains("warning"), "{}", stderr(&o));
}

#[test]
fn plot_basis_titles_fit_and_take_a_size() {
    if gpu().is_none() {
        return;
    }
    let out = tmp("kb-basis.png");
    let o = run([
        "plot-basis",
        "kochanek-bartels",
        "--tension",
        "0.2",
        "--bias",
        "0.3",
        "--continuity",
        "-0.5",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let img = read_png(&out);
    assert_eq!(img.dimensions(), (640, 400));
    let (left, right) = ink_extent(&img, 0..20).expect("a title");
    assert!(left >= 3 && right <= 636, "title ink spans {left}..{right}");
    let o = run([
        "plot-basis",
        "bezier",
        "--width",
        "900",
        "--height",
        "500",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(read_png(&out).dimensions(), (900, 500));
    let o = run([
        "plot-basis",
        "bezier",
        "--width",
        "40",
        "-o",
        out.to_str().unwrap(),
    ]);
    common::assert_error(&o, 2, "at least 240×180");
}

#[test]
fn text_the_font_cannot_draw_is_refused_without_echoing_it() {
    for (text, code) in [
        ("abc\u{202E}def", "U+202E"),
        ("zero\u{200B}width", "U+200B"),
        ("a\u{0301}", "U+0301"),
        ("\u{05E9}\u{05DC}\u{05D5}\u{05DD}", "U+05E9"),
        ("go \u{1F680}", "U+1F680"),
    ] {
        let scene = tmp("undrawable.json");
        let json = serde_json::json!({
            "title": text,
            "curves": [{"kind": "linear", "points": [[0, 0], [1, 1]], "label": text}]
        });
        std::fs::write(&scene, json.to_string()).unwrap();
        let o = run(["check", scene.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2), "{text:?}");
        let out = common::stdout(&o);
        assert!(
            out.contains(&format!("title: cannot be drawn: {code}")),
            "{out}"
        );
        assert!(out.contains("curves[0].label"), "{out}");
        let bad = text.chars().find(|c| !c.is_ascii()).unwrap();
        assert!(!out.contains(bad), "the character is echoed: {out:?}");
    }
    // What the font has is drawn: accented Latin, Greek, subscripts, arrows.
    let scene = tmp("drawable.json");
    std::fs::write(
        &scene,
        r#"{"title": "Bézier α β ₀₁ → …", "curves": [{"kind": "linear", "points": [[0, 0], [1, 1]]}]}"#,
    )
    .unwrap();
    let o = run(["check", scene.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", common::stdout(&o));
}

/// Pixels of the legend band (rows 0..band) within `tol` of `c`.
fn near(img: &RgbaImage, band: u32, c: [u8; 3], tol: u8) -> usize {
    (0..band)
        .flat_map(|y| (0..img.width()).map(move |x| (x, y)))
        .filter(|&(x, y)| {
            let p = img.get_pixel(x, y).0;
            (0..3).all(|i| p[i].abs_diff(c[i]) <= tol)
        })
        .count()
}

#[test]
fn legend_swatches_show_gradients_and_speed_maps() {
    if gpu().is_none() {
        return;
    }
    let json = r##"{"width": 400, "height": 300, "background": "#101018", "curves": [
        {"kind": "catmull-rom", "points": [[0, 0], [1, 2], [2, 0], [3, 2]], "label": "gradient",
         "gradient": ["#ff0000", "#0000ff"], "width": 3},
        {"kind": "catmull-rom", "points": [[0, 3], [1, 5], [2, 3], [3, 5]], "label": "speed",
         "color_by": "speed", "colormap": "viridis", "width": 3}]}"##;
    let img = render_json(json, "swatches");
    let band = text::top_band(None, &["gradient", "speed"], 400) as u32;
    // The gradient's swatch runs from near red to near blue (in linear light, sampled at the
    // columns' centres), the speed swatch from viridis' purple to its yellow.
    assert!(near(&img, band, [240, 20, 20], 40) >= 2, "no red end");
    assert!(near(&img, band, [20, 20, 240], 40) >= 2, "no blue end");
    assert!(
        near(&img, band, [0x46, 0x0b, 0x5e], 24) >= 2,
        "no viridis start"
    );
    assert!(
        near(&img, band, [0xf0, 0xe4, 0x2a], 30) >= 2,
        "no viridis end"
    );
}

#[test]
fn animate_draws_the_title_and_legend_on_every_frame() {
    if gpu().is_none() {
        return;
    }
    let json = r##"{"width": 320, "height": 240, "background": "#101018",
        "title": "A mover", "curves": [
        {"kind": "catmull-rom", "ends": "extend", "points": [[0, 0], [1, 2], [2, 0], [3, 2]], "label": "path",
         "times": [0, 0.1, 0.2, 0.3], "mover": {"shape": "dot", "size": 10}}]}"##;
    let scene = tmp("anim-title.json");
    std::fs::write(&scene, json).unwrap();
    let (png, apng) = (tmp("anim-title-still.png"), tmp("anim-title.apng.png"));
    common::run_to("render", &scene, &png);
    let still = read_png(&png);
    let o = run([
        "animate",
        scene.to_str().unwrap(),
        "-o",
        apng.to_str().unwrap(),
        "--fps",
        "10",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let frames = common::apng_frames(&std::fs::read(&apng).unwrap());
    assert!(frames.len() >= 3);
    let band = text::top_band(Some("A mover"), &["path"], 320) as u32;
    assert!(ink_extent(&still, 0..band).is_some());
    for (k, f) in frames.iter().enumerate() {
        let f = f.buffer();
        for y in 0..band {
            for x in 0..320 {
                assert_eq!(
                    f.get_pixel(x, y),
                    still.get_pixel(x, y),
                    "frame {k}: pixel ({x}, {y}) of the title band differs from the render"
                );
            }
        }
    }
}

#[test]
fn gif_trails_keep_their_colour() {
    if gpu().is_none() {
        return;
    }
    // The golden animation: a white arrow's fading trail over three coloured paths, whose
    // colours take most of a palette chosen from the paths' picture.
    let scene = common::golden("anim.json");
    let (gif, apng, still) = (
        tmp("trail.gif"),
        tmp("trail.apng.png"),
        tmp("trail-still.png"),
    );
    for out in [&gif, &apng] {
        let o = run([
            "animate",
            scene.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    common::run_to("render", &scene, &still);
    let still = read_png(&still);
    let g = common::gif_frames(&std::fs::read(&gif).unwrap());
    let a = common::apng_frames(&std::fs::read(&apng).unwrap());
    assert_eq!(g.len(), a.len());
    // Over the pixels the movers, ghosts and trails change (those off the paths' picture).
    let (mut worst, mut sum, mut n) = (0u8, 0u64, 0u64);
    let mut all = vec![];
    for (fg, fa) in g.iter().zip(&a) {
        for ((p, q), s) in fg
            .buffer()
            .pixels()
            .zip(fa.buffer().pixels())
            .zip(still.pixels())
        {
            if q.0 == s.0 {
                continue;
            }
            let d = (0..3).map(|i| p.0[i].abs_diff(q.0[i])).max().unwrap();
            worst = worst.max(d);
            all.push(d);
            sum += d as u64;
            n += 1;
        }
    }
    let mean = sum as f64 / n.max(1) as f64;
    all.sort_unstable();
    let p99 = all.get(all.len() * 99 / 100).copied().unwrap_or(0);
    let p999 = all.get(all.len() * 999 / 1000).copied().unwrap_or(0);
    eprintln!(
        "GIF vs APNG over the moving pixels: worst {worst}/255, 99th percentile {p99}/255, \
         99.9th {p999}/255, mean {mean:.2}/255"
    );
    assert!(n > 1000, "the movers are drawn");
    // Measured: 55/255 worst, 40 at the 99th percentile, mean 7.2 with a palette chosen from
    // the paths' picture alone and four levels of each mover colour; 32, 24 and 2.7 now.
    assert!(
        worst <= 40,
        "a mover or trail pixel is {worst}/255 off the APNG's"
    );
    assert!(p99 <= 28, "99th percentile {p99}/255");
    assert!(mean <= 4.0, "mean {mean:.2}/255");
}

#[test]
fn the_demo_scene_names_its_kinds() {
    let scene: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(common::golden("demo.json")).unwrap())
            .unwrap();
    assert!(scene["title"].as_str().is_some_and(|t| !t.is_empty()));
    for c in scene["curves"].as_array().unwrap() {
        let (kind, label) = (c["kind"].as_str().unwrap(), c["label"].as_str().unwrap());
        let norm = |s: &str| s.to_lowercase().replace(['-', ' '], "").replace('é', "e");
        assert!(norm(label).contains(&norm(kind)), "{kind} labelled {label}");
    }
    if gpu().is_none() {
        return;
    }
    // The default render (no scene given) shows the title and the legend.
    let out = tmp("default.png");
    let o = run(["render", "-o", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let img = read_png(&out);
    let band = 40;
    assert!(
        ink_runs(&img, 0..band).len() >= 2,
        "a title and a legend row"
    );
}
