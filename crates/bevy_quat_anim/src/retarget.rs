//! Retargeting in the plugin: a clip made on one humanoid played on another, offline
//! ([`retarget_clip`]: done once, then played as any clip) or live ([`RetargetFrom`]: a
//! skeleton copying another's pose each frame). The math is [`quat_anim::retarget`]'s; the
//! skeletons come from [`SkeletonDesc::rest_skeleton`](crate::SkeletonDesc::rest_skeleton),
//! `gltf::rest_skeleton_from_gltf` (feature `gltf`) or are
//! built by hand.
//!
//! ```
//! use bevy_quat_anim::quat_anim::humanoid::HumanoidMap;
//! use bevy_quat_anim::quat_anim::retarget::{FootLock, Retarget};
//! use bevy_quat_anim::retarget::retarget_clip;
//! use bevy_quat_anim::{JointDesc, KeyframeClip, SkeletonDesc};
//!
//! let legs = |size: f32| SkeletonDesc {
//!     joints: [
//!         ("pelvis", None, (0.0, 0.9, 0.0)),
//!         ("chest", Some("pelvis"), (0.0, 0.3, 0.0)),
//!         ("l_thigh", Some("pelvis"), (0.1, -0.05, 0.0)),
//!         ("l_shin", Some("l_thigh"), (0.0, -0.4, 0.0)),
//!         ("l_foot", Some("l_shin"), (0.0, -0.4, 0.0)),
//!         ("r_thigh", Some("pelvis"), (-0.1, -0.05, 0.0)),
//!         ("r_shin", Some("r_thigh"), (0.0, -0.4, 0.0)),
//!         ("r_foot", Some("r_shin"), (0.0, -0.4, 0.0)),
//!     ]
//!     .map(|(name, parent, (x, y, z))| JointDesc {
//!         name: name.into(),
//!         parent: parent.map(Into::into),
//!         offset: (x * size, y * size, z * size),
//!     })
//!     .into(),
//! };
//! let (small, big) = (legs(1.0).rest_skeleton(), legs(1.5).rest_skeleton());
//! let (map, _) = HumanoidMap::auto(small.names.iter().map(String::as_str));
//! let retarget = Retarget::new(&small, &map, &big, &map)?;
//! let still = KeyframeClip::new().with_duration(1.0);
//! let clip = retarget_clip(&still, &retarget, 1.0 / 30.0, Some(&FootLock::default()))?;
//! let hips = clip.track("pelvis").unwrap().translation.as_ref().unwrap().sample(0.5);
//! assert!((hips.y - 1.35).abs() < 1e-5); // the hips' height scaled with the legs
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use crate::clip::{ClipRootMotion, KeyframeClip, KeyframeTrack};
use crate::schedule::{OnMainThread, QuatAnimSystems};
use crate::skeleton::{Joint, bevy_transform, joints_by_name, spawn_joints};
use bevy::prelude::*;
use quat_anim::pose::{self, LocalPose, PoseError, SamplingContext};
use quat_anim::retarget::{FootLock, LiveFeet, Retarget, RetargetScratch};
use quat_anim::{Interpolation, RotationTrack, TrackError, Vec3Interpolation, Vec3Track};
use std::collections::HashMap;
use std::sync::Arc;

/// Adds live retargeting to its step.
pub(crate) fn build(app: &mut App) {
    app.add_systems(PostUpdate, retarget_live.in_set(QuatAnimSystems::Retarget));
}

/// Why a clip could not be retargeted.
#[derive(Debug, thiserror::Error)]
pub enum RetargetClipError {
    /// The frame time is not a positive number.
    #[error("the frame time {0} is not a positive number of seconds")]
    FrameTime(f32),
    /// A pose job refused its input (a retarget whose skeletons do not match its poses).
    #[error(transparent)]
    Pose(#[from] PoseError),
    /// The retargeted keys do not make a track (non-finite values from non-finite keys).
    #[error("the retargeted track of {joint:?}: {error}")]
    Track {
        /// The target joint.
        joint: String,
        /// What is wrong with its keys.
        error: TrackError,
    },
}

/// The times a clip of `duration` is sampled at, `frame_time` apart: 0, dt, 2dt, ... and the
/// end itself (what [`retarget_clip`] samples, and [`source_poses`] takes).
#[must_use]
pub fn frame_times(duration: f32, frame_time: f32) -> Vec<f32> {
    let frames = (duration / frame_time + 1e-3).floor() as usize;
    let mut times: Vec<f32> = (0..=frames).map(|f| f as f32 * frame_time).collect();
    if times.last().is_some_and(|&t| duration - t > 1e-4) {
        times.push(duration);
    }
    times
}

/// The source skeleton's pose at each of `times` as `clip` poses it: each joint's track
/// sampled where the clip has one (by the joint's name, or a compressed clip's by its hash),
/// the rest elsewhere. Sampled as playback samples the clip, so a compressed clip retargets
/// as it plays.
#[must_use]
pub fn source_poses(clip: &KeyframeClip, retarget: &Retarget, times: &[f32]) -> Vec<LocalPose> {
    let rest = retarget.source_rest();
    let listed: Vec<(u32, u32)> = retarget
        .source_names()
        .iter()
        .enumerate()
        .filter_map(|(joint, name)| {
            let track = u32::try_from(clip.track_index(name)?).ok()?;
            Some((track, u32::try_from(joint).ok()?))
        })
        .collect();
    let playback = clip.playback();
    let mut context = SamplingContext::new(playback);
    times
        .iter()
        .map(|&t| {
            let mut pose = rest.clone();
            // The tracks listed are the clip's and the joints the rest's: nothing to refuse.
            let sampled = pose::sample_tracks(playback, t, &listed, &mut context, &mut pose);
            debug_assert!(sampled.is_ok(), "{sampled:?}");
            pose
        })
        .collect()
}

/// `clip` (made on the retarget's source skeleton) as a clip for its target: sampled every
/// `frame_time` seconds, each frame retargeted ([`Retarget::frames`], feet locked through
/// the source's stances with `lock`), a slerped rotation key per frame for every target joint
/// the retarget drives and a translation track for the hips. Markers keep their times; root
/// motion carries over to the target's hips, its distances scaled as the hips are (both
/// roots taken to face the same way). Done once; then the clip plays on the
/// target like any other.
///
/// # Errors
/// [`RetargetClipError`]: a frame time that is not positive, or keys that make no track.
pub fn retarget_clip(
    clip: &KeyframeClip,
    retarget: &Retarget,
    frame_time: f32,
    lock: Option<&FootLock>,
) -> Result<KeyframeClip, RetargetClipError> {
    if !(frame_time > 0.0 && frame_time.is_finite()) {
        return Err(RetargetClipError::FrameTime(frame_time));
    }
    let times = frame_times(clip.duration(), frame_time);
    let sources = source_poses(clip, retarget, &times);
    let frames = retarget.frames(&sources, frame_time, lock)?;
    let mut out = KeyframeClip::new().with_duration(clip.duration());
    for joint in retarget.driven_joints() {
        let name = &retarget.target_names()[joint];
        let fail = |error| RetargetClipError::Track {
            joint: name.clone(),
            error,
        };
        let rotations = frames.iter().map(|f| f.rotations()[joint]);
        let rotation = RotationTrack::new(
            times.clone(),
            rotations.collect::<Vec<_>>(),
            Interpolation::Slerp,
        )
        .map_err(fail)?;
        let mut track = KeyframeTrack::new(rotation);
        if joint == retarget.target_hips() {
            let translations = frames.iter().map(|f| f.translations()[joint]);
            let translation = Vec3Track::new(
                times.clone(),
                translations.collect::<Vec<_>>(),
                Vec3Interpolation::Linear,
            )
            .map_err(fail)?;
            track = track.with_translation(translation);
        }
        out = out.with_track(name.clone(), track);
    }
    for marker in clip.markers() {
        out = out.with_marker(marker.name.clone(), marker.time);
    }
    if let Some(root) = clip.root_motion() {
        // The source's hips track is in place already: the motion carries over, scaled.
        out.set_root_motion(ClipRootMotion {
            joint: retarget.target_names()[retarget.target_hips()].clone(),
            motion: root.motion,
        });
        out = out.with_root_motion_scaled(retarget.scale());
    }
    Ok(out)
}

/// Spawns `skeleton`'s joints under `parent`, each a [`Joint`] named as the skeleton names
/// it, at its rest transform (rotation and scale included): a glTF character's node tree
/// read by `gltf::rest_skeleton_from_gltf` (feature `gltf`) played without
/// its scene, or any skeleton built by hand. Returns the entities in the skeleton's order.
pub fn spawn_skeleton(
    commands: &mut Commands,
    parent: Entity,
    skeleton: &quat_anim::skeleton::Skeleton,
) -> Vec<Entity> {
    let rests = skeleton.names.iter().zip(skeleton.rest.joints());
    let joints = rests.enumerate().map(|(j, (name, rest))| {
        let above = skeleton.parents.get(j).copied().flatten();
        (name.as_str(), above, bevy_transform(rest))
    });
    spawn_joints(commands, parent, joints, |_, _| {})
}

/// Live retargeting: the skeleton under this entity (its joints found by name, as a [`Joint`]
/// or a `Name`) takes the pose of the skeleton under `source` each frame, after that one's
/// transforms are written ([`QuatAnimSystems::Retarget`]),
/// with its feet locked by `lock` ([`Retarget::live`]) or, without, only kept above the
/// ground. The joints are found once and again when one goes (despawned or renamed: a
/// warning names it, the frame is skipped); a source joint that is missing reads as its
/// rest. The target needs no clip, and no [`AnimationClock`](crate::AnimationClock), of its
/// own: a clock would make it a skeleton whose `GlobalTransform`s the `WriteTransforms` step
/// computes ([`crate::propagation`]), before this writes its joints, so they would show a frame
/// late.
#[derive(Component, Clone, Debug)]
pub struct RetargetFrom {
    /// The source skeleton's root (or any ancestor of its joints).
    pub source: Entity,
    /// The two skeletons matched: shared by every instance.
    pub retarget: Arc<Retarget>,
    /// How the feet lock; `None` for no locking.
    pub lock: Option<FootLock>,
    live: Option<Box<LiveRetarget>>,
}

impl RetargetFrom {
    /// `source`'s pose retargeted onto this entity's skeleton by `retarget`, feet locked
    /// with [`FootLock::default`].
    #[must_use]
    pub fn new(source: Entity, retarget: Arc<Retarget>) -> Self {
        Self {
            source,
            retarget,
            lock: Some(FootLock::default()),
            live: None,
        }
    }

    /// Whether each foot (left, right) is pinned now.
    #[must_use]
    pub fn pinned(&self) -> [bool; 2] {
        self.live
            .as_ref()
            .map_or([false; 2], |live| live.feet.pinned())
    }
}

/// One live retarget's binding and buffers, made when it binds.
#[derive(Clone, Debug)]
struct LiveRetarget {
    source_joints: Vec<Option<Entity>>,
    /// The driven target joints: (index in the target, entity).
    target_joints: Vec<(usize, Entity)>,
    feet: LiveFeet,
    scratch: RetargetScratch,
    source: LocalPose,
    target: LocalPose,
}

/// Every joint under `root`, by its [`Joint`] name or else its `Name`, in the hierarchy's
/// order (the first of a name found, as everywhere: [`joints_by_name`]).
fn joints_under<'a>(
    root: Entity,
    children: &Query<&Children>,
    names: &'a Query<(Option<&Joint>, Option<&Name>)>,
) -> HashMap<&'a str, Entity> {
    joints_by_name(children.iter_descendants(root).filter_map(|entity| {
        let (joint, name) = names.get(entity).ok()?;
        let name = joint.map(|j| j.name.as_str()).or(name.map(Name::as_str))?;
        Some((name, entity))
    }))
}

/// Binds what it must, then retargets each [`RetargetFrom`]'s source pose onto its joints:
/// the source's `Transform`s read, the pose transferred (its feet locked or kept above the
/// ground), the target's `Transform`s written. A joint gone makes it bind again.
pub(crate) fn retarget_live(
    _: OnMainThread,
    time: Res<Time>,
    mut targets: Query<(Entity, &mut RetargetFrom)>,
    children: Query<&Children>,
    names: Query<(Option<&Joint>, Option<&Name>)>,
    mut transforms: Query<&mut Transform>,
) {
    for (root, mut from) in &mut targets {
        let from = &mut *from;
        if from.live.is_none() {
            from.live = bind_live(root, from, &children, &names);
        }
        let Some(live) = from.live.as_deref_mut() else {
            continue; // Not spawned yet (a scene still loading).
        };
        let retarget = &from.retarget;
        if let Err(gone) = read_source(live, retarget, &transforms) {
            warn!("RetargetFrom on {root}: source joint {gone:?} is gone; binding again");
            from.live = None;
            continue;
        }
        let solved = match &from.lock {
            Some(lock) => retarget.live(
                &live.source,
                time.delta_secs(),
                lock,
                &mut live.feet,
                &mut live.scratch,
                &mut live.target,
            ),
            None => retarget
                .transfer(&live.source, &mut live.scratch, &mut live.target)
                .and_then(|()| retarget.place_feet([None; 2], &mut live.scratch, &mut live.target)),
        };
        if let Err(error) = solved {
            warn!("RetargetFrom on {root}: {error}");
            continue;
        }
        if let Err(gone) = write_target(live, retarget, &mut transforms) {
            warn!("RetargetFrom on {root}: target joint {gone:?} is gone; binding again");
            from.live = None;
        }
    }
}

/// Finds the source's and the target's joints by name, once: `None` while neither side has
/// any (a scene still loading).
fn bind_live(
    root: Entity,
    from: &RetargetFrom,
    children: &Query<&Children>,
    names: &Query<(Option<&Joint>, Option<&Name>)>,
) -> Option<Box<LiveRetarget>> {
    let retarget = &from.retarget;
    let sources = joints_under(from.source, children, names);
    let targets = joints_under(root, children, names);
    let source_joints: Vec<Option<Entity>> = retarget
        .source_names()
        .iter()
        .map(|n| sources.get(n.as_str()).copied())
        .collect();
    let target_joints: Vec<(usize, Entity)> = retarget
        .driven_joints()
        .filter_map(|j| Some((j, *targets.get(retarget.target_names()[j].as_str())?)))
        .collect();
    if target_joints.is_empty() || source_joints.iter().all(Option::is_none) {
        return None;
    }
    Some(Box::new(LiveRetarget {
        source_joints,
        target_joints,
        feet: LiveFeet::default(),
        scratch: retarget.scratch(),
        source: retarget.source_rest().clone(),
        target: retarget.target_rest().clone(),
    }))
}

/// Reads the source skeleton's `Transform`s into the live source pose (a source joint the
/// retarget names but the skeleton lacks reads as its rest). The name of a joint that is
/// gone, as the error.
fn read_source<'a>(
    live: &mut LiveRetarget,
    retarget: &'a Retarget,
    transforms: &Query<&mut Transform>,
) -> Result<(), &'a str> {
    let (rotations, translations, scales) = live.source.columns_mut();
    let rest = retarget.source_rest();
    for (j, entity) in live.source_joints.iter().enumerate() {
        match entity.map(|e| transforms.get(e)) {
            Some(Ok(t)) => {
                rotations[j] = t.rotation.into();
                translations[j] = t.translation.into();
                scales[j] = t.scale.into();
            }
            Some(Err(_)) => return Err(&retarget.source_names()[j]),
            None => {
                rotations[j] = rest.rotations()[j];
                translations[j] = rest.translations()[j];
                scales[j] = rest.scales()[j];
            }
        }
    }
    Ok(())
}

/// Writes the retargeted pose into the target's joints: every driven joint's rotation, the
/// hips' translation. The name of a joint that is gone, as the error.
fn write_target<'a>(
    live: &LiveRetarget,
    retarget: &'a Retarget,
    transforms: &mut Query<&mut Transform>,
) -> Result<(), &'a str> {
    let hips = retarget.target_hips();
    let mut gone = Ok(());
    for &(j, entity) in &live.target_joints {
        let Ok(mut transform) = transforms.get_mut(entity) else {
            gone = Err(retarget.target_names()[j].as_str());
            continue;
        };
        transform.rotation = live.target.rotations()[j].into();
        if j == hips {
            transform.translation = live.target.translations()[j].into();
        }
    }
    gone
}
