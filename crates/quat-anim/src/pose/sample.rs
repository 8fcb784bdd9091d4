//! The sampling job: a packed set of tracks at one time into a local pose.

use super::error::{PoseError, require, require_below};
use super::local_pose::LocalPose;
use crate::compress::{Channel, ChannelForm, CompressedClip};
use crate::math::{Quat, Vec3};
use crate::track::{TrackCursor, TrackSet};
use std::sync::Arc;

/// A clip as the sampling job reads it: a [`TrackSet`]'s keys, or a compressed clip's
/// ([`CompressedClip`](crate::compress::CompressedClip)), so [`sample`] and
/// [`sample_tracks`] play either under one contract. Sealed: those two (and an `Arc` of
/// either) are its only forms.
pub trait ClipSource: sealed::Sealed {
    /// The number of tracks: track `i` samples into joint `i`.
    fn track_count(&self) -> usize;

    /// How many decoded keys a [`SamplingContext`] keeps for it between calls: none for a
    /// [`TrackSet`], whose keys are read as they are.
    #[doc(hidden)]
    fn decoded_channels(&self) -> usize {
        0
    }

    /// Samples tracks at `t` into the columns: every track into its own entry (`listed`
    /// `None`), or the listed `(track, entry)` pairs, each into its entry. The caller has
    /// checked every size; the cursors and decoded keys are the context's.
    #[doc(hidden)]
    fn sample_into_columns(
        &self,
        t: f32,
        listed: Option<&[(u32, u32)]>,
        context: &mut SamplingContext,
        columns: (&mut [Quat], &mut [Vec3], &mut [Vec3]),
    );
}

/// Keeps [`ClipSource`] to the crate's own clip forms.
pub(crate) mod sealed {
    /// Implemented by the crate's clip forms only.
    pub trait Sealed {}
}

impl sealed::Sealed for TrackSet {}

impl ClipSource for TrackSet {
    #[inline]
    fn track_count(&self) -> usize {
        self.len()
    }

    #[inline]
    fn sample_into_columns(
        &self,
        t: f32,
        listed: Option<&[(u32, u32)]>,
        context: &mut SamplingContext,
        (rotations, translations, scales): (&mut [Quat], &mut [Vec3], &mut [Vec3]),
    ) {
        let cursors = &mut context.cursors;
        match listed {
            None => {
                let count = self.len();
                self.sample_columns(t, count, cursors, rotations, translations, scales);
            }
            Some(tracks) => {
                self.sample_columns_into(t, tracks, cursors, rotations, translations, scales);
            }
        }
    }
}

impl<S: ClipSource + ?Sized> sealed::Sealed for Arc<S> {}

impl<S: ClipSource + ?Sized> ClipSource for Arc<S> {
    #[inline]
    fn track_count(&self) -> usize {
        (**self).track_count()
    }

    #[inline]
    fn decoded_channels(&self) -> usize {
        (**self).decoded_channels()
    }

    #[inline]
    fn sample_into_columns(
        &self,
        t: f32,
        listed: Option<&[(u32, u32)]>,
        context: &mut SamplingContext,
        columns: (&mut [Quat], &mut [Vec3], &mut [Vec3]),
    ) {
        (**self).sample_into_columns(t, listed, context, columns);
    }
}

/// A clip shared by every skeleton that plays it, in either of its forms: what a player
/// holds that plays raw and compressed clips alike. Cloning it clones a pointer.
#[derive(Clone, Debug)]
pub enum SharedClip {
    /// The keys as they were authored, packed.
    Tracks(Arc<TrackSet>),
    /// The keys compressed ([`compress`](crate::compress::compress)).
    Compressed(Arc<CompressedClip>),
}

impl Default for SharedClip {
    /// A clip of no tracks.
    fn default() -> Self {
        Self::Tracks(Arc::default())
    }
}

impl SharedClip {
    /// The time of its last key (a compressed clip's last sample, its source's last key).
    #[must_use]
    pub fn duration(&self) -> f32 {
        match self {
            Self::Tracks(set) => set.duration(),
            Self::Compressed(clip) => clip.duration(),
        }
    }

    /// Whether track `track` sets a translation (a compressed track's translation at the
    /// rest, [`ChannelForm::Default`], counts: it is the rest, left as the output holds it).
    #[must_use]
    pub fn has_translation(&self, track: usize) -> bool {
        match self {
            Self::Tracks(set) => set.has_translation(track),
            Self::Compressed(clip) => clip.form(track, Channel::Translation) != ChannelForm::Absent,
        }
    }

    /// Whether track `track` sets a scale (as [`has_translation`](Self::has_translation)).
    #[must_use]
    pub fn has_scale(&self, track: usize) -> bool {
        match self {
            Self::Tracks(set) => set.has_scale(track),
            Self::Compressed(clip) => clip.form(track, Channel::Scale) != ChannelForm::Absent,
        }
    }

    /// Whether sampling may leave some track's rotation as the output holds it: a
    /// compressed clip's rotation at the rest ([`ChannelForm::Default`]). A player that
    /// samples into a pose holding something else than the rest puts the rest's rotations
    /// back first. A [`TrackSet`] sets every track's rotation.
    #[must_use]
    pub fn leaves_rotations(&self) -> bool {
        match self {
            Self::Tracks(_) => false,
            Self::Compressed(clip) => {
                (0..clip.len()).any(|t| clip.form(t, Channel::Rotation) == ChannelForm::Default)
            }
        }
    }
}

impl sealed::Sealed for SharedClip {}

impl ClipSource for SharedClip {
    #[inline]
    fn track_count(&self) -> usize {
        match self {
            Self::Tracks(set) => set.track_count(),
            Self::Compressed(clip) => clip.track_count(),
        }
    }

    #[inline]
    fn decoded_channels(&self) -> usize {
        match self {
            Self::Tracks(_) => 0,
            Self::Compressed(clip) => clip.decoded_channels(),
        }
    }

    #[inline]
    fn sample_into_columns(
        &self,
        t: f32,
        listed: Option<&[(u32, u32)]>,
        context: &mut SamplingContext,
        columns: (&mut [Quat], &mut [Vec3], &mut [Vec3]),
    ) {
        match self {
            Self::Tracks(set) => set.sample_into_columns(t, listed, context, columns),
            Self::Compressed(clip) => clip.sample_into_columns(t, listed, context, columns),
        }
    }
}

/// The per-instance state of sampling one clip: a cursor per track and channel (rotation,
/// translation, scale), so that playback forward or backward finds each key in O(1), and for
/// a compressed clip each channel's two keys last decoded, so that frames between the same
/// two keys only interpolate them (ozz-animation's sampling context keeps them so too). Any
/// cursor value is valid (a stale one only costs a search), and decoded keys are kept only
/// for the clip they came from, so one context can be reused after a seek or for another
/// clip of the same size.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct SamplingContext {
    /// Per track, its rotation, translation and scale cursors, together: one allocation,
    /// read in track order.
    pub(crate) cursors: Vec<[TrackCursor; 3]>,
    /// A compressed clip's decoded keys, per animated channel (none for a [`TrackSet`]).
    pub(crate) decoded: DecodedKeys,
}

/// Per animated channel of one compressed clip, the two keys last decoded around a time and
/// which they are: what a [`SamplingContext`] keeps between calls.
#[derive(Clone, Debug, Default)]
pub(crate) struct DecodedKeys {
    /// The clip they were decoded from ([`CompressedClip`]'s identity); 0 for none.
    pub(crate) clip: u64,
    pub(crate) channels: Vec<DecodedPair>,
}

/// One channel's two decoded keys, and the sample the first is (plus one; 0: none).
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct DecodedPair {
    pub(crate) from: u32,
    pub(crate) keys: [[f32; 4]; 2],
}

/// Two contexts are alike when their cursors are: decoded keys are a cache of the clip's.
impl PartialEq for DecodedKeys {
    fn eq(&self, other: &Self) -> bool {
        self.channels.len() == other.channels.len()
    }
}

impl Eq for DecodedKeys {}

impl SamplingContext {
    /// A context sized for `set`.
    #[must_use]
    pub fn new<S: ClipSource + ?Sized>(set: &S) -> Self {
        let mut context = Self::with_len(set.track_count());
        context.decoded.channels = vec![DecodedPair::default(); set.decoded_channels()];
        context
    }

    /// A context for sets of up to `tracks` tracks (a compressed clip sampled with it decodes
    /// every key it reads; [`new`](Self::new) makes room to keep them).
    #[must_use]
    pub fn with_len(tracks: usize) -> Self {
        Self {
            cursors: vec![[TrackCursor::START; 3]; tracks],
            decoded: DecodedKeys::default(),
        }
    }

    /// How many tracks it has cursors for.
    #[inline]
    #[must_use]
    pub fn len(&self) -> usize {
        self.cursors.len()
    }

    /// Whether it has no cursors.
    #[inline]
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.cursors.is_empty()
    }

    /// Resizes to `set`'s track count (new cursors at the start) and its decoded keys.
    /// Allocates only when it grows.
    pub fn resize<S: ClipSource + ?Sized>(&mut self, set: &S) {
        self.cursors
            .resize(set.track_count(), [TrackCursor::START; 3]);
        self.decoded.clip = 0;
        self.decoded
            .channels
            .resize(set.decoded_channels(), DecodedPair::default());
    }
}

/// Samples every track of `set` at time `t` into `output`: track `i` sets joint `i`'s rotation,
/// and its translation and scale where the track has those channels; the channels a track
/// lacks keep what `output` holds (fill it with the rest pose once, and they stay at rest).
/// Before the first key (or for a NaN `t`) a track gives its first key, after the last its
/// last. A [`TrackSet`] gives bit for bit each source track's `sample_with_cursor`; a
/// compressed clip gives its decoded keys, within its budget of the source, and leaves its
/// default channels (those at the rest) as `output` holds them too.
///
/// Contract: `context` and `output` hold at least `set.len()` entries (joints past them are
/// not touched). No allocation.
///
/// # Errors
/// [`PoseError::TooShort`] when `context` or `output` is smaller than `set`; nothing is
/// written.
pub fn sample<S: ClipSource + ?Sized>(
    set: &S,
    t: f32,
    context: &mut SamplingContext,
    output: &mut LocalPose,
) -> Result<(), PoseError> {
    let tracks = set.track_count();
    require("sample", "the context", tracks, context.len())?;
    require("sample", "the output pose", tracks, output.len())?;
    set.sample_into_columns(t, None, context, output.columns_mut());
    Ok(())
}

/// [`sample`] of the listed tracks only, each into the joint it names: `(track, joint)`
/// pairs. A layer whose mask lets a few of its clip's tracks through reads only those, and
/// writes them straight into its joints' places. The output's other joints keep what they
/// hold.
///
/// Contract: as [`sample`]'s, with every listed track below `set.len()` and every listed
/// joint below `output.len()` (which need not be the set's length). No allocation.
///
/// # Errors
/// [`PoseError::TooShort`] when the context holds fewer entries than the set has tracks,
/// or when a listed track or joint is past the set or the output; nothing is written.
pub fn sample_tracks<S: ClipSource + ?Sized>(
    set: &S,
    t: f32,
    tracks: &[(u32, u32)],
    context: &mut SamplingContext,
    output: &mut LocalPose,
) -> Result<(), PoseError> {
    const JOB: &str = "sample tracks";
    require(JOB, "the context", set.track_count(), context.len())?;
    let (tracks_listed, joints_listed) = (tracks.iter().map(|p| p.0), tracks.iter().map(|p| p.1));
    require_below(
        JOB,
        "the track set (for the tracks listed)",
        tracks_listed,
        set.track_count(),
    )?;
    require_below(
        JOB,
        "the output pose (for the joints listed)",
        joints_listed,
        output.len(),
    )?;
    set.sample_into_columns(t, Some(tracks), context, output.columns_mut());
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{Quat, Vec3};
    use crate::pose::local_pose::JointTransform;
    use crate::track::{Interpolation, RotationTrack, Vec3Interpolation, Vec3Track};

    fn knee() -> RotationTrack {
        let bent = Quat::from_axis_angle(Vec3::X, 60f32.to_radians());
        RotationTrack::new(
            vec![0.0, 1.0],
            vec![Quat::IDENTITY, bent],
            Interpolation::Slerp,
        )
        .unwrap()
    }

    #[test]
    fn every_channel_by_hand_and_missing_channels_keep_the_rest() {
        let rotation = knee();
        let grow = Vec3Track::new(
            vec![0.0, 2.0],
            vec![Vec3::ONE, Vec3::new(3.0, 1.0, 1.0)],
            Vec3Interpolation::Linear,
        )
        .unwrap();
        let lift = Vec3Track::new(
            vec![0.0, 1.0],
            vec![Vec3::ZERO, Vec3::new(0.0, 2.0, 0.0)],
            Vec3Interpolation::Step,
        )
        .unwrap();
        let set = TrackSet::new([
            crate::track::JointTracks {
                rotation: &rotation,
                translation: Some(&lift),
                scale: Some(&grow),
            },
            (&rotation, None).into(),
        ]);
        let rest = JointTransform {
            rotation: Quat::IDENTITY,
            translation: Vec3::new(0.0, -0.4, 0.0),
            scale: Vec3::splat(0.5),
        };
        let mut pose = LocalPose::from_joints([rest, rest, rest]);
        let mut context = SamplingContext::new(&set);
        sample(&set, 0.5, &mut context, &mut pose).unwrap();
        // Halfway through the knee's 60°: 30°; the step holds 0; the scale is a quarter of the
        // way from 1 to 3 in x.
        let thirty = Quat::from_axis_angle(Vec3::X, 30f32.to_radians());
        assert!(pose.rotations()[0].angle_between(thirty) < 1e-6);
        assert_eq!(pose.translations()[0], Vec3::ZERO);
        assert!(pose.scales()[0].max_abs_diff(Vec3::new(1.5, 1.0, 1.0)) < 1e-6);
        // Joint 1 has only a rotation: its translation and scale stay at rest; joint 2 has
        // no track at all and is not touched.
        assert!(pose.rotations()[1].angle_between(thirty) < 1e-6);
        assert_eq!(pose.translations()[1], rest.translation);
        assert_eq!(pose.scales()[1], rest.scale);
        assert_eq!(pose.joint(2), Some(rest));
        sample(&set, 1.0, &mut context, &mut pose).unwrap();
        assert_eq!(pose.translations()[0], Vec3::new(0.0, 2.0, 0.0));
        assert_eq!(set.key_count(), 2 + 2 + 2 + 2);
        assert!(set.has_scale(0) && !set.has_scale(1));
        assert_eq!(set.duration(), 2.0);
    }

    #[test]
    fn a_small_context_or_pose_is_refused_and_nothing_is_written() {
        let rotation = knee();
        let set = TrackSet::new([(&rotation, None), (&rotation, None)]);
        let mut pose = LocalPose::identity(1);
        let mut context = SamplingContext::new(&set);
        assert_eq!(
            sample(&set, 0.5, &mut context, &mut pose),
            Err(PoseError::TooShort {
                job: "sample",
                what: "the output pose",
                needed: 2,
                got: 1
            })
        );
        assert_eq!(pose, LocalPose::identity(1));
        let mut small = SamplingContext::with_len(1);
        pose.resize(2);
        assert!(sample(&set, 0.5, &mut small, &mut pose).is_err());
        small.resize(&set);
        assert!(sample(&set, 0.5, &mut small, &mut pose).is_ok());
    }
}
