//! The scalar types the math is generic over: `f32` and `f64`, and nothing else.

use core::fmt::{Debug, Display};
use core::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

mod sealed {
    /// What only this crate implements and calls: the f32 and f64 kernels behind the
    /// quaternion operations (SSE2 where there is one). Not part of the public API: in a
    /// private module, the trait cannot be named, imported or implemented outside the crate.
    pub trait Sealed: Sized {
        /// `acos(x)` for `x` in [0, 1], as used by slerp on the shortest arc. For `f32` a
        /// 7th-degree minimax polynomial times `sqrt(1 - x)` (DirectXMath's `XMScalarACos`, error
        /// below 1e-6 rad) so that slerp needs no libm call; for `f64` the exact `acos`.
        fn acos_unit(self) -> Self;
        /// The Hamilton product of two quaternions given as `[w, x, y, z]`; see `Quaternion`'s
        /// `Mul`. For `f32` on x86-64 it runs on SSE2 (four lanes, sign flips by XOR), otherwise
        /// it is the 16-multiplication component form.
        fn hamilton(l: [Self; 4], r: [Self; 4]) -> [Self; 4];
        /// normalise(a·wa ± b·wb) for quaternions given as `[w, x, y, z]`, with the sign of
        /// a·b (the short arc): the body of nlerp and fast slerp. `weights` maps |a·b| to
        /// `(wa, wb)`. SSE2 for `f32` on x86-64; a zero sum gives non-finite components.
        fn blend_normalize(
            a: [Self; 4],
            b: [Self; 4],
            weights: impl Fn(Self) -> (Self, Self),
        ) -> [Self; 4];
        /// `sin(x)` for `x` in [0, π/2], as used by slerp. For `f32` an 11th-degree minimax
        /// polynomial (DirectXMath's `XMScalarSin`, error below 2e-7); for `f64` the exact `sin`.
        fn sin_quadrant(self) -> Self;
    }
}

pub(crate) use sealed::Sealed as Kernels;

/// A floating-point scalar: implemented for `f32` and `f64` only (sealed), so that every type
/// of this crate exists in exactly those two precisions and both share one implementation.
pub trait Real:
    sealed::Sealed
    + Copy
    + Default
    + Debug
    + Display
    + PartialEq
    + PartialOrd
    + Send
    + Sync
    + 'static
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
    + DivAssign
{
    /// 0.
    const ZERO: Self;
    /// 1.
    const ONE: Self;
    /// 2.
    const TWO: Self;
    /// 0.5.
    const HALF: Self;
    /// π.
    const PI: Self;
    /// Machine epsilon: the gap between 1 and the next representable number.
    const EPSILON: Self;
    /// The smallest positive normal number.
    const MIN_POSITIVE: Self;

    /// Converts an `f64` constant, rounding to nearest.
    fn from_f64(v: f64) -> Self;
    /// Widens or keeps the value as `f64`.
    fn to_f64(self) -> f64;
    /// Converts to `f32`, rounding to nearest.
    fn to_f32(self) -> f32;
    /// Absolute value.
    fn abs(self) -> Self;
    /// Square root (NaN for negative input).
    fn sqrt(self) -> Self;
    /// Sine.
    fn sin(self) -> Self;
    /// Cosine.
    fn cos(self) -> Self;
    /// Sine and cosine together.
    fn sin_cos(self) -> (Self, Self);
    /// Arc cosine, NaN outside [-1, 1].
    fn acos(self) -> Self;
    /// Four-quadrant arc tangent of `self / x`.
    fn atan2(self, x: Self) -> Self;
    /// e^self.
    fn exp(self) -> Self;
    /// Natural logarithm.
    fn ln(self) -> Self;
    /// `self^n`.
    fn powf(self, n: Self) -> Self;
    /// Whether the value is neither infinite nor NaN.
    fn is_finite(self) -> bool;
    /// The larger of two values (the other if one is NaN).
    fn max(self, other: Self) -> Self;
    /// The smaller of two values (the other if one is NaN).
    fn min(self, other: Self) -> Self;
    /// `self * a + b`, fused where the target has FMA, otherwise two roundings.
    fn mul_add(self, a: Self, b: Self) -> Self;
}

macro_rules! impl_real {
    ($t:ident, $acos_unit:expr, $sin_quadrant:expr, $hamilton:expr, $blend_normalize:expr) => {
        impl Real for $t {
            const ZERO: Self = 0.0;
            const ONE: Self = 1.0;
            const TWO: Self = 2.0;
            const HALF: Self = 0.5;
            const PI: Self = core::$t::consts::PI;
            const EPSILON: Self = $t::EPSILON;
            const MIN_POSITIVE: Self = $t::MIN_POSITIVE;

            #[inline(always)]
            fn from_f64(v: f64) -> Self {
                v as $t
            }
            #[inline(always)]
            fn to_f64(self) -> f64 {
                self as f64
            }
            #[inline(always)]
            fn to_f32(self) -> f32 {
                self as f32
            }
            #[inline(always)]
            fn abs(self) -> Self {
                $t::abs(self)
            }
            #[inline(always)]
            fn sqrt(self) -> Self {
                $t::sqrt(self)
            }
            #[inline(always)]
            fn sin(self) -> Self {
                $t::sin(self)
            }
            #[inline(always)]
            fn cos(self) -> Self {
                $t::cos(self)
            }
            #[inline(always)]
            fn sin_cos(self) -> (Self, Self) {
                $t::sin_cos(self)
            }
            #[inline(always)]
            fn acos(self) -> Self {
                $t::acos(self)
            }
            #[inline(always)]
            fn atan2(self, x: Self) -> Self {
                $t::atan2(self, x)
            }
            #[inline(always)]
            fn exp(self) -> Self {
                $t::exp(self)
            }
            #[inline(always)]
            fn ln(self) -> Self {
                $t::ln(self)
            }
            #[inline(always)]
            fn powf(self, n: Self) -> Self {
                $t::powf(self, n)
            }
            #[inline(always)]
            fn is_finite(self) -> bool {
                $t::is_finite(self)
            }
            #[inline(always)]
            fn max(self, other: Self) -> Self {
                $t::max(self, other)
            }
            #[inline(always)]
            fn min(self, other: Self) -> Self {
                $t::min(self, other)
            }
            #[inline(always)]
            fn mul_add(self, a: Self, b: Self) -> Self {
                // `f32::mul_add` is a libm call where the target lacks FMA; two roundings are
                // both faster there and accurate enough for every use in this crate.
                #[cfg(target_feature = "fma")]
                {
                    $t::mul_add(self, a, b)
                }
                #[cfg(not(target_feature = "fma"))]
                {
                    self * a + b
                }
            }
        }

        impl sealed::Sealed for $t {
            #[inline(always)]
            fn acos_unit(self) -> Self {
                let f: fn($t) -> $t = $acos_unit;
                f(self)
            }
            #[inline(always)]
            fn hamilton(l: [Self; 4], r: [Self; 4]) -> [Self; 4] {
                let f: fn([$t; 4], [$t; 4]) -> [$t; 4] = $hamilton;
                f(l, r)
            }
            #[inline(always)]
            fn blend_normalize(
                a: [Self; 4],
                b: [Self; 4],
                weights: impl Fn(Self) -> (Self, Self),
            ) -> [Self; 4] {
                $blend_normalize(a, b, weights)
            }
            #[inline(always)]
            fn sin_quadrant(self) -> Self {
                let f: fn($t) -> $t = $sin_quadrant;
                f(self)
            }
        }
    };
}

impl_real!(
    f32,
    acos_unit_f32,
    sin_quadrant_f32,
    hamilton_f32,
    blend_normalize_f32
);
impl_real!(
    f64,
    |x| x.clamp(0.0, 1.0).acos(),
    f64::sin,
    hamilton_scalar::<f64>,
    blend_normalize_scalar::<f64>
);

/// The portable form of `blend_normalize`, with the SSE2 form's order of operations (sums
/// in pairs, (a₀ + a₁) + (a₂ + a₃); the sign taken from the dot product's sign bit; a
/// division by the norm), so the two agree bit for bit.
#[inline(always)]
fn blend_normalize_scalar<T: Real>(a: [T; 4], b: [T; 4], weights: impl Fn(T) -> (T, T)) -> [T; 4] {
    let pairwise = |v: [T; 4]| (v[0] + v[1]) + (v[2] + v[3]);
    let dot = pairwise(core::array::from_fn(|i| a[i] * b[i]));
    let (wa, wb) = weights(dot.abs());
    let flip = dot < T::ZERO || (dot == T::ZERO && (T::ONE / dot) < T::ZERO);
    let sum: [T; 4] = core::array::from_fn(|i| a[i] * wa + (if flip { -b[i] } else { b[i] }) * wb);
    let norm = pairwise(sum.map(|v| v * v)).sqrt();
    sum.map(|v| v / norm)
}

#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn blend_normalize_f32(a: [f32; 4], b: [f32; 4], weights: impl Fn(f32) -> (f32, f32)) -> [f32; 4] {
    use core::arch::x86_64::*;
    /// The sum of the four lanes, in every lane: two shuffle-and-add rounds.
    #[inline(always)]
    fn horizontal_sum(v: __m128) -> __m128 {
        // SAFETY: SSE is part of the x86-64 baseline.
        unsafe {
            let pairs = _mm_add_ps(v, _mm_shuffle_ps::<0b10_11_00_01>(v, v));
            _mm_add_ps(pairs, _mm_shuffle_ps::<0b01_00_11_10>(pairs, pairs))
        }
    }
    // SAFETY: SSE2 is part of the x86-64 baseline; loads and stores are unaligned.
    unsafe {
        let (a, b) = (_mm_loadu_ps(a.as_ptr()), _mm_loadu_ps(b.as_ptr()));
        let dot = horizontal_sum(_mm_mul_ps(a, b));
        let sign = _mm_and_ps(dot, _mm_set1_ps(-0.0));
        let (wa, wb) = weights(_mm_cvtss_f32(_mm_andnot_ps(_mm_set1_ps(-0.0), dot)));
        let b = _mm_xor_ps(b, sign);
        let sum = _mm_add_ps(
            _mm_mul_ps(a, _mm_set1_ps(wa)),
            _mm_mul_ps(b, _mm_set1_ps(wb)),
        );
        let unit = _mm_div_ps(sum, _mm_sqrt_ps(horizontal_sum(_mm_mul_ps(sum, sum))));
        let mut out = [0.0f32; 4];
        _mm_storeu_ps(out.as_mut_ptr(), unit);
        out
    }
}

#[cfg(not(target_arch = "x86_64"))]
#[inline(always)]
fn blend_normalize_f32(a: [f32; 4], b: [f32; 4], weights: impl Fn(f32) -> (f32, f32)) -> [f32; 4] {
    blend_normalize_scalar(a, b, weights)
}

/// The component form of the Hamilton product (the formula is on `Quaternion`'s `Mul`).
#[inline(always)]
fn hamilton_scalar<T: Real>(l: [T; 4], r: [T; 4]) -> [T; 4] {
    let ([lw, lx, ly, lz], [rw, rx, ry, rz]) = (l, r);
    [
        lw * rw - lx * rx - ly * ry - lz * rz,
        lw * rx + lx * rw + ly * rz - lz * ry,
        lw * ry - lx * rz + ly * rw + lz * rx,
        lw * rz + lx * ry - ly * rx + lz * rw,
    ]
}

/// The Hamilton product on SSE2, lanes `[w, x, y, z]`: it is
/// l_w·[r_w, r_x, r_y, r_z] + l_x·[−r_x, r_w, −r_z, r_y] + l_y·[−r_y, r_z, r_w, −r_x]
/// + l_z·[−r_z, −r_y, r_x, r_w], the component form regrouped by left-hand component.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn hamilton_f32(l: [f32; 4], r: [f32; 4]) -> [f32; 4] {
    use core::arch::x86_64::*;
    // SAFETY: SSE2 is part of the x86-64 baseline; loads and stores are unaligned.
    unsafe {
        let l = _mm_loadu_ps(l.as_ptr());
        let r = _mm_loadu_ps(r.as_ptr());
        let sign_x = _mm_setr_ps(-0.0, 0.0, -0.0, 0.0);
        let sign_y = _mm_setr_ps(-0.0, 0.0, 0.0, -0.0);
        let sign_z = _mm_setr_ps(-0.0, -0.0, 0.0, 0.0);
        let w_term = _mm_mul_ps(_mm_shuffle_ps::<0b00_00_00_00>(l, l), r);
        let x_term = _mm_mul_ps(
            _mm_shuffle_ps::<0b01_01_01_01>(l, l),
            _mm_xor_ps(_mm_shuffle_ps::<0b10_11_00_01>(r, r), sign_x),
        );
        let y_term = _mm_mul_ps(
            _mm_shuffle_ps::<0b10_10_10_10>(l, l),
            _mm_xor_ps(_mm_shuffle_ps::<0b01_00_11_10>(r, r), sign_y),
        );
        let z_term = _mm_mul_ps(
            _mm_shuffle_ps::<0b11_11_11_11>(l, l),
            _mm_xor_ps(_mm_shuffle_ps::<0b00_01_10_11>(r, r), sign_z),
        );
        let sum = _mm_add_ps(_mm_add_ps(w_term, x_term), _mm_add_ps(y_term, z_term));
        let mut out = [0.0f32; 4];
        _mm_storeu_ps(out.as_mut_ptr(), sum);
        out
    }
}

#[cfg(not(target_arch = "x86_64"))]
#[inline(always)]
fn hamilton_f32(l: [f32; 4], r: [f32; 4]) -> [f32; 4] {
    hamilton_scalar(l, r)
}

#[inline(always)]
fn acos_unit_f32(x: f32) -> f32 {
    let x = x.clamp(0.0, 1.0);
    let root = (1.0 - x).sqrt();
    #[allow(clippy::approx_constant)]
    let poly =
        ((((((-0.001_262_491_1 * x + 0.006_670_09) * x - 0.017_088_126) * x + 0.030_891_88) * x
            - 0.050_174_303)
            * x
            + 0.088_978_99)
            * x
            - 0.214_598_8)
            * x
            + 1.570_796_3;
    root * poly
}

#[inline(always)]
fn sin_quadrant_f32(x: f32) -> f32 {
    let y = x * x;
    (((((-2.388_985_9e-8 * y + 2.752_556_2e-6) * y - 1.984_087_4e-4) * y + 8.333_331e-3) * y
        - 0.166_666_67)
        * y
        + 1.0)
        * x
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn simd_and_scalar_blends_agree() {
        let a = [0.3f32, -1.2, 2.5, 0.7];
        let b = [-0.9f32, 0.4, 1.1, -2.0];
        let weights = |d: f32| (0.25 * d, 0.75);
        assert_eq!(
            blend_normalize_f32(a, b, weights),
            blend_normalize_scalar(a, b, weights)
        );
        // An orthogonal pair (dot = −0): the sign bit decides, in both.
        let (a, b) = ([1.0f32, 0.0, 0.0, 0.0], [-0.0f32, 1.0, 0.0, 0.0]);
        let weights = |_: f32| (0.5, 0.5);
        assert_eq!(
            blend_normalize_f32(a, b, weights),
            blend_normalize_scalar(a, b, weights)
        );
    }

    #[test]
    fn simd_and_scalar_hamilton_products_agree() {
        let l = [0.3f32, -1.2, 2.5, 0.7];
        let r = [-0.9f32, 0.4, 1.1, -2.0];
        assert_eq!(hamilton_f32(l, r), hamilton_scalar(l, r));
        let (i, j) = ([0.0f32, 1.0, 0.0, 0.0], [0.0f32, 0.0, 1.0, 0.0]);
        assert_eq!(hamilton_f32(i, j), [0.0, 0.0, 0.0, 1.0]);
        assert_eq!(hamilton_f32(j, i), [0.0, 0.0, 0.0, -1.0]);
    }

    #[test]
    fn f32_polynomials_match_libm_on_their_domains() {
        let mut worst_acos = 0.0f64;
        let mut worst_sin = 0.0f64;
        for i in 0..=100_000 {
            let x = i as f64 / 100_000.0;
            let acos = (x as f32).acos_unit() as f64;
            worst_acos = worst_acos.max((acos - (x as f32 as f64).acos()).abs());
            let a = x * core::f64::consts::FRAC_PI_2;
            let sin = (a as f32).sin_quadrant() as f64;
            worst_sin = worst_sin.max((sin - (a as f32 as f64).sin()).abs());
        }
        assert!(worst_acos < 1e-6, "acos_unit error {worst_acos}");
        assert!(worst_sin < 2e-7, "sin_quadrant error {worst_sin}");
    }
}
