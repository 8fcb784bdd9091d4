//! The scratch a solve works in: the joints from a skeleton's root down to the tips it
//! moves, found in the skeleton's table of parents, with their local and world transforms;
//! and the solved rotations stored back into the pose.

use super::OnSkeleton;
use crate::pose::{SkeletonPose, SlotParent};
use crate::skeleton::joint_transform;
use bevy::prelude::*;
use quat_anim::pose::{self, Affine3, AimJoint, FootGoal, LegJoints, LocalPose};
use std::collections::HashSet;

/// The buffers the solver reuses frame after frame: the joints (slots) from the skeleton's
/// root down to a solve's tips, parents first, their local transforms, parents in the path
/// and world transforms.
#[derive(Default)]
pub(crate) struct IkScratch {
    /// The path's slots, each after its parent.
    pub(super) path: Vec<usize>,
    /// One tip's ancestry while it joins the path.
    above: Vec<usize>,
    pub(super) ankles: Vec<(Vec3, f32)>,
    /// Per leg of a foot placement, its weight this frame.
    pub(super) weights: Vec<f32>,
    pub(super) pose: LocalPose,
    pub(super) parents: Vec<Option<usize>>,
    pub(super) models: Vec<Affine3>,
    pub(super) aim: Vec<AimJoint>,
    pub(super) legs: Vec<LegJoints>,
    pub(super) goals: Vec<Option<FootGoal>>,
    /// The warnings given: each names its skeleton and chain, so each is given once per
    /// skeleton and chain (`warn_once!` would give it once for the whole app).
    warned: HashSet<String>,
}

impl IkScratch {
    /// Warns `message` unless it was given before.
    pub(super) fn warn(&mut self, message: String) {
        if !self.warned.contains(&message) {
            warn!("{message}");
            self.warned.insert(message);
        }
    }

    /// Empties the path, for [`reach`](Self::reach) to fill.
    pub(super) fn clear_path(&mut self) {
        self.path.clear();
        self.parents.clear();
    }

    /// Adds `tip` and the joints above it (those not in the path yet) to the path, parents
    /// first, from the skeleton's table. False, leaving the path as it was, when `tip` does
    /// not hang from the skeleton's root through its joints.
    pub(super) fn reach(&mut self, skeleton: &OnSkeleton, tip: usize) -> bool {
        self.above.clear();
        let mut at = tip;
        let joined = loop {
            if self.path.contains(&at) {
                break true;
            }
            self.above.push(at);
            match skeleton.bound.parent(at) {
                SlotParent::Root => break true,
                // A table made from a hierarchy has no cycle; the bound keeps a broken one
                // finite.
                SlotParent::Slot(parent) if self.above.len() < 256 => at = parent,
                SlotParent::Slot(_) | SlotParent::Outside => break false,
            }
        };
        if !joined {
            return false;
        }
        while let Some(slot) = self.above.pop() {
            let parent = match skeleton.bound.parent(slot) {
                SlotParent::Slot(parent) => self.index(parent),
                SlotParent::Root | SlotParent::Outside => None,
            };
            self.path.push(slot);
            self.parents.push(parent);
        }
        true
    }

    /// Whether the path's joint `joint` is below its joint `ancestor`.
    pub(super) fn below(&self, joint: usize, ancestor: usize) -> bool {
        let mut at = joint;
        while let Some(parent) = self.parents.get(at).copied().flatten() {
            if parent == ancestor {
                return true;
            }
            at = parent;
        }
        false
    }

    /// Where `slot` is in the path.
    pub(super) fn index(&self, slot: usize) -> Option<usize> {
        self.path.iter().position(|&p| p == slot)
    }

    /// Loads the path's local transforms (each joint's slot of `pose` where it has pose data,
    /// else, and for the channels no track animates, its `Transform`) and world transforms.
    pub(super) fn load(&mut self, skeleton: &OnSkeleton, pose: &SkeletonPose) {
        let n = self.path.len();
        self.pose.resize(n);
        for (i, &slot) in self.path.iter().enumerate() {
            let joint = skeleton.bound.joints()[slot];
            let local = skeleton
                .joints
                .get(joint)
                .map_or(Transform::IDENTITY, |(_, t)| Transform {
                    rotation: pose.rotation(slot).unwrap_or(t.rotation),
                    translation: pose.translation(slot).unwrap_or(t.translation),
                    scale: pose.scale(slot).unwrap_or(t.scale),
                });
            self.pose.set_joint(i, joint_transform(&local));
        }
        self.models.resize(n, Affine3::IDENTITY);
        self.place(skeleton);
    }

    /// The path's world transforms, from its local ones, again.
    pub(super) fn place(&mut self, skeleton: &OnSkeleton) {
        let placed = pose::local_to_model(
            &self.pose,
            &self.parents,
            &affine_of(&skeleton.root_world),
            &mut self.models,
        );
        debug_assert!(
            placed.is_ok(),
            "the path is parent-first and sized: {placed:?}"
        );
    }

    /// Writes the solved rotations of the path's joints `solved` into their slots of `pose`
    /// (a joint without pose data keeps its `Transform`).
    pub(super) fn store(&self, solved: impl IntoIterator<Item = usize>, pose: &mut SkeletonPose) {
        for i in solved {
            let slot = self.path[i];
            if slot < pose.len() {
                pose.set_rotation(slot, self.pose.rotations()[i].into());
            }
        }
    }
}

/// A Bevy world transform as the pose jobs' affine.
pub(super) fn affine_of(world: &GlobalTransform) -> Affine3 {
    let world = world.affine();
    Affine3 {
        linear: quat_anim::Mat3::from_cols(
            world.matrix3.x_axis.into(),
            world.matrix3.y_axis.into(),
            world.matrix3.z_axis.into(),
        ),
        translation: world.translation.into(),
    }
}
