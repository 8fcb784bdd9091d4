//! Aim IK: a chain of joints turned, each its share, so an axis points at a target.

use super::chain::{IkReport, TINY, descends, unit_weight};
use crate::math::{Quat, Vec3};
use crate::pose::error::{PoseError, require};
use crate::pose::local_pose::{Affine3, LocalPose};

/// The most joints an [`AimIk`] chain may have: the job keeps each solved joint's pivot and
/// turn on the stack, so it never allocates.
pub const MAX_AIM_CHAIN: usize = 16;

/// One joint of an aim (look-at) chain.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AimJoint {
    /// The joint.
    pub joint: usize,
    /// Its axis, in its own local frame, that should point at the target (a head's face).
    pub forward: Vec3,
    /// Its axis, in its own local frame, kept as near the job's `up` as the aim allows.
    pub up: Vec3,
    /// How much of its turn to apply, 0 to 1: a spine takes a share, the head the rest.
    pub weight: f32,
}

/// An aim (look-at) over a chain of joints: the input of [`aim_ik`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AimIk<'a> {
    /// The chain, from its base (a spine) to its tip (the head); each joint a descendant of
    /// the one before.
    pub chain: &'a [AimJoint],
    /// What to look at, in model space.
    pub target: Vec3,
    /// The model-space direction the joints' `up` axes should stay near (the world's up, say);
    /// zero to leave the twist about the aim as the shortest turn makes it.
    pub up: Vec3,
    /// The most any joint turns from its input pose, radians (π for no limit).
    pub limit: f32,
}

/// Turns each joint of `job.chain`, base first, so that its `forward` axis points at
/// `job.target`, its `up` axis as near `job.up` as that allows, each turn limited to
/// `job.limit` and scaled by the joint's weight, and writes the joints' new local rotations
/// into `pose`. A joint's turn moves everything below it, the later joints of the chain
/// included, which then aim from where they are: a head with weight 1 at the end of the chain
/// looks straight at the target whatever the spine did.
///
/// Per joint, with model rotation Q and position p: the aim r_a is the shortest rotation from
/// Q·forward to target − p; the twist r_t turns r_a·Q·up about the aimed axis to the plane of
/// that axis and `up`; r = r_t·r_a is limited (r ← slerp(1, r, limit/θ) when its angle θ
/// exceeds the limit), weighted (r ← slerp(1, r, w)), and the local rotation becomes
/// L′ = L·Q⁻¹·r·Q.
///
/// Degenerate input gives a finite result: a non-finite target or `up` leaves the pose
/// unchanged (`solved: false`); a joint whose position is the target, or whose `forward` is
/// zero, is skipped; `up` along the aimed axis leaves the twist to the shortest turn.
/// `reachable` is false when a joint's turn was cut by the limit.
///
/// Contract: every joint is below `pose.len()` and `models.len()`, each a descendant of the one
/// before it, at most [`MAX_AIM_CHAIN`] of them; `models` are `pose`'s model transforms (stale
/// for the chain and below after the call). No allocation.
///
/// # Errors
/// [`PoseError::TooShort`] for short inputs or a joint past the pose's end (or a chain longer
/// than [`MAX_AIM_CHAIN`]), [`PoseError::NotAChain`] when a joint does not descend from the one
/// before; nothing is written.
// One pass down the chain, each joint its share of the turn: split, the pass would thread
// the same running state through every piece.
pub fn aim_ik(
    job: &AimIk<'_>,
    parents: &[Option<usize>],
    models: &[Affine3],
    pose: &mut LocalPose,
) -> Result<IkReport, PoseError> {
    const JOB: &str = "aim_ik";
    let joints = pose.len();
    require(JOB, "the parents", joints, parents.len())?;
    require(JOB, "the model transforms", joints, models.len())?;
    require(JOB, "the chain's room", job.chain.len(), MAX_AIM_CHAIN)?;
    for (i, link) in job.chain.iter().enumerate() {
        require(JOB, "the pose", link.joint + 1, joints)?;
        if let Some(before) = i.checked_sub(1).map(|b| job.chain[b].joint)
            && !descends(parents, link.joint, before)
        {
            return Err(PoseError::NotAChain {
                job: JOB,
                joint: link.joint,
                ancestor: before,
            });
        }
    }
    let mut report = IkReport {
        reachable: true,
        solved: false,
    };
    if !job.target.is_finite() || !job.up.is_finite() {
        return Ok(report);
    }
    // Each solved joint's pivot and turn, applied in order to the joints below it.
    let mut turns = [(Vec3::ZERO, Quat::IDENTITY); MAX_AIM_CHAIN];
    for (i, link) in job.chain.iter().enumerate() {
        let (mut at, mut model) = (
            models[link.joint].translation,
            models[link.joint].rotation(),
        );
        for &(pivot, turn) in &turns[..i] {
            at = pivot + turn.rotate_vector(at - pivot);
            model = turn * model;
        }
        let weight = unit_weight(link.weight);
        let forward = model.rotate_vector(link.forward);
        let to_target = job.target - at;
        let turn = match to_target.try_normalize() {
            Some(aim) if weight > 0.0 && forward.length() > TINY => {
                let aimed = Quat::from_rotation_arc(forward, aim);
                let turn = twist_towards(aimed * model, link.up, aim, job.up) * aimed;
                let angle = Quat::IDENTITY.angle_between(turn);
                let limit = job.limit.max(0.0);
                let turn = if angle > limit {
                    report.reachable = false;
                    Quat::IDENTITY.slerp(turn, limit / angle)
                } else {
                    turn
                };
                Quat::IDENTITY.slerp(turn, weight)
            }
            _ => Quat::IDENTITY,
        };
        turns[i] = (at, turn);
        if turn != Quat::IDENTITY {
            let local = &mut pose.rotations_mut()[link.joint];
            *local = (*local * model.conjugate() * turn * model).normalize();
            report.solved = true;
        }
    }
    Ok(report)
}

/// The turn about `aim` that brings the joint's `up` axis (local, under model rotation
/// `model`) into the half plane of `aim` and the reference `up`; the identity where either is
/// along `aim` (nothing to keep).
fn twist_towards(model: Quat, local_up: Vec3, aim: Vec3, up: Vec3) -> Quat {
    let flat = |v: Vec3| (v - aim * aim.dot(v)).try_normalize();
    let (Some(have), Some(want)) = (flat(model.rotate_vector(local_up)), flat(up)) else {
        return Quat::IDENTITY;
    };
    // Both are perpendicular to the aim: the turn between them is about it, by the signed
    // angle atan2((have × want)·aim, have·want), which stays right at a half turn.
    let angle = have.cross(want).dot(aim).atan2(have.dot(want));
    Quat::from_axis_angle(aim, angle)
}
