//! The skeleton an editor poses: its joints, their left↔right counterparts and its legs,
//! with the pose of a clip at a time and the jobs an edit runs on it (mirror, feet pinned).

use crate::clip::KeyframeClip;
use quat_anim::Quat;
use quat_anim::humanoid::{BoneRole, HumanoidMap};
use quat_anim::pose::{
    Affine3, FootGoal, LegJoints, LocalPose, PoseError, local_to_model, place_feet,
};
use quat_anim::retarget::Mirror;
use quat_anim::skeleton::Skeleton;

/// A left or right leg (`as usize`: 0 and 1).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum LegSide {
    /// The left leg (`LeftThigh`, `LeftShin`, `LeftFoot`).
    Left,
    /// The right leg.
    Right,
}

impl LegSide {
    /// Both, left first.
    pub const BOTH: [Self; 2] = [Self::Left, Self::Right];
}

/// A skeleton with its humanoid roles, as the editor reads it.
#[derive(Clone, Debug)]
pub struct EditRig {
    skeleton: Skeleton,
    mirror: Mirror,
    legs: [Option<LegJoints>; 2],
}

impl EditRig {
    /// The rig of `skeleton`, its roles mapped by [`HumanoidMap::auto`] (no legs or
    /// counterparts where the names follow no convention it knows).
    #[must_use]
    pub fn new(skeleton: Skeleton) -> Self {
        let (map, _) = HumanoidMap::auto(skeleton.names.iter().map(String::as_str));
        let mirror = Mirror::new(&skeleton, &map);
        let joint = |role| map.joint(role).and_then(|name| skeleton.index_of(name));
        let leg = |hip, knee, ankle| {
            Some(LegJoints {
                hip: joint(hip)?,
                knee: joint(knee)?,
                ankle: joint(ankle)?,
            })
        };
        let legs = [
            leg(BoneRole::LeftThigh, BoneRole::LeftShin, BoneRole::LeftFoot),
            leg(
                BoneRole::RightThigh,
                BoneRole::RightShin,
                BoneRole::RightFoot,
            ),
        ];
        Self {
            skeleton,
            mirror,
            legs,
        }
    }

    /// The skeleton.
    #[must_use]
    pub fn skeleton(&self) -> &Skeleton {
        &self.skeleton
    }

    /// The joint count.
    #[must_use]
    pub fn len(&self) -> usize {
        self.skeleton.len()
    }

    /// Whether the skeleton has no joints.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.skeleton.is_empty()
    }

    /// The index of the joint called `name`.
    #[must_use]
    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.skeleton.index_of(name)
    }

    /// Joint `joint`'s name.
    #[must_use]
    pub fn name(&self, joint: usize) -> &str {
        self.skeleton.names.get(joint).map_or("", String::as_str)
    }

    /// The left↔right mirror.
    #[must_use]
    pub fn mirror(&self) -> &Mirror {
        &self.mirror
    }

    /// The leg's hip, knee and ankle, where the roles map them.
    #[must_use]
    pub fn leg(&self, side: LegSide) -> Option<LegJoints> {
        self.legs[side as usize]
    }

    /// The leg whose ankle (or knee or hip) `joint` is.
    #[must_use]
    pub fn leg_of(&self, joint: usize) -> Option<LegSide> {
        LegSide::BOTH.into_iter().find(|&side| {
            self.leg(side)
                .is_some_and(|l| [l.hip, l.knee, l.ankle].contains(&joint))
        })
    }

    /// The pose `clip` (as authored) gives at `time` into `pose`: each joint with a track
    /// sampled, the others at rest.
    pub fn pose_at(&self, clip: &KeyframeClip, time: f32, pose: &mut LocalPose) {
        pose.clone_from(&self.skeleton.rest);
        let (rotations, translations, scales) = pose.columns_mut();
        for (j, name) in self.skeleton.names.iter().enumerate() {
            let Some(track) = clip.track(name) else {
                continue;
            };
            rotations[j] = track.rotation.sample(time);
            if let Some(t) = &track.translation {
                translations[j] = t.sample(time);
            }
            if let Some(s) = &track.scale {
                scales[j] = s.sample(time);
            }
        }
    }

    /// The model-space transforms of `pose` into `models` (resized to fit).
    pub fn models(&self, pose: &LocalPose, models: &mut Vec<Affine3>) {
        models.resize(pose.len(), Affine3::IDENTITY);
        // A pose of this rig's length with its parents cannot fail.
        let _ = local_to_model(pose, &self.skeleton.parents, &Affine3::IDENTITY, models);
    }

    /// `pose` mirrored left↔right ([`Mirror::mirror_pose`]).
    #[must_use]
    pub fn mirrored(&self, pose: &LocalPose) -> LocalPose {
        let mut scratch = vec![Quat::IDENTITY; pose.len()];
        let mut out = pose.clone();
        // Sizes match by construction.
        let _ = self.mirror.mirror_pose(pose, &mut scratch, &mut out);
        out
    }

    /// Puts each leg with a goal back on it by two-bone IK ([`place_feet`]): the ankle at
    /// the goal's position, the foot at its rotation. Returns which legs were solved.
    ///
    /// # Errors
    /// [`PoseError`] for a pose of another length than the rig.
    pub fn pin_feet(
        &self,
        goals: [Option<FootGoal>; 2],
        pose: &mut LocalPose,
    ) -> Result<[bool; 2], PoseError> {
        let mut legs = Vec::with_capacity(2);
        let mut leg_goals = Vec::with_capacity(2);
        for side in LegSide::BOTH {
            if let (Some(leg), Some(goal)) = (self.leg(side), goals[side as usize]) {
                legs.push((side, leg));
                leg_goals.push(Some(goal));
            }
        }
        let mut models = Vec::new();
        self.models(pose, &mut models);
        let joints: Vec<LegJoints> = legs.iter().map(|&(_, l)| l).collect();
        let placed = place_feet(
            &joints,
            &leg_goals,
            &self.skeleton.parents,
            &Affine3::IDENTITY,
            &mut models,
            pose,
        )?;
        let mut solved = [false; 2];
        for (i, (side, _)) in legs.iter().enumerate() {
            solved[*side as usize] = placed[i];
        }
        Ok(solved)
    }

    /// Where `pose` puts the leg's ankle, as a goal that keeps it there.
    #[must_use]
    pub fn foot_goal(&self, side: LegSide, pose: &LocalPose) -> Option<FootGoal> {
        let leg = self.leg(side)?;
        let mut models = Vec::new();
        self.models(pose, &mut models);
        let ankle = models.get(leg.ankle)?;
        Some(FootGoal {
            position: ankle.translation,
            rotation: ankle.rotation(),
        })
    }
}
