//! The quaternion exponential and logarithm, powers, and the swing-twist split.

use super::quat::Quaternion;
use super::real::Real;
use super::vec3::Vector3;

/// sin(x)/x, accurate at and near 0 where the quotient is 0/0.
#[inline]
fn sinc<T: Real>(x: T) -> T {
    if x.abs() < T::EPSILON.sqrt() {
        T::ONE - x * x / T::from_f64(6.0)
    } else {
        x.sin() / x
    }
}

impl<T: Real> Quaternion<T> {
    /// The exponential e^h = e^w (cos |v|, v̂ sin |v|) of h = (w, v). For a pure quaternion
    /// (0, v̂ θ/2) it is the rotation by θ about v̂; exp and [`ln`](Self::ln) are the bridge
    /// between rotations and the vector space where they can be averaged and differentiated.
    #[inline]
    #[must_use]
    pub fn exp(self) -> Self {
        let v = self.vector();
        let theta = v.length();
        let scale = self.w.exp();
        Self::from_scalar_vector(scale * theta.cos(), v * (scale * sinc(theta)))
    }

    /// The logarithm ln h = (ln |h|, v̂ atan2(|v|, w)), the inverse of [`exp`](Self::exp) with
    /// the angle in [0, π]. For a unit quaternion the scalar part is 0 and the vector part is
    /// v̂ θ/2 (half the rotation vector). A negative real h (v = 0, w < 0) has no unique
    /// logarithm: the x axis is chosen, giving (ln |w|, π, 0, 0). Zero gives w = −∞.
    #[inline]
    #[must_use]
    pub fn ln(self) -> Self {
        let v = self.vector();
        let s = v.length();
        let norm = self.norm();
        let log_norm = norm.ln();
        if s > T::ZERO {
            Self::from_scalar_vector(log_norm, v * (s.atan2(self.w) / s))
        } else if self.w < T::ZERO {
            Self::new(log_norm, T::PI, T::ZERO, T::ZERO)
        } else {
            Self::new(log_norm, T::ZERO, T::ZERO, T::ZERO)
        }
    }

    /// The power h^t = exp(t · ln h), with the principal logarithm. For a unit h = (cos θ/2,
    /// v̂ sin θ/2) with θ in [0, 2π] it is the rotation by tθ about v̂; h and −h are the same
    /// rotation but have different powers, so fold to w ≥ 0 first for the shorter way round
    /// (as slerp = q₀(q₀⁻¹q₁)^t does).
    #[inline]
    #[must_use]
    pub fn powf(self, t: T) -> Self {
        (self.ln() * t).exp()
    }

    /// Splits this unit quaternion into a swing and a twist about `axis`, with h = swing · twist:
    /// the twist is the part of the rotation about `axis` (its vector part is v projected on
    /// the axis, renormalised), the swing the rest, whose axis is perpendicular to `axis`.
    ///
    /// Used to limit a joint's twist (a forearm's roll) separately from its swing. A zero axis
    /// gives (h, identity); a pure 180° swing (no component about the axis) gives an identity
    /// twist. The twist has w ≥ 0.
    #[must_use]
    pub fn swing_twist(self, axis: Vector3<T>) -> (Self, Self) {
        let Some(axis) = axis.try_normalize() else {
            return (self, Self::IDENTITY);
        };
        let projected = axis * self.vector().dot(axis);
        let twist = Self::from_scalar_vector(self.w, projected)
            .try_normalize()
            .unwrap_or(Self::IDENTITY);
        // The sign with w ≥ 0 keeps the twist angle in [−π, π].
        let twist = if twist.w < T::ZERO { -twist } else { twist };
        (self * twist.conjugate(), twist)
    }
}

#[cfg(test)]
mod tests {
    use super::super::quat::Quat;
    use super::super::vec3::Vec3;

    #[test]
    fn exp_of_half_rotation_vector_is_the_rotation() {
        let q = Quat::new(0.0, 0.0, 0.0, core::f32::consts::FRAC_PI_4).exp();
        assert!(
            q.max_abs_diff(Quat::from_axis_angle(Vec3::Z, core::f32::consts::FRAC_PI_2)) < 1e-7
        );
        assert_eq!(Quat::ZERO.exp(), Quat::IDENTITY);
        assert_eq!(Quat::IDENTITY.ln(), Quat::ZERO);
        assert_eq!(Quat::new(-2.0, 0.0, 0.0, 0.0).ln().x, core::f32::consts::PI);
    }

    #[test]
    fn ln_and_exp_of_general_quaternions_invert() {
        let h = Quat::new(1.5, -0.3, 2.0, 0.7);
        assert!(h.ln().exp().max_abs_diff(h) < 1e-5);
        assert!(h.powf(2.0).max_abs_diff(h * h) < 1e-4);
        assert!(h.powf(0.0).max_abs_diff(Quat::IDENTITY) < 1e-7);
    }

    #[test]
    fn swing_twist_edge_cases() {
        let q = Quat::from_axis_angle(Vec3::X, core::f32::consts::PI);
        let (swing, twist) = q.swing_twist(Vec3::Y);
        assert_eq!(twist, Quat::IDENTITY);
        assert!(swing.max_abs_diff(q) < 1e-7);
        assert_eq!(q.swing_twist(Vec3::ZERO), (q, Quat::IDENTITY));
        let twist_only = Quat::from_axis_angle(Vec3::Y, 0.8);
        let (swing, twist) = twist_only.swing_twist(Vec3::Y * 2.0);
        assert!(swing.max_abs_diff(Quat::IDENTITY) < 1e-7);
        assert!(twist.max_abs_diff(twist_only) < 1e-7);
    }
}
