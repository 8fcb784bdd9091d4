//! Strategies and comparisons shared by the property tests.
#![allow(dead_code)]

use proptest::prelude::*;
use quat_anim::{DQuat, DVec3, Quat, Vec3};

/// Any quaternion with components in [-2, 2].
pub fn any_dquat() -> impl Strategy<Value = DQuat> {
    prop::array::uniform4(-2.0f64..2.0).prop_map(DQuat::from_array)
}

/// A unit quaternion, uniform enough over the 3-sphere for testing (normalised box samples).
pub fn unit_dquat() -> impl Strategy<Value = DQuat> {
    prop::array::uniform4(-1.0f64..1.0)
        .prop_filter("too short to normalise", |a| {
            a.iter().map(|v| v * v).sum::<f64>() > 1e-3
        })
        .prop_map(|a| DQuat::from_array(a).normalize())
}

/// A unit `f32` quaternion.
pub fn unit_quat() -> impl Strategy<Value = Quat> {
    unit_dquat().prop_map(|q| q.as_quat().normalize())
}

/// A vector with components in [-10, 10].
pub fn any_dvec3() -> impl Strategy<Value = DVec3> {
    prop::array::uniform3(-10.0f64..10.0).prop_map(DVec3::from_array)
}

/// An `f32` vector with components in [-10, 10].
pub fn any_vec3() -> impl Strategy<Value = Vec3> {
    any_dvec3().prop_map(|v| v.as_vec3())
}

/// A unit vector.
pub fn unit_dvec3() -> impl Strategy<Value = DVec3> {
    any_dvec3()
        .prop_filter("too short to normalise", |v| v.length() > 1e-2)
        .prop_map(|v| v.normalize())
}

/// The distance between two unit quaternions as rotations: the angle of p⁻¹q, in radians.
pub fn rotation_distance(p: DQuat, q: DQuat) -> f64 {
    p.angle_between(q)
}

/// The body-frame angular velocity of q(t) at t, from one side: `side` = +1 looks forward,
/// −1 backward. Richardson-extrapolated one-sided differences, so the error is O(h²).
pub fn angular_velocity(q: impl Fn(f64) -> DQuat, t: f64, side: f64, h: f64) -> DVec3 {
    let at = q(t);
    let diff = |step: f64| {
        let other = q(t + side * step);
        let r = at.conjugate() * other;
        let r = if r.w < 0.0 { -r } else { r };
        r.ln().vector() * (2.0 / (side * step))
    };
    diff(h) * 2.0 - diff(2.0 * h)
}

/// A parents array of up to `max - 1` joints, parents before children: joint j's parent is
/// any earlier joint, or (about one in four) none.
pub fn parents(max: usize) -> impl Strategy<Value = Vec<Option<usize>>> {
    prop::collection::vec(any::<prop::sample::Index>(), 1..max).prop_map(|seeds| {
        seeds
            .iter()
            .enumerate()
            .map(|(j, seed)| (j > 0 && seed.index(4) > 0).then(|| seed.index(j)))
            .collect()
    })
}

/// The property-test configuration: `cases` random cases, no regression files written.
pub fn config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        failure_persistence: None,
        ..ProptestConfig::with_cases(cases)
    }
}

/// Asserts `diff <= tolerance` for two values `a` and `b` (called `what`), printing both, the
/// difference, the tolerance and the optional context (`format!` arguments) when it fails:
/// the body of [`assert_rotation_eq!`] and [`assert_vec3_eq!`].
#[macro_export]
macro_rules! assert_close {
    ($what:literal, $diff:expr, $a:expr, $b:expr, $tolerance:expr $(, $($context:tt)+)?) => {{
        let (diff, tolerance) = ($diff, $tolerance);
        let context: Vec<String> = vec![$(format!("\n  at: {}", format_args!($($context)+)))?];
        assert!(
            diff <= tolerance,
            concat!($what, " differ by {:e} (tolerance {:e}):\n  left:  {:?}\n  right: {:?}{}"),
            diff,
            tolerance,
            $a,
            $b,
            context.concat(),
        );
    }};
}

/// Asserts that two rotations are within `tolerance` radians of each other (q and −q are the
/// same rotation), printing both, the angle between them and the tolerance when they are not.
#[macro_export]
macro_rules! assert_rotation_eq {
    ($a:expr, $b:expr, $tolerance:expr $(, $($context:tt)+)?) => {{
        let (a, b) = ($a, $b);
        $crate::assert_close!("rotations", a.angle_between(b), a, b, $tolerance $(, $($context)+)?);
    }};
}

/// Asserts that two vectors are within `tolerance` in every component, printing both and the
/// largest difference when they are not.
#[macro_export]
macro_rules! assert_vec3_eq {
    ($a:expr, $b:expr, $tolerance:expr $(, $($context:tt)+)?) => {{
        let (a, b) = ($a, $b);
        $crate::assert_close!("vectors", a.max_abs_diff(b), a, b, $tolerance $(, $($context)+)?);
    }};
}
