//! The Sample and WriteTransforms steps for a skeleton's own pose: sample its bound layers at
//! its clocks' times into its [`SkeletonPose`], blending overrides, the crossfade and additive
//! layers, then write each joint's slot into its `Transform`.
//!
//! Playback data is split as ozz-animation splits it: the keys are a
//! [`TrackSet`](quat_anim::TrackSet) shared by every skeleton that plays them; a skeleton owns
//! only its cursors and its pose, in contiguous arrays on its clock entity, so sampling a
//! skeleton touches nothing else.

mod binding;
mod layer;
mod sample;
mod skeleton_pose;
mod write;

pub(crate) use binding::{BindingKey, BoundSkeleton, PoseBinding, SlotParent};
pub(crate) use layer::BoundLayer;
pub use layer::MAX_LAYERS;
pub(crate) use sample::{PassSampling, Sampling, sample_pending};
pub(crate) use skeleton_pose::assign_slots;
pub use skeleton_pose::{EditsPose, PoseSlot, SkeletonPose};
pub use write::SkeletonComputed;

use crate::schedule::QuatAnimSystems;
use crate::skeleton::{AnimationClock, Joint};
use bevy::prelude::*;

/// Registers the pose's components, makes every clock carry a pose and every joint a slot,
/// and adds the Sample and WriteTransforms (for Bevy-propagated skeletons) systems.
pub(crate) fn build(app: &mut App) {
    app.register_type::<EditsPose>()
        .register_required_components::<AnimationClock, SkeletonPose>()
        .register_required_components::<AnimationClock, PoseBinding>()
        .register_required_components::<AnimationClock, PassSampling>()
        .register_required_components::<Joint, PoseSlot>()
        .add_systems(
            PostUpdate,
            (
                sample::sample_skeletons.in_set(QuatAnimSystems::Sample),
                write::write_transforms.in_set(QuatAnimSystems::WriteTransforms),
            ),
        );
}
