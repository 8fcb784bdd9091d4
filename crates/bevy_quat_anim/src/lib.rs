//! A Bevy plugin that animates hierarchical skeletons from quaternion keyframes.
//!
//! Put a [`Joint`] on every bone entity (the hierarchy is Bevy's `ChildOf`/`Children`), an
//! [`AnimationClock`] on the skeleton's root, and either a [`KeyframeTrack`] on each joint or
//! a [`PlayClip`] on the root that binds a [`KeyframeClip`]'s tracks by joint name. Each frame
//! the plugin advances the clocks, samples each skeleton's tracks (packed into one
//! [`TrackSet`](quat_anim::TrackSet) per clip) at its clock's time through [`quat_anim`]
//! (re-exported here) into its [`SkeletonPose`], and writes the joints' `Transform`s and,
//! with `TransformPlugin`, their `GlobalTransform`s and those of everything under them, one
//! flat pass per skeleton that Bevy's propagation then leaves alone ([`propagation`]).
//!
//! Locomotion: a [`PlayBlendSpace`] plays a [`BlendSpace`] (clips at parameter values, in
//! step by sync markers) as layers under a [`PlayClip`]'s own, kept in its [`ClipBlend`] ([`play::blend_space`]); a clip's root motion
//! is taken from its hips track ([`KeyframeClip::with_root_motion_from`]) and each frame's
//! move, blended over the layers, is reported in [`RootMotionDelta`] and applied to the root.
//!
//! Behaviour as data: a [`PlayStateMachine`] runs [`AnimationStateMachine`]s
//! (`*.states.ron`: parameters, states playing clips, blend spaces or nested machines,
//! transitions with conditions, exit times and interruption rules; [`play::state_machine`])
//! as layers the same way, a base and masked layers over it, triggering [`StateEntered`],
//! [`StateExited`] and [`TransitionStarted`] on the root.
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
//!
//! # The map: steps, folders, types
//!
//! Each step of a frame ([`QuatAnimSystems`], in `PostUpdate`, chained, before Bevy's
//! propagation) has its folder, which registers its own types and systems:
//!
//! ```text
//! step               folder            main types
//! ─────────────────  ────────────────  ──────────────────────────────────────────────────
//! (data)             skeleton/ clip/   Joint, AnimationClock, SkeletonDesc / KeyframeClip,
//!                                      KeyframeTrack, MarkerCrossed
//! (what users ask)   play/             PlayClip, ClipLayer, LayerMask, PlayBlendSpace,
//!                                      PlayStateMachine, ClipBlend, RootMotionDelta
//! Bind               bind/             clips and joints' tracks → the pose's slots
//! AdvanceTime        advance/          clocks, crossfades, root motion, markers
//!   drivers first    play/blend_space  layer weights and speeds
//!                    play/state_machine
//! Sample             pose/             SkeletonPose, PoseSlot, EditsPose
//! Ik                 ik/               TwoBoneIkChains, LookAt, FootPlacement
//! WriteTransforms    pose/, propagation/  Transforms; the flat GlobalTransform pass
//! Retarget           retarget          RetargetFrom
//! (before Bind)      import/           glTF (GltfAnimated), BVH
//! (after)            debug/            AnimationPanel, BoneGizmos, ClipEditor (editor)
//! ```
//!
//! Imports only go down that list. A new driver goes in [`play`] (as the blend space and
//! the state machine do), in the drivers' set, and writes plugin-owned state; a new job goes in [`quat_anim`] (a function
//! over slices, no allocation); a new importer in [`import`]. The repository's
//! `docs/ARCHITECTURE.md` says more.
#![warn(missing_docs)]

// The areas, in the order the data flows and imports go: each imports only from those above
// it (and `schedule`, a leaf). See docs/ARCHITECTURE.md.
mod advance;
mod bind;
pub mod clip;
mod curves;
pub mod debug;
pub mod ik;
pub mod import;
pub mod play;
mod plugin;
pub mod pose;
pub mod propagation;
pub mod retarget;
mod schedule;
pub mod skeleton;

pub use clip::{
    ClipFormatError, ClipMarker, ClipRootMotion, CurveTarget, KeyframeClip, KeyframeTrack,
    MarkerCrossed, MarkerEvent, MarkerEventApp, MarkerEvents, RootMotionError, RootMotionErrorKind,
};
pub use curves::ClipCurves;
#[cfg(feature = "gizmos")]
pub use debug::BoneGizmos;
pub use play::{
    AnimationStateMachine, BlendMode, BlendSpace, ClipBlend, ClipLayer, LayerMask, MachineLayer,
    MaskEntry, OneShot, OneShotEnded, PlayBlendSpace, PlayClip, PlayStateMachine, RootMotionDelta,
    StateEntered, StateExited, TransitionMode, TransitionStarted, weights_from_shares,
};
pub use plugin::QuatAnimPlugin;
pub use pose::{EditsPose, PoseSlot, SkeletonPose};
pub use quat_anim;
/// The RON crate, whose `Value` a marker's payload is.
pub use ron;
pub use schedule::{QuatAnimSystems, SkeletonPropagation};
pub use skeleton::{
    AnimatedBy, AnimatedJoints, AnimationClock, Joint, JointDesc, JointRest, Repeat, SkeletonDesc,
    SkeletonError,
};

/// The types an app uses: `use bevy_quat_anim::prelude::*;`: every component, resource and
/// asset a user touches. (The `AnimatedBy` relationship stays out of it: `bevy_animation`
/// has a component of that name too.)
pub mod prelude {
    #[cfg(feature = "gizmos")]
    pub use crate::BoneGizmos;
    #[cfg(feature = "panel")]
    pub use crate::debug::panel::{AnimationPanel, AnimationPanelPlugin, PanelCharacter};
    pub use crate::ik::{
        FootPlacement, GroundHeight, IkTarget, Leg, LookAt, LookAtJoint, TwoBoneChain,
        TwoBoneIkChains,
    };
    #[cfg(feature = "gltf")]
    pub use crate::import::gltf::{GltfAnimated, GltfClips};
    pub use crate::retarget::RetargetFrom;
    pub use crate::{
        AnimatedJoints, AnimationClock, AnimationStateMachine, BlendMode, BlendSpace, ClipBlend,
        ClipCurves, ClipLayer, ClipMarker, CurveTarget, EditsPose, Joint, JointDesc, JointRest,
        KeyframeClip, KeyframeTrack, LayerMask, MachineLayer, MarkerCrossed, MarkerEvent,
        MarkerEventApp, MaskEntry, OneShot, OneShotEnded, PlayBlendSpace, PlayClip,
        PlayStateMachine, PoseSlot, QuatAnimPlugin, QuatAnimSystems, Repeat, RootMotionDelta,
        SkeletonDesc, SkeletonPose, SkeletonPropagation, StateEntered, StateExited, TransitionMode,
        TransitionStarted,
    };
}
