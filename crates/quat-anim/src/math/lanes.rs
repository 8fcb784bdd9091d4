//! Four `f32` lanes, one operation for all four: the vocabulary of the structure-of-arrays
//! kernels (four joints per operation, as in ozz-animation's `SoaTransform`).
//!
//! On x86-64 each operation is one SSE instruction (SSE2 is part of that target's baseline,
//! so no runtime detection is needed); elsewhere it is the same arithmetic lane by lane.
//! `RUSTFLAGS="--cfg quat_anim_portable"` builds the lane-by-lane form on x86-64 too, so the
//! portable path is compiled and tested here (`cargo test -p quat-anim` under that flag).
//! Both are IEEE single-precision operations without fused multiply-adds, so a kernel written
//! with these gives the same bits as its scalar form wherever it keeps that form's order.

use crate::math::{Quat, Vec3};
use core::ops::{Add, Div, Mul, Neg, Sub};

#[cfg(all(target_arch = "x86_64", not(quat_anim_portable)))]
use core::arch::x86_64::{
    __m128, _mm_add_ps, _mm_and_ps, _mm_andnot_ps, _mm_cmpge_ps, _mm_cmpgt_ps, _mm_cmple_ps,
    _mm_cmplt_ps, _mm_cmpneq_ps, _mm_div_ps, _mm_loadu_ps, _mm_max_ps, _mm_min_ps, _mm_movehl_ps,
    _mm_movelh_ps, _mm_movemask_ps, _mm_mul_ps, _mm_or_ps, _mm_set1_ps, _mm_sqrt_ps, _mm_storeu_ps,
    _mm_sub_ps, _mm_unpackhi_ps, _mm_unpacklo_ps, _mm_xor_ps,
};

/// Four `f32` lanes.
#[derive(Clone, Copy)]
pub(crate) struct F32x4(
    #[cfg(all(target_arch = "x86_64", not(quat_anim_portable)))] __m128,
    #[cfg(any(not(target_arch = "x86_64"), quat_anim_portable))] [f32; 4],
);

/// Four lanes' answers to a comparison, for [`Mask4::select`].
#[derive(Clone, Copy)]
pub(crate) struct Mask4(
    #[cfg(all(target_arch = "x86_64", not(quat_anim_portable)))] __m128,
    #[cfg(any(not(target_arch = "x86_64"), quat_anim_portable))] [bool; 4],
);

// SAFETY (every `unsafe` block below): the intrinsics are SSE and SSE2, both part of the
// x86-64 baseline; loads and stores are the unaligned forms, on arrays of four `f32`.
#[cfg(all(target_arch = "x86_64", not(quat_anim_portable)))]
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

    /// The lanes `[w, x, y, z]` stored as a quaternion: one unaligned store (through
    /// `to_array`, the compiler went by the stack and four scalar moves).
    #[inline(always)]
    pub(crate) fn store_quat(self, q: &mut Quat) {
        // SAFETY: `Quat` is `#[repr(C)]` `{ w, x, y, z }` of `f32`: four `f32`s in a row.
        unsafe { _mm_storeu_ps((q as *mut Quat).cast::<f32>(), self.0) };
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

    /// Lane by lane `self > other` (false where either is NaN).
    #[inline(always)]
    pub(crate) fn gt(self, other: Self) -> Mask4 {
        Mask4(unsafe { _mm_cmpgt_ps(self.0, other.0) })
    }

    /// Lane by lane `self < other` (false where either is NaN).
    #[inline(always)]
    pub(crate) fn lt(self, other: Self) -> Mask4 {
        Mask4(unsafe { _mm_cmplt_ps(self.0, other.0) })
    }

    /// Lane by lane `√self`, correctly rounded as `f32::sqrt`.
    #[inline(always)]
    pub(crate) fn sqrt(self) -> Self {
        Self(unsafe { _mm_sqrt_ps(self.0) })
    }

    /// Lane by lane `if self > 0 { self } else { 0 }` (0 for NaN and −0): `maxps`, which
    /// answers its second operand, 0, unless the first is greater.
    #[inline(always)]
    pub(crate) fn positive_or_zero(self) -> Self {
        Self(unsafe { _mm_max_ps(self.0, _mm_set1_ps(0.0)) })
    }

    /// Lane by lane `f32::clamp(self, 0, 1)` (a NaN stays NaN, −0 stays −0): `maxps` and
    /// `minps`, which answer their second operand, `self`, when unordered or equal.
    #[inline(always)]
    pub(crate) fn clamp_unit(self) -> Self {
        unsafe {
            let low = _mm_max_ps(_mm_set1_ps(0.0), self.0);
            Self(_mm_min_ps(_mm_set1_ps(1.0), low))
        }
    }

    /// Lane by lane `if flip { −self } else { self }`: the sign bit flipped where `flip`.
    #[inline(always)]
    pub(crate) fn negate_where(self, flip: Mask4) -> Self {
        Self(unsafe { _mm_xor_ps(self.0, _mm_and_ps(flip.0, _mm_set1_ps(-0.0))) })
    }

    /// Lane by lane `self` negated where `sign`'s sign bit is set (−0 included), as the scalar
    /// nlerp takes the shorter way round from its dot product's sign.
    #[inline(always)]
    pub(crate) fn negate_by_sign_of(self, sign: Self) -> Self {
        Self(unsafe { _mm_xor_ps(self.0, _mm_and_ps(sign.0, _mm_set1_ps(-0.0))) })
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

#[cfg(all(target_arch = "x86_64", not(quat_anim_portable)))]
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

    /// Whether any lane holds.
    #[inline(always)]
    pub(crate) fn any(self) -> bool {
        unsafe { _mm_movemask_ps(self.0) != 0 }
    }

    /// The lanes' answers, in order.
    #[inline(always)]
    pub(crate) fn lanes(self) -> [bool; 4] {
        let bits = unsafe { _mm_movemask_ps(self.0) };
        core::array::from_fn(|lane| bits & (1 << lane) != 0)
    }

    /// Lane by lane `self && other`.
    #[inline(always)]
    pub(crate) fn and(self, other: Self) -> Self {
        Self(unsafe { _mm_and_ps(self.0, other.0) })
    }
}

#[cfg(any(not(target_arch = "x86_64"), quat_anim_portable))]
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

    /// The lanes `[w, x, y, z]` stored as a quaternion.
    #[inline(always)]
    pub(crate) fn store_quat(self, q: &mut Quat) {
        *q = Quat::from_array(self.0);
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

    /// Lane by lane `self > other` (false where either is NaN).
    #[inline(always)]
    pub(crate) fn gt(self, other: Self) -> Mask4 {
        Mask4(core::array::from_fn(|i| self.0[i] > other.0[i]))
    }

    /// Lane by lane `self < other` (false where either is NaN).
    #[inline(always)]
    pub(crate) fn lt(self, other: Self) -> Mask4 {
        Mask4(core::array::from_fn(|i| self.0[i] < other.0[i]))
    }

    /// Lane by lane `√self`, correctly rounded as `f32::sqrt`.
    #[inline(always)]
    pub(crate) fn sqrt(self) -> Self {
        Self(self.0.map(f32::sqrt))
    }

    /// Lane by lane `if self > 0 { self } else { 0 }` (0 for NaN and −0).
    #[inline(always)]
    pub(crate) fn positive_or_zero(self) -> Self {
        Self(self.0.map(|v| if v > 0.0 { v } else { 0.0 }))
    }

    /// Lane by lane `f32::clamp(self, 0, 1)` (a NaN stays NaN, −0 stays −0).
    #[inline(always)]
    pub(crate) fn clamp_unit(self) -> Self {
        Self(self.0.map(|v| v.clamp(0.0, 1.0)))
    }

    /// Lane by lane `if flip { −self } else { self }`: the sign bit flipped where `flip`.
    #[inline(always)]
    pub(crate) fn negate_where(self, flip: Mask4) -> Self {
        Self(core::array::from_fn(|i| {
            if flip.0[i] { -self.0[i] } else { self.0[i] }
        }))
    }

    /// Lane by lane `self` negated where `sign` is negative or −0, as the scalar nlerp takes
    /// the shorter way round from its dot product's sign.
    #[inline(always)]
    pub(crate) fn negate_by_sign_of(self, sign: Self) -> Self {
        Self(core::array::from_fn(|i| {
            let s = sign.0[i];
            let negative = s < 0.0 || (s == 0.0 && (1.0 / s) < 0.0);
            if negative { -self.0[i] } else { self.0[i] }
        }))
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

#[cfg(any(not(target_arch = "x86_64"), quat_anim_portable))]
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

    /// Whether any lane holds.
    #[inline(always)]
    pub(crate) fn any(self) -> bool {
        self.0.iter().any(|&b| b)
    }

    /// The lanes' answers, in order.
    #[inline(always)]
    pub(crate) fn lanes(self) -> [bool; 4] {
        self.0
    }

    /// Lane by lane `self && other`.
    #[inline(always)]
    pub(crate) fn and(self, other: Self) -> Self {
        Self(core::array::from_fn(|i| self.0[i] && other.0[i]))
    }
}

/// `impl $trait for F32x4`: one SSE instruction, or the scalar operation lane by lane.
macro_rules! lane_op {
    ($trait:ident, $method:ident, $sse:ident, $op:tt) => {
        impl $trait for F32x4 {
            type Output = Self;
            #[inline(always)]
            fn $method(self, rhs: Self) -> Self {
                #[cfg(all(target_arch = "x86_64", not(quat_anim_portable)))]
                return Self(unsafe { $sse(self.0, rhs.0) });
                #[cfg(any(not(target_arch = "x86_64"), quat_anim_portable))]
                return Self(core::array::from_fn(|i| self.0[i] $op rhs.0[i]));
            }
        }
    };
}

lane_op!(Add, add, _mm_add_ps, +);
lane_op!(Sub, sub, _mm_sub_ps, -);
lane_op!(Mul, mul, _mm_mul_ps, *);
lane_op!(Div, div, _mm_div_ps, /);

impl Neg for F32x4 {
    type Output = Self;
    /// Lane by lane `−self`: the sign bit flipped, as `f32`'s negation.
    #[inline(always)]
    fn neg(self) -> Self {
        #[cfg(all(target_arch = "x86_64", not(quat_anim_portable)))]
        return Self(unsafe { _mm_xor_ps(self.0, _mm_set1_ps(-0.0)) });
        #[cfg(any(not(target_arch = "x86_64"), quat_anim_portable))]
        return Self(self.0.map(|v| -v));
    }
}

/// Four quaternions as columns: the four `w`s, the four `x`s, the four `y`s, the four `z`s.
pub(crate) type Quat4 = [F32x4; 4];
/// Four vectors as columns: the four `x`s, `y`s and `z`s.
pub(crate) type Vec4x3 = [F32x4; 3];

/// Four joints of a pose's columns, read as columns of four lanes and written back: four
/// neighbours ([`Run`]) or any four ([`Listed`]). A kernel is instantiated for each, so the
/// common case, a run, reads its vectors by three loads and shuffles.
pub(crate) trait Block: Copy {
    /// The four rotations, as columns w, x, y, z.
    fn quats(self, column: &[Quat]) -> Quat4;
    /// [`quats`](Self::quats) undone.
    fn put_quats(self, columns: Quat4, column: &mut [Quat]);
    /// The four vectors, as columns x, y, z.
    fn vecs(self, column: &[Vec3]) -> Vec4x3;
    /// [`vecs`](Self::vecs) undone.
    fn put_vecs(self, columns: Vec4x3, column: &mut [Vec3]);
    /// The four numbers.
    fn floats(self, column: &[f32]) -> F32x4;
    /// The four joints' indices, lane by lane.
    fn joints(self) -> [usize; 4];
}

/// Four neighbouring joints, from the one given.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Run(pub(crate) usize);

/// Any four joints. A block short of four repeats a joint: its lane computes what the first
/// copy does, and writes the same value back.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Listed(pub(crate) [usize; 4]);

impl Run {
    #[inline(always)]
    fn four<T>(self, column: &[T]) -> &[T; 4] {
        column[self.0..self.0 + 4].try_into().expect("four joints")
    }

    #[inline(always)]
    fn four_mut<T>(self, column: &mut [T]) -> &mut [T; 4] {
        (&mut column[self.0..self.0 + 4])
            .try_into()
            .expect("four joints")
    }
}

impl Block for Run {
    #[inline(always)]
    fn quats(self, column: &[Quat]) -> Quat4 {
        F32x4::transpose(self.four(column).map(|q| F32x4::from_array(q.to_array())))
    }

    #[inline(always)]
    fn put_quats(self, columns: Quat4, column: &mut [Quat]) {
        let rows = F32x4::transpose(columns);
        for (q, row) in self.four_mut(column).iter_mut().zip(rows) {
            row.store_quat(q);
        }
    }

    #[inline(always)]
    fn vecs(self, column: &[Vec3]) -> Vec4x3 {
        deinterleave(self.four(column))
    }

    #[inline(always)]
    fn put_vecs(self, columns: Vec4x3, column: &mut [Vec3]) {
        interleave(columns, self.four_mut(column));
    }

    #[inline(always)]
    fn floats(self, column: &[f32]) -> F32x4 {
        F32x4::from_array(*self.four(column))
    }

    #[inline(always)]
    fn joints(self) -> [usize; 4] {
        core::array::from_fn(|lane| self.0 + lane)
    }
}

impl Block for Listed {
    #[inline(always)]
    fn quats(self, column: &[Quat]) -> Quat4 {
        F32x4::transpose(self.0.map(|j| F32x4::from_array(column[j].to_array())))
    }

    #[inline(always)]
    fn put_quats(self, columns: Quat4, column: &mut [Quat]) {
        for (j, row) in self.0.into_iter().zip(F32x4::transpose(columns)) {
            row.store_quat(&mut column[j]);
        }
    }

    #[inline(always)]
    fn vecs(self, column: &[Vec3]) -> Vec4x3 {
        let rows = self.0.map(|j| {
            let v = column[j];
            F32x4::from_array([v.x, v.y, v.z, 0.0])
        });
        let [x, y, z, _] = F32x4::transpose(rows);
        [x, y, z]
    }

    #[inline(always)]
    fn put_vecs(self, [x, y, z]: Vec4x3, column: &mut [Vec3]) {
        let rows = F32x4::transpose([x, y, z, F32x4::splat(0.0)]);
        for (j, row) in self.0.into_iter().zip(rows) {
            let [x, y, z, _] = row.to_array();
            column[j] = Vec3::new(x, y, z);
        }
    }

    #[inline(always)]
    fn floats(self, column: &[f32]) -> F32x4 {
        F32x4::from_array(self.0.map(|j| column[j]))
    }

    #[inline(always)]
    fn joints(self) -> [usize; 4] {
        self.0
    }
}

/// A pose's joints four at a time, as the four-lane kernels take them: a [`Run`] where four
/// come in a row, else [`Listed`] (the last block, when short, repeating its last joint).
#[derive(Clone, Copy, Debug)]
pub(crate) enum Block4 {
    /// Four neighbours.
    Run(Run),
    /// Any four.
    Listed(Listed),
}

/// The joints of `joints` four at a time, for the four-lane kernels.
#[inline(always)]
pub(crate) fn blocks_of(joints: impl IntoIterator<Item = usize>) -> impl Iterator<Item = Block4> {
    fours(joints).map(|block| {
        let first = block[0];
        if (1..4).all(|lane| block[lane] == first + lane) {
            Block4::Run(Run(first))
        } else {
            Block4::Listed(Listed(block))
        }
    })
}

/// `items` four at a time, a short last four repeating its last item (whose lane then
/// computes what the first copy does): what every four-lane loop takes, so none needs a
/// scalar tail.
#[inline(always)]
pub(crate) fn fours<T: Copy>(items: impl IntoIterator<Item = T>) -> impl Iterator<Item = [T; 4]> {
    let mut items = items.into_iter().fuse();
    core::iter::from_fn(move || {
        let mut four = [items.next()?; 4];
        for lane in 1..4 {
            four[lane] = items.next().unwrap_or(four[lane - 1]);
        }
        Some(four)
    })
}

/// `$body` with `$b` bound to the block's [`Run`] or [`Listed`]: one instantiation of a
/// kernel for each.
macro_rules! with_block {
    ($block:expr, $b:ident => $body:expr) => {
        match $block {
            $crate::math::lanes::Block4::Run($b) => $body,
            $crate::math::lanes::Block4::Listed($b) => $body,
        }
    };
}
pub(crate) use with_block;

/// Four neighbouring vectors, `x₀ y₀ z₀ x₁ | y₁ z₁ x₂ y₂ | z₂ x₃ y₃ z₃` in memory, as columns.
#[cfg(all(target_arch = "x86_64", not(quat_anim_portable)))]
#[inline(always)]
fn deinterleave(run: &[Vec3; 4]) -> Vec4x3 {
    use core::arch::x86_64::_mm_shuffle_ps as shuffle;
    // SAFETY: `Vec3` is `#[repr(C)]` of three `f32`s, so four of them are twelve `f32`s in a
    // row, read here as three unaligned loads of four; the shuffles are SSE.
    unsafe {
        let floats = run.as_ptr().cast::<f32>();
        let a = _mm_loadu_ps(floats);
        let b = _mm_loadu_ps(floats.add(4));
        let c = _mm_loadu_ps(floats.add(8));
        // shuffle::<i₃i₂i₁i₀ in base 4>(p, q) = [p[i₀], p[i₁], q[i₂], q[i₃]].
        let x_high = shuffle::<0b01_01_10_10>(b, c); // x₂ x₂ x₃ x₃
        let x = shuffle::<0b10_00_11_00>(a, x_high);
        let y_low = shuffle::<0b00_00_01_01>(a, b); // y₀ y₀ y₁ y₁
        let y_high = shuffle::<0b10_10_11_11>(b, c); // y₂ y₂ y₃ y₃
        let y = shuffle::<0b10_00_10_00>(y_low, y_high);
        let z_low = shuffle::<0b01_01_10_10>(a, b); // z₀ z₀ z₁ z₁
        let z_high = shuffle::<0b11_11_00_00>(c, c); // z₂ z₂ z₃ z₃
        let z = shuffle::<0b10_00_10_00>(z_low, z_high);
        [F32x4(x), F32x4(y), F32x4(z)]
    }
}

/// [`deinterleave`] undone.
#[cfg(all(target_arch = "x86_64", not(quat_anim_portable)))]
#[inline(always)]
fn interleave([x, y, z]: Vec4x3, run: &mut [Vec3; 4]) {
    use core::arch::x86_64::_mm_shuffle_ps as shuffle;
    // SAFETY: as `deinterleave`'s, with three unaligned stores of four.
    unsafe {
        let (x, y, z) = (x.0, y.0, z.0);
        let xy_low = _mm_unpacklo_ps(x, y); // x₀ y₀ x₁ y₁
        let xy_high = _mm_unpackhi_ps(x, y); // x₂ y₂ x₃ y₃
        let z0_x1 = shuffle::<0b10_10_00_00>(z, xy_low); // z₀ z₀ x₁ x₁
        let a = shuffle::<0b10_00_01_00>(xy_low, z0_x1);
        let y1_z1 = shuffle::<0b01_01_11_11>(xy_low, z); // y₁ y₁ z₁ z₁
        let b = shuffle::<0b01_00_10_00>(y1_z1, xy_high);
        let z2_x3_y3 = shuffle::<0b11_10_10_10>(z, xy_high); // z₂ z₂ x₃ y₃
        let y3_z3 = shuffle::<0b11_11_11_11>(xy_high, z); // y₃ y₃ z₃ z₃
        let c = shuffle::<0b10_00_10_00>(z2_x3_y3, y3_z3);
        let floats = run.as_mut_ptr().cast::<f32>();
        _mm_storeu_ps(floats, a);
        _mm_storeu_ps(floats.add(4), b);
        _mm_storeu_ps(floats.add(8), c);
    }
}

/// Four neighbouring vectors as columns.
#[cfg(any(not(target_arch = "x86_64"), quat_anim_portable))]
#[inline(always)]
fn deinterleave(run: &[Vec3; 4]) -> Vec4x3 {
    [
        F32x4(run.map(|v| v.x)),
        F32x4(run.map(|v| v.y)),
        F32x4(run.map(|v| v.z)),
    ]
}

/// [`deinterleave`] undone.
#[cfg(any(not(target_arch = "x86_64"), quat_anim_portable))]
#[inline(always)]
fn interleave([x, y, z]: Vec4x3, run: &mut [Vec3; 4]) {
    for (lane, v) in run.iter_mut().enumerate() {
        *v = Vec3::new(x.0[lane], y.0[lane], z.0[lane]);
    }
}

/// The Hamilton product of four pairs, `l·r` lane by lane, with its terms paired as `Quat`'s
/// SSE product pairs them (by left-hand component, (w + x) + (y + z)), so the same bits on
/// x86-64 as `Quat * Quat`; the formula is on `Quaternion`'s `Mul`.
#[inline(always)]
pub(crate) fn hamilton4([lw, lx, ly, lz]: Quat4, [rw, rx, ry, rz]: Quat4) -> Quat4 {
    [
        (lw * rw - lx * rx) - (ly * ry + lz * rz),
        (lw * rx + lx * rw) + (ly * rz - lz * ry),
        (lw * ry - lx * rz) + (ly * rw + lz * rx),
        (lw * rz + lx * ry) + (lz * rw - ly * rx),
    ]
}

/// Lane by lane `Quat::dot`: w·w′ + x·x′ + y·y′ + z·z′, left to right as the scalar form.
#[inline(always)]
pub(crate) fn dot4(a: Quat4, b: Quat4) -> F32x4 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]
}

/// [`Quat::slerp`](crate::Quat::slerp) of four pairs, lane by lane: the same operations in the
/// same order, its branches (the short arc's sign, nearly equal inputs) turned into selects,
/// so the same bits.
#[inline(always)]
pub(crate) fn slerp4(from: Quat4, to: Quat4, t: F32x4) -> Quat4 {
    let (zero, one) = (F32x4::splat(0.0), F32x4::splat(1.0));
    let dot = dot4(from, to);
    let flip = dot.lt(zero);
    // |dot| where the scalar form negates a negative dot: they differ only at −0, which
    // every use below treats as +0.
    let d = dot.abs();
    let theta = d.acos_unit();
    let sin_theta = theta.sin_quadrant();
    let near = d.gt(F32x4::splat(1.0 - f32::EPSILON));
    let s0 = near.select(one - t, ((one - t) * theta).sin_quadrant() / sin_theta);
    let s1 = near.select(t, (t * theta).sin_quadrant() / sin_theta);
    // (−q₁)·s₁ for the short arc, exactly as the scalar slerp negates q₁ first.
    core::array::from_fn(|c| from[c] * s0 + to[c].negate_where(flip) * s1)
}

/// [`Quat::nlerp`](crate::Quat::nlerp) of four pairs, lane by lane: normalise((1 − t)·q₀ ±
/// t·q₁), the sign the dot product's, with the scalar form's sums in pairs and its division
/// by the norm, so the same bits.
#[inline(always)]
pub(crate) fn nlerp4(from: Quat4, to: Quat4, t: F32x4) -> Quat4 {
    let pairwise = |v: Quat4| (v[0] + v[1]) + (v[2] + v[3]);
    let dot = pairwise(core::array::from_fn(|c| from[c] * to[c]));
    let keep = F32x4::splat(1.0) - t;
    let sum: Quat4 = core::array::from_fn(|c| from[c] * keep + to[c].negate_by_sign_of(dot) * t);
    let norm = pairwise(sum.map(|c| c * c)).sqrt();
    sum.map(|c| c / norm)
}

impl F32x4 {
    /// `acos(x)` lane by lane for `x` in [0, 1] (clamped there first): the scalar
    /// `acos_unit`'s polynomial in its order of operations, so the same bits.
    #[inline(always)]
    pub(crate) fn acos_unit(self) -> Self {
        let s = Self::splat;
        let x = self.clamp_unit();
        let root = (s(1.0) - x).sqrt();
        #[allow(clippy::approx_constant)]
        let poly = ((((((s(-0.001_262_491_1) * x + s(0.006_670_09)) * x - s(0.017_088_126)) * x
            + s(0.030_891_88))
            * x
            - s(0.050_174_303))
            * x
            + s(0.088_978_99))
            * x
            - s(0.214_598_8))
            * x
            + s(1.570_796_3);
        root * poly
    }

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
        assert_eq!(bits((va / vb).to_array()), each(|x, y| x / y));
        assert_eq!(bits((-va).to_array()), each(|x, _| -x));
        assert_eq!(
            bits(vb.abs().sqrt().to_array()),
            each(|_, y| y.abs().sqrt())
        );
        let signed = [0.3f32, -0.0, 0.0, f32::NAN, -2.0, 1.5, 1.0, -1.0];
        for four in signed.chunks(4) {
            let v = F32x4::from_array(four.try_into().unwrap());
            let lane_by_lane = |f: fn(f32) -> f32| bits(core::array::from_fn(|i| f(four[i])));
            assert_eq!(
                bits(v.positive_or_zero().to_array()),
                lane_by_lane(|x| if x > 0.0 { x } else { 0.0 })
            );
            assert_eq!(
                bits(v.clamp_unit().to_array()),
                lane_by_lane(|x| x.clamp(0.0, 1.0))
            );
            let flip = v.lt(F32x4::splat(0.0));
            assert_eq!(
                bits(v.negate_where(flip).to_array()),
                lane_by_lane(|x| if x < 0.0 { -x } else { x })
            );
            assert_eq!(flip.lanes(), core::array::from_fn(|i| four[i] < 0.0));
            assert_eq!(
                bits(F32x4::splat(2.0).negate_by_sign_of(v).to_array()),
                lane_by_lane(|x| if x.is_sign_negative() { -2.0 } else { 2.0 })
            );
            assert_eq!(
                v.gt(F32x4::splat(0.0)).lanes(),
                core::array::from_fn(|i| four[i] > 0.0)
            );
        }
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
    fn four_lane_nlerp_and_slerp_are_the_scalar_ones_bit_for_bit() {
        let q = |deg: f32, axis: Vec3| Quat::from_axis_angle(axis.normalize(), deg.to_radians());
        // Both hemispheres, equal and nearly equal pairs, a half turn apart.
        let from = [
            q(10.0, Vec3::Y),
            q(33.0, Vec3::new(1.0, 2.0, 3.0)),
            q(5.0, Vec3::X),
            q(0.0, Vec3::X),
        ];
        let to = [
            -q(40.0, Vec3::Y),
            from[1],
            q(5.0001, Vec3::X),
            q(179.0, Vec3::Y),
        ];
        let t = [0.05, 0.5, 0.9, 0.37];
        let columns =
            |quats: [Quat; 4]| F32x4::transpose(quats.map(|q| F32x4::from_array(q.to_array())));
        let rows = |lanes: Quat4| F32x4::transpose(lanes).map(|r| r.to_array().map(f32::to_bits));
        let fraction = F32x4::from_array(t);
        let nlerped = rows(nlerp4(columns(from), columns(to), fraction));
        let slerped = rows(slerp4(columns(from), columns(to), fraction));
        for lane in 0..4 {
            let bits = |q: Quat| q.to_array().map(f32::to_bits);
            assert_eq!(
                nlerped[lane],
                bits(from[lane].nlerp(to[lane], t[lane])),
                "nlerp {lane}"
            );
            assert_eq!(
                slerped[lane],
                bits(from[lane].slerp(to[lane], t[lane])),
                "slerp {lane}"
            );
        }
    }

    #[test]
    fn blocks_read_by_run_or_by_index_are_the_same_columns_and_write_back() {
        let vectors: Vec<Vec3> = (0..7)
            .map(|j| Vec3::new(j as f32, 10.0 + j as f32, 20.0 + j as f32))
            .collect();
        let quats: Vec<Quat> = (0..7)
            .map(|j| Quat::new(j as f32, 10.0 + j as f32, 20.0 + j as f32, 30.0 + j as f32))
            .collect();
        let floats: Vec<f32> = (0..7).map(|j| j as f32).collect();
        let blocks: Vec<Block4> = blocks_of(0..7).chain(blocks_of([0, 2, 4, 6])).collect();
        assert!(matches!(blocks[0], Block4::Run(Run(0))));
        assert!(matches!(blocks[1], Block4::Listed(Listed([4, 5, 6, 6]))));
        assert!(matches!(blocks[2], Block4::Listed(Listed([0, 2, 4, 6]))));
        for (block, at) in blocks
            .into_iter()
            .zip([[0, 1, 2, 3], [4, 5, 6, 6], [0, 2, 4, 6]])
        {
            with_block!(block, b => {
                let columns = b.vecs(&vectors);
                for (k, c) in columns.iter().enumerate() {
                    assert_eq!(c.to_array(), at.map(|j| 10.0 * k as f32 + j as f32), "{at:?}");
                }
                let q = b.quats(&quats);
                for (k, c) in q.iter().enumerate() {
                    assert_eq!(c.to_array(), at.map(|j| 10.0 * k as f32 + j as f32), "{at:?}");
                }
                assert_eq!(b.floats(&floats).to_array(), at.map(|j| j as f32));
                assert_eq!(b.joints(), at);
                let (mut v_back, mut q_back) = (vec![Vec3::ZERO; 7], vec![Quat::ZERO; 7]);
                b.put_vecs(columns, &mut v_back);
                b.put_quats(q, &mut q_back);
                for j in 0..7 {
                    let listed = at.contains(&j);
                    assert_eq!(v_back[j], if listed { vectors[j] } else { Vec3::ZERO });
                    assert_eq!(q_back[j], if listed { quats[j] } else { Quat::ZERO });
                }
            });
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
