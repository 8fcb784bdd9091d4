//! Playback of a compressed clip: per channel, the two kept keys around a time decoded and
//! interpolated. The encoder measures its choices through [`KeyDecoder`], [`keys_around`]
//! and [`between_keys`], so what it measured is what this gives.

use super::quantize::{
    KeyBlend, MAX_STRIDE_LOG2, SEGMENT, SegmentHeader, component_scale, key_weight, keys_around,
    rebuild_rotation, segment_len, stored_components,
};
use super::{AnimatedChannel, Channel, CompressedClip, bits};
use crate::math::{Quat, Vec3};
use crate::pose::sample::{DecodedKeys, DecodedPair};
use crate::pose::{ClipSource, LocalPose, PoseError, SamplingContext};
use crate::track::{Segment, TrackCursor};

/// One channel's keys in one segment, ready to decode: its header read once for the keys
/// a sample needs (two, usually).
#[derive(Clone, Copy, Debug)]
pub(super) struct KeyDecoder {
    raw: bool,
    rotation: bool,
    widths: [u32; 3],
    /// Bits a key takes.
    key_bits: u64,
    /// Per stored component, `low + q · scale`.
    low: [f32; 3],
    scale: [f32; 3],
    dropped: usize,
    negative: bool,
}

impl KeyDecoder {
    /// The decoder of `channel`'s keys under `header`.
    #[inline(always)]
    pub(super) fn new(channel: &AnimatedChannel, header: SegmentHeader) -> Self {
        let rotation = channel.channel == Channel::Rotation;
        let dropped = header.dropped();
        let widths = header.bits().map(u32::from);
        let mut decoder = Self {
            raw: header.is_raw(),
            rotation,
            widths,
            key_bits: header.key_bits(channel.raw_floats()),
            low: [0.0; 3],
            scale: [0.0; 3],
            dropped,
            negative: header.negative(),
        };
        if !decoder.raw {
            let of = stored_components(rotation, dropped);
            for (stored, &of) in of.iter().enumerate() {
                let range = (channel.min[of], channel.extent[of]);
                (decoder.low[stored], decoder.scale[stored]) =
                    component_scale(range, header.range[stored], widths[stored]);
            }
        }
        decoder
    }

    /// A key from its stored integers (a raw key's: its floats' bits): a rotation's w, x,
    /// y, z or a vector's x, y, z and 0.
    #[inline(always)]
    pub(super) fn value(&self, ints: [u32; 4]) -> [f32; 4] {
        if self.raw {
            return ints.map(f32::from_bits);
        }
        // Below 2¹⁶, so exactly an `i32`, whose conversion is one instruction.
        let c: [f32; 3] =
            std::array::from_fn(|i| self.low[i] + ints[i] as i32 as f32 * self.scale[i]);
        if self.rotation {
            rebuild_rotation(c, self.dropped, self.negative).to_array()
        } else {
            [c[0], c[1], c[2], 0.0]
        }
    }

    /// Key `key` of keys that start at bit `start` of `data`.
    #[inline(always)]
    pub(super) fn read(&self, data: &[u8], start: u64, key: usize) -> [f32; 4] {
        let at = start + key as u64 * self.key_bits;
        let mut ints = [0; 4];
        if self.raw {
            let floats = (self.key_bits / 32) as usize;
            for (i, int) in ints.iter_mut().take(floats).enumerate() {
                *int = bits::read(data, at + 32 * i as u64, 32) as u32;
            }
        } else {
            // Three components of at most 16 bits and the first's offset in its byte fit one
            // 64-bit read.
            let mut word = bits::read(data, at, self.key_bits as u32);
            for (int, width) in ints.iter_mut().zip(self.widths) {
                *int = (word & ((1u64 << width) - 1)) as u32;
                word >>= width;
            }
        }
        self.value(ints)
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
        self.sample_columns(t, cursor, None, None, output.columns_mut());
        Ok(())
    }

    /// [`sample`](Self::sample) into columns: every track into its own entry, or (`listed`)
    /// the listed `(track, entry)` pairs, each into its entry (the others are not decoded).
    /// With `decoded` (a sampling context's, sized for this clip), a channel between the
    /// same two keys as when it was last sampled reads them from there instead of decoding
    /// them again. The caller has checked the sizes.
    fn sample_columns(
        &self,
        t: f32,
        cursor: &mut TrackCursor,
        listed: Option<&[(u32, u32)]>,
        decoded: Option<&mut DecodedKeys>,
        (rotations, translations, scales): (&mut [Quat], &mut [Vec3], &mut [Vec3]),
    ) {
        // Per animated channel, its keys last decoded (none kept without a context).
        let pairs: &mut [DecodedPair] = match decoded {
            Some(keys) => {
                // Keys decoded from another clip (a context reused) say nothing of this one's.
                if keys.clip != self.id.0 {
                    keys.clip = self.id.0;
                    keys.channels.fill(DecodedPair::default());
                }
                &mut keys.channels
            }
            None => &mut [],
        };
        let mut put = |entry: usize, channel: Channel, c: [f32; 4]| {
            channel.put(
                (&mut *rotations, &mut *translations, &mut *scales),
                entry,
                c,
            );
        };
        // Where a track's values go: its own entry, or each entry it is listed for.
        let mut targets = Targets::new(listed);
        for &(track, channel, value) in &self.constants {
            targets.each(track, |entry| put(entry, channel, value));
        }
        if self.animated.is_empty() {
            return;
        }
        let (sample, on_sample) = match self.times.locate(t, cursor) {
            Segment::Key(i) => (i, true),
            Segment::Between { index, .. } => (index, false),
        };
        let segment = sample / SEGMENT;
        let local = sample % SEGMENT;
        let channels = self.animated.len();
        let samples = self.times.len();
        let here = segment_len(samples, segment);
        let next = segment + 1;
        let has_next = next < self.segment_starts.len();
        let next_len = if has_next {
            segment_len(samples, next)
        } else {
            0
        };
        let mut bit = self.segment_starts[segment];
        // The next segment's keys are read only by channels whose last kept key here is
        // before `t` (every channel at a segment's last sample, a sparse one anywhere): where
        // its channel's keys start there is summed only as far as one needs it.
        let mut next_bit = (
            0,
            if has_next {
                self.segment_starts[next]
            } else {
                0
            },
        );
        // The weight between two kept keys depends only on the stride: one division per
        // stride met, not per channel.
        let mut weights = [f32::NAN; MAX_STRIDE_LOG2 as usize + 1];
        let first = segment * SEGMENT;
        let row = &self.headers[segment * channels..(segment + 1) * channels];
        for (k, (channel, &header)) in self.animated.iter().zip(row).enumerate() {
            let keys_bits = header.keys_bits(here, channel.raw_floats());
            if !targets.wants(channel.track) {
                bit += keys_bits;
                continue;
            }
            let shift = header.stride_log2();
            let (from, to) = keys_around(local, 1 << shift, on_sample);
            let from_key = from >> shift;
            let value = if let Some(to) = to {
                // The pair is named by its first key's sample: the stride fixes the second.
                let named = u32::try_from(first + from + 1).unwrap_or(0);
                let kept = pairs.get_mut(k);
                let [a, b] = match kept {
                    Some(pair) if pair.from == named => pair.keys,
                    kept => {
                        let decoder = KeyDecoder::new(channel, header);
                        let a = decoder.read(&self.data, bit, from_key);
                        let b = if to < here {
                            decoder.read(&self.data, bit, from_key + 1)
                        } else {
                            let (summed, at) = &mut next_bit;
                            let next_row = &self.headers[next * channels..];
                            let before =
                                next_row[*summed..k].iter().zip(&self.animated[*summed..k]);
                            for (h, c) in before {
                                *at += h.keys_bits(next_len, c.raw_floats());
                            }
                            *summed = k;
                            KeyDecoder::new(channel, next_row[k]).read(&self.data, *at, 0)
                        };
                        if let Some(pair) = kept {
                            *pair = DecodedPair {
                                from: named,
                                keys: [a, b],
                            };
                        }
                        [a, b]
                    }
                };
                let w = &mut weights[usize::from(shift)];
                if w.is_nan() {
                    let (ta, tb) = (self.times.time(first + from), self.times.time(first + to));
                    *w = key_weight(t, ta, tb);
                }
                between_keys(channel, a, b, *w)
            } else {
                KeyDecoder::new(channel, header).read(&self.data, bit, from_key)
            };
            targets.each(channel.track, |entry| put(entry, channel.channel, value));
            bit += keys_bits;
        }
    }
}

/// Where sampling writes each track: its own entry, or the entries a list of `(track,
/// entry)` pairs names for it. A list in track order (a layer's covered tracks) is walked
/// alongside the tracks; any other order is searched.
struct Targets<'a> {
    listed: Option<&'a [(u32, u32)]>,
    in_order: bool,
    /// In a list in order: the first pair not yet behind the track sampled.
    next: usize,
}

impl<'a> Targets<'a> {
    fn new(listed: Option<&'a [(u32, u32)]>) -> Self {
        let in_order = listed.is_none_or(|l| l.windows(2).all(|w| w[0].0 <= w[1].0));
        Self {
            listed,
            in_order,
            next: 0,
        }
    }

    /// Whether `track` is written anywhere. Tracks are asked about in increasing order.
    #[inline(always)]
    fn wants(&mut self, track: u32) -> bool {
        let Some(listed) = self.listed else {
            return true;
        };
        if !self.in_order {
            return listed.iter().any(|p| p.0 == track);
        }
        while self.next < listed.len() && listed[self.next].0 < track {
            self.next += 1;
        }
        listed.get(self.next).is_some_and(|p| p.0 == track)
    }

    /// Calls `write` with each entry `track` goes to. In a list in order, its pairs are
    /// found by a binary search rather than a pass over the whole list per track.
    #[inline(always)]
    fn each(&mut self, track: u32, mut write: impl FnMut(usize)) {
        match self.listed {
            None => write(track as usize),
            Some(listed) => {
                let from = if self.in_order {
                    listed.partition_point(|p| p.0 < track)
                } else {
                    0
                };
                let pairs = listed[from..]
                    .iter()
                    .take_while(|p| !self.in_order || p.0 <= track);
                for pair in pairs.filter(|p| p.0 == track) {
                    write(pair.1 as usize);
                }
            }
        }
    }
}

impl crate::pose::sealed::Sealed for CompressedClip {}

impl ClipSource for CompressedClip {
    #[inline]
    fn track_count(&self) -> usize {
        self.len()
    }

    #[inline]
    fn decoded_channels(&self) -> usize {
        self.animated.len()
    }

    fn sample_into_columns(
        &self,
        t: f32,
        listed: Option<&[(u32, u32)]>,
        context: &mut SamplingContext,
        columns: (&mut [Quat], &mut [Vec3], &mut [Vec3]),
    ) {
        // One cursor serves every track: they share the sample times.
        let mut spare = TrackCursor::default();
        let cursor = context
            .cursors
            .first_mut()
            .map_or(&mut spare, |c| &mut c[0]);
        self.sample_columns(t, cursor, listed, Some(&mut context.decoded), columns);
    }
}
