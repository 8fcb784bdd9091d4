//! Foot placement: each leg's ankle moved to a goal by two-bone IK bent in the leg's own
//! plane, then turned to a wanted model-space rotation. The one foot-placement job: the
//! plugin's `FootPlacement` (feet on uneven ground) and the retargeter's feet (locked or
//! kept above the ground) both run it, each choosing the goals.

use super::two_bone::{TwoBoneIk, two_bone_ik};
use crate::math::{Quat, Vec3};
use crate::pose::error::{PoseError, require};
use crate::pose::local_pose::{Affine3, LocalPose};
use crate::pose::local_to_model::local_to_model;

/// A leg's joints in a pose: the hip (thigh), the knee (shin) and the ankle (foot), each a
/// descendant of the one before.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LegJoints {
    /// The hip: the chain's first joint.
    pub hip: usize,
    /// The knee.
    pub knee: usize,
    /// The ankle: the joint placed.
    pub ankle: usize,
}

/// Where a foot should be, in model space: its ankle's position and rotation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FootGoal {
    /// The ankle's position.
    pub position: Vec3,
    /// The ankle's rotation (the foot's orientation).
    pub rotation: Quat,
}

/// Places each leg of `legs` that has a goal (`goals[i]` for `legs[i]`): its ankle moved to
/// the goal's position by [`two_bone_ik`] (full weight, no softening) with the pole
/// p = (k − h) − l̂ (l̂ · (k − h)), l̂ = (a − h)/|a − h| for hip h, knee k and ankle a where
/// the animation put them, so the knee bends in the leg's own plane and a goal where the
/// ankle already is changes nothing; then, on a fresh [`local_to_model`], the ankle's local
/// rotation set to P⁻¹·R, P its parent's model rotation (the root's where it has none) and R
/// the goal's rotation. A leg the IK leaves as it was (degenerate input) keeps its ankle
/// too. Returns, per leg, whether it was placed.
///
/// Contract: `legs` and `goals` are as long as each other and at most [`MAX_LEGS`]; the
/// legs' chains share no joint; `models` are `pose`'s model transforms under `root`. On
/// return they are those of the solved legs before their ankles turned (stale at the
/// ankles and below). No allocation.
///
/// # Errors
/// [`PoseError::TooShort`] for `models`, `goals` or a joint out of size, or more legs than
/// [`MAX_LEGS`] (nothing written); [`two_bone_ik`]'s errors for a leg (`parents` too short,
/// joints that do not descend), where the legs before it may have been written.
pub fn place_feet(
    legs: &[LegJoints],
    goals: &[Option<FootGoal>],
    parents: &[Option<usize>],
    root: &Affine3,
    models: &mut [Affine3],
    pose: &mut LocalPose,
) -> Result<[bool; MAX_LEGS], PoseError> {
    const JOB: &str = "place_feet";
    require(JOB, "the goals", legs.len(), goals.len())?;
    require(JOB, "the legs' room", legs.len(), MAX_LEGS)?;
    require(JOB, "the model transforms", pose.len(), models.len())?;
    for leg in legs {
        require(
            JOB,
            "the pose",
            leg.hip.max(leg.knee).max(leg.ankle) + 1,
            pose.len(),
        )?;
    }
    let mut placed = [false; MAX_LEGS];
    for (i, (leg, goal)) in legs.iter().zip(goals).enumerate() {
        let Some(goal) = goal else {
            continue;
        };
        let position = |joint: usize| models[joint].translation;
        let (hip, knee, ankle) = (position(leg.hip), position(leg.knee), position(leg.ankle));
        let line = (ankle - hip).try_normalize().unwrap_or(Vec3::ZERO);
        let job = TwoBoneIk {
            start: leg.hip,
            mid: leg.knee,
            end: leg.ankle,
            target: goal.position,
            pole: (knee - hip) - line * line.dot(knee - hip),
            weight: 1.0,
            soften: 1.0,
        };
        placed[i] = two_bone_ik(&job, parents, models, pose)?.solved;
    }
    if !placed.contains(&true) {
        return Ok(placed);
    }
    local_to_model(pose, parents, root, models)?;
    for ((leg, goal), _) in legs.iter().zip(goals).zip(placed).filter(|(_, p)| *p) {
        let Some(goal) = goal else {
            continue;
        };
        let parent = match parents[leg.ankle] {
            Some(parent) => models[parent].rotation(),
            None => root.rotation(),
        };
        pose.rotations_mut()[leg.ankle] = (parent.inverse() * goal.rotation).normalize();
    }
    Ok(placed)
}

/// The most legs [`place_feet`] places at once (a biped's two, a quadruped's four, room to
/// spare), so its report needs no allocation.
pub const MAX_LEGS: usize = 8;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pose::JointTransform;

    /// A leg standing straight down from the origin: hip, knee 0.5 below, ankle 0.5 below
    /// that, the knee bent slightly forward (+z) so the leg has a plane.
    fn leg() -> (LocalPose, Vec<Option<usize>>) {
        let joint = |t: Vec3| JointTransform {
            rotation: Quat::IDENTITY,
            translation: t,
            scale: Vec3::ONE,
        };
        let pose = LocalPose::from_joints(vec![
            joint(Vec3::ZERO),
            joint(Vec3::new(0.0, -0.5, 0.05)),
            joint(Vec3::new(0.0, -0.5, -0.05)),
        ]);
        (pose, vec![None, Some(0), Some(1)])
    }

    const LEG: LegJoints = LegJoints {
        hip: 0,
        knee: 1,
        ankle: 2,
    };

    fn models(pose: &LocalPose, parents: &[Option<usize>]) -> Vec<Affine3> {
        let mut models = vec![Affine3::IDENTITY; pose.len()];
        local_to_model(pose, parents, &Affine3::IDENTITY, &mut models).unwrap();
        models
    }

    #[test]
    fn the_ankle_reaches_its_goal_and_takes_its_rotation_with_the_knee_in_the_legs_plane() {
        let (mut pose, parents) = leg();
        let mut model = models(&pose, &parents);
        let turned = Quat::from_axis_angle(Vec3::X, 0.3);
        let goal = FootGoal {
            position: Vec3::new(0.0, -0.8, 0.0),
            rotation: turned,
        };
        let placed = place_feet(
            &[LEG],
            &[Some(goal)],
            &parents,
            &Affine3::IDENTITY,
            &mut model,
            &mut pose,
        )
        .unwrap();
        assert!(placed[0]);
        let after = models(&pose, &parents);
        assert!(after[2].translation.distance(goal.position) < 1e-5);
        assert!(after[2].rotation().angle_between(turned) < 1e-5);
        // Hip, knee and ankle stay in the x = 0 plane, the knee still forward.
        assert!(after[1].translation.x.abs() < 1e-6 && after[1].translation.z > 0.0);
    }

    #[test]
    fn a_goal_where_the_ankle_is_changes_nothing_and_no_goal_leaves_the_leg() {
        let (mut pose, parents) = leg();
        let before = pose.clone();
        let mut model = models(&pose, &parents);
        let here = FootGoal {
            position: model[2].translation,
            rotation: model[2].rotation(),
        };
        place_feet(
            &[LEG],
            &[Some(here)],
            &parents,
            &Affine3::IDENTITY,
            &mut model,
            &mut pose,
        )
        .unwrap();
        for (a, b) in pose.rotations().iter().zip(before.rotations()) {
            assert!(a.angle_between(*b) < 1e-4, "{a:?} against {b:?}");
        }
        let mut model = models(&before, &parents);
        let mut untouched = before.clone();
        let placed = place_feet(
            &[LEG],
            &[None],
            &parents,
            &Affine3::IDENTITY,
            &mut model,
            &mut untouched,
        )
        .unwrap();
        assert_eq!((placed[0], untouched), (false, before));
    }

    #[test]
    fn sizes_are_checked_before_anything_is_written() {
        let (mut pose, parents) = leg();
        let before = pose.clone();
        let mut model = models(&pose, &parents);
        let goal = FootGoal {
            position: Vec3::ZERO,
            rotation: Quat::IDENTITY,
        };
        let too_many = [LEG; MAX_LEGS + 1];
        let goals = [Some(goal); MAX_LEGS + 1];
        let job = place_feet(
            &too_many,
            &goals,
            &parents,
            &Affine3::IDENTITY,
            &mut model,
            &mut pose,
        );
        assert!(matches!(job, Err(PoseError::TooShort { .. })));
        let job = place_feet(
            &[LEG],
            &[],
            &parents,
            &Affine3::IDENTITY,
            &mut model,
            &mut pose,
        );
        assert!(matches!(job, Err(PoseError::TooShort { .. })));
        assert_eq!(pose, before);
    }
}
