//! How one channel's keys in one segment are stored: a header (bit rate, stride, the
//! rotation's dropped component), the segment's range of each stored component within the
//! clip's, and each key's components as integers over that range. The encoder and the
//! sampler both dequantise through the functions here, so what the encoder measured is what
//! playback gives, bit for bit.

use crate::math::{Quat, Vec3};

/// Samples a segment holds (the last one may hold fewer).
pub(super) const SEGMENT: usize = 16;

/// The most bits a quantised component takes (each takes 0 to this many, its own).
pub(super) const MOST_BITS: u8 = 16;

/// In the first component's bit rate: the key is stored as its `f32`s (a rotation's four,
/// a vector's three), for a channel that no quantisation meets the budget on.
pub(super) const RAW: u8 = MOST_BITS + 1;

/// The strides a segment's keys can be kept at, as powers of two: every sample (1) up to
/// only the segment's first (16), the samples between interpolated from the kept ones.
pub(super) const MAX_STRIDE_LOG2: u8 = 4;

/// What one channel stores for one segment: 9 bytes in a file.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(super) struct SegmentHeader {
    /// Each stored component's bit rate (0 to [`MOST_BITS`], or [`RAW`] in the first),
    /// the stride (log₂), the rotation's dropped component and whether it is negative:
    /// 3 × 5 + 3 + 2 + 1 bits.
    packed: u32,
    /// Per stored component, the segment's minimum and extent as 255ths of the clip's range
    /// (minimum rounded down, extent up, so the segment's values lie within).
    pub(super) range: [[u8; 2]; 3],
}

impl SegmentHeader {
    /// A header of these fields: each component's bits (`[RAW, _, _]` for raw keys).
    pub(super) fn new(bits: [u8; 3], stride_log2: u8, dropped: u8, negative: bool) -> Self {
        let packed = u32::from(bits[0] & 0x1f)
            | (u32::from(bits[1] & 0x1f) << 5)
            | (u32::from(bits[2] & 0x1f) << 10)
            | (u32::from(stride_log2 & 0x7) << 15)
            | (u32::from(dropped & 0x3) << 18)
            | (u32::from(negative) << 20);
        Self {
            packed,
            range: [[0; 2]; 3],
        }
    }

    /// A header of raw keys at a stride.
    pub(super) fn raw(stride_log2: u8) -> Self {
        Self::new([RAW, 0, 0], stride_log2, 0, false)
    }

    /// Each stored component's bit rate.
    #[inline(always)]
    pub(super) fn bits(self) -> [u8; 3] {
        [0, 5, 10].map(|shift| ((self.packed >> shift) & 0x1f) as u8)
    }

    /// Whether the keys are stored as their floats.
    #[inline(always)]
    pub(super) fn is_raw(self) -> bool {
        (self.packed & 0x1f) as u8 == RAW
    }

    /// The bit fields as a file stores them: three bytes, least significant first.
    pub(super) fn packed_bytes(self) -> [u8; 3] {
        let [a, b, c, _] = self.packed.to_le_bytes();
        [a, b, c]
    }

    /// A header of the bit fields a file stored (its ranges 0).
    pub(super) fn from_packed_bytes([a, b, c]: [u8; 3]) -> Self {
        Self {
            packed: u32::from_le_bytes([a, b, c, 0]),
            range: [[0; 2]; 3],
        }
    }

    /// The stride: keys are kept at every `stride`-th sample of the segment.
    #[inline(always)]
    pub(super) fn stride(self) -> usize {
        1 << ((self.packed >> 15) & 0x7)
    }

    /// log₂ of the stride.
    pub(super) fn stride_log2(self) -> u8 {
        ((self.packed >> 15) & 0x7) as u8
    }

    /// The rotation component (w, x, y, z) rebuilt from the other three.
    #[inline(always)]
    pub(super) fn dropped(self) -> usize {
        ((self.packed >> 18) & 0x3) as usize
    }

    /// Whether that component is negative.
    #[inline(always)]
    pub(super) fn negative(self) -> bool {
        (self.packed >> 20) & 1 == 1
    }

    /// Bits one key takes: its three components' rates, or the raw floats (`raw_floats`: 4
    /// for a rotation, 3 for a vector).
    #[inline(always)]
    pub(super) fn key_bits(self, raw_floats: u32) -> u64 {
        if self.is_raw() {
            u64::from(32 * raw_floats)
        } else {
            self.bits().iter().map(|&b| u64::from(b)).sum()
        }
    }

    /// Bits all the keys a segment of `len` samples keeps take: where the next channel's
    /// keys start.
    #[inline(always)]
    pub(super) fn keys_bits(self, len: usize, raw_floats: u32) -> u64 {
        self.kept(len) as u64 * self.key_bits(raw_floats)
    }

    /// Keys a segment of `len` samples keeps at this stride: its samples 0, stride,
    /// 2·stride, ... (a shift, not a division: the stride is a power of two).
    #[inline(always)]
    pub(super) fn kept(self, len: usize) -> usize {
        (len + self.stride() - 1) >> self.stride_log2()
    }
}

/// Samples segment `segment` of `samples` holds: [`SEGMENT`], or fewer in the last.
#[inline(always)]
pub(super) fn segment_len(samples: usize, segment: usize) -> usize {
    SEGMENT.min(samples - segment * SEGMENT)
}

/// The kept keys a value at sample `local` of a segment reads, keys kept every `stride`
/// samples (a power of two, so a mask finds them, not a division): the local sample of the
/// key at or before it, and of the next key (`None` where the time is on a kept key, which
/// alone gives the value). That next sample is the segment's length where the key is the
/// next segment's first. What playback and the encoder's measurements both pick.
#[inline(always)]
pub(super) fn keys_around(local: usize, stride: usize, on_sample: bool) -> (usize, Option<usize>) {
    let from = local & !(stride - 1);
    (from, (!on_sample || from != local).then_some(from + stride))
}

/// A segment's range of a component as 255ths of the clip's (`min`, `extent`): the minimum
/// rounded down and the extent up so that `low..=high` lies within what they give back.
pub(super) fn segment_range(min: f32, extent: f32, low: f32, high: f32) -> [u8; 2] {
    if extent <= 0.0 {
        return [0, 0];
    }
    let mut start = (((low - min) / extent) * 255.0).floor().clamp(0.0, 255.0) as u8;
    while start > 0 && range_start(min, extent, start) > low {
        start -= 1;
    }
    let from = range_start(min, extent, start);
    let mut size = (((high - from) / extent) * 255.0).ceil().clamp(0.0, 255.0) as u8;
    while size < 255 && from + range_size(extent, size) < high {
        size += 1;
    }
    [start, size]
}

/// Where a segment's range of a component starts: `min + extent · start / 255`.
#[inline(always)]
fn range_start(min: f32, extent: f32, start: u8) -> f32 {
    min + extent * (f32::from(start) * (1.0 / 255.0))
}

/// How wide a segment's range of a component is: `extent · size / 255`.
#[inline(always)]
fn range_size(extent: f32, size: u8) -> f32 {
    extent * (f32::from(size) * (1.0 / 255.0))
}

/// The largest integer of `bits` bits, and its reciprocal: a table, since a division per
/// component was a third of decoding a key.
#[inline(always)]
fn steps(bits: u32) -> (u32, f32) {
    const RECIPROCALS: [f32; 33] = {
        let mut table = [0.0; 33];
        let mut bits = 1;
        while bits < 33 {
            table[bits] = 1.0 / ((1u64 << bits) - 1) as f32;
            bits += 1;
        }
        table
    };
    let top = ((1u64 << bits) - 1) as u32;
    (top, RECIPROCALS[bits as usize & 31])
}

/// `value` as an integer of `bits` bits over the segment's range of its component.
pub(super) fn quantize(value: f32, (min, extent): (f32, f32), range: [u8; 2], bits: u32) -> u32 {
    let (low, size) = (
        range_start(min, extent, range[0]),
        range_size(extent, range[1]),
    );
    let (top, _) = steps(bits);
    if size <= 0.0 {
        return 0;
    }
    (((value - low) / size) * top as f32)
        .round()
        .clamp(0.0, top as f32) as u32
}

/// How a segment's integers of `bits` bits map back to a component: `low + q · scale`.
/// No bits stand for the middle of the range (scale 0).
#[inline(always)]
pub(super) fn component_scale((min, extent): (f32, f32), range: [u8; 2], bits: u32) -> (f32, f32) {
    let (low, size) = (
        range_start(min, extent, range[0]),
        range_size(extent, range[1]),
    );
    if bits == 0 {
        (low + 0.5 * size, 0.0)
    } else {
        (low, size * steps(bits).1)
    }
}

/// A rotation from the three components other than `dropped` (in w, x, y, z order), the
/// dropped one rebuilt as ±√(1 − Σ others²), which makes it unit; only where the
/// quantisation's rounding leaves the others' squares summing past 1 is it normalised.
#[inline(always)]
pub(super) fn rebuild_rotation(others: [f32; 3], dropped: usize, negative: bool) -> Quat {
    let sum = others[0] * others[0] + others[1] * others[1] + others[2] * others[2];
    let rebuilt = (1.0 - sum).max(0.0).sqrt();
    let rebuilt = if negative { -rebuilt } else { rebuilt };
    let [a, b, c] = others;
    let q = match dropped {
        0 => [rebuilt, a, b, c],
        1 => [a, rebuilt, b, c],
        2 => [a, b, rebuilt, c],
        _ => [a, b, c, rebuilt],
    };
    let q = Quat::from_array(q);
    if sum > 1.0 {
        q.try_normalize().unwrap_or(Quat::IDENTITY)
    } else {
        q
    }
}

/// Which of a value's components a segment stores, in order: a rotation's three but the
/// `dropped` one (in w, x, y, z order), a vector's three.
#[inline(always)]
pub(super) fn stored_components(rotation: bool, dropped: usize) -> [usize; 3] {
    const OF: [[usize; 3]; 5] = [[1, 2, 3], [0, 2, 3], [0, 1, 3], [0, 1, 2], [0, 1, 2]];
    OF[if rotation { dropped.min(3) } else { 4 }]
}

/// How a compressed channel goes from one kept key to the next.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum KeyBlend {
    /// Holds the earlier key.
    Step,
    /// Normalised lerp (rotations) or lerp (vectors).
    Linear,
    /// Spherical lerp.
    Slerp,
    /// [`Quat::fast_slerp`].
    FastSlerp,
}

impl KeyBlend {
    /// The four, in the order a file numbers them.
    pub(super) const ALL: [Self; 4] = [Self::Step, Self::Linear, Self::Slerp, Self::FastSlerp];

    /// A rotation `w` of the way from `a` to `b`.
    #[inline(always)]
    pub(super) fn rotation(self, a: Quat, b: Quat, w: f32) -> Quat {
        match self {
            Self::Step => a,
            Self::Linear => a.nlerp(b, w),
            Self::Slerp => a.slerp(b, w),
            Self::FastSlerp => a.fast_slerp(b, w),
        }
    }

    /// A vector `w` of the way from `a` to `b`.
    #[inline(always)]
    pub(super) fn vector(self, a: Vec3, b: Vec3, w: f32) -> Vec3 {
        match self {
            Self::Step => a,
            _ => a.lerp(b, w),
        }
    }
}

/// How far `t` is from kept key time `ta` to `tb`: what sampling and the encoder's
/// measurements both interpolate by.
#[inline(always)]
pub(super) fn key_weight(t: f32, ta: f32, tb: f32) -> f32 {
    let span = tb - ta;
    if span > 0.0 {
        ((t - ta) / span).clamp(0.0, 1.0)
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_header_keeps_its_fields() {
        for (bits, stride, dropped, negative) in [
            ([0, 0, 0], 0, 0, false),
            ([16, 3, 0], 4, 3, true),
            ([7, 12, 1], 2, 1, true),
        ] {
            let h = SegmentHeader::new(bits, stride, dropped, negative);
            assert_eq!(
                (h.bits(), h.stride_log2(), h.dropped() as u8, h.negative()),
                (bits, stride, dropped, negative)
            );
            assert_eq!(h.stride(), 1 << stride);
            assert!(!h.is_raw());
            assert_eq!(
                h.key_bits(4),
                bits.iter().map(|&b| u64::from(b)).sum::<u64>()
            );
        }
        let raw = SegmentHeader::raw(2);
        assert!(raw.is_raw() && raw.stride() == 4);
        assert_eq!((raw.key_bits(4), raw.key_bits(3)), (128, 96));
    }

    #[test]
    fn a_segment_range_holds_its_values_and_quantised_values_land_within_half_a_step() {
        let (min, extent) = (-0.8, 1.5);
        for (low, high) in [(-0.8, 0.7), (-0.31, -0.3), (0.1, 0.6999), (0.2, 0.2)] {
            let range = segment_range(min, extent, low, high);
            let from = range_start(min, extent, range[0]);
            assert!(
                from <= low && from + range_size(extent, range[1]) >= high,
                "{low} {high}"
            );
            for bits in [3, 8, 16] {
                let size = range_size(extent, range[1]);
                for k in 0..=10 {
                    let v = low + (high - low) * k as f32 / 10.0;
                    let (low, scale) = component_scale((min, extent), range, bits);
                    let back = low + quantize(v, (min, extent), range, bits) as f32 * scale;
                    let half_step = 0.5 * size / ((1u32 << bits) - 1) as f32;
                    assert!(
                        (back - v).abs() <= half_step * 1.001 + 1e-7,
                        "{v} {back} {bits}"
                    );
                }
            }
        }
    }

    #[test]
    fn a_rotation_rebuilt_from_three_components_is_the_rotation() {
        let q = Quat::from_axis_angle(Vec3::new(1.0, 2.0, -0.5).normalize(), 2.5);
        let c = q.to_array();
        for dropped in 0..4 {
            let others = stored_components(true, dropped).map(|i| c[i]);
            let back = rebuild_rotation(others, dropped, c[dropped] < 0.0);
            assert!(back.dot(q) > 1.0 - 1e-6, "{dropped}: {back:?} {q:?}");
        }
    }
}
