//! Many joints' tracks packed for playback: the runtime form of a clip.

use super::interpolation::{Interpolation, Vec3Interpolation};
use super::key_times::TrackCursor;
use super::key_times::{Segment, locate_with_cursor};
use super::rotation_track::RotationTrack;
use super::rotation_track::evaluate_rotation;
use super::vec3_track::Vec3Track;
use super::vec3_track::evaluate_vec3;
use crate::math::lanes::{F32x4, slerp4};
use crate::math::{Quat, Vec3};

/// How many slerps [`TrackSet::sample`] gathers before interpolating them together: two SSE
/// registers' worth of lanes per component.
const LANES: usize = 8;

/// Where one track's keys lie in a [`TrackSet`]'s arrays: 16 bytes, so a skeleton's spans
/// share a few cache lines.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Span<M> {
    /// The first key, into the key times and the values, which run in parallel.
    start: u32,
    /// The number of keys, at least 1.
    len: u32,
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
        let keys = start..start + len;
        let tangent_start = (self.tangents as usize).min(tangents.len());
        let tangent_end = (tangent_start + len).min(tangents.len());
        Keys {
            times: &times[keys.clone()],
            values: &values[keys],
            tangents: &tangents[tangent_start..tangent_end],
        }
    }
}

struct Keys<'a, V, W> {
    times: &'a [f32],
    values: &'a [V],
    tangents: &'a [W],
}

/// The tracks of a whole skeleton, packed for playback in the spirit of ozz-animation's
/// runtime data: every rotation key of every track in one contiguous array, their times in a
/// parallel one, translations likewise, and per track only a range into them. Built once from
/// validated [`RotationTrack`]s (and optional [`Vec3Track`]s), immutable afterwards, so one set
/// is shared by every skeleton that plays it; the only per-instance state is a pair of
/// [`TrackCursor`]s per track.
///
/// [`sample`](Self::sample) evaluates every track at one time into caller-owned arrays. It
/// gives exactly the values the source tracks' `sample_with_cursor` gives (the same formulas,
/// the same arithmetic), and batches slerps across tracks so they run several lanes at once.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TrackSet {
    rotation_times: Vec<f32>,
    rotations: Vec<Quat>,
    rotation_tangents: Vec<[Quat; 2]>,
    rotation_spans: Vec<Span<Interpolation>>,
    translation: Vec3Channel,
    scale: Vec3Channel,
    duration: f32,
}

/// One kind of vector track (translation or scale) of every joint, packed: the same layout
/// serves both, so they are packed and sampled by the same code.
#[derive(Clone, Debug, Default, PartialEq)]
struct Vec3Channel {
    times: Vec<f32>,
    values: Vec<Vec3>,
    tangents: Vec<[Vec3; 2]>,
    /// Per track, `None` where the track has none of this channel.
    spans: Vec<Option<Span<Vec3Interpolation>>>,
    /// The tracks that have this channel, in order: what sampling visits, so a skeleton with
    /// one translated joint pays for one.
    tracks: Vec<u32>,
}

impl Vec3Channel {
    /// Appends a track's keys (or its absence) as the next track's entry.
    fn push(&mut self, track: Option<&Vec3Track>) {
        if track.is_some() {
            self.tracks
                .push(u32::try_from(self.spans.len()).unwrap_or(u32::MAX));
        }
        let span = track.map(|track| {
            append(
                (&mut self.times, &mut self.values, &mut self.tangents),
                (track.times(), track.values(), track.tangents()),
                track.interpolation(),
            )
        });
        self.spans.push(span);
    }

    /// Track `track`'s value at `t`, if it has one of this channel.
    #[inline(always)]
    fn sample(&self, track: usize, t: f32, cursor: &mut TrackCursor) -> Option<Vec3> {
        self.spans[track].as_ref().map(|span| {
            let keys = span.slices(&self.times, &self.values, &self.tangents);
            let segment = locate_with_cursor(keys.times, t, cursor);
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

/// Appends `values` (with their `times` and `tangents`) to packed arrays, returning the span.
/// A set's arrays are indexed by `u32`, ample for any skeleton's clip (4 billion keys).
fn append<V: Copy, W: Copy, M>(
    (all_times, all_values, all_tangents): (&mut Vec<f32>, &mut Vec<V>, &mut Vec<W>),
    (times, values, tangents): (&[f32], &[V], &[W]),
    interpolation: M,
) -> Span<M> {
    let index = |n: usize| u32::try_from(n).unwrap_or(u32::MAX);
    let span = Span {
        start: index(all_values.len()),
        len: index(values.len()),
        tangents: index(all_tangents.len()),
        interpolation,
    };
    all_times.extend_from_slice(times);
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
        for joint in tracks {
            let JointTracks {
                rotation,
                translation,
                scale,
            } = joint.into();
            let span = append(
                (
                    &mut set.rotation_times,
                    &mut set.rotations,
                    &mut set.rotation_tangents,
                ),
                (rotation.times(), rotation.keys(), rotation.tangents()),
                rotation.interpolation(),
            );
            set.rotation_spans.push(span);
            set.duration = set.duration.max(rotation.duration());
            for vector in [translation, scale].into_iter().flatten() {
                set.duration = set.duration.max(vector.duration());
            }
            set.translation.push(translation);
            set.scale.push(scale);
        }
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
    /// from `cursors[i]` = `[rotation, translation]` and leaving them at the segments found.
    /// Only the tracks that every slice covers are sampled (slices of the set's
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
        self.sample_rotations(t, (0..count).map(|i| (i, i)), cursors, rotations);
        for track in 0..count {
            translations[track] = self.translation.sample(track, t, &mut cursors[track][1]);
        }
    }

    /// Samples every channel of tracks `0..count` at `t` into columns: rotations always,
    /// translations and scales where the track has them (the other entries keep what they
    /// hold), each channel searching from its own cursor of the track's three. The caller has checked
    /// that every slice holds `count` entries. Bit-for-bit the source tracks' values, as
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
        self.sample_rotations(t, (0..count).map(|i| (i, i)), cursors, rotations);
        for (channel, column, out) in [
            (&self.translation, 1, translations),
            (&self.scale, 2, scales),
        ] {
            for &track in &channel.tracks {
                let track = track as usize;
                if track >= count {
                    break;
                }
                if let Some(value) = channel.sample(track, t, &mut cursors[track][column]) {
                    out[track] = value;
                }
            }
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
        self.sample_rotations(t, pairs.clone(), cursors, rotations);
        for (channel, column, out) in [
            (&self.translation, 1, translations),
            (&self.scale, 2, scales),
        ] {
            if channel.tracks.is_empty() {
                continue;
            }
            for (track, at) in pairs.clone() {
                if let Some(value) = channel.sample(track, t, &mut cursors[track][column]) {
                    out[at] = value;
                }
            }
        }
    }

    /// The rotation pass of sampling over `tracks`, `(track, entry)` pairs (each track's
    /// rotation written to its entry of `rotations`), which every slice covers: gathered
    /// `LANES` tracks at a time.
    #[inline(always)]
    fn sample_rotations<C: RotationCursors + ?Sized>(
        &self,
        t: f32,
        tracks: impl Iterator<Item = (usize, usize)>,
        cursors: &mut C,
        rotations: &mut [Quat],
    ) {
        // Lanes are cleared by their length only: a stale lane holds an earlier pair of unit
        // keys (or the initial zeros), finite either way, and its result is never written.
        let mut batches = Batches::default();
        let mut in_chunk = 0;
        for (track, at) in tracks {
            let span = &self.rotation_spans[track];
            let rotation_cursor = cursors.rotation_cursor(track);
            let keys = span.slices(
                &self.rotation_times,
                &self.rotations,
                &self.rotation_tangents,
            );
            let segment = locate_with_cursor(keys.times, t, rotation_cursor);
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
        let n = set.len();
        let mut cursors = vec![[TrackCursor::START; 2]; n];
        let mut single = vec![[TrackCursor::START; 2]; n];
        let (mut out_r, mut out_t) = (vec![Quat::ZERO; n], vec![None; n]);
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
        for t in times {
            set.sample(t, &mut cursors, &mut out_r, &mut out_t);
            for i in 0..n {
                let expected = rotations[i].sample_with_cursor(t, &mut single[i][0]);
                assert_eq!(out_r[i], expected, "track {i} at {t}");
                let expected = translations[i]
                    .as_ref()
                    .map(|tr| tr.sample_with_cursor(t, &mut single[i][1]));
                assert_eq!(out_t[i], expected, "track {i} at {t}");
                assert_eq!(cursors[i], single[i], "cursors of track {i} at {t}");
            }
        }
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
