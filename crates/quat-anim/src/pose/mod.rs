//! The runtime pose pipeline, in the shape of ozz-animation's: a skeleton's pose is plain
//! columns ([`LocalPose`]), and each step of a frame is a small job over slices with a
//! documented size contract that checks it first, returns a [`PoseError`] instead of
//! panicking, and never allocates:
//!
//! - [`sample`]: a [`TrackSet`](crate::TrackSet) at a time into a [`LocalPose`], searching
//!   from a [`SamplingContext`]'s cursors (the only per-instance state);
//! - [`blend`]: override layers (a pose, a weight, an optional per-joint mask) normalised over
//!   the layers that cover each joint, falling back to a rest pose, then additive layers on
//!   top as base · offset^w;
//! - [`blend_floats`]: the same rule float by float, for curves, morph weights and other
//!   animated floats ([`FloatTrack`](crate::FloatTrack) samples them);
//! - [`make_additive`]: a clip (a set) turned into offsets from a reference pose, offline, so
//!   any clip can be layered additively;
//! - [`local_to_model`]: model-space transforms from a local pose and a parents array;
//! - [`two_bone_ik`]: an analytic two-bone IK (hip, knee, ankle) writing local rotations back;
//! - [`aim_ik`]: a look-at over a chain (spine, neck, head), weighted and limited per joint;
//! - [`place_feet`]: legs' ankles moved to goals (positions and rotations) by two-bone IK in
//!   each leg's own plane;
//! - [`Inertialization`]: a transition that switches to the target at once and decays the
//!   difference along Bollo's quintic, so only the target is sampled.
//!
//! Sampling's slerps, blending (override and additive layers), local-to-model and the
//! inertialization's offsets run four joints per operation in structure-of-arrays form, as
//! ozz-animation's `SoaTransform` jobs do: four joints' rotations, translations and scales
//! read into four-lane columns (SSE on x86-64, lane by lane elsewhere), computed with each
//! step of the joint-by-joint formula in its order, and written back. So they give the same
//! bits as the joint-by-joint forms, which stay in [`scalar`] as the reference the
//! property tests hold them to (`tests/kernels.rs`; `benches/kernels.rs` times both).
//!
//! ```
//! use quat_anim::pose::{self, Affine3, BlendLayer, LocalPose, SamplingContext};
//! use quat_anim::{Interpolation, Quat, RotationTrack, TrackSet, Vec3};
//!
//! // Two joints, a hip and a knee, the knee bending from 0° to 90° over a second.
//! let still = RotationTrack::new(vec![0.0], vec![Quat::IDENTITY], Interpolation::Slerp)?;
//! let bend = Quat::from_axis_angle(Vec3::X, 90f32.to_radians());
//! let knee = RotationTrack::new(vec![0.0, 1.0], vec![Quat::IDENTITY, bend], Interpolation::Slerp)?;
//! let set = TrackSet::new([(&still, None), (&knee, None)]);
//!
//! // Per skeleton: a context and a pose, sized once; per frame: sample, blend, to model space.
//! let mut context = SamplingContext::new(&set);
//! let mut sampled = LocalPose::identity(2);
//! pose::sample(&set, 0.5, &mut context, &mut sampled)?;
//! let rest = LocalPose::identity(2);
//! let mut blended = LocalPose::identity(2);
//! let layers = [BlendLayer::new(&sampled, 1.0)];
//! pose::blend(&layers, &[], &rest, 0.1, &mut blended)?;
//! blended.translations_mut()[1] = Vec3::new(0.0, -0.45, 0.0); // the thigh's length
//! let mut model = [Affine3::IDENTITY; 2];
//! pose::local_to_model(&blended, &[None, Some(0)], &Affine3::IDENTITY, &mut model)?;
//! assert!((blended.rotations()[1].angle_between(bend) - 45f32.to_radians()).abs() < 1e-5);
//! assert!(model[1].translation.max_abs_diff(Vec3::new(0.0, -0.45, 0.0)) < 1e-6);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod additive;
mod blend;
mod error;
mod floats;
mod ik;
mod inertialize;
mod local_pose;
mod local_to_model;
pub(crate) mod sample;
pub mod scalar;

pub use additive::{first_frame, make_additive};
pub use blend::{BlendLayer, blend, blend_onto};
pub use error::PoseError;
pub(crate) use error::require;
pub use floats::{FloatLayer, blend_floats};
pub use ik::{
    AimIk, AimJoint, FootGoal, IkReport, LegJoints, MAX_AIM_CHAIN, MAX_LEGS, POLE_BLEND_SINE,
    TwoBoneIk, aim_ik, place_feet, two_bone_ik,
};
pub use inertialize::{Inertialization, Quintic};
pub use local_pose::{Affine3, JointTransform, LocalPose};
pub use local_to_model::local_to_model;
pub(crate) use sample::sealed;
pub use sample::{ClipSource, SamplingContext, SharedClip, sample, sample_tracks};

/// Which form of a job runs: the structure-of-arrays kernel (four joints per operation, the
/// jobs' own), or the joint-by-joint reference ([`scalar`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Kernel {
    /// Four joints per operation.
    Lanes,
    /// One joint at a time.
    Scalar,
}
