//! Inverse kinematics jobs: a chain's local rotations changed so that its tip reaches a
//! target, computed from the model-space transforms that [`local_to_model`](super::local_to_model)
//! gives and written back into the [`LocalPose`].
//!
//! Three jobs: [`two_bone_ik`] (a hip, knee and ankle, analytically, with a pole),
//! [`aim_ik`] (a chain of joints turned so an axis points at a target, a neck and a head),
//! and [`place_feet`] (legs' ankles moved to goals by two-bone IK in each leg's own plane).

mod aim;
mod chain;
mod feet;
mod two_bone;

pub use aim::{AimIk, AimJoint, MAX_AIM_CHAIN, aim_ik};
pub use chain::IkReport;
pub use feet::{FootGoal, LegJoints, MAX_LEGS, place_feet};
pub use two_bone::{POLE_BLEND_SINE, TwoBoneIk, two_bone_ik};
