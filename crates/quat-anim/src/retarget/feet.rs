//! The feet: placed by two-bone IK on each leg and kept above the ground, locked where the
//! source's foot is planted, offline from a whole take's stances or live frame by frame.

use super::pair::{Retarget, RetargetScratch};
use crate::math::Vec3;
use crate::pose::{Affine3, FootGoal, LocalPose, PoseError, local_to_model, place_feet};
use std::ops::Range;

/// How feet lock: where the source's ankle is within `tolerance` of its lowest height for
/// at least `min_frames` frames, the source's foot is planted, and the target's foot is
/// pinned where it was when the stance began; after it, the pin eases out over `release`
/// seconds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FootLock {
    /// Height above the ankle's lowest that still counts as planted, in the source's model
    /// units (0.01: a centimetre, for a source in metres).
    pub tolerance: f32,
    /// The fewest frames a stance lasts (offline; live, a foot locks at once).
    pub min_frames: usize,
    /// Seconds over which a released foot returns to where the motion puts it.
    pub release: f32,
}

impl Default for FootLock {
    fn default() -> Self {
        Self {
            tolerance: 0.01,
            min_frames: 5,
            release: 0.2,
        }
    }
}

/// The runs of at least `min_frames` frames in which `heights` stays within `tolerance` of
/// its lowest value: a foot's stances, its ankle height given per frame.
#[must_use]
pub fn stances(heights: &[f32], tolerance: f32, min_frames: usize) -> Vec<Range<usize>> {
    let lowest = heights.iter().copied().fold(f32::INFINITY, f32::min);
    let mut out = Vec::new();
    let mut start = None;
    for (i, &h) in heights.iter().chain(&[f32::INFINITY]).enumerate() {
        match (h <= lowest + tolerance, start) {
            (true, None) => start = Some(i),
            (false, Some(s)) => {
                if i - s >= min_frames.max(1) {
                    out.push(s..i);
                }
                start = None;
            }
            _ => {}
        }
    }
    out
}

/// One foot's live locking state.
#[derive(Clone, Copy, Debug, PartialEq)]
struct LiveFoot {
    /// The source ankle's lowest height so far.
    lowest: f32,
    /// Where the target's ankle is pinned while the source's foot is planted.
    pinned: Option<Vec3>,
    /// After a release: the pin's offset from where the motion puts the ankle, and the
    /// seconds left to ease it out.
    easing: Option<(Vec3, f32)>,
}

/// The per-instance state of live retargeting ([`Retarget::live`]): each foot's lowest
/// source height seen, and its pin.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LiveFeet([LiveFoot; 2]);

impl Default for LiveFeet {
    fn default() -> Self {
        Self(
            [LiveFoot {
                lowest: f32::INFINITY,
                pinned: None,
                easing: None,
            }; 2],
        )
    }
}

impl LiveFeet {
    /// Whether each foot (left, right) is pinned now.
    #[must_use]
    pub fn pinned(&self) -> [bool; 2] {
        self.0.map(|foot| foot.pinned.is_some())
    }
}

impl Retarget {
    /// Each source ankle's model position (left, right) in the last pose
    /// [`transfer`](Self::transfer) read.
    #[must_use]
    pub fn source_feet(&self, scratch: &RetargetScratch) -> [Vec3; 2] {
        self.legs
            .map(|leg| scratch.source_model[leg.source_foot].translation)
    }

    /// Each target ankle's model position (left, right) in `target`.
    ///
    /// # Errors
    /// [`PoseError::TooShort`] for a pose or scratch of the wrong size.
    pub fn target_feet(
        &self,
        target: &LocalPose,
        scratch: &mut RetargetScratch,
    ) -> Result<[Vec3; 2], PoseError> {
        local_to_model(
            target,
            &self.target_parents,
            &Affine3::IDENTITY,
            &mut scratch.target_model,
        )?;
        Ok(self
            .legs
            .map(|leg| scratch.target_model[leg.joints.ankle].translation))
    }

    /// The height of the lowest point of foot `side`'s sole (the ground points under its
    /// ankle and toes at rest, carried with the foot) in the target's model transforms.
    fn sole_height(&self, side: usize, model: &[Affine3]) -> f32 {
        let leg = &self.legs[side];
        let ankle = model[leg.joints.ankle];
        leg.sole
            .iter()
            .map(|&p| ankle.transform_point(p).y)
            .fold(f32::INFINITY, f32::min)
    }

    /// Moves each target ankle (left, right) to its goal, where it has one, lifted where its
    /// sole (the ground points under ankle and toes at rest) would be below y = 0, by
    /// [`place_feet`](crate::pose::place_feet) (two-bone IK, the knee bending in the leg's own
    /// plane). Each foot keeps its model-space orientation, so a pinned foot stays flat as it
    /// was.
    ///
    /// Contract: as [`transfer`](Self::transfer)'s. No allocation.
    ///
    /// # Errors
    /// [`PoseError::TooShort`] for a pose or scratch of the wrong size; nothing is written.
    pub fn place_feet(
        &self,
        goals: [Option<Vec3>; 2],
        scratch: &mut RetargetScratch,
        target: &mut LocalPose,
    ) -> Result<(), PoseError> {
        self.target_feet(target, scratch)?;
        self.place_feet_on_models(goals, scratch, target)
    }

    /// [`place_feet`](Self::place_feet) where `scratch` already holds `target`'s model
    /// transforms (as [`target_feet`](Self::target_feet) leaves it).
    fn place_feet_on_models(
        &self,
        goals: [Option<Vec3>; 2],
        scratch: &mut RetargetScratch,
        target: &mut LocalPose,
    ) -> Result<(), PoseError> {
        let model = &scratch.target_model;
        let mut feet = [None; 2];
        for (side, leg) in self.legs.iter().enumerate() {
            let ankle = model[leg.joints.ankle];
            let mut goal = goals[side].unwrap_or(ankle.translation);
            if !goal.is_finite() {
                continue;
            }
            let sole = self.sole_height(side, model) + goal.y - ankle.translation.y;
            if sole < 0.0 {
                goal.y -= sole;
            }
            // Within a micrometre the leg is where it should be: left exactly as it was.
            if goal.distance(ankle.translation) > 1e-6 {
                feet[side] = Some(FootGoal {
                    position: goal,
                    rotation: ankle.rotation(),
                });
            }
        }
        if feet.iter().all(Option::is_none) {
            return Ok(());
        }
        let legs = self.legs.map(|leg| leg.joints);
        place_feet(
            &legs,
            &feet,
            &self.target_parents,
            &Affine3::IDENTITY,
            &mut scratch.target_model,
            target,
        )?;
        Ok(())
    }

    /// A whole take retargeted offline, `frame_time` seconds apart: each frame transferred,
    /// then, with `lock`, each foot pinned through every stance of the source's foot
    /// ([`stances`] of its ankle's heights over the take) where the target's ankle was as
    /// the stance began, lowered or raised so its sole stands on the ground, eased in over
    /// `lock.release` before the stance and out over it after; every foot kept above the
    /// ground. A stance running over a looping take's wrap is two stances.
    ///
    /// # Errors
    /// [`PoseError::TooShort`] for a source pose of the wrong size.
    // The offline pipeline over a take (transfer every frame, find the stances, pin and ease),
    // each stage a loop over the frames that the next one reads.
    pub fn frames(
        &self,
        source: &[LocalPose],
        frame_time: f32,
        lock: Option<&FootLock>,
    ) -> Result<Vec<LocalPose>, PoseError> {
        let mut scratch = self.scratch();
        let mut out = Vec::with_capacity(source.len());
        let mut heights = [Vec::new(), Vec::new()];
        let mut unlocked = [Vec::new(), Vec::new()];
        let mut soles = [Vec::new(), Vec::new()];
        for frame in source {
            let mut target = self.target_rest.clone();
            self.transfer(frame, &mut scratch, &mut target)?;
            let source_feet = self.source_feet(&scratch);
            let target_feet = self.target_feet(&target, &mut scratch)?;
            for side in 0..2 {
                heights[side].push(source_feet[side].y);
                unlocked[side].push(target_feet[side]);
                soles[side].push(self.sole_height(side, &scratch.target_model));
            }
            out.push(target);
        }
        // Per frame and foot: the pin, else the offset easing the foot into and out of it.
        let mut pins = vec![[None; 2]; out.len()];
        let mut offsets = vec![[Vec3::ZERO; 2]; out.len()];
        if let Some(lock) = lock {
            let release = if frame_time > 0.0 {
                (lock.release / frame_time).round() as usize
            } else {
                0
            };
            let ease = |k: usize| 1.0 - k as f32 / (release + 1) as f32;
            for side in 0..2 {
                let unlocked = &unlocked[side];
                for stance in stances(&heights[side], lock.tolerance, lock.min_frames) {
                    let mut pin = unlocked[stance.start];
                    pin.y -= soles[side][stance.start];
                    for frame in &mut pins[stance.clone()] {
                        frame[side] = Some(pin);
                    }
                    let into = pin - unlocked[stance.start];
                    for k in 1..=release.min(stance.start) {
                        offsets[stance.start - k][side] += into * ease(k);
                    }
                    let out_of = pin - unlocked[stance.end - 1];
                    for k in 1..=release {
                        if let Some(offset) = offsets.get_mut(stance.end - 1 + k) {
                            offset[side] += out_of * ease(k);
                        }
                    }
                }
            }
        }
        let goals = pins
            .iter()
            .zip(&offsets)
            .enumerate()
            .map(|(f, (pin, offset))| {
                [0, 1].map(|side| {
                    pin[side].or_else(|| {
                        (offset[side] != Vec3::ZERO).then(|| unlocked[side][f] + offset[side])
                    })
                })
            });
        for (target, goal) in out.iter_mut().zip(goals) {
            self.place_feet(goal, &mut scratch, target)?;
        }
        Ok(out)
    }

    /// One live frame, `dt` seconds after the last: the source pose transferred, then each
    /// foot pinned while the source's ankle is within `lock.tolerance` of the lowest height
    /// it has had so far in `feet` (where the target's ankle was as it planted), eased out
    /// over `lock.release` seconds once the source lifts it, and kept above the ground.
    /// `feet` is the instance's state, [`LiveFeet::default`] to start.
    ///
    /// Contract: as [`transfer`](Self::transfer)'s. No allocation.
    ///
    /// # Errors
    /// [`PoseError::TooShort`] for a pose or scratch of the wrong size.
    pub fn live(
        &self,
        source: &LocalPose,
        dt: f32,
        lock: &FootLock,
        feet: &mut LiveFeet,
        scratch: &mut RetargetScratch,
        target: &mut LocalPose,
    ) -> Result<(), PoseError> {
        self.transfer(source, scratch, target)?;
        let source_feet = self.source_feet(scratch);
        let target_feet = self.target_feet(target, scratch)?;
        let mut goals = [None; 2];
        for side in 0..2 {
            let foot = &mut feet.0[side];
            let height = source_feet[side].y;
            if height.is_finite() {
                foot.lowest = foot.lowest.min(height);
            }
            let planted = height <= foot.lowest + lock.tolerance;
            match (planted, foot.pinned) {
                (true, None) => foot.pinned = Some(target_feet[side]),
                (false, Some(pin)) => {
                    foot.pinned = None;
                    foot.easing =
                        (lock.release > 0.0).then(|| (pin - target_feet[side], lock.release));
                }
                _ => {}
            }
            goals[side] = match (foot.pinned, foot.easing) {
                (Some(pin), _) => Some(pin),
                (None, Some((offset, left))) => {
                    let left = left - dt.max(0.0);
                    foot.easing = (left > 0.0).then_some((offset, left));
                    Some(target_feet[side] + offset * (left.max(0.0) / lock.release))
                }
                (None, None) => None,
            };
        }
        // `target_feet` above left this pose's model transforms in the scratch.
        self.place_feet_on_models(goals, scratch, target)
    }
}
