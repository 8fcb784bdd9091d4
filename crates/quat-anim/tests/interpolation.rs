//! Interpolation: slerp's defining properties, fast_slerp's error bound, squad's smoothness.

mod common;

use common::*;
use proptest::prelude::*;
use quat_anim::{DQuat, DVec3, Interpolation, Quat, RotationTrack};

proptest! {
    #![proptest_config(config(2000))]

    #[test]
    fn slerp_is_exact_at_the_ends(p in unit_quat(), q in unit_quat()) {
        prop_assert_eq!(p.slerp(q, 0.0), p);
        let end = p.slerp(q, 1.0);
        prop_assert!(end == q || end == -q);
        let pd = p.as_dquat();
        prop_assert_eq!(pd.slerp(q.as_dquat(), 0.0), pd);
    }

    #[test]
    fn slerp_takes_the_shortest_path(p in unit_dquat(), q in unit_dquat(), t in 0.0f64..1.0) {
        let total = p.angle_between(q);
        let s = p.slerp(q, t);
        prop_assert!((p.angle_between(s) - t * total).abs() < 1e-9);
        prop_assert!((s.angle_between(q) - (1.0 - t) * total).abs() < 1e-9);
        // −q is the same rotation, so the path is the same.
        prop_assert!(rotation_distance(p.slerp(-q, t), s) < 1e-12);
    }

    #[test]
    fn slerp_moves_at_constant_angular_speed(p in unit_dquat(), q in unit_dquat(), t in 0.0f64..0.9) {
        let total = p.angle_between(q);
        let h = 0.1;
        let step = p.slerp(q, t).angle_between(p.slerp(q, t + h));
        prop_assert!((step - h * total).abs() < 1e-9);
    }

    #[test]
    fn slerp_equals_the_power_form(p in unit_dquat(), q in unit_dquat(), t in 0.0f64..1.0) {
        let q = if p.dot(q) < 0.0 { -q } else { q };
        let power_form = p * (p.conjugate() * q).powf(t);
        prop_assert!(p.slerp(q, t).max_abs_diff(power_form) < 1e-12);
    }

    #[test]
    fn slerp_stays_unit_for_nearly_equal_and_nearly_opposite_inputs(
        p in unit_quat(), axis in unit_dvec3(), tiny in 0.0f64..1e-3, t in 0.0f32..1.0,
    ) {
        let nudge = Quat::from_axis_angle(axis.as_vec3(), tiny as f32);
        for q in [p * nudge, -(p * nudge)] {
            let s = p.slerp(q, t);
            prop_assert!(s.is_unit(1e-6));
            let expected = t as f64 * p.as_dquat().angle_between(q.as_dquat());
            prop_assert!((p.as_dquat().angle_between(s.as_dquat()) - expected).abs() < 1e-5);
        }
    }

    #[test]
    fn nlerp_follows_the_arc_and_is_unit(p in unit_dquat(), q in unit_dquat(), t in 0.0f64..1.0) {
        let n = p.nlerp(q, t);
        prop_assert!(n.is_unit(1e-14));
        let total = p.angle_between(q);
        prop_assert!((p.angle_between(n) + n.angle_between(q) - total).abs() < 1e-9);
    }

    #[test]
    fn fast_slerp_is_within_its_documented_bound(p in unit_quat(), q in unit_quat(), t in 0.0f32..1.0) {
        let exact = p.as_dquat().slerp(q.as_dquat(), t as f64);
        let fast = p.fast_slerp(q, t);
        prop_assert!(fast.is_unit(1e-6));
        prop_assert!(rotation_distance(fast.as_dquat(), exact) < 7.9e-4);
    }
}

/// The worst error of fast_slerp over a dense sweep of separations (0° to 180° of rotation)
/// and times: the figure quoted on `Quat::fast_slerp`.
#[test]
fn fast_slerp_error_bound() {
    let mut worst = (0.0f64, 0.0, 0.0);
    let axis = DVec3::new(1.0, -2.0, 0.5).normalize();
    let start = DQuat::from_axis_angle(DVec3::new(0.3, 0.1, -1.0), 0.4);
    for i in 0..=360 {
        let separation = std::f64::consts::PI * i as f64 / 360.0;
        let end = start * DQuat::from_axis_angle(axis, separation);
        for j in 0..=400 {
            let t = j as f64 / 400.0;
            let exact = start.slerp(end, t);
            let fast = start
                .as_quat()
                .fast_slerp(end.as_quat(), t as f32)
                .as_dquat();
            let error = rotation_distance(fast, exact);
            if error > worst.0 {
                worst = (error, separation.to_degrees(), t);
            }
        }
    }
    println!(
        "fast_slerp worst error {:.3e} rad at {:.1}° apart, t = {:.3}",
        worst.0, worst.1, worst.2
    );
    assert!(worst.0 < 7.9e-4, "worst {worst:?}");
    assert!(
        worst.0 > 7.0e-4,
        "the sweep should reach the known worst case, got {worst:?}"
    );
    // The error is a function of the separation: small for typical keyframe gaps.
    let end = start * DQuat::from_axis_angle(axis, 30f64.to_radians());
    for j in 0..=100 {
        let t = j as f64 / 100.0;
        let fast = start
            .as_quat()
            .fast_slerp(end.as_quat(), t as f32)
            .as_dquat();
        assert!(rotation_distance(fast, start.slerp(end, t)) < 3.5e-5);
    }
}

/// Keys on a wandering path, at the given times.
fn wandering_keys(times: &[f64]) -> Vec<DQuat> {
    times
        .iter()
        .map(|&t| {
            DQuat::from_axis_angle(
                DVec3::new(t.sin(), 1.0, t.cos()),
                0.8 * t + 0.3 * (2.0 * t).sin(),
            )
        })
        .collect()
}

#[test]
fn squad_with_shoemake_tangents_is_c1_for_even_keys() {
    let times = [0.0, 1.0, 2.0, 3.0, 4.0];
    let q = wandering_keys(&times);
    let s: Vec<DQuat> = (0..q.len())
        .map(|i| DQuat::squad_tangent(q[i.saturating_sub(1)], q[i], q[(i + 1).min(q.len() - 1)]))
        .collect();
    let curve = |t: f64| {
        let i = (t.floor() as usize).min(q.len() - 2);
        q[i].squad(q[i + 1], s[i], s[i + 1], t - i as f64)
    };
    for (key, &at_key) in q.iter().enumerate().take(q.len() - 1).skip(1) {
        let t = key as f64;
        assert!(
            rotation_distance(curve(t), at_key) < 1e-12,
            "passes through key {key}"
        );
        let before = angular_velocity(curve, t, -1.0, 1e-4);
        let after = angular_velocity(curve, t, 1.0, 1e-4);
        assert!(
            before.max_abs_diff(after) < 1e-5 * after.length().max(1.0),
            "key {key}: {before:?} vs {after:?}"
        );
    }
}

#[test]
fn squad_track_is_c1_for_uneven_keys_where_plain_shoemake_is_not() {
    let times = [0.0, 0.3, 1.3, 1.6, 3.0];
    let keys = wandering_keys(&times);
    let track = RotationTrack::new(
        times.iter().map(|&t| t as f32).collect(),
        keys.iter().map(|q| q.as_quat()),
        Interpolation::Squad,
    )
    .unwrap();
    let sampled = |t: f64| track.sample(t as f32).as_dquat();
    // Plain Shoemake control points on the same uneven keys, for contrast.
    let s: Vec<DQuat> = (0..keys.len())
        .map(|i| {
            DQuat::squad_tangent(
                keys[i.saturating_sub(1)],
                keys[i],
                keys[(i + 1).min(keys.len() - 1)],
            )
        })
        .collect();
    let shoemake = |t: f64| {
        let i = times
            .iter()
            .rposition(|&k| k <= t)
            .unwrap()
            .min(keys.len() - 2);
        let u = (t - times[i]) / (times[i + 1] - times[i]);
        keys[i].squad(keys[i + 1], s[i], s[i + 1], u)
    };
    for key in 1..keys.len() - 1 {
        let t = times[key];
        assert!(rotation_distance(sampled(t), keys[key]) < 1e-6);
        let h = 2e-3;
        let before = angular_velocity(sampled, t, -1.0, h);
        let after = angular_velocity(sampled, t, 1.0, h);
        let jump = before.max_abs_diff(after) / after.length();
        assert!(jump < 2e-2, "track, key {key}: {before:?} vs {after:?}");
        let before = angular_velocity(shoemake, t, -1.0, 1e-4);
        let after = angular_velocity(shoemake, t, 1.0, 1e-4);
        let jump = before.max_abs_diff(after) / after.length();
        assert!(
            jump > 0.2,
            "plain Shoemake should jump at uneven key {key}, got {jump}"
        );
    }
}

#[test]
fn track_squad_equals_shoemake_for_even_keys() {
    let times = [0.0, 0.5, 1.0, 1.5];
    let keys: Vec<Quat> = wandering_keys(&times).iter().map(|q| q.as_quat()).collect();
    let track = RotationTrack::new(
        times.iter().map(|&t| t as f32).collect(),
        keys.clone(),
        Interpolation::Squad,
    )
    .unwrap();
    let s: Vec<Quat> = (0..keys.len())
        .map(|i| {
            Quat::squad_tangent(
                keys[i.saturating_sub(1)],
                keys[i],
                keys[(i + 1).min(keys.len() - 1)],
            )
        })
        .collect();
    for step in 0..=30 {
        let t = step as f32 * 0.05;
        let i = ((t / 0.5) as usize).min(2);
        let u = (t - times[i] as f32) / 0.5;
        let expected = keys[i].squad(keys[i + 1], s[i], s[i + 1], u);
        assert!(
            rotation_distance(track.sample(t).as_dquat(), expected.as_dquat()) < 1e-5,
            "t = {t}"
        );
    }
}
