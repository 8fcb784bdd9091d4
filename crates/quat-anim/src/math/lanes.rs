//! Four `f32` lanes, one operation for all four: the vocabulary of the structure-of-arrays
//! kernels (four joints per operation, as in ozz-animation's `SoaTransform`).
//!
//! On x86-64 each operation is one SSE instruction (SSE2 is part of that target's baseline,
//! so no runtime detection is needed); elsewhere it is the same arithmetic lane by lane.
//! Both are IEEE single-precision operations without fused multiply-adds, so a kernel written
//! with these gives the same bits as its scalar form wherever it keeps that form's order.

use core::ops::{Add, Mul, Sub};

#[cfg(target_arch = "x86_64")]
use core::arch::x86_64::{
    __m128, _mm_add_ps, _mm_and_ps, _mm_andnot_ps, _mm_cmpge_ps, _mm_cmple_ps, _mm_cmpneq_ps,
    _mm_loadu_ps, _mm_movehl_ps, _mm_movelh_ps, _mm_movemask_ps, _mm_mul_ps, _mm_or_ps,
    _mm_set1_ps, _mm_storeu_ps, _mm_sub_ps, _mm_unpackhi_ps, _mm_unpacklo_ps,
};

/// Four `f32` lanes.
#[derive(Clone, Copy)]
pub(crate) struct F32x4(
    #[cfg(target_arch = "x86_64")] __m128,
    #[cfg(not(target_arch = "x86_64"))] [f32; 4],
);

/// Four lanes' answers to a comparison, for [`Mask4::select`].
#[derive(Clone, Copy)]
pub(crate) struct Mask4(
    #[cfg(target_arch = "x86_64")] __m128,
    #[cfg(not(target_arch = "x86_64"))] [bool; 4],
);

// SAFETY (every `unsafe` block below): the intrinsics are SSE and SSE2, both part of the
// x86-64 baseline; loads and stores are the unaligned forms, on arrays of four `f32`.
#[cfg(target_arch = "x86_64")]
impl F32x4 {
    /// Every lane `v`.
    #[inline(always)]
    pub(crate) fn splat(v: f32) -> Self {
        Self(unsafe { _mm_set1_ps(v) })
    }

    /// The lanes of `a`, in order.
    #[inline(always)]
    pub(crate) fn from_array(a: [f32; 4]) -> Self {
        Self(unsafe { _mm_loadu_ps(a.as_ptr()) })
    }

    /// The lanes, in order.
    #[inline(always)]
    pub(crate) fn to_array(self) -> [f32; 4] {
        let mut out = [0.0f32; 4];
        unsafe { _mm_storeu_ps(out.as_mut_ptr(), self.0) };
        out
    }

    /// Lane by lane `self >= other` (false where either is NaN).
    #[inline(always)]
    pub(crate) fn ge(self, other: Self) -> Mask4 {
        Mask4(unsafe { _mm_cmpge_ps(self.0, other.0) })
    }

    /// Lane by lane `|self|`: the sign bit cleared.
    #[inline(always)]
    pub(crate) fn abs(self) -> Self {
        Self(unsafe { _mm_andnot_ps(_mm_set1_ps(-0.0), self.0) })
    }

    /// Lane by lane `self != other` (true where either is NaN).
    #[inline(always)]
    pub(crate) fn ne(self, other: Self) -> Mask4 {
        Mask4(unsafe { _mm_cmpneq_ps(self.0, other.0) })
    }

    /// Lane by lane `low <= self && self <= high` (false where any is NaN).
    #[inline(always)]
    pub(crate) fn within(self, low: Self, high: Self) -> Mask4 {
        Mask4(unsafe { _mm_and_ps(_mm_cmpge_ps(self.0, low.0), _mm_cmple_ps(self.0, high.0)) })
    }

    /// The 4×4 transpose: rows of four (say four quaternions, `[w, x, y, z]` each) become
    /// columns (the four `w`s, the four `x`s, ...), and back.
    #[inline(always)]
    pub(crate) fn transpose([r0, r1, r2, r3]: [Self; 4]) -> [Self; 4] {
        unsafe {
            let (t0, t1) = (_mm_unpacklo_ps(r0.0, r1.0), _mm_unpacklo_ps(r2.0, r3.0));
            let (t2, t3) = (_mm_unpackhi_ps(r0.0, r1.0), _mm_unpackhi_ps(r2.0, r3.0));
            [
                Self(_mm_movelh_ps(t0, t1)),
                Self(_mm_movehl_ps(t1, t0)),
                Self(_mm_movelh_ps(t2, t3)),
                Self(_mm_movehl_ps(t3, t2)),
            ]
        }
    }
}

#[cfg(target_arch = "x86_64")]
impl Mask4 {
    /// Lane by lane `if self { yes } else { no }`, bit for bit.
    #[inline(always)]
    pub(crate) fn select(self, yes: F32x4, no: F32x4) -> F32x4 {
        F32x4(unsafe { _mm_or_ps(_mm_and_ps(self.0, yes.0), _mm_andnot_ps(self.0, no.0)) })
    }

    /// Whether every lane holds.
    #[inline(always)]
    pub(crate) fn all(self) -> bool {
        unsafe { _mm_movemask_ps(self.0) == 0b1111 }
    }
}

#[cfg(not(target_arch = "x86_64"))]
impl F32x4 {
    /// Every lane `v`.
    #[inline(always)]
    pub(crate) fn splat(v: f32) -> Self {
        Self([v; 4])
    }

    /// The lanes of `a`, in order.
    #[inline(always)]
    pub(crate) fn from_array(a: [f32; 4]) -> Self {
        Self(a)
    }

    /// The lanes, in order.
    #[inline(always)]
    pub(crate) fn to_array(self) -> [f32; 4] {
        self.0
    }

    /// Lane by lane `self >= other` (false where either is NaN).
    #[inline(always)]
    pub(crate) fn ge(self, other: Self) -> Mask4 {
        Mask4(core::array::from_fn(|i| self.0[i] >= other.0[i]))
    }

    /// Lane by lane `|self|`: the sign bit cleared.
    #[inline(always)]
    pub(crate) fn abs(self) -> Self {
        Self(self.0.map(f32::abs))
    }

    /// Lane by lane `self != other` (true where either is NaN).
    #[inline(always)]
    pub(crate) fn ne(self, other: Self) -> Mask4 {
        Mask4(core::array::from_fn(|i| self.0[i] != other.0[i]))
    }

    /// Lane by lane `low <= self && self <= high` (false where any is NaN).
    #[inline(always)]
    pub(crate) fn within(self, low: Self, high: Self) -> Mask4 {
        Mask4(core::array::from_fn(|i| {
            low.0[i] <= self.0[i] && self.0[i] <= high.0[i]
        }))
    }

    /// The 4×4 transpose: rows of four (say four quaternions, `[w, x, y, z]` each) become
    /// columns (the four `w`s, the four `x`s, ...), and back.
    #[inline(always)]
    pub(crate) fn transpose(rows: [Self; 4]) -> [Self; 4] {
        core::array::from_fn(|c| Self(core::array::from_fn(|r| rows[r].0[c])))
    }
}

#[cfg(not(target_arch = "x86_64"))]
impl Mask4 {
    /// Lane by lane `if self { yes } else { no }`, bit for bit.
    #[inline(always)]
    pub(crate) fn select(self, yes: F32x4, no: F32x4) -> F32x4 {
        F32x4(core::array::from_fn(|i| {
            if self.0[i] { yes.0[i] } else { no.0[i] }
        }))
    }

    /// Whether every lane holds.
    #[inline(always)]
    pub(crate) fn all(self) -> bool {
        self.0.iter().all(|&b| b)
    }
}

/// `impl $trait for F32x4`: one SSE instruction, or the scalar operation lane by lane.
macro_rules! lane_op {
    ($trait:ident, $method:ident, $sse:ident, $op:tt) => {
        impl $trait for F32x4 {
            type Output = Self;
            #[inline(always)]
            fn $method(self, rhs: Self) -> Self {
                #[cfg(target_arch = "x86_64")]
                return Self(unsafe { $sse(self.0, rhs.0) });
                #[cfg(not(target_arch = "x86_64"))]
                return Self(core::array::from_fn(|i| self.0[i] $op rhs.0[i]));
            }
        }
    };
}

lane_op!(Add, add, _mm_add_ps, +);
lane_op!(Sub, sub, _mm_sub_ps, -);
lane_op!(Mul, mul, _mm_mul_ps, *);

impl F32x4 {
    /// `sin(x)` lane by lane for `x` in [0, π/2]: the scalar `sin_quadrant`'s polynomial in
    /// its order of operations, so the same bits.
    #[inline(always)]
    pub(crate) fn sin_quadrant(self) -> Self {
        let s = Self::splat;
        let y = self * self;
        (((((s(-2.388_985_9e-8) * y + s(2.752_556_2e-6)) * y - s(1.984_087_4e-4)) * y
            + s(8.333_331e-3))
            * y
            - s(0.166_666_67))
            * y
            + s(1.0))
            * self
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::real::Kernels;

    #[test]
    fn every_lane_operation_is_its_scalar_one() {
        let a = [0.3f32, -1.2, 2.5, f32::NAN];
        let b = [-0.9f32, 0.4, 2.5, 1.0];
        let (va, vb) = (F32x4::from_array(a), F32x4::from_array(b));
        let bits = |v: [f32; 4]| v.map(f32::to_bits);
        let each = |f: fn(f32, f32) -> f32| bits(core::array::from_fn(|i| f(a[i], b[i])));
        assert_eq!(bits((va + vb).to_array()), each(|x, y| x + y));
        assert_eq!(bits((va - vb).to_array()), each(|x, y| x - y));
        assert_eq!(bits((va * vb).to_array()), each(|x, y| x * y));
        assert_eq!(bits(va.abs().to_array()), each(|x, _| x.abs()));
        let pick = |m: Mask4| bits(m.select(va, vb).to_array());
        let expect = |f: fn(f32, f32) -> bool| {
            bits(core::array::from_fn(|i| {
                if f(a[i], b[i]) { a[i] } else { b[i] }
            }))
        };
        assert_eq!(pick(va.ge(vb)), expect(|x, y| x >= y));
        assert_eq!(pick(va.ne(vb)), expect(|x, y| x != y));
        let (low, high) = (F32x4::splat(-1.0), F32x4::splat(1.0));
        assert_eq!(
            pick(va.within(low, high)),
            expect(|x, _| (-1.0..=1.0).contains(&x))
        );
        assert!(!va.within(low, high).all() && F32x4::splat(0.5).within(low, high).all());
        for x in [0.0f32, 0.1, 0.7, 1.2, core::f32::consts::FRAC_PI_2] {
            let lanes = F32x4::splat(x).sin_quadrant().to_array();
            assert_eq!(lanes[0].to_bits(), x.sin_quadrant().to_bits());
        }
    }

    #[test]
    fn the_transpose_swaps_rows_and_columns_and_undoes_itself() {
        let rows: [F32x4; 4] = core::array::from_fn(|r| {
            F32x4::from_array(core::array::from_fn(|c| (4 * r + c) as f32))
        });
        let columns = F32x4::transpose(rows);
        for (c, column) in columns.iter().enumerate() {
            assert_eq!(
                column.to_array(),
                core::array::from_fn(|r| (4 * r + c) as f32)
            );
        }
        let back = F32x4::transpose(columns).map(F32x4::to_array);
        assert_eq!(back, rows.map(F32x4::to_array));
    }
}
