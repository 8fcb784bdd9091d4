//! Unit quaternions as rotations, checked against independent formulas.

mod common;

use common::*;
use proptest::prelude::*;
use quat_anim::{DMat3, DQuat, DVec3, EulerOrder, Quat, Vec3};
use std::f64::consts::{FRAC_PI_2, PI};

/// The rotation matrix about one coordinate axis, written out independently of `Quat`.
fn elemental_matrix(axis: usize, angle: f64) -> DMat3 {
    let (s, c) = angle.sin_cos();
    DMat3::from_rows(match axis {
        0 => [[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]],
        1 => [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]],
        _ => [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]],
    })
}

/// h v h̄ with two Hamilton products: the definition that `rotate_vector` shortcuts.
fn sandwich(h: DQuat, v: DVec3) -> DVec3 {
    (h * DQuat::from_scalar_vector(0.0, v) * h.conjugate()).vector()
}

proptest! {
    #![proptest_config(config(2000))]

    #[test]
    fn rotate_vector_equals_sandwich_and_matrix(h in unit_dquat(), v in any_dvec3()) {
        let fast = h.rotate_vector(v);
        prop_assert!(fast.max_abs_diff(sandwich(h, v)) < 1e-12);
        prop_assert!(fast.max_abs_diff(h.to_rotation_matrix().mul_vec3(v)) < 1e-12);
        prop_assert!((fast.length() - v.length()).abs() < 1e-12);
    }

    #[test]
    fn rotation_matrix_is_orthogonal_with_determinant_one(h in unit_dquat()) {
        let r = h.to_rotation_matrix();
        prop_assert!((r * r.transpose()).max_abs_diff(&DMat3::IDENTITY) < 1e-14);
        prop_assert!(r.orthogonality_error() < 1e-14);
        prop_assert!((r.determinant() - 1.0).abs() < 1e-14);
    }

    #[test]
    fn matrix_of_product_is_product_of_matrices(p in unit_dquat(), q in unit_dquat()) {
        let lhs = (p * q).to_rotation_matrix();
        let rhs = p.to_rotation_matrix() * q.to_rotation_matrix();
        prop_assert!(lhs.max_abs_diff(&rhs) < 1e-14);
    }

    #[test]
    fn matrix_round_trip_gives_plus_or_minus_q(q in unit_dquat()) {
        let back = DQuat::from_rotation_matrix(&q.to_rotation_matrix());
        let q = if q.w < 0.0 { -q } else { q };
        prop_assert!(back.max_abs_diff(q) < 1e-14);
        prop_assert!(back.w >= 0.0);
    }

    #[test]
    fn from_rotation_matrix_repairs_a_drifted_matrix(q in unit_dquat(), noise in prop::array::uniform3(-1e-4f64..1e-4)) {
        let mut m = q.to_rotation_matrix();
        m.rows[0][1] += noise[0];
        m.rows[2][0] += noise[1];
        m.rows[1][1] += noise[2];
        let back = DQuat::from_rotation_matrix(&m);
        prop_assert!(back.is_unit(1e-14));
        prop_assert!(rotation_distance(back, q) < 1e-3);
    }

    #[test]
    fn gl_matrix_is_column_major_r(q in unit_dquat()) {
        let r = q.to_rotation_matrix().rows;
        let gl = q.to_gl_matrix();
        for i in 0..3 {
            for j in 0..3 {
                prop_assert_eq!(gl[4 * j + i], r[i][j]);
            }
            prop_assert_eq!(gl[4 * i + 3], 0.0);
            prop_assert_eq!(gl[12 + i], 0.0);
        }
        prop_assert_eq!(gl[15], 1.0);
    }

    #[test]
    fn axis_angle_round_trips(axis in unit_dvec3(), angle in 1e-3f64..PI) {
        let q = DQuat::from_axis_angle(axis * 3.0, angle);
        prop_assert!((q.w - (angle / 2.0).cos()).abs() < 1e-15);
        prop_assert!(q.vector().max_abs_diff(axis * (angle / 2.0).sin()) < 1e-15);
        let (axis2, angle2) = q.to_axis_angle();
        prop_assert!((angle2 - angle).abs() < 1e-12);
        prop_assert!(axis2.max_abs_diff(axis) < 1e-9);
        // −q is the same rotation and reports the same axis and angle.
        let (axis3, angle3) = (-q).to_axis_angle();
        prop_assert!((angle3 - angle).abs() < 1e-12 && axis3.max_abs_diff(axis) < 1e-9);
        let scaled = q.to_scaled_axis();
        prop_assert!(scaled.max_abs_diff(axis * angle) < 1e-9);
        prop_assert!(DQuat::from_scaled_axis(scaled).max_abs_diff(q) < 1e-12);
    }

    #[test]
    fn axis_angle_matches_the_elemental_matrices(axis in 0usize..3, angle in -PI..PI) {
        let unit = [DVec3::X, DVec3::Y, DVec3::Z][axis];
        let m = DQuat::from_axis_angle(unit, angle).to_rotation_matrix();
        prop_assert!(m.max_abs_diff(&elemental_matrix(axis, angle)) < 1e-15);
    }

    #[test]
    fn euler_composes_elemental_rotations_intrinsically(a in -PI..PI, b in -PI..PI, c in -PI..PI) {
        for order in EulerOrder::ALL {
            let [i, j, k] = order.axes();
            let expected = elemental_matrix(i, a) * elemental_matrix(j, b) * elemental_matrix(k, c);
            let q = DQuat::from_euler(order, a, b, c);
            prop_assert!(q.to_rotation_matrix().max_abs_diff(&expected) < 1e-14, "{:?}", order);
        }
    }

    #[test]
    fn euler_round_trips_in_all_orders(q in unit_dquat()) {
        for order in EulerOrder::ALL {
            let [a, b, c] = q.to_euler(order);
            prop_assert!(b.abs() <= FRAC_PI_2 && a.abs() <= PI && c.abs() <= PI);
            let back = DQuat::from_euler(order, a, b, c);
            prop_assert!(rotation_distance(back, q) < 1e-12, "{:?}", order);
        }
    }

    #[test]
    fn euler_round_trips_at_and_near_gimbal_lock(
        a in -PI..PI, c in -PI..PI, offset in -1e-3f64..1e-3, sign in prop::bool::ANY,
    ) {
        let b = if sign { FRAC_PI_2 } else { -FRAC_PI_2 } + offset;
        for order in EulerOrder::ALL {
            let q = DQuat::from_euler(order, a, b, c);
            let angles = q.to_euler(order);
            prop_assert!(angles.iter().all(|v| v.is_finite()));
            let back = DQuat::from_euler(order, angles[0], angles[1], angles[2]);
            prop_assert!(rotation_distance(back, q) < 1e-10, "{:?} {:?}", order, angles);
            // The f32 path too, to f32 precision.
            let qf = q.as_quat();
            let [fa, fb, fc] = qf.to_euler(order);
            let backf = Quat::from_euler(order, fa, fb, fc);
            prop_assert!(rotation_distance(backf.as_dquat(), q) < 2e-6, "f32 {:?}", order);
        }
    }

    #[test]
    fn exact_gimbal_lock_round_trips(a in -PI..PI, c in -PI..PI, sign in prop::bool::ANY) {
        let b = if sign { FRAC_PI_2 } else { -FRAC_PI_2 };
        for order in EulerOrder::ALL {
            let q = DQuat::from_euler(order, a, b, c);
            let [a2, b2, c2] = q.to_euler(order);
            prop_assert!(rotation_distance(DQuat::from_euler(order, a2, b2, c2), q) < 1e-7);
        }
    }

    #[test]
    fn rotation_arc_takes_from_to_to(from in unit_dvec3(), to in unit_dvec3(), scale in 0.1f64..10.0) {
        let q = DQuat::from_rotation_arc(from * scale, to);
        prop_assert!(q.is_unit(1e-14));
        prop_assert!(q.rotate_vector(from).max_abs_diff(to) < 1e-12);
        // Shortest: the angle is the angle between the directions, the axis perpendicular.
        let angle = from.dot(to).clamp(-1.0, 1.0).acos();
        prop_assert!((q.to_axis_angle().1 - angle).abs() < 1e-7);
    }

    #[test]
    fn rotation_arc_is_stable_near_0_and_180_degrees(from in unit_dvec3(), tiny in -1e-5f64..1e-5) {
        let perpendicular = from.any_orthonormal();
        let near_same = (from + perpendicular * tiny).normalize();
        let near_opposite = (-from + perpendicular * tiny).normalize();
        for to in [from, near_same, -from, near_opposite] {
            let q = DQuat::from_rotation_arc(from, to);
            prop_assert!(q.is_unit(1e-14));
            prop_assert!(q.rotate_vector(from).max_abs_diff(to) < 1e-10, "{:?}", to);
            let (f, t) = (from.as_vec3(), to.as_vec3());
            let qf = Quat::from_rotation_arc(f, t);
            prop_assert!(qf.is_unit(1e-6));
            prop_assert!(qf.rotate_vector(f).max_abs_diff(t) < 1e-5, "f32 {:?}", to);
        }
    }

    #[test]
    fn angle_between_is_the_rotation_angle_of_the_difference(p in unit_dquat(), q in unit_dquat()) {
        let expected = (p.conjugate() * q).to_axis_angle().1;
        prop_assert!((p.angle_between(q) - expected).abs() < 1e-9);
        prop_assert!((p.angle_between(-q) - expected).abs() < 1e-9);
        prop_assert!(p.angle_between(p) == 0.0);
    }

    #[test]
    fn swing_twist_recomposes_and_splits_by_axis(q in unit_dquat(), axis in unit_dvec3()) {
        let (swing, twist) = q.swing_twist(axis);
        prop_assert!((swing * twist).max_abs_diff(q) < 1e-12);
        // The twist rotates about the axis; the swing's axis is perpendicular to it.
        prop_assert!(twist.vector().cross(axis).length() < 1e-12);
        prop_assert!(swing.vector().dot(axis).abs() < 1e-12);
    }

    #[test]
    fn exp_and_ln_are_inverse(h in any_dquat()) {
        prop_assume!(h.norm() > 1e-3 && h.vector().length() > 1e-6);
        prop_assert!(h.ln().exp().max_abs_diff(h) < 1e-10);
    }

    #[test]
    fn powf_scales_the_angle(axis in unit_dvec3(), angle in 0.0f64..PI, t in -2.0f64..2.0) {
        let q = DQuat::from_axis_angle(axis, angle);
        let expected = DQuat::from_axis_angle(axis, angle * t);
        prop_assert!(q.powf(t).max_abs_diff(expected) < 1e-12);
    }
}

#[test]
fn rotate_vector_in_f32_matches_f64() {
    let q = Quat::from_axis_angle(Vec3::new(1.0, -2.0, 0.5), 2.0);
    let v = Vec3::new(3.0, 4.0, -5.0);
    let exact = q.as_dquat().rotate_vector(v.as_dvec3());
    assert!(q.rotate_vector(v).as_dvec3().max_abs_diff(exact) < 1e-5);
}
