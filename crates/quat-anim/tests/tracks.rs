//! Keyframe tracks sample what the interpolation functions compute, however they are searched.

mod common;

use common::*;
use proptest::prelude::*;
use quat_anim::{
    Interpolation, Quat, RotationTrack, TrackCursor, Vec3, Vec3Interpolation, Vec3Track,
};

/// Strictly increasing times from positive gaps.
fn key_times() -> impl Strategy<Value = Vec<f32>> {
    prop::collection::vec(0.05f32..1.0, 1..12).prop_map(|gaps| {
        gaps.iter()
            .scan(0.0, |t, gap| {
                let now = *t;
                *t += gap;
                Some(now)
            })
            .collect()
    })
}

fn track_and_keys() -> impl Strategy<Value = (Vec<f32>, Vec<Quat>)> {
    key_times().prop_flat_map(|times| {
        let n = times.len();
        (Just(times), prop::collection::vec(unit_quat(), n))
    })
}

proptest! {
    #![proptest_config(config(500))]

    #[test]
    fn sample_between_keys_is_the_interpolation_of_those_keys(
        (times, keys) in track_and_keys(), probe in 0.0f32..1.0,
    ) {
        for mode in [Interpolation::Step, Interpolation::Nlerp, Interpolation::Slerp, Interpolation::FastSlerp] {
            let track = RotationTrack::new(times.clone(), keys.clone(), mode).unwrap();
            let stored = track.keys();
            let t = probe * (track.duration() + 0.5) - 0.25;
            let got = track.sample(t);
            let expected = match times.iter().rposition(|&k| k <= t) {
                None => stored[0],
                Some(i) if i + 1 == times.len() => stored[i],
                Some(i) => {
                    let u = (t - times[i]) / (times[i + 1] - times[i]);
                    let (a, b) = (stored[i], stored[i + 1]);
                    match mode {
                        Interpolation::Step => a,
                        Interpolation::Nlerp => a.nlerp(b, u),
                        Interpolation::Slerp => a.slerp(b, u),
                        _ => a.fast_slerp(b, u),
                    }
                }
            };
            prop_assert!(got.max_abs_diff(expected) < 1e-6, "{:?} at {}", mode, t);
        }
    }

    #[test]
    fn stored_keys_are_the_given_rotations_on_the_short_arc((times, keys) in track_and_keys()) {
        let track = RotationTrack::new(times.clone(), keys.clone(), Interpolation::Slerp).unwrap();
        for (i, (stored, given)) in track.keys().iter().zip(&keys).enumerate() {
            prop_assert!(stored.is_unit(1e-6));
            prop_assert!(stored.max_abs_diff(*given) < 1e-6 || stored.max_abs_diff(-*given) < 1e-6);
            prop_assert_eq!(track.sample(times[i]), *stored);
            if i > 0 {
                prop_assert!(track.keys()[i - 1].dot(*stored) >= 0.0);
            }
        }
    }

    #[test]
    fn every_mode_passes_through_its_keys((times, keys) in track_and_keys()) {
        for mode in Interpolation::ALL {
            let values = if mode == Interpolation::CubicSpline {
                keys.iter().flat_map(|&k| [Quat::ZERO, k, Quat::ZERO]).collect()
            } else {
                keys.clone()
            };
            let track = RotationTrack::new(times.clone(), values, mode).unwrap();
            for (i, &t) in times.iter().enumerate() {
                let got = track.sample(t);
                prop_assert!(got.is_unit(1e-5));
                prop_assert!(got.angle_between(keys[i]) < 1e-3, "{:?} key {}", mode, i);
            }
            // Between keys every mode stays a rotation.
            let mid = track.duration() * 0.37;
            prop_assert!(track.sample(mid).is_unit(1e-5), "{:?}", mode);
        }
    }

    #[test]
    fn cursor_sampling_equals_search_forward_backward_and_seeking(
        (times, keys) in track_and_keys(), seeks in prop::collection::vec(-0.5f32..12.0, 0..20),
    ) {
        let track = RotationTrack::new(times, keys, Interpolation::Squad).unwrap();
        let mut cursor = TrackCursor::default();
        let forward = (0..200).map(|i| i as f32 * track.duration() / 150.0);
        let backward = (0..200).rev().map(|i| i as f32 * track.duration() / 150.0);
        for t in forward.chain(backward).chain(seeks) {
            prop_assert_eq!(track.sample_with_cursor(t, &mut cursor), track.sample(t));
        }
    }

    #[test]
    fn with_interpolation_keeps_keys_and_changes_the_curve((times, keys) in track_and_keys()) {
        let slerp = RotationTrack::new(times.clone(), keys, Interpolation::Slerp).unwrap();
        for mode in Interpolation::ALL {
            let switched = slerp.with_interpolation(mode);
            prop_assert_eq!(switched.interpolation(), mode);
            prop_assert_eq!(switched.times(), slerp.times());
            for (a, b) in switched.keys().iter().zip(slerp.keys()) {
                prop_assert!(a.max_abs_diff(*b) < 1e-7);
            }
            let rebuilt = RotationTrack::new(switched.times().to_vec(), switched.to_values(), mode).unwrap();
            prop_assert!(rebuilt.sample(0.3).max_abs_diff(switched.sample(0.3)) < 1e-6);
        }
    }

    #[test]
    fn translation_tracks_interpolate_linearly(times in key_times(), probe in 0.0f32..1.0) {
        let values: Vec<Vec3> = times.iter().map(|&t| Vec3::new(t, t * t, -1.0)).collect();
        let track = Vec3Track::new(times.clone(), values.clone(), Vec3Interpolation::Linear).unwrap();
        let mut cursor = TrackCursor::default();
        let t = probe * track.duration();
        let got = track.sample(t);
        prop_assert_eq!(track.sample_with_cursor(t, &mut cursor), got);
        // Linear in t between keys: x equals t exactly-ish, z stays -1.
        prop_assert!((got.x - t).abs() < 1e-5);
        prop_assert_eq!(got.z, -1.0);
    }
}

#[test]
fn cubic_spline_rotation_follows_gltf_hermite() {
    // A rotation about Z whose angle is a Hermite curve: with zero tangents the curve is the
    // smoothstep 3u² − 2u³ between two keys, normalised. At u = ½ that is exactly halfway.
    let q0 = Quat::IDENTITY;
    let q1 = Quat::from_axis_angle(Vec3::Z, 1.0);
    let z = Quat::ZERO;
    let track = RotationTrack::new(
        vec![0.0, 2.0],
        vec![z, q0, z, z, q1, z],
        Interpolation::CubicSpline,
    )
    .unwrap();
    let mid = track.sample(1.0);
    assert!(mid.max_abs_diff(q0.nlerp(q1, 0.5)) < 1e-6);
    let quarter = track.sample(0.5);
    let u = 0.25f32;
    assert!(quarter.max_abs_diff(q0.nlerp(q1, 3.0 * u * u - 2.0 * u * u * u)) < 1e-6);
}
