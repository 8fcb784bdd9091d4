//! Retargeting: motion made on one humanoid skeleton played on another, whatever its
//! proportions, rest pose (A-pose or T-pose) or joints' local axes.
//!
//! Both skeletons are read in their model space, +Y up with the ground at y = 0 and each
//! standing on it at rest; their joints are matched by [`BoneRole`] through a
//! [`HumanoidMap`]. A frame is retargeted in three steps:
//!
//! 1. [`Retarget::transfer`]: each mapped joint takes its source's model-space rotation away
//!    from rest, Dₛ = Qₛ·Qₛ₀⁻¹, onto the target's rest aligned to the source's:
//!    Qₜ = Dₛ·A·Qₜ₀, so a bone points where its source points whatever either skeleton's
//!    rest and axes are. Unmapped target joints keep their rest; the hips are placed at the
//!    source's hips scaled by the ratio of the legs' lengths (heights about each skeleton's
//!    standing height, so standing on the ground maps to standing on it).
//! 2. [`Retarget::place_feet`]: each ankle moved to a goal (a locked foot) by
//!    [`two_bone_ik`] on the leg, the foot keeping its orientation,
//!    and lifted where its sole would go below the ground.
//! 3. Where the feet lock: offline, from the whole take's stances ([`Retarget::frames`]);
//!    live, frame by frame ([`Retarget::live`]).
//!
//! ```
//! use quat_anim::humanoid::HumanoidMap;
//! use quat_anim::pose::{JointTransform, LocalPose};
//! use quat_anim::retarget::{Retarget, RestSkeleton};
//! use quat_anim::{Quat, Vec3};
//!
//! // A stick figure and one twice its size, both with the actor's joint names.
//! let figure = |size: f32| {
//!     let joints = [
//!         ("pelvis", None, (0.0, 0.9, 0.0)),
//!         ("chest", Some(0), (0.0, 0.3, 0.0)),
//!         ("neck", Some(1), (0.0, 0.2, 0.0)),
//!         ("l_thigh", Some(0), (0.1, -0.05, 0.0)),
//!         ("l_shin", Some(3), (0.0, -0.4, 0.0)),
//!         ("l_foot", Some(4), (0.0, -0.4, 0.0)),
//!         ("r_thigh", Some(0), (-0.1, -0.05, 0.0)),
//!         ("r_shin", Some(6), (0.0, -0.4, 0.0)),
//!         ("r_foot", Some(7), (0.0, -0.4, 0.0)),
//!     ];
//!     RestSkeleton {
//!         names: joints.iter().map(|j| j.0.to_owned()).collect(),
//!         parents: joints.iter().map(|j| j.1).collect(),
//!         rest: LocalPose::from_joints(joints.iter().map(|&(_, _, (x, y, z))| JointTransform {
//!             translation: Vec3::new(x, y, z) * size,
//!             ..JointTransform::IDENTITY
//!         })),
//!     }
//! };
//! let (small, big) = (figure(1.0), figure(2.0));
//! let (map, _) = HumanoidMap::auto(small.names.iter().map(String::as_str));
//! let retarget = Retarget::new(&small, &map, &big, &map)?;
//! let mut scratch = retarget.scratch();
//! let mut pose = small.rest.clone();
//! pose.rotations_mut()[4] = Quat::from_axis_angle(Vec3::X, 0.5); // bend the left knee
//! let mut out = big.rest.clone();
//! retarget.transfer(&pose, &mut scratch, &mut out)?;
//! assert!(out.rotations()[4].angle_between(pose.rotations()[4]) < 1e-5);
//! assert!((out.translations()[0].y - 1.8).abs() < 1e-5); // the hips scaled with the legs
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use crate::humanoid::{BoneRole, HumanoidMap};
use crate::pose::{Affine3, LocalPose, PoseError, TwoBoneIk, local_to_model, require, two_bone_ik};
use crate::{Mat3, Quat, Vec3};
use std::fmt;
use std::ops::Range;

/// A skeleton as retargeting reads it: joint names, parents (each before its children) and
/// the rest pose, in a model space with +Y up where the skeleton stands on the ground
/// (y = 0) at rest.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RestSkeleton {
    /// Each joint's name, as its [`HumanoidMap`] and its clips call it.
    pub names: Vec<String>,
    /// Each joint's parent, `None` for a root (hung from the model space's origin).
    pub parents: Vec<Option<usize>>,
    /// Each joint's rest transform, local to its parent.
    pub rest: LocalPose,
}

impl RestSkeleton {
    /// The index of the joint called `name`.
    #[must_use]
    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }

    /// The rest pose in model space.
    fn rest_model(&self) -> Result<Vec<Affine3>, PoseError> {
        let mut model = vec![Affine3::IDENTITY; self.rest.len()];
        local_to_model(&self.rest, &self.parents, &Affine3::IDENTITY, &mut model)?;
        Ok(model)
    }
}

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

/// The roles [`Retarget::new`] cannot do without, besides one of [`UP_ROLES`].
const REQUIRED: [BoneRole; 7] = [
    BoneRole::Hips,
    BoneRole::LeftThigh,
    BoneRole::LeftShin,
    BoneRole::LeftFoot,
    BoneRole::RightThigh,
    BoneRole::RightShin,
    BoneRole::RightFoot,
];

/// The roles whose joint gives the body's up from the hips, the first one mapped in both.
const UP_ROLES: [BoneRole; 4] = [
    BoneRole::Neck,
    BoneRole::Head,
    BoneRole::Chest,
    BoneRole::Spine,
];

/// The role a role's bone points to: its direction is the one retargeting matches.
fn child_role(role: BoneRole) -> Option<BoneRole> {
    use BoneRole::*;
    Some(match role {
        Spine => Chest,
        Chest => Neck,
        Neck => Head,
        LeftShoulder => LeftUpperArm,
        LeftUpperArm => LeftForearm,
        LeftForearm => LeftHand,
        RightShoulder => RightUpperArm,
        RightUpperArm => RightForearm,
        RightForearm => RightHand,
        LeftThigh => LeftShin,
        LeftShin => LeftFoot,
        LeftFoot => LeftToes,
        RightThigh => RightShin,
        RightShin => RightFoot,
        RightFoot => RightToes,
        Hips | Head | LeftHand | RightHand | LeftToes | RightToes => return None,
    })
}

/// Each role's joint in one skeleton, by `role as usize`.
type Roles = [Option<usize>; BoneRole::ALL.len()];

/// Resolves a map against a skeleton: a role whose joint the skeleton lacks is unplayed.
fn roles(skeleton: &RestSkeleton, map: &HumanoidMap) -> Roles {
    BoneRole::ALL.map(|role| map.joint(role).and_then(|name| skeleton.index_of(name)))
}

/// Checks a skeleton's shape and its required roles.
fn check(skeleton: &RestSkeleton, roles: &Roles, side: Side) -> Result<(), RetargetError> {
    let joints = skeleton.rest.len();
    let error = |error| RetargetError::Skeleton { side, error };
    for (what, got) in [
        ("the names", skeleton.names.len()),
        ("the parents", skeleton.parents.len()),
    ] {
        if got != joints {
            return Err(error(PoseError::TooShort {
                job: "Retarget::new",
                what,
                needed: joints,
                got,
            }));
        }
    }
    for role in REQUIRED {
        if roles[role as usize].is_none() {
            return Err(RetargetError::MissingRole { side, role });
        }
    }
    Ok(())
}

/// The orthonormal frame whose y is `up` and whose x is `lateral` made perpendicular to it,
/// as a rotation (`None` when they are parallel or zero).
fn frame(up: Vec3, lateral: Vec3) -> Option<Quat> {
    let y = up.try_normalize()?;
    let x = (lateral - y * y.dot(lateral)).try_normalize()?;
    let z = x.cross(y);
    Some(Quat::from_rotation_matrix(&Mat3::from_cols(x, y, z)).normalize())
}

/// How one target joint follows its source: Qₜ = (Qₛ·`source_rest_inverse`)·`aligned_rest`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Drive {
    source: usize,
    /// Qₛ₀⁻¹, the source joint's rest model rotation inverted.
    source_rest_inverse: Quat,
    /// A·Qₜ₀, the target joint's rest model rotation aligned to the source's.
    aligned_rest: Quat,
}

/// One target leg: its joints, the source's ankle, and where its sole touches the ground.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Leg {
    thigh: usize,
    shin: usize,
    foot: usize,
    source_foot: usize,
    /// The ground points under the ankle and under the toes at rest, in the foot's frame.
    sole: [Vec3; 2],
}

/// Two humanoid skeletons matched for retargeting, built once ([`Retarget::new`]) and then
/// shared by every frame and instance: immutable, each call's state in a
/// [`RetargetScratch`] (and, live, a [`LiveFeet`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Retarget {
    source_names: Vec<String>,
    target_names: Vec<String>,
    source_parents: Vec<Option<usize>>,
    source_rest: LocalPose,
    target_parents: Vec<Option<usize>>,
    target_rest: LocalPose,
    /// Per target joint, how it follows its source (`None`: it keeps its rest).
    drives: Vec<Option<Drive>>,
    source_hips: usize,
    target_hips: usize,
    /// The model transform of the target hips' parent, inverted: places the hips.
    hips_parent_inverse: Affine3,
    /// Target leg length over source leg length.
    scale: f32,
    /// The source's hips above its ankles, legs hanging straight.
    source_hang: f32,
    /// The source's ankles above the ground when it stands.
    source_ankle: f32,
    /// The target's hips above the ground when it stands.
    target_standing: f32,
    legs: [Leg; 2],
}

/// What one retargeted frame works in, sized by [`Retarget::scratch`]: the source's and the
/// target's model transforms and the target's model rotations. Reused frame after frame, so
/// a frame allocates nothing.
#[derive(Clone, Debug, Default)]
pub struct RetargetScratch {
    source_model: Vec<Affine3>,
    target_model: Vec<Affine3>,
    target_rotations: Vec<Quat>,
}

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
    /// Matches `source` (mapped by `source_map`) to `target` (by `target_map`): each role's
    /// alignment A, the hips' placement and the legs' ratio. A role either skeleton lacks is
    /// left out (its target joint keeps its rest).
    ///
    /// A is built down the target's hierarchy: the hips' aligns the frames (up: hips to the
    /// first of neck, head, chest, spine; lateral: right thigh to left thigh), so a target
    /// facing another way at rest is turned to face as the source does; every other joint
    /// takes its mapped parent's A, then the shortest arc turning its bone (to its child
    /// role: thigh to shin, shin to foot, upper arm to forearm ...) onto the source's. A joint
    /// without a child role in both keeps its parent's A.
    ///
    /// # Errors
    /// [`RetargetError`]: a skeleton's names, parents and rest of different lengths or
    /// parents after children, a required role unplayed (hips, each leg's thigh, shin and
    /// foot, and one of neck, head, chest or spine in both), legs of no length.
    pub fn new(
        source: &RestSkeleton,
        source_map: &HumanoidMap,
        target: &RestSkeleton,
        target_map: &HumanoidMap,
    ) -> Result<Self, RetargetError> {
        let (s_roles, t_roles) = (roles(source, source_map), roles(target, target_map));
        check(source, &s_roles, Side::Source)?;
        check(target, &t_roles, Side::Target)?;
        let s_model = source
            .rest_model()
            .map_err(|error| RetargetError::Skeleton {
                side: Side::Source,
                error,
            })?;
        let t_model = target
            .rest_model()
            .map_err(|error| RetargetError::Skeleton {
                side: Side::Target,
                error,
            })?;
        let at_s = |role: BoneRole| s_roles[role as usize].map(|j| s_model[j].translation);
        let at_t = |role: BoneRole| t_roles[role as usize].map(|j| t_model[j].translation);
        let joint = |roles: &Roles, role: BoneRole| roles[role as usize].unwrap_or_default();

        let up = UP_ROLES
            .into_iter()
            .find(|&r| at_s(r).is_some() && at_t(r).is_some())
            .ok_or(RetargetError::MissingRole {
                side: if UP_ROLES.iter().any(|&r| at_s(r).is_some()) {
                    Side::Target
                } else {
                    Side::Source
                },
                role: BoneRole::Neck,
            })?;
        let hips_frame = |at: &dyn Fn(BoneRole) -> Option<Vec3>| {
            let hips = at(BoneRole::Hips)?;
            frame(
                at(up)? - hips,
                at(BoneRole::LeftThigh)? - at(BoneRole::RightThigh)?,
            )
        };
        let degenerate = |side, what| RetargetError::Degenerate { side, what };
        let s_frame = hips_frame(&at_s).ok_or(degenerate(
            Side::Source,
            "the hips' up and the thighs' line are parallel or zero",
        ))?;
        let t_frame = hips_frame(&at_t).ok_or(degenerate(
            Side::Target,
            "the hips' up and the thighs' line are parallel or zero",
        ))?;
        let hips_alignment = s_frame * t_frame.inverse();

        // Per target joint, its role's alignment, down the hierarchy.
        let mut alignment: Vec<Option<Quat>> = vec![None; target.rest.len()];
        let mut drives = vec![None; target.rest.len()];
        for j in 0..target.rest.len() {
            let inherited = {
                let mut at = target.parents[j];
                loop {
                    match at {
                        Some(p) if alignment[p].is_some() => break alignment[p],
                        Some(p) => at = target.parents[p],
                        None => break None,
                    }
                }
            };
            let Some(role) = target_map.role(&target.names[j]) else {
                alignment[j] = inherited;
                continue;
            };
            let Some(s_joint) = s_roles[role as usize] else {
                alignment[j] = inherited;
                continue;
            };
            if t_roles[role as usize] != Some(j) {
                alignment[j] = inherited;
                continue; // A second joint claiming a role the first already plays.
            }
            let a = if role == BoneRole::Hips {
                hips_alignment
            } else {
                let parent = inherited.unwrap_or(hips_alignment);
                match child_role(role).and_then(|c| Some((at_s(c)?, at_t(c)?))) {
                    Some((s_child, t_child)) => {
                        let d_t = parent.rotate_vector(t_child - t_model[j].translation);
                        let d_s = s_child - s_model[s_joint].translation;
                        (Quat::from_rotation_arc(d_t, d_s) * parent).normalize()
                    }
                    None => parent,
                }
            };
            alignment[j] = Some(a);
            drives[j] = Some(Drive {
                source: s_joint,
                source_rest_inverse: s_model[s_joint].rotation().inverse(),
                aligned_rest: (a * t_model[j].rotation()).normalize(),
            });
        }

        let leg_length = |at: &dyn Fn(BoneRole) -> Option<Vec3>, side: [BoneRole; 3]| {
            let [thigh, shin, foot] = side.map(|r| at(r).unwrap_or_default());
            thigh.distance(shin) + shin.distance(foot)
        };
        use BoneRole::*;
        let sides = [
            [LeftThigh, LeftShin, LeftFoot, LeftToes],
            [RightThigh, RightShin, RightFoot, RightToes],
        ];
        let mut s_legs = 0.0;
        let mut t_legs = 0.0;
        // Each skeleton's hips above its ankles with the legs hanging straight (the hip
        // joints' drop below the hips, then the legs' lengths), and its ankles above the
        // ground at rest: both averaged over the legs.
        let (mut s_hang, mut t_hang, mut s_ankle, mut t_ankle) = (0.0, 0.0, 0.0, 0.0);
        for [thigh, shin, foot, _] in sides {
            let s_leg = leg_length(&at_s, [thigh, shin, foot]);
            let t_leg = leg_length(&at_t, [thigh, shin, foot]);
            let drop = |at: &dyn Fn(BoneRole) -> Option<Vec3>| {
                at(Hips).unwrap_or_default().y - at(thigh).unwrap_or_default().y
            };
            s_hang += 0.5 * (drop(&at_s) + s_leg);
            t_hang += 0.5 * (drop(&at_t) + t_leg);
            s_ankle += 0.5 * at_s(foot).unwrap_or_default().y.max(0.0);
            t_ankle += 0.5 * at_t(foot).unwrap_or_default().y.max(0.0);
            s_legs += s_leg;
            t_legs += t_leg;
        }
        if s_legs <= f32::EPSILON {
            return Err(degenerate(Side::Source, "its legs have no length"));
        }
        if t_legs <= f32::EPSILON {
            return Err(degenerate(Side::Target, "its legs have no length"));
        }
        let legs = sides.map(|[thigh, shin, foot, toes]| {
            let ankle = t_model[joint(&t_roles, foot)];
            let inverse = ankle.try_inverse().unwrap_or(Affine3::IDENTITY);
            // The ground under the foot: y = 0, or the ankle's own height for a rest that
            // hangs below the ground (a BVH's), so a sole is never above its ankle.
            let floor = ankle.translation.y.min(0.0);
            let ground = |p: Vec3| inverse.transform_point(Vec3::new(p.x, floor, p.z));
            let toe = at_t(toes).unwrap_or(ankle.translation);
            Leg {
                thigh: joint(&t_roles, thigh),
                shin: joint(&t_roles, shin),
                foot: joint(&t_roles, foot),
                source_foot: joint(&s_roles, foot),
                sole: [ground(ankle.translation), ground(toe)],
            }
        });
        let target_hips = joint(&t_roles, Hips);
        let hips_parent_inverse = match target.parents[target_hips] {
            Some(p) => t_model[p].try_inverse().ok_or(degenerate(
                Side::Target,
                "the hips hang from a singular transform",
            ))?,
            None => Affine3::IDENTITY,
        };
        Ok(Self {
            source_names: source.names.clone(),
            target_names: target.names.clone(),
            source_parents: source.parents.clone(),
            source_rest: source.rest.clone(),
            target_parents: target.parents.clone(),
            target_rest: target.rest.clone(),
            drives,
            source_hips: joint(&s_roles, Hips),
            target_hips,
            hips_parent_inverse,
            scale: t_legs / s_legs,
            source_hang: s_hang,
            source_ankle: s_ankle,
            target_standing: t_hang + t_ankle,
            legs,
        })
    }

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

    /// Transfers one source pose onto the target: every mapped joint's model rotation is
    /// Qₜ = Dₛ·A·Qₜ₀ with Dₛ = Qₛ·Qₛ₀⁻¹ (the source joint's rotation away from its rest, in
    /// model space), written as the local rotation P⁻¹·Qₜ under its parent's model rotation
    /// P; unmapped joints get their rest; the hips are placed at s·(the source hips' model
    /// position), s = [`scale`](Self::scale), so strides and hip height follow the legs.
    ///
    /// Contract: `source` holds the source's joints, `target` the target's, and `scratch` is
    /// this retarget's ([`scratch`](Self::scratch)). No allocation. Scale in either skeleton
    /// is carried on joints' rest, not retargeted.
    ///
    /// # Errors
    /// [`PoseError::TooShort`] for a pose or scratch of the wrong size; nothing is written.
    pub fn transfer(
        &self,
        source: &LocalPose,
        scratch: &mut RetargetScratch,
        target: &mut LocalPose,
    ) -> Result<(), PoseError> {
        const JOB: &str = "Retarget::transfer";
        let joints = self.target_parents.len();
        require(JOB, "the target pose", joints, target.len())?;
        require(
            JOB,
            "the source pose",
            self.source_parents.len(),
            source.len(),
        )?;
        require(JOB, "the scratch", joints, scratch.target_rotations.len())?;
        local_to_model(
            source,
            &self.source_parents,
            &Affine3::IDENTITY,
            &mut scratch.source_model,
        )?;
        let (rotations, translations, scales) = target.columns_mut();
        rotations[..joints].copy_from_slice(self.target_rest.rotations());
        translations[..joints].copy_from_slice(self.target_rest.translations());
        scales[..joints].copy_from_slice(self.target_rest.scales());
        let model = &mut scratch.target_rotations;
        for j in 0..joints {
            let parent = self.target_parents[j].map_or(Quat::IDENTITY, |p| model[p]);
            model[j] = match self.drives[j] {
                Some(drive) => {
                    let turned =
                        scratch.source_model[drive.source].rotation() * drive.source_rest_inverse;
                    let q = (turned * drive.aligned_rest).normalize();
                    rotations[j] = (parent.inverse() * q).normalize();
                    q
                }
                None => parent * rotations[j],
            };
        }
        let source_standing = self.source_hang + self.source_ankle;
        let mut hips = scratch.source_model[self.source_hips].translation * self.scale;
        hips.y += self.target_standing - self.scale * source_standing;
        translations[self.target_hips] = self.hips_parent_inverse.transform_point(hips);
        Ok(())
    }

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
            .map(|leg| scratch.target_model[leg.foot].translation))
    }

    /// The height of the lowest point of foot `side`'s sole (the ground points under its
    /// ankle and toes at rest, carried with the foot) in the target's model transforms.
    fn sole_height(&self, side: usize, model: &[Affine3]) -> f32 {
        let leg = &self.legs[side];
        let ankle = model[leg.foot];
        leg.sole
            .iter()
            .map(|&p| ankle.transform_point(p).y)
            .fold(f32::INFINITY, f32::min)
    }

    /// Moves each target ankle (left, right) to its goal, where it has one, by two-bone IK
    /// on the leg (the knee bending in the leg's own plane), then lifts it where its sole
    /// (the ground points under ankle and toes at rest) would be below y = 0. Each foot keeps
    /// its model-space orientation, so a pinned foot stays flat as it was.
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
            let ankle = model[leg.foot];
            let mut goal = goals[side].unwrap_or(ankle.translation);
            if !goal.is_finite() {
                continue;
            }
            let sole = self.sole_height(side, model) + goal.y - ankle.translation.y;
            if sole < 0.0 {
                goal.y -= sole;
            }
            if goal.distance(ankle.translation) <= 1e-6 {
                continue;
            }
            let (hip, knee) = (model[leg.thigh].translation, model[leg.shin].translation);
            let line = (goal - hip).try_normalize().unwrap_or(Vec3::ZERO);
            let bend = knee - hip;
            let job = TwoBoneIk {
                start: leg.thigh,
                mid: leg.shin,
                end: leg.foot,
                target: goal,
                pole: bend - line * line.dot(bend),
                weight: 1.0,
                soften: 1.0,
            };
            feet[side] = Some(ankle.rotation());
            two_bone_ik(&job, &self.target_parents, model, target)?;
        }
        if feet.iter().all(Option::is_none) {
            return Ok(());
        }
        self.target_feet(target, scratch)?;
        for (leg, foot) in self.legs.iter().zip(feet) {
            if let (Some(foot), Some(parent)) = (foot, self.target_parents[leg.foot]) {
                let parent = scratch.target_model[parent].rotation();
                target.rotations_mut()[leg.foot] = (parent.inverse() * foot).normalize();
            }
        }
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
