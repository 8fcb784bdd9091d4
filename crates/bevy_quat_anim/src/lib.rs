//! A Bevy plugin that animates hierarchical skeletons from quaternion keyframes.
//!
//! Put a [`Joint`] on every bone entity (the hierarchy is Bevy's `ChildOf`/`Children`), an
//! [`AnimationClock`] on the skeleton's root, and either a [`KeyframeTrack`] on each joint or
//! a [`PlayClip`] on the root that binds a [`KeyframeClip`]'s tracks by joint name. Each frame
//! the plugin advances the clocks, samples each skeleton's tracks (packed into one
//! [`TrackSet`](quat_anim::TrackSet) per clip) at its clock's time through [`quat_anim`]
//! (re-exported here) into its [`SkeletonPose`], and writes the joints' `Transform`s and,
//! with `TransformPlugin`, their `GlobalTransform`s and those of everything under them, one
//! flat pass per skeleton that Bevy's propagation then leaves alone ([`global`]).
//!
//! Locomotion: a [`PlayBlendSpace`] plays a [`BlendSpace`] (clips at parameter values, in
//! step by sync markers) as layers of a [`PlayClip`] ([`blend_space`]); a clip's root motion
//! is taken from its hips track ([`KeyframeClip::with_root_motion_from`]) and each frame's
//! move, blended over the layers, is reported in [`RootMotionDelta`] and applied to the root.
//!
//! ```
//! use bevy::prelude::*;
//! use bevy_quat_anim::prelude::*;
//! use bevy_quat_anim::quat_anim::{Interpolation, Quat as Q, RotationTrack, Vec3 as V};
//!
//! let swing = RotationTrack::new(
//!     vec![0.0, 0.5, 1.0],
//!     vec![Q::IDENTITY, Q::from_axis_angle(V::Z, 1.0), Q::IDENTITY],
//!     Interpolation::Slerp,
//! )
//! .unwrap();
//! let mut app = App::new();
//! app.add_plugins((MinimalPlugins, AssetPlugin::default(), TransformPlugin, QuatAnimPlugin));
//! app.world_mut().spawn((
//!     AnimationClock::default(),
//!     children![(Joint::new("arm"), KeyframeTrack::new(swing))],
//! ));
//! app.update();
//! ```
#![warn(missing_docs)]

pub mod blend_space;
pub mod bvh;
mod clip;
mod clip_format;
mod clock;
#[cfg(feature = "gizmos")]
mod gizmos;
pub mod global;
#[cfg(feature = "gltf")]
pub mod gltf;
pub mod ik;
mod joint;
mod loader;
mod markers;
#[cfg(feature = "panel")]
pub mod panel;
mod player;
mod plugin;
mod pose;
pub mod retarget;
mod skeleton;

pub use blend_space::{BlendSpace, BlendSpaceLoader, PlayBlendSpace};
pub use clip::{ClipMarker, ClipRootMotion, KeyframeClip, RootMotionError, RootMotionErrorKind};
pub use clip_format::ClipFormatError;
pub use clock::{AnimationClock, MAX_CROSSINGS_PER_FRAME, Repeat, Sweep};
#[cfg(feature = "gizmos")]
pub use gizmos::BoneGizmos;
pub use joint::{AnimatedBy, AnimatedJoints, Joint, KeyframeTrack};
pub use loader::{KeyframeClipLoader, RonAsset, RonAssetLoadError, RonLoader, SkeletonDescLoader};
pub use markers::MarkerCrossed;
pub use player::{
    BlendMode, ClipBlend, ClipLayer, LayerMask, MaskEntry, PlayClip, RootMotionDelta,
};
pub use plugin::{QuatAnimPlugin, QuatAnimSystems};
pub use pose::{EditsPose, JointRest, MAX_LAYERS, PoseSlot, SkeletonPose};
pub use quat_anim;
pub use skeleton::{JointDesc, SkeletonDesc, SkeletonError};

/// The types an app uses: `use bevy_quat_anim::prelude::*;`. (The `AnimatedBy` relationship
/// stays out of it: `bevy_animation` has a component of that name too.)
pub mod prelude {
    #[cfg(feature = "gizmos")]
    pub use crate::BoneGizmos;
    pub use crate::{
        AnimationClock, BlendMode, BlendSpace, ClipBlend, ClipLayer, EditsPose, Joint,
        KeyframeClip, KeyframeTrack, LayerMask, MarkerCrossed, PlayBlendSpace, PlayClip, PoseSlot,
        QuatAnimPlugin, QuatAnimSystems, Repeat, RootMotionDelta, SkeletonDesc, SkeletonPose,
    };
}
