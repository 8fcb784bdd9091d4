//! Thousands of random cases checked against nalgebra, an independent implementation.

mod common;

use common::*;
use nalgebra as na;
use proptest::prelude::*;
use quat_anim::{DMat3, DQuat, DVec3, EulerOrder};

fn to_na(q: DQuat) -> na::Quaternion<f64> {
    na::Quaternion::new(q.w, q.x, q.y, q.z)
}

fn to_na_unit(q: DQuat) -> na::UnitQuaternion<f64> {
    na::UnitQuaternion::from_quaternion(to_na(q))
}

fn from_na(q: na::Quaternion<f64>) -> DQuat {
    DQuat::new(q.w, q.i, q.j, q.k)
}

fn vec_to_na(v: DVec3) -> na::Vector3<f64> {
    na::Vector3::new(v.x, v.y, v.z)
}

fn mat_from_na(m: &na::Matrix3<f64>) -> DMat3 {
    DMat3::from_rows(std::array::from_fn(|i| std::array::from_fn(|j| m[(i, j)])))
}

proptest! {
    #![proptest_config(config(3000))]

    #[test]
    fn hamilton_product(p in any_dquat(), q in any_dquat()) {
        prop_assert!((p * q).max_abs_diff(from_na(to_na(p) * to_na(q))) < 1e-12);
    }

    #[test]
    fn conjugate_norm_inverse(h in any_dquat()) {
        prop_assume!(h.norm() > 1e-3);
        let n = to_na(h);
        prop_assert!(h.conjugate().max_abs_diff(from_na(n.conjugate())) == 0.0);
        prop_assert!((h.norm() - n.norm()).abs() < 1e-14);
        prop_assert!(h.inverse().max_abs_diff(from_na(n.try_inverse().unwrap())) < 1e-10);
    }

    #[test]
    fn rotation_matrix_and_rotating_vectors(q in unit_dquat(), v in any_dvec3()) {
        let n = to_na_unit(q);
        let m = mat_from_na(n.to_rotation_matrix().matrix());
        prop_assert!(q.to_rotation_matrix().max_abs_diff(&m) < 1e-14);
        let rotated = n * vec_to_na(v);
        prop_assert!(q.rotate_vector(v).max_abs_diff(DVec3::new(rotated.x, rotated.y, rotated.z)) < 1e-12);
    }

    #[test]
    fn from_rotation_matrix(q in unit_dquat()) {
        let n = to_na_unit(q);
        let ours = DQuat::from_rotation_matrix(&q.to_rotation_matrix());
        let theirs = na::UnitQuaternion::from_rotation_matrix(&n.to_rotation_matrix());
        prop_assert!(rotation_distance(ours, from_na(*theirs.quaternion())) < 1e-7);
    }

    #[test]
    fn axis_angle(axis in unit_dvec3(), angle in -6.0f64..6.0) {
        let ours = DQuat::from_axis_angle(axis, angle);
        let theirs = na::UnitQuaternion::from_axis_angle(&na::Unit::new_normalize(vec_to_na(axis)), angle);
        prop_assert!(ours.max_abs_diff(from_na(*theirs.quaternion())) < 1e-14);
        let (our_axis, our_angle) = ours.to_axis_angle();
        prop_assume!(our_angle > 1e-6);
        let (their_axis, their_angle) = theirs.axis_angle().unwrap();
        prop_assert!((our_angle - their_angle).abs() < 1e-9);
        prop_assert!(our_axis.max_abs_diff(DVec3::new(their_axis.x, their_axis.y, their_axis.z)) < 1e-7);
    }

    #[test]
    fn zyx_euler_is_nalgebras_yaw_pitch_roll(yaw in -3.1f64..3.1, pitch in -1.5f64..1.5, roll in -3.1f64..3.1) {
        let ours = DQuat::from_euler(EulerOrder::ZYX, yaw, pitch, roll);
        let theirs = na::UnitQuaternion::from_euler_angles(roll, pitch, yaw);
        prop_assert!(rotation_distance(ours, from_na(*theirs.quaternion())) < 1e-12);
        let [a, b, c] = ours.to_euler(EulerOrder::ZYX);
        let (r, p, y) = theirs.euler_angles();
        prop_assert!((a - y).abs() < 1e-9 && (b - p).abs() < 1e-9 && (c - r).abs() < 1e-9);
    }

    #[test]
    fn slerp(p in unit_dquat(), q in unit_dquat(), t in 0.0f64..1.0) {
        prop_assume!(p.dot(q).abs() < 1.0 - 1e-9);
        let theirs = to_na_unit(p).slerp(&to_na_unit(q), t);
        prop_assert!(rotation_distance(p.slerp(q, t), from_na(*theirs.quaternion())) < 1e-9);
        // The f32 type against the same oracle, to f32 precision.
        let ours = p.as_quat().slerp(q.as_quat(), t as f32).as_dquat();
        prop_assert!(rotation_distance(ours, from_na(*theirs.quaternion())) < 1e-5);
    }

    #[test]
    fn exp_ln_powf(h in any_dquat(), q in unit_dquat(), t in -2.0f64..2.0) {
        prop_assume!(h.norm() > 1e-3 && h.vector().length() > 1e-6);
        prop_assert!(h.exp().max_abs_diff(from_na(to_na(h).exp())) < 1e-10 * h.exp().norm().max(1.0));
        prop_assert!(h.ln().max_abs_diff(from_na(to_na(h).ln())) < 1e-10);
        prop_assume!(q.vector().length() > 1e-6);
        // nalgebra powers the rotation angle in [0, π]: the quaternion with w ≥ 0.
        let q = if q.w < 0.0 { -q } else { q };
        let theirs = to_na_unit(q).powf(t);
        prop_assert!(rotation_distance(q.powf(t), from_na(*theirs.quaternion())) < 1e-9);
    }

    #[test]
    fn rotation_arc(from in unit_dvec3(), to in unit_dvec3()) {
        prop_assume!(from.dot(to) > -0.999);
        let ours = DQuat::from_rotation_arc(from, to);
        let theirs = na::UnitQuaternion::rotation_between(&vec_to_na(from), &vec_to_na(to)).unwrap();
        prop_assert!(rotation_distance(ours, from_na(*theirs.quaternion())) < 1e-9);
    }
}
