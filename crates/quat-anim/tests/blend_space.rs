//! Blend spaces and phase sync: weights worked by hand; properties against independent
//! formulas (weights reproduce the value inside the hull, the nearest hull point outside,
//! the triangulation is Delaunay and covers the hull); sync phases and their inverse; errors.

mod common;

use common::config;
use proptest::prelude::*;
use quat_anim::blend_space::{
    BlendSpace1D, BlendSpace2D, BlendSpaceError, SyncCycle, SyncError, blended_phase_rate,
};

fn weights_1d(space: &BlendSpace1D, x: f32) -> Vec<f32> {
    let mut w = vec![0.0; space.len()];
    space.weights(x, &mut w).unwrap();
    w
}

fn weights_2d(space: &BlendSpace2D, p: [f32; 2]) -> Vec<f32> {
    let mut w = vec![0.0; space.len()];
    space.weights(p, &mut w).unwrap();
    w
}

fn close(a: &[f32], b: &[f32], eps: f32) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() <= eps)
}

#[test]
fn one_dimension_weighs_the_two_neighbours_by_hand() {
    // Walk at 1.0 m/s, idle at 0, run at 2.8: given out of order, weights come back in it.
    let space = BlendSpace1D::new(vec![1.0, 0.0, 2.8]).unwrap();
    assert!(close(&weights_1d(&space, 0.5), &[0.5, 0.5, 0.0], 1e-6));
    assert!(close(&weights_1d(&space, 1.9), &[0.5, 0.0, 0.5], 1e-6));
    assert!(close(&weights_1d(&space, 2.35), &[0.25, 0.0, 0.75], 1e-6));
    assert!(close(&weights_1d(&space, 1.0), &[1.0, 0.0, 0.0], 0.0));
    assert!(close(&weights_1d(&space, -3.0), &[0.0, 1.0, 0.0], 0.0));
    assert!(close(&weights_1d(&space, 9.0), &[0.0, 0.0, 1.0], 0.0));
    assert!(close(&weights_1d(&space, f32::NAN), &[0.0, 1.0, 0.0], 0.0));
}

#[test]
fn bad_points_and_slices_are_errors_that_name_them() {
    assert_eq!(BlendSpace1D::new(vec![]), Err(BlendSpaceError::Empty));
    assert!(matches!(
        BlendSpace1D::new(vec![0.0, f32::NAN]),
        Err(BlendSpaceError::NotFinite { index: 1, .. })
    ));
    assert_eq!(
        BlendSpace1D::new(vec![0.0, 2.0, 1.0, 2.0]),
        Err(BlendSpaceError::Duplicate {
            first: 1,
            second: 3,
            value: [2.0, 0.0]
        })
    );
    assert_eq!(
        BlendSpace2D::new(vec![[0.0, 0.0], [1.0, 0.0], [0.0, 0.0]]),
        Err(BlendSpaceError::Duplicate {
            first: 0,
            second: 2,
            value: [0.0, 0.0]
        })
    );
    assert!(matches!(
        BlendSpace2D::new(vec![[0.0, f32::INFINITY]]),
        Err(BlendSpaceError::NotFinite { index: 0, .. })
    ));
    let space = BlendSpace1D::new(vec![0.0, 1.0]).unwrap();
    let err = space.weights(0.5, &mut [0.0; 3]).unwrap_err();
    assert_eq!(
        err,
        BlendSpaceError::Length {
            what: "weights",
            expected: 2,
            got: 3
        }
    );
    assert!(err.to_string().contains("expected 2"), "{err}");
}

#[test]
fn two_dimensions_by_hand_inside_outside_and_on_a_line() {
    // Speed and direction (degrees): the axes' units differ by 100x, which scaling absorbs.
    let points = vec![
        [0.0, -90.0],
        [2.0, -90.0],
        [0.0, 90.0],
        [2.0, 90.0],
        [1.0, 0.0],
    ];
    let space = BlendSpace2D::new(points.clone()).unwrap();
    assert_eq!(space.triangles().len(), 4, "{:?}", space.triangles());
    // At a point: that point alone.
    for (i, &p) in points.iter().enumerate() {
        let w = weights_2d(&space, p);
        assert!((w[i] - 1.0).abs() < 1e-6, "{i}: {w:?}");
    }
    // Halfway from the centre to the right edge's middle: the centre's triangle with the two
    // right corners, barycentric (0.5, 0.25, 0.25).
    let w = weights_2d(&space, [1.5, 0.0]);
    assert!(close(&w, &[0.0, 0.25, 0.0, 0.25, 0.5], 1e-6), "{w:?}");
    // Beyond the right edge: its nearest point, the edge's middle.
    let w = weights_2d(&space, [3.0, 0.0]);
    assert!(close(&w, &[0.0, 0.5, 0.0, 0.5, 0.0], 1e-6), "{w:?}");
    // Beyond a corner: the corner.
    let w = weights_2d(&space, [5.0, 300.0]);
    assert!(close(&w, &[0.0, 0.0, 0.0, 1.0, 0.0], 1e-6), "{w:?}");
    // Points on one line weigh along it.
    let line = BlendSpace2D::new(vec![[0.0, 0.0], [2.0, 2.0], [1.0, 1.0]]).unwrap();
    assert!(line.triangles().is_empty());
    assert!(close(
        &weights_2d(&line, [1.5, 1.5]),
        &[0.0, 0.5, 0.5],
        1e-6
    ));
    assert!(close(
        &weights_2d(&line, [0.0, 1.0]),
        &[0.5, 0.0, 0.5],
        1e-6
    ));
    let one = BlendSpace2D::new(vec![[3.0, 4.0]]).unwrap();
    assert_eq!(weights_2d(&one, [0.0, 0.0]), vec![1.0]);
}

/// Twice the signed area of (a, b, c), in f64, written again here.
fn area2(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    (b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1])
}

/// The convex hull, counter-clockwise (Andrew's monotone chain).
fn hull(points: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let mut p = points.to_vec();
    p.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    let mut lower: Vec<[f64; 2]> = Vec::new();
    for &q in &p {
        while lower.len() >= 2 && area2(lower[lower.len() - 2], lower[lower.len() - 1], q) <= 0.0 {
            lower.pop();
        }
        lower.push(q);
    }
    let mut upper: Vec<[f64; 2]> = Vec::new();
    for &q in p.iter().rev() {
        while upper.len() >= 2 && area2(upper[upper.len() - 2], upper[upper.len() - 1], q) <= 0.0 {
            upper.pop();
        }
        upper.push(q);
    }
    lower.pop();
    upper.pop();
    lower.extend(upper);
    lower
}

/// The nearest point of the closed convex polygon `hull` to `q`, and whether q is inside.
fn nearest_on_hull(hull: &[[f64; 2]], q: [f64; 2]) -> ([f64; 2], bool) {
    let n = hull.len();
    let inside = (0..n).all(|i| area2(hull[i], hull[(i + 1) % n], q) >= -1e-9);
    if inside {
        return (q, true);
    }
    let mut best = (f64::INFINITY, q);
    for i in 0..n {
        let (a, b) = (hull[i], hull[(i + 1) % n]);
        let d = [b[0] - a[0], b[1] - a[1]];
        let t = (((q[0] - a[0]) * d[0] + (q[1] - a[1]) * d[1]) / (d[0] * d[0] + d[1] * d[1]))
            .clamp(0.0, 1.0);
        let p = [a[0] + t * d[0], a[1] + t * d[1]];
        let dist = (p[0] - q[0]).hypot(p[1] - q[1]);
        if dist < best.0 {
            best = (dist, p);
        }
    }
    (best.1, false)
}

/// Random points, well apart after scaling and not all on a line.
fn any_points() -> impl Strategy<Value = Vec<[f32; 2]>> {
    prop::collection::vec((0.0f32..4.0, -180.0f32..180.0), 3..9)
        .prop_map(|v| v.into_iter().map(|(a, b)| [a, b]).collect::<Vec<_>>())
        .prop_filter("points apart and spread", |points| {
            let s = scale(points);
            let scaled: Vec<[f64; 2]> = points.iter().map(|&p| s(p)).collect();
            let apart = scaled.iter().enumerate().all(|(i, a)| {
                scaled[..i]
                    .iter()
                    .all(|b| (a[0] - b[0]).hypot(a[1] - b[1]) > 0.05)
            });
            let h = hull(&scaled);
            let area: f64 = (1..h.len().saturating_sub(1))
                .map(|i| area2(h[0], h[i], h[i + 1]))
                .sum();
            apart && area > 0.05
        })
}

/// The blend space's documented scaling: each axis to its points' range.
fn scale(points: &[[f32; 2]]) -> impl Fn([f32; 2]) -> [f64; 2] {
    let range = |k: usize| {
        let lo = points
            .iter()
            .map(|p| f64::from(p[k]))
            .fold(f64::INFINITY, f64::min);
        let hi = points
            .iter()
            .map(|p| f64::from(p[k]))
            .fold(f64::NEG_INFINITY, f64::max);
        (lo, if hi > lo { hi - lo } else { 1.0 })
    };
    let ((ox, sx), (oy, sy)) = (range(0), range(1));
    move |p: [f32; 2]| [(f64::from(p[0]) - ox) / sx, (f64::from(p[1]) - oy) / sy]
}

proptest! {
    #![proptest_config(config(300))]

    #[test]
    fn one_dimension_weights_are_two_neighbours_reproducing_the_value(
        mut positions in prop::collection::vec(-10.0f32..10.0, 1..8),
        x in -12.0f32..12.0,
    ) {
        positions.dedup_by(|a, b| (*a - *b).abs() < 1e-3);
        let sorted = { let mut s = positions.clone(); s.sort_by(f32::total_cmp); s };
        prop_assume!(sorted.windows(2).all(|w| w[1] - w[0] > 1e-3));
        let space = BlendSpace1D::new(positions.clone()).unwrap();
        let w = weights_1d(&space, x);
        prop_assert!(w.iter().all(|&w| w >= 0.0));
        prop_assert!((w.iter().sum::<f32>() - 1.0).abs() < 1e-5);
        prop_assert!(w.iter().filter(|&&w| w > 0.0).count() <= 2);
        let clamped = x.clamp(sorted[0], sorted[sorted.len() - 1]);
        let reproduced: f32 = w.iter().zip(&positions).map(|(w, p)| w * p).sum();
        prop_assert!((reproduced - clamped).abs() < 1e-4 * (1.0 + clamped.abs()));
        // The two are neighbours: no point lies strictly between them.
        let used: Vec<f32> = w.iter().zip(&positions).filter(|(w, _)| **w > 0.0).map(|(_, p)| *p).collect();
        if let [a, b] = used[..] {
            let (lo, hi) = (a.min(b), a.max(b));
            prop_assert!(positions.iter().all(|&p| p <= lo || p >= hi));
        }
    }

    #[test]
    fn two_dimension_weights_reproduce_the_value_inside_and_the_nearest_hull_point_outside(
        points in any_points(),
        q in (-1.0f32..5.0, -240.0f32..240.0),
    ) {
        let space = BlendSpace2D::new(points.clone()).unwrap();
        let q = [q.0, q.1];
        let w = weights_2d(&space, q);
        prop_assert!(w.iter().all(|&w| w >= 0.0), "{w:?}");
        prop_assert!((w.iter().sum::<f32>() - 1.0).abs() < 1e-5);
        prop_assert!(w.iter().filter(|&&w| w > 0.0).count() <= 3);
        let s = scale(&points);
        let scaled: Vec<[f64; 2]> = points.iter().map(|&p| s(p)).collect();
        let reproduced = w.iter().zip(&scaled).fold([0.0, 0.0], |acc, (&w, p)| {
            [acc[0] + f64::from(w) * p[0], acc[1] + f64::from(w) * p[1]]
        });
        let (expected, _) = nearest_on_hull(&hull(&scaled), s(q));
        let miss = (reproduced[0] - expected[0]).hypot(reproduced[1] - expected[1]);
        prop_assert!(miss < 1e-4, "{reproduced:?} against {expected:?}");
    }

    #[test]
    fn the_triangulation_is_delaunay_and_covers_the_hull(points in any_points()) {
        let space = BlendSpace2D::new(points.clone()).unwrap();
        let s = scale(&points);
        let scaled: Vec<[f64; 2]> = points.iter().map(|&p| s(p)).collect();
        let mut covered = 0.0;
        for t in space.triangles() {
            let (a, b, c) = (scaled[t[0]], scaled[t[1]], scaled[t[2]]);
            let area = area2(a, b, c);
            prop_assert!(area > 0.0, "clockwise or flat triangle {t:?}");
            covered += area;
            // The circumcentre, solved directly, and no other point inside the circle.
            let d = 2.0 * (a[0] * (b[1] - c[1]) + b[0] * (c[1] - a[1]) + c[0] * (a[1] - b[1]));
            let sq = |p: [f64; 2]| p[0] * p[0] + p[1] * p[1];
            let centre = [
                (sq(a) * (b[1] - c[1]) + sq(b) * (c[1] - a[1]) + sq(c) * (a[1] - b[1])) / d,
                (sq(a) * (c[0] - b[0]) + sq(b) * (a[0] - c[0]) + sq(c) * (b[0] - a[0])) / d,
            ];
            let radius = (a[0] - centre[0]).hypot(a[1] - centre[1]);
            for (i, p) in scaled.iter().enumerate() {
                if !t.contains(&i) {
                    let dist = (p[0] - centre[0]).hypot(p[1] - centre[1]);
                    prop_assert!(dist >= radius * (1.0 - 1e-6), "point {i} inside {t:?}'s circle");
                }
            }
        }
        let h = hull(&scaled);
        let hull_area: f64 = (1..h.len() - 1).map(|i| area2(h[0], h[i], h[i + 1])).sum();
        prop_assert!((covered - hull_area).abs() < 1e-9 * (1.0 + hull_area), "{covered} of {hull_area}");
    }
}

#[test]
fn markers_share_phase_between_clips_of_different_timings_by_hand() {
    // A walk of 1.0 s, left down at 0 and right down at 0.5; a run of 0.7 s, left down at
    // 0.1 and right down at 0.45.
    let walk = SyncCycle::with_markers(1.0, &[0.0, 0.5]).unwrap();
    let run = SyncCycle::with_markers(0.7, &[0.1, 0.45]).unwrap();
    assert!((walk.phase(0.25) - 0.25).abs() < 1e-6);
    assert!((run.phase(0.1)).abs() < 1e-6);
    assert!((run.phase(0.45) - 0.5).abs() < 1e-6);
    assert!((run.phase(0.275) - 0.25).abs() < 1e-6);
    // The second segment wraps round the loop: 0.45 → 0.8 ≡ 0.1.
    assert!((run.phase(0.625) - 0.75).abs() < 1e-6);
    // Time 0 is 0.25 s into the segment from 0.45: (1 + 0.25/0.35) / 2.
    assert!((run.phase(0.0) - (1.0 + 0.25 / 0.35) / 2.0).abs() < 1e-5);
    assert!((run.time(0.5) - 0.45).abs() < 1e-6);
    assert!((run.time(0.9) - (0.45 + 0.8 * 0.35 - 0.7)).abs() < 1e-6);
    // Each segment's phase rate: 1/(2 · 0.35) in both of the run's.
    assert!((run.phase_rate(0.2) - 1.0 / 0.7).abs() < 1e-5);
    // Normalised time.
    let idle = SyncCycle::normalized(3.0).unwrap();
    assert!((idle.phase(4.5) - 0.5).abs() < 1e-6);
    assert!((idle.time(0.25) - 0.75).abs() < 1e-6);
    // Half walk, half run: once round in 1/(0.5/1.0 + 0.5/0.7) s.
    let rate = blended_phase_rate([(&walk, 0.5), (&run, 0.5)], 0.3);
    assert!((1.0 / rate - 0.823_529_4).abs() < 1e-5, "{}", 1.0 / rate);
    assert_eq!(blended_phase_rate([(&idle, 0.0)], 0.3), 0.0);
}

#[test]
fn bad_sync_markers_are_errors_that_name_them() {
    assert_eq!(SyncCycle::normalized(0.0), Err(SyncError::Duration(0.0)));
    assert_eq!(
        SyncCycle::with_markers(1.0, &[0.2, 1.5]),
        Err(SyncError::MarkerTime {
            index: 1,
            time: 1.5,
            duration: 1.0
        })
    );
    // 0.5, then 0.2 (read as 1.2), then 0.1 (2.1): past a whole loop from the first.
    assert!(SyncCycle::with_markers(1.0, &[0.5, 0.2, 0.4]).is_ok());
    assert_eq!(
        SyncCycle::with_markers(1.0, &[0.5, 0.2, 0.1]),
        Err(SyncError::Order {
            index: 2,
            time: 0.1
        })
    );
    assert!(
        SyncCycle::with_markers(1.0, &[0.5, 0.2, 0.1])
            .unwrap_err()
            .to_string()
            .contains("sync marker 2")
    );
}

proptest! {
    #![proptest_config(config(300))]

    #[test]
    fn phase_and_time_are_inverse_and_the_rate_is_the_phases_slope(
        duration in 0.3f32..3.0,
        raw in prop::collection::vec(0.0f32..1.0, 0..5),
        start in 0.0f32..1.0,
        t in -5.0f32..5.0,
    ) {
        // Markers spread round the loop from `start`, in order.
        let mut fractions = raw.clone();
        fractions.sort_by(f32::total_cmp);
        fractions.dedup_by(|a, b| (*a - *b).abs() < 0.02);
        prop_assume!(fractions.len() < 2 || 1.0 - (fractions[fractions.len() - 1] - fractions[0]) > 0.02);
        let times: Vec<f32> = fractions.iter().map(|f| ((start + f) % 1.0) * duration).collect();
        let cycle = SyncCycle::with_markers(duration, &times).unwrap();
        let phase = cycle.phase(t);
        prop_assert!((0.0..1.0).contains(&phase));
        let back = cycle.time(phase);
        let wrapped = t.rem_euclid(duration);
        let gap = (back - wrapped).abs();
        prop_assert!(gap.min(duration - gap) < 1e-3, "{t} -> {phase} -> {back}");
        for &marker in &times {
            let p = cycle.phase(marker);
            let k = times.iter().position(|&m| m == marker).unwrap() as f32 / times.len() as f32;
            let gap = (p - k).abs();
            prop_assert!(gap.min(1.0 - gap) < 1e-4, "marker at {marker}: phase {p}, expected {k}");
        }
        // The slope, away from the markers' corners.
        let h = 1e-3 * duration;
        let (p0, p1) = (cycle.phase(t - h), cycle.phase(t + h));
        let step = (p1 - p0).rem_euclid(1.0);
        let near_corner = times.iter().any(|&m| {
            let d = (t.rem_euclid(duration) - m).abs();
            d.min(duration - d) < 2.0 * h
        });
        if !near_corner {
            let rate = cycle.phase_rate(phase);
            prop_assert!((step / (2.0 * h) - rate).abs() < 2e-2 * rate, "{} against {rate}", step / (2.0 * h));
        }
    }
}
