//! The per-skeleton work of a frame: sample the skeleton's packed tracks at its clock's time
//! into its pose, blending the crossfade and the additive layer, then write each joint's slot
//! of the pose into its `Transform`.
//!
//! Playback data is split as ozz-animation splits it: the keys are a [`TrackSet`] shared by
//! every skeleton that plays them; a skeleton owns only its cursors and its pose, in
//! contiguous arrays on its clock entity, so sampling a skeleton touches nothing else.

use crate::{AnimatedBy, AnimatedJoints, AnimationClock, ClipBlend, KeyframeTrack, PlayClip};
use bevy::ecs::entity::EntityHashSet;
use bevy::prelude::*;
use quat_anim::{Quat as Rotation, TrackCursor, TrackSet, Vec3 as Translation};
use std::collections::HashMap;
use std::sync::{Arc, Weak};

/// A skeleton's local pose this frame, one slot per animated joint, on the entity with its
/// [`AnimationClock`]: what the Sample step computed and the WriteTransforms step copies into
/// the joints' `Transform`s. Read it (or change it, for IK) between the two steps; a joint's
/// slot is its [`PoseSlot`].
#[derive(Component, Clone, Debug, Default, PartialEq)]
pub struct SkeletonPose {
    rotations: Vec<Rotation>,
    translations: Vec<Option<Translation>>,
    bindings: u32,
}

impl SkeletonPose {
    /// The number of slots.
    #[must_use]
    pub fn len(&self) -> usize {
        self.rotations.len()
    }

    /// Whether the pose has no slots (nothing bound yet).
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.rotations.is_empty()
    }

    /// The local rotation of slot `slot`, if there is one.
    #[must_use]
    pub fn rotation(&self, slot: usize) -> Option<Quat> {
        self.rotations.get(slot).map(|&q| q.into())
    }

    /// The local translation of slot `slot`, if its joint's track moves it.
    #[must_use]
    pub fn translation(&self, slot: usize) -> Option<Vec3> {
        self.translations
            .get(slot)
            .copied()
            .flatten()
            .map(Into::into)
    }

    /// Replaces the rotation of slot `slot` (no effect past the end).
    pub fn set_rotation(&mut self, slot: usize, rotation: Quat) {
        if let Some(q) = self.rotations.get_mut(slot) {
            *q = rotation.into();
        }
    }

    /// Replaces the translation of slot `slot` (no effect past the end).
    pub fn set_translation(&mut self, slot: usize, translation: Option<Vec3>) {
        if let Some(t) = self.translations.get_mut(slot) {
            *t = translation.map(Into::into);
        }
    }

    /// How many times the skeleton has been bound: it grows when what decides a binding
    /// changes (a clip loads or is replaced, joints join or leave, another clip is played),
    /// never for weights, speeds, times or pause.
    #[must_use]
    pub fn bindings(&self) -> u32 {
        self.bindings
    }

    /// Slots for `len` tracks, at the identity until sampled.
    fn resized(len: usize) -> Self {
        Self {
            rotations: vec![Rotation::IDENTITY; len],
            translations: vec![None; len],
            bindings: 0,
        }
    }
}

/// Which slot of which skeleton's [`SkeletonPose`] a joint takes its pose from: a required
/// component of [`Joint`](crate::Joint), kept by the plugin when clips or tracks are bound
/// (in place, so binding never moves a joint between archetypes). An unbound joint is not
/// animated.
#[derive(Component, Clone, Copy, Debug, PartialEq, Eq)]
pub struct PoseSlot {
    skeleton: Entity,
    index: u32,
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

/// One packed set of tracks as one skeleton plays it: the shared keys and this skeleton's
/// cursors. For a layer over the base (a fading clip, an additive clip), also where each of
/// its tracks lands in the pose and a buffer to sample it into.
#[derive(Clone, Debug, Default)]
pub(crate) struct BoundTracks {
    set: Arc<TrackSet>,
    cursors: Vec<[TrackCursor; 2]>,
    /// Per track of a layer, the pose slot it blends into (`None`: no joint of that name).
    slots: Vec<Option<u32>>,
    rotations: Vec<Rotation>,
    translations: Vec<Option<Translation>>,
}

impl BoundTracks {
    /// The base tracks of a pose: track `i` writes slot `i`.
    pub(crate) fn base(set: Arc<TrackSet>) -> Self {
        Self::layer(set, Vec::new())
    }

    /// A layer whose track `i` blends into `slots[i]`.
    pub(crate) fn layer(set: Arc<TrackSet>, slots: Vec<Option<u32>>) -> Self {
        let len = set.len();
        // The base samples straight into the pose: only a layer needs buffers of its own.
        let buffered = if slots.is_empty() { 0 } else { len };
        Self {
            cursors: vec![[TrackCursor::START; 2]; len],
            rotations: vec![Rotation::IDENTITY; buffered],
            translations: vec![None; buffered],
            slots,
            set,
        }
    }

    /// Samples a layer at `t` into its own buffer, then hands each track that has a slot to
    /// `blend(slot, rotation, translation)`.
    fn blend_into(&mut self, t: f32, mut blend: impl FnMut(usize, Rotation, Option<Translation>)) {
        self.set.sample(
            t,
            &mut self.cursors,
            &mut self.rotations,
            &mut self.translations,
        );
        for (track, slot) in self.slots.iter().enumerate() {
            if let Some(slot) = *slot {
                blend(
                    slot as usize,
                    self.rotations[track],
                    self.translations[track],
                );
            }
        }
    }
}

/// The clips a [`PlayClip`] binding was made from: its clip, the one fading out and the
/// additive one, so a changed `PlayClip` rebinds only when these change.
pub(crate) type BoundClips = [Option<AssetId<crate::KeyframeClip>>; 3];

/// What a skeleton plays, on its clock entity (a required component of the clock, so binding
/// changes it in place): the base tracks and the layers over them.
#[derive(Component, Clone, Debug, Default)]
pub(crate) struct PoseBinding {
    pub(crate) base: BoundTracks,
    /// The clip fading out during a crossfade.
    pub(crate) fading: Option<BoundTracks>,
    /// The additive layer.
    pub(crate) additive: Option<BoundTracks>,
    /// The clips this binding plays (none for joints' own tracks).
    pub(crate) clips: BoundClips,
}

impl PoseBinding {
    /// Binds `base` in place, without layers yet, and sizes `pose` to it, counting the
    /// binding.
    pub(crate) fn rebind(&mut self, pose: &mut SkeletonPose, base: BoundTracks) {
        let bindings = pose.bindings.saturating_add(1);
        *pose = SkeletonPose::resized(base.set.len());
        pose.bindings = bindings;
        *self = Self {
            base,
            fading: None,
            additive: None,
            clips: [None; 3],
        };
    }

    /// The time of the base tracks' last key.
    pub(crate) fn duration(&self) -> f32 {
        self.base.set.duration()
    }
}

/// Samples every bound skeleton at its clock's time into its [`SkeletonPose`]: the base
/// tracks straight into the pose, then the crossfade (old · slerp towards new by the weight)
/// and the additive layer (base · offset^weight). Skeletons are independent, so this runs in
/// parallel on Bevy's task pool, one skeleton at a time per thread.
pub(crate) fn sample_skeletons(
    mut skeletons: Query<(
        &AnimationClock,
        Option<&ClipBlend>,
        &mut PoseBinding,
        &mut SkeletonPose,
    )>,
) {
    skeletons
        .par_iter_mut()
        .for_each(|(clock, blend, mut binding, mut pose)| {
            let (binding, pose) = (&mut *binding, &mut *pose);
            let SkeletonPose {
                rotations,
                translations,
                ..
            } = pose;
            binding.base.set.sample(
                clock.time,
                &mut binding.base.cursors,
                rotations,
                translations,
            );
            let Some(blend) = blend else {
                return;
            };
            if let (Some(weight), Some(time), Some(fading)) = (
                blend.crossfade_weight(),
                blend.fading_time(),
                binding.fading.as_mut(),
            ) {
                fading.blend_into(time, |slot, old, old_translation| {
                    rotations[slot] = old.slerp(rotations[slot], weight);
                    if let (Some(old), Some(new)) = (old_translation, translations[slot]) {
                        translations[slot] = Some(old.lerp(new, weight));
                    }
                });
            }
            if let Some(additive) = binding.additive.as_mut() {
                let weight = blend.additive_weight();
                additive.blend_into(blend.additive_time(), |slot, offset, offset_translation| {
                    rotations[slot] *= Rotation::IDENTITY.slerp(offset, weight);
                    if let (Some(base), Some(offset)) = (translations[slot], offset_translation) {
                        translations[slot] = Some(base + offset * weight);
                    }
                });
            }
        });
}

/// Copies each joint's slot of its skeleton's pose into its `Transform`. Joints are
/// independent, so this runs in parallel.
pub(crate) fn write_transforms(
    poses: Query<&SkeletonPose, With<AnimationClock>>,
    mut joints: Query<(&PoseSlot, &mut Transform)>,
) {
    joints.par_iter_mut().for_each(|(slot, mut transform)| {
        let Ok(pose) = poses.get(slot.skeleton) else {
            return;
        };
        let Some(&rotation) = pose.rotations.get(slot.index()) else {
            return;
        };
        transform.rotation = rotation.into();
        if let Some(Some(translation)) = pose.translations.get(slot.index()) {
            transform.translation = (*translation).into();
        }
    });
}

/// Points each of `joints` at its slot of `skeleton`'s pose (`Some(index)`), or unbinds it
/// (`None`): how both kinds of binding reach the joints.
pub(crate) fn assign_slots(
    slots: &mut Query<&mut PoseSlot>,
    skeleton: Entity,
    joints: impl IntoIterator<Item = (Entity, Option<usize>)>,
) {
    for (joint, slot) in joints {
        let wanted = slot
            .and_then(|i| u32::try_from(i).ok())
            .map_or(PoseSlot::UNBOUND, |index| PoseSlot { skeleton, index });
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
    mut changed: ResMut<ChangedTracks>,
    mut packed: ResMut<PackedTrackSets>,
    mut clocks: Query<BindingJointTracks, ClocksWithoutClip>,
    mut removed_players: RemovedComponents<PlayClip>,
    tracks: Query<&KeyframeTrack>,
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
        let mut joint_slots = Vec::with_capacity(joints.len());
        for &joint in joints {
            let slot = tracks.get(joint).ok().map(|track| {
                sources.push(track.clone());
                sources.len() - 1
            });
            joint_slots.push((joint, slot));
        }
        binding.rebind(&mut pose, BoundTracks::base(packed.get_or_pack(sources)));
        assign_slots(&mut slots, clock, joint_slots);
    }
}

/// The track sets packed from joints' own tracks, found again by the identity of the
/// `Arc`'d tracks they were packed from: skeletons whose joints share the same tracks (a
/// crowd built in code) share one set, as skeletons playing one clip do.
#[derive(Resource, Default)]
pub(crate) struct PackedTrackSets(HashMap<Vec<[usize; 2]>, PackedFrom>);

/// A packed set and the tracks it came from, held so that their addresses, the key, cannot
/// be reused by other tracks while the entry lives.
struct PackedFrom {
    _sources: Vec<KeyframeTrack>,
    set: Weak<TrackSet>,
}

impl PackedTrackSets {
    /// The shared set packed from `sources` in order, packing it if no skeleton holds one.
    fn get_or_pack(&mut self, sources: Vec<KeyframeTrack>) -> Arc<TrackSet> {
        let key: Vec<[usize; 2]> = sources
            .iter()
            .map(|t| {
                let translation = t
                    .translation
                    .as_ref()
                    .map_or(0, |tr| Arc::as_ptr(tr) as usize);
                [Arc::as_ptr(&t.rotation) as usize, translation]
            })
            .collect();
        if let Some(set) = self.0.get(&key).and_then(|entry| entry.set.upgrade()) {
            return set;
        }
        let set = Arc::new(TrackSet::new(
            sources
                .iter()
                .map(|track| (&*track.rotation, track.translation.as_deref())),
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
