//! Retargeting: motion made on one humanoid skeleton played on another, whatever its
//! proportions, rest pose (A-pose or T-pose) or joints' local axes.
//!
//! Both skeletons are read in their model space, +Y up with the ground at y = 0 and each
//! standing on it at rest; their joints are matched by [`BoneRole`](humanoid::BoneRole) through a
//! [`HumanoidMap`](humanoid::HumanoidMap). A frame is retargeted in three steps:
//!
//! 1. [`Retarget::transfer`]: each mapped joint takes its source's model-space rotation away
//!    from rest, Dₛ = Qₛ·Qₛ₀⁻¹, onto the target's rest aligned to the source's:
//!    Qₜ = Dₛ·A·Qₜ₀, so a bone points where its source points whatever either skeleton's
//!    rest and axes are. Unmapped target joints keep their rest; the hips are placed at the
//!    source's hips scaled by the ratio of the legs' lengths (heights about each skeleton's
//!    standing height, so standing on the ground maps to standing on it).
//! 2. [`Retarget::place_feet`]: each ankle moved to a goal (a locked foot) by
//!    [`two_bone_ik`](crate::pose::two_bone_ik) on the leg, the foot keeping its orientation,
//!    and lifted where its sole would go below the ground.
//! 3. Where the feet lock: offline, from the whole take's stances ([`Retarget::frames`]);
//!    live, frame by frame ([`Retarget::live`]).
//!
//! ```
//! use quat_anim::humanoid::HumanoidMap;
//! use quat_anim::pose::{JointTransform, LocalPose};
//! use quat_anim::retarget::Retarget;
//! use quat_anim::skeleton::Skeleton;
//! use quat_anim::{Quat, Vec3};
//!
//! // A stick figure and one twice its size, both with the actor's joint names.
//! let figure = |size: f32| {
//!     let joints = [
//!         ("pelvis", None, (0.0, 0.9, 0.0)),
//!         ("chest", Some(0), (0.0, 0.3, 0.0)),
//!         ("neck", Some(1), (0.0, 0.2, 0.0)),
//!         ("l_thigh", Some(0), (0.1, -0.05, 0.0)),
//!         ("l_shin", Some(3), (0.0, -0.4, 0.0)),
//!         ("l_foot", Some(4), (0.0, -0.4, 0.0)),
//!         ("r_thigh", Some(0), (-0.1, -0.05, 0.0)),
//!         ("r_shin", Some(6), (0.0, -0.4, 0.0)),
//!         ("r_foot", Some(7), (0.0, -0.4, 0.0)),
//!     ];
//!     Skeleton {
//!         names: joints.iter().map(|j| j.0.to_owned()).collect(),
//!         parents: joints.iter().map(|j| j.1).collect(),
//!         rest: LocalPose::from_joints(joints.iter().map(|&(_, _, (x, y, z))| JointTransform {
//!             translation: Vec3::new(x, y, z) * size,
//!             ..JointTransform::IDENTITY
//!         })),
//!     }
//! };
//! let (small, big) = (figure(1.0), figure(2.0));
//! let (map, _) = HumanoidMap::auto(small.names.iter().map(String::as_str));
//! let retarget = Retarget::new(&small, &map, &big, &map)?;
//! let mut scratch = retarget.scratch();
//! let mut pose = small.rest.clone();
//! pose.rotations_mut()[4] = Quat::from_axis_angle(Vec3::X, 0.5); // bend the left knee
//! let mut out = big.rest.clone();
//! retarget.transfer(&pose, &mut scratch, &mut out)?;
//! assert!(out.rotations()[4].angle_between(pose.rotations()[4]) < 1e-5);
//! assert!((out.translations()[0].y - 1.8).abs() < 1e-5); // the hips scaled with the legs
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! The code follows those steps: [`Retarget::new`] matches the skeletons once (`build`),
//! [`Retarget::transfer`] moves one pose across (`transfer`), and the feet are placed and
//! locked in `feet`.

mod build;
mod feet;
pub mod humanoid;
mod mirror;
mod pair;
mod transfer;

pub use feet::{FootLock, LiveFeet, stances};
pub use mirror::Mirror;
pub use pair::{Retarget, RetargetError, RetargetScratch, Side};
