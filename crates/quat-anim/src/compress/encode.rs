//! The offline side: sample the source, choose each channel's form, then each segment's
//! bits and strides against the error budget, and pack the result.

use super::decode::{KeyDecoder, between_keys};
use super::grid::SampleTimes;
use super::metric::{Reference, joint_error, pose_vertices, worst};
use super::quantize::{
    KeyBlend, MAX_STRIDE_LOG2, MOST_BITS, SEGMENT, SegmentHeader, key_weight, keys_around,
    quantize, segment_len, segment_range, stored_components,
};
use super::{
    AnimatedChannel, Channel, ChannelForm, ClipAnnotations, CompressError, CompressedClip,
    CompressionReport, CompressionSettings, bits::BitWriter,
};
use crate::math::{Quat, Vec3};
use crate::pose::{Affine3, LocalPose, PoseError};
use crate::skeleton::Skeleton;
use crate::track::{
    Interpolation, JointTracks, RotationTrack, TrackCursor, Vec3Interpolation, Vec3Track,
};

/// Of the budget, what the encoder aims at: the rest is left for times between the ones it
/// measures at (samples and halfway between them).
const MARGIN: f32 = 0.9;

/// Of the budget, what one channel's own error may take when it is priced alone (a default
/// or constant channel, or a segment's first choice of bits).
const CONSTANT_SHARE: f32 = 0.5;
const CHANNEL_SHARE: f32 = 1.0;

/// The largest value a channel may hold.
const LARGEST: f32 = 1e12;

/// The most samples a clip may have: segment starts are kept in bits as `u64`, sample
/// indices as `u32`.
const MOST_SAMPLES: usize = u32::MAX as usize / 2;

/// One channel of the source.
#[derive(Clone, Copy)]
enum Source<'a> {
    Rotation(&'a RotationTrack),
    Vector(&'a Vec3Track),
}

impl Source<'_> {
    fn times(&self) -> &[f32] {
        match self {
            Self::Rotation(t) => t.times(),
            Self::Vector(t) => t.times(),
        }
    }

    /// Whether interpolating its values at `samples` sample times (all of its key times
    /// among them) as playback does misses it between them: a curve's always; an nlerp's
    /// (or fast slerp's) where samples fall between its keys, since it does not move at
    /// constant speed along its arc, so the nlerp of two points on it is off it.
    fn needs_density(&self, samples: usize) -> bool {
        match self {
            Self::Rotation(t) => match t.interpolation() {
                Interpolation::Squad | Interpolation::CubicSpline => true,
                Interpolation::Nlerp | Interpolation::FastSlerp => t.times().len() < samples,
                Interpolation::Step | Interpolation::Slerp => false,
            },
            Self::Vector(t) => t.interpolation() == Vec3Interpolation::CubicSpline,
        }
    }

    fn value(&self, t: f32, cursor: &mut TrackCursor) -> [f32; 4] {
        match self {
            Self::Rotation(track) => track.sample_with_cursor(t, cursor).to_array(),
            Self::Vector(track) => {
                let v = track.sample_with_cursor(t, cursor);
                [v.x, v.y, v.z, 0.0]
            }
        }
    }

    /// How playback interpolates between its samples: as the source does, curves by their
    /// linear form over their denser samples.
    fn blend(&self) -> KeyBlend {
        match self {
            Self::Rotation(track) => match track.interpolation() {
                Interpolation::Step => KeyBlend::Step,
                Interpolation::Slerp => KeyBlend::Slerp,
                Interpolation::FastSlerp => KeyBlend::FastSlerp,
                Interpolation::Nlerp | Interpolation::Squad | Interpolation::CubicSpline => {
                    KeyBlend::Linear
                }
            },
            Self::Vector(track) => match track.interpolation() {
                Vec3Interpolation::Step => KeyBlend::Step,
                _ => KeyBlend::Linear,
            },
        }
    }
}

/// A channel of the source, sampled at every time the error is measured at.
struct ChannelData {
    track: usize,
    channel: Channel,
    blend: KeyBlend,
    /// At each measured time (as [`Per`] numbers them: the samples, and the times measured
    /// between). Rotations in one hemisphere from each to the next.
    values: Vec<[f32; 4]>,
    /// The rest pose's value.
    rest: [f32; 4],
    form: ChannelForm,
}

/// A channel's keys in one segment at one choice of stride and bits.
#[derive(Clone, Debug)]
struct Encoded {
    header: SegmentHeader,
    ints: Vec<[u32; 4]>,
    keys: Vec<[f32; 4]>,
}

/// Where a segment lies among the samples.
#[derive(Clone, Copy)]
struct Span {
    first: usize,
    len: usize,
    last: bool,
    per: Per,
}

impl Span {
    /// The measured times the segment decides: its samples and the times measured after
    /// each, up to the next segment's first sample.
    fn measured(self, samples: usize) -> std::ops::Range<usize> {
        let end = self
            .per
            .sample(self.first + self.len)
            .min(self.per.count(samples));
        self.per.sample(self.first)..end
    }
}

/// How many times the error is measured at per gap between samples: the sample and the
/// time halfway to the next; where a channel steps, also the instant before the next
/// sample, where a stepped value meets the others' values at the next sample (the error's
/// extreme there is at neither end of the gap, nor halfway).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Per(usize);

impl Per {
    /// Measured times for `samples` samples.
    fn count(self, samples: usize) -> usize {
        self.0 * (samples - 1) + 1
    }

    /// The measured time that is sample `g`.
    fn sample(self, g: usize) -> usize {
        self.0 * g
    }

    /// The sample at or before measured time `e`, and whether `e` is that sample.
    fn split(self, e: usize) -> (usize, bool) {
        (e / self.0, e.is_multiple_of(self.0))
    }
}

/// Compresses `tracks`, one entry per joint of `skeleton` in its order (`None`, or an entry
/// past the slice: a joint without tracks), so that no virtual vertex moves more than
/// `settings.error` from where the source puts it, at any sample of the source or halfway
/// between two. Returns the clip and what it achieved.
///
/// The skeleton's rest pose stands for every channel the tracks lack, in measuring; its
/// values are what a [`ChannelForm::Default`] channel is dropped for. Offline work: it
/// allocates, and takes about a second for a minute of 120 Hz motion capture.
///
/// # Errors
/// [`CompressError`] for a setting that is not positive and finite, more tracks than
/// joints, a skeleton whose parents or rest pose do not fit its joints (or a parent after
/// its child), a rest value that is not finite, a value beyond ±10¹², or more samples than a
/// clip can index.
pub fn compress(
    skeleton: &Skeleton,
    tracks: &[Option<JointTracks<'_>>],
    settings: &CompressionSettings,
) -> Result<(CompressedClip, CompressionReport), CompressError> {
    check_settings(settings)?;
    let joints = skeleton.len();
    check_skeleton(skeleton, tracks.len())?;
    let unit = settings.metres_per_unit;
    let budget = settings.error / unit * MARGIN;
    let distance = settings.vertex_distance / unit;

    let mut sources = Vec::new();
    for (track, entry) in tracks.iter().enumerate() {
        let Some(entry) = entry else { continue };
        sources.push((track, Channel::Rotation, Source::Rotation(entry.rotation)));
        for (channel, vector) in [
            (Channel::Translation, entry.translation),
            (Channel::Scale, entry.scale),
        ] {
            if let Some(vector) = vector {
                sources.push((track, channel, Source::Vector(vector)));
            }
        }
    }
    let mut times: Vec<f32> = sources
        .iter()
        .flat_map(|(_, _, s)| s.times())
        .copied()
        .collect();
    times.sort_by(f32::total_cmp);
    // Only equal times are one sample: merging near ones would move a stepped channel's
    // jump, or an end, off its key.
    times.dedup();
    if times.is_empty() {
        times.push(0.0);
    }
    let source_samples = times.len();
    let dense: Vec<_> = sources
        .iter()
        .filter(|(_, _, s)| s.needs_density(source_samples))
        .copied()
        .collect();
    if !dense.is_empty() {
        times = subdivide_for_curves(&times, &dense, skeleton, budget, distance);
    }
    if times.len() > MOST_SAMPLES {
        return Err(CompressError::TooLong {
            samples: times.len(),
            max: MOST_SAMPLES,
        });
    }
    let steps = sources.iter().any(|(_, _, s)| s.blend() == KeyBlend::Step);
    let grid = SampleTimes::new(times, steps);
    let samples = grid.len();
    let per = Per(if steps { 3 } else { 2 });
    let measured: Vec<f32> = (0..per.count(samples))
        .map(|e| {
            let (g, nth) = (e / per.0, e % per.0);
            let at = grid.time(g);
            match nth {
                0 => at,
                1 => at + 0.5 * (grid.time(g + 1) - at),
                _ => grid.time(g + 1).next_down(),
            }
        })
        .collect();

    let mut channels = Vec::with_capacity(sources.len());
    for &(track, channel, source) in &sources {
        let mut cursor = TrackCursor::START;
        let mut values: Vec<[f32; 4]> = measured
            .iter()
            .map(|&t| source.value(t, &mut cursor))
            .collect();
        if channel == Channel::Rotation {
            for e in 1..values.len() {
                if quat_dot(values[e], values[e - 1]) < 0.0 {
                    values[e] = values[e].map(|c| -c);
                }
            }
        }
        if let Some(value) = values.iter().flatten().find(|c| c.abs() > LARGEST) {
            return Err(CompressError::OutOfRange {
                track,
                channel: channel.name(),
                value: *value,
            });
        }
        channels.push(ChannelData {
            track,
            channel,
            blend: source.blend(),
            values,
            rest: rest_value(&skeleton.rest, track, channel),
            form: ChannelForm::Animated,
        });
    }

    let poses: Vec<LocalPose> = (0..measured.len())
        .map(|e| {
            let mut pose = skeleton.rest.clone();
            for c in &channels {
                put(&mut pose, c.track, c.channel, c.values[e]);
            }
            pose
        })
        .collect();
    let reference = Reference::new(&poses, &skeleton.parents, distance);
    drop(poses);
    let pricing = Pricing {
        reference: &reference,
        budget,
    };

    for (c, (_, _, source)) in channels.iter_mut().zip(&sources) {
        c.form = pricing.form(c);
        // A slerp between samples close enough that nlerp follows it within the budget
        // decodes by nlerp: no trigonometry at playback. The two part where they differ
        // most (nlerp and slerp agree halfway), at a quarter and three quarters.
        if c.form == ChannelForm::Animated && c.blend == KeyBlend::Slerp {
            let mut cursor = TrackCursor::START;
            let by_nlerp = (0..samples - 1).all(|g| {
                let (t0, t1) = (grid.time(g), grid.time(g + 1));
                let (a, b) = (c.values[per.sample(g)], c.values[per.sample(g + 1)]);
                [0.25f32, 0.75].into_iter().all(|w| {
                    let t = t0 + w * (t1 - t0);
                    let exact = source.value(t, &mut cursor);
                    let v = super::decode::blend(
                        c.channel,
                        KeyBlend::Linear,
                        a,
                        b,
                        key_weight(t, t0, t1),
                    );
                    let reach = pricing.reference.reach[per.sample(g) + 1][c.track];
                    2.0 * chord(c.channel, exact, v) * reach <= budget / 8.0
                })
            });
            if by_nlerp {
                c.blend = KeyBlend::Linear;
            }
        }
    }

    let context = Context {
        skeleton,
        grid: &grid,
        measured: &measured,
        pricing,
        distance,
        per,
    };
    let (animated, headers, segments) = loop {
        match context.encode(&mut channels) {
            Ok(encoded) => break encoded,
            Err(Promote(index)) => channels[index].form = ChannelForm::Animated,
        }
    };

    let mut data = BitWriter::default();
    let mut segment_starts = Vec::with_capacity(segments.len());
    for segment in &segments {
        segment_starts.push(data.position());
        for (encoded, channel) in segment.iter().zip(&animated) {
            let floats = channel.channel.floats();
            for ints in &encoded.ints {
                if encoded.header.is_raw() {
                    ints[..floats]
                        .iter()
                        .for_each(|&q| data.push(u64::from(q), 32));
                } else {
                    for (&q, width) in ints.iter().zip(encoded.header.bits()) {
                        data.push(u64::from(q), u32::from(width));
                    }
                }
            }
        }
    }
    if data.position() > u64::from(u32::MAX) {
        return Err(CompressError::TooLarge {
            bits: data.position(),
        });
    }
    let mut forms = vec![[ChannelForm::Absent; 3]; tracks.len()];
    let mut constants = Vec::new();
    for c in &channels {
        forms[c.track][c.channel.index()] = c.form;
        if c.form == ChannelForm::Constant {
            constants.push((c.track as u32, c.channel, c.values[0]));
        }
    }
    let names = skeleton.names[..tracks.len()]
        .iter()
        .map(|n| super::name_hash(n))
        .collect();
    let clip = CompressedClip {
        id: super::ClipId::fresh(),
        names,
        times: grid.clone(),
        forms,
        constants,
        animated,
        segment_starts,
        headers,
        data: data.finish(),
        joints,
        source_samples,
        annotations: ClipAnnotations::new(grid.last()),
    };
    let report = context.report(&clip, &reference, unit);
    Ok((clip, report))
}

fn check_settings(settings: &CompressionSettings) -> Result<(), CompressError> {
    for (what, value) in [
        ("error", settings.error),
        ("vertex_distance", settings.vertex_distance),
        ("metres_per_unit", settings.metres_per_unit),
    ] {
        if !(value.is_finite() && value > 0.0) {
            return Err(CompressError::Setting { what, value });
        }
    }
    Ok(())
}

fn check_skeleton(skeleton: &Skeleton, tracks: usize) -> Result<(), CompressError> {
    let joints = skeleton.len();
    if tracks > joints {
        return Err(CompressError::TooManyTracks { tracks, joints });
    }
    for (what, len) in [
        ("the parents", skeleton.parents.len()),
        ("the rest pose", skeleton.rest.len()),
    ] {
        if len != joints {
            return Err(PoseError::TooShort {
                job: "compress",
                what,
                needed: joints,
                got: len,
            }
            .into());
        }
    }
    for (joint, parent) in skeleton.parents.iter().enumerate() {
        if let Some(parent) = *parent
            && parent >= joint
        {
            return Err(PoseError::ParentNotBefore {
                job: "compress",
                joint,
                parent,
            }
            .into());
        }
    }
    for (joint, rest) in skeleton.rest.joints().enumerate() {
        let r = rest.rotation.to_array();
        for (channel, finite) in [
            ("rotation", r.iter().all(|c| c.is_finite())),
            ("translation", rest.translation.is_finite()),
            ("scale", rest.scale.is_finite()),
        ] {
            if !finite {
                return Err(CompressError::NonFiniteRest { joint, channel });
            }
        }
    }
    Ok(())
}

/// The sample times with each gap split evenly in as many parts (a power of two up to
/// [`MOST_PARTS`]) as `curves` (the channels that need density) need there for their
/// linear form between samples to stay within a quarter of the budget, at the rest pose's
/// reach of each joint.
fn subdivide_for_curves(
    times: &[f32],
    curves: &[(usize, Channel, Source<'_>)],
    skeleton: &Skeleton,
    budget: f32,
    distance: f32,
) -> Vec<f32> {
    let rest = Reference::new(
        std::slice::from_ref(&skeleton.rest),
        &skeleton.parents,
        distance,
    );
    let mut out = Vec::with_capacity(times.len());
    let mut cursor = TrackCursor::START;
    for pair in times.windows(2) {
        let at = |parts: usize, k: usize| pair[0] + (pair[1] - pair[0]) * k as f32 / parts as f32;
        let fits = |parts: usize, cursor: &mut TrackCursor| {
            curves.iter().all(|(track, channel, s)| {
                let scale = match channel {
                    Channel::Rotation | Channel::Scale => 2.0 * rest.reach[0][*track],
                    Channel::Translation => rest.parent_scale[0][*track],
                };
                (0..parts).all(|k| {
                    let (t0, t1) = (at(parts, k), at(parts, k + 1));
                    let (a, b) = (s.value(t0, cursor), s.value(t1, cursor));
                    let mid = s.value(t0 + 0.5 * (t1 - t0), cursor);
                    let linear = super::decode::blend(*channel, KeyBlend::Linear, a, b, 0.5);
                    chord(*channel, mid, linear) * scale <= budget / 4.0
                })
            })
        };
        let mut parts = 1;
        while parts < MOST_PARTS && !fits(parts, &mut cursor) {
            parts *= 2;
        }
        out.extend((0..parts).map(|k| at(parts, k)));
    }
    out.extend(times.last());
    out
}

/// The most samples a gap between two key times is split into for a curve.
const MOST_PARTS: usize = 256;

/// The rest pose's value of a channel.
fn rest_value(rest: &LocalPose, track: usize, channel: Channel) -> [f32; 4] {
    let joint = rest.joint(track).unwrap_or_default();
    match channel {
        Channel::Rotation => joint.rotation.to_array(),
        Channel::Translation => [
            joint.translation.x,
            joint.translation.y,
            joint.translation.z,
            0.0,
        ],
        Channel::Scale => [joint.scale.x, joint.scale.y, joint.scale.z, 0.0],
    }
}

/// Writes a channel's value into a pose.
fn put(pose: &mut LocalPose, track: usize, channel: Channel, c: [f32; 4]) {
    channel.put(pose.columns_mut(), track, c);
}

/// The dot product of two rotations' components.
fn quat_dot(a: [f32; 4], b: [f32; 4]) -> f32 {
    Quat::from_array(a).dot(Quat::from_array(b))
}

/// How far two values of a channel are apart: a rotation's chord |q − q'| (q' in q's
/// hemisphere), a translation's distance, a scale's largest relative difference.
fn chord(channel: Channel, a: [f32; 4], b: [f32; 4]) -> f32 {
    let sign = if channel == Channel::Rotation && quat_dot(a, b) < 0.0 {
        -1.0
    } else {
        1.0
    };
    match channel {
        Channel::Scale => (0..3)
            .map(|i| (a[i] - b[i]).abs() / a[i].abs().max(1e-6))
            .fold(0.0, f32::max),
        _ => (0..4)
            .map(|i| (a[i] - sign * b[i]).powi(2))
            .sum::<f32>()
            .sqrt(),
    }
}

/// What a channel's error costs at the joints' virtual vertices.
#[derive(Clone, Copy)]
struct Pricing<'a> {
    reference: &'a Reference,
    budget: f32,
}

impl Pricing<'_> {
    /// A bound on how far `value` in place of the source's moves any virtual vertex at
    /// measured time `e`: a rotation's chord c turns the joint's subtree by an angle whose
    /// chord at distance r is at most 2cr; a translation moves it by the error times the
    /// parent's scale; a scale by its relative error times the reach.
    fn bound(&self, c: &ChannelData, e: usize, value: [f32; 4]) -> f32 {
        let d = chord(c.channel, c.values[e], value);
        match c.channel {
            Channel::Rotation => 2.0 * d * self.reference.reach[e][c.track],
            Channel::Translation => d * self.reference.parent_scale[e][c.track],
            Channel::Scale => d * self.reference.reach[e][c.track],
        }
    }

    /// The form a channel takes: default or constant where that one value stays within a
    /// share of the budget at every time, else animated.
    fn form(&self, c: &ChannelData) -> ChannelForm {
        let within = |value: [f32; 4]| {
            (0..c.values.len()).all(|e| self.bound(c, e, value) <= self.budget * CONSTANT_SHARE)
        };
        if within(c.rest) {
            ChannelForm::Default
        } else if within(c.values[0]) {
            ChannelForm::Constant
        } else {
            ChannelForm::Animated
        }
    }
}

/// One segment's encoding under way: the channels, which of them are animated (and their
/// ranges), where the segment lies and the next segment's first keys.
struct Job<'s> {
    channels: &'s [ChannelData],
    indices: &'s [usize],
    animated: &'s [AnimatedChannel],
    span: Span,
    next_first: &'s [Option<[f32; 4]>],
}

/// Buffers a segment's checks reuse.
struct Scratch {
    pose: LocalPose,
    model: Vec<Affine3>,
    vertices: Vec<[Vec3; 3]>,
}

impl Scratch {
    fn new(skeleton: &Skeleton) -> Self {
        Self {
            pose: skeleton.rest.clone(),
            model: vec![Affine3::IDENTITY; skeleton.len()],
            vertices: Vec::new(),
        }
    }
}

/// A default or constant channel the budget needs animated (its index): encoding starts
/// over.
struct Promote(usize);

/// What encoding the segments reads.
struct Context<'a> {
    skeleton: &'a Skeleton,
    grid: &'a SampleTimes,
    measured: &'a [f32],
    pricing: Pricing<'a>,
    distance: f32,
    per: Per,
}

/// The animated channels, their headers (segment by segment) and each segment's encodings.
type Encoding = (Vec<AnimatedChannel>, Vec<SegmentHeader>, Vec<Vec<Encoded>>);

impl Context<'_> {
    /// Every segment, from the last to the first (each interpolates toward the next one's
    /// first key, so that one is settled first).
    fn encode(&self, channels: &mut [ChannelData]) -> Result<Encoding, Promote> {
        let samples = self.grid.len();
        let animated: Vec<AnimatedChannel> = channels
            .iter()
            .filter(|c| c.form == ChannelForm::Animated)
            .map(|c| clip_range(c, samples, self.per))
            .collect();
        let indices: Vec<usize> = (0..channels.len())
            .filter(|&i| channels[i].form == ChannelForm::Animated)
            .collect();
        let count = samples.div_ceil(SEGMENT);
        let mut segments: Vec<Vec<Encoded>> = vec![Vec::new(); count];
        let mut next_first: Vec<Option<[f32; 4]>> = vec![None; animated.len()];
        for s in (0..count).rev() {
            let span = Span {
                first: s * SEGMENT,
                len: segment_len(samples, s),
                last: s + 1 == count,
                per: self.per,
            };
            let mut chosen: Vec<Encoded> = indices
                .iter()
                .zip(&animated)
                .zip(&next_first)
                .map(|((&i, a), next)| self.first_choice(&channels[i], a, span, *next))
                .collect();
            let job = Job {
                channels,
                indices: &indices,
                animated: &animated,
                span,
                next_first: &next_first,
            };
            self.settle(&job, &mut chosen)?;
            for (k, encoded) in chosen.iter().enumerate() {
                next_first[k] = encoded.keys.first().copied();
            }
            segments[s] = chosen;
        }
        let headers = segments
            .iter()
            .flat_map(|s| s.iter().map(|e| e.header))
            .collect();
        Ok((animated, headers, segments))
    }

    /// The cheapest stride and bits whose bound stays within the channel's share at every
    /// time the segment decides, priced alone.
    fn first_choice(
        &self,
        c: &ChannelData,
        a: &AnimatedChannel,
        span: Span,
        next: Option<[f32; 4]>,
    ) -> Encoded {
        let limit = self.pricing.budget * CHANNEL_SHARE;
        let mut best: Option<(u64, Encoded)> = None;
        let strides = if span.last {
            0..=0
        } else {
            0..=MAX_STRIDE_LOG2
        };
        for stride in strides.rev() {
            let fits = |precision: Precision| {
                let encoded = encode_keys(c, a, span, stride, precision)?;
                let worst = self.worst_bound(c, a, span, &encoded, next);
                (worst <= limit).then_some(encoded)
            };
            let Some(mut found) = fits(Precision::Raw) else {
                continue;
            };
            // The error falls as the level rises: the lowest that fits, by bisection.
            let (mut low, mut high) = (0u8, MOST_BITS + 1);
            while low < high {
                let mid = (low + high) / 2;
                match fits(Precision::Level(mid)) {
                    Some(encoded) => {
                        high = mid;
                        found = encoded;
                    }
                    None => low = mid + 1,
                }
            }
            let cost = found.header.keys_bits(span.len, a.raw_floats());
            if best.as_ref().is_none_or(|(b, _)| cost < *b) {
                best = Some((cost, found));
            }
        }
        best.map(|(_, e)| e).unwrap_or_else(|| raw_keys(c, span, 0))
    }

    /// The largest bound of an encoding over the times its segment decides.
    fn worst_bound(
        &self,
        c: &ChannelData,
        a: &AnimatedChannel,
        span: Span,
        encoded: &Encoded,
        next: Option<[f32; 4]>,
    ) -> f32 {
        span.measured(self.grid.len())
            .map(|e| {
                self.pricing
                    .bound(c, e, self.value_at(a, span, encoded, next, e))
            })
            .fold(0.0, f32::max)
    }

    /// A channel's value at measured time `e` (in the segment), as playback decodes it.
    fn value_at(
        &self,
        a: &AnimatedChannel,
        span: Span,
        encoded: &Encoded,
        next: Option<[f32; 4]>,
        e: usize,
    ) -> [f32; 4] {
        let (sample, on_sample) = span.per.split(e);
        let stride = encoded.header.stride();
        let (from, to) = keys_around(sample - span.first, stride, on_sample);
        let first = encoded.keys[from / stride];
        let Some(to) = to else {
            return first;
        };
        let second = if to < span.len {
            encoded.keys[to / stride]
        } else {
            next.unwrap_or(first)
        };
        let (ta, tb) = (
            self.grid.time(span.first + from),
            self.grid.time(span.first + to),
        );
        between_keys(a, first, second, key_weight(self.measured[e], ta, tb))
    }

    /// Checks the segment through the hierarchy at every time it decides and raises the
    /// bits (or shortens the stride) of a channel on the chain of the joint that misses the
    /// budget most, until none does; then lowers each channel's bits (or lengthens its
    /// stride) wherever the segment still meets the budget without them, the dearest
    /// channels first: the bound that priced the first choice is only an upper bound.
    fn settle(&self, job: &Job<'_>, chosen: &mut [Encoded]) -> Result<(), Promote> {
        let mut scratch = Scratch::new(self.skeleton);
        // Every round raises one channel one step; a channel has some 20 steps.
        for _ in 0..(20 * chosen.len() + 1) {
            let Some((_, joint, e)) = self.miss(job, chosen, &mut scratch) else {
                break;
            };
            if !self.raise_on_chain(job, chosen, (joint, e))? {
                return Ok(()); // nothing left to raise: the closest the format comes
            }
        }
        if self.miss(job, chosen, &mut scratch).is_some() {
            return Ok(());
        }
        let cost = |k: usize, e: &Encoded| {
            e.header
                .keys_bits(job.span.len, job.animated[k].raw_floats())
        };
        loop {
            let mut order: Vec<usize> = (0..chosen.len()).collect();
            order.sort_by_key(|&k| std::cmp::Reverse(cost(k, &chosen[k])));
            let mut lowered = false;
            for k in order {
                let c = &job.channels[job.indices[k]];
                let h = chosen[k].header;
                let stride = h.stride_log2();
                let mut options = Vec::new();
                if !h.is_raw() {
                    // One component one bit fewer, each in turn.
                    let bits = h.bits();
                    for i in (0..3).filter(|&i| bits[i] > 0) {
                        let mut fewer = bits;
                        fewer[i] -= 1;
                        options.push((stride, Precision::Bits(fewer)));
                    }
                }
                if !job.span.last && stride < MAX_STRIDE_LOG2 {
                    options.push((stride + 1, precision_of(h)));
                }
                for (s, b) in options {
                    let Some(trial) = encode_keys(c, &job.animated[k], job.span, s, b) else {
                        continue;
                    };
                    if cost(k, &trial) >= cost(k, &chosen[k]) {
                        continue;
                    }
                    let kept_one = std::mem::replace(&mut chosen[k], trial);
                    if self.miss(job, chosen, &mut scratch).is_none() {
                        lowered = true;
                        break;
                    }
                    chosen[k] = kept_one;
                }
            }
            if !lowered {
                return Ok(());
            }
        }
    }

    /// Where a channel steps, the instant before the segment's first sample (none for the
    /// first segment): there the stepped channels still hold the last sample of the
    /// segment before and the others have all but reached this segment's first key. The
    /// segment before is settled later and checks it again with its own keys; this check,
    /// with the stepped channels at the source's values there, keeps this segment's first
    /// keys good enough that raising the stepped ones there (to raw at most) always meets
    /// the budget.
    fn before(&self, span: Span) -> Option<usize> {
        (span.first > 0 && self.per.0 == 3).then(|| self.per.sample(span.first) - 1)
    }

    /// Animated channel `k`'s value at measured time `e` with `encoded` as its keys in the
    /// segment: [`value_at`](Self::value_at), or at [`before`](Self::before) the stepped
    /// channels' source values and the others' first keys.
    fn decoded(&self, job: &Job<'_>, k: usize, encoded: &Encoded, e: usize) -> [f32; 4] {
        if Some(e) == self.before(job.span) {
            return if job.animated[k].blend == KeyBlend::Step {
                job.channels[job.indices[k]].values[e]
            } else {
                encoded.keys[0]
            };
        }
        self.value_at(&job.animated[k], job.span, encoded, job.next_first[k], e)
    }

    /// The time and joint where the segment, decoded as `chosen` says, misses the budget
    /// most (its error, the joint, the measured time), if anywhere.
    fn miss(
        &self,
        job: &Job<'_>,
        chosen: &[Encoded],
        scratch: &mut Scratch,
    ) -> Option<(f32, usize, usize)> {
        let mut missed: Option<(f32, usize, usize)> = None;
        for e in self
            .before(job.span)
            .into_iter()
            .chain(job.span.measured(self.grid.len()))
        {
            let pose = &mut scratch.pose;
            pose.clone_from(&self.skeleton.rest);
            for c in job
                .channels
                .iter()
                .filter(|c| c.form == ChannelForm::Constant)
            {
                put(pose, c.track, c.channel, c.values[0]);
            }
            for (k, &i) in job.indices.iter().enumerate() {
                let value = self.decoded(job, k, &chosen[k], e);
                put(pose, job.channels[i].track, job.channels[i].channel, value);
            }
            let parents = &self.skeleton.parents;
            let (model, at) = (&mut scratch.model, &mut scratch.vertices);
            pose_vertices(pose, parents, self.distance, model, at);
            let (error, joint) = worst(&scratch.vertices, &self.pricing.reference.vertices[e]);
            if error > self.pricing.budget && missed.is_none_or(|m| error > m.0) {
                missed = Some((error, joint, e));
            }
        }
        missed
    }

    /// Raises the channel on `joint`'s chain whose bound at `e` is largest; a default or
    /// constant one there is promoted instead, where it is the largest. `false` where none
    /// can be raised.
    fn raise_on_chain(
        &self,
        job: &Job<'_>,
        chosen: &mut [Encoded],
        (joint, e): (usize, usize),
    ) -> Result<bool, Promote> {
        let mut chain = Vec::new();
        let mut at = Some(joint);
        while let Some(j) = at {
            chain.push(j);
            at = self.skeleton.parents[j];
        }
        // The bound, the channel's place among the animated ones, its index.
        let mut largest: Option<(f32, Option<usize>, usize)> = None;
        for (i, c) in job.channels.iter().enumerate() {
            if !chain.contains(&c.track) {
                continue;
            }
            let (bound, k) = match c.form {
                ChannelForm::Animated => {
                    let Some(k) = job.indices.iter().position(|&x| x == i) else {
                        continue;
                    };
                    let h = chosen[k].header;
                    if h.is_raw() && h.stride_log2() == 0 {
                        continue;
                    }
                    let value = self.decoded(job, k, &chosen[k], e);
                    (self.pricing.bound(c, e, value), Some(k))
                }
                ChannelForm::Constant => (self.pricing.bound(c, e, c.values[0]), None),
                ChannelForm::Default => (self.pricing.bound(c, e, c.rest), None),
                ChannelForm::Absent => continue,
            };
            if largest.is_none_or(|l| bound > l.0) {
                largest = Some((bound, k, i));
            }
        }
        let Some((_, k, i)) = largest else {
            return Ok(false);
        };
        let Some(k) = k else {
            return Err(Promote(i));
        };
        let c = &job.channels[i];
        let h = chosen[k].header;
        let stride = h.stride_log2();
        let mut options = Vec::new();
        if !h.is_raw() {
            // Every component one bit more; past the most, raw.
            let bits = h.bits();
            options.push((
                stride,
                if bits.iter().all(|&b| b >= MOST_BITS) {
                    Precision::Raw
                } else {
                    Precision::Bits(bits.map(|b| (b + 1).min(MOST_BITS)))
                },
            ));
        }
        if stride > 0 {
            options.push((stride - 1, precision_of(h)));
        }
        let animated = &job.animated[k];
        let raised = options
            .into_iter()
            .filter_map(|(s, b)| encode_keys(c, animated, job.span, s, b))
            .map(|encoded| {
                let v = self.decoded(job, k, &encoded, e);
                (self.pricing.bound(c, e, v), encoded)
            })
            .min_by(|x, y| x.0.total_cmp(&y.0))
            .map(|(_, encoded)| encoded);
        chosen[k] = raised.unwrap_or_else(|| raw_keys(c, job.span, 0));
        Ok(true)
    }

    /// Measures the clip as playback decodes it, at every sample and halfway time.
    fn report(&self, clip: &CompressedClip, reference: &Reference, unit: f32) -> CompressionReport {
        let Scratch {
            mut pose,
            mut model,
            vertices: mut at,
        } = Scratch::new(self.skeleton);
        let mut cursor = TrackCursor::START;
        let mut errors = Vec::with_capacity(self.measured.len() * self.skeleton.len());
        for (e, &t) in self.measured.iter().enumerate() {
            pose.clone_from(&self.skeleton.rest);
            let _ = clip.sample(t, &mut cursor, &mut pose);
            pose_vertices(
                &pose,
                &self.skeleton.parents,
                self.distance,
                &mut model,
                &mut at,
            );
            errors.extend(
                at.iter()
                    .zip(&reference.vertices[e])
                    .map(|(a, b)| joint_error(a, b) * unit),
            );
        }
        errors.sort_by(f32::total_cmp);
        let worst_error = errors.last().copied().unwrap_or(0.0);
        let p99_error = errors
            .get((errors.len() * 99).div_ceil(100).saturating_sub(1))
            .copied()
            .unwrap_or(0.0);
        // Every track's three channels: those the source has, in their forms, the rest absent.
        let forms = ChannelForm::ALL.map(|form| {
            (0..clip.len())
                .flat_map(|track| Channel::ALL.map(|channel| clip.form(track, channel)))
                .filter(|&f| f == form)
                .count()
        });
        CompressionReport {
            raw_bytes: clip.raw_byte_size(),
            compressed_bytes: clip.byte_size(),
            worst_error,
            p99_error,
            source_samples: clip.source_samples,
            forms,
        }
    }
}

/// An animated channel's clip-wide range of each component, over its samples.
fn clip_range(c: &ChannelData, samples: usize, per: Per) -> AnimatedChannel {
    let mut min = [f32::INFINITY; 4];
    let mut max = [f32::NEG_INFINITY; 4];
    for g in 0..samples {
        for i in 0..4 {
            min[i] = min[i].min(c.values[per.sample(g)][i]);
            max[i] = max[i].max(c.values[per.sample(g)][i]);
        }
    }
    // Half floats where they hold the values: the minimum rounded down, the extent up so
    // that the range still reaches the maximum. The ranges only bound the segments', so a
    // half's coarseness costs nothing but the odd extra step.
    let n = c.channel.floats();
    let half = (0..n).all(|i| min[i].abs() < super::half::MAX && max[i].abs() < super::half::MAX);
    let mut extent: [f32; 4] = std::array::from_fn(|i| max[i] - min[i]);
    if half {
        for i in 0..n {
            min[i] = super::half::to_f32(super::half::floor(min[i]));
            let mut bits = super::half::ceil((max[i] - min[i]).max(0.0));
            while super::half::to_f32(bits) + min[i] < max[i] && bits < 0x7bff {
                bits += 1;
            }
            extent[i] = super::half::to_f32(bits);
        }
    }
    AnimatedChannel {
        track: c.track as u32,
        channel: c.channel,
        blend: c.blend,
        half,
        min,
        extent,
    }
}

/// How finely a segment's keys are stored.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Precision {
    /// As their floats.
    Raw,
    /// Each component at its own bits.
    Bits([u8; 3]),
    /// The component with the widest range at this many bits, the others at the fewest that
    /// give them a step as fine (a rotation's error is the length of the error in all
    /// components together, so equal steps spend the bits where the range is).
    Level(u8),
}

/// The precision a header stores its keys at.
fn precision_of(header: SegmentHeader) -> Precision {
    if header.is_raw() {
        Precision::Raw
    } else {
        Precision::Bits(header.bits())
    }
}

/// A channel's kept keys in a segment at `stride_log2` and `precision`, quantised and
/// decoded back. `None` for a rotation no component of which keeps one sign and stays away
/// from 0 over the kept keys (rebuilding it would lose precision): raw keys serve it.
fn encode_keys(
    c: &ChannelData,
    a: &AnimatedChannel,
    span: Span,
    stride_log2: u8,
    precision: Precision,
) -> Option<Encoded> {
    let stride = 1usize << stride_log2;
    if precision == Precision::Raw {
        return Some(raw_keys(c, span, stride_log2));
    }
    let values: Vec<[f32; 4]> = (0..span.len)
        .step_by(stride)
        .map(|local| c.values[span.per.sample(span.first + local)])
        .collect();
    let (dropped, negative) = if c.channel == Channel::Rotation {
        let (dropped, smallest) = (0..4)
            .map(|i| {
                let positive = values.iter().all(|v| v[i] > 0.0);
                let negative = values.iter().all(|v| v[i] < 0.0);
                let least = values
                    .iter()
                    .map(|v| v[i].abs())
                    .fold(f32::INFINITY, f32::min);
                (i, if positive || negative { least } else { 0.0 })
            })
            .max_by(|x, y| x.1.total_cmp(&y.1))
            .unwrap_or((0, 0.0));
        if smallest < 0.1 {
            return None;
        }
        (dropped, values[0][dropped] < 0.0)
    } else {
        (3, false)
    };
    let of = stored_components(c.channel == Channel::Rotation, dropped);
    let stored = |v: [f32; 4]| of.map(|i| v[i]);
    let mut ranges = [[0; 2]; 3];
    for (k, (&of, range)) in of.iter().zip(&mut ranges).enumerate() {
        let low = values
            .iter()
            .map(|v| stored(*v)[k])
            .fold(f32::INFINITY, f32::min);
        let high = values
            .iter()
            .map(|v| stored(*v)[k])
            .fold(f32::NEG_INFINITY, f32::max);
        *range = segment_range(a.min[of], a.extent[of], low, high);
    }
    let bits = match precision {
        Precision::Bits(bits) => bits,
        Precision::Level(level) => {
            let sizes: [f32; 3] =
                std::array::from_fn(|k| a.extent[of[k]] * f32::from(ranges[k][1]));
            let widest = sizes.iter().copied().fold(0.0, f32::max);
            let steps = ((1u32 << level) - 1) as f32;
            sizes.map(|size| {
                (0..=level)
                    .find(|&b| size * steps <= widest * ((1u32 << b) - 1) as f32)
                    .unwrap_or(level)
            })
        }
        Precision::Raw => return Some(raw_keys(c, span, stride_log2)),
    };
    let mut header = SegmentHeader::new(bits, stride_log2, dropped as u8, negative);
    header.range = ranges;
    let ints: Vec<[u32; 4]> = values
        .iter()
        .map(|v| {
            let s = stored(*v);
            let mut q = [0; 4];
            for (k, q) in q.iter_mut().take(3).enumerate() {
                *q = quantize(
                    s[k],
                    (a.min[of[k]], a.extent[of[k]]),
                    header.range[k],
                    u32::from(bits[k]),
                );
            }
            q
        })
        .collect();
    let decoder = KeyDecoder::new(a, header);
    let keys = ints.iter().map(|&q| decoder.value(q)).collect();
    Some(Encoded { header, ints, keys })
}

/// A channel's kept keys in a segment as their floats.
fn raw_keys(c: &ChannelData, span: Span, stride_log2: u8) -> Encoded {
    let keys: Vec<[f32; 4]> = (0..span.len)
        .step_by(1 << stride_log2)
        .map(|local| c.values[span.per.sample(span.first + local)])
        .collect();
    Encoded {
        header: SegmentHeader::raw(stride_log2),
        ints: keys.iter().map(|k| k.map(f32::to_bits)).collect(),
        keys,
    }
}
