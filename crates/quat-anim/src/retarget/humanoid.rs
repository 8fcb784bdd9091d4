//! A humanoid description for retargeting: a small set of standard bone roles, a map from a
//! skeleton's joint names to them, and automatic mapping for the common naming conventions
//! (this project's actor, the CMU database's BVH, Mixamo's `mixamorig:` rigs, Khronos'
//! CesiumMan), with a report of what was not mapped.

use std::collections::BTreeMap;

/// A standard bone of a humanoid: what a joint is, whatever its skeleton calls it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[allow(missing_docs)] // The names say it: the body's bones, each side's arm then leg.
pub enum BoneRole {
    Hips,
    Spine,
    Chest,
    Neck,
    Head,
    LeftShoulder,
    LeftUpperArm,
    LeftForearm,
    LeftHand,
    RightShoulder,
    RightUpperArm,
    RightForearm,
    RightHand,
    LeftThigh,
    LeftShin,
    LeftFoot,
    LeftToes,
    RightThigh,
    RightShin,
    RightFoot,
    RightToes,
}

impl BoneRole {
    /// Every role, body first, then each side's arm and leg.
    pub const ALL: [Self; 21] = [
        Self::Hips,
        Self::Spine,
        Self::Chest,
        Self::Neck,
        Self::Head,
        Self::LeftShoulder,
        Self::LeftUpperArm,
        Self::LeftForearm,
        Self::LeftHand,
        Self::RightShoulder,
        Self::RightUpperArm,
        Self::RightForearm,
        Self::RightHand,
        Self::LeftThigh,
        Self::LeftShin,
        Self::LeftFoot,
        Self::LeftToes,
        Self::RightThigh,
        Self::RightShin,
        Self::RightFoot,
        Self::RightToes,
    ];
}

/// A naming convention [`HumanoidMap::auto`] knows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Convention {
    /// This project's actor: `pelvis`, `l_thigh`, `r_forearm`, ...
    Actor,
    /// The CMU database's BVH: `Hips`, `LeftHip` (the thigh), `LeftCollar`, `LeftShoulder`
    /// (the upper arm), ...
    Cmu,
    /// Mixamo: `mixamorig:Hips`, `mixamorig:LeftUpLeg`, ... (any `prefix:`).
    Mixamo,
    /// Khronos' CesiumMan: `Skeleton_torso_joint_1`, `leg_joint_L_1`, ...
    CesiumMan,
}

/// Each convention's joint names for the roles it has. Where two conventions share a name
/// (`LeftShoulder` is CMU's upper arm and Mixamo's clavicle), the convention decides.
// A table of names, one line a role and its aliases: data, not logic.
fn table(convention: Convention) -> &'static [(&'static str, BoneRole)] {
    use BoneRole::*;
    match convention {
        Convention::Actor => &[
            ("pelvis", Hips),
            ("spine", Spine),
            ("chest", Chest),
            ("neck", Neck),
            ("head", Head),
            ("l_shoulder", LeftShoulder),
            ("l_upper_arm", LeftUpperArm),
            ("l_forearm", LeftForearm),
            ("l_hand", LeftHand),
            ("r_shoulder", RightShoulder),
            ("r_upper_arm", RightUpperArm),
            ("r_forearm", RightForearm),
            ("r_hand", RightHand),
            ("l_thigh", LeftThigh),
            ("l_shin", LeftShin),
            ("l_foot", LeftFoot),
            ("r_thigh", RightThigh),
            ("r_shin", RightShin),
            ("r_foot", RightFoot),
        ],
        Convention::Cmu => &[
            ("Hips", Hips),
            ("lowerback", Spine),
            ("Chest", Chest),
            ("lowerneck", Neck),
            ("Head", Head),
            ("LeftCollar", LeftShoulder),
            ("LeftShoulder", LeftUpperArm),
            ("LeftElbow", LeftForearm),
            ("LeftWrist", LeftHand),
            ("RightCollar", RightShoulder),
            ("RightShoulder", RightUpperArm),
            ("RightElbow", RightForearm),
            ("RightWrist", RightHand),
            ("LeftHip", LeftThigh),
            ("LeftKnee", LeftShin),
            ("LeftAnkle", LeftFoot),
            ("LeftToe", LeftToes),
            ("RightHip", RightThigh),
            ("RightKnee", RightShin),
            ("RightAnkle", RightFoot),
            ("RightToe", RightToes),
        ],
        Convention::Mixamo => &[
            ("Hips", Hips),
            ("Spine", Spine),
            ("Spine1", Chest),
            ("Neck", Neck),
            ("Head", Head),
            ("LeftShoulder", LeftShoulder),
            ("LeftArm", LeftUpperArm),
            ("LeftForeArm", LeftForearm),
            ("LeftHand", LeftHand),
            ("RightShoulder", RightShoulder),
            ("RightArm", RightUpperArm),
            ("RightForeArm", RightForearm),
            ("RightHand", RightHand),
            ("LeftUpLeg", LeftThigh),
            ("LeftLeg", LeftShin),
            ("LeftFoot", LeftFoot),
            ("LeftToeBase", LeftToes),
            ("RightUpLeg", RightThigh),
            ("RightLeg", RightShin),
            ("RightFoot", RightFoot),
            ("RightToeBase", RightToes),
        ],
        Convention::CesiumMan => &[
            ("Skeleton_torso_joint_1", Hips),
            ("Skeleton_torso_joint_2", Spine),
            ("torso_joint_3", Chest),
            ("Skeleton_neck_joint_1", Neck),
            ("Skeleton_neck_joint_2", Head),
            ("Skeleton_arm_joint_L__4_", LeftUpperArm),
            ("Skeleton_arm_joint_L__3_", LeftForearm),
            ("Skeleton_arm_joint_L__2_", LeftHand),
            ("Skeleton_arm_joint_R", RightUpperArm),
            ("Skeleton_arm_joint_R__2_", RightForearm),
            ("Skeleton_arm_joint_R__3_", RightHand),
            ("leg_joint_L_1", LeftThigh),
            ("leg_joint_L_2", LeftShin),
            ("leg_joint_L_3", LeftFoot),
            ("leg_joint_L_5", LeftToes),
            ("leg_joint_R_1", RightThigh),
            ("leg_joint_R_2", RightShin),
            ("leg_joint_R_3", RightFoot),
            ("leg_joint_R_5", RightToes),
        ],
    }
}

/// The role `name` plays in `convention` (Mixamo's names read without their `prefix:`).
fn role_in(convention: Convention, name: &str) -> Option<BoneRole> {
    let name = match convention {
        Convention::Mixamo => name.rsplit_once(':').map_or(name, |(_, bare)| bare),
        _ => name,
    };
    table(convention)
        .iter()
        .find(|(n, _)| *n == name)
        .map(|&(_, role)| role)
}

/// Which joint of a skeleton plays each role: the map retargeting reads. In RON (feature
/// `serde`) it is written from joint names to roles, as a rig's author thinks of it:
/// `{"mixamorig:Hips": Hips, "mixamorig:LeftUpLeg": LeftThigh}`.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(transparent))]
pub struct HumanoidMap {
    /// Joint name → role.
    pub joints: BTreeMap<String, BoneRole>,
}

/// What [`HumanoidMap::auto`] found and did not.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MappingReport {
    /// The convention recognised, if one was.
    pub convention: Option<Convention>,
    /// Roles no joint plays (a convention without shoulders or toes, or joints missing).
    pub unmapped_roles: Vec<BoneRole>,
    /// Joints that play no role (fingers, eyes, twist bones, end sites).
    pub unmapped_joints: Vec<String>,
}

impl HumanoidMap {
    /// The joint playing `role`, if any.
    #[must_use]
    pub fn joint(&self, role: BoneRole) -> Option<&str> {
        self.joints
            .iter()
            .find(|&(_, &r)| r == role)
            .map(|(name, _)| name.as_str())
    }

    /// The role `joint` plays, if any.
    #[must_use]
    pub fn role(&self, joint: &str) -> Option<BoneRole> {
        self.joints.get(joint).copied()
    }

    /// Maps a skeleton's joint `names` by the first convention whose names it carries most
    /// of (Mixamo's after stripping everything up to a `:`), and reports what was left.
    #[must_use]
    pub fn auto<'a>(names: impl IntoIterator<Item = &'a str>) -> (Self, MappingReport) {
        let names: Vec<&str> = names.into_iter().collect();
        // The convention matching the most names; a Mixamo rig must carry a prefix, so CMU's
        // unprefixed `Hips` and `LeftShoulder` are not read as Mixamo's.
        let convention = [
            Convention::Actor,
            Convention::Cmu,
            Convention::Mixamo,
            Convention::CesiumMan,
        ]
        .into_iter()
        .filter(|&c| c != Convention::Mixamo || names.iter().any(|n| n.contains(':')))
        .map(|c| (names.iter().filter(|n| role_in(c, n).is_some()).count(), c))
        .filter(|&(count, _)| count > 0)
        .max_by_key(|&(count, _)| count)
        .map(|(_, c)| c);
        let mut map = Self::default();
        let mut unmapped_joints = Vec::new();
        for &name in &names {
            match convention.and_then(|c| role_in(c, name)) {
                Some(role) if map.joint(role).is_none() => {
                    map.joints.insert(name.to_owned(), role);
                }
                _ => unmapped_joints.push(name.to_owned()),
            }
        }
        let unmapped_roles = BoneRole::ALL
            .into_iter()
            .filter(|&r| map.joint(r).is_none())
            .collect();
        let report = MappingReport {
            convention,
            unmapped_roles,
            unmapped_joints,
        };
        (map, report)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use BoneRole::*;

    #[test]
    fn the_same_name_plays_the_role_its_convention_gives_it() {
        // CMU's LeftShoulder is the upper arm; Mixamo's is the clavicle.
        let (cmu, report) = HumanoidMap::auto(["Hips", "LeftCollar", "LeftShoulder", "LeftHip"]);
        assert_eq!(report.convention, Some(Convention::Cmu));
        assert_eq!(cmu.role("LeftShoulder"), Some(LeftUpperArm));
        let (mixamo, report) = HumanoidMap::auto([
            "mixamorig:Hips",
            "mixamorig:LeftShoulder",
            "mixamorig:LeftArm",
        ]);
        assert_eq!(report.convention, Some(Convention::Mixamo));
        assert_eq!(mixamo.role("mixamorig:LeftShoulder"), Some(LeftShoulder));
        assert_eq!(mixamo.joint(LeftUpperArm), Some("mixamorig:LeftArm"));
    }

    #[test]
    fn the_report_names_what_is_left() {
        let (map, report) = HumanoidMap::auto(["pelvis", "l_thigh", "tail"]);
        assert_eq!(report.convention, Some(Convention::Actor));
        assert_eq!(map.joints.len(), 2);
        assert_eq!(report.unmapped_joints, ["tail"]);
        assert_eq!(report.unmapped_roles.len(), BoneRole::ALL.len() - 2);
        let (none, report) = HumanoidMap::auto(["a", "b"]);
        assert!(none.joints.is_empty() && report.convention.is_none());
        assert_eq!(report.unmapped_joints, ["a", "b"]);
    }
}
