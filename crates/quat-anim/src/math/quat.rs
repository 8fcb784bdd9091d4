//! `Quaternion<T>`: h = w + xi + yj + zk and its algebra.
//!
//! The thesis defines a quaternion three equivalent ways, and this type serves all three:
//! as an extension of the complex numbers, h = w + xi + yj + zk with i² = j² = k² = ijk = −1;
//! as a vector `[w, x, y, z]` in R⁴ ([`from_array`](Quaternion::from_array)); and as a
//! scalar-vector pair (w, v) ([`from_scalar_vector`](Quaternion::from_scalar_vector)).
//! Rotations, Euler angles, exp/log and interpolation live in their own modules.

use super::real::Real;
use super::vec3::Vector3;
use core::ops::{Add, AddAssign, Mul, MulAssign, Neg, Sub, SubAssign};

/// A quaternion h = w + xi + yj + zk, stored `[w, x, y, z]` in that order (`#[repr(C)]`).
///
/// Use [`Quat`] (`f32`) or [`DQuat`] (`f64`); both have this one API. A unit quaternion
/// (|h| = 1) is a rotation, and most rotation methods document that they expect one.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[repr(C)]
pub struct Quaternion<T> {
    /// The scalar (real) part.
    pub w: T,
    /// The coefficient of i.
    pub x: T,
    /// The coefficient of j.
    pub y: T,
    /// The coefficient of k.
    pub z: T,
}

/// A quaternion of `f32`: the runtime type of animation.
pub type Quat = Quaternion<f32>;
/// A quaternion of `f64`: for offline work and as a precise reference.
pub type DQuat = Quaternion<f64>;

impl<T: Real> Default for Quaternion<T> {
    /// The identity rotation, as in glam and Bevy.
    #[inline]
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl<T: Real> Quaternion<T> {
    /// The multiplicative identity 1 + 0i + 0j + 0k: no rotation.
    pub const IDENTITY: Self = Self::new(T::ONE, T::ZERO, T::ZERO, T::ZERO);
    /// The additive identity 0.
    pub const ZERO: Self = Self::new(T::ZERO, T::ZERO, T::ZERO, T::ZERO);

    /// Creates h = w + xi + yj + zk.
    #[inline]
    #[must_use]
    pub const fn new(w: T, x: T, y: T, z: T) -> Self {
        Self { w, x, y, z }
    }

    /// Creates a quaternion from the vector `[w, x, y, z]` in R⁴.
    #[inline]
    #[must_use]
    pub const fn from_array(a: [T; 4]) -> Self {
        Self::new(a[0], a[1], a[2], a[3])
    }

    /// Returns the vector `[w, x, y, z]` in R⁴.
    #[inline]
    #[must_use]
    pub const fn to_array(self) -> [T; 4] {
        [self.w, self.x, self.y, self.z]
    }

    /// Creates the quaternion (w, v) from its scalar part w and vector part v = (x, y, z).
    #[inline]
    #[must_use]
    pub const fn from_scalar_vector(w: T, v: Vector3<T>) -> Self {
        Self::new(w, v.x, v.y, v.z)
    }

    /// The scalar part w.
    #[inline]
    #[must_use]
    pub const fn scalar(self) -> T {
        self.w
    }

    /// The vector part v = (x, y, z).
    #[inline]
    #[must_use]
    pub const fn vector(self) -> Vector3<T> {
        Vector3::new(self.x, self.y, self.z)
    }

    /// The conjugate h̄ = w − xi − yj − zk = (w, −v). For a unit quaternion it is the inverse
    /// rotation.
    #[inline]
    #[must_use]
    pub fn conjugate(self) -> Self {
        Self::new(self.w, -self.x, -self.y, -self.z)
    }

    /// The R⁴ dot product h₁·h₂ = w₁w₂ + x₁x₂ + y₁y₂ + z₁z₂: for unit quaternions the cosine
    /// of half the angle between the rotations (up to sign).
    #[inline]
    #[must_use]
    pub fn dot(self, rhs: Self) -> T {
        self.w * rhs.w + self.x * rhs.x + self.y * rhs.y + self.z * rhs.z
    }

    /// The squared norm |h|² = h h̄ = w² + x² + y² + z².
    #[inline]
    #[must_use]
    pub fn norm_squared(self) -> T {
        self.dot(self)
    }

    /// The norm |h| = √(w² + x² + y² + z²).
    #[inline]
    #[must_use]
    pub fn norm(self) -> T {
        self.norm_squared().sqrt()
    }

    /// The unit quaternion h / |h|. A zero quaternion gives non-finite components: use
    /// [`try_normalize`](Self::try_normalize) when it may be zero. This is the whole of the
    /// repair a drifted rotation needs (compare [`Matrix3::orthonormalize`](crate::Matrix3::orthonormalize)).
    #[inline]
    #[must_use]
    pub fn normalize(self) -> Self {
        self * (T::ONE / self.norm())
    }

    /// h / |h|, or `None` when |h|² is zero, subnormal or not finite.
    #[inline]
    #[must_use]
    pub fn try_normalize(self) -> Option<Self> {
        let n2 = self.norm_squared();
        (n2 >= T::MIN_POSITIVE && n2.is_finite()).then(|| self * (T::ONE / n2.sqrt()))
    }

    /// The multiplicative inverse h⁻¹ = h̄ / |h|², so that h h⁻¹ = h⁻¹ h = 1. For a unit
    /// quaternion this is the conjugate. A zero quaternion gives non-finite components: use
    /// [`try_inverse`](Self::try_inverse) when it may be zero.
    #[inline]
    #[must_use]
    pub fn inverse(self) -> Self {
        self.conjugate() * (T::ONE / self.norm_squared())
    }

    /// h̄ / |h|², or `None` when |h|² is zero, subnormal or not finite.
    #[inline]
    #[must_use]
    pub fn try_inverse(self) -> Option<Self> {
        let n2 = self.norm_squared();
        (n2 >= T::MIN_POSITIVE && n2.is_finite()).then(|| self.conjugate() * (T::ONE / n2))
    }

    /// The Hamilton product written in scalar-vector form:
    /// (w₁, v₁)(w₂, v₂) = (w₁w₂ − v₁·v₂, w₁v₂ + w₂v₁ + v₁ × v₂).
    ///
    /// It equals `self * rhs` (the component form); it is here because it is the form that
    /// shows why the product does not commute: only the cross product changes sign when the
    /// factors swap.
    #[inline]
    #[must_use]
    pub fn mul_scalar_vector_form(self, rhs: Self) -> Self {
        let (w1, v1) = (self.w, self.vector());
        let (w2, v2) = (rhs.w, rhs.vector());
        Self::from_scalar_vector(w1 * w2 - v1.dot(v2), v2 * w1 + v1 * w2 + v1.cross(v2))
    }

    /// Whether every component is finite.
    #[inline]
    #[must_use]
    pub fn is_finite(self) -> bool {
        self.w.is_finite() && self.x.is_finite() && self.y.is_finite() && self.z.is_finite()
    }

    /// The largest absolute component difference `max |aᵢ − bᵢ|` (no sign folding: q and −q
    /// differ by up to 2 here although they are the same rotation).
    #[inline]
    #[must_use]
    pub fn max_abs_diff(self, rhs: Self) -> T {
        let d = self - rhs;
        d.w.abs().max(d.x.abs()).max(d.y.abs()).max(d.z.abs())
    }

    /// Converts the components to `f64`.
    #[inline]
    #[must_use]
    pub fn as_dquat(self) -> DQuat {
        DQuat::new(
            self.w.to_f64(),
            self.x.to_f64(),
            self.y.to_f64(),
            self.z.to_f64(),
        )
    }

    /// Converts the components to `f32`, rounding to nearest.
    #[inline]
    #[must_use]
    pub fn as_quat(self) -> Quat {
        Quat::new(
            self.w.to_f32(),
            self.x.to_f32(),
            self.y.to_f32(),
            self.z.to_f32(),
        )
    }
}

impl<T: Real> Add for Quaternion<T> {
    type Output = Self;
    /// Component-wise sum h₁ + h₂ = (w₁ + w₂) + (x₁ + x₂)i + (y₁ + y₂)j + (z₁ + z₂)k.
    #[inline]
    fn add(self, rhs: Self) -> Self {
        Self::new(
            self.w + rhs.w,
            self.x + rhs.x,
            self.y + rhs.y,
            self.z + rhs.z,
        )
    }
}

impl<T: Real> Sub for Quaternion<T> {
    type Output = Self;
    /// Component-wise difference h₁ − h₂.
    #[inline]
    fn sub(self, rhs: Self) -> Self {
        Self::new(
            self.w - rhs.w,
            self.x - rhs.x,
            self.y - rhs.y,
            self.z - rhs.z,
        )
    }
}

impl<T: Real> Neg for Quaternion<T> {
    type Output = Self;
    /// −h: the same rotation as h (the double cover), the opposite point of R⁴.
    #[inline]
    fn neg(self) -> Self {
        Self::new(-self.w, -self.x, -self.y, -self.z)
    }
}

impl<T: Real> Mul<T> for Quaternion<T> {
    type Output = Self;
    /// Scaling s·h = sw + sxi + syj + szk.
    #[inline]
    fn mul(self, s: T) -> Self {
        Self::new(self.w * s, self.x * s, self.y * s, self.z * s)
    }
}

impl<T: Real> Mul for Quaternion<T> {
    type Output = Self;
    /// The Hamilton product, component form (from i² = j² = k² = ijk = −1):
    ///
    /// ```text
    /// h₁h₂ = (w₁w₂ − x₁x₂ − y₁y₂ − z₁z₂)
    ///      + (w₁x₂ + x₁w₂ + y₁z₂ − z₁y₂) i
    ///      + (w₁y₂ − x₁z₂ + y₁w₂ + z₁x₂) j
    ///      + (w₁z₂ + x₁y₂ − y₁x₂ + z₁w₂) k
    /// ```
    ///
    /// Not commutative. As rotations, `p * q` applies q first, then p.
    #[inline]
    fn mul(self, rhs: Self) -> Self {
        Self::from_array(T::hamilton(self.to_array(), rhs.to_array()))
    }
}

impl<T: Real> AddAssign for Quaternion<T> {
    #[inline]
    fn add_assign(&mut self, rhs: Self) {
        *self = *self + rhs;
    }
}

impl<T: Real> SubAssign for Quaternion<T> {
    #[inline]
    fn sub_assign(&mut self, rhs: Self) {
        *self = *self - rhs;
    }
}

impl<T: Real> MulAssign for Quaternion<T> {
    /// `h = h * rhs` (rhs on the right: as a rotation, applied before h).
    #[inline]
    fn mul_assign(&mut self, rhs: Self) {
        *self = *self * rhs;
    }
}

impl<T: Real> MulAssign<T> for Quaternion<T> {
    #[inline]
    fn mul_assign(&mut self, s: T) {
        *self = *self * s;
    }
}

macro_rules! impl_scalar_mul_quat {
    ($t:ty) => {
        impl Mul<Quaternion<$t>> for $t {
            type Output = Quaternion<$t>;
            /// Scaling s·h; real scalars commute with every quaternion.
            #[inline]
            fn mul(self, h: Quaternion<$t>) -> Quaternion<$t> {
                h * self
            }
        }
    };
}
impl_scalar_mul_quat!(f32);
impl_scalar_mul_quat!(f64);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unit_imaginaries_multiply_as_hamilton_wrote() {
        let one = Quat::IDENTITY;
        let i = Quat::new(0.0, 1.0, 0.0, 0.0);
        let j = Quat::new(0.0, 0.0, 1.0, 0.0);
        let k = Quat::new(0.0, 0.0, 0.0, 1.0);
        assert_eq!(i * i, -one);
        assert_eq!(j * j, -one);
        assert_eq!(k * k, -one);
        assert_eq!(i * j * k, -one);
        assert_eq!(i * j, k);
        assert_eq!(j * i, -k);
        assert_eq!(j * k, i);
        assert_eq!(k * i, j);
    }

    #[test]
    fn a_product_worked_by_hand() {
        // (1 + 2i + 3j + 4k)(5 + 6i + 7j + 8k) = −60 + 12i + 30j + 24k.
        let p = Quat::new(1.0, 2.0, 3.0, 4.0);
        let q = Quat::new(5.0, 6.0, 7.0, 8.0);
        assert_eq!(p * q, Quat::new(-60.0, 12.0, 30.0, 24.0));
        assert_eq!(p.mul_scalar_vector_form(q), p * q);
        // Swapping the factors flips only v₁ × v₂ = (−4, 8, −4).
        assert_eq!(q * p, Quat::new(-60.0, 20.0, 14.0, 32.0));
    }

    #[test]
    fn norm_conjugate_and_inverse() {
        let h = Quat::new(1.0, 2.0, 2.0, 4.0);
        assert_eq!(h.norm(), 5.0);
        assert_eq!(h.conjugate(), Quat::new(1.0, -2.0, -2.0, -4.0));
        assert_eq!(h * h.conjugate(), Quat::new(25.0, 0.0, 0.0, 0.0));
        assert!((h * h.inverse()).max_abs_diff(Quat::IDENTITY) < 1e-7);
        assert_eq!(Quat::ZERO.try_inverse(), None);
        assert_eq!(Quat::ZERO.try_normalize(), None);
        assert_eq!(
            Quat::new(f32::INFINITY, 0.0, 0.0, 0.0).try_normalize(),
            None
        );
        assert_eq!(2.0 * h, h * 2.0);
        assert_eq!(h + h - h, h);
        let mut m = h;
        m *= Quat::IDENTITY;
        m += h;
        m -= h;
        m *= 0.5;
        assert_eq!(m, h * 0.5);
    }
}
