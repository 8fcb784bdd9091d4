//! The per-skeleton work of a frame: sample the skeleton's packed tracks at its clock's time
//! into its pose, blending the crossfade and the additive layer, then write each joint's slot
//! of the pose into its `Transform`.
//!
//! Playback data is split as ozz-animation splits it: the keys are a [`TrackSet`] shared by
//! every skeleton that plays them; a skeleton owns only its cursors and its pose, in
//! contiguous arrays on its clock entity, so sampling a skeleton touches nothing else.

use crate::global::{PassRuns, SkeletonComputed, SkeletonGlobals};
use crate::plugin::OnMainThread;
use crate::{
    AnimatedBy, AnimatedJoints, AnimationClock, BlendMode, ClipBlend, KeyframeClip, KeyframeTrack,
    LayerMask, PlayClip,
};
use bevy::ecs::entity::EntityHashSet;
use bevy::ecs::lifecycle::HookContext;
use bevy::ecs::world::DeferredWorld;
use bevy::prelude::*;
use quat_anim::TrackSet;
use quat_anim::pose::{self, BlendLayer, JointTransform, LocalPose, SamplingContext};
use std::collections::HashMap;
use std::sync::{Arc, Weak};

/// A skeleton's local pose this frame, one slot per animated joint, on the entity with its
/// [`AnimationClock`]: what the Sample step computed (every layer sampled and blended) and
/// the WriteTransforms step copies into the joints' `Transform`s; a joint's slot is its
/// [`PoseSlot`]. To read or change it between the two steps (as IK does), give the skeleton
/// [`EditsPose`]: skeletons without it are sampled as part of the WriteTransforms step,
/// each just before its joints are written.
#[derive(Component, Clone, Debug, Default, PartialEq)]
pub struct SkeletonPose {
    pose: LocalPose,
    /// Per slot, which channels besides the rotation a bound track animates
    /// ([`TRANSLATED`], [`SCALED`]); the others of the joint's `Transform` are left alone.
    /// One byte per slot, so writing a joint touches only what it needs.
    channels: Vec<u8>,
    bindings: u32,
}

impl SkeletonPose {
    /// The number of slots.
    #[must_use]
    pub fn len(&self) -> usize {
        self.pose.len()
    }

    /// Whether the pose has no slots (nothing bound yet).
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.pose.is_empty()
    }

    /// The local rotation of slot `slot`, if there is one.
    #[must_use]
    pub fn rotation(&self, slot: usize) -> Option<Quat> {
        self.pose.rotations().get(slot).map(|&q| q.into())
    }

    /// The local translation of slot `slot`, if a bound track moves it.
    #[must_use]
    pub fn translation(&self, slot: usize) -> Option<Vec3> {
        self.channels
            .get(slot)
            .is_some_and(|&c| c & TRANSLATED != 0)
            .then(|| self.pose.translations()[slot].into())
    }

    /// The local scale of slot `slot`, if a bound track scales it.
    #[must_use]
    pub fn scale(&self, slot: usize) -> Option<Vec3> {
        self.channels
            .get(slot)
            .is_some_and(|&c| c & SCALED != 0)
            .then(|| self.pose.scales()[slot].into())
    }

    /// The whole pose as the pose jobs of [`quat_anim::pose`] see it, in slot order.
    #[must_use]
    pub fn local_pose(&self) -> &LocalPose {
        &self.pose
    }

    /// Replaces the rotation of slot `slot` (no effect past the end).
    pub fn set_rotation(&mut self, slot: usize, rotation: Quat) {
        if let Some(q) = self.pose.rotations_mut().get_mut(slot) {
            *q = rotation.into();
        }
    }

    /// Replaces the translation of slot `slot` (no effect past the end). It reaches the
    /// joint's `Transform` where a bound track moves the joint's translation
    /// ([`translation`](Self::translation) is `Some`), as the sampled one does.
    pub fn set_translation(&mut self, slot: usize, translation: Vec3) {
        if let Some(t) = self.pose.translations_mut().get_mut(slot) {
            *t = translation.into();
        }
    }

    /// Writes slot `slot`'s rotation, and its translation and scale where a bound track
    /// moves them, into `transform` (the others are left alone); nothing past the end.
    #[inline]
    pub(crate) fn write(&self, slot: PoseSlot, transform: &mut Transform) {
        let i = slot.index();
        let Some(&rotation) = self.pose.rotations().get(i) else {
            return;
        };
        transform.rotation = rotation.into();
        if slot.channels & TRANSLATED != 0 {
            transform.translation = self.pose.translations()[i].into();
        }
        if slot.channels & SCALED != 0 {
            transform.scale = self.pose.scales()[i].into();
        }
    }

    /// How many times the skeleton has been bound: it grows when what decides a binding
    /// changes (a clip loads or is replaced, joints join or leave, another clip is played),
    /// never for weights, speeds, times or pause.
    #[must_use]
    pub fn bindings(&self) -> u32 {
        self.bindings
    }
}

/// A [`SkeletonPose`] slot's bit: a bound track moves the joint's translation.
const TRANSLATED: u8 = 1;
/// A [`SkeletonPose`] slot's bit: a bound track scales the joint.
const SCALED: u8 = 2;

/// Which slot of which skeleton's [`SkeletonPose`] a joint takes its pose from: a required
/// component of [`Joint`](crate::Joint), kept by the plugin when clips or tracks are bound
/// (in place, so binding never moves a joint between archetypes). An unbound joint is not
/// animated.
#[derive(Component, Clone, Copy, Debug, PartialEq, Eq)]
pub struct PoseSlot {
    skeleton: Entity,
    index: u32,
    /// The slot's channels besides rotation ([`TRANSLATED`], [`SCALED`]), copied here at
    /// binding so that writing a joint reads nothing of its skeleton but the values.
    channels: u8,
}

impl Default for PoseSlot {
    fn default() -> Self {
        Self::UNBOUND
    }
}

impl PoseSlot {
    /// No slot: the joint's `Transform` is left alone.
    pub const UNBOUND: Self = Self {
        skeleton: Entity::PLACEHOLDER,
        index: u32::MAX,
        channels: 0,
    };

    /// Whether the joint takes its pose from a skeleton.
    #[must_use]
    pub fn is_bound(self) -> bool {
        self != Self::UNBOUND
    }

    /// The entity that holds the skeleton's clock and pose (`Entity::PLACEHOLDER` when
    /// unbound).
    #[must_use]
    pub fn skeleton(self) -> Entity {
        self.skeleton
    }

    /// The slot in that skeleton's [`SkeletonPose`].
    #[must_use]
    pub fn index(self) -> usize {
        self.index as usize
    }
}

/// A joint's rest transform: what it was spawned with, captured when its [`Joint`](crate::Joint) is
/// added. A joint that no playing layer covers (a masked-out joint, or one only the
/// fading-out clip of a crossfade moves) blends to it.
#[derive(Component, Clone, Copy, Debug, Default, PartialEq, Reflect)]
#[reflect(Component, Debug, Clone)]
pub struct JointRest(pub Transform);

impl JointRest {
    /// The rest as the pose jobs take it.
    pub(crate) fn joint_transform(&self) -> JointTransform {
        JointTransform {
            rotation: self.0.rotation.into(),
            translation: self.0.translation.into(),
            scale: self.0.scale.into(),
        }
    }
}

/// The hook of [`Joint`](crate::Joint): its `Transform` as it is added is its rest.
pub(crate) fn capture_rest(mut world: DeferredWorld, context: HookContext) {
    let Some(transform) = world.get::<Transform>(context.entity).copied() else {
        return;
    };
    if let Some(mut rest) = world.get_mut::<JointRest>(context.entity) {
        rest.0 = transform;
    }
}

/// Marks a skeleton (the entity with its [`AnimationClock`]) whose [`SkeletonPose`] systems
/// read or change between [`QuatAnimSystems::Sample`](crate::QuatAnimSystems::Sample) and
/// [`QuatAnimSystems::WriteTransforms`](crate::QuatAnimSystems::WriteTransforms): it is
/// sampled in the Sample step. A skeleton without it whose `GlobalTransform`s the plugin
/// computes ([`crate::global`]) is sampled in the WriteTransforms step instead, right before
/// its joints are written, while its pose is still in the cache: at 10 000 skeletons that is
/// most of a memory-bound frame's difference. The IK components require it.
#[derive(Component, Clone, Copy, Debug, Default, PartialEq, Eq, Reflect)]
#[reflect(Component, Debug, Default, Clone)]
pub struct EditsPose;

/// The most layers a skeleton blends (the crossfade's two included); more are bound but not
/// played, with a warning.
pub const MAX_LAYERS: usize = 16;

/// Below this total weight of the override layers at a joint, the rest pose makes up the
/// difference, so a joint whose layers fade out slides to rest instead of popping.
const REST_THRESHOLD: f32 = 0.1;

/// One packed set of tracks as one skeleton plays it: the shared keys, this skeleton's
/// cursors, where each track lands in the pose, and the buffers the layer is sampled and
/// weighed into.
#[derive(Clone, Debug, Default)]
pub(crate) struct BoundLayer {
    set: Arc<TrackSet>,
    context: SamplingContext,
    /// Per track, the slot it lands in (`None`: no joint of that name).
    slots: Vec<Option<u32>>,
    /// Per slot, the mask entry that weighs it, for masked layers.
    mask_entries: Option<Vec<Option<u16>>>,
    /// Whether the layer holds offsets (missing channels are no offset) or a pose (missing
    /// channels are the rest).
    additive: bool,
    /// The blending buffers, made by [`prepare`](Self::prepare) the first time the layer is
    /// blended (a base that plays alone never needs them, and stays small and dense).
    buffers: Option<Box<LayerBuffers>>,
}

/// What blending a layer needs beyond its cursors.
#[derive(Clone, Debug, Default)]
struct LayerBuffers {
    /// The set sampled, in track order; a channel a track lacks holds the rest (override
    /// layers) or no offset (additive ones).
    sampled: LocalPose,
    /// The layer in slot order, for blending; uncovered slots hold the rest.
    pose: LocalPose,
    /// Per slot, 1 where a track lands, 0 elsewhere.
    coverage: Vec<f32>,
    /// Per slot, this frame's weight (coverage times the mask's entry, then its stacked
    /// share).
    joint_weights: Vec<f32>,
}

impl BoundLayer {
    /// A layer of `set` whose track `i` lands in `slots[i]`. An additive layer's missing
    /// channels are no offset; an override layer's, the rest.
    pub(crate) fn new(
        set: Arc<TrackSet>,
        slots: Vec<Option<u32>>,
        additive: bool,
        mask_entries: Option<Vec<Option<u16>>>,
    ) -> Self {
        Self {
            context: SamplingContext::new(&set),
            slots,
            mask_entries,
            additive,
            buffers: None,
            set,
        }
    }

    /// Makes the blending buffers for a pose of `rest.len()` slots, once per binding.
    fn prepare(&mut self, rest: &LocalPose) {
        let (set, slots, additive) = (&self.set, &self.slots, self.additive);
        self.buffers.get_or_insert_with(|| {
            let fill = |slot: Option<u32>| match slot.and_then(|s| rest.joint(s as usize)) {
                Some(rest) if !additive => rest,
                _ => JointTransform::IDENTITY,
            };
            let sampled = LocalPose::from_joints(
                (0..set.len()).map(|t| fill(slots.get(t).copied().flatten())),
            );
            let pose = if additive {
                LocalPose::identity(rest.len())
            } else {
                rest.clone()
            };
            let mut coverage = vec![0.0; rest.len()];
            for slot in slots.iter().flatten() {
                if let Some(c) = coverage.get_mut(*slot as usize) {
                    *c = 1.0;
                }
            }
            Box::new(LayerBuffers {
                sampled,
                pose,
                joint_weights: coverage.clone(),
                coverage,
            })
        });
    }

    /// The base of a skeleton built from joints' own tracks: track `i` is slot `i`.
    pub(crate) fn base(set: Arc<TrackSet>) -> Self {
        let slots = (0..set.len()).map(|i| u32::try_from(i).ok()).collect();
        Self::new(set, slots, false, None)
    }

    /// The time of the set's last key.
    pub(crate) fn duration(&self) -> f32 {
        self.set.duration()
    }

    /// The slots of the tracks that have a translation (or, with `scale`, a scale) channel:
    /// the slots whose `Transform` channel the plugin writes.
    fn channel_slots(&self, scale: bool) -> impl Iterator<Item = usize> + '_ {
        self.slots
            .iter()
            .enumerate()
            .filter_map(move |(track, slot)| {
                let has = if scale {
                    self.set.has_scale(track)
                } else {
                    self.set.has_translation(track)
                };
                slot.filter(|_| has).map(|s| s as usize)
            })
    }

    /// Samples the layer at `t` and scatters it into slot order.
    fn sample(&mut self, t: f32, rest: &LocalPose) {
        self.prepare(rest);
        let Some(buffers) = self.buffers.as_deref_mut() else {
            return;
        };
        // Sized at binding, so the job's contract holds and it cannot fail.
        let _ = pose::sample(&self.set, t, &mut self.context, &mut buffers.sampled);
        for (track, slot) in self.slots.iter().enumerate() {
            if let (Some(slot), Some(joint)) = (slot, buffers.sampled.joint(track)) {
                buffers.pose.set_joint(*slot as usize, joint);
            }
        }
    }

    /// This frame's per-slot weights: the coverage, times the mask's entry weights where the
    /// layer is masked.
    fn weigh(&mut self, mask: Option<&LayerMask>) {
        let Some(buffers) = self.buffers.as_deref_mut() else {
            return;
        };
        buffers.joint_weights.copy_from_slice(&buffers.coverage);
        let (Some(entries), Some(mask)) = (&self.mask_entries, mask) else {
            return;
        };
        for (w, entry) in buffers.joint_weights.iter_mut().zip(entries) {
            *w *= entry
                .and_then(|e| mask.entries.get(e as usize))
                .map_or(0.0, |e| e.weight);
        }
    }

    /// Stacks this override layer, at `weight`, over what lies under it: at each slot it
    /// takes the share m = weight × mask (in [0, 1]) of what `remaining` (the share the
    /// layers above left) still holds, and leaves 1 − m of it for the layers below.
    fn stack(&mut self, weight: f32, remaining: &mut [f32]) {
        let Some(buffers) = self.buffers.as_deref_mut() else {
            return;
        };
        for (w, left) in buffers.joint_weights.iter_mut().zip(remaining) {
            let m = (weight * *w).clamp(0.0, 1.0);
            *w = m * *left;
            *left *= 1.0 - m;
        }
    }

    /// The bottom of the stack (the base, or the clip fading out): all that the layers above
    /// left, where it covers a slot.
    fn take_remaining(&mut self, remaining: &[f32]) {
        let Some(buffers) = self.buffers.as_deref_mut() else {
            return;
        };
        let covered = buffers.coverage.iter().zip(remaining);
        for (w, (&covered, &left)) in buffers.joint_weights.iter_mut().zip(covered) {
            *w = covered * left;
        }
    }

    /// The layer as the blend job takes it, once sampled (`None` before).
    fn blend_layer(&self, weight: f32) -> Option<BlendLayer<'_>> {
        let buffers = self.buffers.as_deref()?;
        Some(BlendLayer::new(&buffers.pose, weight).masked(&buffers.joint_weights))
    }
}

/// What a skeleton plays, on its clock entity (a required component of the clock, so binding
/// changes it in place): the rest pose, the base layer, the clip fading out and the layers
/// over them.
#[derive(Component, Clone, Debug, Default)]
pub(crate) struct PoseBinding {
    /// The rest of each slot's joint (identity for a slot no joint takes).
    pub(crate) rest: LocalPose,
    pub(crate) base: BoundLayer,
    /// The clip fading out during a crossfade.
    pub(crate) fading: Option<BoundLayer>,
    /// The [`PlayClip`]'s layers, in its order (`None` for a layer whose clip is not loaded).
    pub(crate) layers: Vec<Option<BoundLayer>>,
    /// What the binding was made from, so a changed `PlayClip` rebinds only when it differs.
    pub(crate) key: BindingKey,
    /// Per slot, the share of the joint the override layers stacked so far leave: a buffer
    /// of the sampling step.
    remaining: Vec<f32>,
}

/// What decides a [`PlayClip`] binding: the clips (base, fading, each layer's) and each
/// layer's mask joints. Weights are not part of it.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct BindingKey {
    pub(crate) clips: Vec<Option<AssetId<KeyframeClip>>>,
    pub(crate) masks: Vec<Option<Vec<(String, bool)>>>,
}

impl PoseBinding {
    /// Binds `base` (and no layers yet) over `rest` in place, and sizes `pose` to the rest's
    /// slots, counting the binding; [`mark_channels`](Self::mark_channels) follows once the
    /// layers are in.
    pub(crate) fn rebind(&mut self, pose: &mut SkeletonPose, rest: LocalPose, base: BoundLayer) {
        let bindings = pose.bindings.saturating_add(1);
        *pose = SkeletonPose {
            pose: rest.clone(),
            channels: vec![0; rest.len()],
            bindings,
        };
        *self = Self {
            remaining: vec![1.0; rest.len()],
            rest,
            base,
            fading: None,
            layers: Vec::new(),
            key: BindingKey::default(),
        };
    }

    /// Marks the slots whose translations and scales any bound layer animates, once the
    /// layers are in.
    pub(crate) fn mark_channels(&self, pose: &mut SkeletonPose) {
        let layers = std::iter::once(&self.base)
            .chain(self.fading.as_ref())
            .chain(self.layers.iter().flatten());
        for layer in layers {
            for slot in layer.channel_slots(false) {
                pose.channels[slot] |= TRANSLATED;
            }
            for slot in layer.channel_slots(true) {
                pose.channels[slot] |= SCALED;
            }
        }
    }

    /// The time of the base tracks' last key.
    pub(crate) fn duration(&self) -> f32 {
        self.base.duration()
    }
}

/// What sampling reads and writes on a clock entity.
pub(crate) type Sampling = (
    &'static AnimationClock,
    Option<(&'static PlayClip, &'static ClipBlend)>,
    &'static mut PoseBinding,
    &'static mut SkeletonPose,
);

/// Samples every bound skeleton at its clocks' times into its [`SkeletonPose`]: each playing
/// layer sampled into its own buffer, then blended by [`pose::blend`] (override layers
/// normalised over the joints they cover, the crossfade as two of them, additive layers on
/// top, the rest pose where nothing covers a joint). A skeleton playing only its base at full
/// weight samples straight into its pose. Skeletons are independent, so this runs in
/// parallel on Bevy's task pool, one skeleton at a time per thread. Skeletons the
/// `GlobalTransform` pass computes are left to it, unless they have [`EditsPose`].
pub(crate) fn sample_skeletons(
    _: OnMainThread,
    mut skeletons: Query<(Sampling, Option<&mut SkeletonGlobals>, Has<EditsPose>)>,
    pass: PassRuns,
) {
    let pass = pass.runs();
    skeletons.par_iter_mut().for_each(
        |((clock, player, mut binding, mut pose), globals, edits)| {
            // Where the pass computes this skeleton, it samples it too, just before writing
            // it (see `crate::global`), unless something edits the pose in between.
            if let Some(mut globals) = globals.filter(|g| pass && !edits && g.can_defer()) {
                globals.deferred = true;
                return;
            }
            sample_skeleton(clock, player, &mut binding, &mut pose);
        },
    );
}

/// Samples one skeleton's layers at its clocks' times into its pose, blended.
pub(crate) fn sample_skeleton(
    clock: &AnimationClock,
    player: Option<(&PlayClip, &ClipBlend)>,
    binding: &mut PoseBinding,
    pose: &mut SkeletonPose,
) {
    let layers = player.map_or(&[][..], |(play, _)| play.layers.as_slice());
    let fade = player.and_then(|(_, blend)| blend.crossfade_weight().zip(blend.fading_time()));
    let layered = layers.iter().any(|l| l.weight > 0.0);
    if fade.is_none() && !layered {
        // The base alone, at full weight: straight into the pose, no blend; the
        // slots only other layers animate are at rest.
        let base = &mut binding.base;
        let _ = pose::sample(&base.set, clock.time, &mut base.context, &mut pose.pose);
        for slot in base.set.len()..binding.rest.len() {
            if let Some(rest) = binding.rest.joint(slot) {
                pose.pose.set_joint(slot, rest);
            }
        }
        return;
    }
    // Override layers stack from the top: each takes its weight's share of a joint
    // from everything under it; the base and the clip fading out share what is left
    // by the crossfade's weights. The blend job then normalises over the layers that
    // cover each joint, with the rest pose where none does.
    binding.remaining.fill(1.0);
    let rest = &binding.rest;
    for (layer, bound) in layers.iter().zip(binding.layers.iter_mut()).rev() {
        let Some(bound) = bound.as_mut().filter(|_| layer.weight > 0.0) else {
            continue;
        };
        bound.sample(layer.time(clock), rest);
        bound.weigh(layer.mask.as_ref());
        if layer.mode == BlendMode::Override {
            bound.stack(layer.weight, &mut binding.remaining);
        }
    }
    binding.base.sample(clock.time, rest);
    binding.base.take_remaining(&binding.remaining);
    if let (Some((_, time)), Some(fading)) = (fade, binding.fading.as_mut()) {
        fading.sample(time, rest);
        fading.take_remaining(&binding.remaining);
    }
    let base_weight = fade.map_or(1.0, |(w, _)| w);
    let Some(base) = binding.base.blend_layer(base_weight) else {
        return;
    };
    let mut overrides = [base; MAX_LAYERS];
    let mut additives = overrides;
    let (mut n_over, mut n_add) = (1, 0);
    let fading = fade.zip(binding.fading.as_ref());
    if let Some(layer) = fading.and_then(|((w, _), f)| f.blend_layer(1.0 - w)) {
        overrides[n_over] = layer;
        n_over += 1;
    }
    for (layer, bound) in layers.iter().zip(&binding.layers) {
        let Some(bound) = bound.as_ref().filter(|_| layer.weight > 0.0) else {
            continue;
        };
        let (slots, count, weight) = match layer.mode {
            // Stacked already: its share is in its joint weights.
            BlendMode::Override => (&mut overrides, &mut n_over, 1.0),
            BlendMode::Additive => (&mut additives, &mut n_add, layer.weight),
        };
        if let (true, Some(blended)) = (*count < MAX_LAYERS, bound.blend_layer(weight)) {
            slots[*count] = blended;
            *count += 1;
        }
    }
    let _ = pose::blend(
        &overrides[..n_over],
        &additives[..n_add],
        &binding.rest,
        REST_THRESHOLD,
        &mut pose.pose,
    );
}

/// Copies each joint's slot of its skeleton's pose into its `Transform`: the rotation, and
/// the translation and scale where a bound track animates them. Joints are independent, so
/// this runs in parallel.
pub(crate) fn write_transforms(
    _: OnMainThread,
    poses: Query<&SkeletonPose, With<AnimationClock>>,
    mut joints: Query<(&PoseSlot, &mut Transform), Without<SkeletonComputed>>,
) {
    joints.par_iter_mut().for_each(|(slot, mut transform)| {
        if let Ok(pose) = poses.get(slot.skeleton) {
            pose.write(*slot, &mut transform);
        }
    });
}

/// Points each of `joints` at its slot of `skeleton`'s pose (`Some(index)`), or unbinds it
/// (`None`): how both kinds of binding reach the joints.
pub(crate) fn assign_slots(
    slots: &mut Query<&mut PoseSlot>,
    skeleton: Entity,
    pose: &SkeletonPose,
    joints: impl IntoIterator<Item = (Entity, Option<usize>)>,
) {
    for (joint, slot) in joints {
        let wanted = slot
            .and_then(|i| Some((u32::try_from(i).ok()?, *pose.channels.get(i)?)))
            .map_or(PoseSlot::UNBOUND, |(index, channels)| PoseSlot {
                skeleton,
                index,
                channels,
            });
        if let Ok(mut current) = slots.get_mut(joint) {
            current.set_if_neq(wanted);
        }
    }
}

/// The clocks whose joints' [`KeyframeTrack`]s were inserted, replaced or removed since the
/// last binding. `KeyframeTrack` is immutable, so these observers see every change.
#[derive(Resource, Default)]
pub(crate) struct ChangedTracks(EntityHashSet);

impl ChangedTracks {
    /// Marks the clock of `joint` (if it has one) for rebinding.
    fn mark(&mut self, joint: Entity, joints: &Query<&AnimatedBy>) {
        if let Ok(clock) = joints.get(joint) {
            self.0.insert(clock.0);
        }
    }
}

/// A joint's track was inserted or replaced: its clock rebinds.
pub(crate) fn on_track_inserted(
    event: On<Insert, KeyframeTrack>,
    joints: Query<&AnimatedBy>,
    mut changed: ResMut<ChangedTracks>,
) {
    changed.mark(event.entity, &joints);
}

/// A joint's track is being removed (or the joint despawned): its clock rebinds.
pub(crate) fn on_track_removed(
    event: On<Remove, KeyframeTrack>,
    joints: Query<&AnimatedBy>,
    mut changed: ResMut<ChangedTracks>,
) {
    changed.mark(event.entity, &joints);
}

/// Clocks whose joints play their own tracks.
type ClocksWithoutClip = (With<AnimationClock>, Without<PlayClip>);

/// What binding joints' own tracks reads and writes on a clock entity.
type BindingJointTracks = (
    Entity,
    Option<Ref<'static, AnimatedJoints>>,
    &'static mut PoseBinding,
    &'static mut SkeletonPose,
);

/// Binds the joints' own [`KeyframeTrack`]s on skeletons that play no clip, when the tracks
/// or the joints change, packing them into a [`TrackSet`] (shared with every skeleton whose
/// joints play the same tracks in the same order).
pub(crate) fn bind_joint_tracks(
    _: OnMainThread,
    mut changed: ResMut<ChangedTracks>,
    mut packed: ResMut<PackedTrackSets>,
    mut clocks: Query<BindingJointTracks, ClocksWithoutClip>,
    mut removed_players: RemovedComponents<PlayClip>,
    tracks: Query<(&KeyframeTrack, &JointRest)>,
    mut slots: Query<&mut PoseSlot>,
) {
    let mut changed = std::mem::take(&mut changed.0);
    changed.extend(removed_players.read());
    let mut pruned = false;
    for (clock, joints, mut binding, mut pose) in &mut clocks {
        let joints_changed = joints.as_ref().is_some_and(|j| j.is_changed());
        if !(joints_changed || changed.contains(&clock)) {
            continue;
        }
        if !pruned {
            packed.prune();
            pruned = true;
        }
        let joints: &[Entity] = joints.as_ref().map_or(&[], |j| j.collection());
        // Joints with a track take the next slot, in order; the others are unbound.
        let mut sources: Vec<KeyframeTrack> = Vec::new();
        let mut rest = Vec::new();
        let mut joint_slots = Vec::with_capacity(joints.len());
        for &joint in joints {
            let slot = tracks.get(joint).ok().map(|(track, joint_rest)| {
                sources.push(track.clone());
                rest.push(joint_rest.joint_transform());
                sources.len() - 1
            });
            joint_slots.push((joint, slot));
        }
        let rest = LocalPose::from_joints(rest);
        let base = BoundLayer::base(packed.get_or_pack(sources));
        binding.rebind(&mut pose, rest, base);
        binding.mark_channels(&mut pose);
        assign_slots(&mut slots, clock, &pose, joint_slots);
    }
}

/// The track sets packed from joints' own tracks, found again by the identity of the
/// `Arc`'d tracks they were packed from: skeletons whose joints share the same tracks (a
/// crowd built in code) share one set, as skeletons playing one clip do.
#[derive(Resource, Default)]
pub(crate) struct PackedTrackSets(HashMap<Vec<[usize; 3]>, PackedFrom>);

/// A packed set and the tracks it came from, held so that their addresses, the key, cannot
/// be reused by other tracks while the entry lives.
struct PackedFrom {
    _sources: Vec<KeyframeTrack>,
    set: Weak<TrackSet>,
}

impl PackedTrackSets {
    /// The shared set packed from `sources` in order, packing it if no skeleton holds one.
    fn get_or_pack(&mut self, sources: Vec<KeyframeTrack>) -> Arc<TrackSet> {
        let address = |track: &Option<Arc<quat_anim::Vec3Track>>| {
            track.as_ref().map_or(0, |t| Arc::as_ptr(t) as usize)
        };
        let key: Vec<[usize; 3]> = sources
            .iter()
            .map(|t| {
                [
                    Arc::as_ptr(&t.rotation) as usize,
                    address(&t.translation),
                    address(&t.scale),
                ]
            })
            .collect();
        if let Some(set) = self.0.get(&key).and_then(|entry| entry.set.upgrade()) {
            return set;
        }
        let set = Arc::new(TrackSet::new(
            sources.iter().map(KeyframeTrack::joint_tracks),
        ));
        let entry = PackedFrom {
            _sources: sources,
            set: Arc::downgrade(&set),
        };
        self.0.insert(key, entry);
        set
    }

    /// Forgets the sets no skeleton plays any more (and lets their tracks go).
    fn prune(&mut self) {
        self.0.retain(|_, entry| entry.set.strong_count() > 0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use quat_anim::{Interpolation, Quat as Q, RotationTrack, Vec3 as V};

    fn track(degrees: f32) -> KeyframeTrack {
        let end = Q::from_axis_angle(V::Z, degrees.to_radians());
        let rotation =
            RotationTrack::new(vec![0.0, 1.0], vec![Q::IDENTITY, end], Interpolation::Slerp);
        KeyframeTrack::new(rotation.unwrap())
    }

    #[test]
    fn skeletons_sharing_tracks_share_one_packed_set_and_others_do_not() {
        let (arm, leg) = (track(30.0), track(60.0));
        let mut sets = PackedTrackSets::default();
        let a = sets.get_or_pack(vec![arm.clone(), leg.clone()]);
        let b = sets.get_or_pack(vec![arm.clone(), leg.clone()]);
        assert!(
            Arc::ptr_eq(&a, &b),
            "the same Arc'd tracks in the same order"
        );
        // Equal keys in other allocations, or another order, are other sets.
        let copied = sets.get_or_pack(vec![track(30.0), leg.clone()]);
        let swapped = sets.get_or_pack(vec![leg.clone(), arm.clone()]);
        assert!(!Arc::ptr_eq(&a, &copied) && !Arc::ptr_eq(&a, &swapped));
        assert_eq!(sets.0.len(), 3);
        // Once no skeleton holds a set, pruning forgets it.
        drop((copied, swapped));
        sets.prune();
        assert_eq!(sets.0.len(), 1);
        drop((a, b));
        sets.prune();
        assert!(sets.0.is_empty());
    }
}
