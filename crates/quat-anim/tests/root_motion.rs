//! Root motion: steady motion worked by hand (a straight line, a quarter circle), against a
//! numerical integration in f64, composed over stretches (loop wraps and reverse playback
//! come out of that); extraction from a synthetic hips track walking a circle with sway
//! and pelvis swing: the motion found is the circle's, and root motion plus the pose in
//! place gives back the hips at every key.

mod common;

use common::config;
use proptest::prelude::*;
use quat_anim::root_motion::{RootDelta, RootMotion, yaw_of};
use quat_anim::{Interpolation, Quat, RotationTrack, Vec3, Vec3Interpolation, Vec3Track};
use std::f32::consts::{FRAC_PI_2, PI};

fn near(a: Vec3, b: Vec3, eps: f32) -> bool {
    (a - b).length() <= eps
}

#[test]
fn straight_and_quarter_circle_motions_by_hand() {
    let straight = RootMotion::uniform(Vec3::new(1.0, 0.3, 0.0), 0.0, 1.0);
    assert!(near(straight.velocity, Vec3::X, 1e-6));
    let d = straight.delta(0.25);
    assert!(near(d.translation, Vec3::new(0.25, 0.0, 0.0), 1e-6));
    assert_eq!(d.yaw, 0.0);
    // A quarter turn to the left (counter-clockwise from above, +X towards −Z) on a circle of
    // radius 1 in 1 s: from the origin to (1, 0, −1), at speed π/2.
    let arc = RootMotion::uniform(Vec3::new(1.0, 0.0, -1.0), FRAC_PI_2, 1.0);
    assert!(
        near(arc.velocity, Vec3::new(FRAC_PI_2, 0.0, 0.0), 1e-5),
        "{:?}",
        arc.velocity
    );
    assert!((arc.turn_rate - FRAC_PI_2).abs() < 1e-6);
    let half = arc.delta(0.5);
    let s = (PI / 4.0).sin();
    assert!(
        near(half.translation, Vec3::new(s, 0.0, -(1.0 - s)), 1e-5),
        "{half:?}"
    );
    assert!((half.yaw - PI / 4.0).abs() < 1e-6);
    // The root's heading after the quarter: +X turned to −Z.
    let facing = arc.delta(1.0).rotation().rotate_vector(Vec3::X);
    assert!(near(facing, Vec3::new(0.0, 0.0, -1.0), 1e-5));
    assert_eq!(RootMotion::uniform(Vec3::X, 1.0, 0.0), RootMotion::NONE);
    assert_eq!(arc.delta(f32::NAN), RootDelta::ZERO);
}

#[test]
fn slow_turns_keep_their_precision() {
    // Turn rates whose angle over the stretch lies just above the series' range, where
    // 1 − cos ωτ in f32 cancels; against the closed form in f64. The first is the case a
    // property test found (a stretch and its reverse missed the start by 1.9e-4 m).
    for (vx, vz, omega, tau) in [
        (2.721_099f32, 0.0f32, -0.000_925_411_35f32, 1.732_900_3f32),
        (3.0, 1.0, 0.002, 1.5),
        (-1.5, 0.5, 0.004, -2.0),
    ] {
        let motion = RootMotion {
            start: Vec3::ZERO,
            velocity: Vec3::new(vx, 0.0, vz),
            turn_rate: omega,
        };
        let (w, t) = (f64::from(omega), f64::from(tau));
        let (s, c) = ((w * t).sin() / w, (1.0 - (w * t).cos()) / w);
        let (x, z) = (
            f64::from(vx) * s + f64::from(vz) * c,
            -f64::from(vx) * c + f64::from(vz) * s,
        );
        let d = motion.delta(tau);
        assert!(
            (f64::from(d.translation.x) - x).abs() < 2e-6
                && (f64::from(d.translation.z) - z).abs() < 2e-6,
            "{d:?} against ({x}, {z})"
        );
        let back = d.then(motion.delta(-tau));
        assert!(near(back.translation, Vec3::ZERO, 1e-5), "{back:?}");
    }
}

proptest! {
    #![proptest_config(config(300))]

    #[test]
    fn a_delta_is_the_integral_of_the_turning_velocity(
        vx in -3.0f32..3.0, vz in -1.0f32..1.0, omega in -3.0f32..3.0, tau in -2.0f32..2.0,
    ) {
        let motion = RootMotion { start: Vec3::ZERO, velocity: Vec3::new(vx, 0.0, vz), turn_rate: omega };
        // Midpoint rule in f64: the heading at s is ω s; velocity turned by it.
        let steps = 4000;
        let h = f64::from(tau) / steps as f64;
        let (mut x, mut z) = (0.0f64, 0.0f64);
        for i in 0..steps {
            let a = f64::from(omega) * (i as f64 + 0.5) * h;
            let (s, c) = a.sin_cos();
            x += (c * f64::from(vx) + s * f64::from(vz)) * h;
            z += (-s * f64::from(vx) + c * f64::from(vz)) * h;
        }
        let d = motion.delta(tau);
        prop_assert!((f64::from(d.translation.x) - x).abs() < 1e-4 && (f64::from(d.translation.z) - z).abs() < 1e-4,
            "{d:?} against ({x}, {z})");
        prop_assert!((d.yaw - omega * tau).abs() < 1e-5);
    }

    #[test]
    fn stretches_compose_so_wraps_and_reverse_play_are_exact(
        vx in -3.0f32..3.0, vz in -1.0f32..1.0, omega in -3.0f32..3.0,
        a in -2.0f32..2.0, b in -2.0f32..2.0,
    ) {
        let motion = RootMotion { start: Vec3::ZERO, velocity: Vec3::new(vx, 0.0, vz), turn_rate: omega };
        let whole = motion.delta(a + b);
        let parts = motion.delta(a).then(motion.delta(b));
        prop_assert!(near(whole.translation, parts.translation, 1e-4), "{whole:?} against {parts:?}");
        prop_assert!((whole.yaw - parts.yaw).abs() < 1e-5);
        let back = motion.delta(a).then(motion.delta(-a));
        prop_assert!(near(back.translation, Vec3::ZERO, 1e-4) && back.yaw.abs() < 1e-5);
        // A uniform motion built from a stretch's delta reproduces it.
        prop_assume!(a.abs() > 0.05);
        let d = motion.delta(a);
        let rebuilt = RootMotion::uniform(d.translation, d.yaw, a.abs());
        let again = rebuilt.delta(a.abs());
        prop_assert!(near(again.translation, d.translation, 1e-3), "{again:?} against {d:?}");
    }
}

/// A hips track walking a circle at `speed` (turning `turn` radians in `duration`), with a
/// sideways sway, a forward surge, a bob and a pelvis yaw swing and roll, keyed `keys` times.
fn circling_hips(speed: f32, turn: f32, duration: f32, keys: usize) -> (Vec3Track, RotationTrack) {
    let times: Vec<f32> = (0..=keys)
        .map(|i| duration * i as f32 / keys as f32)
        .collect();
    let omega = turn / duration;
    let start = Vec3::new(0.3, 0.0, -0.2);
    let heading = |t: f32| Quat::from_axis_angle(Vec3::Y, omega * t);
    let centre_path = |t: f32| {
        // On the circle from `start`, heading +X at t = 0, turning at ω.
        let a = omega * t;
        if turn == 0.0 {
            start + Vec3::new(speed * t, 0.0, 0.0)
        } else {
            let r = speed / omega;
            start + Vec3::new(r * a.sin(), 0.0, -r * (1.0 - a.cos()))
        }
    };
    let w = |t: f32| 2.0 * PI * t / duration;
    let translations: Vec<Vec3> = times
        .iter()
        .map(|&t| {
            let wobble = Vec3::new(
                0.03 * (2.0 * w(t)).sin(),
                0.95 + 0.02 * (2.0 * w(t)).cos(),
                0.04 * w(t).sin(),
            );
            centre_path(t) + heading(t).rotate_vector(wobble)
        })
        .collect();
    let rotations: Vec<Quat> = times
        .iter()
        .map(|&t| {
            heading(t)
                * Quat::from_axis_angle(Vec3::Y, 0.1 * w(t).cos())
                * Quat::from_axis_angle(Vec3::X, 0.05 * w(t).sin())
        })
        .collect();
    (
        Vec3Track::new(times.clone(), translations, Vec3Interpolation::Linear).unwrap(),
        RotationTrack::new(times, rotations, Interpolation::Slerp).unwrap(),
    )
}

#[test]
fn extraction_finds_the_circles_motion_and_the_pose_in_place_gives_the_hips_back() {
    for (speed, turn) in [
        (1.2f32, 0.0f32),
        (1.0, FRAC_PI_2),
        (0.8, -1.0),
        (1.0, 1.5 * PI),
    ] {
        let duration = 1.0;
        let (translation, rotation) = circling_hips(speed, turn, duration, 64);
        let (motion, in_place) =
            RootMotion::extract(Some(&translation), &rotation, duration).unwrap();
        // The steady motion: `speed` along the circle, turning at `turn`
        // per duration (a turn past a half-turn included).
        assert!(
            (motion.turn_rate - turn).abs() < 1e-4,
            "{turn}: {}",
            motion.turn_rate
        );
        assert!(
            (motion.speed() - speed).abs() < 2e-3,
            "{turn}: speed {}",
            motion.speed()
        );
        assert!(
            motion.velocity.z.abs() < 2e-3 && motion.velocity.y == 0.0,
            "{:?}",
            motion.velocity
        );
        // Root plus in place is the authored hips, key by key.
        let in_t = in_place.translation.as_ref().unwrap();
        for (k, &t) in translation.times().iter().enumerate() {
            let heading = Quat::from_axis_angle(Vec3::Y, motion.yaw(t));
            let world = motion.position(t) + heading.rotate_vector(in_t.values()[k]);
            assert!(
                near(world, translation.values()[k], 1e-4),
                "{turn}, key {k}"
            );
            let q = heading * in_place.rotation.keys()[k];
            assert!(
                q.dot(rotation.keys()[k]).abs() > 1.0 - 1e-6,
                "{turn}, key {k}"
            );
        }
        // In place, the hips stay over the root: only the sway and surge remain, the same at
        // both ends of the loop.
        for v in in_t.values() {
            assert!(v.x.abs() < 0.035 && v.z.abs() < 0.045, "{turn}: {v:?}");
        }
        assert!(near(in_t.values()[0], *in_t.values().last().unwrap(), 1e-4));
        let yaw_swing = in_place
            .rotation
            .keys()
            .iter()
            .map(|&q| yaw_of(q).abs())
            .fold(0.0, f32::max);
        assert!(
            yaw_swing < 0.11,
            "{turn}: the pelvis swing left in place is {yaw_swing}"
        );
    }
}

#[test]
fn hips_without_a_translation_track_turn_in_place() {
    let (_, rotation) = circling_hips(0.0, PI, 2.0, 32);
    let (motion, in_place) = RootMotion::extract(None, &rotation, 2.0).unwrap();
    assert!(motion.speed() < 1e-6);
    assert!((motion.turn_rate - PI / 2.0).abs() < 1e-4);
    assert!(in_place.translation.is_none());
}

#[test]
fn weighted_deltas_blend_translation_and_turn() {
    let walk = RootDelta {
        translation: Vec3::new(0.016, 0.0, 0.0),
        yaw: 0.0,
    };
    let run = RootDelta {
        translation: Vec3::new(0.047, 0.0, 0.002),
        yaw: 0.01,
    };
    let blend = RootDelta::weighted_sum([(walk, 0.25), (run, 0.75)]);
    assert!(near(
        blend.translation,
        Vec3::new(0.25 * 0.016 + 0.75 * 0.047, 0.0, 0.0015),
        1e-7
    ));
    assert!((blend.yaw - 0.0075).abs() < 1e-7);
}
