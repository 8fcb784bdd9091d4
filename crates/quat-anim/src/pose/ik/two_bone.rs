//! Two-bone IK: a chain of three joints solved analytically, bent in the pole's plane.

use super::chain::{IkReport, TINY, descends, unit_weight};
use crate::math::{Quat, Vec3};
use crate::pose::error::{PoseError, require};
use crate::pose::local_pose::{Affine3, LocalPose};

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
/// [`local_to_model`](crate::pose::local_to_model) again).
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
// One derivation (law of cosines, the bend plane, the two turns), kept in one piece so it
// reads as the math it implements; its steps are commented where they happen.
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
