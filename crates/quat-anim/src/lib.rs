//! Quaternions for animating a digital actor: exact math, rotations, interpolation, and the
//! engine-agnostic keyframe tracks that a player samples as time advances.
//!
//! A quaternion h = w + xi + yj + zk is, equivalently, a vector `[w, x, y, z]` in R⁴ or a
//! scalar-vector pair (w, v). Unit quaternions are rotations: θ about the unit axis v̂ is
//! (cos θ/2, v̂ sin θ/2). Against 3x3 orthogonal matrices they need 4 numbers instead of 9,
//! their product costs 16 multiplications instead of 27, a drifted one is repaired by one
//! normalisation where a matrix needs Gram–Schmidt, and above all they interpolate: a
//! skeleton's pose between two keyframes is a slerp per joint.
//!
//! ```
//! use quat_anim::{Interpolation, Quat, RotationTrack, Vec3};
//!
//! let quarter_turn = Quat::from_axis_angle(Vec3::Z, 90f32.to_radians());
//! assert!(quarter_turn.rotate_vector(Vec3::X).max_abs_diff(Vec3::Y) < 1e-6);
//!
//! let track = RotationTrack::new(
//!     vec![0.0, 1.0],
//!     vec![Quat::IDENTITY, quarter_turn],
//!     Interpolation::Slerp,
//! )?;
//! let halfway = track.sample(0.5);
//! assert!((halfway.angle_between(Quat::IDENTITY) - 45f32.to_radians()).abs() < 1e-6);
//! # Ok::<(), quat_anim::TrackError>(())
//! ```
//!
//! Every type exists in `f32` ([`Quat`], [`Vec3`], [`Mat3`]) and `f64` ([`DQuat`], [`DVec3`],
//! [`DMat3`]) from one generic implementation, so the two never drift apart.
//!
//! Features: `glam` (conversions to and from glam's types), `serde`.
#![warn(missing_docs)]

// Imports only go down this list: math, then tracks, then the pose jobs and what builds on
// them (see docs/ARCHITECTURE.md at the repository's root).
pub mod blend_space;
pub mod bvh;
pub mod compress;
mod math;
pub mod motion_matching;
pub mod pose;
pub mod retarget;
pub mod root_motion;
pub mod skeleton;
pub mod state_machine;
pub mod track;

/// Humanoid roles and maps, the language retargeting matches skeletons in.
pub use retarget::humanoid;
mod features;

pub use math::{
    DMat3, DQuat, DVec3, EulerOrder, Mat3, Matrix3, Quat, Quaternion, Real, Vec3, Vector3,
};
pub use skeleton::Skeleton;
pub use track::{
    FloatTrack, Interpolation, JointTracks, RotationTrack, TrackCursor, TrackError, TrackSet,
    Vec3Interpolation, Vec3Track,
};
