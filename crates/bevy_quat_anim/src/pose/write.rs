//! Writing each joint's slot of its skeleton's pose into its `Transform`, for the skeletons
//! whose `GlobalTransform`s Bevy computes (the others are written by
//! [`crate::propagation`]).

use super::skeleton_pose::{PoseSlot, SkeletonPose};
use crate::schedule::OnMainThread;
use crate::skeleton::AnimationClock;
use bevy::prelude::*;

/// Marks an entity whose `GlobalTransform` the plugin computes, with the skeleton (the
/// entity with the [`AnimationClock`]) that computes it: its `Transform` is written by
/// the pass of [`crate::propagation`], not here, and Bevy's propagation leaves it alone (see
/// there).
#[derive(Component, Clone, Copy, Debug, PartialEq, Eq, Reflect)]
#[reflect(Component, Debug, Clone)]
pub struct SkeletonComputed(pub Entity);

/// Copies each joint's slot of its skeleton's pose into its `Transform`: the rotation, and
/// the translation and scale where a bound track animates them. Joints are independent, so
/// this runs in parallel.
pub(crate) fn write_transforms(
    _: OnMainThread,
    poses: Query<&SkeletonPose, With<AnimationClock>>,
    mut joints: Query<(&PoseSlot, &mut Transform), Without<SkeletonComputed>>,
) {
    joints.par_iter_mut().for_each(|(slot, mut transform)| {
        if let Ok(pose) = poses.get(slot.skeleton()) {
            pose.write(*slot, &mut transform);
        }
    });
}
