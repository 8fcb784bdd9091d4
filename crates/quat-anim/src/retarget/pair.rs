//! Two humanoid skeletons matched for retargeting: what every step reads, the errors of
//! matching them, and the scratch a frame works in.

use super::humanoid::BoneRole;
use crate::math::{Quat, Vec3};
use crate::pose::{Affine3, LegJoints, LocalPose, PoseError, local_to_model};
use std::fmt;

/// Which of the two skeletons an error is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    /// The skeleton the motion comes from.
    Source,
    /// The skeleton it is played on.
    Target,
}

impl fmt::Display for Side {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Source => "source",
            Self::Target => "target",
        })
    }
}

/// Why two skeletons cannot be retargeted.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum RetargetError {
    /// A role retargeting needs (the hips, each leg's thigh, shin and foot, and one of the
    /// spine, chest, neck or head) that no joint of the skeleton plays.
    #[error(
        "the {side} skeleton has no joint playing {role:?} (its map names none, or a joint it does not have)"
    )]
    MissingRole {
        /// Which skeleton.
        side: Side,
        /// The role.
        role: BoneRole,
    },
    /// A skeleton whose names, parents and rest differ in length, or whose parents do not
    /// come before their children.
    #[error("the {side} skeleton: {error}")]
    Skeleton {
        /// Which skeleton.
        side: Side,
        /// What is wrong with it.
        error: PoseError,
    },
    /// A skeleton whose legs have no length, or whose hips hang from a singular transform.
    #[error("the {side} skeleton: {what}")]
    Degenerate {
        /// Which skeleton.
        side: Side,
        /// What is degenerate.
        what: &'static str,
    },
}

/// How one target joint follows its source: Qₜ = (Qₛ·`source_rest_inverse`)·`aligned_rest`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Drive {
    pub(super) source: usize,
    /// Qₛ₀⁻¹, the source joint's rest model rotation inverted.
    pub(super) source_rest_inverse: Quat,
    /// A·Qₜ₀, the target joint's rest model rotation aligned to the source's.
    pub(super) aligned_rest: Quat,
}

/// One target leg: its joints, the source's ankle, and where its sole touches the ground.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Leg {
    /// The target's thigh, shin and foot (ankle).
    pub(super) joints: LegJoints,
    pub(super) source_foot: usize,
    /// The ground points under the ankle and under the toes at rest, in the foot's frame.
    pub(super) sole: [Vec3; 2],
}

/// Two humanoid skeletons matched for retargeting, built once ([`Retarget::new`]) and then
/// shared by every frame and instance: immutable, each call's state in a
/// [`RetargetScratch`] (and, live, a [`LiveFeet`](super::LiveFeet)).
#[derive(Clone, Debug, PartialEq)]
pub struct Retarget {
    pub(super) source_names: Vec<String>,
    pub(super) target_names: Vec<String>,
    pub(super) source_parents: Vec<Option<usize>>,
    pub(super) source_rest: LocalPose,
    pub(super) target_parents: Vec<Option<usize>>,
    pub(super) target_rest: LocalPose,
    /// Per target joint, how it follows its source (`None`: it keeps its rest).
    pub(super) drives: Vec<Option<Drive>>,
    pub(super) source_hips: usize,
    pub(super) target_hips: usize,
    /// The model transform of the target hips' parent, inverted: places the hips.
    pub(super) hips_parent_inverse: Affine3,
    /// Target leg length over source leg length.
    pub(super) scale: f32,
    /// The source's hips above its ankles, legs hanging straight.
    pub(super) source_hang: f32,
    /// The source's ankles above the ground when it stands.
    pub(super) source_ankle: f32,
    /// The target's hips above the ground when it stands.
    pub(super) target_standing: f32,
    pub(super) legs: [Leg; 2],
}

/// What one retargeted frame works in, sized by [`Retarget::scratch`]: the source's and the
/// target's model transforms and the target's model rotations. Reused frame after frame, so
/// a frame allocates nothing.
#[derive(Clone, Debug, Default)]
pub struct RetargetScratch {
    pub(super) source_model: Vec<Affine3>,
    pub(super) target_model: Vec<Affine3>,
    pub(super) target_rotations: Vec<Quat>,
}

impl Retarget {
    /// The scratch one retargeted frame needs, sized for these skeletons.
    #[must_use]
    pub fn scratch(&self) -> RetargetScratch {
        RetargetScratch {
            source_model: vec![Affine3::IDENTITY; self.source_parents.len()],
            target_model: vec![Affine3::IDENTITY; self.target_parents.len()],
            target_rotations: vec![Quat::IDENTITY; self.target_parents.len()],
        }
    }

    /// The source skeleton's joint names, in its order: what a source pose holds.
    #[must_use]
    pub fn source_names(&self) -> &[String] {
        &self.source_names
    }

    /// The target skeleton's joint names, in its order: what a target pose holds.
    #[must_use]
    pub fn target_names(&self) -> &[String] {
        &self.target_names
    }

    /// The source's rest pose: what a source pose holds where its motion leaves a joint.
    #[must_use]
    pub fn source_rest(&self) -> &LocalPose {
        &self.source_rest
    }

    /// The target's rest pose: what a retargeted pose starts from.
    #[must_use]
    pub fn target_rest(&self) -> &LocalPose {
        &self.target_rest
    }

    /// The ratio the hips' translation is scaled by: the target's legs' length over the
    /// source's (hip to knee plus knee to ankle, both legs, at rest).
    #[must_use]
    pub fn scale(&self) -> f32 {
        self.scale
    }

    /// The same retarget for a source whose ankles stand `height` above the ground (in its
    /// model units). By default that is their height at rest, which is right for a skeleton
    /// that stands on y = 0 at rest (a glTF character, the walking actor) and wrong for one
    /// whose root rests at the origin (a BVH take): give such a source the lowest height its
    /// ankles reach in the take ([`lowest_source_ankle`](Self::lowest_source_ankle)).
    #[must_use]
    pub fn with_source_ankle_height(mut self, height: f32) -> Self {
        if height.is_finite() {
            self.source_ankle = height;
        }
        self
    }

    /// The source's ankles' standing height above the ground, as the hips are placed by.
    #[must_use]
    pub fn source_ankle_height(&self) -> f32 {
        self.source_ankle
    }

    /// The lowest either source ankle gets over `poses` (source poses): the standing height
    /// of a take's ankles, for [`with_source_ankle_height`](Self::with_source_ankle_height).
    /// `None` for no poses, or poses of the wrong size.
    #[must_use]
    pub fn lowest_source_ankle(&self, poses: &[LocalPose]) -> Option<f32> {
        let mut model = vec![Affine3::IDENTITY; self.source_parents.len()];
        let mut lowest = None::<f32>;
        for pose in poses {
            local_to_model(pose, &self.source_parents, &Affine3::IDENTITY, &mut model).ok()?;
            for leg in &self.legs {
                let y = model[leg.source_foot].translation.y;
                lowest = Some(lowest.map_or(y, |l| l.min(y)));
            }
        }
        lowest
    }

    /// The target joints a retargeted pose changes, in order: the mapped ones (rotation) and
    /// the hips (also translation). The others hold their rest.
    pub fn driven_joints(&self) -> impl Iterator<Item = usize> + '_ {
        (0..self.drives.len()).filter(|&j| self.drives[j].is_some() || j == self.target_hips)
    }

    /// The target joint whose translation a retargeted pose moves: the hips.
    #[must_use]
    pub fn target_hips(&self) -> usize {
        self.target_hips
    }
}
