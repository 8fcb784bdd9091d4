//! Bodies for skeletons in the examples: a capsule along each bone, a sphere at each joint.

use bevy::prelude::*;
use bevy_quat_anim::{JointDesc, SkeletonDesc};

/// The offsets of `joint`'s children in `desc` (its bones).
#[must_use]
pub fn bones(desc: &SkeletonDesc, joint: &JointDesc) -> Vec<Vec3> {
    desc.joints
        .iter()
        .filter(|j| j.parent.as_deref() == Some(joint.name.as_str()))
        .map(|j| Vec3::new(j.offset.0, j.offset.1, j.offset.2))
        .collect()
}

/// A capsule of `radius` along a bone from the joint's origin to `offset`, as a mesh and the
/// transform that places it in the joint's frame; `None` for a bone too short to see.
pub fn bone_capsule(
    meshes: &mut Assets<Mesh>,
    offset: Vec3,
    radius: f32,
) -> Option<(Handle<Mesh>, Transform)> {
    let length = offset.length();
    if length < 1e-3 {
        return None;
    }
    let rotation = Quat::from_rotation_arc(Vec3::Y, offset / length);
    let capsule = meshes.add(Capsule3d::new(radius, (length - radius).max(0.001)));
    Some((
        capsule,
        Transform::from_translation(offset / 2.0).with_rotation(rotation),
    ))
}
