//! Finite numbers from any scene `check` accepts (issue 33): a property test over random scenes
//! with extreme coordinates, weights, times, knots, tension/bias/continuity, widths and views,
//! whose every accepted scene tessellates (CPU, with derivatives) and writes SVG and PDF with
//! finite, short numbers only; the cases the hostile tester found (a short line at x = 1e15,
//! NURBS weights 1e308 and 5e-324, steps of 1e-300, `tcb` of 1e18, a subnormal view); the
//! PDF's WinAnsi text; contradictory fills refused; the colour component message; SVG's rule
//! for zero-length subpaths in the PNG picture.

use crate::common;

use proptest::prelude::*;
use splinetess::kind::KindName;
use splinetess::scene::{ColorSpec, CurveSpec, MoverShape, MoverSpec, ViewSpec};
use splinetess::vertex::{Options, Tessellation};
use splinetess::{Scene, ValidScene};

/// The SVG and PDF of a validated scene, as text (the PDF's content stream is not compressed).
fn vector(valid: &ValidScene) -> (String, String) {
    let labels = splinetess::legend::scene_labels(valid);
    let d = splinetess::vector::drawing(valid, &labels).unwrap();
    let mut svg = Vec::new();
    splinetess::vector::svg::write(&d, &mut svg).unwrap();
    let pdf = splinetess::vector::pdf::bytes(&d);
    (
        String::from_utf8(svg).unwrap(),
        String::from_utf8_lossy(&pdf).into_owned(),
    )
}

/// Every number of `text`: the maximal runs of digits, signs, points and exponents that start
/// with a digit, a sign or a point, and the words `NaN` and `inf` (Rust's and pdf-writer's
/// spelling of what is not finite), as written.
fn numbers(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut prev = ' ';
    for ch in text.chars() {
        let part = ch.is_ascii_digit()
            || ch == '.'
            || ((ch == '-' || ch == '+') && (cur.is_empty() || cur.ends_with(['e', 'E'])))
            || ((ch == 'e' || ch == 'E') && !cur.is_empty());
        // Inside a word (`#ff0000`, `A0`, `F1`) digits are not numbers.
        if part && (!cur.is_empty() || !prev.is_ascii_alphanumeric() && prev != '#') {
            cur.push(ch);
        } else if !cur.is_empty() {
            out.push(std::mem::take(&mut cur));
        }
        prev = ch;
    }
    out.push(cur);
    out.retain(|s| s.chars().any(|c| c.is_ascii_digit()));
    for word in ["NaN", "inf"] {
        out.extend(text.matches(word).map(str::to_string));
    }
    out
}

/// The numbers of SVG path data (commands `M L Q C Z`, numbers apart by spaces).
fn path_numbers(d: &str) -> Vec<String> {
    d.split(['M', 'L', 'Q', 'C', 'Z', ' '])
        .filter(|s| !s.is_empty())
        .map(str::to_string)
        .collect()
}

/// The numbers of `text` that are not finite or longer than `max` characters.
fn bad_numbers(text: &str, max: usize) -> Vec<String> {
    too_long_or_not_finite(numbers(text), max)
}

/// The numbers of SVG path data that are not finite or longer than `max` characters.
fn bad_path_numbers(d: &str, max: usize) -> Vec<String> {
    too_long_or_not_finite(path_numbers(d), max)
}

fn too_long_or_not_finite(numbers: Vec<String>, max: usize) -> Vec<String> {
    numbers
        .into_iter()
        .filter(|s| {
            let t = s.trim_end_matches(['e', 'E', '.']);
            !t.parse::<f64>().is_ok_and(f64::is_finite) || s.len() > max
        })
        .collect()
}

/// The path data (`d="…"`) of an SVG.
fn path_data(svg: &str) -> Vec<&str> {
    svg.split(" d=\"")
        .skip(1)
        .map(|s| &s[..s.find('"').unwrap()])
        .collect()
}

/// The PDF's content stream.
fn content(pdf: &str) -> &str {
    let start = pdf.find("stream").unwrap() + "stream".len();
    &pdf[start..start + pdf[start..].find("endstream").unwrap()]
}

/// Asserts that a tessellation's positions, parameters, derivatives and arc lengths are finite
/// (`backend` names it in the failure).
fn all_finite(t: &Tessellation, backend: &str) -> Result<(), TestCaseError> {
    for v in &t.vertices {
        prop_assert!(
            v.position.iter().all(|x| x.is_finite()) && v.param.is_finite(),
            "{backend} {v:?}"
        );
    }
    for e in &t.extras {
        let all = e.velocity.iter().chain(&e.acceleration).chain([&e.s]);
        prop_assert!(all.clone().all(|x| x.is_finite()), "{backend} {e:?}");
    }
    Ok(())
}

/// Asserts that the CPU tessellation (with derivatives and arc length) of a scene and its SVG
/// and PDF have finite numbers only, the SVG's path numbers at most 16 characters.
fn assert_finite(valid: &ValidScene) -> Result<(), TestCaseError> {
    let t = splinetess::cpu::try_tessellate_with(&valid.curves, Options { extras: true });
    let t = match t {
        Ok(t) => t,
        // Over the output budget: a typed error, not numbers.
        Err(e) => {
            prop_assert!(!e.to_string().is_empty());
            return Ok(());
        }
    };
    all_finite(&t, "CPU")?;
    // The GPU backend (lavapipe in CI) computes the same function: the same vertex count,
    // and finite numbers in f32.
    if let Some(gpu) = common::gpu() {
        let g = gpu
            .tessellate_with(&valid.curves, Options { extras: true })
            .map_err(|e| TestCaseError::fail(format!("GPU: {e}")))?;
        prop_assert_eq!(
            g.vertices.len(),
            t.vertices.len(),
            "GPU and CPU vertex counts"
        );
        all_finite(&g, "GPU")?;
    }
    let (svg, pdf) = vector(valid);
    let bad: Vec<String> = path_data(&svg)
        .iter()
        .flat_map(|d| bad_path_numbers(d, 16))
        .collect();
    prop_assert!(bad.is_empty(), "SVG path numbers {bad:?}");
    let bad = bad_numbers(&svg, 40);
    prop_assert!(bad.is_empty(), "SVG numbers {bad:?}");
    let bad = bad_numbers(content(&pdf), 40);
    prop_assert!(bad.is_empty(), "PDF numbers {bad:?}");
    Ok(())
}

// ---- The property ----

fn magnitude() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(1.0),
        Just(1e-300),
        Just(1e-150),
        Just(1e-20),
        Just(1e15),
        Just(1e17),
    ]
}

fn offset() -> impl Strategy<Value = f64> {
    prop_oneof![
        3 => Just(0.0),
        1 => Just(1e15),
        1 => Just(-3e299),
        1 => Just(1e300),
    ]
}

fn extreme() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(1e308),
        Just(-1e308),
        Just(5e-324),
        Just(1e-300),
        Just(1e18),
        Just(-1e18),
        Just(0.0),
        Just(1.0),
        -1.0..1.0f64,
    ]
}

/// What a curve's parameters are replaced by.
#[derive(Debug, Clone)]
struct Extremes {
    weights: Option<f64>,
    ratio: bool,
    step: Option<f64>,
    tcb: Option<[f64; 3]>,
    width: Option<f64>,
}

fn extremes() -> impl Strategy<Value = Extremes> {
    (
        prop::option::weighted(0.4, extreme()),
        prop::bool::ANY,
        prop::option::weighted(
            0.3,
            prop_oneof![Just(1e-300), Just(1e-20), Just(1e-9), Just(1e10)],
        ),
        prop::option::weighted(0.3, prop::array::uniform3(extreme())),
        prop::option::weighted(
            0.3,
            prop_oneof![Just(1e-300), Just(5e-324), Just(512.0), Just(0.5)],
        ),
    )
        .prop_map(|(weights, ratio, step, tcb, width)| Extremes {
            weights,
            ratio,
            step,
            tcb,
            width,
        })
}

fn curve() -> impl Strategy<Value = CurveSpec> {
    (
        prop::sample::select(KindName::ALL.to_vec()),
        any::<u64>(),
        magnitude(),
        (offset(), offset()),
        extremes(),
    )
        .prop_map(|(kind, seed, scale, (ox, oy), x)| {
            let mut rng = splinetess::random::Rng::new(seed);
            let mut c = splinetess::random::random_curve(&mut rng, kind, [0.0, 0.0], 10.0);
            for p in &mut c.points {
                p[0] = p[0] * scale + ox;
                p[1] = p[1] * scale + oy;
            }
            let n = c.points.len();
            if let Some(w) = x.weights {
                if kind == KindName::Nurbs {
                    // All equal, or one of them 10⁶ times smaller.
                    let mut ws = vec![w.abs(); n];
                    if x.ratio {
                        ws[0] = w.abs() * 1e-6;
                    }
                    c.weights = Some(ws);
                }
            }
            if let Some(step) = x.step {
                let ramp = |m: usize| (0..m).map(|i| i as f64 * step).collect::<Vec<_>>();
                if let Some(t) = &mut c.times {
                    *t = ramp(t.len());
                }
                if let Some(k) = &mut c.knots {
                    *k = ramp(k.len());
                }
            }
            if let Some(tcb) = x.tcb {
                if kind == KindName::KochanekBartels {
                    c.tension = None;
                    c.bias = None;
                    c.continuity = None;
                    c.tcb = Some(vec![tcb; n]);
                }
            }
            if x.width.is_some() {
                c.width = x.width;
            }
            c
        })
}

fn view() -> impl Strategy<Value = ViewSpec> {
    prop_oneof![
        Just(ViewSpec {
            min: [0.0, 0.0],
            max: [10.0, 10.0],
        }),
        Just(ViewSpec {
            min: [0.0, 0.0],
            max: [1e-300, 1e-300],
        }),
        Just(ViewSpec {
            min: [0.0, 0.0],
            max: [5e-324, 5e-324],
        }),
        Just(ViewSpec {
            min: [-1e308, -1e308],
            max: [1e308, 1e308],
        }),
        Just(ViewSpec {
            min: [1e15, 0.0],
            max: [1e15 + 1.0, 1.0],
        }),
    ]
}

fn scene() -> impl Strategy<Value = Scene> {
    (
        prop::collection::vec(curve(), 1..4),
        prop::option::weighted(0.3, view()),
        prop::option::weighted(
            0.15,
            prop_oneof![
                Just(splinetess::camera::Camera::perspective(
                    [1e15, 0.0, 10.0],
                    [1e15, 0.0, 0.0],
                    [0.0, 1.0, 0.0],
                    45.0
                )),
                Just(splinetess::camera::Camera::orthographic(
                    [0.0, 0.0, 10.0],
                    [0.0, 0.0, 0.0],
                    [0.0, 1.0, 0.0],
                    1e-12
                )),
            ],
        ),
    )
        .prop_map(|(curves, view, camera)| Scene {
            width: Some(64),
            height: Some(48),
            view: if camera.is_some() { None } else { view },
            camera,
            curves,
            ..Default::default()
        })
}

proptest! {
    // A fixed seed in CI (reproducible runs), a fresh one elsewhere.
    #![proptest_config(ProptestConfig {
        cases: 200,
        rng_seed: if std::env::var_os("CI").is_some() {
            proptest::test_runner::RngSeed::Fixed(33)
        } else {
            proptest::test_runner::RngSeed::Random
        },
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn every_scene_check_accepts_tessellates_and_writes_finite_numbers(s in scene()) {
        let Ok(valid) = s.validate() else { return Ok(()) };
        let total: usize = valid
            .curves
            .iter()
            .map(|c| splinetess::lower::Plan::new(c).vertex_count)
            .sum();
        prop_assume!(total < 100_000);
        assert_finite(&valid)?;
    }
}

// ---- The hostile tester's cases ----

fn line_scene(points: &str, view: &str) -> String {
    format!(
        r##"{{"width": 64, "height": 64, {view} "curves": [{{"kind": "linear", "points": {points}, "width": 6, "color": "#ffffff"}}]}}"##
    )
}

/// Pixels of the CPU picture that are not the background.
fn lit(valid: &ValidScene) -> usize {
    let rgba = splinetess::picture::paint(valid).unwrap().composite();
    let bg = splinetess::picture::premultiplied(valid.background);
    rgba.chunks(4).filter(|p| *p != bg).count()
}

#[test]
fn a_short_line_at_x_1e15_is_finite_and_drawn_as_its_cap() {
    // 1e-10 long, far below f64's step of 0.125 at 1e15: the fitted view rounded to min = max
    // and every x became NaN (`MNaN 57.4L NaN 6.5`); the PNG drew nothing.
    let far = common::scene(&line_scene("[[1e15, 0], [1e15, 1e-10]]", ""));
    assert!(far.view.1[0] > far.view.0[0], "{:?}", far.view);
    let (svg, pdf) = vector(&far);
    assert!(!svg.contains("NaN") && !pdf.contains("NaN"), "{svg}");
    let d = path_data(&svg);
    assert_eq!(d.len(), 1, "{svg}");
    // A dot at the image's centre: the line is far shorter than a pixel of the view.
    let xs: Vec<f64> = path_numbers(d[0])
        .iter()
        .map(|s| s.parse().unwrap())
        .collect();
    assert!(xs.iter().all(|x| (x - 32.0).abs() < 0.5), "{}", d[0]);
    // The same dot as a zero-length line at the origin: the round cap, 6 px across.
    let dot = common::scene(&line_scene("[[0, 0], [0, 0]]", ""));
    let (a, b) = (lit(&far), lit(&dot));
    assert!(
        a >= 20 && a.abs_diff(b) <= 4,
        "lit {a} at 1e15, {b} at the origin"
    );
}

#[test]
fn a_line_reaching_far_out_of_a_small_view_writes_short_numbers_and_keeps_its_visible_part() {
    // From the view's centre towards x = 1e17: 6.4e17 pixels, 18 digits before; now cut at
    // the guard box, along the same line.
    let json = line_scene(
        "[[5, 5], [1e17, 5]]",
        r#""view": {"min": [0, 0], "max": [10, 10]},"#,
    );
    let valid = common::scene(&json);
    let (svg, pdf) = vector(&valid);
    let d = path_data(&svg);
    assert!(bad_path_numbers(d[0], 16).is_empty(), "{}", d[0]);
    assert!(bad_numbers(content(&pdf), 40).is_empty());
    let xs: Vec<f64> = path_numbers(d[0])
        .iter()
        .map(|s| s.parse().unwrap())
        .collect();
    // M 32 32 L x 32 with x past the image's right edge by far more than the stroke reaches.
    assert_eq!(&xs[..2], &[32.0, 32.0], "{}", d[0]);
    assert!(xs[2] > 64.0 + 1e5 && xs[3] == 32.0, "{}", d[0]);
    // A tiny view: the same picture, 1e-30 units across (within f32, which the polyline
    // outside the guard box is made of), writes the same numbers.
    let tiny = line_scene(
        "[[5e-31, 5e-31], [1e-13, 5e-31]]",
        r#""view": {"min": [0, 0], "max": [1e-30, 1e-30]},"#,
    );
    let d2 = vector(&common::scene(&tiny)).0;
    let d2 = path_data(&d2);
    assert!(bad_path_numbers(d2[0], 16).is_empty(), "{}", d2[0]);
    let xs: Vec<f64> = path_numbers(d2[0])
        .iter()
        .map(|s| s.parse().unwrap())
        .collect();
    let near = |a: f64, b: f64| (a - b).abs() < 1e-3;
    assert!(
        near(xs[0], 32.0) && near(xs[1], 32.0) && near(xs[3], 32.0),
        "{}",
        d2[0]
    );
    assert!(xs[2] > 64.0 + 1e5, "{}", d2[0]);
}

/// The one problem `check` reports for a scene, as printed (`PATH: message`).
fn problem(json: &str) -> String {
    let p = splinetess::scene::check(json);
    assert_eq!(p.len(), 1, "{p:?}");
    p[0].to_string()
}

fn one_curve(fields: &str) -> String {
    format!(r#"{{"curves": [{{{fields}}}]}}"#)
}

#[test]
fn nurbs_weights_all_1e308_or_5e_324_are_normalised_and_finite() {
    for w in ["1e308", "5e-324"] {
        let json = one_curve(&format!(
            r#""kind": "nurbs", "points": [[0, 0], [1, 2], [3, 1], [4, 3], [6, 0]],
               "weights": [{w}, {w}, {w}, {w}, {w}]"#
        ));
        let valid = common::scene(&json);
        // Divided by the largest: all 1, the same curve as no weights.
        let nurbs = valid.curves[0].nurbs.as_ref().unwrap();
        assert!(nurbs.weights.iter().flatten().all(|x| *x == 1.0), "{w}");
        assert_finite(&valid).unwrap();
        let plain = common::scene(&one_curve(
            r#""kind": "nurbs", "points": [[0, 0], [1, 2], [3, 1], [4, 3], [6, 0]]"#,
        ));
        let (a, b) = (
            splinetess::cpu::tessellate(&valid.curves),
            splinetess::cpu::tessellate(&plain.curves),
        );
        assert_eq!(a.vertices, b.vertices, "{w}");
    }
    // Unequal: the ratio kept, the largest 1.
    let valid = common::scene(&one_curve(
        r#""kind": "nurbs", "points": [[0, 0], [1, 2], [3, 1], [4, 3]],
           "weights": [1e308, 5e307, 1e308, 1e303]"#,
    ));
    let w = valid.curves[0]
        .nurbs
        .as_ref()
        .unwrap()
        .weights
        .clone()
        .unwrap();
    assert_eq!(w[0], 1.0);
    assert!(
        (w[1] - 0.5).abs() < 1e-15 && (w[3] - 1e-5).abs() < 1e-18,
        "{w:?}"
    );
    assert_finite(&valid).unwrap();
}

#[test]
fn steps_of_times_and_knots_that_overflow_the_derivatives_are_refused() {
    let m = problem(&one_curve(
        r#""kind": "catmull-rom", "points": [[0, 0], [1, 2], [3, 1], [4, 3]],
           "times": [0, 1e-300, 2e-300, 3e-300]"#,
    ));
    assert!(m.starts_with("curves[0].times[1]: "), "{m}");
    assert!(m.contains("1e-300 is too small a step"), "{m}");
    let m = problem(&one_curve(
        r#""kind": "nurbs", "points": [[0, 0], [1, 2], [3, 1], [4, 3], [5, 0]],
           "knots": [0, 0, 0, 0, 1e-300, 2e-300, 2e-300, 2e-300, 2e-300]"#,
    ));
    assert!(m.starts_with("curves[0].knots[4]: "), "{m}");
    // Steps of a millisecond on a track of a few units are fine, and finite.
    let ok = common::scene(&one_curve(
        r#""kind": "catmull-rom", "points": [[0, 0], [1, 2], [3, 1], [4, 3]],
           "times": [0, 0.001, 0.002, 0.003]"#,
    ));
    assert_finite(&ok).unwrap();
}

#[test]
fn tension_bias_and_continuity_outside_minus_one_to_one_are_refused() {
    let m = problem(&one_curve(
        r#""kind": "kochanek-bartels", "points": [[0, 0], [1, 2], [3, 1], [4, 3]],
           "tcb": [[0, 0, 0], [1e18, 0, 0], [0, 0, 0], [0, 0, 0]]"#,
    ));
    assert!(m.starts_with("curves[0].tcb[1]: "), "{m}");
    assert!(m.contains("tension is 1e18, outside [-1, 1]"), "{m}");
    let m = problem(&one_curve(
        r#""kind": "cardinal", "points": [[0, 0], [1, 2], [3, 1], [4, 3]], "bias": -1.5"#,
    ));
    assert!(m.starts_with("curves[0].bias: "), "{m}");
    // The ends of the range are fine.
    common::scene(&one_curve(
        r#""kind": "kochanek-bartels", "points": [[0, 0], [1, 2], [3, 1], [4, 3]],
           "tension": -1, "bias": 1, "continuity": -1"#,
    ));
}

#[test]
fn a_view_whose_pixels_per_unit_overflow_is_refused() {
    for (max, axis) in [("[5e-324, 1]", "x"), ("[1, 1e-310]", "y")] {
        let json = format!(
            r#"{{"view": {{"min": [0, 0], "max": {max}}}, "curves": [{{"kind": "linear", "points": [[0, 0], [1, 1]]}}]}}"#
        );
        let m = problem(&json);
        assert!(m.starts_with(&format!("view: the {axis} extent")), "{m}");
    }
    let m = problem(
        r#"{"view": {"min": [-1e308, 0], "max": [1e308, 1]}, "curves": [{"kind": "linear", "points": [[0, 0], [1, 1]]}]}"#,
    );
    assert!(m.contains("x extent max − min = inf"), "{m}");
}

// ---- PDF text ----

#[test]
fn pdf_text_shows_what_win_ansi_has_and_names_the_rest() {
    let json = r##"{"title": "Café – “5 €” Ω→", "curves": [{"kind": "linear", "points": [[0, 0], [1, 1]]}]}"##;
    let valid = common::scene(json);
    let labels = splinetess::legend::scene_labels(&valid);
    let d = splinetess::vector::drawing(&valid, &labels).unwrap();
    let pdf = splinetess::vector::pdf::bytes(&d);
    // WinAnsi: é 0xE9, – 0x96, “ 0x93, ” 0x94, € 0x80; Ω and → have no code.
    // pdf-writer writes the string in hexadecimal.
    let want: &[u8] = b"Caf\xe9 \x96 \x935 \x80\x94 ??";
    let hex: String = want.iter().map(|b| format!("{b:02X}")).collect();
    let text = String::from_utf8_lossy(&pdf);
    assert!(text.contains(&format!("<{hex}>")), "{text}");
    let w = splinetess::vector::pdf::warnings(&d).unwrap();
    assert!(w.contains("U+03A9 Ω") && w.contains("U+2192 →"), "{w}");
    assert!(!w.contains("U+00E9") && !w.contains('\n'), "{w}");
    let plain = common::scene(r#"{"title": "Café", "curves": []}"#);
    let d = splinetess::vector::drawing(&plain, &splinetess::legend::scene_labels(&plain)).unwrap();
    assert_eq!(splinetess::vector::pdf::warnings(&d), None);
}

// ---- Contradictory fills ----

#[test]
fn contradictory_fills_and_a_facing_dot_are_refused_naming_the_field() {
    let square =
        r#""kind": "linear", "ends": "closed", "points": [[0, 0], [1, 0], [1, 1], [0, 1]]"#;
    let two = |a: &str, b: &str| format!(r#"{{"curves": [{{{square}, {a}}}, {{{square}, {b}}}]}}"#);
    let m = problem(&two(
        r##""fill": "#ff0000", "fill_group": 1, "fill_rule": "evenodd""##,
        r#""fill_group": 1, "fill_rule": "nonzero""#,
    ));
    assert!(m.starts_with("curves[1].fill_rule: "), "{m}");
    let m = problem(&two(r#""fill_group": 2"#, r#""fill_group": 2"#));
    assert!(m.starts_with("curves[0].fill_group: "), "{m}");
    assert!(m.contains("no curve gives a `fill`"), "{m}");
    // The same rule, or none, beside the group's is fine.
    common::scene(&two(
        r##""fill": "#ff0000", "fill_group": 1, "fill_rule": "evenodd""##,
        r#""fill_group": 1, "fill_rule": "evenodd""#,
    ));
    let m = problem(&one_curve(&format!(
        r##"{square}, "fill": "#ff0000", "stroke": "none", "width": 4"##
    )));
    assert!(m.starts_with("curves[0].width: "), "{m}");
    let mut spec: CurveSpec =
        serde_json::from_str(&format!(r#"{{{square}, "times": [0, 1, 2, 3, 4]}}"#)).unwrap();
    spec.mover = Some(MoverSpec {
        shape: Some(MoverShape::Dot),
        size: None,
        color: Some(ColorSpec::Hex("#ffffff".into())),
        trail: None,
        ghosts: None,
        facing: Some(
            serde_json::from_str(r#"{"times": [0, 1], "rotations": [[0, 0, 0, 1], [0, 0, 1, 0]]}"#)
                .unwrap(),
        ),
    });
    let scene = Scene {
        curves: vec![spec],
        ..Default::default()
    };
    let m = scene.validate().unwrap_err().to_string();
    assert!(
        m.contains("mover.facing") && m.contains("a dot has no direction"),
        "{m}"
    );
}

#[test]
fn a_colour_component_out_of_range_is_named_with_its_value() {
    let m = problem(&one_curve(
        r#""kind": "linear", "points": [[0, 0], [1, 1]], "color": [1, 0, 2]"#,
    ));
    assert!(m.contains("component 3 (blue) is 2, outside [0, 1]"), "{m}");
}

// ---- Zero-length subpaths ----

#[test]
fn a_zero_length_line_draws_svgs_square_dot_or_nothing_by_its_cap() {
    // SVG: a zero-length subpath with square caps is a square of the stroke width, aligned with
    // the x axis; with round caps a disc; with butt caps nothing. Width 6 at the image centre
    // (32, 32): the square covers pixels 29..35 on both axes exactly.
    let picture = |cap: &str| {
        let v = common::scene(&format!(
            r##"{{"width": 64, "height": 64, "curves": [{{"kind": "linear", "points": [[0, 0], [0, 0]], "width": 6, "cap": "{cap}", "color": "#ffffff"}}]}}"##
        ));
        let rgba = splinetess::picture::paint(&v).unwrap().composite();
        let bg = splinetess::picture::premultiplied(v.background);
        let lit: Vec<(usize, usize)> = (0..64 * 64)
            .filter(|i| rgba[4 * i..4 * i + 4] != bg)
            .map(|i| (i % 64, i / 64))
            .collect();
        lit
    };
    let square = picture("square");
    assert_eq!(square.len(), 36, "{square:?}");
    assert!(square
        .iter()
        .all(|&(x, y)| (29..35).contains(&x) && (29..35).contains(&y)));
    let round = picture("round");
    // A disc: its anti-aliased rim lights other pixels than the square's.
    assert!(!round.is_empty() && round != square, "{round:?}");
    assert!(picture("butt").is_empty());
}
