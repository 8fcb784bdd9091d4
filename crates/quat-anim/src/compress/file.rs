//! The `*.qanim.bin` file: a compressed clip as bytes, and back. Little-endian throughout:
//!
//! ```text
//! "QANIMBIN" version:u16 flags:u16 joints:u32 source_samples:u32 tracks:u32
//! names: u32 per track, the FNV-1a hash of its joint's name
//! times: 0 start:f32 step:f32 count:u32 | 1 count:u32 time:f32 × count
//! forms: u8 × 3 per track (0 absent, 1 default, 2 constant, 3 animated)
//! constants: count:u32, each track:u32 channel:u8 value:f32 × (4 rotation | 3 vector)
//! animated: count:u32, each track:u32 channel:u8 blend:u8 (bit 7: halves) min × n extent × n
//!   (each f32, or with bit 7 a half float)
//! segments: count:u32 start:u32 × count (bits into the keys)
//! headers: 9 bytes per segment and animated channel (3 of bit fields, 6 of ranges)
//! keys: length:u32 bytes × length
//! annotations (version 2): duration:f32, markers: count:u32, each name time:f32,
//!   root motion: 0 | 1 name start:f32 × 3 velocity:f32 × 3 turn_rate:f32
//!   (a name: length:u16 then that many bytes of UTF-8)
//! checksum: u32, CRC-32 (IEEE) of every byte before it
//! ```
//!
//! Loading checks the checksum first, then every size against the bytes left before it
//! allocates, then everything sampling relies on (forms against the tables, sample times,
//! header fields, where each segment's keys start, raw keys finite), so a clip that loads
//! samples without panicking.

use super::bits::PADDING;
use super::decode::KeyDecoder;
use super::grid::SampleTimes;
use super::quantize::{KeyBlend, MAX_STRIDE_LOG2, MOST_BITS, SEGMENT, SegmentHeader, segment_len};
use super::{AnimatedChannel, Channel, ChannelForm, ClipAnnotations, CompressedClip};
use crate::math::Vec3;
use crate::root_motion::RootMotion;

/// The first bytes of every compressed clip file.
pub const MAGIC: [u8; 8] = *b"QANIMBIN";

/// The file version this build writes. It reads this one and version 1 (which has no
/// annotations: its clips last until their last sample and have no markers or root
/// motion).
pub const VERSION: u16 = 2;

/// Why bytes are not a compressed clip.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ClipFileError {
    /// The bytes do not start with [`MAGIC`].
    #[error("not a compressed clip: it starts with {found:?}, not \"QANIMBIN\"")]
    NotAClip {
        /// Its first bytes (fewer where it is shorter).
        found: Vec<u8>,
    },
    /// A version this build does not read.
    #[error("a compressed clip of version {found}; this build reads versions 1 to {VERSION}")]
    Version {
        /// The file's version.
        found: u16,
    },
    /// The checksum does not match: the file is damaged.
    #[error(
        "the checksum is {stored:#010x} but the contents give {computed:#010x}: the file is damaged"
    )]
    Checksum {
        /// What the file says.
        stored: u32,
        /// What its bytes give.
        computed: u32,
    },
    /// A field that breaks the format.
    #[error("at byte {at}: {what}")]
    Malformed {
        /// Where the field starts.
        at: usize,
        /// What is wrong with it.
        what: String,
    },
}

/// CRC-32 (IEEE 802.3, reflected, as zip and PNG use).
#[must_use]
pub fn crc32(bytes: &[u8]) -> u32 {
    const TABLE: [u32; 256] = {
        let mut table = [0u32; 256];
        let mut i = 0;
        while i < 256 {
            let mut c = i as u32;
            let mut k = 0;
            while k < 8 {
                c = if c & 1 != 0 {
                    0xedb8_8320 ^ (c >> 1)
                } else {
                    c >> 1
                };
                k += 1;
            }
            table[i] = c;
            i += 1;
        }
        table
    };
    !bytes.iter().fold(!0u32, |c, &b| {
        TABLE[((c ^ u32::from(b)) & 0xff) as usize] ^ (c >> 8)
    })
}

impl Channel {
    fn code(self) -> u8 {
        super::code_of(&Self::ALL, self)
    }

    fn from_code(code: u8) -> Option<Self> {
        super::from_code(&Self::ALL, code)
    }
}

impl ChannelForm {
    fn code(self) -> u8 {
        super::code_of(&Self::ALL, self)
    }

    fn from_code(code: u8) -> Option<Self> {
        super::from_code(&Self::ALL, code)
    }
}

impl KeyBlend {
    fn code(self) -> u8 {
        super::code_of(&Self::ALL, self)
    }

    fn from_code(code: u8) -> Option<Self> {
        super::from_code(&Self::ALL, code)
    }
}

impl CompressedClip {
    /// The clip as a `*.qanim.bin` file's bytes ([`byte_size`](Self::byte_size) of them).
    #[must_use]
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(self.byte_size());
        out.extend_from_slice(&MAGIC);
        out.extend_from_slice(&VERSION.to_le_bytes());
        out.extend_from_slice(&0u16.to_le_bytes());
        let u32_of = |n: usize| u32::try_from(n).unwrap_or(u32::MAX).to_le_bytes();
        out.extend_from_slice(&u32_of(self.joints));
        out.extend_from_slice(&u32_of(self.source_samples));
        out.extend_from_slice(&u32_of(self.forms.len()));
        for hash in &self.names {
            out.extend_from_slice(&hash.to_le_bytes());
        }
        match &self.times {
            SampleTimes::Even { start, step, count } => {
                out.push(0);
                out.extend_from_slice(&start.to_le_bytes());
                out.extend_from_slice(&step.to_le_bytes());
                out.extend_from_slice(&count.to_le_bytes());
            }
            SampleTimes::Listed(times) => {
                out.push(1);
                out.extend_from_slice(&u32_of(times.len()));
                times
                    .iter()
                    .for_each(|t| out.extend_from_slice(&t.to_le_bytes()));
            }
        }
        for forms in &self.forms {
            out.extend(forms.iter().map(|f| f.code()));
        }
        out.extend_from_slice(&u32_of(self.constants.len()));
        for (track, channel, value) in &self.constants {
            out.extend_from_slice(&track.to_le_bytes());
            out.push(channel.code());
            value[..channel.floats()]
                .iter()
                .for_each(|v| out.extend_from_slice(&v.to_le_bytes()));
        }
        out.extend_from_slice(&u32_of(self.animated.len()));
        for a in &self.animated {
            out.extend_from_slice(&a.track.to_le_bytes());
            out.push(a.channel.code());
            out.push(a.blend.code() | if a.half { 0x80 } else { 0 });
            let n = a.channel.floats();
            for v in a.min[..n].iter().chain(&a.extent[..n]) {
                if a.half {
                    // Exactly a half (the encoder rounded it to one): its own bits.
                    out.extend_from_slice(&super::half::floor(*v).to_le_bytes());
                } else {
                    out.extend_from_slice(&v.to_le_bytes());
                }
            }
        }
        out.extend_from_slice(&u32_of(self.segment_starts.len()));
        for &start in &self.segment_starts {
            out.extend_from_slice(&u32::try_from(start).unwrap_or(u32::MAX).to_le_bytes());
        }
        for header in &self.headers {
            out.extend_from_slice(&header.packed_bytes());
            header.range.iter().for_each(|r| out.extend_from_slice(r));
        }
        let keys = &self.data[..self.data.len() - PADDING];
        out.extend_from_slice(&u32_of(keys.len()));
        out.extend_from_slice(keys);
        write_annotations(&self.annotations, &mut out);
        let checksum = crc32(&out);
        out.extend_from_slice(&checksum.to_le_bytes());
        out
    }

    /// A clip from a `*.qanim.bin` file's bytes.
    ///
    /// # Errors
    /// [`ClipFileError`] naming what is wrong and at which byte: not a clip, another
    /// version, a damaged file (the checksum), or a field that breaks the format. Nothing
    /// panics and nothing is allocated beyond what the bytes hold.
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, ClipFileError> {
        if bytes.get(..MAGIC.len()) != Some(&MAGIC[..]) {
            return Err(ClipFileError::NotAClip {
                found: bytes.iter().take(MAGIC.len()).copied().collect(),
            });
        }
        let mut r = Reader {
            bytes,
            at: MAGIC.len(),
        };
        let version = r.u16("the version")?;
        if !(1..=VERSION).contains(&version) {
            return Err(ClipFileError::Version { found: version });
        }
        let Some(body) = bytes.len().checked_sub(4).filter(|&n| n >= r.at) else {
            return r.malformed("the file ends before its checksum");
        };
        let stored = u32::from_le_bytes(bytes[body..].try_into().unwrap_or([0; 4]));
        let computed = crc32(&bytes[..body]);
        if stored != computed {
            return Err(ClipFileError::Checksum { stored, computed });
        }
        let mut r = Reader {
            bytes: &bytes[..body],
            at: r.at,
        };
        let _flags = r.u16("the flags")?;
        let joints = r.count("the joints", 0)?;
        let source_samples = r.count("the source samples", 0)?;
        let tracks = r.count("the tracks", 4 + 3)?;
        if tracks > joints {
            return r.malformed(format!("{tracks} tracks for {joints} joints"));
        }
        let mut names = Vec::with_capacity(tracks);
        for _ in 0..tracks {
            names.push(r.u32("a track's name hash")?);
        }
        let times = read_times(&mut r)?;
        let samples = times.len();

        let mut forms = Vec::with_capacity(tracks);
        for track in 0..tracks {
            let mut f = [ChannelForm::Absent; 3];
            for slot in &mut f {
                let code = r.u8("a channel's form")?;
                *slot = ChannelForm::from_code(code).ok_or_else(|| {
                    malformed(r.at - 1, format!("track {track}: form {code}, not 0 to 3"))
                })?;
            }
            forms.push(f);
        }

        let count = r.count("the constants", 5 + 12)?;
        let mut constants = Vec::with_capacity(count);
        for _ in 0..count {
            let at = r.at;
            let (track, channel) = r.track_channel(tracks)?;
            let mut value = [0.0; 4];
            for v in &mut value[..channel.floats()] {
                *v = r.finite("a constant's value")?;
            }
            if forms[track as usize][channel.index()] != ChannelForm::Constant {
                return Err(malformed(
                    at,
                    format!(
                        "a constant for track {track}'s {}, whose form is not constant",
                        channel.name()
                    ),
                ));
            }
            constants.push((track, channel, value));
        }

        let count = r.count("the animated channels", 6 + 12)?;
        let mut animated = Vec::with_capacity(count);
        for _ in 0..count {
            let at = r.at;
            let (track, channel) = r.track_channel(tracks)?;
            let code = r.u8("an interpolation")?;
            let half = code & 0x80 != 0;
            let blend = KeyBlend::from_code(code & 0x7f).ok_or_else(|| {
                malformed(
                    r.at - 1,
                    format!("interpolation {}, not 0 to 3", code & 0x7f),
                )
            })?;
            let n = channel.floats();
            let (mut min, mut extent) = ([0.0; 4], [0.0; 4]);
            for v in &mut min[..n] {
                *v = r.range_value("a component's minimum", half)?;
            }
            for v in &mut extent[..n] {
                *v = r.range_value("a component's extent", half)?;
                if *v < 0.0 {
                    return Err(malformed(
                        r.at - if half { 2 } else { 4 },
                        "a negative extent".into(),
                    ));
                }
            }
            let order = (track, channel.index());
            if animated
                .last()
                .is_some_and(|a: &AnimatedChannel| (a.track, a.channel.index()) >= order)
            {
                return Err(malformed(at, "animated channels out of track order".into()));
            }
            if forms[track as usize][channel.index()] != ChannelForm::Animated {
                return Err(malformed(
                    at,
                    format!(
                        "keys for track {track}'s {}, whose form is not animated",
                        channel.name()
                    ),
                ));
            }
            animated.push(AnimatedChannel {
                track,
                channel,
                blend,
                half,
                min,
                extent,
            });
        }
        for (form, expected) in [
            (ChannelForm::Constant, constants.len()),
            (ChannelForm::Animated, animated.len()),
        ] {
            let listed = forms.iter().flatten().filter(|&&f| f == form).count();
            if listed != expected {
                return r.malformed(format!(
                    "{listed} channels are {form:?}, {expected} listed as such"
                ));
            }
        }

        let segments = r.count("the segments", 4)?;
        if segments != samples.div_ceil(SEGMENT) {
            return r.malformed(format!(
                "{segments} segments for {samples} samples (need {})",
                samples.div_ceil(SEGMENT)
            ));
        }
        let mut segment_starts = Vec::with_capacity(segments);
        for _ in 0..segments {
            segment_starts.push(u64::from(r.u32("a segment's start")?));
        }
        let header_count = segments
            .checked_mul(animated.len())
            .filter(|&n| n.checked_mul(9).is_some_and(|b| b <= r.left()));
        let Some(header_count) = header_count else {
            return r.malformed("more headers than the file holds".to_string());
        };
        let mut headers = Vec::with_capacity(header_count);
        for i in 0..header_count {
            let at = r.at;
            let packed = [r.u8("a header")?, r.u8("a header")?, r.u8("a header")?];
            let mut header = SegmentHeader::from_packed_bytes(packed);
            for range in &mut header.range {
                *range = [r.u8("a range")?, r.u8("a range")?];
            }
            let (segment, last) = (
                i / animated.len().max(1),
                i / animated.len().max(1) + 1 == segments,
            );
            check_header(header, last)
                .map_err(|what| malformed(at, format!("segment {segment}: {what}")))?;
            headers.push(header);
        }
        let length = r.count("the keys", 1)?;
        let at = r.at;
        let mut data = r.take(length, "the keys")?.to_vec();
        data.extend_from_slice(&[0; PADDING]);
        let annotations = if version >= 2 {
            read_annotations(&mut r)?
        } else {
            ClipAnnotations::new(times.last())
        };
        if r.left() != 0 {
            return r.malformed(format!("{} bytes after the clip", r.left()));
        }

        // Where each segment's keys start follows from the headers: it must, and the keys
        // must hold them all.
        let mut bit = 0u64;
        for s in 0..segments {
            if segment_starts[s] != bit {
                return Err(malformed(
                    at,
                    format!(
                        "segment {s}'s keys start at bit {}, the headers put them at {bit}",
                        segment_starts[s]
                    ),
                ));
            }
            let len = segment_len(samples, s);
            for (k, a) in animated.iter().enumerate() {
                let h = headers[s * animated.len() + k];
                if h.is_raw() {
                    let decoder = KeyDecoder::new(a, h);
                    for key in 0..h.kept(len) {
                        let value = decoder.read(&data, bit, key);
                        if !value.iter().all(|v| v.is_finite()) {
                            return Err(malformed(
                                at,
                                format!(
                                    "segment {s}: a raw key of track {} is not finite",
                                    a.track
                                ),
                            ));
                        }
                    }
                }
                bit += h.keys_bits(len, a.raw_floats());
            }
        }
        if bit > 8 * length as u64 {
            return Err(malformed(
                at,
                format!(
                    "the headers need {bit} bits of keys, the file holds {}",
                    8 * length
                ),
            ));
        }
        Ok(Self {
            id: super::ClipId::fresh(),
            names,
            times,
            forms,
            constants,
            animated,
            segment_starts,
            headers,
            data,
            joints,
            source_samples,
            annotations,
        })
    }
}

/// A name as the file keeps it: its length, then its UTF-8 bytes (checked to fit by
/// [`ClipAnnotations`]' own check before a clip takes them).
fn write_name(name: &str, out: &mut Vec<u8>) {
    let len = u16::try_from(name.len()).unwrap_or(u16::MAX);
    out.extend_from_slice(&len.to_le_bytes());
    out.extend_from_slice(&name.as_bytes()[..usize::from(len)]);
}

fn write_annotations(annotations: &ClipAnnotations, out: &mut Vec<u8>) {
    out.extend_from_slice(&annotations.duration.to_le_bytes());
    let markers = u32::try_from(annotations.markers.len()).unwrap_or(u32::MAX);
    out.extend_from_slice(&markers.to_le_bytes());
    for (name, time) in &annotations.markers {
        write_name(name, out);
        out.extend_from_slice(&time.to_le_bytes());
    }
    match &annotations.root_motion {
        None => out.push(0),
        Some((joint, motion)) => {
            out.push(1);
            write_name(joint, out);
            let [a, b] = [motion.start.to_array(), motion.velocity.to_array()];
            for v in a.iter().chain(&b).chain([&motion.turn_rate]) {
                out.extend_from_slice(&v.to_le_bytes());
            }
        }
    }
}

/// The annotations, checked as [`ClipAnnotations`] checks them before a clip takes them.
fn read_annotations(r: &mut Reader<'_>) -> Result<ClipAnnotations, ClipFileError> {
    let at = r.at;
    let duration = r.finite("the duration")?;
    let count = r.count("the markers", 2 + 4)?;
    let mut markers = Vec::with_capacity(count);
    for _ in 0..count {
        let name = r.name("a marker's name")?;
        markers.push((name, r.finite("a marker's time")?));
    }
    let root_motion = match r.u8("whether there is root motion")? {
        0 => None,
        1 => {
            let joint = r.name("the root motion's joint")?;
            let mut v = [0.0; 7];
            for value in &mut v {
                *value = r.finite("the root motion")?;
            }
            let motion = RootMotion {
                start: Vec3::new(v[0], v[1], v[2]),
                velocity: Vec3::new(v[3], v[4], v[5]),
                turn_rate: v[6],
            };
            Some((joint, motion))
        }
        flag => return r.malformed(format!("root motion flag {flag}, not 0 or 1")),
    };
    let annotations = ClipAnnotations {
        duration,
        markers,
        root_motion,
    };
    annotations.check().map_err(|what| malformed(at, what))?;
    Ok(annotations)
}

/// A header's fields against the format: bit rates, stride (none in a clip's last segment,
/// whose last sample must be kept), the dropped component.
fn check_header(header: SegmentHeader, last: bool) -> Result<(), String> {
    let bits = header.bits();
    if header.is_raw() {
        if bits[1] != 0 || bits[2] != 0 {
            return Err("raw keys with bit rates".into());
        }
    } else if let Some(b) = bits.iter().find(|&&b| b > MOST_BITS) {
        return Err(format!("a bit rate of {b}, above {MOST_BITS}"));
    }
    if header.stride_log2() > MAX_STRIDE_LOG2 || (last && header.stride_log2() != 0) {
        return Err(format!("a stride of 2^{}", header.stride_log2()));
    }
    Ok(())
}

fn malformed(at: usize, what: String) -> ClipFileError {
    ClipFileError::Malformed { at, what }
}

/// The sample times: even (a start, a step and a count) or listed.
fn read_times(r: &mut Reader<'_>) -> Result<SampleTimes, ClipFileError> {
    let at = r.at;
    match r.u8("the times' kind")? {
        0 => {
            let start = r.finite("the first time")?;
            let step = r.finite("the time step")?;
            let count = r.u32("the time count")?;
            if count == 0 || step <= 0.0 {
                return Err(malformed(at, format!("{count} times {step} s apart")));
            }
            Ok(SampleTimes::Even { start, step, count })
        }
        1 => {
            let count = r.count("the times", 4)?;
            if count == 0 {
                return Err(malformed(at, "no times".into()));
            }
            let mut times = Vec::with_capacity(count);
            for i in 0..count {
                let t = r.finite("a time")?;
                if times.last().is_some_and(|&p| t <= p) {
                    return Err(malformed(
                        r.at - 4,
                        format!("time {i} ({t}) is not after the one before"),
                    ));
                }
                times.push(t);
            }
            Ok(SampleTimes::Listed(times))
        }
        kind => Err(malformed(
            at,
            format!("times of kind {kind}, not 0 (even) or 1 (listed)"),
        )),
    }
}

/// Reads fields, naming each where it fails.
struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    fn left(&self) -> usize {
        self.bytes.len() - self.at
    }

    fn malformed<T>(&self, what: impl Into<String>) -> Result<T, ClipFileError> {
        Err(malformed(self.at, what.into()))
    }

    /// A name: its length, then that many bytes of UTF-8.
    fn name(&mut self, what: &str) -> Result<String, ClipFileError> {
        let len = usize::from(self.u16(what)?);
        let at = self.at;
        let bytes = self.take(len, what)?;
        String::from_utf8(bytes.to_vec()).map_err(|_| malformed(at, format!("{what} is not UTF-8")))
    }

    fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8], ClipFileError> {
        let Some(slice) = self.bytes.get(self.at..self.at.saturating_add(n)) else {
            return self.malformed(format!("the file ends inside {what}"));
        };
        self.at += n;
        Ok(slice)
    }

    fn u8(&mut self, what: &str) -> Result<u8, ClipFileError> {
        Ok(self.take(1, what)?[0])
    }

    fn u16(&mut self, what: &str) -> Result<u16, ClipFileError> {
        let b = self.take(2, what)?;
        Ok(u16::from_le_bytes([b[0], b[1]]))
    }

    fn u32(&mut self, what: &str) -> Result<u32, ClipFileError> {
        let b = self.take(4, what)?;
        Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }

    fn finite(&mut self, what: &str) -> Result<f32, ClipFileError> {
        let at = self.at;
        let v = f32::from_bits(self.u32(what)?);
        if v.is_finite() {
            Ok(v)
        } else {
            Err(malformed(at, format!("{what} is {v}")))
        }
    }

    /// A clip range's value: a finite `f32`, or with `half` a finite half float.
    fn range_value(&mut self, what: &str, half: bool) -> Result<f32, ClipFileError> {
        if !half {
            return self.finite(what);
        }
        let at = self.at;
        let v = super::half::to_f32(self.u16(what)?);
        if v.is_finite() {
            Ok(v)
        } else {
            Err(malformed(at, format!("{what} is {v}")))
        }
    }

    /// A count of items of at least `each` bytes, bounded by the bytes left before anything
    /// is allocated for them.
    fn count(&mut self, what: &str, each: usize) -> Result<usize, ClipFileError> {
        let at = self.at;
        let n = self.u32(what)? as usize;
        if n.saturating_mul(each) > self.left() {
            return Err(malformed(
                at,
                format!("{n} entries of {what}, more than the file holds"),
            ));
        }
        Ok(n)
    }

    /// A track below `tracks` and a channel.
    fn track_channel(&mut self, tracks: usize) -> Result<(u32, Channel), ClipFileError> {
        let at = self.at;
        let track = self.u32("a track")?;
        if track as usize >= tracks {
            return Err(malformed(at, format!("track {track} of {tracks}")));
        }
        let code = self.u8("a channel")?;
        let channel = Channel::from_code(code)
            .ok_or_else(|| malformed(self.at - 1, format!("channel {code}, not 0 to 2")))?;
        Ok((track, channel))
    }
}
