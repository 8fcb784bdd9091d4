//! Playback of a compressed clip: per channel, the two kept keys around a time decoded and
//! interpolated. The encoder measures its choices through [`key_value`] and
//! [`between_keys`], so what it measured is what this gives.

use super::quantize::{
    BITS, KeyBlend, SEGMENT, SegmentHeader, dequantize, kept, key_weight, rebuild_rotation,
};
use super::{AnimatedChannel, Channel, CompressedClip, bits};
use crate::math::{Quat, Vec3};
use crate::pose::{LocalPose, PoseError};
use crate::track::{Segment, TrackCursor};

/// A key from its stored integers (a raw key's: its floats' bits): a rotation's w, x, y, z
/// or a vector's x, y, z and 0.
#[inline(always)]
pub(super) fn key_value(
    channel: &AnimatedChannel,
    header: SegmentHeader,
    ints: [u32; 4],
) -> [f32; 4] {
    let Some(&bits) = BITS.get(usize::from(header.bits())) else {
        return ints.map(f32::from_bits);
    };
    let component = |stored: usize, of: usize| {
        let range = (channel.min[of], channel.extent[of]);
        dequantize(ints[stored], range, header.range[stored], bits)
    };
    if channel.channel == Channel::Rotation {
        let dropped = header.dropped();
        let mut others = [0.0; 3];
        for (stored, of) in (0..4).filter(|&c| c != dropped).enumerate() {
            others[stored] = component(stored, of);
        }
        rebuild_rotation(others, dropped, header.negative()).to_array()
    } else {
        [component(0, 0), component(1, 1), component(2, 2), 0.0]
    }
}

/// `w` of the way from key `a` to key `b` of a channel, by its interpolation.
#[inline(always)]
pub(super) fn between_keys(
    channel: &AnimatedChannel,
    a: [f32; 4],
    b: [f32; 4],
    w: f32,
) -> [f32; 4] {
    blend(channel.channel, channel.blend, a, b, w)
}

/// [`between_keys`] by a channel's kind and interpolation.
#[inline(always)]
pub(super) fn blend(
    channel: Channel,
    blend: KeyBlend,
    a: [f32; 4],
    b: [f32; 4],
    w: f32,
) -> [f32; 4] {
    if channel == Channel::Rotation {
        blend
            .rotation(Quat::from_array(a), Quat::from_array(b), w)
            .to_array()
    } else {
        let v = |c: [f32; 4]| Vec3::new(c[0], c[1], c[2]);
        let r = blend.vector(v(a), v(b), w);
        [r.x, r.y, r.z, 0.0]
    }
}

impl CompressedClip {
    /// Samples every track at time `t` into `output`: track `i`'s animated and constant
    /// channels into joint `i`; its default and absent channels (and joints past the
    /// tracks) keep what `output` holds, so fill it with the rest pose once. Before the
    /// first sample (or for a NaN `t`) the first, after the last the last. `cursor` makes
    /// forward and backward playback find the samples around `t` in O(1) where they are
    /// listed; evenly spaced ones are found by one division whatever the cursor.
    ///
    /// Contract: `output` holds at least [`len`](Self::len) joints. No allocation.
    ///
    /// # Errors
    /// [`PoseError::TooShort`] when `output` is smaller than the clip; nothing is written.
    pub fn sample(
        &self,
        t: f32,
        cursor: &mut TrackCursor,
        output: &mut LocalPose,
    ) -> Result<(), PoseError> {
        if output.len() < self.len() {
            return Err(PoseError::TooShort {
                job: "sample compressed",
                what: "the output pose",
                needed: self.len(),
                got: output.len(),
            });
        }
        let (rotations, translations, scales) = output.columns_mut();
        let mut put = |track: u32, channel: Channel, c: [f32; 4]| {
            let track = track as usize;
            match channel {
                Channel::Rotation => rotations[track] = Quat::from_array(c),
                Channel::Translation => translations[track] = Vec3::new(c[0], c[1], c[2]),
                Channel::Scale => scales[track] = Vec3::new(c[0], c[1], c[2]),
            }
        };
        for &(track, channel, value) in &self.constants {
            put(track, channel, value);
        }
        if self.animated.is_empty() {
            return Ok(());
        }
        let (sample, on_sample) = match self.times.locate(t, cursor) {
            Segment::Key(i) => (i, true),
            Segment::Between { index, .. } => (index, false),
        };
        let segment = sample / SEGMENT;
        let local = sample % SEGMENT;
        let channels = self.animated.len();
        let here = self.segment_len(segment);
        let next = segment + 1;
        let has_next = next < self.segment_starts.len();
        let next_len = if has_next { self.segment_len(next) } else { 0 };
        let mut bit = self.segment_starts[segment];
        let mut next_bit = if has_next {
            self.segment_starts[next]
        } else {
            0
        };
        let first = segment * SEGMENT;
        for (k, channel) in self.animated.iter().enumerate() {
            let header = self.headers[segment * channels + k];
            let floats = channel.raw_floats();
            let stride = header.stride();
            let from = local - local % stride;
            let value = if on_sample && from == local {
                self.key(channel, header, bit, from / stride)
            } else {
                let to = from + stride;
                let a = self.key(channel, header, bit, from / stride);
                let b = if to < here {
                    self.key(channel, header, bit, to / stride)
                } else {
                    let next_header = self.headers[next * channels + k];
                    self.key(channel, next_header, next_bit, 0)
                };
                let (ta, tb) = (self.times.time(first + from), self.times.time(first + to));
                between_keys(channel, a, b, key_weight(t, ta, tb))
            };
            put(channel.track, channel.channel, value);
            bit += kept(here, stride) as u64 * header.key_bits(floats);
            if has_next {
                let next_header = self.headers[next * channels + k];
                next_bit +=
                    kept(next_len, next_header.stride()) as u64 * next_header.key_bits(floats);
            }
        }
        Ok(())
    }

    /// Samples in segment `segment`.
    #[inline(always)]
    fn segment_len(&self, segment: usize) -> usize {
        SEGMENT.min(self.times.len() - segment * SEGMENT)
    }

    /// Kept key `key` of a channel whose keys in a segment start at bit `start`.
    #[inline(always)]
    fn key(
        &self,
        channel: &AnimatedChannel,
        header: SegmentHeader,
        start: u64,
        key: usize,
    ) -> [f32; 4] {
        let floats = channel.raw_floats();
        let at = start + key as u64 * header.key_bits(floats);
        let mut ints = [0; 4];
        match BITS.get(usize::from(header.bits())) {
            Some(&width) => {
                // Three components of at most 16 bits and the first's offset in its byte fit
                // one 64-bit read.
                let word = bits::read(&self.data, at, 3 * width);
                let mask = (1u64 << width) - 1;
                for (i, int) in ints.iter_mut().take(3).enumerate() {
                    *int = ((word >> (width * i as u32)) & mask) as u32;
                }
            }
            None => {
                for (i, int) in ints.iter_mut().take(floats as usize).enumerate() {
                    *int = bits::read(&self.data, at + 32 * i as u64, 32) as u32;
                }
            }
        }
        key_value(channel, header, ints)
    }
}
