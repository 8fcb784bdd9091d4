//! Playing clips on skeletons: binding by joint name, layers (override or additive, masked,
//! on their own clocks) and crossfades.

use crate::markers::trigger_markers;
use crate::plugin::OnMainThread;
use crate::pose::{BindingKey, BoundLayer, MAX_LAYERS, PoseBinding, PoseSlot, assign_slots};
use crate::{AnimatedJoints, AnimationClock, Joint, JointRest, KeyframeClip, Repeat, SkeletonPose};
use bevy::prelude::*;
use quat_anim::pose::{JointTransform, LocalPose};
use quat_anim::root_motion::RootDelta;
use std::collections::{BTreeMap, BTreeSet};

/// Plays a [`KeyframeClip`] on the skeleton below this entity (its root), whose
/// [`AnimationClock`] gives the time, with any number of [`ClipLayer`]s over it. The clips
/// are bound to the joints by name when they load, when they are hot-reloaded, when the
/// clips played (or the layers' mask joints) change and when joints join; weights, speeds,
/// times and pause are read every frame and never rebind.
///
/// ```no_run
/// # use bevy::prelude::*;
/// # use bevy_quat_anim::prelude::*;
/// fn start(mut commands: Commands, assets: Res<AssetServer>) {
///     let wave = ClipLayer::new(assets.load("clips/wave.qanim.ron"))
///         .with_mask(LayerMask::new().with_below("spine", 1.0));
///     commands.spawn(PlayClip::new(assets.load("clips/walk.qanim.ron")).with_layer(wave));
/// }
/// fn stop_walking(mut players: Query<&mut PlayClip>, assets: Res<AssetServer>) {
///     for mut player in &mut players {
///         player.crossfade_to(assets.load("clips/idle.qanim.ron"), 0.4);
///     }
/// }
/// ```
#[derive(Component, Clone, Debug, Reflect)]
#[reflect(Component, Debug, Clone)]
#[require(AnimationClock, ClipBlend, RootMotionDelta)]
pub struct PlayClip {
    /// The clip playing: the base layer, at the skeleton's clock, covering its joints fully.
    pub clip: Handle<KeyframeClip>,
    /// Layers over the base, each over those before it: an override layer at weight w (times
    /// its mask) takes that share of each joint it covers from everything under it (weight 1
    /// replaces, as Unity's and Unreal's layers do), then the additive layers add their
    /// offsets on top. Joints no layer covers are at their rest ([`JointRest`]).
    pub layers: Vec<ClipLayer>,
    /// A crossfade requested by [`crossfade_to`](Self::crossfade_to), started at the next
    /// binding.
    pending_crossfade: Option<(Handle<KeyframeClip>, f32)>,
}

/// How a [`ClipLayer`] combines with what is under it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Reflect)]
pub enum BlendMode {
    /// A pose over what is under it: at weight w (times its mask) it takes the share w of
    /// each joint it covers (1 replaces, 0.5 is half and half), the rotations blended by
    /// their normalised weighted sum.
    #[default]
    Override,
    /// Offsets (a clip made of offsets from a reference, e.g. with
    /// [`quat_anim::pose::make_additive`]) applied on top as base · offset^weight,
    /// base + weight · offset for translations.
    Additive,
}

/// Which joints a [`ClipLayer`] plays, each with a weight. A joint takes the weight of the
/// entry naming it, else of the nearest ancestor's entry marked `below`, else 0.
#[derive(Clone, Debug, Default, PartialEq, Reflect)]
pub struct LayerMask {
    /// The entries; their weights may change every frame, their joints decide the binding.
    pub entries: Vec<MaskEntry>,
}

/// One joint of a [`LayerMask`].
#[derive(Clone, Debug, PartialEq, Reflect)]
pub struct MaskEntry {
    /// The joint's name.
    pub joint: String,
    /// Whether the entry also covers every joint below this one (down to a joint with an
    /// entry of its own).
    pub below: bool,
    /// The weight, usually in [0, 1].
    pub weight: f32,
}

impl LayerMask {
    /// A mask of no joints.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// The same with `joint` alone at `weight`.
    #[must_use]
    pub fn with(mut self, joint: impl Into<String>, weight: f32) -> Self {
        self.entries.push(MaskEntry {
            joint: joint.into(),
            below: false,
            weight,
        });
        self
    }

    /// The same with `joint` and everything below it at `weight`.
    #[must_use]
    pub fn with_below(mut self, joint: impl Into<String>, weight: f32) -> Self {
        self.entries.push(MaskEntry {
            joint: joint.into(),
            below: true,
            weight,
        });
        self
    }

    /// The joints that decide a binding: each entry's name and reach.
    fn shape(&self) -> impl Iterator<Item = (&str, bool)> {
        self.entries.iter().map(|e| (e.joint.as_str(), e.below))
    }
}

/// A layer of a [`PlayClip`]: a clip, its weight, how it blends, which joints it covers and
/// which clock plays it.
#[derive(Clone, Debug, Reflect)]
pub struct ClipLayer {
    /// The clip.
    pub clip: Handle<KeyframeClip>,
    /// The layer's weight, read every frame: 0 leaves the layer out (and unsampled).
    pub weight: f32,
    /// Override or additive.
    pub mode: BlendMode,
    /// The joints it covers, with weights; `None` for every joint its clip animates.
    pub mask: Option<LayerMask>,
    /// Its own clock (advanced by the frame's time times the skeleton's speed, paused with
    /// the skeleton, its duration its clip's), or `None` to play at the skeleton's time.
    pub clock: Option<AnimationClock>,
}

impl ClipLayer {
    /// An override layer of `clip` at weight 1 on the skeleton's clock, over the joints its
    /// clip animates.
    #[must_use]
    pub fn new(clip: Handle<KeyframeClip>) -> Self {
        Self {
            clip,
            weight: 1.0,
            mode: BlendMode::Override,
            mask: None,
            clock: None,
        }
    }

    /// An additive layer of `clip` at `weight`, looping on its own clock.
    #[must_use]
    pub fn additive(clip: Handle<KeyframeClip>, weight: f32) -> Self {
        Self {
            weight,
            mode: BlendMode::Additive,
            clock: Some(AnimationClock::default()),
            ..Self::new(clip)
        }
    }

    /// The same at `weight`.
    #[must_use]
    pub fn with_weight(mut self, weight: f32) -> Self {
        self.weight = weight;
        self
    }

    /// The same, masked.
    #[must_use]
    pub fn with_mask(mut self, mask: LayerMask) -> Self {
        self.mask = Some(mask);
        self
    }

    /// The same on its own clock.
    #[must_use]
    pub fn with_clock(mut self, clock: AnimationClock) -> Self {
        self.clock = Some(clock);
        self
    }

    /// The time the layer is sampled at, given the skeleton's.
    #[must_use]
    pub fn time(&self, skeleton: &AnimationClock) -> f32 {
        self.clock.as_ref().map_or(skeleton.time, |c| c.time)
    }
}

impl PlayClip {
    /// Plays `clip`.
    #[must_use]
    pub fn new(clip: Handle<KeyframeClip>) -> Self {
        Self {
            clip,
            layers: Vec::new(),
            pending_crossfade: None,
        }
    }

    /// The same with a layer over it.
    #[must_use]
    pub fn with_layer(mut self, layer: ClipLayer) -> Self {
        self.layers.push(layer);
        self
    }

    /// The same with an additive layer of `clip` at `weight`, looping on its own clock
    /// ([`ClipLayer::additive`]).
    #[must_use]
    pub fn with_additive(self, clip: Handle<KeyframeClip>, weight: f32) -> Self {
        self.with_layer(ClipLayer::additive(clip, weight))
    }

    /// Switches to `clip` over `duration` seconds: the current clip keeps playing while its
    /// weight falls smoothly (smoothstep) to 0 and the new one, started at time 0, rises to 1,
    /// the two blended as two override layers. A duration of 0 switches at once.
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
    _: OnMainThread,
    mut events: MessageReader<AssetEvent<KeyframeClip>>,
    clips: Res<Assets<KeyframeClip>>,
    mut roots: Query<RootBinding>,
    joints: Query<(&Joint, &JointRest, Option<&ChildOf>)>,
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
        // Most frames no asset changed: nothing to look up.
        let clip_changed = !changed.is_empty()
            && bound_clips(&play, &blend).any(|id| id.is_some_and(|id| changed.contains(&id)));
        // A changed `PlayClip` rebinds only when it plays other clips or masks other joints:
        // weights, speeds and times are read every frame and never decide a binding.
        let play_changed = play.is_changed()
            && (play.pending_crossfade.is_some() || !same_binding(&binding.key, &play, &blend));
        if !(play_changed || joints_changed || clip_changed) {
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
        let joint_entities: &[Entity] = animated.as_ref().map_or(&[], |a| a.collection());
        // The pose's slots: the clip's tracks, in order, then the joints only a layer (or the
        // fading clip) animates. Each joint's slot is found once per binding.
        let base_tracks = clip.tracks().len();
        let mut slot_of: BTreeMap<&str, usize> = clip
            .tracks()
            .enumerate()
            .map(|(slot, (name, _))| (name, slot))
            .collect();
        let fading = blend.fade.as_ref().and_then(|f| clips.get(&f.from));
        let layer_clips: Vec<Option<&KeyframeClip>> =
            play.layers.iter().map(|l| clips.get(&l.clip)).collect();
        let skeleton: BTreeMap<&str, Entity> = joint_entities
            .iter()
            .filter_map(|&e| joints.get(e).ok().map(|(j, ..)| (j.name.as_str(), e)))
            .collect();
        for over in fading.iter().chain(layer_clips.iter().flatten()) {
            for (name, _) in over.tracks() {
                if skeleton.contains_key(name) && !slot_of.contains_key(name) {
                    slot_of.insert(name, slot_of.len());
                }
            }
        }
        let mut rest = vec![JointTransform::IDENTITY; slot_of.len()];
        let mut bound_joints: Vec<&str> = Vec::new();
        let mut unmatched_joints: Vec<&str> = Vec::new();
        let mut slots = Vec::with_capacity(joint_entities.len());
        for &entity in joint_entities {
            let Ok((joint, joint_rest, _)) = joints.get(entity) else {
                continue;
            };
            let name = joint.name.as_str();
            let slot = slot_of.get(name).copied();
            if let Some(slot) = slot {
                rest[slot] = joint_rest.joint_transform();
            }
            // The base clip's tracks come first: a slot past them is a layer's joint.
            match slot {
                Some(slot) if slot < base_tracks => bound_joints.push(name),
                _ => unmatched_joints.push(name),
            }
            slots.push((entity, slot));
        }
        let rest = LocalPose::from_joints(rest);
        // A layer's track lands in the slot of the joint of its name, where there is one.
        let layer = |over: &KeyframeClip, mode: BlendMode, mask: Option<&LayerMask>| {
            let slots = over
                .tracks()
                .map(|(name, _)| slot_of.get(name).and_then(|&i| u32::try_from(i).ok()))
                .collect();
            let entries = mask.map(|mask| mask_entries(mask, &slot_of, &skeleton, &joints));
            BoundLayer::new(
                over.packed().clone(),
                slots,
                mode == BlendMode::Additive,
                entries,
            )
        };
        let base = layer(clip, BlendMode::Override, None);
        binding.rebind(&mut pose, rest, base);
        binding.fading = fading.map(|f| layer(f, BlendMode::Override, None));
        binding.layers = play
            .layers
            .iter()
            .zip(&layer_clips)
            .map(|(l, c)| c.map(|c| layer(c, l.mode, l.mask.as_ref())))
            .collect();
        binding.mark_channels(&mut pose);
        assign_slots(&mut pose_slots, root, &pose, slots);
        binding.key = binding_key(&play, &blend);
        if play.layers.len() + 2 > MAX_LAYERS {
            warn!(
                "skeleton {root}: {} layers, of which the first {} play",
                play.layers.len(),
                MAX_LAYERS - 2
            );
        }
        let missing: Vec<String> = clip
            .tracks()
            .map(|(n, _)| n)
            .filter(|n| !skeleton.contains_key(n))
            .map(str::to_owned)
            .collect();
        let id = play.clip.id();
        // A skeleton still being spawned (a glTF scene on its way) has nothing to compare yet.
        if !joint_entities.is_empty() && !blend.warned.contains(&id) {
            blend.warned.push(id);
            if !missing.is_empty() {
                warn!("skeleton {root}: the clip animates joints it does not have: {missing:?}");
            }
            if !unmatched_joints.is_empty() {
                warn!("skeleton {root}: the clip has no track for joints {unmatched_joints:?}");
            }
        }
        blend.unmatched_tracks = missing;
        blend.unanimated_joints = unmatched_joints.iter().map(|&n| n.to_owned()).collect();
        blend.bound_joints = bound_joints.iter().map(|&n| n.to_owned()).collect();
    }
}

/// Per slot, the entry of `mask` that weighs it: the entry naming its joint, else the entry
/// marked `below` of its nearest ancestor joint.
fn mask_entries(
    mask: &LayerMask,
    slot_of: &BTreeMap<&str, usize>,
    skeleton: &BTreeMap<&str, Entity>,
    joints: &Query<(&Joint, &JointRest, Option<&ChildOf>)>,
) -> Vec<Option<u16>> {
    let entry_of = |name: &str, below_only: bool| {
        mask.entries
            .iter()
            .position(|e| e.joint == name && (e.below || !below_only))
            .and_then(|i| u16::try_from(i).ok())
    };
    let mut entries = vec![None; slot_of.len()];
    for (&name, &slot) in slot_of {
        let Some(&entity) = skeleton.get(name) else {
            continue;
        };
        let mut found = entry_of(name, false);
        let mut at = entity;
        while found.is_none() {
            let Some(parent) = joints
                .get(at)
                .ok()
                .and_then(|(_, _, p)| p)
                .map(ChildOf::parent)
            else {
                break;
            };
            if let Ok((joint, ..)) = joints.get(parent) {
                found = entry_of(&joint.name, true);
            }
            at = parent;
        }
        entries[slot] = found;
    }
    entries
}

/// The clips a skeleton's binding is made of: its clip, the one fading out, each layer's.
fn bound_clips<'a>(
    play: &'a PlayClip,
    blend: &'a ClipBlend,
) -> impl Iterator<Item = Option<AssetId<KeyframeClip>>> + 'a {
    [
        Some(play.clip.id()),
        blend.fade.as_ref().map(|f| f.from.id()),
    ]
    .into_iter()
    .chain(play.layers.iter().map(|l| Some(l.clip.id())))
}

/// What decides the binding of `play`: its clips and its layers' mask joints.
fn binding_key(play: &PlayClip, blend: &ClipBlend) -> BindingKey {
    BindingKey {
        clips: bound_clips(play, blend).collect(),
        masks: play
            .layers
            .iter()
            .map(|l| {
                l.mask
                    .as_ref()
                    .map(|m| m.shape().map(|(j, b)| (j.to_owned(), b)).collect())
            })
            .collect(),
    }
}

/// Whether `play` would bind as `key` was bound, compared without allocating (this runs
/// whenever a `PlayClip` changes, which may be every frame).
fn same_binding(key: &BindingKey, play: &PlayClip, blend: &ClipBlend) -> bool {
    key.clips.len() == play.layers.len() + 2
        && key.clips.iter().copied().eq(bound_clips(play, blend))
        && key.masks.len() == play.layers.len()
        && key
            .masks
            .iter()
            .zip(&play.layers)
            .all(|(bound, layer)| match (bound, &layer.mask) {
                (None, None) => true,
                (Some(bound), Some(mask)) => {
                    bound.len() == mask.entries.len()
                        && bound
                            .iter()
                            .zip(mask.shape())
                            .all(|((j, b), (k, c))| j == k && *b == c)
                }
                _ => false,
            })
}

/// What advancing time reads and writes on each clock entity: the clock, what it plays,
/// and for a skeleton playing a clip its blend state and the root's `Transform`.
type Advancing = (
    Entity,
    &'static mut AnimationClock,
    Option<&'static PoseBinding>,
    Option<(
        &'static mut PlayClip,
        &'static mut ClipBlend,
        &'static mut Transform,
        &'static mut RootMotionDelta,
    )>,
);

/// Advances every skeleton's time by the frame's: keeps the clock's derived duration,
/// advances the clock, its crossfade and its layers' own clocks, moves the root by its clip's
/// root motion and triggers the markers crossed. One pass over the clocks, so the frame
/// waits on one system here, not four.
pub(crate) fn advance_time(
    _: OnMainThread,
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
        let Some((mut play, mut blend, mut transform, mut delta)) = player else {
            continue;
        };
        advance_layers(&clock, &mut play, &mut blend, dt, &clips);
        if let Some(clip) = clip {
            let (blend, layers) = (&*blend, play.layers.as_slice());
            apply_root_motion(
                &clock,
                (blend, layers),
                clip,
                &clips,
                (&mut transform, &mut delta),
            );
            trigger_markers(root, None, &clock, clip, &mut commands);
        }
        for (index, layer) in play.layers.iter().enumerate() {
            if let (true, Some(layer_clip)) = (layer.weight > 0.0, clips.get(&layer.clip)) {
                let layer_clock = layer.clock.as_ref().unwrap_or(&clock);
                trigger_markers(root, Some(index), layer_clock, layer_clip, &mut commands);
            }
        }
    }
}

/// Advances a skeleton's crossfade and its layers' own clocks with its clock. The layers'
/// clocks are the plugin's to move, so they move without marking the `PlayClip` changed.
fn advance_layers(
    clock: &AnimationClock,
    play: &mut Mut<PlayClip>,
    blend: &mut ClipBlend,
    dt: f32,
    clips: &Assets<KeyframeClip>,
) {
    blend.last_step = 0.0;
    let step = dt * clock.speed;
    let moving = !clock.paused && step.is_finite();
    for layer in &mut play.bypass_change_detection().layers {
        let duration = clips.get(&layer.clip).map_or(0.0, KeyframeClip::duration);
        if let Some(own) = layer.clock.as_mut() {
            if own.duration() != duration && own.duration.is_none() {
                own.set_derived_duration(duration);
            }
            own.advance(if moving { step } else { 0.0 });
        }
    }
    if !moving {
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

/// The move a skeleton's clips gave its root this frame (their root motion, see
/// [`KeyframeClip::with_root_motion_from`]): each clip's by the clip time its clock covered
/// (signed, so reverse playback moves back and a loop wrap is counted whole), blended by the
/// weights: override layers with root motion (a blend space's clips among them) take their
/// shares from the top down, the base clip and, during a crossfade, the clip fading out
/// (by the crossfade's weights) the rest. On every root with a [`PlayClip`];
/// a character controller reads it. The plugin applies it to the root's `Transform` in the
/// `AdvanceTime` step unless `apply` is `false`.
#[derive(Component, Clone, Copy, Debug, PartialEq, Reflect)]
#[reflect(Component, Default, Debug, Clone)]
pub struct RootMotionDelta {
    /// The ground-plane move, in the root's own frame as it was at the frame's start: the
    /// root's translation moves by its rotation times this.
    pub translation: Vec3,
    /// The turn about the root's +Y: its rotation is multiplied by this on the right.
    pub rotation: Quat,
    /// Whether the plugin moves the root by it (default `true`); `false` only reports it.
    pub apply: bool,
}

impl Default for RootMotionDelta {
    fn default() -> Self {
        Self {
            translation: Vec3::ZERO,
            rotation: Quat::IDENTITY,
            apply: true,
        }
    }
}

/// The clip time `clock` covered in its last advance, signed (backward is negative), whole
/// loops included; `step` is the clip time it was asked to move (for `PingPong`, whose
/// sweep is folded onto clip time).
fn covered(clock: &AnimationClock, step: f32) -> f32 {
    match (clock.last_sweep(), clock.repeat) {
        (None, _) => 0.0,
        (Some(s), Repeat::Loop | Repeat::Once) => s.to - s.from,
        // Folded back onto clip time: exact unless the turn falls inside the frame.
        (Some(_), Repeat::PingPong) => step.abs() * if clock.time_is_rising() { 1.0 } else { -1.0 },
    }
}

/// Works out a root's move this frame from its clips' root motion, reports it in `delta` and
/// applies it unless told not to. Override layers whose clips have root motion take their
/// weight's share of it from the top down, each by the clip time its clock covered (a blend
/// space's clips are such layers); the base clip, and during a crossfade the clip fading
/// out by the crossfade's weights, move the root by what they leave. Layers without root
/// motion (a wave over the arms) leave it alone.
fn apply_root_motion(
    clock: &AnimationClock,
    (blend, layers): (&ClipBlend, &[ClipLayer]),
    clip: &KeyframeClip,
    clips: &Assets<KeyframeClip>,
    (transform, delta): (&mut Mut<Transform>, &mut Mut<RootMotionDelta>),
) {
    let mut remaining = 1.0f32;
    let mut motion = RootDelta::ZERO;
    for layer in layers.iter().rev() {
        if layer.mode != BlendMode::Override || layer.weight <= 0.0 {
            continue;
        }
        let Some(moving) = clips.get(&layer.clip).filter(|c| c.root_motion().is_some()) else {
            continue;
        };
        let share = layer.weight.min(1.0) * remaining;
        remaining -= share;
        let tau = match layer.clock.as_ref() {
            Some(own) => covered(own, blend.last_step * own.speed),
            None => covered(clock, blend.last_step),
        };
        motion = RootDelta::weighted_sum([(motion, 1.0), (moving.root_delta(tau), share)]);
    }
    let mut base = clip.root_delta(covered(clock, blend.last_step));
    if let (Some(weight), Some(fade)) = (blend.crossfade_weight(), blend.fade.as_ref()) {
        let old = clips
            .get(&fade.from)
            .map_or(RootDelta::ZERO, |c| c.root_delta(blend.last_step));
        base = RootDelta::weighted_sum([(old, 1.0 - weight), (base, weight)]);
    }
    let motion = RootDelta::weighted_sum([(motion, 1.0), (base, remaining)]);
    let translation = Vec3::from(motion.translation);
    let rotation = Quat::from(motion.rotation());
    let reported = RootMotionDelta {
        translation,
        rotation,
        apply: delta.apply,
    };
    delta.set_if_neq(reported);
    // Only a root that moves is marked changed: a changed `Transform` costs Bevy's
    // propagation a walk up the hierarchy and a pass down it.
    if delta.apply && motion != RootDelta::ZERO {
        let step = transform.rotation * translation;
        transform.translation += step;
        transform.rotation = (transform.rotation * rotation).normalize();
    }
}
