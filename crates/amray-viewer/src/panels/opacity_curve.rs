//! The opacity editor's maths, apart from egui's drawing and input: the plot's mapping
//! between `(t, opacity)` and screen points, hit-testing, and the edits of a
//! piecewise-linear curve's points (insert, move, delete), each keeping the points
//! sorted by `t` with `t` and the opacity in `[0, 1]`, so an edited curve is always one
//! `Scene::check` accepts. Also the histogram's bar heights on a log scale.
//!
//! The first and last points' `t` are free, not pinned to 0 and 1: the curve is constant
//! beyond its ends (`Opacity::eval`), so pinning would add nothing, and a curve loaded
//! from a scene keeps its ends where the file put them until one is dragged.

use amray::optics::Opacity;
use eframe::egui::{Pos2, Rect, pos2};

/// The points a Gaussian opacity becomes when converted.
pub const GAUSSIAN_SAMPLES: usize = 16;

/// Where `(t, opacity)` is drawn in `rect` (`t` left to right, opacity bottom to top);
/// both are clamped to `[0, 1]`, so a point of a larger opacity sits on the top edge.
pub fn to_screen(rect: Rect, p: [f64; 2]) -> Pos2 {
    let [t, a] = p.map(|v| v.clamp(0.0, 1.0) as f32);
    pos2(
        rect.left() + t * rect.width(),
        rect.bottom() - a * rect.height(),
    )
}

/// The `(t, opacity)` under `pos` in `rect`, clamped to `[0, 1]`; `None` for an empty
/// rect or a position that is not finite.
pub fn from_screen(rect: Rect, pos: Pos2) -> Option<[f64; 2]> {
    if !(rect.width() > 0.0 && rect.height() > 0.0 && pos.x.is_finite() && pos.y.is_finite()) {
        return None;
    }
    let t = (pos.x - rect.left()) / rect.width();
    let a = (rect.bottom() - pos.y) / rect.height();
    Some([t, a].map(|v| f64::from(v).clamp(0.0, 1.0)))
}

/// The point drawn nearest to `pos`, if within `radius` screen units of it.
pub fn hit(points: &[[f64; 2]], rect: Rect, pos: Pos2, radius: f32) -> Option<usize> {
    points
        .iter()
        .enumerate()
        .map(|(i, &p)| (i, to_screen(rect, p).distance(pos)))
        .filter(|&(_, d)| d <= radius)
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(i, _)| i)
}

/// Add `p` (clamped to `[0, 1]`) after every point of a smaller or equal `t`; its index.
pub fn insert(points: &mut Vec<[f64; 2]>, p: [f64; 2]) -> usize {
    let p = p.map(|v| v.clamp(0.0, 1.0));
    let i = points.partition_point(|q| q[0] <= p[0]);
    points.insert(i, p);
    i
}

/// Move point `i` to `p`: the opacity clamped to `[0, 1]`, `t` to `[0, 1]` and to its
/// neighbours' `t`, so that it never passes them (the order, and so the index being
/// dragged, stays). An index out of range changes nothing.
pub fn move_point(points: &mut [[f64; 2]], i: usize, p: [f64; 2]) {
    if i >= points.len() {
        return;
    }
    let bound = |j: Option<usize>, end: f64| j.map_or(end, |j| points[j][0].clamp(0.0, 1.0));
    let lo = bound(i.checked_sub(1), 0.0);
    let hi = bound((i + 1 < points.len()).then_some(i + 1), 1.0);
    // max then min, never `clamp`: it cannot panic, whatever the neighbours hold.
    points[i] = [p[0].max(lo).min(hi), p[1].clamp(0.0, 1.0)];
}

/// Remove point `i` where more than two remain (a curve keeps at least two, so it can
/// always be edited). True when removed.
pub fn delete(points: &mut Vec<[f64; 2]>, i: usize) -> bool {
    if points.len() <= 2 || i >= points.len() {
        return false;
    }
    points.remove(i);
    true
}

/// `opacity` sampled at `n` evenly spaced `t` over `[0, 1]` (at least two): the points
/// of a piecewise-linear curve that follows it. Opacities are kept as they are, above 1
/// included, so the conversion changes the picture as little as `n` points can.
pub fn sample(opacity: &Opacity, n: usize) -> Vec<[f64; 2]> {
    let n = n.max(2);
    (0..n)
        .map(|i| {
            let t = i as f64 / (n - 1) as f64;
            [t, opacity.eval(t)]
        })
        .collect()
}

/// Bar heights in `[0, 1]` for `volume` per bin on a log scale spanning `decades`
/// decades below the largest bin: a bin a thousandth of the largest is still seen, and
/// an empty bin has no bar.
pub fn bar_heights(volume: &[f64], decades: f64) -> Vec<f64> {
    let max = volume.iter().copied().fold(0.0, f64::max);
    volume
        .iter()
        .map(|&v| {
            if max > 0.0 && v > 0.0 {
                (1.0 + (v / max).log10() / decades).max(0.0)
            } else {
                0.0
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use amray::optics::Gaussian;
    use eframe::egui::vec2;

    /// 100 x 50 points from (10, 20): t = 0.01 per point, opacity 0.02 per point.
    fn rect() -> Rect {
        Rect::from_min_size(pos2(10.0, 20.0), vec2(100.0, 50.0))
    }

    fn sorted_in_unit_square(points: &[[f64; 2]]) -> bool {
        points.windows(2).all(|w| w[0][0] <= w[1][0])
            && points
                .iter()
                .all(|p| p.iter().all(|v| (0.0..=1.0).contains(v)))
    }

    #[test]
    fn screen_and_curve_coordinates_round_trip_and_clamp() {
        let r = rect();
        assert_eq!(to_screen(r, [0.0, 0.0]), pos2(10.0, 70.0));
        assert_eq!(to_screen(r, [1.0, 1.0]), pos2(110.0, 20.0));
        assert_eq!(
            to_screen(r, [0.5, 3.0]),
            pos2(60.0, 20.0),
            "opacity > 1 on top"
        );
        let [t, a] = from_screen(r, pos2(35.0, 45.0)).unwrap();
        assert!((t - 0.25).abs() < 1e-6 && (a - 0.5).abs() < 1e-6);
        assert_eq!(from_screen(r, pos2(-50.0, 500.0)), Some([0.0, 0.0]));
        assert_eq!(from_screen(r, pos2(500.0, -50.0)), Some([1.0, 1.0]));
        let empty = Rect::from_min_size(pos2(0.0, 0.0), vec2(0.0, 10.0));
        assert_eq!(from_screen(empty, pos2(0.0, 0.0)), None);
        assert_eq!(from_screen(r, pos2(f32::NAN, 0.0)), None);
    }

    #[test]
    fn a_hit_is_the_nearest_point_within_the_radius() {
        let points = [[0.0, 0.0], [0.5, 0.5], [0.54, 0.5], [1.0, 1.0]];
        // (0.5, 0.5) is drawn at (60, 45), (0.54, 0.5) at (64, 45).
        assert_eq!(hit(&points, rect(), pos2(61.0, 46.0), 5.0), Some(1));
        assert_eq!(hit(&points, rect(), pos2(63.5, 45.0), 5.0), Some(2));
        assert_eq!(hit(&points, rect(), pos2(80.0, 45.0), 5.0), None);
        assert_eq!(hit(&[], rect(), pos2(60.0, 45.0), 5.0), None);
    }

    #[test]
    fn inserts_keep_the_order_and_clamp() {
        let mut points = vec![[0.0, 0.0], [1.0, 1.0]];
        assert_eq!(insert(&mut points, [0.3, 0.9]), 1);
        assert_eq!(insert(&mut points, [0.2, -1.0]), 1);
        assert_eq!(
            insert(&mut points, [2.0, 0.5]),
            4,
            "after the point at t = 1"
        );
        assert_eq!(
            points,
            vec![[0.0, 0.0], [0.2, 0.0], [0.3, 0.9], [1.0, 1.0], [1.0, 0.5]]
        );
        assert!(sorted_in_unit_square(&points));
    }

    #[test]
    fn a_moved_point_stops_at_its_neighbours() {
        let mut points = vec![[0.0, 0.0], [0.4, 0.2], [0.6, 0.8], [1.0, 1.0]];
        move_point(&mut points, 1, [0.9, 1.5]);
        assert_eq!(
            points[1],
            [0.6, 1.0],
            "stops at the next point's t, opacity ≤ 1"
        );
        move_point(&mut points, 2, [0.1, -0.3]);
        assert_eq!(points[2], [0.6, 0.0], "and at the previous one's");
        move_point(&mut points, 0, [-2.0, 0.5]);
        assert_eq!(
            points[0],
            [0.0, 0.5],
            "the first point's t is free within [0, 1]"
        );
        move_point(&mut points, 3, [0.8, 0.3]);
        assert_eq!(points[3], [0.8, 0.3], "and the last's");
        move_point(&mut points, 9, [0.5, 0.5]);
        assert!(sorted_in_unit_square(&points));
        // Neighbours outside [0, 1] (a loaded scene) bound it inside, without a panic.
        let mut wide = vec![[-1.0, 0.0], [0.5, 0.5], [2.0, 1.0]];
        move_point(&mut wide, 1, [1.7, 0.5]);
        assert_eq!(wide[1], [1.0, 0.5]);
    }

    #[test]
    fn deletes_keep_two_points() {
        let mut points = vec![[0.0, 0.0], [0.5, 0.5], [1.0, 1.0]];
        assert!(!delete(&mut points, 3));
        assert!(delete(&mut points, 1));
        assert_eq!(points, vec![[0.0, 0.0], [1.0, 1.0]]);
        assert!(!delete(&mut points, 0), "two remain");
        assert_eq!(points.len(), 2);
    }

    #[test]
    fn edited_curves_pass_the_library_s_check() {
        let mut points = vec![[0.0, 0.0], [1.0, 1.0]];
        for (i, p) in [[0.7, 0.2], [0.1, 0.9], [0.7, 0.4], [-1.0, 3.0]]
            .into_iter()
            .enumerate()
        {
            let at = insert(&mut points, p);
            move_point(&mut points, at, [p[1], p[0]]);
            let n = points.len();
            delete(&mut points, i % n);
            let o = Opacity::Linear {
                points: points.clone(),
            };
            assert!(o.check().is_ok(), "{points:?}");
            assert!(sorted_in_unit_square(&points), "{points:?}");
        }
    }

    #[test]
    fn a_gaussian_converts_to_points_on_it() {
        let g = Opacity::Gaussians {
            gaussians: vec![Gaussian {
                center: 0.5,
                width: 0.2,
                height: 2.0,
            }],
        };
        let points = sample(&g, GAUSSIAN_SAMPLES);
        assert_eq!(points.len(), GAUSSIAN_SAMPLES);
        assert_eq!(points[0][0], 0.0);
        assert_eq!(points[GAUSSIAN_SAMPLES - 1][0], 1.0);
        let linear = Opacity::Linear {
            points: points.clone(),
        };
        for p in &points {
            assert_eq!(linear.eval(p[0]), g.eval(p[0]));
        }
        // Between samples the chords stay near the bump (its height 2, width 0.2).
        assert!((linear.eval(0.5) - g.eval(0.5)).abs() < 0.05);
        assert!(linear.check().is_ok());
        assert_eq!(sample(&g, 0).len(), 2);
    }

    #[test]
    fn bars_are_log_scaled_below_the_largest() {
        let h = bar_heights(&[100.0, 10.0, 1.0, 0.001, 0.0], 4.0);
        assert_eq!(h[0], 1.0);
        assert!((h[1] - 0.75).abs() < 1e-12 && (h[2] - 0.5).abs() < 1e-12);
        assert_eq!(h[3], 0.0, "five decades down, under the floor");
        assert_eq!(h[4], 0.0);
        assert_eq!(bar_heights(&[0.0, 0.0], 4.0), vec![0.0, 0.0]);
    }
}
