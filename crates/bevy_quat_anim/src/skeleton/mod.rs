//! Skeletons: joints ([`Joint`]) in Bevy's hierarchy, their rests, the clocks that drive them
//! ([`AnimationClock`], found for each joint as [`AnimatedBy`]), and skeleton descriptions
//! ([`SkeletonDesc`]) that spawn the hierarchy.

mod clock;
mod desc;
mod driven_by;
mod joint;
mod lookup;
mod rest;
mod spawn;

pub use clock::{AnimationClock, MAX_CROSSINGS_PER_FRAME, Repeat, Sweep};
pub use desc::{JointDesc, SkeletonDesc, SkeletonDescLoader, SkeletonError};
pub use driven_by::{AnimatedBy, AnimatedJoints};
pub use joint::Joint;
pub(crate) use lookup::joints_by_name;
pub use rest::JointRest;
pub(crate) use rest::{bevy_transform, joint_transform};
pub(crate) use spawn::spawn_joints;

use bevy::prelude::*;

/// Registers the skeleton's types, the skeleton asset and its loader, and the observers that
/// keep each joint pointed at its clock.
pub(crate) fn build(app: &mut App) {
    app.init_asset::<SkeletonDesc>()
        .init_asset_loader::<SkeletonDescLoader>()
        .register_type::<Joint>()
        .register_type::<JointRest>()
        .register_type::<AnimatedBy>()
        .register_type::<AnimatedJoints>()
        .register_type::<AnimationClock>()
        .register_type::<Repeat>()
        .register_type::<SkeletonDesc>()
        .register_type::<JointDesc>()
        .add_observer(driven_by::on_joint_or_parent_changed)
        .add_observer(driven_by::on_clock_added)
        .add_observer(driven_by::on_clock_removed);
}
