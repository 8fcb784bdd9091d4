//! A joint's rest: the transform it was spawned with, what uncovered joints blend to.

use bevy::ecs::lifecycle::HookContext;
use bevy::ecs::world::DeferredWorld;
use bevy::prelude::*;
use quat_anim::pose::JointTransform;

/// A joint's rest transform: what it was spawned with, captured when its [`Joint`](crate::Joint) is
/// added. A joint that no playing layer covers (a masked-out joint, or one only the
/// fading-out clip of a crossfade moves) blends to it.
#[derive(Component, Clone, Copy, Debug, Default, PartialEq, Reflect)]
#[reflect(Component, Debug, Clone)]
pub struct JointRest(pub Transform);

impl JointRest {
    /// The rest as the pose jobs take it.
    pub(crate) fn joint_transform(&self) -> JointTransform {
        joint_transform(&self.0)
    }
}

/// A Bevy `Transform` as the pose jobs of [`quat_anim::pose`] take it: the one conversion
/// of the plugin, each way.
pub(crate) fn joint_transform(transform: &Transform) -> JointTransform {
    JointTransform {
        rotation: transform.rotation.into(),
        translation: transform.translation.into(),
        scale: transform.scale.into(),
    }
}

/// A pose job's joint transform as a Bevy `Transform`.
pub(crate) fn bevy_transform(joint: JointTransform) -> Transform {
    Transform {
        translation: joint.translation.into(),
        rotation: joint.rotation.into(),
        scale: joint.scale.into(),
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
