//! Keyframe clips: named joint tracks, a duration and time markers, as a Bevy asset.

use super::property::PropertyPath;
use super::track::KeyframeTrack;
use bevy::prelude::*;
use quat_anim::Skeleton;
use quat_anim::compress::{
    ClipAnnotations, CompressError, CompressedClip, CompressionReport, CompressionSettings,
};
use quat_anim::pose::SharedClip;
use quat_anim::root_motion::{RootDelta, RootMotion};
use quat_anim::{FloatTrack, TrackSet};
use std::collections::BTreeMap;
use std::sync::{Arc, OnceLock};

/// A named point in a clip's time, such as `left_foot_down`. Crossing it during playback
/// triggers a [`MarkerCrossed`](crate::MarkerCrossed) event on the skeleton's root (or on
/// the joint it names), carrying its payload; a marker naming a registered event type
/// ([`MarkerEventApp::add_marker_event`](crate::MarkerEventApp::add_marker_event)) also
/// triggers that event, built from the payload.
#[derive(Clone, Debug, PartialEq, Reflect)]
pub struct ClipMarker {
    /// The marker's name.
    pub name: String,
    /// Its time in the clip, seconds.
    pub time: f32,
    /// What it carries to its observers: a RON value, as written (`payload: (foot: "left")`).
    #[reflect(ignore)]
    pub payload: Option<Arc<ron::Value>>,
    /// The joint whose entity it fires on (`None`: the skeleton's root). A joint the
    /// skeleton does not have fires it on the root, warned about once.
    pub on: Option<String>,
    /// The registered event type the payload is built into and triggered as, by the name it
    /// was registered under.
    pub event: Option<String>,
}

impl ClipMarker {
    /// A marker called `name` at `time`, carrying nothing, firing on the root.
    #[must_use]
    pub fn new(name: impl Into<String>, time: f32) -> Self {
        Self {
            name: name.into(),
            time,
            payload: None,
            on: None,
            event: None,
        }
    }

    /// The same carrying `payload`.
    #[must_use]
    pub fn with_payload(mut self, payload: ron::Value) -> Self {
        self.payload = Some(Arc::new(payload));
        self
    }

    /// The same firing on the entity of the joint called `joint`.
    #[must_use]
    pub fn on_joint(mut self, joint: impl Into<String>) -> Self {
        self.on = Some(joint.into());
        self
    }

    /// The same triggering the event type registered as `event`, built from its payload.
    #[must_use]
    pub fn as_event(mut self, event: impl Into<String>) -> Self {
        self.event = Some(event.into());
        self
    }
}

/// What one of a clip's float tracks ([`KeyframeClip::curves`]) animates.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum CurveTarget {
    /// A named user curve (one float a key, such as `left_foot_ik`): sampled every frame into
    /// the root's [`ClipCurves`](crate::ClipCurves), blended by the layers' weights, for game
    /// code and [`FootPlacement`](crate::ik::FootPlacement) to read.
    Curve(String),
    /// The morph-target weights (one float a target) of the entity of this name under the
    /// root, written into its `MorphWeights` (feature `morph`): a glTF node's `weights`
    /// channel.
    MorphWeights(String),
    /// A field of a component on the entity of that name under the root (an `f32`,
    /// `Vec3`, `Quat` or `Color`, one, three, four and four floats a key), written through
    /// reflection: a lamp's intensity, a door's rotation, a material's colour.
    Property(PropertyPath),
}

impl CurveTarget {
    /// The name it goes by: the curve's, or the entity's it animates.
    #[must_use]
    pub fn name(&self) -> &str {
        match self {
            Self::Curve(name) | Self::MorphWeights(name) => name,
            Self::Property(path) => &path.entity,
        }
    }

    /// `C`'s field `field` (a path: names joined by `.`) on the entity called `entity`;
    /// [`property!`](crate::property) checks the field at compile time.
    #[must_use]
    pub fn property<C: Component + TypePath>(
        entity: impl Into<String>,
        field: impl Into<String>,
    ) -> Self {
        Self::Property(PropertyPath {
            entity: entity.into(),
            component: C::short_type_path().to_owned(),
            field: field.into(),
        })
    }
}

/// A clip's root motion: the joint it was taken from and the steady motion.
#[derive(Clone, Debug, PartialEq)]
pub struct ClipRootMotion {
    /// The joint whose ground travel and turn it is (its track is now in place).
    pub joint: String,
    /// The motion, in clip time.
    pub motion: RootMotion,
}

/// Why [`KeyframeClip::with_root_motion_from`] failed, naming the joint.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("root motion from joint {joint:?}: {kind}")]
pub struct RootMotionError {
    /// The joint asked for.
    pub joint: String,
    /// What went wrong.
    pub kind: RootMotionErrorKind,
}

/// What went wrong taking root motion from a joint.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum RootMotionErrorKind {
    /// The clip has no track for the joint.
    #[error("the clip has no track for it")]
    NoTrack,
    /// The joint's rebuilt track is invalid.
    #[error(transparent)]
    Track(quat_anim::TrackError),
}

/// An animation for a whole skeleton: one [`KeyframeTrack`] per joint name, a duration and
/// markers. Loaded from `*.qanim.ron` files (see [`KeyframeClip::from_ron_str`] for the
/// format) or built in code; played by [`PlayClip`](crate::PlayClip).
///
/// Two forms of the same keys: the named tracks, for binding, inspection and editing, and the
/// packed [`TrackSet`] that playback samples (built on first use, shared by every skeleton
/// that plays the clip), whose track `i` is the `i`-th of [`tracks`](Self::tracks).
///
/// A clip loaded from a `*.qanim.bin` file ([`from_compressed`](Self::from_compressed)) has
/// only its compressed keys: playback samples those, and it has no named tracks to inspect
/// or edit. Its tracks bind to joints by their names' hashes; its duration, markers and
/// root motion come from the file, so it plays, layers, syncs and transitions as its
/// source did.
#[derive(Asset, Reflect, Clone, Debug, Default)]
#[reflect(opaque)]
#[reflect(Debug, Clone, Default)]
pub struct KeyframeClip {
    tracks: BTreeMap<String, KeyframeTrack>,
    duration: f32,
    markers: Vec<ClipMarker>,
    /// The markers' times, in the same order: what crossing them each frame reads.
    marker_times: Vec<f32>,
    root_motion: Option<ClipRootMotion>,
    /// The float tracks (user curves, morph weights) by what they animate: shared by every
    /// skeleton that plays the clip.
    curves: Arc<BTreeMap<CurveTarget, FloatTrack>>,
    /// What playback samples: the tracks packed (derived from `tracks`, so left out of
    /// equality), or the compressed clip.
    playback: OnceLock<SharedClip>,
    /// The compressed keys of a clip loaded compressed (its `tracks` are empty).
    compressed: Option<Arc<CompressedClip>>,
}

impl PartialEq for KeyframeClip {
    fn eq(&self, other: &Self) -> bool {
        self.tracks == other.tracks
            && self.duration == other.duration
            && self.markers == other.markers
            && self.root_motion == other.root_motion
            && self.curves == other.curves
            && self.compressed == other.compressed
    }
}

impl KeyframeClip {
    /// An empty clip.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// The same clip with `track` for the joint called `joint`, replacing any it had. The
    /// duration grows to cover the track unless set longer.
    #[must_use]
    pub fn with_track(mut self, joint: impl Into<String>, track: KeyframeTrack) -> Self {
        self.duration = self.duration.max(track.duration());
        self.tracks.insert(joint.into(), track);
        self.playback = OnceLock::new();
        self
    }

    /// The same clip with `track` for `target` (a user curve or an entity's morph weights),
    /// replacing any it had. The duration grows to cover the track unless set longer.
    #[must_use]
    pub fn with_curve(mut self, target: CurveTarget, track: FloatTrack) -> Self {
        self.duration = self.duration.max(track.duration());
        Arc::make_mut(&mut self.curves).insert(target, track);
        self
    }

    /// The float tracks, by what they animate (sorted: user curves first, by name).
    pub fn curves(&self) -> impl ExactSizeIterator<Item = (&CurveTarget, &FloatTrack)> {
        self.curves.iter()
    }

    /// The float track for `target`.
    #[must_use]
    pub fn curve(&self, target: &CurveTarget) -> Option<&FloatTrack> {
        self.curves.get(target)
    }

    /// The float tracks as shared: what a binding keeps.
    pub(crate) fn shared_curves(&self) -> &Arc<BTreeMap<CurveTarget, FloatTrack>> {
        &self.curves
    }

    /// The same clip with an explicit duration (a loop may end after its last key).
    #[must_use]
    pub fn with_duration(mut self, duration: f32) -> Self {
        self.duration = duration;
        self
    }

    /// The same clip with a marker; markers stay sorted by time.
    #[must_use]
    pub fn with_marker(self, name: impl Into<String>, time: f32) -> Self {
        self.with_clip_marker(ClipMarker::new(name, time))
    }

    /// The same clip with `marker` (its payload, joint or event too); markers stay sorted by
    /// time.
    #[must_use]
    pub fn with_clip_marker(mut self, marker: ClipMarker) -> Self {
        self.markers.push(marker);
        self.markers.sort_by(|a, b| a.time.total_cmp(&b.time));
        self.marker_times = self.markers.iter().map(|m| m.time).collect();
        self
    }

    /// The track for the joint called `joint`.
    #[must_use]
    pub fn track(&self, joint: &str) -> Option<&KeyframeTrack> {
        self.tracks.get(joint)
    }

    /// A clip playing `compressed` (a `*.qanim.bin` file's), with its duration, markers and
    /// root motion.
    #[must_use]
    pub fn from_compressed(compressed: Arc<CompressedClip>) -> Self {
        let annotations = compressed.annotations();
        let mut clip = annotations
            .markers
            .iter()
            .fold(Self::new(), |clip, (name, time)| {
                clip.with_marker(name.clone(), *time)
            })
            .with_duration(annotations.duration);
        clip.root_motion = annotations
            .root_motion
            .as_ref()
            .map(|(joint, motion)| ClipRootMotion {
                joint: joint.clone(),
                motion: *motion,
            });
        clip.compressed = Some(compressed);
        clip
    }

    /// The clip compressed ([`quat_anim::compress::compress`]) for `skeleton`, whose joints
    /// take the tracks of their names (the rest of a joint without one is what the clip
    /// leaves it at), and what that achieved. The result plays its compressed keys, with
    /// this clip's duration, markers, root motion and float tracks ([`curves`](Self::curves),
    /// kept as they are: a `*.qanim.bin` file does not hold them).
    ///
    /// # Errors
    /// As [`compressed_keys`](Self::compressed_keys).
    pub fn compress(
        &self,
        skeleton: &Skeleton,
        settings: &CompressionSettings,
    ) -> Result<(Self, CompressionReport), CompressError> {
        let (compressed, report) = self.compressed_keys(skeleton, settings)?;
        let mut clip = Self::from_compressed(Arc::new(compressed));
        clip.curves = self.curves.clone();
        Ok((clip, report))
    }

    /// What [`compress`](Self::compress) plays: the clip's keys compressed for `skeleton`
    /// with its duration, markers and root motion, whose
    /// [`to_bytes`](CompressedClip::to_bytes) is a `*.qanim.bin` file; and what that
    /// achieved, the annotations' bytes counted.
    ///
    /// # Errors
    /// What [`compress`](quat_anim::compress::compress) refused (a non-finite key, a track
    /// beyond range), or annotations a file cannot hold (a marker name over 65 535 bytes).
    pub fn compressed_keys(
        &self,
        skeleton: &Skeleton,
        settings: &CompressionSettings,
    ) -> Result<(CompressedClip, CompressionReport), CompressError> {
        let tracks = self.tracks_of(&skeleton.names);
        let (compressed, mut report) = quat_anim::compress::compress(skeleton, &tracks, settings)?;
        let markers = self.markers.iter().map(|m| (m.name.clone(), m.time));
        let annotations = ClipAnnotations {
            duration: self.duration,
            markers: markers.collect(),
            root_motion: self
                .root_motion
                .as_ref()
                .map(|r| (r.joint.clone(), r.motion)),
        };
        let compressed = compressed.with_annotations(annotations)?;
        report.compressed_bytes = compressed.byte_size();
        Ok((compressed, report))
    }

    /// Per name of `joints`, the clip's track of that name (`None` where it has none): what
    /// the skeleton-wide jobs of quat-anim take, such as
    /// [`compress`](quat_anim::compress::compress).
    #[must_use]
    pub fn tracks_of(&self, joints: &[String]) -> Vec<Option<quat_anim::JointTracks<'_>>> {
        joints
            .iter()
            .map(|name| self.track(name).map(KeyframeTrack::joint_tracks))
            .collect()
    }

    /// The compressed keys of a clip made by [`from_compressed`](Self::from_compressed).
    #[must_use]
    pub fn compressed(&self) -> Option<&Arc<CompressedClip>> {
        self.compressed.as_ref()
    }

    /// What playback samples: the tracks packed, track `i` being the `i`-th of
    /// [`tracks`](Self::tracks) (built on first call, then shared), or the compressed clip.
    #[must_use]
    pub fn playback(&self) -> &SharedClip {
        self.playback.get_or_init(|| match &self.compressed {
            Some(compressed) => SharedClip::Compressed(compressed.clone()),
            None => SharedClip::Tracks(Arc::new(TrackSet::new(
                self.tracks.values().map(KeyframeTrack::joint_tracks),
            ))),
        })
    }

    /// The number of tracks playback samples: the named tracks, or the compressed clip's.
    #[must_use]
    pub fn track_count(&self) -> usize {
        self.compressed
            .as_ref()
            .map_or(self.tracks.len(), |c| c.len())
    }

    /// The index in [`playback`](Self::playback) of the track of the joint called `joint`:
    /// by name, or for a compressed clip by the name's hash
    /// ([`CompressedClip::track_of`]).
    #[must_use]
    pub fn track_index(&self, joint: &str) -> Option<usize> {
        match &self.compressed {
            Some(compressed) => compressed.track_of(joint),
            None => self.tracks.keys().position(|name| name == joint),
        }
    }

    /// Every (joint name, track), by name (none for a compressed clip).
    pub fn tracks(&self) -> impl ExactSizeIterator<Item = (&str, &KeyframeTrack)> {
        self.tracks
            .iter()
            .map(|(name, track)| (name.as_str(), track))
    }

    /// The clip's duration in seconds: the explicit one, or the longest track's.
    #[must_use]
    pub fn duration(&self) -> f32 {
        self.duration
    }

    /// The same clip with its root motion taken from `joint`'s track (the hips, or a root
    /// bone): the joint's ground travel and turn become the root's steady motion
    /// ([`RootMotion::extract`]: the steady speed and turn rate from the joint's ground
    /// position and heading at the clip's start to those at its end), and the joint's track
    /// is replaced by its motion relative to that moving root (the sway, surge and swing
    /// stay). Playing the clip then moves its skeleton's root by the motion (see
    /// [`RootMotionDelta`](crate::RootMotionDelta)) while the joint stays over it. Call it
    /// once the clip has its tracks and duration (a compressed clip keeps the root motion its
    /// source had, and has no named track to take one from).
    ///
    /// # Errors
    /// [`RootMotionError`] when the clip has no track for `joint`, or the rebuilt track is
    /// invalid.
    pub fn with_root_motion_from(mut self, joint: &str) -> Result<Self, RootMotionError> {
        let error = |kind| RootMotionError {
            joint: joint.to_owned(),
            kind,
        };
        let track = self
            .tracks
            .get(joint)
            .ok_or_else(|| error(RootMotionErrorKind::NoTrack))?;
        let (motion, in_place) =
            RootMotion::extract(track.translation.as_deref(), &track.rotation, self.duration)
                .map_err(|e| error(RootMotionErrorKind::Track(e)))?;
        let rebuilt = KeyframeTrack {
            rotation: Arc::new(in_place.rotation),
            translation: in_place.translation.map(Arc::new),
            scale: track.scale.clone(),
        };
        self.tracks.insert(joint.to_owned(), rebuilt);
        self.playback = OnceLock::new();
        self.root_motion = Some(ClipRootMotion {
            joint: joint.to_owned(),
            motion,
        });
        Ok(self)
    }

    /// The clip's root motion, if it has one.
    #[must_use]
    pub fn root_motion(&self) -> Option<&ClipRootMotion> {
        self.root_motion.as_ref()
    }

    /// The root's move over `tau` seconds of clip time (negative: backward), in its frame
    /// at the start: none for a clip without root motion. The motion is steady, so this
    /// depends on `tau` alone, across loop wraps too.
    #[must_use]
    pub fn root_delta(&self, tau: f32) -> RootDelta {
        self.root_motion
            .as_ref()
            .map_or(RootDelta::ZERO, |r| r.motion.delta(tau))
    }

    /// Gives the clip `root` as its root motion, as it is: for a clip whose `root.joint`
    /// track is in place already (one built from a clip with root motion, as retargeting
    /// does).
    pub fn set_root_motion(&mut self, root: ClipRootMotion) {
        self.root_motion = Some(root);
    }

    /// The same clip with its root motion's distances scaled by `factor` (a retargeted
    /// clip on a taller or shorter figure); turns are unchanged.
    #[must_use]
    pub fn with_root_motion_scaled(mut self, factor: f32) -> Self {
        if let Some(root) = self.root_motion.as_mut() {
            root.motion.start *= factor;
            root.motion.velocity *= factor;
        }
        self
    }

    /// The markers' times, sorted, in the order of [`markers`](Self::markers).
    #[must_use]
    pub fn marker_times(&self) -> &[f32] {
        &self.marker_times
    }

    /// The markers, sorted by time.
    #[must_use]
    pub fn markers(&self) -> &[ClipMarker] {
        &self.markers
    }

    /// The same clip with fewer keys: every track reduced (see
    /// [`RotationTrack::reduce`](quat_anim::RotationTrack::reduce)) so that each original
    /// key is reproduced within `rotation_tolerance` radians and `translation_tolerance`
    /// distance. A compressed clip is returned as it is: its keys are reduced already.
    #[must_use]
    pub fn reduce(&self, rotation_tolerance: f32, translation_tolerance: f32) -> Self {
        let mut reduced = self.clone();
        reduced.playback = OnceLock::new();
        for track in reduced.tracks.values_mut() {
            track.rotation = Arc::new(track.rotation.reduce(rotation_tolerance));
            // Scales are reduced to the same tolerance as translations.
            for t in [&mut track.translation, &mut track.scale]
                .into_iter()
                .flatten()
            {
                *t = Arc::new(t.reduce(translation_tolerance));
            }
        }
        reduced
    }

    /// The number of rotation, translation and scale keys in all named tracks (none for a
    /// compressed clip).
    #[must_use]
    pub fn key_count(&self) -> usize {
        self.tracks
            .values()
            .map(|t| {
                let vectors = [&t.translation, &t.scale].into_iter().flatten();
                t.rotation.len() + vectors.map(|v| v.len()).sum::<usize>()
            })
            .sum()
    }

    /// Every track switched to another interpolation mode (see
    /// [`RotationTrack::with_interpolation`](quat_anim::RotationTrack::with_interpolation)):
    /// what a panel's mode switch plays. A compressed clip keeps the interpolation it was
    /// compressed with.
    #[must_use]
    pub fn with_interpolation(&self, interpolation: quat_anim::Interpolation) -> Self {
        let tracks = self
            .tracks
            .iter()
            .map(|(name, track)| {
                let rotation = track.rotation.with_interpolation(interpolation);
                let switched = KeyframeTrack {
                    rotation: Arc::new(rotation),
                    ..track.clone()
                };
                (name.clone(), switched)
            })
            .collect();
        Self {
            tracks,
            duration: self.duration,
            markers: self.markers.clone(),
            marker_times: self.marker_times.clone(),
            root_motion: self.root_motion.clone(),
            curves: self.curves.clone(),
            playback: OnceLock::new(),
            compressed: self.compressed.clone(),
        }
    }
}
