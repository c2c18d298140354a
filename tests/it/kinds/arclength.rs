//! Arc-length spacing, checked against a dense reference polyline of the same curve: vertex j of
//! N lies at arc length `L·ease(j/(N−1))` to within 1e-4 of the length, for every kind, on both
//! paths.

use crate::common;

use glam::{DVec3, Vec3};
use splinetess::cpu::{self, Evaluator};
use splinetess::lower::Plan;
use splinetess::random::Rng;
use splinetess::scene::{Curve, Ease, Spacing};
use splinetess::vertex::Options;

const DENSE: usize = 2048;

/// A dense polyline of each segment (u = k/DENSE, k = 0 ..= DENSE) with its cumulative length,
/// segments measured separately so that a gap between pieces never counts.
struct Reference {
    points: Vec<Vec<DVec3>>,
    cum: Vec<Vec<f64>>,
    starts: Vec<f64>,
    length: f64,
}

impl Reference {
    fn new(c: &Curve) -> Reference {
        let plan = Plan::new(c);
        let e = Evaluator::new(&plan);
        let (mut points, mut cum, mut starts) = (vec![], vec![], vec![]);
        let mut total = 0.0;
        for seg in 0..plan.segments {
            let p: Vec<DVec3> = (0..=DENSE)
                .map(|k| e.eval(seg, k as f64 / DENSE as f64).p)
                .collect();
            let mut c = vec![0.0];
            for w in p.windows(2) {
                c.push(c.last().unwrap() + (w[1] - w[0]).length());
            }
            starts.push(total);
            total += c[DENSE];
            points.push(p);
            cum.push(c);
        }
        Reference {
            points,
            cum,
            starts,
            length: total,
        }
    }

    /// (arc length, point) at curve parameter `t` = segment + u.
    fn at(&self, t: f64) -> (f64, DVec3) {
        let seg = (t.floor() as usize).min(self.points.len() - 1);
        let x = (t - seg as f64) * DENSE as f64;
        let k = (x.floor().max(0.0) as usize).min(DENSE - 1);
        let f = x - k as f64;
        let (p, c) = (&self.points[seg], &self.cum[seg]);
        let point = p[k] + (p[k + 1] - p[k]) * f;
        (self.starts[seg] + c[k] + f * (c[k + 1] - c[k]), point)
    }
}

#[test]
fn arc_length_spacing_matches_the_dense_polyline() {
    let gpu = common::gpu();
    let mut rng = Rng::new(41);
    let mut worst: f64 = 0.0;
    for (kind, ends) in common::kind_ends() {
        for ease in [Ease::Linear, Ease::InOut] {
            let curves: Vec<Curve> = (0..25)
                .map(|_| {
                    let mut c = common::curve_with(&mut rng, kind, ends);
                    c.spacing = Spacing::ArcLength(ease);
                    c
                })
                .collect();
            let refs: Vec<Reference> = curves.iter().map(Reference::new).collect();
            let options = Options { extras: true };
            let mut outputs = vec![("cpu", cpu::tessellate_with(&curves, options))];
            if let Some(g) = gpu {
                outputs.push(("gpu", g.tessellate_with(&curves, options).unwrap()));
            }
            for (path, t) in &outputs {
                for (i, r) in refs.iter().enumerate() {
                    if r.length < 1e-6 {
                        continue;
                    }
                    let (vs, es) = (t.curve(i), t.curve_extras(i));
                    let n = vs.len();
                    for (j, v) in vs.iter().enumerate() {
                        let want = r.length * ease.apply(j as f64 / (n - 1) as f64);
                        let (got, point) = r.at(v.param as f64);
                        let dev = (got - want).abs() / r.length;
                        worst = worst.max(dev);
                        assert!(
                            dev <= 1e-4,
                            "{path} {kind} {ends:?} {ease:?}: vertex {j}/{n} at s = {got}, wanted {want} (L = {})",
                            r.length
                        );
                        // The vertex is the curve's point at its parameter, and `s` reports it.
                        let off = (Vec3::from(v.position).as_dvec3() - point).length();
                        assert!(
                            off <= 1e-4 * r.length,
                            "{path} {kind}: vertex {j} is {off} off its parameter"
                        );
                        let s = es[j].s as f64;
                        assert!(
                            (s - want).abs() <= 1e-4 * r.length,
                            "{path} {kind}: s = {s}, wanted {want}"
                        );
                    }
                }
            }
        }
    }
    eprintln!("largest spacing deviation: {worst:e} of the length");
}
