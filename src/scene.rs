//! The scene format (JSON) and its validation into [`Curve`]s.
//!
//! Every field but `curves`, `kind` and `points` is optional; the defaults are the `DEFAULT_*`
//! constants below. Unknown fields are rejected so that a typo never passes silently.

use crate::error::SceneError;
use crate::kind::{Ends, Kind, KindName};
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// Image width when the scene gives none.
pub const DEFAULT_WIDTH: u32 = 512;
/// Image height when the scene gives none.
pub const DEFAULT_HEIGHT: u32 = 512;
/// Background when the scene gives none.
pub const DEFAULT_BACKGROUND: [f32; 4] = [16.0 / 255.0, 16.0 / 255.0, 24.0 / 255.0, 1.0];
/// Samples per segment when a curve gives none.
pub const DEFAULT_SAMPLES: u32 = 16;
/// Largest accepted `samples_per_segment`.
pub const MAX_SAMPLES: u32 = 4096;
/// Largest accepted image side in pixels (the device may allow less; the renderer checks that too).
pub const MAX_IMAGE_SIDE: u32 = 16384;
/// Margin around the points' bounding box of the default view, as a fraction of its size.
pub const VIEW_MARGIN: f64 = 0.05;

/// Colours of curves that give none, in order (cycled).
pub const PALETTE: [[f32; 4]; 8] = [
    [1.0, 0.533, 0.0, 1.0],
    [0.259, 0.647, 0.961, 1.0],
    [0.4, 0.733, 0.416, 1.0],
    [0.937, 0.325, 0.314, 1.0],
    [0.671, 0.278, 0.737, 1.0],
    [1.0, 0.933, 0.345, 1.0],
    [0.149, 0.776, 0.855, 1.0],
    [0.925, 0.251, 0.478, 1.0],
];

/// A colour: `"#rrggbb"`, `"#rrggbbaa"` or `[r, g, b]` / `[r, g, b, a]` floats in `[0, 1]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum ColorSpec {
    /// `#rrggbb` or `#rrggbbaa`.
    Hex(String),
    /// Floats in `[0, 1]`.
    Floats(Vec<f64>),
}

/// The 2D view rectangle in scene units.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ViewSpec {
    /// Lower-left corner `[x, y]`.
    pub min: [f64; 2],
    /// Upper-right corner `[x, y]`.
    pub max: [f64; 2],
}

/// One curve as written in a scene file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CurveSpec {
    /// The curve kind.
    pub kind: KindName,
    /// Control points, `[x, y]` or `[x, y, z]`.
    pub points: Vec<Vec<f64>>,
    /// Hermite only: one tangent per point.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tangents: Option<Vec<Vec<f64>>>,
    /// Cardinal only: tension `t` (default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tension: Option<f64>,
    /// Cardinal only: bias `b` (default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bias: Option<f64>,
    /// End condition (default `open`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ends: Option<Ends>,
    /// Samples per segment `S` (default 16).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub samples_per_segment: Option<u32>,
    /// Line colour (default: the palette, by curve index).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub color: Option<ColorSpec>,
}

/// A scene as written in a JSON file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Image width in pixels (default 512).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub width: Option<u32>,
    /// Image height in pixels (default 512).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub height: Option<u32>,
    /// Background colour (default `#101018`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub background: Option<ColorSpec>,
    /// View rectangle (default: bounding box of all points plus 5 %, aspect kept).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub view: Option<ViewSpec>,
    /// The curves, drawn in order.
    pub curves: Vec<CurveSpec>,
}

/// A validated curve: what both tessellation paths consume.
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    /// Kind with its parameters.
    pub kind: Kind,
    /// End condition, supported by the kind.
    pub ends: Ends,
    /// Control points (z = 0 for 2D input), all finite.
    pub points: Vec<DVec3>,
    /// Hermite tangents (same length as `points`), empty for other kinds.
    pub tangents: Vec<DVec3>,
    /// Samples per segment, `1 ..= MAX_SAMPLES`.
    pub samples: u32,
    /// Straight (non-premultiplied) RGBA colour.
    pub color: [f32; 4],
}

/// A validated scene.
#[derive(Debug, Clone, PartialEq)]
pub struct ValidScene {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Background RGBA.
    pub background: [f32; 4],
    /// View rectangle `(min, max)` in scene units, aspect matched to the image.
    pub view: ([f64; 2], [f64; 2]),
    /// The curves.
    pub curves: Vec<Curve>,
}

impl Scene {
    /// Parses a scene from JSON text; errors carry line and column.
    pub fn from_json(text: &str) -> Result<Scene, SceneError> {
        serde_json::from_str(text).map_err(|e| SceneError::Json {
            line: e.line(),
            column: e.column(),
            message: strip_position(&e.to_string()),
        })
    }

    /// Checks every field and returns the curves in the form the tessellators take.
    pub fn validate(&self) -> Result<ValidScene, SceneError> {
        let width = self.width.unwrap_or(DEFAULT_WIDTH);
        let height = self.height.unwrap_or(DEFAULT_HEIGHT);
        for (name, v) in [("width", width), ("height", height)] {
            if v == 0 || v > MAX_IMAGE_SIDE {
                return Err(SceneError::ImageSize {
                    name,
                    value: v,
                    max: MAX_IMAGE_SIDE,
                });
            }
        }
        let background = match &self.background {
            Some(c) => parse_color(c).map_err(|why| SceneError::Color {
                place: "background".into(),
                why,
            })?,
            None => DEFAULT_BACKGROUND,
        };
        let curves = self
            .curves
            .iter()
            .enumerate()
            .map(|(i, c)| c.validate(i))
            .collect::<Result<Vec<_>, _>>()?;
        let view = match self.view {
            Some(v) => {
                let ok = v.min.iter().chain(&v.max).all(|x| x.is_finite())
                    && v.max[0] > v.min[0]
                    && v.max[1] > v.min[1];
                if !ok {
                    return Err(SceneError::View {
                        min: v.min,
                        max: v.max,
                    });
                }
                (v.min, v.max)
            }
            None => default_view(&curves, width, height),
        };
        Ok(ValidScene {
            width,
            height,
            background,
            view,
            curves,
        })
    }
}

/// serde_json appends " at line L column C"; the error type carries those separately.
fn strip_position(msg: &str) -> String {
    match msg.rfind(" at line ") {
        Some(i) => msg[..i].to_string(),
        None => msg.to_string(),
    }
}

fn vec3(curve: usize, what: &'static str, index: usize, v: &[f64]) -> Result<DVec3, SceneError> {
    let p = match v {
        [x, y] => DVec3::new(*x, *y, 0.0),
        [x, y, z] => DVec3::new(*x, *y, *z),
        _ => {
            return Err(SceneError::Dimension {
                curve,
                what,
                index,
                len: v.len(),
            })
        }
    };
    if !p.is_finite() {
        return Err(SceneError::NotFinite { curve, what, index });
    }
    Ok(p)
}

impl CurveSpec {
    /// Validates curve number `index` of a scene.
    pub fn validate(&self, index: usize) -> Result<Curve, SceneError> {
        let curve = index;
        let kind_name = self.kind;
        let points = self
            .points
            .iter()
            .enumerate()
            .map(|(i, p)| vec3(curve, "point", i, p))
            .collect::<Result<Vec<_>, _>>()?;
        let param = |name: &'static str, v: Option<f64>| -> Result<f64, SceneError> {
            match v {
                Some(_) if kind_name != KindName::Cardinal => Err(SceneError::FieldNotForKind {
                    curve,
                    field: name,
                    kind: kind_name,
                }),
                Some(x) if !x.is_finite() => Err(SceneError::NotFinite {
                    curve,
                    what: name,
                    index: 0,
                }),
                Some(x) => Ok(x),
                None => Ok(0.0),
            }
        };
        let tension = param("tension", self.tension)?;
        let bias = param("bias", self.bias)?;
        let kind = match kind_name {
            KindName::Linear => Kind::Linear,
            KindName::Hermite => Kind::Hermite,
            KindName::Cardinal => Kind::Cardinal { tension, bias },
            KindName::CatmullRom => Kind::Cardinal {
                tension: 0.0,
                bias: 0.0,
            },
            KindName::Bezier => Kind::Bezier,
            KindName::Bspline => Kind::Bspline,
        };
        let ends = self.ends.unwrap_or_default();
        if !kind.supports(ends) {
            return Err(SceneError::EndsNotForKind {
                curve,
                ends,
                kind: kind_name,
            });
        }
        let tangents = match (&self.tangents, kind) {
            (Some(t), Kind::Hermite) => {
                if t.len() != points.len() {
                    return Err(SceneError::TangentCount {
                        curve,
                        tangents: t.len(),
                        points: points.len(),
                    });
                }
                t.iter()
                    .enumerate()
                    .map(|(i, m)| vec3(curve, "tangent", i, m))
                    .collect::<Result<Vec<_>, _>>()?
            }
            (None, Kind::Hermite) => {
                return Err(SceneError::MissingTangents { curve });
            }
            (Some(_), _) => {
                return Err(SceneError::FieldNotForKind {
                    curve,
                    field: "tangents",
                    kind: kind_name,
                })
            }
            (None, _) => Vec::new(),
        };
        let n = points.len();
        let need = kind.min_points(ends);
        if n < need {
            return Err(SceneError::TooFewPoints {
                curve,
                kind: kind_name,
                ends,
                points: n,
                need,
            });
        }
        if kind == Kind::Bezier {
            let ok = match ends {
                Ends::Closed => n % 3 == 0,
                _ => n % 3 == 1,
            };
            if !ok {
                return Err(SceneError::BezierCount {
                    curve,
                    points: n,
                    closed: ends == Ends::Closed,
                });
            }
        }
        let samples = self.samples_per_segment.unwrap_or(DEFAULT_SAMPLES);
        if samples == 0 || samples > MAX_SAMPLES {
            return Err(SceneError::Samples {
                curve,
                value: samples,
                max: MAX_SAMPLES,
            });
        }
        let color = match &self.color {
            Some(c) => parse_color(c).map_err(|why| SceneError::Color {
                place: format!("curve {curve}"),
                why,
            })?,
            None => PALETTE[index % PALETTE.len()],
        };
        Ok(Curve {
            kind,
            ends,
            points,
            tangents,
            samples,
            color,
        })
    }
}

/// Parses `#rrggbb`, `#rrggbbaa` or 3/4 floats in `[0, 1]`.
pub fn parse_color(c: &ColorSpec) -> Result<[f32; 4], String> {
    match c {
        ColorSpec::Hex(s) => {
            let hex = s
                .strip_prefix('#')
                .ok_or_else(|| format!("{s:?} does not start with '#'"))?;
            if !(hex.len() == 6 || hex.len() == 8) || !hex.bytes().all(|b| b.is_ascii_hexdigit()) {
                return Err(format!("{s:?} is not #rrggbb or #rrggbbaa"));
            }
            let mut out = [1.0f32; 4];
            for (i, o) in out.iter_mut().enumerate().take(hex.len() / 2) {
                let byte = u8::from_str_radix(&hex[2 * i..2 * i + 2], 16)
                    .map_err(|_| format!("{s:?} is not hexadecimal"))?;
                *o = byte as f32 / 255.0;
            }
            Ok(out)
        }
        ColorSpec::Floats(v) => {
            if !(v.len() == 3 || v.len() == 4) {
                return Err(format!("{} numbers given; expected 3 or 4", v.len()));
            }
            if let Some(x) = v.iter().find(|x| !(0.0..=1.0).contains(*x)) {
                return Err(format!("component {x} is outside [0, 1]"));
            }
            let mut out = [1.0f32; 4];
            for (o, x) in out.iter_mut().zip(v) {
                *o = *x as f32;
            }
            Ok(out)
        }
    }
}

/// Bounding box of all points plus [`VIEW_MARGIN`], widened to the image's aspect ratio.
/// Degenerate boxes (no points, one point, a vertical line) get a unit extent.
pub fn default_view(curves: &[Curve], width: u32, height: u32) -> ([f64; 2], [f64; 2]) {
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    for p in curves.iter().flat_map(|c| &c.points) {
        lo = lo.min(*p);
        hi = hi.max(*p);
    }
    if !lo.is_finite() {
        lo = DVec3::splat(-1.0);
        hi = DVec3::splat(1.0);
    }
    let centre = (lo + hi) * 0.5;
    let mut size = (hi - lo) * (1.0 + 2.0 * VIEW_MARGIN);
    let aspect = width as f64 / height as f64;
    if size.x <= 0.0 && size.y <= 0.0 {
        size.x = 1.0;
        size.y = 1.0;
    }
    if size.x < size.y * aspect {
        size.x = size.y * aspect;
    } else {
        size.y = size.x / aspect;
    }
    (
        [centre.x - size.x / 2.0, centre.y - size.y / 2.0],
        [centre.x + size.x / 2.0, centre.y + size.y / 2.0],
    )
}

/// SplitMix64: a tiny deterministic generator for random scenes and tests (not cryptographic).
#[derive(Debug, Clone)]
pub struct Rng(u64);

impl Rng {
    /// A generator from a seed.
    pub fn new(seed: u64) -> Rng {
        Rng(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in `[lo, hi)`.
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform integer in `lo..=hi`.
    pub fn int(&mut self, lo: usize, hi: usize) -> usize {
        lo + (self.next_u64() % (hi - lo + 1) as u64) as usize
    }
}

/// Rounds to one decimal so that random scenes stay compact as JSON.
fn r1(x: f64) -> f64 {
    (x * 10.0).round() / 10.0
}

/// A random curve of `kind` around `centre` with the given spread, valid for that kind.
pub fn random_curve(rng: &mut Rng, kind: KindName, centre: [f64; 2], spread: f64) -> CurveSpec {
    let kind_v = match kind {
        KindName::Cardinal => Kind::Cardinal {
            tension: 0.5,
            bias: 0.0,
        },
        KindName::Linear => Kind::Linear,
        KindName::Hermite => Kind::Hermite,
        KindName::CatmullRom => Kind::Cardinal {
            tension: 0.0,
            bias: 0.0,
        },
        KindName::Bezier => Kind::Bezier,
        KindName::Bspline => Kind::Bspline,
    };
    let all_ends = [Ends::Open, Ends::Extend, Ends::Closed];
    let choices: Vec<Ends> = all_ends
        .into_iter()
        .filter(|e| kind_v.supports(*e))
        .collect();
    let ends = choices[rng.int(0, choices.len() - 1)];
    let min = kind_v.min_points(ends);
    let n = match (kind, ends) {
        (KindName::Bezier, Ends::Closed) => 3 * rng.int(1, 3),
        (KindName::Bezier, _) => 3 * rng.int(1, 3) + 1,
        _ => rng.int(min, min + 4),
    };
    let mut point = || {
        vec![
            r1(centre[0] + rng.range(-spread, spread)),
            r1(centre[1] + rng.range(-spread, spread)),
        ]
    };
    let points: Vec<Vec<f64>> = (0..n).map(|_| point()).collect();
    let tangents = (kind == KindName::Hermite).then(|| {
        (0..n)
            .map(|_| {
                vec![
                    r1(rng.range(-2.0 * spread, 2.0 * spread)),
                    r1(rng.range(-2.0 * spread, 2.0 * spread)),
                ]
            })
            .collect()
    });
    let cardinal = kind == KindName::Cardinal;
    CurveSpec {
        kind,
        points,
        tangents,
        tension: cardinal.then(|| r1(rng.range(-0.5, 0.95))),
        bias: cardinal.then(|| r1(rng.range(-0.5, 0.5))),
        ends: Some(ends),
        samples_per_segment: Some(rng.int(2, 16) as u32),
        color: Some(ColorSpec::Hex(format!(
            "#{:02x}{:02x}{:02x}",
            rng.int(64, 255),
            rng.int(64, 255),
            rng.int(64, 255)
        ))),
    }
}

/// `n` random curves of mixed kinds and ends scattered over `[0, 100]²`, each at most
/// `2 · max_spread` units wide, in an image of `size × size` pixels.
pub fn random_scene(n: usize, seed: u64, max_spread: f64, size: u32) -> Scene {
    let mut rng = Rng::new(seed);
    let curves = (0..n)
        .map(|_| {
            let kind = KindName::ALL[rng.int(0, KindName::ALL.len() - 1)];
            let centre = [rng.range(0.0, 100.0), rng.range(0.0, 100.0)];
            let spread = rng.range(0.2 * max_spread, max_spread);
            random_curve(&mut rng, kind, centre, spread)
        })
        .collect();
    Scene {
        width: Some(size),
        height: Some(size),
        background: None,
        view: Some(ViewSpec {
            min: [-5.0, -5.0],
            max: [105.0, 105.0],
        }),
        curves,
    }
}
