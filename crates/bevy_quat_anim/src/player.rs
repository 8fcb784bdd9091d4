//! Playing clips on skeletons: binding by joint name, crossfades and an additive layer.

use crate::markers::trigger_markers;
use crate::pose::{BoundClips, BoundTracks, PoseBinding, PoseSlot, assign_slots};
use crate::{AnimatedJoints, AnimationClock, Joint, KeyframeClip, Repeat, SkeletonPose};
use bevy::prelude::*;
use std::collections::{BTreeMap, BTreeSet};

/// Plays a [`KeyframeClip`] on the skeleton below this entity (its root), whose
/// [`AnimationClock`] gives the time. The clip's tracks are bound to the joints by name when
/// the clip loads, when it is hot-reloaded, when this component changes and when joints join.
///
/// ```no_run
/// # use bevy::prelude::*;
/// # use bevy_quat_anim::prelude::*;
/// fn start(mut commands: Commands, assets: Res<AssetServer>) {
///     commands.spawn(PlayClip::new(assets.load("clips/walk.qanim.ron")));
/// }
/// fn stop_walking(mut players: Query<&mut PlayClip>, assets: Res<AssetServer>) {
///     for mut player in &mut players {
///         player.crossfade_to(assets.load("clips/idle.qanim.ron"), 0.4);
///     }
/// }
/// ```
#[derive(Component, Clone, Debug, Reflect)]
#[reflect(Component, Debug, Clone)]
#[require(AnimationClock, ClipBlend)]
pub struct PlayClip {
    /// The clip playing.
    pub clip: Handle<KeyframeClip>,
    /// A clip added on top, e.g. a wave over a walk.
    pub additive: Option<AdditiveLayer>,
    /// A crossfade requested by [`crossfade_to`](Self::crossfade_to), started at the next
    /// binding.
    pending_crossfade: Option<(Handle<KeyframeClip>, f32)>,
}

/// An additive layer: its keys are offsets from the identity, applied on top of the base pose
/// as base · offset^weight (and base + weight · offset for translations), so a weight of 0
/// leaves the base pose and 1 adds the whole offset.
#[derive(Clone, Debug, Reflect)]
pub struct AdditiveLayer {
    /// The clip of offsets, played looping at the skeleton's speed.
    pub clip: Handle<KeyframeClip>,
    /// How much of it to add, usually in [0, 1].
    pub weight: f32,
}

impl PlayClip {
    /// Plays `clip`.
    #[must_use]
    pub fn new(clip: Handle<KeyframeClip>) -> Self {
        Self {
            clip,
            additive: None,
            pending_crossfade: None,
        }
    }

    /// The same with an additive layer.
    #[must_use]
    pub fn with_additive(mut self, clip: Handle<KeyframeClip>, weight: f32) -> Self {
        self.additive = Some(AdditiveLayer { clip, weight });
        self
    }

    /// Switches to `clip` over `duration` seconds: the current clip keeps playing while its
    /// weight falls smoothly (smoothstep) to 0 and the new one, started at time 0, rises to 1;
    /// each joint blends the two by slerp. A duration of 0 switches at once.
    pub fn crossfade_to(&mut self, clip: Handle<KeyframeClip>, duration: f32) {
        let from = std::mem::replace(&mut self.clip, clip);
        self.pending_crossfade = Some((from, duration.max(0.0)));
    }
}

/// The fading-out side of a crossfade.
#[derive(Clone, Debug, Reflect)]
struct Fade {
    from: Handle<KeyframeClip>,
    /// The old clip's own time, advancing as it fades.
    from_time: f32,
    elapsed: f32,
    duration: f32,
}

/// A skeleton's blending state, kept by the plugin beside [`PlayClip`]: the crossfade in
/// progress and the additive layer's time. Read it for the weights a panel shows.
#[derive(Component, Clone, Debug, Default, Reflect)]
#[reflect(Component, Default, Debug, Clone)]
pub struct ClipBlend {
    fade: Option<Fade>,
    additive_time: f32,
    additive_weight: f32,
    /// The clip time the last frame moved by (signed), for the fading clip's root motion.
    last_step: f32,
    /// The clips already warned about, so each mismatch is reported once.
    warned: Vec<AssetId<KeyframeClip>>,
    unmatched_tracks: Vec<String>,
    unanimated_joints: Vec<String>,
    bound_joints: Vec<String>,
}

impl ClipBlend {
    /// The weight of the incoming clip during a crossfade, rising smoothly from 0 to 1, or
    /// `None` when no crossfade is in progress.
    #[must_use]
    pub fn crossfade_weight(&self) -> Option<f32> {
        self.fade
            .as_ref()
            .map(|f| smoothstep(f.elapsed, f.duration))
    }

    /// The time at which the fading-out clip is sampled, during a crossfade.
    #[must_use]
    pub fn fading_time(&self) -> Option<f32> {
        self.fade.as_ref().map(|f| f.from_time)
    }

    /// The clip's tracks that found no joint of that name at the last binding.
    #[must_use]
    pub fn unmatched_tracks(&self) -> &[String] {
        &self.unmatched_tracks
    }

    /// The skeleton's joints for which the clip had no track at the last binding.
    #[must_use]
    pub fn unanimated_joints(&self) -> &[String] {
        &self.unanimated_joints
    }

    /// The joints the clip's tracks were bound to at the last binding, in the order of the
    /// skeleton's joints: what plays them is `clip.track(name)` of the [`PlayClip`]'s clip
    /// (the plugin puts no copies of a clip's tracks on the joints).
    #[must_use]
    pub fn bound_joints(&self) -> &[String] {
        &self.bound_joints
    }

    /// The additive layer's weight this frame (0 without a layer).
    #[must_use]
    pub fn additive_weight(&self) -> f32 {
        self.additive_weight
    }

    /// The time at which the additive layer is sampled.
    #[must_use]
    pub fn additive_time(&self) -> f32 {
        self.additive_time
    }
}

/// 3u² − 2u³ of u = elapsed/duration clamped to [0, 1]: the weight curve of a crossfade, with
/// zero slope at both ends so the blend starts and stops without a jolt.
fn smoothstep(elapsed: f32, duration: f32) -> f32 {
    if duration <= 0.0 {
        return 1.0;
    }
    let u = (elapsed / duration).clamp(0.0, 1.0);
    u * u * (3.0 - 2.0 * u)
}

/// What binding reads and writes on a skeleton's root.
type RootBinding = (
    Entity,
    &'static mut PlayClip,
    &'static mut ClipBlend,
    &'static mut AnimationClock,
    Option<Ref<'static, AnimatedJoints>>,
    &'static mut PoseBinding,
    &'static mut SkeletonPose,
);

/// Binds clips to joints by name where anything that decides the binding changed.
pub(crate) fn bind_clips(
    mut events: MessageReader<AssetEvent<KeyframeClip>>,
    clips: Res<Assets<KeyframeClip>>,
    mut roots: Query<RootBinding>,
    joints: Query<&Joint>,
    mut pose_slots: Query<&mut PoseSlot>,
) {
    let changed: BTreeSet<AssetId<KeyframeClip>> = events
        .read()
        .filter_map(|event| match *event {
            AssetEvent::Added { id }
            | AssetEvent::Modified { id }
            | AssetEvent::LoadedWithDependencies { id } => Some(id),
            _ => None,
        })
        .collect();
    for (root, mut play, mut blend, mut clock, animated, mut binding, mut pose) in &mut roots {
        let joints_changed = animated.as_ref().is_some_and(|a| a.is_changed());
        let touches = |id: AssetId<KeyframeClip>| changed.contains(&id);
        let clip_changed = touches(play.clip.id())
            || play.additive.as_ref().is_some_and(|a| touches(a.clip.id()))
            || blend.fade.as_ref().is_some_and(|f| touches(f.from.id()));
        // A changed `PlayClip` rebinds only when it plays other clips: its weights are read
        // every frame and never decide a binding.
        let clips_changed = play.is_changed()
            && (play.pending_crossfade.is_some() || binding.clips != bound_clips(&play, &blend));
        if !(clips_changed || joints_changed || clip_changed) {
            continue;
        }
        let Some(clip) = clips.get(&play.clip) else {
            continue; // Not loaded yet (or failed): bound when it arrives.
        };
        if let Some((from, duration)) = play.bypass_change_detection().pending_crossfade.take() {
            if duration > 0.0 && clips.contains(&from) {
                blend.fade = Some(Fade {
                    from,
                    from_time: clock.time,
                    elapsed: 0.0,
                    duration,
                });
            } else {
                blend.fade = None;
            }
            clock.time = 0.0;
        }
        let fading = blend.fade.as_ref().and_then(|f| clips.get(&f.from));
        let additive = play.additive.as_ref().and_then(|a| clips.get(&a.clip));
        let joint_entities: &[Entity] = animated.as_ref().map_or(&[], |a| a.collection());
        // The pose's slots are the clip's tracks, in order: each bound joint's slot is its
        // track's index, found once per binding for every joint and layer track.
        let track_slots: BTreeMap<&str, usize> = clip
            .tracks()
            .enumerate()
            .map(|(slot, (name, _))| (name, slot))
            .collect();
        let mut bound: BTreeMap<&str, usize> = BTreeMap::new();
        let mut unmatched_joints: Vec<&str> = Vec::new();
        let mut bound_joints: Vec<&str> = Vec::new();
        let mut slots = Vec::with_capacity(joint_entities.len());
        for &entity in joint_entities {
            let Ok(joint) = joints.get(entity) else {
                continue;
            };
            let name = joint.name.as_str();
            match track_slots.get(name) {
                Some(&slot) => {
                    bound.insert(name, slot);
                    bound_joints.push(name);
                    slots.push((entity, Some(slot)));
                }
                None => {
                    unmatched_joints.push(name);
                    slots.push((entity, None));
                }
            }
        }
        assign_slots(&mut pose_slots, root, slots);
        // A layer's track blends into the slot of the same joint's base track, where this
        // skeleton has that joint.
        let layer = |over: &KeyframeClip| {
            let slots = over
                .tracks()
                .map(|(name, _)| bound.get(name).and_then(|&i| u32::try_from(i).ok()))
                .collect();
            BoundTracks::layer(over.packed().clone(), slots)
        };
        binding.rebind(&mut pose, BoundTracks::base(clip.packed().clone()));
        binding.fading = fading.map(layer);
        binding.additive = additive.map(layer);
        binding.clips = bound_clips(&play, &blend);
        let missing: Vec<String> = clip
            .tracks()
            .map(|(n, _)| n)
            .filter(|n| !bound.contains_key(n))
            .map(str::to_owned)
            .collect();
        let unanimated: Vec<String> = unmatched_joints.iter().map(|&n| n.to_owned()).collect();
        let id = play.clip.id();
        // A skeleton still being spawned (a glTF scene on its way) has nothing to compare yet.
        if !joint_entities.is_empty() && !blend.warned.contains(&id) {
            blend.warned.push(id);
            if !missing.is_empty() {
                warn!("skeleton {root}: the clip animates joints it does not have: {missing:?}");
            }
            if !unanimated.is_empty() {
                warn!("skeleton {root}: the clip has no track for joints {unanimated:?}");
            }
        }
        blend.unmatched_tracks = missing;
        blend.unanimated_joints = unanimated;
        blend.bound_joints = bound_joints.iter().map(|&n| n.to_owned()).collect();
    }
}

/// The clips a skeleton's binding is made of: its clip, the one fading out, the additive one.
fn bound_clips(play: &PlayClip, blend: &ClipBlend) -> BoundClips {
    [
        Some(play.clip.id()),
        blend.fade.as_ref().map(|f| f.from.id()),
        play.additive.as_ref().map(|a| a.clip.id()),
    ]
}

/// What advancing time reads and writes on each clock entity: the clock, what it plays,
/// and for a skeleton playing a clip its blend state and the root's `Transform`.
type Advancing = (
    Entity,
    &'static mut AnimationClock,
    Option<&'static PoseBinding>,
    Option<(
        &'static PlayClip,
        &'static mut ClipBlend,
        &'static mut Transform,
    )>,
);

/// Advances every skeleton's time by the frame's: keeps the clock's derived duration,
/// advances the clock, its crossfade and its additive layer, moves the root by its clip's
/// root motion and triggers the markers crossed. One pass over the clocks, so the frame
/// waits on one system here, not four.
pub(crate) fn advance_time(
    time: Res<Time>,
    clips: Res<Assets<KeyframeClip>>,
    mut clocks: Query<Advancing>,
    mut commands: Commands,
) {
    let dt = time.delta_secs();
    for (root, mut clock, binding, player) in &mut clocks {
        let clip = player.as_ref().and_then(|(play, ..)| clips.get(&play.clip));
        let derived = match (&player, clip) {
            (Some(_), clip) => clip.map_or(0.0, KeyframeClip::duration),
            (None, _) => binding.map_or(0.0, PoseBinding::duration),
        };
        if clock.duration() != derived && clock.duration.is_none() {
            clock.set_derived_duration(derived);
        }
        clock.advance(dt);
        let Some((play, mut blend, mut transform)) = player else {
            continue;
        };
        advance_layers(&clock, play, &mut blend, dt, &clips);
        if let Some(clip) = clip {
            apply_root_motion(&clock, &blend, clip, &clips, &mut transform);
            trigger_markers(root, &clock, clip, &mut commands);
        }
    }
}

/// Advances a skeleton's crossfade and additive layer with its clock.
fn advance_layers(
    clock: &AnimationClock,
    play: &PlayClip,
    blend: &mut ClipBlend,
    dt: f32,
    clips: &Assets<KeyframeClip>,
) {
    blend.additive_weight = play.additive.as_ref().map_or(0.0, |a| a.weight);
    blend.last_step = 0.0;
    if clock.paused {
        return;
    }
    let step = dt * clock.speed;
    if !step.is_finite() {
        return;
    }
    blend.last_step = step;
    let mut finished = false;
    if let Some(fade) = blend.fade.as_mut() {
        fade.elapsed += dt;
        let from_duration = clips.get(&fade.from).map_or(0.0, KeyframeClip::duration);
        fade.from_time = advance_looping(fade.from_time, step, from_duration, clock.repeat);
        finished = fade.elapsed >= fade.duration;
    }
    if finished {
        blend.fade = None;
    }
    if let Some(layer) = &play.additive {
        let duration = clips.get(&layer.clip).map_or(0.0, KeyframeClip::duration);
        blend.additive_time = advance_looping(blend.additive_time, step, duration, Repeat::Loop);
    }
}

/// A secondary layer's time: looped (or clamped, for `Once`) within its own duration.
fn advance_looping(time: f32, step: f32, duration: f32, repeat: Repeat) -> f32 {
    if duration <= 0.0 {
        return 0.0;
    }
    match repeat {
        Repeat::Once => (time + step).clamp(0.0, duration),
        Repeat::Loop | Repeat::PingPong => (time + step).rem_euclid(duration).min(duration),
    }
}

/// Moves a root by its clip's root motion, in proportion to the clip time its clock covered
/// this frame (and, during a crossfade, by the blend of both clips' motions).
fn apply_root_motion(
    clock: &AnimationClock,
    blend: &ClipBlend,
    clip: &KeyframeClip,
    clips: &Assets<KeyframeClip>,
    transform: &mut Transform,
) {
    let per_second = |clip: &KeyframeClip| {
        clip.root_motion()
            .filter(|_| clip.duration() > 0.0)
            .map(|m| m / clip.duration())
    };
    let covered = match (clock.last_sweep(), clock.repeat) {
        (None, _) => 0.0,
        (Some(s), Repeat::Loop | Repeat::Once) => s.to - s.from,
        // Folded back onto clip time: exact unless the turn falls inside the frame.
        (Some(_), Repeat::PingPong) => {
            blend.last_step.abs() * if clock.time_is_rising() { 1.0 } else { -1.0 }
        }
    };
    let mut motion = per_second(clip).map_or(Vec3::ZERO, |v| v * covered);
    if let (Some(weight), Some(fade)) = (blend.crossfade_weight(), blend.fade.as_ref()) {
        let old = clips
            .get(&fade.from)
            .and_then(per_second)
            .map_or(Vec3::ZERO, |v| v * blend.last_step);
        motion = old.lerp(motion, weight);
    }
    if motion != Vec3::ZERO {
        let step = transform.rotation * motion;
        transform.translation += step;
    }
}
