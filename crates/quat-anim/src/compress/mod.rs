//! Compressed clips: a clip's keys quantised, per track and per segment of 16 samples, to as
//! few bits as keep every joint within an error budget, ACL-style (the Animation Compression
//! Library, Unreal's default codec).
//!
//! Offline, [`compress`] samples the source tracks at every key time any of them has, so
//! each source key is a sample. Curves are sampled more densely, as their shape needs. Then,
//! per channel (rotation, translation, scale):
//!
//! - it drops the channel where the rest pose's value is within the budget at every time
//!   ([`ChannelForm::Default`]), or stores one value where one value is
//!   ([`ChannelForm::Constant`]);
//! - otherwise it quantises the channel per segment ([`ChannelForm::Animated`]):
//!   - each component at its own 0 to 16 bits, within the segment's own range of it (stored
//!     as 255ths of the clip's range, which is kept in half floats where the values fit);
//!   - rotations as three components with the fourth rebuilt from the unit norm (a segment
//!     drops the component that keeps one sign and stays largest over it);
//!   - raw floats where no bit rate is enough;
//! - it keeps only every 2nd, 4th, 8th or 16th sample of a segment where interpolating the
//!   kept ones stays within the budget: keyframe reduction, priced against the bits it saves.
//!
//! The budget is ACL's measure: virtual vertices [`CompressionSettings::vertex_distance`]
//! from each joint along its three axes, in model space, so an error in a hip counts at the
//! toes. It is measured at every sample, halfway between samples, and (where a channel
//! steps) just before each sample. Each channel's bits are first priced by a bound: a
//! rotation's chord times how far the joint's vertices reach, a translation's error times
//! its parent's scale. Then every segment is checked exactly through the hierarchy. The bits
//! on the chain of a joint that misses are raised until none misses, and each component is
//! lowered where the segment still holds. The check decodes by the same functions as
//! playback.
//!
//! At runtime [`CompressedClip::sample`] (or [`pose::sample`](crate::pose::sample), which
//! takes a compressed clip as it takes a [`TrackSet`](crate::TrackSet)) decodes the two
//! kept keys around a time per channel. It interpolates them as the source did (slerp, nlerp
//! or step; curves by nlerp or lerp between their dense samples), and a slerp by nlerp where
//! that stays within the budget. Nothing is allocated; a cursor makes forward playback O(1),
//! and random access is one search (one division where the samples are evenly spaced).
//! [`CompressedClip::to_bytes`] and [`CompressedClip::from_bytes`] write and read the
//! `*.qanim.bin` file, which also keeps the clip's duration, markers and root motion
//! ([`ClipAnnotations`]) so that a player plays the file as it played the source clip.
//!
//! ```
//! use quat_anim::compress::{CompressionSettings, compress};
//! use quat_anim::pose::LocalPose;
//! use quat_anim::{Interpolation, JointTracks, Quat, RotationTrack, Skeleton, TrackCursor, Vec3};
//!
//! // A hip and a knee 0.5 m below it; the knee bends 90° over a second, in 31 keys.
//! let knee_offset = Vec3::new(0.0, -0.5, 0.0);
//! let skeleton = Skeleton::from_offsets([("hip", None, Vec3::ZERO), ("knee", Some(0), knee_offset)]);
//! let times: Vec<f32> = (0..31).map(|i| i as f32 / 30.0).collect();
//! let bends = times.iter().map(|t| Quat::from_axis_angle(Vec3::X, t * 90f32.to_radians()));
//! let knee = RotationTrack::new(times.clone(), bends, Interpolation::Slerp)?;
//! let still = RotationTrack::new(vec![0.0], vec![Quat::IDENTITY], Interpolation::Slerp)?;
//! let tracks = [Some(JointTracks::from((&still, None))), Some((&knee, None).into())];
//!
//! let (clip, report) = compress(&skeleton, &tracks, &CompressionSettings::default())?;
//! assert!(report.worst_error <= 0.0001, "within 0.01 cm: {report:?}");
//! assert!(report.compressed_bytes < report.raw_bytes);
//!
//! let mut pose = skeleton.rest.clone();
//! clip.sample(0.5, &mut TrackCursor::default(), &mut pose)?;
//! // The knee is a leaf: its vertices 3 cm out move 0.01 cm at most, so its angle is
//! // within 0.01 / 3 radians.
//! let halfway = Quat::from_axis_angle(Vec3::X, 45f32.to_radians());
//! assert!(pose.rotations()[1].angle_between(halfway) < 0.01 / 3.0);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod bits;
mod decode;
mod encode;
mod file;
mod grid;
mod half;
mod metric;
mod quantize;

pub use encode::compress;
pub use file::{ClipFileError, MAGIC, VERSION, crc32};

use crate::math::{Quat, Vec3};
use crate::pose::PoseError;
use crate::root_motion::RootMotion;
use grid::SampleTimes;
use quantize::{KeyBlend, SegmentHeader};

/// The 32-bit FNV-1a hash of a joint's name (its UTF-8 bytes): what a compressed clip keeps
/// of each track's joint name, to bind by.
#[must_use]
pub fn name_hash(name: &str) -> u32 {
    name.bytes().fold(0x811c_9dc5, |h, b| {
        (h ^ u32::from(b)).wrapping_mul(0x0100_0193)
    })
}

/// One of a track's three channels.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Channel {
    /// The joint's rotation.
    Rotation,
    /// Its translation.
    Translation,
    /// Its scale.
    Scale,
}

impl Channel {
    /// The three, in the order a track stores them.
    pub const ALL: [Self; 3] = [Self::Rotation, Self::Translation, Self::Scale];

    /// The channel's name, for messages.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::Rotation => "rotation",
            Self::Translation => "translation",
            Self::Scale => "scale",
        }
    }

    /// Its position among a track's channels.
    const fn index(self) -> usize {
        match self {
            Self::Rotation => 0,
            Self::Translation => 1,
            Self::Scale => 2,
        }
    }

    /// Floats in a value of it: a rotation's four, a vector's three.
    const fn floats(self) -> usize {
        match self {
            Self::Rotation => 4,
            Self::Translation | Self::Scale => 3,
        }
    }

    /// Writes `c` (a rotation's w, x, y, z, or a vector's x, y, z) as this channel of entry
    /// `entry` of a pose's columns: what the encoder's checks and playback both write.
    #[inline(always)]
    fn put(
        self,
        (rotations, translations, scales): (&mut [Quat], &mut [Vec3], &mut [Vec3]),
        entry: usize,
        c: [f32; 4],
    ) {
        match self {
            Self::Rotation => rotations[entry] = Quat::from_array(c),
            Self::Translation => translations[entry] = Vec3::new(c[0], c[1], c[2]),
            Self::Scale => scales[entry] = Vec3::new(c[0], c[1], c[2]),
        }
    }
}

/// The byte a file stores for `value`: its position in `all`, the enum's every value.
fn code_of<T: Copy + PartialEq>(all: &[T], value: T) -> u8 {
    all.iter().position(|&v| v == value).unwrap_or(0) as u8
}

/// The value a file's byte stands for, if it stands for one.
fn from_code<T: Copy>(all: &[T], code: u8) -> Option<T> {
    all.get(usize::from(code)).copied()
}

/// How a compressed clip stores one channel of one track.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum ChannelForm {
    /// The source has no such channel: sampling leaves it as the output holds it.
    #[default]
    Absent,
    /// Within the budget of the rest pose's value at every time: nothing is stored, and
    /// sampling leaves it as the output holds it (fill the output with the rest pose once,
    /// as for a channel the source lacks).
    Default,
    /// Within the budget of one value at every time: that value, stored once.
    Constant,
    /// Quantised per segment.
    Animated,
}

impl ChannelForm {
    /// The four, in the order a file numbers them and a [`CompressionReport`] counts them.
    pub const ALL: [Self; 4] = [Self::Absent, Self::Default, Self::Constant, Self::Animated];
}

/// What a compression aims at. The defaults are ACL's: 0.01 cm at vertices 3 cm from each
/// joint, for a skeleton in metres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CompressionSettings {
    /// The largest distance, in metres, any virtual vertex may move from where the source
    /// puts it, at any sample or halfway between two. Default 0.0001 (0.01 cm).
    pub error: f32,
    /// How far from each joint, in metres, its virtual vertices lie along its three axes.
    /// Default 0.03 (3 cm).
    pub vertex_distance: f32,
    /// Metres per unit of the skeleton and its tracks: 1 for metres (glTF), 0.01 for
    /// centimetres, 0.056444 for CMU's BVH takes. Both distances above are divided by it.
    pub metres_per_unit: f32,
}

impl Default for CompressionSettings {
    fn default() -> Self {
        Self {
            error: 0.0001,
            vertex_distance: 0.03,
            metres_per_unit: 1.0,
        }
    }
}

impl CompressionSettings {
    /// The defaults for a skeleton of `metres_per_unit` metres per unit.
    #[must_use]
    pub fn in_units(metres_per_unit: f32) -> Self {
        Self {
            metres_per_unit,
            ..Self::default()
        }
    }

    /// The same with an error budget of `metres`.
    #[must_use]
    pub fn with_error(self, metres: f32) -> Self {
        Self {
            error: metres,
            ..self
        }
    }
}

/// Why [`compress`] refused its input.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum CompressError {
    /// A setting that is not a positive, finite number.
    #[error("compression setting {what} must be positive and finite, is {value}")]
    Setting {
        /// Which setting.
        what: &'static str,
        /// Its value.
        value: f32,
    },
    /// More tracks than the skeleton has joints.
    #[error("{tracks} tracks for a skeleton of {joints} joints")]
    TooManyTracks {
        /// Tracks given.
        tracks: usize,
        /// Joints of the skeleton.
        joints: usize,
    },
    /// The skeleton's parents or rest pose do not match its joints, or a parent comes after
    /// its child.
    #[error("the skeleton: {0}")]
    Skeleton(#[from] PoseError),
    /// A rest transform with a NaN or infinite component.
    #[error("joint {joint}'s rest {channel} is not finite")]
    NonFiniteRest {
        /// The joint.
        joint: usize,
        /// The channel.
        channel: &'static str,
    },
    /// A value too large to quantise (beyond ±10¹²): almost certainly broken data.
    #[error("track {track}'s {channel} reaches {value}, beyond ±1e12")]
    OutOfRange {
        /// The track (joint).
        track: usize,
        /// The channel.
        channel: &'static str,
        /// The value.
        value: f32,
    },
    /// More keys than a compressed clip's file can index (2³² bits).
    #[error("{bits} bits of keys: a compressed clip holds at most 2^32")]
    TooLarge {
        /// Bits the keys would take.
        bits: u64,
    },
    /// Annotations (duration, markers, root motion) a file cannot hold: what is wrong.
    #[error("the clip's annotations: {0}")]
    Annotation(String),
    /// More samples than a compressed clip can index.
    #[error("{samples} samples: a compressed clip holds at most {max}")]
    TooLong {
        /// Samples the clip would need.
        samples: usize,
        /// The most it can hold.
        max: usize,
    },
}

/// What a compression achieved, as ACL reports it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CompressionReport {
    /// The source's size as ACL counts it: 10 `f32`s (rotation 4, translation 3, scale 3) per
    /// joint of the skeleton per source sample (each distinct key time).
    pub raw_bytes: usize,
    /// The compressed clip's bytes ([`CompressedClip::byte_size`]).
    pub compressed_bytes: usize,
    /// The worst virtual-vertex error over every joint, sample and halfway time, in metres,
    /// measured by decoding the compressed clip as playback does.
    pub worst_error: f32,
    /// The 99th percentile of the same errors (per joint and time, its worst vertex).
    pub p99_error: f32,
    /// The source samples.
    pub source_samples: usize,
    /// How many channels ended in each form, in [`ChannelForm::ALL`]'s order: absent,
    /// default, constant, animated.
    pub forms: [usize; 4],
}

impl CompressionReport {
    /// Raw bytes over compressed bytes.
    #[must_use]
    pub fn ratio(&self) -> f32 {
        self.raw_bytes as f32 / self.compressed_bytes.max(1) as f32
    }
}

/// One channel stored per segment: which, how it interpolates, and the clip's range of each
/// component (a rotation's w, x, y, z; a vector's x, y, z) its segments' ranges refine.
#[derive(Clone, Debug, PartialEq)]
struct AnimatedChannel {
    track: u32,
    channel: Channel,
    blend: KeyBlend,
    /// Whether `min` and `extent` are half floats (a file stores them in 2 bytes each):
    /// wherever the values lie within a half's range.
    half: bool,
    min: [f32; 4],
    extent: [f32; 4],
}

impl AnimatedChannel {
    /// Floats in a raw key: a rotation's four, a vector's three.
    fn raw_floats(&self) -> u32 {
        self.channel.floats() as u32
    }
}

/// A clip compressed by [`compress`]: immutable, shared by every skeleton that plays it;
/// the per-instance state of playback is one [`TrackCursor`](crate::TrackCursor), or a
/// [`SamplingContext`](crate::pose::SamplingContext), which also keeps each channel's last
/// decoded keys. Two clips are equal when their contents are.
#[derive(Clone, Debug, PartialEq)]
pub struct CompressedClip {
    pub(crate) id: ClipId,
    /// Per track, the [`name_hash`] of its joint in the skeleton it was compressed for:
    /// what a player binds tracks to joints by, in 4 bytes instead of the name.
    names: Vec<u32>,
    times: SampleTimes,
    /// Per track, its channels' forms.
    forms: Vec<[ChannelForm; 3]>,
    /// The constant channels: track, channel, value (a vector's fourth component 0).
    constants: Vec<(u32, Channel, [f32; 4])>,
    /// The animated channels, by track and then channel.
    animated: Vec<AnimatedChannel>,
    /// Per segment, the bit its keys start at in `data`.
    segment_starts: Vec<u64>,
    /// Per segment, per animated channel (segment by segment): 9 bytes each in a file.
    headers: Vec<SegmentHeader>,
    /// The keys: segment by segment, channel by channel, key by key.
    data: Vec<u8>,
    /// Joints of the skeleton it was compressed for, and the source's samples: ACL's raw
    /// size.
    joints: usize,
    source_samples: usize,
    /// The clip's duration, markers and root motion.
    annotations: ClipAnnotations,
}

/// Which clip a [`CompressedClip`] is, for the decoded keys a sampling context keeps: unique
/// to each clip made or read (a clone is the same clip). Not part of a clip's contents, so
/// any two are equal.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ClipId(pub(crate) u64);

impl ClipId {
    /// An identity no clip had before.
    pub(crate) fn fresh() -> Self {
        use std::sync::atomic::{AtomicU64, Ordering};
        static NEXT: AtomicU64 = AtomicU64::new(1);
        Self(NEXT.fetch_add(1, Ordering::Relaxed))
    }
}

impl PartialEq for ClipId {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

/// What a clip holds beside its keys, kept with them in the file so that a compressed clip
/// plays as its source did: its duration (a loop may end after its last key), its markers
/// and its root motion.
#[derive(Clone, Debug, PartialEq)]
pub struct ClipAnnotations {
    /// The clip's duration in seconds ([`compress`] starts it at the last sample's time).
    pub duration: f32,
    /// Named times in seconds (a foot down, a hit), sorted by time.
    pub markers: Vec<(String, f32)>,
    /// The joint the clip's root motion was taken from (its track is in place already), and
    /// the motion.
    pub root_motion: Option<(String, RootMotion)>,
}

impl ClipAnnotations {
    /// A clip of `duration` seconds without markers or root motion.
    #[must_use]
    pub fn new(duration: f32) -> Self {
        Self {
            duration,
            markers: Vec::new(),
            root_motion: None,
        }
    }

    /// Its size in a file: the duration, the markers (a length-prefixed name and a time
    /// each), a byte saying whether there is root motion, and that motion (a name and seven
    /// floats).
    fn byte_size(&self) -> usize {
        let markers: usize = self.markers.iter().map(|(n, _)| 2 + n.len() + 4).sum();
        let root = self
            .root_motion
            .as_ref()
            .map_or(0, |(n, _)| 2 + n.len() + 28);
        4 + (4 + markers) + 1 + root
    }

    /// What is wrong with them for a file, if anything: a number that is not finite, a
    /// negative duration, a name longer than 65 535 bytes, markers out of order.
    fn check(&self) -> Result<(), String> {
        if !(self.duration.is_finite() && self.duration >= 0.0) {
            return Err(format!("a duration of {} s", self.duration));
        }
        let long = |name: &str| name.len() > usize::from(u16::MAX);
        for (i, (name, time)) in self.markers.iter().enumerate() {
            if !time.is_finite() || long(name) {
                return Err(format!("marker {i} ({name:.40}) at {time} s"));
            }
            if i > 0 && self.markers[i - 1].1 > *time {
                return Err(format!(
                    "marker {i} ({name:.40}) is before the one before it"
                ));
            }
        }
        if let Some((joint, motion)) = &self.root_motion {
            let numbers = [motion.start.to_array(), motion.velocity.to_array()];
            let finite = numbers.iter().flatten().all(|v| v.is_finite());
            if !finite || !motion.turn_rate.is_finite() || long(joint) {
                return Err(format!("the root motion of {joint:.40}: {motion:?}"));
            }
        }
        Ok(())
    }
}

impl CompressedClip {
    /// The number of tracks: track `i` samples into joint `i`.
    #[must_use]
    pub fn len(&self) -> usize {
        self.forms.len()
    }

    /// Whether it has no tracks.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.forms.is_empty()
    }

    /// The track of the joint called `joint` in the skeleton it was compressed for, matched
    /// by [`name_hash`] (the file keeps no names). Where two of its joints' names hash alike
    /// (one chance in about four billion a pair), the first.
    #[must_use]
    pub fn track_of(&self, joint: &str) -> Option<usize> {
        let hash = name_hash(joint);
        self.names.iter().position(|&h| h == hash)
    }

    /// Each track's [`name_hash`], in track order.
    #[must_use]
    pub fn track_name_hashes(&self) -> &[u32] {
        &self.names
    }

    /// The time of its last sample (its source's last key). The clip's own duration, which
    /// may be longer, is its [`annotations`](Self::annotations)'.
    #[must_use]
    pub fn duration(&self) -> f32 {
        self.times.last()
    }

    /// The clip's duration, markers and root motion.
    #[must_use]
    pub fn annotations(&self) -> &ClipAnnotations {
        &self.annotations
    }

    /// The same clip with `annotations` (a source clip's duration, markers and root motion)
    /// in place of its own.
    ///
    /// # Errors
    /// [`CompressError::Annotation`] where they could not be written to a file: a number
    /// that is not finite, a negative duration, a name longer than 65 535 bytes, markers
    /// out of order.
    pub fn with_annotations(mut self, annotations: ClipAnnotations) -> Result<Self, CompressError> {
        annotations.check().map_err(CompressError::Annotation)?;
        self.annotations = annotations;
        Ok(self)
    }

    /// How many samples it holds (its source's key times, curves' extra samples included).
    #[must_use]
    pub fn sample_count(&self) -> usize {
        self.times.len()
    }

    /// How track `track`'s `channel` is stored ([`ChannelForm::Absent`] past the tracks).
    #[must_use]
    pub fn form(&self, track: usize, channel: Channel) -> ChannelForm {
        self.forms
            .get(track)
            .map_or(ChannelForm::Absent, |f| f[channel.index()])
    }

    /// Its size in bytes: the length of its `*.qanim.bin` file ([`to_bytes`](Self::to_bytes);
    /// the format is on that method's module page): a 24-byte head, a hash of each track's
    /// joint name, the sample times (a start and a step where even), a byte per channel's
    /// form, the constants, per animated channel its interpolation and the clip's range of
    /// each component, per segment where its keys start, per segment and animated channel a
    /// 9-byte header, the keys' bits, the annotations (9 bytes without markers or root
    /// motion) and a checksum.
    #[must_use]
    pub fn byte_size(&self) -> usize {
        // A track, a channel, an interpolation, and a minimum and an extent per component.
        let animated: usize = self
            .animated
            .iter()
            .map(|c| {
                let range_bytes = if c.half { 2 + 2 } else { 4 + 4 };
                4 + 1 + 1 + range_bytes * c.channel.floats()
            })
            .sum();
        // A track, a channel and the value's floats.
        let constants: usize = self
            .constants
            .iter()
            .map(|(_, channel, _)| 4 + 1 + 4 * channel.floats())
            .sum();
        24 + 4 * self.names.len()
            + self.annotations.byte_size()
            + self.times.byte_size()
            + 3 * self.forms.len()
            + (4 + constants)
            + (4 + animated)
            + (4 + 4 * self.segment_starts.len())
            + 9 * self.headers.len()
            + (4 + self.data.len() - bits::PADDING)
            + 4
    }

    /// The source's size as ACL counts it: 10 `f32`s per joint per source sample.
    #[must_use]
    pub fn raw_byte_size(&self) -> usize {
        40 * self.joints * self.source_samples
    }
}
