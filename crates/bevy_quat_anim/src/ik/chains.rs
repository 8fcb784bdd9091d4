//! Two-bone chains and the look-at, each solved on the skeleton's pose through the path
//! from its root to the chain's tip.

use super::path::IkScratch;
use super::{LookAt, OnSkeleton, TwoBoneChain};
use crate::pose::SkeletonPose;
use bevy::prelude::*;
use quat_anim::pose::{self, AimJoint};

/// Why a chain could not be solved on a skeleton.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
enum ChainError {
    /// The chain's tip is not one of the skeleton's joints.
    #[error("the tip is not below the skeleton's root")]
    TipNotBelowRoot,
    /// Its joints are not each below the one before, down from the root.
    #[error("not a chain below the skeleton's root")]
    NotAChain,
}

/// One [`TwoBoneChain`] solved on the skeleton's pose (its joints' slots `ends`: start,
/// mid, end); a chain that cannot be is skipped, with a warning once.
pub(super) fn solve_chain(
    scratch: &mut IkScratch,
    skeleton: &OnSkeleton,
    chain: &TwoBoneChain,
    ends: &[Option<usize>],
    pose: &mut SkeletonPose,
) {
    let root = skeleton.root;
    let names = [chain.start.as_str(), chain.mid.as_str(), chain.end.as_str()];
    let (&[Some(start), Some(mid), Some(end)], Some(target)) =
        (ends, skeleton.target(chain.target))
    else {
        scratch.warn(format!(
            "IK chain {names:?} on {root}: a joint or the target is missing; skipped"
        ));
        return;
    };
    match solve_two_bone(scratch, skeleton, [start, mid, end], target, chain, pose) {
        Ok(Some([start, mid])) => scratch.store([start, mid], pose),
        Ok(None) => {}
        Err(why) => scratch.warn(format!("IK chain {names:?} on {root}: {why}; skipped")),
    }
}

/// Loads the path to `slots[2]` and solves the chain `slots` (start, mid, tip) towards
/// `target` into the scratch pose, as `chain` asks. The start's and mid's indices in the
/// path when the pose changed (not yet stored), `Ok(None)` when the job left it as it was.
fn solve_two_bone(
    scratch: &mut IkScratch,
    skeleton: &OnSkeleton,
    slots: [usize; 3],
    target: Vec3,
    chain: &TwoBoneChain,
    pose: &SkeletonPose,
) -> Result<Option<[usize; 2]>, ChainError> {
    scratch.clear_path();
    if !scratch.reach(skeleton, slots[2]) {
        return Err(ChainError::TipNotBelowRoot);
    }
    let (Some(start), Some(mid)) = (scratch.index(slots[0]), scratch.index(slots[1])) else {
        return Err(ChainError::NotAChain);
    };
    scratch.load(skeleton, pose);
    let job = pose::TwoBoneIk {
        start,
        mid,
        end: scratch.path.len() - 1,
        target: target.into(),
        pole: chain.pole.into(),
        weight: chain.weight,
        soften: chain.soften,
    };
    let solved = pose::two_bone_ik(&job, &scratch.parents, &scratch.models, &mut scratch.pose)
        .is_ok_and(|r| r.solved);
    Ok(solved.then_some([start, mid]))
}

/// The [`LookAt`] solved on the skeleton's pose (its joints' slots `links`); a missing joint
/// skips it, with a warning once.
pub(super) fn look_at(
    scratch: &mut IkScratch,
    skeleton: &OnSkeleton,
    look: &LookAt,
    links: &[Option<usize>],
    pose: &mut SkeletonPose,
) {
    let root = skeleton.root;
    let Some(target) = skeleton.target(look.target) else {
        return;
    };
    let Some(Some(tip)) = links.last().filter(|_| links.iter().all(Option::is_some)) else {
        scratch.warn(format!("LookAt on {root}: a joint is missing; skipped"));
        return;
    };
    scratch.clear_path();
    if !scratch.reach(skeleton, *tip) {
        return;
    }
    scratch.load(skeleton, pose);
    scratch.aim.clear();
    for (link, slot) in look.joints.iter().zip(links.iter().flatten()) {
        let Some(joint) = scratch.index(*slot) else {
            break;
        };
        scratch.aim.push(AimJoint {
            joint,
            forward: link.forward.into(),
            up: link.up.into(),
            weight: link.weight * look.weight.clamp(0.0, 1.0),
        });
    }
    let job = pose::AimIk {
        chain: &scratch.aim,
        target: target.into(),
        up: look.up.into(),
        limit: look.limit,
    };
    if pose::aim_ik(&job, &scratch.parents, &scratch.models, &mut scratch.pose)
        .is_ok_and(|r| r.solved)
    {
        scratch.store(scratch.aim.iter().map(|a| a.joint), pose);
    }
}
