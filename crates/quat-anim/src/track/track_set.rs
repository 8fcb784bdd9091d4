//! Many joints' tracks packed for playback: the runtime form of a clip.

use super::interpolation::{Interpolation, Vec3Interpolation};
use super::key_times::TrackCursor;
use super::key_times::{Segment, locate_with_cursor};
use super::rotation_track::RotationTrack;
use super::rotation_track::evaluate_rotation;
use super::vec3_track::Vec3Track;
use super::vec3_track::evaluate_vec3;
use crate::math::lanes::{Block, F32x4, Listed, fours, nlerp4, slerp4};
use crate::math::{Quat, Vec3};

/// How many slerps [`TrackSet::sample`] gathers before interpolating them together: two SSE
/// registers' worth of lanes per component.
const LANES: usize = 8;

/// The fewest tracks of a vector channel that take the four-lane lerp: below three, a lerp
/// a track costs less than gathering the keys into lanes and back (a glTF clip's one
/// translated root measured 3 % slower a frame in the four lanes).
const FOUR_LANE_LERPS: usize = 3;

/// Where one track's keys lie in a [`TrackSet`]'s arrays: 20 bytes, so a skeleton's spans
/// share a few cache lines.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Span<M> {
    /// The first key, into the values.
    start: u32,
    /// The number of keys, at least 1.
    len: u32,
    /// The first key's time, into the set's pool of times, which tracks with the same key
    /// times share.
    times: u32,
    /// The first key's tangents; unused for modes without them.
    tangents: u32,
    interpolation: M,
}

impl<M> Span<M> {
    #[inline(always)]
    fn slices<'a, V, W>(
        &self,
        times: &'a [f32],
        values: &'a [V],
        tangents: &'a [W],
    ) -> Keys<'a, V, W> {
        let (start, len) = (self.start as usize, self.len as usize);
        let time = self.times as usize;
        let tangent_start = (self.tangents as usize).min(tangents.len());
        let tangent_end = (tangent_start + len).min(tangents.len());
        Keys {
            times: &times[time..time + len],
            values: &values[start..start + len],
            tangents: &tangents[tangent_start..tangent_end],
        }
    }
}

/// The segment search of one sampling call, shared by the tracks whose keys fall at the
/// same times (every channel of a glTF animation whose samplers share an input, every
/// channel of a BVH take): a track keyed at the times searched just before takes that
/// answer, which depends only on the times and `t`, and neither reads nor moves its own
/// cursor, so that a skeleton's sampling touches one cursor per run of times, not one per
/// track.
#[derive(Clone, Copy)]
struct SharedSearch {
    /// The times searched last, as `(start in the pool, len)`; `len` 0 before the first.
    times: (u32, u32),
    segment: Segment,
}

impl SharedSearch {
    const NONE: Self = Self {
        times: (0, 0),
        segment: Segment::Key(0),
    };

    /// The segment of `keys` (a span's, starting at `start` in the pool) holding `t`,
    /// searched from `cursor` unless the last search was over the same times.
    #[inline(always)]
    fn locate(&mut self, start: u32, keys: &[f32], t: f32, cursor: &mut TrackCursor) -> Segment {
        let times = (start, keys.len() as u32);
        if self.times != times {
            self.segment = locate_with_cursor(keys, t, cursor);
            self.times = times;
        }
        self.segment
    }
}

/// The pool of key times a [`TrackSet`] is built with: each distinct run of times is stored
/// once, so tracks keyed at the same times share one run and one search.
#[derive(Default)]
struct TimePool {
    times: Vec<f32>,
    /// The distinct runs stored, as `(start, len)`: a clip has a few.
    runs: Vec<(u32, u32)>,
}

impl TimePool {
    /// Where `times` lie in the pool, appending them unless an equal run (bit for bit) is
    /// already there.
    fn insert(&mut self, times: &[f32]) -> u32 {
        let same = |&&(start, len): &&(u32, u32)| {
            let stored = &self.times[start as usize..(start + len) as usize];
            stored.len() == times.len()
                && stored
                    .iter()
                    .zip(times)
                    .all(|(a, b)| a.to_bits() == b.to_bits())
        };
        if let Some(&(start, _)) = self.runs.iter().find(same) {
            return start;
        }
        let index = |n: usize| u32::try_from(n).unwrap_or(u32::MAX);
        let run = (index(self.times.len()), index(times.len()));
        self.times.extend_from_slice(times);
        self.runs.push(run);
        run.0
    }
}

struct Keys<'a, V, W> {
    times: &'a [f32],
    values: &'a [V],
    tangents: &'a [W],
}

/// The tracks of a whole skeleton, packed for playback in the spirit of ozz-animation's
/// runtime data: every rotation key of every track in one contiguous array, translations
/// likewise, their times in one pool where each distinct run of times is stored once, and
/// per track only ranges into them. Tracks keyed at the same times (every channel of most
/// clips) share one segment search per sample. Built once from
/// validated [`RotationTrack`]s (and optional [`Vec3Track`]s), immutable afterwards, so one set
/// is shared by every skeleton that plays it; the only per-instance state is a pair of
/// [`TrackCursor`]s per track.
///
/// [`sample`](Self::sample) evaluates every track at one time into caller-owned arrays. It
/// gives exactly the values the source tracks' `sample_with_cursor` gives (the same formulas,
/// the same arithmetic), and batches slerps across tracks so they run several lanes at once.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TrackSet {
    /// Every channel's key times, each distinct run once ([`TimePool`]).
    times: Vec<f32>,
    rotations: Vec<Quat>,
    rotation_tangents: Vec<[Quat; 2]>,
    rotation_spans: Vec<Span<Interpolation>>,
    translation: Vec3Channel,
    scale: Vec3Channel,
    duration: f32,
    /// Where every rotation track slerps, or every one nlerps, between keys at the same times
    /// (most clips: a glTF animation whose samplers share one input, a BVH take), that mode:
    /// then one search places them all, and four tracks' keys go straight into a four-lane
    /// slerp or nlerp.
    rotations_on_one_run: Option<Interpolation>,
}

/// One kind of vector track (translation or scale) of every joint, packed: the same layout
/// serves both, so they are packed and sampled by the same code.
#[derive(Clone, Debug, Default, PartialEq)]
struct Vec3Channel {
    values: Vec<Vec3>,
    tangents: Vec<[Vec3; 2]>,
    /// Per track, `None` where the track has none of this channel.
    spans: Vec<Option<Span<Vec3Interpolation>>>,
    /// The tracks that have this channel, in order: what sampling visits, so a skeleton with
    /// one translated joint pays for one.
    tracks: Vec<u32>,
    /// Whether every track that has this channel lerps between keys at the same times, and
    /// there are at least [`FOUR_LANE_LERPS`] of them: then one search places them all, and
    /// four tracks' keys go straight into a four-lane lerp.
    lerps_on_one_run: bool,
}

impl Vec3Channel {
    /// Appends a track's keys (or its absence) as the next track's entry, its times to the
    /// set's pool.
    fn push(&mut self, pool: &mut TimePool, track: Option<&Vec3Track>) {
        if track.is_some() {
            self.tracks
                .push(u32::try_from(self.spans.len()).unwrap_or(u32::MAX));
        }
        let span = track.map(|track| {
            append(
                (pool, &mut self.values, &mut self.tangents),
                (track.times(), track.values(), track.tangents()),
                track.interpolation(),
            )
        });
        self.spans.push(span);
    }

    /// Settles what the tracks pushed share, once they are all in.
    fn finish(&mut self) {
        let first = self.spans.iter().flatten().next().map(|s| (s.times, s.len));
        self.lerps_on_one_run = self.tracks.len() >= FOUR_LANE_LERPS
            && self.spans.iter().flatten().all(|span| {
                span.interpolation == Vec3Interpolation::Linear
                    && Some((span.times, span.len)) == first
            });
    }

    /// The listed `(track, entry)` pairs' values at `t` into their entries of `out`, for the
    /// tracks that have this channel (the other entries keep what they hold), each searching
    /// from its cursor `column` of `cursors` as [`TrackSet::sample`] does; the keys' times in
    /// `times` (the set's pool). Where every track lerps on one run of times, four at a time
    /// by the same operations per lane as [`Vec3::lerp`], so the same bits.
    #[inline(always)]
    fn sample_into(
        &self,
        (times, search): (&[f32], &mut SharedSearch),
        t: f32,
        pairs: impl Iterator<Item = (usize, usize)> + Clone,
        (cursors, column): (&mut [[TrackCursor; 3]], usize),
        out: &mut [Vec3],
    ) {
        if self.lerps_on_one_run {
            self.lerp_on_one_run((times, search), t, pairs, (cursors, column), out);
            return;
        }
        for (track, at) in pairs {
            let cursor = &mut cursors[track][column];
            if let Some(value) = self.sample((times, search), track, t, cursor) {
                out[at] = value;
            }
        }
    }

    /// [`sample_into`](Self::sample_into)'s four-lane form, out of line so that the loop of
    /// the usual clip (one or two vector tracks) keeps its registers.
    #[inline(never)]
    fn lerp_on_one_run(
        &self,
        (times, search): (&[f32], &mut SharedSearch),
        t: f32,
        pairs: impl Iterator<Item = (usize, usize)> + Clone,
        (cursors, column): (&mut [[TrackCursor; 3]], usize),
        out: &mut [Vec3],
    ) {
        let with = pairs.filter_map(|(track, at)| Some((self.spans[track]?, track, at)));
        // Looked at, not taken, as in `sample_on_one_run`.
        let Some((span, first, _)) = with.clone().next() else {
            return;
        };
        let keys = span.slices(times, &self.values, &self.tangents).times;
        let segment = search.locate(span.times, keys, t, &mut cursors[first][column]);
        let pairs = with.map(|(span, _, at)| (span.start as usize, at));
        let values = &self.values;
        interpolate_keyed_alike((values, out), segment, pairs, |from, to, u, at, out| {
            let (v0, v1) = (from.vecs(values), to.vecs(values));
            let keep = F32x4::splat(1.0) - u;
            let lerped = core::array::from_fn(|k| v0[k] * keep + v1[k] * u);
            at.put_vecs(lerped, out);
        });
    }

    /// Track `track`'s value at `t`, if it has one of this channel, its keys' times in
    /// `times` (the set's pool) and its search shared through `search`.
    #[inline(always)]
    fn sample(
        &self,
        (times, search): (&[f32], &mut SharedSearch),
        track: usize,
        t: f32,
        cursor: &mut TrackCursor,
    ) -> Option<Vec3> {
        self.spans[track].as_ref().map(|span| {
            let keys = span.slices(times, &self.values, &self.tangents);
            let segment = search.locate(span.times, keys.times, t, cursor);
            evaluate_vec3(keys.values, keys.tangents, span.interpolation, segment)
        })
    }

    /// Applies `value(track, v)` to every key value and `tangent(track, v)` to every tangent
    /// of each track, for turning a set into offsets from a reference.
    fn map_keys(
        &mut self,
        value: impl Fn(usize, Vec3) -> Vec3,
        tangent: impl Fn(usize, Vec3) -> Vec3,
    ) {
        for (track, span) in self.spans.iter().enumerate() {
            let Some(span) = span else { continue };
            for_each_key(
                span,
                |mode| mode == Vec3Interpolation::CubicSpline,
                (&mut self.values, &mut self.tangents),
                |v| *v = value(track, *v),
                |v| *v = tangent(track, *v),
            );
        }
    }
}

/// Calls `value` on each of a span's key values and, where its mode has tangents
/// (`has_tangents`), `tangent` on each of its tangents. A span without tangents still points
/// at the end of the tangents appended before it, where a later track's may lie: those must
/// not be touched.
fn for_each_key<V, M: Copy>(
    span: &Span<M>,
    has_tangents: impl Fn(M) -> bool,
    (values, tangents): (&mut [V], &mut [[V; 2]]),
    value: impl FnMut(&mut V),
    tangent: impl FnMut(&mut V),
) {
    let (start, len) = (span.start as usize, span.len as usize);
    values[start..start + len].iter_mut().for_each(value);
    if has_tangents(span.interpolation) {
        let tangent_start = (span.tangents as usize).min(tangents.len());
        let tangent_end = (tangent_start + len).min(tangents.len());
        tangents[tangent_start..tangent_end]
            .iter_mut()
            .flatten()
            .for_each(tangent);
    }
}

/// One joint's tracks, as [`TrackSet::new`] packs them: a rotation track and optionally a
/// translation and a scale track. `(rotation, translation)` pairs convert into it.
#[derive(Clone, Copy, Debug)]
pub struct JointTracks<'a> {
    /// The rotation track.
    pub rotation: &'a RotationTrack,
    /// The translation track, if the joint has one.
    pub translation: Option<&'a Vec3Track>,
    /// The scale track, if the joint has one.
    pub scale: Option<&'a Vec3Track>,
}

impl<'a> From<(&'a RotationTrack, Option<&'a Vec3Track>)> for JointTracks<'a> {
    #[inline]
    fn from((rotation, translation): (&'a RotationTrack, Option<&'a Vec3Track>)) -> Self {
        Self {
            rotation,
            translation,
            scale: None,
        }
    }
}

/// Which cursor of a track the rotation pass moves: the first of the track's two
/// (rotation, translation) or three (and scale).
trait RotationCursors {
    fn rotation_cursor(&mut self, track: usize) -> &mut TrackCursor;
}

impl RotationCursors for [[TrackCursor; 3]] {
    #[inline(always)]
    fn rotation_cursor(&mut self, track: usize) -> &mut TrackCursor {
        &mut self[track][0]
    }
}

impl RotationCursors for [[TrackCursor; 2]] {
    #[inline(always)]
    fn rotation_cursor(&mut self, track: usize) -> &mut TrackCursor {
        &mut self[track][0]
    }
}

/// Appends `values` (with their `times` and `tangents`) to packed arrays, returning the span;
/// the times go to the pool, shared with any track keyed at the same times. A set's arrays
/// are indexed by `u32`, ample for any skeleton's clip (4 billion keys).
fn append<V: Copy, W: Copy, M>(
    (pool, all_values, all_tangents): (&mut TimePool, &mut Vec<V>, &mut Vec<W>),
    (times, values, tangents): (&[f32], &[V], &[W]),
    interpolation: M,
) -> Span<M> {
    let index = |n: usize| u32::try_from(n).unwrap_or(u32::MAX);
    let span = Span {
        start: index(all_values.len()),
        len: index(values.len()),
        times: pool.insert(times),
        tangents: index(all_tangents.len()),
        interpolation,
    };
    all_values.extend_from_slice(values);
    all_tangents.extend_from_slice(tangents);
    span
}

impl TrackSet {
    /// Packs `tracks`, one entry per joint: a rotation track and optionally a translation
    /// and a scale track ([`JointTracks`], or a `(rotation, translation)` pair). Track `i` of
    /// the set is entry `i`.
    #[must_use]
    pub fn new<'a, T: Into<JointTracks<'a>>>(tracks: impl IntoIterator<Item = T>) -> Self {
        let mut set = Self::default();
        let mut pool = TimePool::default();
        for joint in tracks {
            let JointTracks {
                rotation,
                translation,
                scale,
            } = joint.into();
            let span = append(
                (&mut pool, &mut set.rotations, &mut set.rotation_tangents),
                (rotation.times(), rotation.keys(), rotation.tangents()),
                rotation.interpolation(),
            );
            set.rotation_spans.push(span);
            set.duration = set.duration.max(rotation.duration());
            for vector in [translation, scale].into_iter().flatten() {
                set.duration = set.duration.max(vector.duration());
            }
            set.translation.push(&mut pool, translation);
            set.scale.push(&mut pool, scale);
        }
        set.times = pool.times;
        set.translation.finish();
        set.scale.finish();
        set.rotations_on_one_run = set.rotation_spans.first().and_then(|first| {
            let lanes = matches!(
                first.interpolation,
                Interpolation::Slerp | Interpolation::Nlerp
            );
            let alike = set.rotation_spans.iter().all(|span| {
                span.interpolation == first.interpolation
                    && (span.times, span.len) == (first.times, first.len)
            });
            (lanes && alike).then_some(first.interpolation)
        });
        set
    }

    /// The number of tracks.
    #[inline]
    #[must_use]
    pub fn len(&self) -> usize {
        self.rotation_spans.len()
    }

    /// Whether the set has no tracks.
    #[inline]
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.rotation_spans.is_empty()
    }

    /// The time of the last key of any track (0 for an empty set).
    #[inline]
    #[must_use]
    pub fn duration(&self) -> f32 {
        self.duration
    }

    /// Whether track `track` has a translation track.
    #[inline]
    #[must_use]
    pub fn has_translation(&self, track: usize) -> bool {
        self.translation
            .spans
            .get(track)
            .is_some_and(Option::is_some)
    }

    /// Whether track `track` has a scale track.
    #[inline]
    #[must_use]
    pub fn has_scale(&self, track: usize) -> bool {
        self.scale.spans.get(track).is_some_and(Option::is_some)
    }

    /// The number of rotation, translation and scale keys of all tracks.
    #[inline]
    #[must_use]
    pub fn key_count(&self) -> usize {
        self.rotations.len() + self.translation.values.len() + self.scale.values.len()
    }

    /// The set as offsets from a reference pose, one entry per track in each slice: track
    /// `i`'s rotation keys become rᵢ⁻¹·q, its translations t − tᵢ and its scales s ⊘ sᵢ
    /// (component-wise; a zero reference component leaves that component's offset at 1),
    /// tangents alike (rotation and scale tangents transform as their keys do, translation
    /// tangents are unchanged), so that sampling the result at any time gives exactly the
    /// offset of the source's sample: rᵢ⁻¹ commutes with every interpolation mode, being a
    /// fixed rotation applied to both ends. Layered additively on a base equal to the
    /// reference, the offsets give back the source.
    ///
    /// Tracks past the end of a reference slice are left as they are. Offline work: it
    /// allocates the new set.
    #[must_use]
    pub fn to_additive(
        &self,
        reference_rotations: &[Quat],
        reference_translations: &[Vec3],
        reference_scales: &[Vec3],
    ) -> Self {
        let mut set = self.clone();
        for (span, reference) in set.rotation_spans.iter().zip(reference_rotations) {
            let inverse = reference.inverse();
            for_each_key(
                span,
                |mode| matches!(mode, Interpolation::Squad | Interpolation::CubicSpline),
                (&mut set.rotations, &mut set.rotation_tangents),
                |q| *q = inverse * *q,
                |q| *q = inverse * *q,
            );
        }
        let reference = |slice: &[Vec3], track: usize| slice.get(track).copied();
        set.translation.map_keys(
            |track, t| reference(reference_translations, track).map_or(t, |r| t - r),
            |_, tangent| tangent,
        );
        // A zero reference component cannot be divided out: its offset stays 1 (tangent 0).
        let divide = |track: usize, s: Vec3, at_zero: f32| {
            reference(reference_scales, track).map_or(s, |r| {
                let ratio = |s: f32, r: f32| if r == 0.0 { at_zero } else { s / r };
                Vec3::new(ratio(s.x, r.x), ratio(s.y, r.y), ratio(s.z, r.z))
            })
        };
        set.scale.map_keys(
            |track, s| divide(track, s, 1.0),
            |track, s| divide(track, s, 0.0),
        );
        set
    }

    /// Samples every track at time `t`: track `i`'s rotation into `rotations[i]` and, where it
    /// has one, its translation into `translations[i]` (`None` where it has none), searching
    /// from `cursors[i]` = `[rotation, translation]` and leaving them at the segments found;
    /// a channel keyed at the same times as the channel searched just before it takes that
    /// search's segment and leaves its own cursor as it was (tracks keyed alike share one
    /// search, which touches one cursor). Only the tracks that every slice covers are sampled (slices of the set's
    /// [`len`](Self::len) cover them all).
    ///
    /// Slerp and Squad tracks are gathered eight at a time into columns (structure of
    /// arrays) and interpolated together by a branch-free slerp kernel the compiler
    /// vectorises (Squad is three slerps); every other mode is evaluated one track at a
    /// time. Either way the result is bit-for-bit the
    /// source track's.
    pub fn sample(
        &self,
        t: f32,
        cursors: &mut [[TrackCursor; 2]],
        rotations: &mut [Quat],
        translations: &mut [Option<Vec3>],
    ) {
        let count = self
            .len()
            .min(cursors.len())
            .min(rotations.len())
            .min(translations.len());
        let mut search = SharedSearch::NONE;
        let shared = &mut search;
        self.sample_rotations(t, (0..count).map(|i| (i, i)), cursors, rotations, shared);
        for track in 0..count {
            let cursor = &mut cursors[track][1];
            translations[track] = self
                .translation
                .sample((&self.times, shared), track, t, cursor);
        }
    }

    /// Samples every channel of tracks `0..count` at `t` into columns: rotations always,
    /// translations and scales where the track has them (the other entries keep what they
    /// hold), each channel searching from its own cursor of the track's three as
    /// [`sample`](Self::sample) does. The caller has checked that every slice holds `count`
    /// entries. Bit-for-bit the source tracks' values, as
    /// [`sample`](Self::sample).
    pub(crate) fn sample_columns(
        &self,
        t: f32,
        count: usize,
        cursors: &mut [[TrackCursor; 3]],
        rotations: &mut [Quat],
        translations: &mut [Vec3],
        scales: &mut [Vec3],
    ) {
        let mut search = SharedSearch::NONE;
        self.sample_rotations(
            t,
            (0..count).map(|i| (i, i)),
            cursors,
            rotations,
            &mut search,
        );
        for (channel, column, out) in [
            (&self.translation, 1, translations),
            (&self.scale, 2, scales),
        ] {
            let tracks = channel.tracks.iter().map(|&track| track as usize);
            let pairs = tracks.take_while(|&track| track < count).map(|i| (i, i));
            let shared = (&self.times[..], &mut search);
            channel.sample_into(shared, t, pairs, (&mut *cursors, column), out);
        }
    }

    /// [`sample_columns`](Self::sample_columns) of the listed tracks only, each into the entry
    /// it names: `(track, entry)` pairs, each track below the set's length and each entry
    /// within every output slice. What a layer reads: only the tracks its mask lets
    /// through, straight into its joints' places. The other entries keep what they hold.
    /// Bit-for-bit the source tracks' values.
    pub(crate) fn sample_columns_into(
        &self,
        t: f32,
        tracks: &[(u32, u32)],
        cursors: &mut [[TrackCursor; 3]],
        rotations: &mut [Quat],
        translations: &mut [Vec3],
        scales: &mut [Vec3],
    ) {
        let pairs = tracks
            .iter()
            .map(|&(track, at)| (track as usize, at as usize));
        let mut search = SharedSearch::NONE;
        self.sample_rotations(t, pairs.clone(), cursors, rotations, &mut search);
        for (channel, column, out) in [
            (&self.translation, 1, translations),
            (&self.scale, 2, scales),
        ] {
            if channel.tracks.is_empty() {
                continue;
            }
            let shared = (&self.times[..], &mut search);
            channel.sample_into(shared, t, pairs.clone(), (&mut *cursors, column), out);
        }
    }

    /// The rotation pass of sampling over `tracks`, `(track, entry)` pairs (each track's
    /// rotation written to its entry of `rotations`), which every slice covers: gathered
    /// `LANES` tracks at a time, their segment searches shared through `search`.
    #[inline(always)]
    fn sample_rotations<C: RotationCursors + ?Sized>(
        &self,
        t: f32,
        tracks: impl Iterator<Item = (usize, usize)> + Clone,
        cursors: &mut C,
        rotations: &mut [Quat],
        search: &mut SharedSearch,
    ) {
        if let Some(mode) = self.rotations_on_one_run {
            self.sample_on_one_run(mode, t, tracks, cursors, rotations, search);
            return;
        }
        // Lanes are cleared by their length only: a stale lane holds an earlier pair of unit
        // keys (or the initial zeros), finite either way, and its result is never written.
        let mut batches = Batches::default();
        let mut in_chunk = 0;
        for (track, at) in tracks {
            let span = &self.rotation_spans[track];
            let rotation_cursor = cursors.rotation_cursor(track);
            let keys = span.slices(&self.times, &self.rotations, &self.rotation_tangents);
            let segment = search.locate(span.times, keys.times, t, rotation_cursor);
            match (span.interpolation, segment) {
                (
                    Interpolation::Slerp,
                    Segment::Between {
                        index, fraction, ..
                    },
                ) => {
                    let (q0, q1) = (keys.values[index], keys.values[index + 1]);
                    batches.slerp.push(at, q0, q1, fraction);
                }
                (
                    Interpolation::Squad,
                    Segment::Between {
                        index, fraction, ..
                    },
                ) => {
                    let (q0, q1) = (keys.values[index], keys.values[index + 1]);
                    let (s0, s1) = (keys.tangents[index][1], keys.tangents[index + 1][0]);
                    let [along, inner] = batches.squad.get_or_insert_with(Default::default);
                    along.push(at, q0, q1, fraction);
                    inner.push(at, s0, s1, fraction);
                }
                // Nlerp and fast slerp already fill the four SSE2 lanes with one quaternion's
                // components; gathered across tracks they measured slower, so they stay one
                // track at a time, with every mode on a key.
                (mode, segment) => {
                    rotations[at] = evaluate_rotation(keys.values, keys.tangents, mode, segment);
                }
            }
            in_chunk += 1;
            if in_chunk == LANES {
                batches.finish(rotations);
                batches.clear();
                in_chunk = 0;
            }
        }
        if in_chunk > 0 {
            batches.finish(rotations);
        }
    }
}

impl TrackSet {
    /// [`sample_rotations`](Self::sample_rotations) where every track slerps (or every one
    /// nlerps, `mode`) between keys at the same times: the first track's search places them
    /// all, and each four tracks' keys load as columns into one [`slerp4`] or [`nlerp4`] (a
    /// short last four repeats its last track) and store back, with the fraction the same in
    /// every lane. The same operations per lane as each track's own slerp or nlerp, so the
    /// same bits.
    #[inline(always)]
    fn sample_on_one_run<C: RotationCursors + ?Sized>(
        &self,
        mode: Interpolation,
        t: f32,
        tracks: impl Iterator<Item = (usize, usize)> + Clone,
        cursors: &mut C,
        rotations: &mut [Quat],
        search: &mut SharedSearch,
    ) {
        // The first track is looked at, not taken: the loops below run over `tracks` as they
        // are (chaining it back on measured 1 % more instructions a frame).
        let Some(first) = tracks.clone().next() else {
            return;
        };
        let span = self.rotation_spans[first.0];
        let times = span
            .slices(&self.times, &self.rotations, &self.rotation_tangents)
            .times;
        let segment = search.locate(span.times, times, t, cursors.rotation_cursor(first.0));
        let pairs = tracks.map(|(track, at)| (self.rotation_spans[track].start as usize, at));
        let keys = &self.rotations;
        interpolate_keyed_alike((keys, rotations), segment, pairs, |from, to, u, at, out| {
            let (q0, q1) = (from.quats(keys), to.quats(keys));
            let between = if mode == Interpolation::Nlerp {
                nlerp4(q0, q1, u)
            } else {
                slerp4(q0, q1, u)
            };
            at.put_quats(between, out);
        });
    }
}

/// The values at `segment` of tracks keyed alike (its segment found once for them all), each
/// `(first key, entry)` pair's into its entry of `out`: on a key, that key's value; between
/// two, `four_lanes(from, to, fraction, entries, out)` for each four pairs' keys (a short
/// last four repeating its last pair), the fraction the same in every lane. What the
/// rotations' four-lane slerps and nlerps and the vector channels' lerps share.
#[inline(always)]
fn interpolate_keyed_alike<V: Copy>(
    (keys, out): (&[V], &mut [V]),
    segment: Segment,
    pairs: impl Iterator<Item = (usize, usize)>,
    mut four_lanes: impl FnMut(Listed, Listed, F32x4, Listed, &mut [V]),
) {
    let (index, fraction) = match segment {
        Segment::Key(key) => {
            for (start, at) in pairs {
                out[at] = keys[start + key];
            }
            return;
        }
        Segment::Between {
            index, fraction, ..
        } => (index, F32x4::splat(fraction)),
    };
    for four in fours(pairs) {
        let from = Listed(four.map(|(start, _)| start + index));
        let to = Listed(from.0.map(|key| key + 1));
        four_lanes(from, to, fraction, Listed(four.map(|(_, at)| at)), out);
    }
}

/// One chunk's gathered interpolations, a batch per kind of kernel.
#[derive(Default)]
struct Batches {
    slerp: LaneBatch,
    /// Squad's two slerps, qᵢ to qᵢ₊₁ and sᵢ to sᵢ₊₁ at t, the same tracks in the same lanes;
    /// made (and zeroed) only when a chunk has a squad track.
    squad: Option<[LaneBatch; 2]>,
}

impl Batches {
    #[inline]
    fn clear(&mut self) {
        self.slerp.len = 0;
        for batch in self.squad.iter_mut().flatten() {
            batch.len = 0;
        }
    }

    /// Runs each kernel over its lanes and writes the results into the tracks' slots.
    #[inline]
    fn finish(&self, rotations: &mut [Quat]) {
        let slerp = &self.slerp;
        if slerp.len > 0 {
            let out = slerp_lanes(&slerp.from, &slerp.to, &slerp.fraction, slerp.len);
            slerp.write(&out, rotations);
        }
        if let Some([along, inner]) = &self.squad
            && along.len > 0
        {
            // squad = slerp(slerp(qᵢ, qᵢ₊₁, t), slerp(sᵢ, sᵢ₊₁, t), 2t(1 − t)).
            let used = along.len;
            let outer = slerp_lanes(&along.from, &along.to, &along.fraction, used);
            let inner = slerp_lanes(&inner.from, &inner.to, &inner.fraction, used);
            let weight = along.fraction.map(|t| 2.0 * t * (1.0 - t));
            along.write(&slerp_lanes(&outer, &inner, &weight, used), rotations);
        }
    }
}

/// Up to `LANES` pairs of keys waiting to be interpolated together, as columns w, x, y, z,
/// with their fractions and the tracks they belong to.
#[derive(Default)]
struct LaneBatch {
    from: [[f32; LANES]; 4],
    to: [[f32; LANES]; 4],
    fraction: [f32; LANES],
    track: [usize; LANES],
    len: usize,
}

impl LaneBatch {
    #[inline]
    fn push(&mut self, track: usize, from: Quat, to: Quat, fraction: f32) {
        let lane = self.len;
        for (c, (f, t)) in from.to_array().into_iter().zip(to.to_array()).enumerate() {
            self.from[c][lane] = f;
            self.to[c][lane] = t;
        }
        self.fraction[lane] = fraction;
        self.track[lane] = track;
        self.len += 1;
    }

    /// Writes the used lanes' results into their tracks' slots.
    #[inline]
    fn write(&self, out: &[[f32; LANES]; 4], rotations: &mut [Quat]) {
        for lane in 0..self.len {
            rotations[self.track[lane]] =
                Quat::new(out[0][lane], out[1][lane], out[2][lane], out[3][lane]);
        }
    }
}

/// [`Quat::slerp`](crate::Quat::slerp) of the first `used` of `N` pairs held as columns
/// `[w, x, y, z]`, four lanes at a time by [`slerp4`] (the same operations in the same order,
/// so the results are identical): a chunk of three tracks costs one four-lane slerp, not
/// two. Lanes past `used` in the last four are computed from whatever they hold (finite:
/// zeros or earlier keys), never a trap, and their results are not to be read; the rest of
/// the output is zeros. `N` is a multiple of 4.
#[inline]
fn slerp_lanes<const N: usize>(
    from: &[[f32; N]; 4],
    to: &[[f32; N]; 4],
    fraction: &[f32; N],
    used: usize,
) -> [[f32; N]; 4] {
    let mut out = [[0.0; N]; 4];
    for base in (0..used.min(N)).step_by(4) {
        let four = |column: &[f32; N]| {
            let lanes: &[f32; 4] = column[base..base + 4].try_into().expect("four lanes");
            F32x4::from_array(*lanes)
        };
        let columns = |quats: &[[f32; N]; 4]| core::array::from_fn(|c| four(&quats[c]));
        let result = slerp4(columns(from), columns(to), four(fraction));
        for (column, lanes) in out.iter_mut().zip(result) {
            column[base..base + 4].copy_from_slice(&lanes.to_array());
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rotation(mode: Interpolation, keys: usize, seed: f32) -> RotationTrack {
        let times: Vec<f32> = (0..keys).map(|i| i as f32 * 0.25 + seed * 0.01).collect();
        rotation_at(mode, times, seed)
    }

    fn rotation_at(mode: Interpolation, times: Vec<f32>, seed: f32) -> RotationTrack {
        let keys = times.len();
        let values: Vec<Quat> = (0..keys)
            .map(|i| {
                let a = i as f32 * 0.7 + seed;
                Quat::from_axis_angle(Vec3::new(a.sin(), 1.0, a.cos()), 1.3 * a.sin())
            })
            .collect();
        let values = if mode == Interpolation::CubicSpline {
            values
                .iter()
                .flat_map(|&q| [q * 0.1, q, q * -0.2])
                .collect()
        } else {
            values
        };
        RotationTrack::new(times, values, mode).unwrap()
    }

    /// Samples `set` (built from `rotations` and `translations`) at each of `times` in turn,
    /// asserting that every track's values are its source tracks' sampled alone, and its
    /// cursors where sampling moved them.
    fn sample_each_as_alone(
        set: &TrackSet,
        rotations: &[RotationTrack],
        translations: &[Option<Vec3Track>],
        times: &[f32],
    ) {
        let n = set.len();
        let mut cursors = vec![[TrackCursor::START; 2]; n];
        let mut single = vec![[TrackCursor::START; 2]; n];
        let (mut out_r, mut out_t) = (vec![Quat::ZERO; n], vec![None; n]);
        for &t in times {
            let before = cursors.clone();
            set.sample(t, &mut cursors, &mut out_r, &mut out_t);
            for i in 0..n {
                let expected = rotations[i].sample_with_cursor(t, &mut single[i][0]);
                assert_eq!(out_r[i], expected, "track {i} at {t}");
                let expected = translations[i]
                    .as_ref()
                    .map(|tr| tr.sample_with_cursor(t, &mut single[i][1]));
                assert_eq!(out_t[i], expected, "track {i} at {t}");
                assert_cursors_moved_right(&cursors, &before, &single, i, t);
            }
        }
    }

    /// Each cursor sampling moved is where the track's own search leaves it (one that shares
    /// an earlier track's search may stay as it was), and the first track always searches.
    fn assert_cursors_moved_right(
        after: &[[TrackCursor; 2]],
        before: &[[TrackCursor; 2]],
        alone: &[[TrackCursor; 2]],
        track: usize,
        t: f32,
    ) {
        for channel in 0..2 {
            let (now, was, own) = (
                after[track][channel],
                before[track][channel],
                alone[track][channel],
            );
            assert!(
                now == own || now == was,
                "cursor {channel} of track {track} at {t}"
            );
        }
        assert_eq!(after[0][0], alone[0][0], "the first track's search at {t}");
    }

    fn translation(mode: Vec3Interpolation, keys: usize) -> Vec3Track {
        let times: Vec<f32> = (0..keys).map(|i| i as f32 * 0.3).collect();
        let per_key = if mode == Vec3Interpolation::CubicSpline {
            3
        } else {
            1
        };
        let values = (0..keys * per_key).map(|i| Vec3::new(i as f32, (i as f32).sin(), 0.5));
        Vec3Track::new(times, values, mode).unwrap()
    }

    #[test]
    fn packed_sampling_equals_each_source_track_exactly() {
        // Every mode, key counts from 1 to 9, some with translations: more than one batch.
        let rotations: Vec<RotationTrack> = (0..23)
            .map(|i| rotation(Interpolation::ALL[i % 6], 1 + i % 9, i as f32))
            .collect();
        let translations: Vec<Option<Vec3Track>> = (0..23)
            .map(|i| match i % 4 {
                0 => Some(translation(Vec3Interpolation::Linear, 2 + i % 5)),
                1 => Some(translation(Vec3Interpolation::CubicSpline, 3)),
                2 => Some(translation(Vec3Interpolation::Step, 1)),
                _ => None,
            })
            .collect();
        let set = TrackSet::new(
            rotations
                .iter()
                .zip(translations.iter().map(Option::as_ref)),
        );
        assert_eq!(set.len(), 23);
        // Forward, backward, seeks, before the start, after the end, NaN.
        let times = [
            0.0,
            0.1,
            0.37,
            0.5,
            0.99,
            1.7,
            0.2,
            -1.0,
            9.0,
            f32::NAN,
            1.24,
            0.75,
        ];
        sample_each_as_alone(&set, &rotations, &translations, &times);
        let keys: usize = rotations.iter().map(RotationTrack::len).sum::<usize>()
            + translations
                .iter()
                .flatten()
                .map(Vec3Track::len)
                .sum::<usize>();
        assert_eq!(set.key_count(), keys);
        assert!(set.has_translation(0) && !set.has_translation(3) && !set.has_translation(99));
    }

    #[test]
    fn tracks_keyed_at_the_same_times_share_them_and_sample_as_alone() {
        // Rotations of every mode on one set of times, translations on it and on another,
        // as a glTF animation whose samplers share inputs: the pool holds each run once.
        let times: Vec<f32> = (0..6).map(|i| i as f32 * 0.2).collect();
        let rotations: Vec<RotationTrack> = (0..11)
            .map(|i| rotation_at(Interpolation::ALL[i % 6], times.clone(), i as f32))
            .collect();
        let other: Vec<f32> = (0..4).map(|i| i as f32 * 0.3).collect();
        let translations: Vec<Option<Vec3Track>> = (0..11)
            .map(|i| {
                let at = if i % 3 == 0 { &other } else { &times };
                let values = (0..at.len()).map(|k| Vec3::new(k as f32, i as f32, 0.5));
                (i % 2 == 0)
                    .then(|| Vec3Track::new(at.clone(), values, Vec3Interpolation::Linear).unwrap())
            })
            .collect();
        let set = TrackSet::new(
            rotations
                .iter()
                .zip(translations.iter().map(Option::as_ref)),
        );
        assert_eq!(set.times.len(), times.len() + other.len());
        assert!(set.rotation_spans.iter().all(|span| span.times == 0));
        let times = [
            0.0,
            0.1,
            0.2,
            0.55,
            0.95,
            1.0,
            1.3,
            0.3,
            -0.5,
            f32::NAN,
            0.61,
        ];
        sample_each_as_alone(&set, &rotations, &translations, &times);
    }

    #[test]
    fn slerps_and_nlerps_at_the_same_times_sample_four_at_a_time_as_alone() {
        // 1 to 9 slerp (then nlerp) tracks on one run of times, so that every count of the
        // last four comes up; some keys in the other hemisphere (the short arc), some equal.
        let times: Vec<f32> = (0..5).map(|i| 0.1 + i as f32 * 0.25).collect();
        for (mode, count) in [Interpolation::Slerp, Interpolation::Nlerp]
            .into_iter()
            .flat_map(|mode| (1..=9).map(move |count| (mode, count)))
        {
            let tracks: Vec<RotationTrack> = (0..count)
                .map(|i| {
                    let track = rotation_at(mode, times.clone(), i as f32);
                    let keys: Vec<Quat> = track
                        .keys()
                        .iter()
                        .enumerate()
                        .map(|(k, &q)| match (i + k) % 4 {
                            0 => -q,
                            1 if k > 0 => track.keys()[k - 1],
                            _ => q,
                        })
                        .collect();
                    RotationTrack::new(times.clone(), keys, mode).unwrap()
                })
                .collect();
            let set = TrackSet::new(tracks.iter().map(|t| (t, None)));
            assert_eq!(set.rotations_on_one_run, Some(mode));
            // Every other track, last first, into entries of its own: what a masked layer reads.
            let pairs: Vec<(u32, u32)> = (0..count as u32)
                .rev()
                .step_by(2)
                .map(|track| (track, count as u32 - 1 - track))
                .collect();
            let mut cursors = vec![[TrackCursor::START; 3]; count];
            let (mut rotations, mut vectors) = (vec![Quat::ZERO; count], vec![Vec3::ZERO; count]);
            for t in [0.1, 0.2, 0.35, 0.6, 1.05, 1.2, 0.0, f32::NAN, 0.99] {
                let (rotations, scales) = (&mut rotations, &mut vectors.clone());
                set.sample_columns_into(t, &pairs, &mut cursors, rotations, &mut vectors, scales);
                for &(track, at) in &pairs {
                    let expected = tracks[track as usize].sample(t);
                    assert_eq!(
                        rotations[at as usize], expected,
                        "{count} {mode:?} tracks, {track} at {t}"
                    );
                }
                let mut all = vec![Quat::ZERO; count];
                let mut none = vec![None; count];
                set.sample(
                    t,
                    &mut vec![[TrackCursor::START; 2]; count],
                    &mut all,
                    &mut none,
                );
                let alone: Vec<Quat> = tracks.iter().map(|track| track.sample(t)).collect();
                assert_eq!(all, alone, "{count} tracks at {t}");
            }
        }
        // Two modes, a squad track, or one on other times: the gathered form.
        let one_run = |tracks: &[RotationTrack]| {
            TrackSet::new(tracks.iter().map(|t| (t, None))).rotations_on_one_run
        };
        let on = |mode| rotation_at(mode, times.clone(), 0.0);
        let modes = [on(Interpolation::Slerp), on(Interpolation::Nlerp)];
        assert_eq!(one_run(&modes), None);
        assert_eq!(
            one_run(&[on(Interpolation::Squad), on(Interpolation::Squad)]),
            None
        );
        let apart = [
            on(Interpolation::Slerp),
            rotation_at(Interpolation::Slerp, vec![0.0, 1.0], 1.0),
        ];
        assert_eq!(one_run(&apart), None);
    }

    #[test]
    fn lerps_at_the_same_times_sample_four_at_a_time_as_alone() {
        // Translations and scales of 1 to 9 tracks on one run of times (one track in three
        // without them), into the columns by every track and by listed pairs: one lerp a
        // track for the fewest, four lanes for the others.
        let times: Vec<f32> = (0..4).map(|i| i as f32 * 0.4).collect();
        let still = rotation_at(Interpolation::Slerp, times.clone(), 0.0);
        let vector = |seed: f32| {
            let values = (0..times.len()).map(|k| Vec3::new(seed, (k as f32 + seed).sin(), -0.3));
            Vec3Track::new(times.clone(), values, Vec3Interpolation::Linear).unwrap()
        };
        for count in 1..=9 {
            let vectors: Vec<Option<(Vec3Track, Vec3Track)>> = (0..count)
                .map(|i| (i % 3 != 1).then(|| (vector(i as f32), vector(-(i as f32)))))
                .collect();
            let set = TrackSet::new(vectors.iter().map(|v| JointTracks {
                rotation: &still,
                translation: v.as_ref().map(|(t, _)| t),
                scale: v.as_ref().map(|(_, s)| s),
            }));
            let with = vectors.iter().flatten().count();
            let four_lanes = with >= FOUR_LANE_LERPS;
            assert_eq!(set.translation.lerps_on_one_run, four_lanes);
            assert_eq!(set.scale.lerps_on_one_run, four_lanes);
            let pairs: Vec<(u32, u32)> = (0..count as u32).rev().map(|i| (i, i)).collect();
            let mut cursors = vec![[TrackCursor::START; 3]; count];
            for t in [0.0, 0.1, 0.4, 0.7, 1.2, 2.0, -1.0, f32::NAN, 0.5] {
                let mut by_pairs = (vec![Quat::ZERO; count], vec![Vec3::ZERO; count]);
                let mut scales = vec![Vec3::ZERO; count];
                let (rotations, translations) = (&mut by_pairs.0, &mut by_pairs.1);
                set.sample_columns_into(
                    t,
                    &pairs,
                    &mut cursors,
                    rotations,
                    translations,
                    &mut scales,
                );
                let mut by_count = (vec![Quat::ZERO; count], vec![Vec3::ZERO; count]);
                let mut counted_scales = vec![Vec3::ZERO; count];
                let (rotations, translations) = (&mut by_count.0, &mut by_count.1);
                let cursors = &mut vec![[TrackCursor::START; 3]; count];
                set.sample_columns(
                    t,
                    count,
                    cursors,
                    rotations,
                    translations,
                    &mut counted_scales,
                );
                for (i, v) in vectors.iter().enumerate() {
                    let (moved, grown) = v.as_ref().map_or((Vec3::ZERO, Vec3::ZERO), |(tr, sc)| {
                        (tr.sample(t), sc.sample(t))
                    });
                    assert_eq!(
                        (by_pairs.1[i], scales[i]),
                        (moved, grown),
                        "{count}: {i} at {t}"
                    );
                    assert_eq!(
                        (by_count.1[i], counted_scales[i]),
                        (moved, grown),
                        "{i} at {t}"
                    );
                }
            }
        }
        let step =
            Vec3Track::new(vec![0.0, 1.0], [Vec3::ZERO; 2], Vec3Interpolation::Step).unwrap();
        let set = TrackSet::new([(&still, Some(&step)); 4]);
        assert!(!set.translation.lerps_on_one_run);
    }

    #[test]
    fn lanes_agree_with_scalar_slerp_including_opposite_and_equal_pairs() {
        let q = |deg: f32, axis: Vec3| Quat::from_axis_angle(axis.normalize(), deg.to_radians());
        let pairs = [
            (q(0.0, Vec3::X), q(90.0, Vec3::Z)),
            (q(10.0, Vec3::Y), -q(40.0, Vec3::Y)), // the other hemisphere: short arc
            (
                q(33.0, Vec3::new(1.0, 2.0, 3.0)),
                q(33.0, Vec3::new(1.0, 2.0, 3.0)),
            ),
            (q(5.0, Vec3::X), q(5.0001, Vec3::X)), // nearly equal: the lerp branch
            (q(0.0, Vec3::X), q(179.0, Vec3::Y)),
            (q(-70.0, Vec3::Z), q(120.0, Vec3::new(0.0, 1.0, 1.0))),
        ];
        let mut from = [[0.0; LANES]; 4];
        let mut to = [[0.0; LANES]; 4];
        let mut fraction = [0.0; LANES];
        for (lane, (a, b)) in pairs.iter().enumerate() {
            for c in 0..4 {
                from[c][lane] = a.to_array()[c];
                to[c][lane] = b.to_array()[c];
            }
            fraction[lane] = 0.15 * lane as f32 + 0.05;
        }
        let out = slerp_lanes(&from, &to, &fraction, LANES);
        for (lane, (a, b)) in pairs.iter().enumerate() {
            let lanes = [out[0][lane], out[1][lane], out[2][lane], out[3][lane]];
            assert_eq!(lanes, a.slerp(*b, fraction[lane]).to_array(), "pair {lane}");
        }
        // The unused lanes are zeros and stay finite.
        assert!(out.iter().flatten().all(|v| v.is_finite()));
    }

    #[test]
    fn short_slices_sample_only_what_they_cover() {
        let tracks = [
            rotation(Interpolation::Slerp, 3, 0.0),
            rotation(Interpolation::Slerp, 3, 1.0),
        ];
        let set = TrackSet::new(tracks.iter().map(|t| (t, None)));
        let mut cursors = vec![[TrackCursor::START; 2]; 2];
        let mut rotations = [Quat::ZERO];
        let mut translations = [None, None];
        set.sample(0.3, &mut cursors, &mut rotations, &mut translations);
        assert_eq!(rotations[0], tracks[0].sample(0.3));
        assert_eq!(set.duration(), tracks[1].duration());
        assert!(TrackSet::default().is_empty());
    }
}
