//! Where a curve is evaluated from: an f64 origin per curve, so that its accuracy depends on its
//! own size, not on where it lies.
//!
//! f32 spaces values `2⁻²³·|x|` apart: at UTM northings (`x ≈ 4·10⁶` m) that is 0.5 m, so a
//! curve 20 m across evaluated in f32 from the scene origin comes out as a staircase. Each curve
//! therefore gets an origin `o` in f64; its points go to the GPU (and the CPU fast path) as
//! `p − o` in f32, every kind's evaluation is translation-invariant (basis matrices reproduce
//! constants: the blending functions of the point weights sum to 1, tangents are differences),
//! so the evaluated positions are `f(u) − o`, and outputs add `o` back in f64. Derivatives,
//! arc lengths and Wang's sample counts are unchanged by the translation.

use crate::kind::KindName;
use glam::DVec3;

/// Every how many of a curve's points is a position: `quadratic-derivatives` gives
/// (position, first, second derivative) triples, whose derivatives do not move with the curve.
pub fn position_step(kind: KindName) -> usize {
    match kind {
        KindName::QuadraticDerivatives => 3,
        _ => 1,
    }
}

/// A curve keeps the scene origin while no coordinate exceeds `NEAR` times its extent: f32 then
/// holds it within `NEAR · 2⁻²⁴` of its size (4 · 10⁻⁶), and curves near the origin keep their
/// vertices in scene coordinates.
pub const NEAR: f64 = 64.0;

/// The origin of a curve through `points`: zero when the curve lies near the scene origin for
/// its size (every `|coordinate| ≤ NEAR · extent`, with `extent` the largest side of the points'
/// bounding box), else the centre of that bounding box.
///
/// ```
/// use glam::DVec3;
/// use splinetess::origin::origin_of;
/// let near = [DVec3::new(-1.0, 0.0, 0.0), DVec3::new(2.0, 1.0, 0.0)];
/// assert_eq!(origin_of(&near), DVec3::ZERO);
/// let far = [DVec3::new(512_340.0, 4_123_450.0, 0.0), DVec3::new(512_350.0, 4_123_460.0, 0.0)];
/// assert_eq!(origin_of(&far), DVec3::new(512_345.0, 4_123_455.0, 0.0));
/// ```
pub fn origin_of(points: &[DVec3]) -> DVec3 {
    origin_of_every(points, 1)
}

/// [`origin_of`] the points `0, step, 2·step, …`.
pub fn origin_of_every(points: &[DVec3], step: usize) -> DVec3 {
    let Some(first) = points.first() else {
        return DVec3::ZERO;
    };
    let bounds = |(lo, hi): (DVec3, DVec3), p: &DVec3| (lo.min(*p), hi.max(*p));
    // `step_by(1)` does not vectorise: the common case iterates plainly.
    let (lo, hi) = match step {
        1 => points.iter().fold((*first, *first), bounds),
        _ => points.iter().step_by(step).fold((*first, *first), bounds),
    };
    let extent = (hi - lo).max_element();
    let reach = lo.abs().max(hi.abs()).max_element();
    if reach <= NEAR * extent || reach == 0.0 {
        DVec3::ZERO
    } else {
        (lo + hi) * 0.5
    }
}

/// `points` with every `step`-th (the positions) moved by `−origin` into `out` (cleared
/// first), for evaluating a curve relative to its origin without allocating per curve.
pub fn relative_into(points: &[DVec3], step: usize, origin: DVec3, out: &mut Vec<DVec3>) {
    out.clear();
    out.extend(
        points
            .iter()
            .enumerate()
            .map(|(i, p)| if i % step == 0 { *p - origin } else { *p }),
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn near_curves_keep_the_scene_origin() {
        let p = [DVec3::new(10.0, 10.0, 0.0), DVec3::new(11.0, 10.5, 0.0)];
        assert_eq!(origin_of(&p), DVec3::ZERO);
        assert_eq!(origin_of(&[]), DVec3::ZERO);
        assert_eq!(origin_of(&[DVec3::ZERO]), DVec3::ZERO);
    }

    #[test]
    fn far_curves_get_their_box_centre() {
        let p = [DVec3::new(65.0, 0.0, 0.0), DVec3::new(66.0, 1.0, 0.0)];
        assert_eq!(origin_of(&p), DVec3::new(65.5, 0.5, 0.0));
        // One point far away: the point itself.
        let one = DVec3::new(6.4e6, -3.0, 2.0);
        assert_eq!(origin_of(&[one]), one);
    }
}
