//! The `mocap` example's take and targets, shared with its tests: the CMU walk as a source,
//! the walking actor and CesiumMan as targets, the retargeted clips, and the figures that
//! say how well a retarget keeps the take (foot slide in the source's stances, bone
//! directions, feet above the ground).

use crate::walking::FrameRecord;
use bevy::ecs::system::RunSystemOnce;
use bevy_quat_anim::import::bvh::{clip_from_bvh, skeleton_from_bvh};
use bevy_quat_anim::quat_anim::Interpolation;
use bevy_quat_anim::quat_anim::bvh::{Bvh, BvhWarning};
use bevy_quat_anim::quat_anim::humanoid::{BoneRole, HumanoidMap};
use bevy_quat_anim::quat_anim::pose::{Affine3, LocalPose, local_to_model};
use bevy_quat_anim::quat_anim::retarget::{FootLock, Retarget, RetargetError, stances};
use bevy_quat_anim::quat_anim::{Skeleton, Vec3, Vector3};
use bevy_quat_anim::retarget::{RetargetClipError, frame_times, retarget_clip, source_poses};
use bevy_quat_anim::{KeyframeClip, SkeletonDesc};

/// CMU units to metres.
pub const CMU_SCALE: f32 = 0.056444;

/// The walking actor's skeleton, as the walking example loads it.
pub const ACTOR_SKELETON: &str = include_str!("../assets/skeletons/humanoid.skeleton.ron");

/// A BVH take ready to retarget: its skeleton (End Sites as joints), its clip (metres), and
/// its humanoid map.
#[derive(Clone, Debug)]
pub struct Take {
    /// The take's frame time, seconds.
    pub frame_time: f32,
    /// The skeleton, for spawning.
    pub skeleton: SkeletonDesc,
    /// The take as a clip.
    pub clip: KeyframeClip,
    /// The skeleton as retargeting reads it.
    pub rest: Skeleton,
    /// Its joints' roles, mapped automatically.
    pub map: HumanoidMap,
}

/// Reads a take from BVH text, in CMU units scaled to metres ([`CMU_SCALE`]).
///
/// # Errors
/// The parse error or the conversion's, as a message.
pub fn load_take(text: &str) -> Result<(Take, Vec<BvhWarning>), String> {
    load_take_scaled(text, CMU_SCALE)
}

/// Reads a take from BVH text, its units times `scale` to make metres (0.01 for a take in
/// centimetres, as Mixamo's are).
///
/// # Errors
/// The parse error or the conversion's, as a message.
pub fn load_take_scaled(text: &str, scale: f32) -> Result<(Take, Vec<BvhWarning>), String> {
    let (bvh, warnings) = Bvh::parse_with_warnings(text).map_err(|e| e.to_string())?;
    let skeleton = skeleton_from_bvh(&bvh, scale);
    let clip = clip_from_bvh(&bvh, scale, Interpolation::Slerp).map_err(|e| e.to_string())?;
    let rest = skeleton.rest_skeleton();
    let (map, _) = HumanoidMap::auto(rest.names.iter().map(String::as_str));
    let take = Take {
        frame_time: bvh.frame_time,
        skeleton,
        clip,
        rest,
        map,
    };
    Ok((take, warnings))
}

/// A skeleton the take is played on.
#[derive(Clone, Debug)]
pub struct Target {
    /// Its name, for the panel and messages.
    pub name: &'static str,
    /// The skeleton as retargeting reads it.
    pub rest: Skeleton,
    /// Its joints' roles.
    pub map: HumanoidMap,
}

impl Target {
    /// A target from its skeleton, mapped automatically.
    #[must_use]
    pub fn new(name: &'static str, rest: Skeleton) -> Self {
        let (map, _) = HumanoidMap::auto(rest.names.iter().map(String::as_str));
        Self { name, rest, map }
    }

    /// The walking actor.
    ///
    /// # Panics
    /// Never for the project's own skeleton file (a test reads it).
    #[must_use]
    pub fn actor() -> Self {
        let desc = SkeletonDesc::from_ron_str(ACTOR_SKELETON, "humanoid.skeleton.ron")
            .expect("the actor's skeleton parses");
        Self::new("humanoid", desc.rest_skeleton())
    }

    /// CesiumMan, from the bytes of `CesiumMan.glb`: its scene's node tree.
    ///
    /// # Errors
    /// The glTF import's message.
    pub fn cesium(bytes: &[u8]) -> Result<Self, String> {
        let rest = bevy_quat_anim::import::gltf::rest_skeleton_from_gltf(bytes)
            .map_err(|e| e.to_string())?;
        Ok(Self::new("cesium", rest))
    }

    /// The take matched to this target.
    ///
    /// # Errors
    /// [`RetargetError`] where a skeleton lacks a role retargeting needs.
    pub fn retarget(&self, take: &Take) -> Result<Retarget, RetargetError> {
        let retarget = Retarget::new(&take.rest, &take.map, &self.rest, &self.map)?;
        // A BVH's rest hangs from the origin: the take says how high its ankles stand.
        let times = take_times(take);
        let lowest = retarget.lowest_source_ankle(&source_poses(&take.clip, &retarget, &times));
        Ok(match lowest {
            Some(height) => retarget.with_source_ankle_height(height),
            None => retarget,
        })
    }
}

/// The take as a clip for `retarget`'s target, sampled at the take's frame rate, feet locked
/// with `lock` (or not).
///
/// # Errors
/// [`RetargetClipError`].
pub fn retargeted_clip(
    take: &Take,
    retarget: &Retarget,
    lock: Option<&FootLock>,
) -> Result<KeyframeClip, RetargetClipError> {
    retarget_clip(&take.clip, retarget, take.frame_time, lock)
}

/// The time of each of the take's frames, as [`retargeted_clip`] samples them.
fn take_times(take: &Take) -> Vec<f32> {
    frame_times(take.clip.duration(), take.frame_time)
}

/// How well a retargeted take keeps the source's, over every frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Figures {
    /// The source's stances (left and right together).
    pub stances: usize,
    /// The worst horizontal slide of a target ankle within one of the source's stances
    /// (a source ankle within 1 cm of its lowest for at least 5 frames), metres.
    pub slide: f32,
    /// The mean cosine between corresponding bones' directions in model space (each mapped
    /// bone to its mapped child: spine to chest, thigh to shin, ...), source and target.
    pub mean_cosine: f32,
    /// The lowest point of a target sole (the ground under each ankle, and under the toes
    /// where the skeleton has them, at rest, carried with the foot), metres: below 0 is
    /// under the ground.
    pub lowest_sole: f32,
}

/// The bones compared: each role to the role below it.
const BONES: [(BoneRole, BoneRole); 16] = {
    use BoneRole::*;
    [
        (Hips, Neck),
        (Spine, Chest),
        (Chest, Neck),
        (Neck, Head),
        (LeftShoulder, LeftUpperArm),
        (LeftUpperArm, LeftForearm),
        (LeftForearm, LeftHand),
        (RightShoulder, RightUpperArm),
        (RightUpperArm, RightForearm),
        (RightForearm, RightHand),
        (LeftThigh, LeftShin),
        (LeftShin, LeftFoot),
        (LeftFoot, LeftToes),
        (RightThigh, RightShin),
        (RightShin, RightFoot),
        (RightFoot, RightToes),
    ]
};

fn model(skeleton: &Skeleton, pose: &LocalPose) -> Vec<Affine3> {
    let mut out = vec![Affine3::IDENTITY; pose.len()];
    local_to_model(pose, &skeleton.parents, &Affine3::IDENTITY, &mut out)
        .expect("poses of the skeleton's own size");
    out
}

/// The sole of the foot playing `foot`: the ground points under its ankle and under the
/// joint playing `toes` (where there is one) at rest, in the foot's frame.
fn sole_points(
    skeleton: &Skeleton,
    map: &HumanoidMap,
    foot: BoneRole,
    toes: BoneRole,
) -> Vec<Vec3> {
    let rest = model(skeleton, &skeleton.rest);
    let Some(ankle) = joint(skeleton, map, foot).map(|j| rest[j]) else {
        return Vec::new();
    };
    let to_foot = ankle.try_inverse().unwrap_or(Affine3::IDENTITY);
    let toe = joint(skeleton, map, toes).map(|t| rest[t].translation);
    // A rest that hangs below the ground (a BVH's) stands on its ankles' height.
    let floor = ankle.translation.y.min(0.0);
    [Some(ankle.translation), toe]
        .into_iter()
        .flatten()
        .map(|p| to_foot.transform_point(Vec3::new(p.x, floor, p.z)))
        .collect()
}

/// The joint playing `role`.
fn joint(skeleton: &Skeleton, map: &HumanoidMap, role: BoneRole) -> Option<usize> {
    map.joint(role).and_then(|name| skeleton.index_of(name))
}

/// The figures of `target_poses` (the target's frames) against `source_poses` (the
/// source's, the same frames), computed from the poses alone.
///
/// # Panics
/// When a pose does not have its skeleton's joints, or a skeleton lacks feet.
// One measurement, each figure computed where the text that reports it says how.
#[must_use]
pub fn figures(
    take: &Take,
    target: &Target,
    source_poses: &[LocalPose],
    target_poses: &[LocalPose],
) -> Figures {
    let sources: Vec<Vec<Affine3>> = source_poses.iter().map(|p| model(&take.rest, p)).collect();
    let targets: Vec<Vec<Affine3>> = target_poses
        .iter()
        .map(|p| model(&target.rest, p))
        .collect();
    let feet = [
        (BoneRole::LeftFoot, BoneRole::LeftToes),
        (BoneRole::RightFoot, BoneRole::RightToes),
    ];
    let mut slide = 0.0f32;
    let mut stance_count = 0;
    let mut lowest_sole = f32::INFINITY;
    for (foot, toes) in feet {
        let s_foot = joint(&take.rest, &take.map, foot).expect("the source has feet");
        let t_foot = joint(&target.rest, &target.map, foot).expect("the target has feet");
        let heights: Vec<f32> = sources.iter().map(|m| m[s_foot].translation.y).collect();
        for stance in stances(&heights, 0.01, 5) {
            stance_count += 1;
            let first = targets[stance.start][t_foot].translation;
            for frame in stance {
                let d = targets[frame][t_foot].translation - first;
                slide = slide.max(Vec3::new(d.x, 0.0, d.z).length());
            }
        }
        let sole = sole_points(&target.rest, &target.map, foot, toes);
        for m in &targets {
            for &p in &sole {
                lowest_sole = lowest_sole.min(m[t_foot].transform_point(p).y);
            }
        }
    }
    let pairs: Vec<[usize; 4]> = BONES
        .iter()
        .filter_map(|&(from, to)| {
            Some([
                joint(&take.rest, &take.map, from)?,
                joint(&take.rest, &take.map, to)?,
                joint(&target.rest, &target.map, from)?,
                joint(&target.rest, &target.map, to)?,
            ])
        })
        .collect();
    let mut sum = 0.0f64;
    let mut count = 0usize;
    for (s, t) in sources.iter().zip(&targets) {
        for &[s_from, s_to, t_from, t_to] in &pairs {
            let direction = |m: &[Affine3], a: usize, b: usize| -> Option<Vector3<f32>> {
                (m[b].translation - m[a].translation).try_normalize()
            };
            if let (Some(a), Some(b)) = (direction(s, s_from, s_to), direction(t, t_from, t_to)) {
                sum += f64::from(a.dot(b));
                count += 1;
            }
        }
    }
    Figures {
        stances: stance_count,
        slide,
        mean_cosine: (sum / count.max(1) as f64) as f32,
        lowest_sole,
    }
}

/// The take's frames as the source poses them and as `retarget` plays them on its target
/// (with `lock`, or not): what [`figures`] compares.
///
/// # Errors
/// A pose job's error, as a message.
pub fn retargeted_frames(
    take: &Take,
    retarget: &Retarget,
    lock: Option<&FootLock>,
) -> Result<(Vec<LocalPose>, Vec<LocalPose>), String> {
    let sources = source_poses(&take.clip, retarget, &take_times(take));
    let targets = retarget
        .frames(&sources, take.frame_time, lock)
        .map_err(|e| e.to_string())?;
    Ok((sources, targets))
}

/// A skeleton, its map and the clip it plays: the take on its own skeleton or retargeted.
#[derive(Clone, Debug)]
pub struct Played {
    /// The skeleton.
    pub rest: Skeleton,
    /// Its roles.
    pub map: HumanoidMap,
    /// The clip it plays.
    pub clip: KeyframeClip,
}

impl Played {
    /// The take on its own skeleton.
    #[must_use]
    pub fn own(take: &Take) -> Self {
        Self {
            rest: take.rest.clone(),
            map: take.map.clone(),
            clip: take.clip.clone(),
        }
    }

    /// The take retargeted onto `target`, feet locked.
    ///
    /// # Errors
    /// The retarget's error, as a message.
    pub fn retargeted(take: &Take, target: &Target) -> Result<Self, String> {
        let retarget = target.retarget(take).map_err(|e| e.to_string())?;
        let clip = retargeted_clip(take, &retarget, Some(&FootLock::default()))
            .map_err(|e| e.to_string())?;
        Ok(Self {
            rest: target.rest.clone(),
            map: target.map.clone(),
            clip,
        })
    }
}

/// Plays `played` headless at 60 fps for `frames` frames and records, per frame, what the
/// walking example's headless line prints: the clock's time, the hips (`root`, the joint
/// carrying the take's translation), the ankles, and each foot's sole points (heel: the
/// ground under the ankle at rest; toe: under the toes, or the heel again), world space.
///
/// # Errors
/// A skeleton without hips or feet, named.
// The headless app and its frame loop, as the walking example's: kept alike to compare.
pub fn run_headless(played: &Played, frames: usize) -> Result<Vec<FrameRecord>, String> {
    use bevy::prelude::*;
    use bevy::time::TimeUpdateStrategy;
    use bevy_quat_anim::prelude::*;
    use std::time::Duration;

    let named = |role: BoneRole| {
        joint(&played.rest, &played.map, role)
            .ok_or(format!("the skeleton has no joint playing {role:?}"))
    };
    let hips = named(BoneRole::Hips)?;
    let feet = [named(BoneRole::LeftFoot)?, named(BoneRole::RightFoot)?];
    let soles = [
        (BoneRole::LeftFoot, BoneRole::LeftToes),
        (BoneRole::RightFoot, BoneRole::RightToes),
    ]
    .map(|(foot, toes)| sole_points(&played.rest, &played.map, foot, toes));

    let mut app = App::new();
    app.add_plugins((
        MinimalPlugins,
        AssetPlugin::default(),
        TransformPlugin,
        QuatAnimPlugin,
    ));
    app.insert_resource(TimeUpdateStrategy::ManualDuration(Duration::from_secs_f64(
        1.0 / 60.0,
    )));
    let clip = app
        .world_mut()
        .resource_mut::<Assets<KeyframeClip>>()
        .add(played.clip.clone());
    let root = app
        .world_mut()
        .spawn((PlayClip::new(clip), Transform::default()))
        .id();
    let rest = played.rest.clone();
    let joints = app
        .world_mut()
        .run_system_once(move |mut commands: Commands| {
            bevy_quat_anim::retarget::spawn_skeleton(&mut commands, root, &rest)
        })
        .map_err(|e| e.to_string())?;
    let mut records = Vec::with_capacity(frames);
    for frame in 0..frames {
        app.update();
        let world = app.world();
        let time = world
            .get::<AnimationClock>(root)
            .map_or(0.0, |clock| clock.time);
        let at = |j: usize| {
            world
                .get::<GlobalTransform>(joints[j])
                .copied()
                .unwrap_or_default()
        };
        let sole = |side: usize| {
            let g = at(feet[side]);
            let heel = soles[side].first().map_or(g.translation(), |&p| {
                g.transform_point(bevy::math::Vec3::from(p))
            });
            let toe = soles[side]
                .get(1)
                .map_or(heel, |&p| g.transform_point(bevy::math::Vec3::from(p)));
            [heel, toe]
        };
        records.push(FrameRecord {
            transition: None,
            state: None,
            time,
            elapsed: (frame + 1) as f32 / 60.0,
            root: at(hips).translation(),
            left_foot: at(feet[0]).translation(),
            right_foot: at(feet[1]).translation(),
            left_heel_toe: sole(0),
            right_heel_toe: sole(1),
            ground: None,
            joints: joints
                .iter()
                .zip(&played.rest.names)
                .map(|(&e, name)| {
                    let at = world.get::<GlobalTransform>(e).copied().unwrap_or_default();
                    (name.clone(), at.translation())
                })
                .collect(),
        });
    }
    Ok(records)
}
