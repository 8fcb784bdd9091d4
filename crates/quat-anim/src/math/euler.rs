//! Euler angles in the six Tait–Bryan orders, intrinsic.

use super::quat::Quaternion;
use super::real::Real;
use super::vec3::Vector3;

/// The order in which three rotations about the coordinate axes compose, **intrinsic**: each
/// rotation is about the axis as already rotated by the ones before it.
///
/// `ZYX` is "about Z, then about the new Y, then about the new X", q = q_z · q_y · q_x, which
/// is exactly how a BVH channel list `Zrotation Yrotation Xrotation` composes. (Read right to
/// left, the same product is the extrinsic X-then-Y-then-Z about fixed axes.)
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum EulerOrder {
    /// q = q_x · q_y · q_z.
    #[default]
    XYZ,
    /// q = q_x · q_z · q_y.
    XZY,
    /// q = q_y · q_x · q_z.
    YXZ,
    /// q = q_y · q_z · q_x.
    YZX,
    /// q = q_z · q_x · q_y.
    ZXY,
    /// q = q_z · q_y · q_x (BVH's usual order, and yaw-pitch-roll).
    ZYX,
}

impl EulerOrder {
    /// Every order, for iterating.
    pub const ALL: [Self; 6] = [
        Self::XYZ,
        Self::XZY,
        Self::YXZ,
        Self::YZX,
        Self::ZXY,
        Self::ZYX,
    ];

    /// The axis indices (0 = x, 1 = y, 2 = z) in composition order, first (outermost) first.
    #[inline]
    #[must_use]
    pub const fn axes(self) -> [usize; 3] {
        match self {
            Self::XYZ => [0, 1, 2],
            Self::XZY => [0, 2, 1],
            Self::YXZ => [1, 0, 2],
            Self::YZX => [1, 2, 0],
            Self::ZXY => [2, 0, 1],
            Self::ZYX => [2, 1, 0],
        }
    }

    /// The order whose axes are `[first, second, third]` (indices 0 = x, 1 = y, 2 = z), or
    /// `None` unless they are a permutation of the three axes (e.g. a proper-Euler `ZXZ`).
    #[must_use]
    pub fn from_axes(axes: [usize; 3]) -> Option<Self> {
        Self::ALL.into_iter().find(|order| order.axes() == axes)
    }

    /// +1 for the cyclic orders (XYZ, YZX, ZXY), −1 for the others: the sign with which the
    /// middle angle's sine appears in the matrix.
    #[inline]
    const fn parity_is_even(self) -> bool {
        matches!(self, Self::XYZ | Self::YZX | Self::ZXY)
    }
}

/// The unit vector along axis index 0, 1 or 2.
#[inline]
fn axis<T: Real>(index: usize) -> Vector3<T> {
    match index {
        0 => Vector3::X,
        1 => Vector3::Y,
        _ => Vector3::Z,
    }
}

impl<T: Real> Quaternion<T> {
    /// The rotation `a` about the order's first axis, then `b` about the (new) second, then `c`
    /// about the (newer) third, all in radians: for `ZYX`, q = q_z(a) · q_y(b) · q_x(c).
    #[inline]
    #[must_use]
    pub fn from_euler(order: EulerOrder, a: T, b: T, c: T) -> Self {
        let [i, j, k] = order.axes();
        let elemental = |index: usize, angle: T| {
            let (s, c) = (angle * T::HALF).sin_cos();
            Self::from_scalar_vector(c, axis::<T>(index) * s)
        };
        elemental(i, a) * elemental(j, b) * elemental(k, c)
    }

    /// The angles `[a, b, c]` (radians) for which [`from_euler`](Self::from_euler) gives this
    /// unit quaternion's rotation: a and c in (−π, π], b in [−π/2, π/2].
    ///
    /// Always finite. At gimbal lock (b = ±π/2) only a ± c is determined; the split chosen is
    /// whatever the first angle reads from the matrix, and the third absorbs the rest. The
    /// third angle is read from the matrix *after* undoing the first (Mike Day's method), so
    /// the round trip reproduces the rotation at and near lock, where reading both outer
    /// angles from the nearly-zero entries would not.
    #[must_use]
    pub fn to_euler(self, order: EulerOrder) -> [T; 3] {
        let r = self.to_rotation_matrix().rows;
        let [i, j, k] = order.axes();
        let s = if order.parity_is_even() {
            T::ONE
        } else {
            -T::ONE
        };
        // R = R_i(a) R_j(b) R_k(c) has R[i][k] = s·sin b and R[i][i]² + R[i][j]² = cos² b.
        let cos_b = (r[i][i] * r[i][i] + r[i][j] * r[i][j]).sqrt();
        let b = (s * r[i][k]).atan2(cos_b);
        let a = (-s * r[j][k]).atan2(r[k][k]);
        // Row j of R_i(a)ᵀ R is row j of R_k(c) = cos a · R[j] + s · sin a · R[k].
        let (sa, ca) = a.sin_cos();
        let m_ji = ca * r[j][i] + s * sa * r[k][i];
        let m_jj = ca * r[j][j] + s * sa * r[k][j];
        let c = (s * m_ji).atan2(m_jj);
        [a, b, c]
    }
}

#[cfg(test)]
mod tests {
    use super::super::quat::Quat;
    use super::super::vec3::Vec3;
    use super::*;
    use core::f32::consts::FRAC_PI_2;

    #[test]
    fn zyx_is_z_then_new_y_then_new_x() {
        let q = Quat::from_euler(EulerOrder::ZYX, 0.3, -0.2, 0.9);
        let expected = Quat::from_axis_angle(Vec3::Z, 0.3)
            * Quat::from_axis_angle(Vec3::Y, -0.2)
            * Quat::from_axis_angle(Vec3::X, 0.9);
        assert!(q.max_abs_diff(expected) < 1e-7);
    }

    #[test]
    fn single_axis_angles_come_back() {
        for order in EulerOrder::ALL {
            let [i, j, k] = order.axes();
            let q = Quat::from_axis_angle(axis(i), 0.7);
            let e = q.to_euler(order);
            assert!((e[0] - 0.7).abs() < 1e-6 && e[1].abs() < 1e-6 && e[2].abs() < 1e-6);
            let q = Quat::from_axis_angle(axis(j), -0.4);
            assert!((q.to_euler(order)[1] + 0.4).abs() < 1e-6);
            let q = Quat::from_axis_angle(axis(k), 1.1);
            assert!((q.to_euler(order)[2] - 1.1).abs() < 1e-6);
        }
    }

    #[test]
    fn exact_gimbal_lock_round_trips() {
        for order in EulerOrder::ALL {
            for b in [FRAC_PI_2, -FRAC_PI_2] {
                let q = Quat::from_euler(order, 0.4, b, -1.3);
                let [a2, b2, c2] = q.to_euler(order);
                assert!([a2, b2, c2].iter().all(|v| v.is_finite()));
                let back = Quat::from_euler(order, a2, b2, c2);
                assert!(q.angle_between(back) < 1e-3, "{order:?} {b}");
            }
        }
    }

    #[test]
    fn from_axes_finds_tait_bryan_orders_only() {
        assert_eq!(EulerOrder::from_axes([2, 1, 0]), Some(EulerOrder::ZYX));
        assert_eq!(EulerOrder::from_axes([2, 0, 2]), None);
    }
}
