//! Strokes and fills as coverage, on the CPU: outlines expanded segment by segment
//! ([`outline`]) and scan-converted by the fill rule ([`coverage`]), in pixel space. Knows
//! nothing of scenes or devices.

pub mod coverage;
pub mod outline;

pub use coverage::{Along, FillRule, Polyline, Rasterizer, Run, SUBROWS};
pub use outline::{arc_lengths, contour, outline_reach, stroke, Edge, StrokeStyle};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::style::{Cap, Join};

    /// Coverage in [0, 1] of a `w × h` image.
    fn cover(edges: &[Edge], rule: FillRule, w: u32, h: u32, antialias: bool) -> Vec<f64> {
        let mut image = vec![0.0; (w * h) as usize];
        let mut r = Rasterizer::new(w, h);
        r.fill(edges, rule, 0..h, antialias, Along::No, &mut |run| {
            for (i, &c) in run.coverage.iter().enumerate() {
                let p = &mut image[(run.y * w + run.x) as usize + i];
                assert_eq!(*p, 0.0, "a pixel in two runs of one shape");
                *p = f64::from(c) / 255.0;
            }
        });
        image
    }

    fn stroked(points: &[[f64; 2]], width: f64, join: Join, cap: Cap, closed: bool) -> Vec<Edge> {
        let mut edges = Vec::new();
        let style = StrokeStyle {
            width,
            join,
            cap,
            miter_limit: 10.0,
            closed,
        };
        stroke(points, &style, &mut edges);
        edges
    }

    fn area(image: &[f64]) -> f64 {
        image.iter().sum()
    }

    fn dist_to_segment(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let t = (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / (dx * dx + dy * dy)).clamp(0.0, 1.0);
        ((p[0] - a[0] - t * dx).powi(2) + (p[1] - a[1] - t * dy).powi(2)).sqrt()
    }

    /// The coverage of a round-joined, round-capped stroke by 32×32 point samples per pixel:
    /// the points within half the width of the polyline.
    fn brute_round(points: &[[f64; 2]], width: f64, w: u32, h: u32) -> Vec<f64> {
        let n = 32;
        let mut image = vec![0.0; (w * h) as usize];
        for y in 0..h {
            for x in 0..w {
                let mut inside = 0;
                for sy in 0..n {
                    for sx in 0..n {
                        let p = [
                            x as f64 + (sx as f64 + 0.5) / n as f64,
                            y as f64 + (sy as f64 + 0.5) / n as f64,
                        ];
                        let d = points
                            .windows(2)
                            .map(|s| dist_to_segment(p, s[0], s[1]))
                            .fold(f64::MAX, f64::min);
                        inside += usize::from(d <= 0.5 * width);
                    }
                }
                image[(y * w + x) as usize] = inside as f64 / (n * n) as f64;
            }
        }
        image
    }

    #[test]
    fn a_butt_band_covers_its_rectangle_exactly() {
        let e = stroked(
            &[[10.0, 20.0], [50.0, 20.0]],
            4.0,
            Join::Round,
            Cap::Butt,
            false,
        );
        let img = cover(&e, FillRule::Nonzero, 64, 40, true);
        assert!((area(&img) - 160.0).abs() < 1e-9, "{}", area(&img));
        assert_eq!(img[(19 * 64 + 30) as usize], 1.0);
        assert_eq!(img[(22 * 64 + 30) as usize], 0.0);
    }

    #[test]
    fn square_caps_add_half_a_width_at_each_end() {
        let e = stroked(
            &[[10.0, 20.0], [50.0, 20.0]],
            4.0,
            Join::Round,
            Cap::Square,
            false,
        );
        let img = cover(&e, FillRule::Nonzero, 64, 40, true);
        assert!((area(&img) - 44.0 * 4.0).abs() < 1e-9, "{}", area(&img));
    }

    /// Round joins and caps, a hairpin and a self-crossing: the nonzero fill of the pieces
    /// covers what lies within half the width of the polyline, once.
    #[test]
    fn round_strokes_cover_the_points_near_the_polyline_once() {
        let cases: [&[[f64; 2]]; 3] = [
            // Round caps.
            &[[6.3, 8.1], [40.7, 30.2]],
            // A hairpin: there and back along the same line.
            &[[5.0, 10.5], [40.0, 10.5], [6.0, 11.0]],
            // A crossing of its own first segment, and sharp turns.
            &[
                [4.0, 4.0],
                [40.0, 36.0],
                [40.0, 6.0],
                [5.0, 35.0],
                [20.0, 2.0],
            ],
        ];
        for points in cases {
            for width in [1.5, 6.0] {
                let e = stroked(points, width, Join::Round, Cap::Round, false);
                let got = cover(&e, FillRule::Nonzero, 48, 42, true);
                let want = brute_round(points, width, 48, 42);
                let lit = want.iter().filter(|&&c| c > 0.0).count() as f64;
                let mean = got
                    .iter()
                    .zip(&want)
                    .map(|(a, b)| (a - b).abs())
                    .sum::<f64>()
                    / lit;
                let worst = got
                    .iter()
                    .zip(&want)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max);
                let ink = area(&got) / area(&want);
                assert!(mean < 0.01, "{points:?} {width}: mean {mean}");
                assert!(worst < 0.1, "{points:?} {width}: worst {worst}");
                assert!((ink - 1.0).abs() < 0.004, "{points:?} {width}: ink {ink}");
            }
        }
    }

    #[test]
    fn miter_and_bevel_corners_have_their_areas() {
        // An L of two 30-px legs, 6 px wide, butt ends: the bands overlap in a 3×3 square at
        // the corner's inside; the miter adds the outer 3×3 square, the bevel half of it.
        let pts = [[10.0, 10.0], [40.0, 10.0], [40.0, 40.0]];
        let bands = 2.0 * 30.0 * 6.0 - 9.0;
        for (join, want) in [(Join::Miter, bands + 9.0), (Join::Bevel, bands + 4.5)] {
            let e = stroked(&pts, 6.0, join, Cap::Butt, false);
            let got = area(&cover(&e, FillRule::Nonzero, 50, 50, true));
            assert!((got - want).abs() < 0.05, "{join:?}: {got} vs {want}");
        }
        // Past the miter limit, a miter is a bevel.
        let mut e = Vec::new();
        let style = StrokeStyle {
            width: 6.0,
            join: Join::Miter,
            cap: Cap::Butt,
            miter_limit: 1.2,
            closed: false,
        };
        stroke(&pts, &style, &mut e);
        let got = area(&cover(&e, FillRule::Nonzero, 50, 50, true));
        assert!((got - (bands + 4.5)).abs() < 0.05, "{got}");
    }

    #[test]
    fn a_closed_seam_is_joined_not_capped() {
        let square = [[10.0, 10.0], [30.0, 10.0], [30.0, 30.0], [10.0, 30.0]];
        let e = stroked(&square, 4.0, Join::Miter, Cap::Round, true);
        let got = area(&cover(&e, FillRule::Nonzero, 40, 40, true));
        // The outer 24² square less the inner 16².
        assert!((got - (576.0 - 256.0)).abs() < 0.05, "{got}");
    }

    #[test]
    fn fill_rules_differ_on_nested_contours() {
        let mut e = Vec::new();
        contour(
            &[[2.0, 2.0], [30.0, 2.0], [30.0, 30.0], [2.0, 30.0]],
            &mut e,
        );
        contour(
            &[[10.0, 10.0], [20.0, 10.0], [20.0, 20.0], [10.0, 20.0]],
            &mut e,
        );
        let nonzero = area(&cover(&e, FillRule::Nonzero, 32, 32, true));
        let evenodd = area(&cover(&e, FillRule::Evenodd, 32, 32, true));
        assert!((nonzero - 784.0).abs() < 1e-9, "{nonzero}");
        assert!((evenodd - 684.0).abs() < 1e-9, "{evenodd}");
        // Reversed, the inner contour is a hole under both rules.
        let mut e = Vec::new();
        contour(
            &[[2.0, 2.0], [30.0, 2.0], [30.0, 30.0], [2.0, 30.0]],
            &mut e,
        );
        contour(
            &[[10.0, 10.0], [10.0, 20.0], [20.0, 20.0], [20.0, 10.0]],
            &mut e,
        );
        let nonzero = area(&cover(&e, FillRule::Nonzero, 32, 32, true));
        assert!((nonzero - 684.0).abs() < 1e-9, "{nonzero}");
    }

    #[test]
    fn hard_edges_cover_whole_pixels() {
        let e = stroked(
            &[[3.3, 5.2], [27.9, 19.4]],
            3.0,
            Join::Round,
            Cap::Round,
            false,
        );
        let img = cover(&e, FillRule::Nonzero, 32, 24, false);
        assert!(img.iter().all(|&c| c == 0.0 || c == 1.0));
        let soft = area(&cover(&e, FillRule::Nonzero, 32, 24, true));
        assert!(
            (area(&img) - soft).abs() < 0.1 * soft,
            "{} vs {soft}",
            area(&img)
        );
    }

    #[test]
    fn shapes_beyond_the_image_are_clipped() {
        let e = stroked(
            &[[-50.0, 10.0], [80.0, 10.0]],
            4.0,
            Join::Round,
            Cap::Butt,
            false,
        );
        let img = cover(&e, FillRule::Nonzero, 32, 20, true);
        assert!((area(&img) - 32.0 * 4.0).abs() < 1e-9, "{}", area(&img));
        let e = stroked(
            &[[5.0, -30.0], [5.0, -10.0]],
            4.0,
            Join::Round,
            Cap::Round,
            false,
        );
        assert_eq!(area(&cover(&e, FillRule::Nonzero, 32, 20, true)), 0.0);
    }
}
