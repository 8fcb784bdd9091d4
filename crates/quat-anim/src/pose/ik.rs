//! Inverse kinematics jobs: a chain's local rotations changed so that its tip reaches a
//! target, computed from the model-space transforms that [`local_to_model`](super::local_to_model)
//! gives and written back into the [`LocalPose`].

use super::{Affine3, LocalPose, PoseError, require};
use crate::{Quat, Vec3};

/// Below this sine of the angle between the pole and the direction to the target, the bend
/// plane turns smoothly from the pole's towards the chain's current bend, so that a target
/// crossing the pole's line swings the knee round continuously instead of flipping it.
/// Beyond it the middle joint lies exactly in the pole's plane. About 2.9°.
///
/// No rule can do better everywhere: a bend direction that is the pole's outside a circle
/// round its line must vanish somewhere inside (the field turns once round the circle, so it
/// has a zero inside, as the hairy ball theorem has it). This blend puts that one direction
/// 0.382 of this sine (1.1°) off the pole's line towards the chain's current bend; there
/// the bend is whatever rounding gives, and only a path through that very direction jumps.
pub const POLE_BLEND_SINE: f32 = 0.05;

/// Lengths below this (in the skeleton's units) count as zero: a bone that short, or a target
/// that close to the chain's root, has no direction of its own.
const TINY: f32 = 1e-6;

/// A two-bone chain and what it should reach: the input of [`two_bone_ik`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TwoBoneIk {
    /// The chain's first joint (a hip, a shoulder).
    pub start: usize,
    /// The joint between the two bones (a knee, an elbow): a descendant of `start`.
    pub mid: usize,
    /// The tip (an ankle, a wrist): a descendant of `mid`.
    pub end: usize,
    /// Where the tip should be, in model space.
    pub target: Vec3,
    /// The direction, in model space, the middle joint bends towards (a knee's forward): the
    /// bend lies in the plane through `start` spanned by it and the direction to the target.
    pub pole: Vec3,
    /// How much of the correction to apply, 0 (none) to 1 (all).
    pub weight: f32,
    /// Where softening starts, as a fraction of the chain's length (0 to 1; 1 for none).
    /// A target farther than `soften · L` is treated as at
    /// s + (L − s)(1 − e^(−(d − s)/(L − s))), s = soften · L, d its distance: the chain
    /// approaches full extension smoothly and never snaps straight.
    pub soften: f32,
}

/// What [`two_bone_ik`] found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct IkReport {
    /// Whether the target was within the chain's reach (|a − b| ≤ d ≤ a + b for bone
    /// lengths a, b and target distance d); an unreachable target leaves the chain as
    /// close as it gets (straight, or folded, pointing at it).
    pub reachable: bool,
    /// Whether the pose was changed: false for zero-length bones, a non-finite target or
    /// pole, or a zero weight, which leave the pose as it was.
    pub solved: bool,
}

/// A weight clamped to [0, 1], a NaN weight being no weight.
fn unit_weight(weight: f32) -> f32 {
    if weight.is_nan() {
        0.0
    } else {
        weight.clamp(0.0, 1.0)
    }
}

/// Whether `joint` descends from `ancestor` through `parents`.
fn descends(parents: &[Option<usize>], joint: usize, ancestor: usize) -> bool {
    let mut at = joint;
    // Parents come before children (`local_to_model`'s contract), so the walk ends.
    while let Some(parent) = parents.get(at).copied().flatten() {
        if parent == ancestor {
            return true;
        }
        if parent >= at {
            return false;
        }
        at = parent;
    }
    false
}

/// The softened distance of a target `distance` away, for a chain `length` long.
fn softened(distance: f32, length: f32, soften: f32) -> f32 {
    let start = soften.clamp(0.0, 1.0) * length;
    let span = length - start;
    if soften >= 1.0 || distance <= start || span <= TINY {
        return distance;
    }
    start + span * (1.0 - (-(distance - start) / span).exp())
}

/// Solves a two-bone chain analytically so its tip reaches `job.target`, and writes the new
/// local rotations of `job.start` and `job.mid` into `pose` (nothing else changes; the
/// model-space transforms of the chain and below it are then stale: run
/// [`local_to_model`](super::local_to_model) again).
///
/// With start s, bone lengths a = |m − s|, b = |e − m|, and the (softened, clamped to
/// [|a − b|, a + b]) target distance c along d̂ = (target − s)/|target − s|, the law of cosines
/// puts the middle joint at m′ = s + x·d̂ + h·p̂, x = (a² − b² + c²)/2c, h = √(a² − x²), p̂ being
/// the pole's component perpendicular to d̂ (normalised). The start turns by the shortest
/// rotation r₁ taking m − s to m′ − s, the middle joint by r₂ taking the turned lower bone to
/// s + c·d̂ − m′; with weight w each correction is slerped from the identity by w. Local
/// rotations follow: L′ₛ = P⁻¹·r₁·Qₛ and L′ₘ = (r₁Pₘ)⁻¹·r₂r₁·Qₘ, Q being model rotations
/// and P those of the parents.
///
/// Degenerate input gives a finite result: a bone of zero length, a non-finite target or
/// pole, or weight 0 leave the pose unchanged (`solved: false`); a target at the root folds
/// the chain along its current direction; a target on the pole's line (or a zero pole)
/// bends towards the chain's current bend, blended in continuously ([`POLE_BLEND_SINE`]); a
/// straight chain with a target on its line bends towards any perpendicular.
///
/// Contract: the three joints are below `pose.len()` and `models.len()`, `mid` descends from
/// `start` and `end` from `mid` in `parents`, and `models` are `pose`'s model transforms.
/// Exact for chains without non-uniform scale above `mid`. No allocation.
///
/// # Errors
/// [`PoseError::TooShort`] when `parents` or `models` is shorter than the pose or a joint is
/// past its end, [`PoseError::NotAChain`] when the joints do not descend as required;
/// nothing is written.
pub fn two_bone_ik(
    job: &TwoBoneIk,
    parents: &[Option<usize>],
    models: &[Affine3],
    pose: &mut LocalPose,
) -> Result<IkReport, PoseError> {
    const JOB: &str = "two_bone_ik";
    let joints = pose.len();
    require(JOB, "the parents", joints, parents.len())?;
    require(JOB, "the model transforms", joints, models.len())?;
    let highest = job.start.max(job.mid).max(job.end);
    require(JOB, "the pose", highest + 1, joints)?;
    for (joint, ancestor) in [(job.mid, job.start), (job.end, job.mid)] {
        if !descends(parents, joint, ancestor) {
            return Err(PoseError::NotAChain {
                job: JOB,
                joint,
                ancestor,
            });
        }
    }
    let (s, m, e) = (
        models[job.start].translation,
        models[job.mid].translation,
        models[job.end].translation,
    );
    let (a, b) = ((m - s).length(), (e - m).length());
    let to_target = job.target - s;
    let distance = to_target.length();
    let unchanged = IkReport {
        reachable: distance <= a + b && distance >= (a - b).abs(),
        solved: false,
    };
    let weight = unit_weight(job.weight);
    if a <= TINY || b <= TINY || !job.target.is_finite() || !job.pole.is_finite() || weight <= 0.0 {
        return Ok(unchanged);
    }
    // The direction to reach along: the target's, else the chain's own.
    let along = (distance > TINY)
        .then(|| to_target / distance)
        .or_else(|| (e - s).try_normalize())
        .or_else(|| (m - s).try_normalize())
        .unwrap_or(Vec3::X);
    let c = softened(distance, a + b, job.soften).clamp((a - b).abs(), a + b);

    // The bend: the pole's perpendicular part, turning towards the current bend near the
    // pole's line, where the pole says nothing.
    let current = (m - s) - along * along.dot(m - s);
    let fallback = current
        .try_normalize()
        .unwrap_or_else(|| along.any_orthonormal());
    let pole_length = job.pole.length();
    let pole_perpendicular = if pole_length > TINY {
        (job.pole - along * along.dot(job.pole)) / pole_length
    } else {
        Vec3::ZERO
    };
    let sine = pole_perpendicular.length();
    let share = ((POLE_BLEND_SINE - sine) / POLE_BLEND_SINE).max(0.0);
    let bend = (pole_perpendicular + fallback * (share * share * POLE_BLEND_SINE))
        .try_normalize()
        .unwrap_or(fallback);

    let x = if c > TINY {
        (a * a - b * b + c * c) / (2.0 * c)
    } else {
        0.0
    };
    let h = (a * a - x * x).max(0.0).sqrt();
    let mid_goal = s + along * x + bend * h;
    let end_goal = s + along * c;
    let r1 = Quat::from_rotation_arc(m - s, mid_goal - s);
    let lower_turned = r1.rotate_vector(e - m);
    let r2 = Quat::from_rotation_arc(lower_turned, end_goal - mid_goal);
    let (r1, r2) = if weight < 1.0 {
        (
            Quat::IDENTITY.slerp(r1, weight),
            Quat::IDENTITY.slerp(r2, weight),
        )
    } else {
        (r1, r2)
    };

    let rotations = pose.rotations_mut();
    let (local_start, local_mid) = (rotations[job.start], rotations[job.mid]);
    let (model_start, model_mid) = (models[job.start].rotation(), models[job.mid].rotation());
    // A joint's parent's model rotation: its own model rotation without its local one.
    let parent_start = model_start * local_start.conjugate();
    let parent_mid = model_mid * local_mid.conjugate();
    rotations[job.start] = (parent_start.conjugate() * (r1 * model_start)).normalize();
    rotations[job.mid] = ((r1 * parent_mid).conjugate() * (r2 * r1 * model_mid)).normalize();
    Ok(IkReport {
        reachable: unchanged.reachable,
        solved: true,
    })
}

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
