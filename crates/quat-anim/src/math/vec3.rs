//! `Vector3<T>`: the 3-vectors that quaternions rotate and that form their vector part.

use super::real::Real;
use core::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub, SubAssign};

/// A 3-vector `(x, y, z)`: the vector part v of a quaternion (w, v), a rotation axis, or a point.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[repr(C)]
pub struct Vector3<T> {
    /// The x component.
    pub x: T,
    /// The y component.
    pub y: T,
    /// The z component.
    pub z: T,
}

/// A 3-vector of `f32`.
pub type Vec3 = Vector3<f32>;
/// A 3-vector of `f64`.
pub type DVec3 = Vector3<f64>;

impl<T: Real> Vector3<T> {
    /// (0, 0, 0).
    pub const ZERO: Self = Self::new(T::ZERO, T::ZERO, T::ZERO);
    /// (1, 1, 1).
    pub const ONE: Self = Self::new(T::ONE, T::ONE, T::ONE);
    /// The unit x axis (1, 0, 0).
    pub const X: Self = Self::new(T::ONE, T::ZERO, T::ZERO);
    /// The unit y axis (0, 1, 0).
    pub const Y: Self = Self::new(T::ZERO, T::ONE, T::ZERO);
    /// The unit z axis (0, 0, 1).
    pub const Z: Self = Self::new(T::ZERO, T::ZERO, T::ONE);

    /// Creates `(x, y, z)`.
    #[inline]
    #[must_use]
    pub const fn new(x: T, y: T, z: T) -> Self {
        Self { x, y, z }
    }

    /// Creates `(v, v, v)`.
    #[inline]
    #[must_use]
    pub const fn splat(v: T) -> Self {
        Self::new(v, v, v)
    }

    /// Creates a vector from `[x, y, z]`.
    #[inline]
    #[must_use]
    pub const fn from_array(a: [T; 3]) -> Self {
        Self::new(a[0], a[1], a[2])
    }

    /// Returns `[x, y, z]`.
    #[inline]
    #[must_use]
    pub const fn to_array(self) -> [T; 3] {
        [self.x, self.y, self.z]
    }

    /// The dot product `x₁x₂ + y₁y₂ + z₁z₂`.
    #[inline]
    #[must_use]
    pub fn dot(self, rhs: Self) -> T {
        self.x * rhs.x + self.y * rhs.y + self.z * rhs.z
    }

    /// The cross product `(y₁z₂ − z₁y₂, z₁x₂ − x₁z₂, x₁y₂ − y₁x₂)`; right-handed, so X × Y = Z.
    #[inline]
    #[must_use]
    pub fn cross(self, rhs: Self) -> Self {
        Self::new(
            self.y * rhs.z - self.z * rhs.y,
            self.z * rhs.x - self.x * rhs.z,
            self.x * rhs.y - self.y * rhs.x,
        )
    }

    /// The squared Euclidean length `x² + y² + z²`.
    #[inline]
    #[must_use]
    pub fn length_squared(self) -> T {
        self.dot(self)
    }

    /// The Euclidean length `√(x² + y² + z²)`.
    #[inline]
    #[must_use]
    pub fn length(self) -> T {
        self.length_squared().sqrt()
    }

    /// The distance `|self − rhs|`.
    #[inline]
    #[must_use]
    pub fn distance(self, rhs: Self) -> T {
        (self - rhs).length()
    }

    /// `self / |self|`. A zero vector gives non-finite components; use
    /// [`try_normalize`](Self::try_normalize) when the length may be zero.
    #[inline]
    #[must_use]
    pub fn normalize(self) -> Self {
        self * (T::ONE / self.length())
    }

    /// `self / |self|`, or `None` when the length is zero, subnormal or not finite.
    #[inline]
    #[must_use]
    pub fn try_normalize(self) -> Option<Self> {
        let length_squared = self.length_squared();
        (length_squared >= T::MIN_POSITIVE && length_squared.is_finite())
            .then(|| self * (T::ONE / length_squared.sqrt()))
    }

    /// The linear interpolation `self + (rhs − self)·t`, exactly `self` at t = 0 and `rhs` at
    /// t = 1; `t` outside [0, 1] extrapolates.
    #[inline]
    #[must_use]
    pub fn lerp(self, rhs: Self, t: T) -> Self {
        self * (T::ONE - t) + rhs * t
    }

    /// Some unit vector perpendicular to `self` (which must be non-zero; it need not be unit).
    /// Branches on the smallest component so the result is well conditioned for every input.
    #[inline]
    #[must_use]
    pub fn any_orthonormal(self) -> Self {
        let (ax, ay, az) = (self.x.abs(), self.y.abs(), self.z.abs());
        let other = if ax <= ay && ax <= az {
            Self::X
        } else if ay <= az {
            Self::Y
        } else {
            Self::Z
        };
        self.cross(other).normalize()
    }

    /// Whether every component is finite.
    #[inline]
    #[must_use]
    pub fn is_finite(self) -> bool {
        self.x.is_finite() && self.y.is_finite() && self.z.is_finite()
    }

    /// The largest absolute component difference `max |aᵢ − bᵢ|`.
    #[inline]
    #[must_use]
    pub fn max_abs_diff(self, rhs: Self) -> T {
        let d = self - rhs;
        d.x.abs().max(d.y.abs()).max(d.z.abs())
    }

    /// Converts the components to `f64`.
    #[inline]
    #[must_use]
    pub fn as_dvec3(self) -> DVec3 {
        DVec3::new(self.x.to_f64(), self.y.to_f64(), self.z.to_f64())
    }

    /// Converts the components to `f32`, rounding to nearest.
    #[inline]
    #[must_use]
    pub fn as_vec3(self) -> Vec3 {
        Vec3::new(self.x.to_f32(), self.y.to_f32(), self.z.to_f32())
    }
}

impl<T: Real> Add for Vector3<T> {
    type Output = Self;
    #[inline]
    fn add(self, rhs: Self) -> Self {
        Self::new(self.x + rhs.x, self.y + rhs.y, self.z + rhs.z)
    }
}

impl<T: Real> Sub for Vector3<T> {
    type Output = Self;
    #[inline]
    fn sub(self, rhs: Self) -> Self {
        Self::new(self.x - rhs.x, self.y - rhs.y, self.z - rhs.z)
    }
}

impl<T: Real> Neg for Vector3<T> {
    type Output = Self;
    #[inline]
    fn neg(self) -> Self {
        Self::new(-self.x, -self.y, -self.z)
    }
}

impl<T: Real> Mul<T> for Vector3<T> {
    type Output = Self;
    #[inline]
    fn mul(self, s: T) -> Self {
        Self::new(self.x * s, self.y * s, self.z * s)
    }
}

impl<T: Real> Div<T> for Vector3<T> {
    type Output = Self;
    #[inline]
    fn div(self, s: T) -> Self {
        Self::new(self.x / s, self.y / s, self.z / s)
    }
}

impl<T: Real> AddAssign for Vector3<T> {
    #[inline]
    fn add_assign(&mut self, rhs: Self) {
        *self = *self + rhs;
    }
}

impl<T: Real> SubAssign for Vector3<T> {
    #[inline]
    fn sub_assign(&mut self, rhs: Self) {
        *self = *self - rhs;
    }
}

impl<T: Real> MulAssign<T> for Vector3<T> {
    #[inline]
    fn mul_assign(&mut self, s: T) {
        *self = *self * s;
    }
}

macro_rules! impl_scalar_mul_vec3 {
    ($t:ty) => {
        impl Mul<Vector3<$t>> for $t {
            type Output = Vector3<$t>;
            #[inline]
            fn mul(self, v: Vector3<$t>) -> Vector3<$t> {
                v * self
            }
        }
    };
}
impl_scalar_mul_vec3!(f32);
impl_scalar_mul_vec3!(f64);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cross_is_right_handed() {
        assert_eq!(Vec3::X.cross(Vec3::Y), Vec3::Z);
        assert_eq!(Vec3::Y.cross(Vec3::Z), Vec3::X);
        assert_eq!(Vec3::Z.cross(Vec3::X), Vec3::Y);
    }

    #[test]
    fn try_normalize_refuses_zero_and_non_finite() {
        assert_eq!(Vec3::ZERO.try_normalize(), None);
        assert_eq!(Vec3::new(f32::NAN, 0.0, 0.0).try_normalize(), None);
        assert_eq!(
            Vec3::new(0.0, 3.0, 4.0).try_normalize(),
            Some(Vec3::new(0.0, 0.6, 0.8))
        );
    }

    #[test]
    fn any_orthonormal_is_perpendicular_and_unit() {
        for v in [
            Vec3::X,
            Vec3::new(1.0, 1e-9, -3.0),
            Vec3::new(-2.0, 5.0, 0.1),
        ] {
            let o = v.any_orthonormal();
            assert!(o.dot(v).abs() < 1e-6 * v.length());
            assert!((o.length() - 1.0).abs() < 1e-6);
        }
    }
}
