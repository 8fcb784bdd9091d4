//! Matching two skeletons, once: each role's alignment, the hips' placement, the legs.

use super::humanoid::{BoneRole, HumanoidMap};
use super::pair::{Drive, Leg, Retarget, RetargetError, Side};
use crate::math::{Mat3, Quat, Vec3};
use crate::pose::{Affine3, LegJoints, PoseError};
use crate::skeleton::Skeleton;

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
fn roles(skeleton: &Skeleton, map: &HumanoidMap) -> Roles {
    BoneRole::ALL.map(|role| map.joint(role).and_then(|name| skeleton.index_of(name)))
}

/// Checks a skeleton's shape and its required roles.
fn check(skeleton: &Skeleton, roles: &Roles, side: Side) -> Result<(), RetargetError> {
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
        source: &Skeleton,
        source_map: &HumanoidMap,
        target: &Skeleton,
        target_map: &HumanoidMap,
    ) -> Result<Self, RetargetError> {
        let source = Matched::checked(source, source_map, Side::Source)?;
        let target = Matched::checked(target, target_map, Side::Target)?;
        let (source, target) = (source.modelled()?, target.modelled()?);
        let up = up_role(&source, &target)?;
        let hips_alignment = source.hips_frame(up)? * target.hips_frame(up)?.inverse();
        let drives = drives(&source, &target, target_map, hips_alignment);
        let (s_legs, t_legs) = (source.legs()?, target.legs()?);
        Ok(Self {
            source_names: source.skeleton.names.clone(),
            target_names: target.skeleton.names.clone(),
            source_parents: source.skeleton.parents.clone(),
            source_rest: source.skeleton.rest.clone(),
            target_parents: target.skeleton.parents.clone(),
            target_rest: target.skeleton.rest.clone(),
            drives,
            source_hips: source.joint(BoneRole::Hips),
            target_hips: target.joint(BoneRole::Hips),
            hips_parent_inverse: target.hips_parent_inverse()?,
            scale: t_legs.length / s_legs.length,
            source_hang: s_legs.hang,
            source_ankle: s_legs.ankle,
            target_standing: t_legs.hang + t_legs.ankle,
            legs: target_legs(&source, &target),
        })
    }
}

/// One of the two skeletons as matching reads it: its roles resolved and its rest in model
/// space.
struct Matched<'a> {
    skeleton: &'a Skeleton,
    side: Side,
    roles: Roles,
    model: Vec<Affine3>,
}

/// A skeleton's legs, measured at rest and averaged over the two where it is one figure.
struct Legs {
    /// Both legs' lengths, hip to knee plus knee to ankle, added.
    length: f32,
    /// The hips above the ankles with the legs hanging straight (the hip joints' drop below
    /// the hips, then the legs' lengths).
    hang: f32,
    /// The ankles above the ground at rest.
    ankle: f32,
}

/// Each leg's roles, left then right: thigh, shin, foot, toes.
const LEGS: [[BoneRole; 4]; 2] = {
    use BoneRole::*;
    [
        [LeftThigh, LeftShin, LeftFoot, LeftToes],
        [RightThigh, RightShin, RightFoot, RightToes],
    ]
};

impl<'a> Matched<'a> {
    /// `skeleton`'s roles by `map`, its shape and required roles checked.
    fn checked(
        skeleton: &'a Skeleton,
        map: &HumanoidMap,
        side: Side,
    ) -> Result<Self, RetargetError> {
        let roles = roles(skeleton, map);
        check(skeleton, &roles, side)?;
        Ok(Self {
            skeleton,
            side,
            roles,
            model: Vec::new(),
        })
    }

    /// The same with its rest in model space.
    fn modelled(mut self) -> Result<Self, RetargetError> {
        let side = self.side;
        self.model = self
            .skeleton
            .rest_model()
            .map_err(|error| RetargetError::Skeleton { side, error })?;
        Ok(self)
    }

    /// Where `role`'s joint is at rest, in model space, if the skeleton plays it.
    fn at(&self, role: BoneRole) -> Option<Vec3> {
        self.roles[role as usize].map(|j| self.model[j].translation)
    }

    /// `role`'s joint (0 for a role it does not play: only asked of required ones).
    fn joint(&self, role: BoneRole) -> usize {
        self.roles[role as usize].unwrap_or_default()
    }

    fn degenerate(&self, what: &'static str) -> RetargetError {
        RetargetError::Degenerate {
            side: self.side,
            what,
        }
    }

    /// The body's frame at the hips: up to `up`'s joint, lateral from the right thigh to the
    /// left.
    fn hips_frame(&self, up: BoneRole) -> Result<Quat, RetargetError> {
        let frame_of = || {
            let hips = self.at(BoneRole::Hips)?;
            frame(
                self.at(up)? - hips,
                self.at(BoneRole::LeftThigh)? - self.at(BoneRole::RightThigh)?,
            )
        };
        frame_of().ok_or(self.degenerate("the hips' up and the thighs' line are parallel or zero"))
    }

    /// The legs' measures; legs of no length are an error.
    fn legs(&self) -> Result<Legs, RetargetError> {
        let mut legs = Legs {
            length: 0.0,
            hang: 0.0,
            ankle: 0.0,
        };
        let point = |role| self.at(role).unwrap_or_default();
        for [thigh, shin, foot, _] in LEGS {
            let [t, s, f] = [thigh, shin, foot].map(point);
            let length = t.distance(s) + s.distance(f);
            let drop = point(BoneRole::Hips).y - t.y;
            legs.hang += 0.5 * (drop + length);
            legs.ankle += 0.5 * f.y.max(0.0);
            legs.length += length;
        }
        if legs.length <= f32::EPSILON {
            return Err(self.degenerate("its legs have no length"));
        }
        Ok(legs)
    }

    /// The model transform of the hips' parent, inverted: what places the hips.
    fn hips_parent_inverse(&self) -> Result<Affine3, RetargetError> {
        match self.skeleton.parents[self.joint(BoneRole::Hips)] {
            Some(p) => self.model[p]
                .try_inverse()
                .ok_or(self.degenerate("the hips hang from a singular transform")),
            None => Ok(Affine3::IDENTITY),
        }
    }
}

/// The first of [`UP_ROLES`] both skeletons play; missing, an error on the side that lacks
/// them all.
fn up_role(source: &Matched, target: &Matched) -> Result<BoneRole, RetargetError> {
    UP_ROLES
        .into_iter()
        .find(|&r| source.at(r).is_some() && target.at(r).is_some())
        .ok_or(RetargetError::MissingRole {
            side: if UP_ROLES.iter().any(|&r| source.at(r).is_some()) {
                Side::Target
            } else {
                Side::Source
            },
            role: BoneRole::Neck,
        })
}

/// How each target joint follows its source, its alignment A built down the target's
/// hierarchy from the hips' (see [`Retarget::new`]).
fn drives(
    source: &Matched,
    target: &Matched,
    target_map: &HumanoidMap,
    hips_alignment: Quat,
) -> Vec<Option<Drive>> {
    let skeleton = target.skeleton;
    let mut alignment: Vec<Option<Quat>> = vec![None; skeleton.rest.len()];
    let mut drives = vec![None; skeleton.rest.len()];
    for j in 0..skeleton.rest.len() {
        let inherited = {
            let mut at = skeleton.parents[j];
            loop {
                match at {
                    Some(p) if alignment[p].is_some() => break alignment[p],
                    Some(p) => at = skeleton.parents[p],
                    None => break None,
                }
            }
        };
        alignment[j] = inherited;
        let Some(role) = target_map.role(&skeleton.names[j]) else {
            continue;
        };
        let Some(s_joint) = source.roles[role as usize] else {
            continue;
        };
        if target.roles[role as usize] != Some(j) {
            continue; // A second joint claiming a role the first already plays.
        }
        let a = if role == BoneRole::Hips {
            hips_alignment
        } else {
            let parent = inherited.unwrap_or(hips_alignment);
            match child_role(role).and_then(|c| Some((source.at(c)?, target.at(c)?))) {
                Some((s_child, t_child)) => {
                    let d_t = parent.rotate_vector(t_child - target.model[j].translation);
                    let d_s = s_child - source.model[s_joint].translation;
                    (Quat::from_rotation_arc(d_t, d_s) * parent).normalize()
                }
                None => parent,
            }
        };
        alignment[j] = Some(a);
        drives[j] = Some(Drive {
            source: s_joint,
            source_rest_inverse: source.model[s_joint].rotation().inverse(),
            aligned_rest: (a * target.model[j].rotation()).normalize(),
        });
    }
    drives
}

/// The target's legs: their joints, the source's ankles, and where each sole touches the
/// ground at rest.
fn target_legs(source: &Matched, target: &Matched) -> [Leg; 2] {
    LEGS.map(|[thigh, shin, foot, toes]| {
        let ankle = target.model[target.joint(foot)];
        let inverse = ankle.try_inverse().unwrap_or(Affine3::IDENTITY);
        // The ground under the foot: y = 0, or the ankle's own height for a rest that
        // hangs below the ground (a BVH's), so a sole is never above its ankle.
        let floor = ankle.translation.y.min(0.0);
        let ground = |p: Vec3| inverse.transform_point(Vec3::new(p.x, floor, p.z));
        let toe = target.at(toes).unwrap_or(ankle.translation);
        Leg {
            joints: LegJoints {
                hip: target.joint(thigh),
                knee: target.joint(shin),
                ankle: target.joint(foot),
            },
            source_foot: source.joint(foot),
            sole: [ground(ankle.translation), ground(toe)],
        }
    })
}
