//! What a skeleton plays, bound to its pose's slots: the rest, the base layer, the clip fading
//! out and the layers over them.

use super::layer::BoundLayer;
use super::skeleton_pose::{SCALED, SkeletonPose, TRANSLATED};
use crate::clip::KeyframeClip;
use bevy::ecs::entity::EntityHashMap;
use bevy::prelude::*;
use quat_anim::pose::LocalPose;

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
    /// The [`PlayClip`](crate::PlayClip)'s layers, in its order (`None` for a layer whose clip is not loaded).
    pub(crate) layers: Vec<Option<BoundLayer>>,
    /// What the binding was made from, so a changed `PlayClip` rebinds only when it differs.
    pub(crate) key: BindingKey,
    /// The skeleton the slots belong to: each slot's joint and its parent's slot.
    pub(crate) skeleton: BoundSkeleton,
    /// Per slot, the share of the joint the override layers stacked so far leave: a buffer
    /// of the sampling step.
    pub(super) remaining: Vec<f32>,
    /// An inertialization under way ([`TransitionMode::Inertialize`](crate::TransitionMode)),
    /// made at its first sampled frame.
    pub(super) inertia: Option<Box<super::sample::Inertia>>,
    /// The inertialization a switch interrupted, carried into the next one's start.
    pub(super) interrupted: Option<Box<super::sample::Interrupted>>,
    /// The inertialization of a switch of the drivers' layers under way: kept across
    /// rebindings, its offsets following their joints.
    pub(super) switch: Option<super::sample::SwitchInertia>,
    /// The slots the playing layers cover this frame, where several play and only those are
    /// blended: a buffer of the sampling step, with a mark per slot for gathering it.
    pub(super) blended: (Vec<u32>, Vec<bool>),
}

/// What decides a [`PlayClip`](crate::PlayClip) binding: the clips (base, fading, each layer's) and each
/// layer's mask joints. Weights are not part of it.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct BindingKey {
    pub(crate) clips: Vec<Option<AssetId<KeyframeClip>>>,
    pub(crate) masks: Vec<Option<Vec<(String, bool)>>>,
    /// The drivers' layers' revision ([`ClipBlend`](crate::ClipBlend)'s) bound.
    pub(crate) driven_revision: u32,
}

impl PoseBinding {
    /// Binds `base` (and no layers yet) over `rest` in place, and sizes `pose` to the rest's
    /// slots, counting the binding; [`mark_channels`](Self::mark_channels) follows once the
    /// layers are in.
    pub(crate) fn rebind(
        &mut self,
        pose: &mut SkeletonPose,
        rest: LocalPose,
        base: BoundLayer,
        skeleton: BoundSkeleton,
    ) {
        let bindings = pose.bindings.saturating_add(1);
        let switch = self
            .switch
            .take()
            .map(|s| s.rebound(rest.len(), skeleton.joints()));
        *pose = SkeletonPose {
            pose: rest.clone(),
            channels: vec![0; rest.len()],
            bindings,
            rest_kept: true,
        };
        *self = Self {
            remaining: vec![1.0; rest.len()],
            rest,
            base,
            fading: None,
            layers: Vec::new(),
            key: BindingKey::default(),
            skeleton,
            inertia: None,
            interrupted: None,
            switch,
            blended: (Vec::new(), Vec::new()),
        };
    }

    /// Takes the inertialization under way, `since` clip seconds into it, with each slot's
    /// joint, to carry across a rebinding ([`carry_inertia`](Self::carry_inertia)).
    pub(crate) fn take_inertia(&mut self, since: f32) -> Option<super::sample::Carried> {
        let inertia = self.inertia.take()?;
        Some(super::sample::Carried {
            inertia,
            joints: self.skeleton.joints().to_vec(),
            since,
        })
    }

    /// Gives the binding the interrupted inertialization `carried`, its slots matched to this
    /// binding's by joint: the next inertialization starts from its output.
    pub(crate) fn carry_inertia(&mut self, carried: super::sample::Carried) {
        self.interrupted = Some(Box::new(super::sample::Interrupted::new(
            carried,
            self.skeleton.joints(),
        )));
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

/// A skeleton as its pose's slots see it, made at binding (ozz-animation's `joint_parents`):
/// each slot's joint and the slot of that joint's parent. The pose's slots come first, in
/// their order; after them, one slot per joint nothing animates (no pose data: such a joint's
/// local transform is its `Transform`), so every joint has a slot and every joint's parent
/// joint is found in the table. IK chains, layer masks' "and below" and anything else that
/// follows the hierarchy read it instead of walking `ChildOf` every frame.
#[derive(Clone, Debug, Default)]
pub(crate) struct BoundSkeleton {
    /// Per slot, its joint (`Entity::PLACEHOLDER` for a clip's track no joint takes).
    joints: Vec<Entity>,
    /// Per slot, its parent's slot, or [`HANGS_FROM_ROOT`], or [`OUTSIDE`].
    parents: Vec<u32>,
}

/// A slot's parent in a [`BoundSkeleton`]: the skeleton's root itself (the clock's entity).
pub(crate) const HANGS_FROM_ROOT: u32 = u32::MAX;
/// A slot's parent in a [`BoundSkeleton`]: another entity, not a joint of this skeleton (a
/// glTF scene's node, a nested skeleton), or none.
pub(crate) const OUTSIDE: u32 = u32::MAX - 1;

impl BoundSkeleton {
    /// The table of `root`'s skeleton: `slots` are its joints, each with its pose slot
    /// (`None`: nothing animates it) out of `pose_slots`; `parent_of` is a joint's parent.
    /// Where joints share a slot (two joints of one name), the first is the slot's joint.
    pub(crate) fn new(
        root: Entity,
        slots: &[(Entity, Option<usize>)],
        pose_slots: usize,
        parent_of: impl Fn(Entity) -> Option<Entity>,
    ) -> Self {
        let mut joints = vec![Entity::PLACEHOLDER; pose_slots];
        let mut slot_of: EntityHashMap<u32> = EntityHashMap::default();
        for &(entity, slot) in slots {
            let slot = match slot {
                Some(slot) if slot < pose_slots => {
                    if joints[slot] == Entity::PLACEHOLDER {
                        joints[slot] = entity;
                    }
                    slot
                }
                _ => {
                    joints.push(entity);
                    joints.len() - 1
                }
            };
            slot_of.insert(entity, u32::try_from(slot).unwrap_or(OUTSIDE));
        }
        let parents = joints
            .iter()
            .map(|&joint| match parent_of(joint) {
                Some(parent) if parent == root => HANGS_FROM_ROOT,
                Some(parent) => slot_of.get(&parent).copied().unwrap_or(OUTSIDE),
                None => OUTSIDE,
            })
            .collect();
        Self { joints, parents }
    }

    /// The joint of each slot, the pose's slots first (`Entity::PLACEHOLDER` for a slot no
    /// joint takes).
    pub(crate) fn joints(&self) -> &[Entity] {
        &self.joints
    }

    /// Where `slot`'s joint hangs.
    pub(crate) fn parent(&self, slot: usize) -> SlotParent {
        match self.parents.get(slot).copied() {
            Some(HANGS_FROM_ROOT) => SlotParent::Root,
            Some(OUTSIDE) | None => SlotParent::Outside,
            Some(parent) => SlotParent::Slot(parent as usize),
        }
    }

    /// `slot` and its ancestors' slots, nearest first, up to the one hanging from the root or
    /// outside the skeleton.
    pub(crate) fn ancestry(&self, slot: usize) -> impl Iterator<Item = usize> + '_ {
        // A table made from a hierarchy has no cycle; the bound keeps a broken one finite.
        std::iter::successors(Some(slot), |&at| match self.parent(at) {
            SlotParent::Slot(parent) => Some(parent),
            SlotParent::Root | SlotParent::Outside => None,
        })
        .take(self.joints.len())
    }
}

/// Where a slot's joint hangs in its [`BoundSkeleton`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum SlotParent {
    /// From the skeleton's root (the clock's entity).
    Root,
    /// From the joint of this slot.
    Slot(usize),
    /// From an entity that is not one of the skeleton's joints, or from nothing.
    Outside,
}
