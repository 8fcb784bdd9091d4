//! [`FootPlacement`] on one skeleton: the goals chosen here (each ankle stood on the ground
//! under where the animation put it, tilted to the slope, the pelvis lowered so the lowest
//! foot reaches), the legs placed by quat-anim's one foot-placement job.

use super::path::{IkScratch, affine_of};
use super::{FootPlacement, Leg, OnSkeleton};
use crate::curves::ClipCurves;
use crate::pose::SkeletonPose;
use bevy::prelude::*;
use quat_anim::pose::{self, FootGoal, LegJoints};

/// [`FootPlacement`] on one skeleton, its joints' slots `found` (each leg's hip, knee and
/// ankle, then the pelvis): see there. The path to every ankle (and the pelvis) loaded once,
/// each ankle's animated position and the ground's rise under it measured, the pelvis
/// lowered, then every leg placed by [`pose::place_feet`]. Each foot takes its weight's
/// share of the ground's rise and slope (its [`Leg::weight_curve`] read from `curves`).
pub(super) fn place_feet(
    scratch: &mut IkScratch,
    skeleton: &OnSkeleton,
    (feet, curves): (&FootPlacement, Option<&ClipCurves>),
    found: &[Option<usize>],
    pose: &mut SkeletonPose,
) {
    let (legs, pelvis) = found.split_at(3 * feet.legs.len());
    scratch.weights.clear();
    for leg in &feet.legs {
        let weight = leg_weight(scratch, skeleton, leg, curves);
        scratch.weights.push(weight);
    }
    let Some(pelvis) = measure_ankles(scratch, skeleton, feet, (legs, pelvis[0]), pose) else {
        return;
    };
    match pelvis {
        Some(pelvis) => lower_pelvis(scratch, skeleton, feet, pelvis, pose),
        None if lowest_rise(scratch) < 0.0 => warn_pelvis(scratch, skeleton, feet),
        None => {}
    }
    place_legs(scratch, skeleton, feet, legs, pose);
}

/// `leg`'s placement weight, 0 to 1: its curve's value now, or 1 (without a curve, or, warned
/// once, with one no bound clip has).
fn leg_weight(
    scratch: &mut IkScratch,
    skeleton: &OnSkeleton,
    leg: &Leg,
    curves: Option<&ClipCurves>,
) -> f32 {
    let Some(name) = leg.weight_curve.as_deref() else {
        return 1.0;
    };
    match curves.and_then(|c| c.get(name)) {
        Some(w) if w.is_finite() => w.clamp(0.0, 1.0),
        _ => {
            scratch.warn(format!(
                "FootPlacement on {}: leg {:?}'s weight curve {name:?} is in no bound clip; \
                 weighed 1",
                skeleton.root, leg.ankle
            ));
            1.0
        }
    }
}

/// Loads the path to every ankle (and to the pelvis, where it hangs from the root) and,
/// into the scratch, where the animation puts each ankle and how far the ground under it is
/// above the floor (the root's height). The pelvis's slot where it is on the path; `None`
/// (warned once) where an ankle is missing.
fn measure_ankles(
    scratch: &mut IkScratch,
    skeleton: &OnSkeleton,
    feet: &FootPlacement,
    (legs, pelvis): (&[Option<usize>], Option<usize>),
    pose: &SkeletonPose,
) -> Option<Option<usize>> {
    let root = skeleton.root;
    scratch.clear_path();
    for (leg, slots) in feet.legs.iter().zip(legs.chunks_exact(3)) {
        if !slots[2].is_some_and(|ankle| scratch.reach(skeleton, ankle)) {
            scratch.warn(format!(
                "FootPlacement on {root}: no ankle {:?} below the root; skipped",
                leg.ankle
            ));
            return None;
        }
    }
    // After the ankles, so a pelvis that is not below the root changes nothing else.
    let pelvis = pelvis.filter(|&p| scratch.reach(skeleton, p));
    scratch.load(skeleton, pose);
    let floor = skeleton.root_world.translation().y;
    scratch.ankles.clear();
    for (i, slots) in legs.chunks_exact(3).enumerate() {
        let ankle = slots[2].and_then(|a| scratch.index(a));
        let at = ankle.map_or(Vec3::ZERO, |a| Vec3::from(scratch.models[a].translation));
        // The foot's weight of the ground's rise (1 on no curve).
        let weight = scratch.weights.get(i).copied().unwrap_or(1.0);
        let rise = (feet.ground.at(at.xz()) - floor) * weight;
        scratch
            .ankles
            .push((at, if rise.is_finite() { rise } else { 0.0 }));
    }
    Some(pelvis)
}

/// The lowest ground under a foot, above the floor, or 0 where none is below it.
fn lowest_rise(scratch: &IkScratch) -> f32 {
    scratch
        .ankles
        .iter()
        .map(|&(_, rise)| rise)
        .fold(0.0f32, f32::min)
}

/// Warns, once, that the pelvis cannot be lowered.
fn warn_pelvis(scratch: &mut IkScratch, skeleton: &OnSkeleton, feet: &FootPlacement) {
    scratch.warn(format!(
        "FootPlacement on {}: the pelvis {:?} has no animated translation; not lowered",
        skeleton.root, feet.pelvis
    ));
}

/// Lowers the pelvis (slot `pelvis`, on the path) by the lowest foot's drop below the
/// floor, so that foot reaches: in the pose and on the path, whose world transforms follow.
fn lower_pelvis(
    scratch: &mut IkScratch,
    skeleton: &OnSkeleton,
    feet: &FootPlacement,
    pelvis: usize,
    pose: &mut SkeletonPose,
) {
    let drop = lowest_rise(scratch);
    if drop >= 0.0 {
        return;
    }
    let (Some(at), Some(translation)) = (scratch.index(pelvis), pose.translation(pelvis)) else {
        warn_pelvis(scratch, skeleton, feet);
        return;
    };
    let parent = scratch.parents[at].map_or_else(
        || affine_of(&skeleton.root_world),
        |parent| scratch.models[parent],
    );
    // The world drop in the parent's frame: its rotation and (uniform) scale undone.
    let down = Vec3::new(0.0, drop, 0.0);
    let rotation: Quat = parent.rotation().into();
    let scale = Vec3::from(parent.linear.col(1)).length().max(1e-6);
    let lowered = translation + rotation.inverse() * down / scale;
    pose.set_translation(pelvis, lowered);
    scratch.pose.translations_mut()[at] = lowered.into();
    scratch.place(skeleton);
}

/// Places every leg (its slots `legs`: hip, knee, ankle) so its ankle stands on the ground
/// under where the animation put it, keeping its animated world rotation tilted to the
/// ground's slope, and stores the placed legs into the pose.
fn place_legs(
    scratch: &mut IkScratch,
    skeleton: &OnSkeleton,
    feet: &FootPlacement,
    legs: &[Option<usize>],
    pose: &mut SkeletonPose,
) {
    let root = skeleton.root;
    scratch.legs.clear();
    scratch.goals.clear();
    for (i, (leg, slots)) in feet.legs.iter().zip(legs.chunks_exact(3)).enumerate() {
        let on_path = |slot: Option<usize>| slot.and_then(|s| scratch.index(s));
        let chain = [on_path(slots[0]), on_path(slots[1]), on_path(slots[2])];
        let goal = match chain {
            _ if slots.iter().any(Option::is_none) => {
                scratch.warn(format!(
                    "FootPlacement on {root}: leg {leg:?} has a missing joint; skipped"
                ));
                None
            }
            [Some(hip), Some(knee), Some(ankle)]
                if scratch.below(ankle, knee) && scratch.below(knee, hip) =>
            {
                scratch.legs.push(LegJoints { hip, knee, ankle });
                let (animated, rise) = scratch.ankles[i];
                let normal = feet.ground.normal(animated.xz());
                let tilt = Quat::from_rotation_arc(Vec3::Y, normal);
                let weight = scratch.weights.get(i).copied().unwrap_or(1.0);
                let roll = feet.ankle_roll.clamp(0.0, 1.0) * weight;
                let tilt = Quat::IDENTITY.slerp(tilt, roll);
                let was: Quat = scratch.models[ankle].rotation().into();
                Some(FootGoal {
                    position: (animated + Vec3::Y * rise).into(),
                    rotation: (tilt * was).into(),
                })
            }
            // Joints that are not a chain down to the ankle: nothing to solve.
            _ => None,
        };
        if goal.is_some() {
            scratch.goals.push(goal);
        }
    }
    let placed = pose::place_feet(
        &scratch.legs,
        &scratch.goals,
        &scratch.parents,
        &affine_of(&skeleton.root_world),
        &mut scratch.models,
        &mut scratch.pose,
    );
    let placed = match placed {
        Ok(placed) => placed,
        Err(why) => {
            scratch.warn(format!("FootPlacement on {root}: {why}; skipped"));
            return;
        }
    };
    for (leg, _) in scratch.legs.iter().zip(placed).filter(|(_, p)| *p) {
        scratch.store([leg.hip, leg.knee, leg.ankle], pose);
    }
}
