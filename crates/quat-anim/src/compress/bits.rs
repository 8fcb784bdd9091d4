//! The bit stream a compressed clip's keys are packed in: values of 1 to 57 bits, least
//! significant bit first, read back with one unaligned load each.

/// Bytes of zeros after the last value, so that every read loads eight whole bytes.
pub(super) const PADDING: usize = 8;

/// Writes values of a few bits each, back to back.
#[derive(Clone, Debug, Default)]
pub(super) struct BitWriter {
    bytes: Vec<u8>,
    len: u64,
}

impl BitWriter {
    /// Bits written so far: where the next value starts.
    pub(super) fn position(&self) -> u64 {
        self.len
    }

    /// Appends the low `width` bits of `value` (`width` at most 57).
    pub(super) fn push(&mut self, value: u64, width: u32) {
        debug_assert!(width <= 57, "a read loads 64 bits from a byte boundary");
        let mut value = value & mask(width);
        let mut left = width;
        while left > 0 {
            let byte = (self.len / 8) as usize;
            if byte == self.bytes.len() {
                self.bytes.push(0);
            }
            let shift = (self.len % 8) as u32;
            let take = (8 - shift).min(left);
            self.bytes[byte] |= ((value & mask(take)) << shift) as u8;
            value >>= take;
            left -= take;
            self.len += u64::from(take);
        }
    }

    /// The stream, padded for [`read`].
    pub(super) fn finish(mut self) -> Vec<u8> {
        self.bytes.extend_from_slice(&[0; PADDING]);
        self.bytes
    }
}

/// The low `width` bits set.
#[inline(always)]
fn mask(width: u32) -> u64 {
    if width >= 64 {
        u64::MAX
    } else {
        (1 << width) - 1
    }
}

/// The `width`-bit value (at most 57) that starts `bit` bits into `bytes`, a stream from
/// [`BitWriter::finish`]. A read past the stream gives 0 rather than panicking.
#[inline(always)]
pub(super) fn read(bytes: &[u8], bit: u64, width: u32) -> u64 {
    let start = (bit / 8) as usize;
    let word = match bytes.get(start..start + 8) {
        Some(word) => u64::from_le_bytes(word.try_into().unwrap_or([0; 8])),
        None => 0,
    };
    (word >> (bit % 8)) & mask(width)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_of_every_width_read_back_at_every_offset() {
        let mut writer = BitWriter::default();
        let mut written = Vec::new();
        let mut seed = 0x9e37_79b9_7f4a_7c15_u64;
        for width in (1..=57).chain(1..=57).chain([3, 16, 32, 5, 7]) {
            seed = seed.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
            let value = seed & mask(width);
            written.push((writer.position(), width, value));
            writer.push(value, width);
        }
        let bytes = writer.finish();
        for (at, width, value) in written {
            assert_eq!(read(&bytes, at, width), value, "{width} bits at bit {at}");
        }
        // Past the end: zeros, no panic.
        assert_eq!(read(&bytes, (bytes.len() as u64) * 8, 16), 0);
    }
}
