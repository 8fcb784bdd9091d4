//! A skeleton's pose, on its clock's entity, and each joint's slot in it.

use bevy::prelude::*;
use quat_anim::pose::LocalPose;

/// A skeleton's local pose this frame, one slot per animated joint, on the entity with its
/// [`AnimationClock`](crate::AnimationClock): what the Sample step computed (every layer sampled and blended) and
/// the WriteTransforms step copies into the joints' `Transform`s; a joint's slot is its
/// [`PoseSlot`]. To read or change it between the two steps (as IK does), give the skeleton
/// [`EditsPose`]: skeletons without it are sampled as part of the WriteTransforms step,
/// each just before its joints are written.
#[derive(Component, Clone, Debug, Default, PartialEq)]
pub struct SkeletonPose {
    pub(super) pose: LocalPose,
    /// Per slot, which channels besides the rotation a bound track animates
    /// ([`TRANSLATED`], [`SCALED`]); the others of the joint's `Transform` are left alone.
    /// One byte per slot, so writing a joint touches only what it needs.
    pub(super) channels: Vec<u8>,
    pub(super) bindings: u32,
    /// Whether every translation and scale the base clip has no track for holds the rest:
    /// true once bound (the pose starts at the rest) and after a frame of the base alone,
    /// false after anything else wrote them (a blend, an inertialization's offsets, an
    /// edit). Sampling the base straight into the pose leaves those channels as they are,
    /// so they are put back at the rest first unless this holds.
    pub(super) rest_kept: bool,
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
            self.rest_kept = false;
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
pub(super) const TRANSLATED: u8 = 1;
/// A [`SkeletonPose`] slot's bit: a bound track scales the joint.
pub(super) const SCALED: u8 = 2;

/// Marks a skeleton (the entity with its [`AnimationClock`](crate::AnimationClock)) whose [`SkeletonPose`] systems
/// read or change between [`QuatAnimSystems::Sample`](crate::QuatAnimSystems::Sample) and
/// [`QuatAnimSystems::WriteTransforms`](crate::QuatAnimSystems::WriteTransforms): it is
/// sampled in the Sample step. A skeleton without it whose `GlobalTransform`s the plugin
/// computes ([`crate::propagation`]) is sampled in the WriteTransforms step instead, right before
/// its joints are written, while its pose is still in the cache: at 10 000 skeletons that is
/// most of a memory-bound frame's difference. The IK components require it.
#[derive(Component, Clone, Copy, Debug, Default, PartialEq, Eq, Reflect)]
#[reflect(Component, Debug, Default, Clone)]
pub struct EditsPose;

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
