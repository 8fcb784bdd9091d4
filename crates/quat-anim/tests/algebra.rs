//! The algebra of quaternions, checked on random inputs against independent formulas.

mod common;

use common::*;
use proptest::prelude::*;
use quat_anim::{DQuat, DVec3, Quat};

proptest! {
    #![proptest_config(config(2000))]

    #[test]
    fn component_product_equals_scalar_vector_product(p in any_dquat(), q in any_dquat()) {
        prop_assert!((p * q).max_abs_diff(p.mul_scalar_vector_form(q)) < 1e-12);
    }

    #[test]
    fn product_is_associative(p in any_dquat(), q in any_dquat(), r in any_dquat()) {
        prop_assert!(((p * q) * r).max_abs_diff(p * (q * r)) < 1e-11);
    }

    #[test]
    fn norm_is_multiplicative(p in any_dquat(), q in any_dquat()) {
        prop_assert!(((p * q).norm() - p.norm() * q.norm()).abs() < 1e-12);
    }

    #[test]
    fn h_times_conjugate_is_norm_squared(h in any_dquat()) {
        let product = h * h.conjugate();
        prop_assert!(product.max_abs_diff(DQuat::new(h.norm_squared(), 0.0, 0.0, 0.0)) < 1e-13);
        let other_way = h.conjugate() * h;
        prop_assert!(other_way.max_abs_diff(product) < 1e-13);
    }

    #[test]
    fn commutator_is_twice_the_cross_product(p in any_dquat(), q in any_dquat()) {
        // pq − qp = (0, 2 v_p × v_q): the product commutes only for parallel vector parts.
        let commutator = p * q - q * p;
        let expected = DQuat::from_scalar_vector(0.0, p.vector().cross(q.vector()) * 2.0);
        prop_assert!(commutator.max_abs_diff(expected) < 1e-12);
    }

    #[test]
    fn inverse_is_two_sided(h in any_dquat()) {
        prop_assume!(h.norm_squared() > 1e-3);
        let inv = h.try_inverse().unwrap();
        prop_assert!((h * inv).max_abs_diff(DQuat::IDENTITY) < 1e-10);
        prop_assert!((inv * h).max_abs_diff(DQuat::IDENTITY) < 1e-10);
        prop_assert!(inv.max_abs_diff(h.inverse()) == 0.0);
    }

    #[test]
    fn normalise_gives_unit_norm_and_keeps_direction(h in any_dquat()) {
        prop_assume!(h.norm_squared() > 1e-6);
        let n = h.normalize();
        prop_assert!((n.norm() - 1.0).abs() < 1e-14);
        prop_assert!(n.is_unit(1e-12));
        prop_assert!((n * h.norm()).max_abs_diff(h) < 1e-12);
    }

    #[test]
    fn conjugate_reverses_products(p in any_dquat(), q in any_dquat()) {
        prop_assert!((p * q).conjugate().max_abs_diff(q.conjugate() * p.conjugate()) < 1e-12);
    }

    #[test]
    fn arithmetic_is_componentwise(p in any_dquat(), q in any_dquat(), s in -3.0f64..3.0) {
        let (a, b) = (p.to_array(), q.to_array());
        let sum = p + q;
        let diff = p - q;
        let scaled = s * p;
        for i in 0..4 {
            prop_assert_eq!(sum.to_array()[i], a[i] + b[i]);
            prop_assert_eq!(diff.to_array()[i], a[i] - b[i]);
            prop_assert_eq!(scaled.to_array()[i], s * a[i]);
            prop_assert_eq!((-p).to_array()[i], -a[i]);
        }
        prop_assert_eq!(p * s, s * p);
        prop_assert_eq!(p.dot(q), a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>());
    }

    #[test]
    fn scalar_vector_form_round_trips(w in -2.0f64..2.0, v in any_dvec3()) {
        let h = DQuat::from_scalar_vector(w, v);
        prop_assert_eq!(h.scalar(), w);
        prop_assert_eq!(h.vector(), v);
        prop_assert_eq!(DQuat::from_array(h.to_array()), h);
    }

    #[test]
    fn f32_and_f64_agree_to_f32_precision(p in unit_dquat(), q in unit_dquat(), v in any_dvec3(), t in 0.0f64..1.0) {
        let (pf, qf, vf, tf) = (p.as_quat(), q.as_quat(), v.as_vec3(), t as f32);
        prop_assert!((pf * qf).as_dquat().max_abs_diff(p * q) < 1e-6);
        prop_assert!(pf.rotate_vector(vf).as_dvec3().max_abs_diff(p.rotate_vector(v)) < 1e-5);
        prop_assert!(pf.slerp(qf, tf).as_dquat().max_abs_diff(p.slerp(q, t)) < 2e-6);
        prop_assert!(pf.nlerp(qf, tf).as_dquat().max_abs_diff(p.nlerp(q, t)) < 1e-6);
        prop_assert!(pf.to_rotation_matrix().as_dmat3_diff(&p.to_rotation_matrix()) < 1e-6);
        let back = Quat::from_rotation_matrix(&pf.to_rotation_matrix()).as_dquat();
        prop_assert!(rotation_distance(back, p) < 1e-5);
        let (axis, angle) = pf.to_axis_angle();
        let (daxis, dangle) = p.to_axis_angle();
        prop_assert!((angle as f64 - dangle).abs() < 1e-5);
        prop_assume!(dangle > 1e-2);
        prop_assert!(axis.as_dvec3().max_abs_diff(daxis) < 1e-4);
    }
}

/// Compares an `f32` matrix with an `f64` one.
trait AsDMat3Diff {
    fn as_dmat3_diff(&self, other: &quat_anim::DMat3) -> f64;
}

impl AsDMat3Diff for quat_anim::Mat3 {
    fn as_dmat3_diff(&self, other: &quat_anim::DMat3) -> f64 {
        let mut worst = 0.0f64;
        for i in 0..3 {
            for j in 0..3 {
                worst = worst.max((self.rows[i][j] as f64 - other.rows[i][j]).abs());
            }
        }
        worst
    }
}

#[test]
fn a_non_commuting_pair() {
    let i = DQuat::new(0.0, 1.0, 0.0, 0.0);
    let j = DQuat::new(0.0, 0.0, 1.0, 0.0);
    assert_ne!(i * j, j * i);
    assert_eq!(i * j, -(j * i));
    // As rotations: 90° about X then 90° about Y differs from the other order.
    let rx = DQuat::from_axis_angle(DVec3::X, std::f64::consts::FRAC_PI_2);
    let ry = DQuat::from_axis_angle(DVec3::Y, std::f64::consts::FRAC_PI_2);
    // Y first takes Z to X, which X keeps; X first takes Z to −Y, which Y keeps.
    assert!((rx * ry).rotate_vector(DVec3::Z).max_abs_diff(DVec3::X) < 1e-15);
    assert!((ry * rx).rotate_vector(DVec3::Z).max_abs_diff(-DVec3::Y) < 1e-15);
}
