//! Interpolating rotations: lerp, nlerp, slerp, a fast slerp, and squad.
//!
//! Interpolation is the thesis's reason for quaternions: a keyframed skeleton is animated by
//! interpolating each joint's rotation between keys as time advances.

use super::quat::Quaternion;
use super::real::Real;
use super::vec3::Vector3;

/// Kapoulkine's fit ("Approximating slerp", 2015) of the time warp that makes nlerp move at
/// slerp's constant angular speed: t' = t + t(t − ½)(t − 1)·k(t, d), with d = |q₀·q₁|.
#[inline(always)]
fn fast_slerp_warp<T: Real>(t: T, d: T) -> T {
    let c = |v: f64| T::from_f64(v);
    let a = c(1.0904) + d * (c(-3.2452) + d * (c(3.55645) - d * c(1.43519)));
    let b = c(0.848013) + d * (c(-1.06021) + d * c(0.215638));
    let u = t - T::HALF;
    let k = a * u * u + b;
    t + t * u * (t - T::ONE) * k
}

impl<T: Real> Quaternion<T> {
    /// The raw linear interpolation (1 − t)·q₀ + t·q₁ in R⁴: exactly q₀ at t = 0 and q₁ at
    /// t = 1, neither normalised nor sign-folded. Between unit inputs its norm dips below 1;
    /// use [`nlerp`](Self::nlerp) or [`slerp`](Self::slerp) for rotations.
    #[inline]
    #[must_use]
    pub fn lerp(self, end: Self, t: T) -> Self {
        self * (T::ONE - t) + end * t
    }

    /// Normalised linear interpolation on the shortest path: normalise((1 − t)·q₀ ± t·q₁), the
    /// sign chosen so that q₀·(±q₁) ≥ 0. It follows slerp's great arc but not its constant
    /// speed (it is fastest mid-way); cheap, commutative-friendly for blending. Inputs unit.
    #[inline]
    #[must_use]
    pub fn nlerp(self, end: Self, t: T) -> Self {
        let weights = |_| (T::ONE - t, t);
        Self::from_array(T::blend_normalize(self.to_array(), end.to_array(), weights))
    }

    /// Spherical linear interpolation on the shortest path, at constant angular speed:
    ///
    /// slerp(q₀, q₁, t) = q₀ sin((1 − t)θ)/sin θ + q₁ sin(tθ)/sin θ,  cos θ = |q₀·q₁|,
    ///
    /// which equals q₀ (q₀⁻¹q₁)^t. Exactly q₀ at t = 0 and ±q₁ at t = 1. Nearly equal inputs
    /// (θ below about 5·10⁻⁴ rad for f32), where the quotient loses precision, fall back to the
    /// lerp, whose error there is below the type's precision; nearly opposite inputs in R⁴ are
    /// the same rotation and fold to that case. Inputs unit, t in [0, 1].
    #[inline]
    #[must_use]
    pub fn slerp(self, end: Self, t: T) -> Self {
        let mut d = self.dot(end);
        let end = if d < T::ZERO {
            d = -d;
            -end
        } else {
            end
        };
        if d > T::ONE - T::EPSILON {
            return self.lerp(end, t);
        }
        let theta = d.acos_unit();
        let sin_theta = theta.sin_quadrant();
        let s0 = ((T::ONE - t) * theta).sin_quadrant() / sin_theta;
        let s1 = (t * theta).sin_quadrant() / sin_theta;
        self * s0 + end * s1
    }

    /// A slerp without trigonometry, division by sin θ or branches on θ: [`nlerp`](Self::nlerp)
    /// at a corrected time t' = t + t(t − ½)(t − 1)·k(t, |q₀·q₁|) (Kapoulkine's fit), which
    /// moves at slerp's constant angular speed to within a small error. Shortest path; exactly
    /// q₀ at t = 0 and ±q₁ at t = 1 up to the final normalisation's rounding.
    ///
    /// Measured worst error against [`slerp`](Self::slerp), over all pairs of unit rotations
    /// (0° to 180° apart) and t in [0, 1]: 7.8·10⁻⁴ rad of rotation angle (the test
    /// `fast_slerp_error_bound` sweeps it), reached only near 180°; keys up to 30° apart stay
    /// within 3.3·10⁻⁵ rad and up to 120° within 7.3·10⁻⁵ rad.
    #[inline]
    #[must_use]
    pub fn fast_slerp(self, end: Self, t: T) -> Self {
        let weights = |d: T| {
            let t = fast_slerp_warp(t, d);
            (T::ONE - t, t)
        };
        Self::from_array(T::blend_normalize(self.to_array(), end.to_array(), weights))
    }

    /// Shoemake's spherical quadrangle interpolation from `self` = qᵢ to `end` = qᵢ₊₁ with
    /// inner control points `s0` = sᵢ and `s1` = sᵢ₊₁ (from [`squad_tangent`](Self::squad_tangent)):
    ///
    /// squad(qᵢ, qᵢ₊₁, sᵢ, sᵢ₊₁, t) = slerp(slerp(qᵢ, qᵢ₊₁, t), slerp(sᵢ, sᵢ₊₁, t), 2t(1 − t)).
    ///
    /// Through qᵢ at t = 0 and qᵢ₊₁ at t = 1; with Shoemake's control points the curve through
    /// a sequence of keys is C¹ (continuous angular velocity) when the keys are evenly spaced.
    #[inline]
    #[must_use]
    pub fn squad(self, end: Self, s0: Self, s1: Self, t: T) -> Self {
        let along = self.slerp(end, t);
        let inner = s0.slerp(s1, t);
        along.slerp(inner, T::TWO * t * (T::ONE - t))
    }

    /// Shoemake's inner control point for [`squad`](Self::squad) at key `cur` between `prev`
    /// and `next` (all unit):
    ///
    /// sᵢ = qᵢ exp(−(ln(qᵢ⁻¹qᵢ₊₁) + ln(qᵢ⁻¹qᵢ₋₁)) / 4),
    ///
    /// each logarithm taken on the short arc. For the first key pass `prev = cur`, for the last
    /// `next = cur`. Assumes evenly spaced keys; [`RotationTrack`](crate::RotationTrack) uses a
    /// time-weighted generalisation that equals this one when the spacing is even.
    #[inline]
    #[must_use]
    pub fn squad_tangent(prev: Self, cur: Self, next: Self) -> Self {
        squad_controls(prev, cur, next, T::ONE, T::ONE).1
    }
}

/// The vector part of ln(from⁻¹ · to) on the short arc: half the rotation vector, in `from`'s
/// frame, of the rotation from `from` to `to` (both unit).
#[inline]
pub(crate) fn log_between<T: Real>(from: Quaternion<T>, to: Quaternion<T>) -> Vector3<T> {
    let r = from.conjugate() * to;
    let r = if r.w < T::ZERO { -r } else { r };
    r.ln().vector()
}

/// The squad control points (incoming, outgoing) at key `cur`, for keys spaced `h_prev` before
/// and `h_next` after it.
///
/// Shoemake's single control point gives a curve whose velocity is continuous per unit of
/// *segment parameter*; with uneven key times that is a jump in real angular velocity. Here each
/// side gets its own point, chosen so that the body-frame velocity at `cur` is, from both
/// sides, V = (L₊ − L₋)/(h₋ + h₊) with L± = ln(qᵢ⁻¹qᵢ±₁):
///
/// outgoing = qᵢ exp((h₊V − L₊)/2), incoming = qᵢ exp((−h₋V − L₋)/2).
///
/// (d/dt of squad at t = 0 is L₊ + 2 ln(qᵢ⁻¹ outgoing), exactly.) With h₋ = h₊ both reduce to
/// Shoemake's sᵢ.
pub(crate) fn squad_controls<T: Real>(
    prev: Quaternion<T>,
    cur: Quaternion<T>,
    next: Quaternion<T>,
    h_prev: T,
    h_next: T,
) -> (Quaternion<T>, Quaternion<T>) {
    let l_next = log_between(cur, next);
    let l_prev = log_between(cur, prev);
    let velocity = (l_next - l_prev) / (h_prev + h_next);
    let pure = |v: Vector3<T>| Quaternion::from_scalar_vector(T::ZERO, v * T::HALF).exp();
    let outgoing = cur * pure(velocity * h_next - l_next);
    let incoming = cur * pure(-(velocity * h_prev) - l_prev);
    (incoming, outgoing)
}

#[cfg(test)]
mod tests {
    use super::super::quat::Quat;
    use super::super::vec3::Vec3;

    #[test]
    fn slerp_halfway_by_hand() {
        let q0 = Quat::IDENTITY;
        let q1 = Quat::from_axis_angle(Vec3::Z, core::f32::consts::FRAC_PI_2);
        let mid = q0.slerp(q1, 0.5);
        assert!(
            mid.max_abs_diff(Quat::from_axis_angle(Vec3::Z, core::f32::consts::FRAC_PI_4)) < 1e-6
        );
        assert_eq!(q0.slerp(q1, 0.0), q0);
        assert_eq!(q0.slerp(q1, 1.0), q1);
        assert_eq!(q0.slerp(-q1, 1.0), q1);
        assert_eq!(q0.lerp(q1, 0.0), q0);
        assert_eq!(q0.lerp(q1, 1.0), q1);
    }

    #[test]
    fn squad_passes_through_its_keys() {
        let q0 = Quat::from_axis_angle(Vec3::X, 0.3);
        let q1 = Quat::from_axis_angle(Vec3::Y, 1.0);
        let s0 = Quat::from_axis_angle(Vec3::Z, 0.2);
        let s1 = Quat::from_axis_angle(Vec3::Z, -0.2);
        assert_eq!(q0.squad(q1, s0, s1, 0.0), q0);
        assert!(q0.squad(q1, s0, s1, 1.0).max_abs_diff(q1) < 1e-7);
    }
}
