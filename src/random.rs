//! Random scenes for tests and benchmarks: a small deterministic generator and random curves of
//! every kind.

use crate::error::Error;
use crate::kind::{Ends, KindName};
use crate::scene::*;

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

/// A random curve of `kind` around `centre` with the given spread, valid for that kind: random
/// `ends`, point count, parameters, sampling and colour.
pub fn random_curve(rng: &mut Rng, kind: KindName, centre: [f64; 2], spread: f64) -> CurveSpec {
    let choices = kind.ends();
    let ends = choices[rng.int(0, choices.len() - 1)];
    let closed = ends == Ends::Closed;
    let n = match kind {
        KindName::Bezier if closed => 3 * rng.int(1, 3),
        KindName::Bezier => 3 * rng.int(1, 3) + 1,
        KindName::Quadratic if closed => 2 * rng.int(2, 4),
        KindName::Quadratic => 2 * rng.int(1, 4) + 1,
        KindName::QuadraticDerivatives => 3 * rng.int(1, 3),
        KindName::Lagrange => rng.int(2, 9),
        KindName::Nurbs => rng.int(4, 8),
        _ => {
            let min = kind.min_points(ends);
            rng.int(min, min + 4)
        }
    };
    let vector =
        |rng: &mut Rng, scale: f64| [r1(rng.range(-scale, scale)), r1(rng.range(-scale, scale))];
    let points: Vec<Coords> = (0..n)
        .map(|i| {
            if kind == KindName::QuadraticDerivatives && i % 3 != 0 {
                // First and second derivatives, not positions.
                vector(rng, 2.0 * spread).into()
            } else {
                let v = vector(rng, spread);
                [r1(centre[0] + v[0]), r1(centre[1] + v[1])].into()
            }
        })
        .collect();
    let mut spec = CurveSpec::new(kind, points);
    spec.ends = Some(ends);
    if kind == KindName::Hermite {
        spec.tangents = Some((0..n).map(|_| vector(rng, 2.0 * spread).into()).collect());
    }
    if matches!(kind, KindName::Cardinal | KindName::KochanekBartels) {
        spec.tension = Some(r1(rng.range(-0.5, 0.95)));
        spec.bias = Some(r1(rng.range(-0.5, 0.5)));
    }
    if kind == KindName::KochanekBartels {
        if rng.int(0, 1) == 0 {
            spec.continuity = Some(r1(rng.range(-0.5, 0.5)));
        } else {
            spec.tension = None;
            spec.bias = None;
            spec.tcb = Some(
                (0..n)
                    .map(|_| {
                        [
                            r1(rng.range(-0.5, 0.9)),
                            r1(rng.range(-0.5, 0.5)),
                            r1(rng.range(-0.5, 0.5)),
                        ]
                    })
                    .collect(),
            );
        }
    }
    if kind == KindName::Nurbs {
        // Default (clamped uniform, or periodic uniform) knots; weights half the time.
        spec.degree = Some(rng.int(1, 3) as u32);
        if rng.int(0, 1) == 0 {
            spec.weights = Some((0..n).map(|_| r1(rng.range(0.3, 3.0))).collect());
        }
    }
    if ends == Ends::Clamped {
        spec.start_tangent = Some(vector(rng, 2.0 * spread).into());
        spec.end_tangent = Some(vector(rng, 2.0 * spread).into());
    }
    // Linear and bezier took times later: left out, so that every seed still gives the same
    // scene.
    if kind.takes_times()
        && !matches!(kind, KindName::Linear | KindName::Bezier)
        && rng.int(0, 2) == 0
    {
        let mut t = 0.0;
        let count = if closed { n + 1 } else { n };
        spec.times = Some(
            (0..count)
                .map(|_| {
                    t += r1(rng.range(0.3, 3.0)).max(0.1);
                    t
                })
                .collect(),
        );
    }
    spec.samples_per_segment = Some(rng.int(2, 16) as u32);
    spec.color = Some(ColorSpec::Hex(format!(
        "#{:02x}{:02x}{:02x}",
        rng.int(64, 255),
        rng.int(64, 255),
        rng.int(64, 255)
    )));
    spec
}

/// `n` random curves of mixed kinds and ends scattered over `[0, 100]²`, each at most
/// `2 · max_spread` units wide, in an image of `size × size` pixels.
pub fn random_scene(n: usize, seed: u64, max_spread: f64, size: u32) -> Scene {
    Scene {
        curves: random_curves(n, seed, max_spread).collect(),
        ..random_frame(size)
    }
}

/// The curves of [`random_scene`], one at a time (a writer need not hold them all).
pub fn random_curves(n: usize, seed: u64, max_spread: f64) -> impl Iterator<Item = CurveSpec> {
    let mut rng = Rng::new(seed);
    (0..n).map(move |_| {
        // The kinds before nurbs, so that every seed still gives the same scene.
        let kind = KindName::ALL[rng.int(0, KindName::ALL.len() - 2)];
        let centre = [rng.range(0.0, 100.0), rng.range(0.0, 100.0)];
        let spread = rng.range(0.2 * max_spread, max_spread);
        random_curve(&mut rng, kind, centre, spread)
    })
}

/// [`random_scene`] without its curves: the image size and the view of the field.
pub fn random_frame(size: u32) -> Scene {
    Scene {
        width: Some(size),
        height: Some(size),
        background: None,
        view: Some(ViewSpec {
            min: [-5.0, -5.0],
            max: [105.0, 105.0],
        }),
        ..Default::default()
    }
}

/// Largest `max_spread` of [`random_scene`] whose scenes are valid: tangents and derivatives
/// reach twice the spread, and must stay within [`MAX_COORDINATE`] (with room for rounding).
pub const MAX_SPREAD: f64 = MAX_COORDINATE / 10.0;

/// Most curves `splinetess random-scene` writes: about 1.3 GB of JSON, already more than the
/// other commands hold comfortably in memory (a scene is parsed whole).
pub const MAX_CURVES: usize = 10_000_000;

/// A random NURBS curve around `centre`: degree 1 to 3, open or closed, clamped or unclamped
/// knots with repeated interior knots now and then, weights (or none) in `[0.3, 3]`.
pub fn random_nurbs(rng: &mut Rng, centre: [f64; 2], spread: f64) -> CurveSpec {
    let degree = rng.int(1, 3);
    let closed = rng.int(0, 3) == 0;
    let n = rng.int(degree + 1, degree + 6).max(3);
    let points: Vec<Coords> = (0..n)
        .map(|_| {
            let x = centre[0] + rng.range(-spread, spread);
            let y = centre[1] + rng.range(-spread, spread);
            [r1(x), r1(y)].into()
        })
        .collect();
    let mut spec = CurveSpec::new(KindName::Nurbs, points);
    spec.degree = Some(degree as u32);
    let count = if closed { n + 1 } else { n + degree + 1 };
    let clamped = !closed && rng.int(0, 1) == 0;
    let mut t = 0.0;
    let mut knots = Vec::with_capacity(count);
    for i in 0..count {
        let end = clamped && (i <= degree || i + degree + 1 >= count);
        let repeat = i > 0 && (end || rng.int(0, 5) == 0);
        if i > 0 && !repeat {
            t += r1(rng.range(0.2, 2.0)).max(0.1);
        }
        knots.push(t);
    }
    if clamped {
        // The last degree + 1 knots share the end value.
        let last = knots[count - degree - 2] + 1.0;
        knots[count - degree - 1..]
            .iter_mut()
            .for_each(|k| *k = last);
    }
    spec.knots = Some(knots);
    if rng.int(0, 1) == 0 {
        spec.weights = Some((0..n).map(|_| r1(rng.range(0.3, 3.0))).collect());
    }
    spec.ends = Some(if closed { Ends::Closed } else { Ends::Open });
    spec.samples_per_segment = Some(rng.int(2, 16) as u32);
    spec
}

/// `n` random curves of every kind and end condition, some with keyframe times, adaptive,
/// frame or arc-length sampling; every 13th a random NURBS curve.
pub fn mixed_curves(n: usize, seed: u64) -> Vec<Curve> {
    let mut curves = random_scene(n, seed, 4.0, 512).validate().unwrap().curves;
    let mut rng = Rng::new(seed ^ 0x006e_7572_6273);
    for c in curves.iter_mut().skip(6).step_by(13) {
        let centre = [rng.range(0.0, 100.0), rng.range(0.0, 100.0)];
        let spec = random_nurbs(&mut rng, centre, 4.0);
        // Random knots may repeat too often or leave no span: then the curve stays as it was.
        if let Ok(nurbs) = spec.validate(0) {
            *c = Curve {
                color: c.color,
                ..nurbs
            };
        }
    }
    for (i, c) in curves.iter_mut().enumerate() {
        match i % 23 {
            3 => c.sampling = Sampling::Tolerance(0.05),
            7 => c.sampling = Sampling::FrameStep(0.25),
            11 => c.spacing = Spacing::ArcLength(Ease::InOut),
            _ => {}
        }
    }
    curves
}

/// A benchmark's workload (`splinetess bench`, `cargo bench`): `curves` random curves of one
/// kind, `points` control points each uniform in `[0, 1000]^dims`, `samples` per segment.
#[derive(Debug, Clone)]
pub struct Workload {
    /// Curves in the batch.
    pub curves: usize,
    /// Control points per curve (adjusted to the kind's chain rule: 3k+1 for Bézier…).
    pub points: usize,
    /// Samples per segment.
    pub samples: u32,
    /// Curve kind.
    pub kind: KindName,
    /// 2 or 3 dimensions.
    pub dims: u8,
    /// Seed of the random control points.
    pub seed: u64,
    /// Knot-spacing exponent of cardinal-family curves (0: uniform).
    pub alpha: f64,
}

impl Default for Workload {
    /// `bench`'s default: 100 000 Catmull-Rom curves of 8 points in 2D, 16 samples per segment.
    fn default() -> Self {
        Workload {
            curves: 100_000,
            points: 8,
            samples: 16,
            kind: KindName::CatmullRom,
            dims: 2,
            seed: 1,
            alpha: 0.0,
        }
    }
}

impl Workload {
    /// The workload's curves, validated (Hermite curves get random tangents, natural curves
    /// natural ends, NURBS curves clamped uniform knots and weights in `[0.5, 2]`).
    pub fn generate(&self) -> Result<Vec<Curve>, Error> {
        let mut rng = Rng::new(self.seed);
        let n = match self.kind {
            KindName::Bezier => (self.points.max(4) - 1) / 3 * 3 + 1,
            KindName::Quadratic => (self.points.max(3) - 1) / 2 * 2 + 1,
            KindName::QuadraticDerivatives => self.points.max(3) / 3 * 3,
            KindName::Lagrange => self.points.clamp(2, MAX_LAGRANGE_POINTS),
            KindName::Nurbs => self.points.max(4),
            k => self.points.max(k.min_points(k.ends()[0])),
        };
        let point = |rng: &mut Rng| {
            let (x, y) = (rng.range(0.0, 1000.0), rng.range(0.0, 1000.0));
            match self.dims {
                3 => Coords::from([x, y, rng.range(0.0, 1000.0)]),
                _ => Coords::from([x, y]),
            }
        };
        (0..self.curves)
            .map(|i| {
                let mut spec = CurveSpec::new(self.kind, (0..n).map(|_| point(&mut rng)));
                if self.kind == KindName::Hermite {
                    spec.tangents = Some((0..n).map(|_| point(&mut rng)).collect());
                }
                if self.kind == KindName::Natural {
                    spec.ends = Some(Ends::Natural);
                }
                if self.kind == KindName::Nurbs {
                    // Cubic, clamped uniform knots, weights in [0.5, 2]: the rational path.
                    spec.weights = Some((0..n).map(|_| rng.range(0.5, 2.0)).collect());
                }
                spec.samples_per_segment = Some(self.samples);
                if self.alpha != 0.0 {
                    spec.alpha = Some(self.alpha);
                }
                Ok(spec.validate(i)?)
            })
            .collect()
    }
}
