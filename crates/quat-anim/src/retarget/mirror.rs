//! Left↔right mirroring of a humanoid's poses, joints paired by their bone roles.

use super::humanoid::{BoneRole, HumanoidMap};
use crate::math::{Quat, Vec3};
use crate::pose::{LocalPose, PoseError};
use crate::skeleton::Skeleton;

/// Mirrors a skeleton's poses across its sagittal plane: each joint takes its counterpart's
/// motion (the left thigh the right's, the spine its own) reflected.
///
/// Built once from a skeleton and its [`HumanoidMap`]; [`mirror_pose`](Self::mirror_pose)
/// is the job. The plane's normal is the model axis along which the rest pose's thighs (or
/// else upper arms) lie furthest apart; a skeleton with neither mapped mirrors across x = 0.
#[derive(Clone, Debug, PartialEq)]
pub struct Mirror {
    counterparts: Vec<usize>,
    parents: Vec<Option<usize>>,
    /// Each joint's rest rotation in model space.
    rest_model: Vec<Quat>,
    axis: usize,
}

impl BoneRole {
    /// The same bone on the other side (`LeftThigh` ↔ `RightThigh`); a bone of the body's
    /// middle is its own.
    #[must_use]
    pub fn mirrored(self) -> Self {
        use BoneRole::*;
        match self {
            LeftShoulder => RightShoulder,
            LeftUpperArm => RightUpperArm,
            LeftForearm => RightForearm,
            LeftHand => RightHand,
            RightShoulder => LeftShoulder,
            RightUpperArm => LeftUpperArm,
            RightForearm => LeftForearm,
            RightHand => LeftHand,
            LeftThigh => RightThigh,
            LeftShin => RightShin,
            LeftFoot => RightFoot,
            LeftToes => RightToes,
            RightThigh => LeftThigh,
            RightShin => LeftShin,
            RightFoot => LeftFoot,
            RightToes => LeftToes,
            middle => middle,
        }
    }
}

impl Mirror {
    /// Pairs `skeleton`'s joints by `map`'s roles (a joint without a role, or whose
    /// counterpart's role no joint plays, is its own counterpart) and finds the plane.
    #[must_use]
    pub fn new(skeleton: &Skeleton, map: &HumanoidMap) -> Self {
        let counterparts = skeleton
            .names
            .iter()
            .enumerate()
            .map(|(i, name)| {
                map.role(name)
                    .and_then(|role| map.joint(role.mirrored()))
                    .and_then(|other| skeleton.index_of(other))
                    .unwrap_or(i)
            })
            .collect();
        let rest = skeleton.rest_model().unwrap_or_default();
        let place = |role| {
            let joint = skeleton.index_of(map.joint(role)?)?;
            Some(rest.get(joint)?.translation)
        };
        let apart = [
            (BoneRole::LeftThigh, BoneRole::RightThigh),
            (BoneRole::LeftUpperArm, BoneRole::RightUpperArm),
        ]
        .into_iter()
        .find_map(|(left, right)| Some(place(right)? - place(left)?))
        .unwrap_or(Vec3::X);
        let spread = [apart.x.abs(), apart.y.abs(), apart.z.abs()];
        let axis = (0..3).fold(0, |best, i| if spread[i] > spread[best] { i } else { best });
        Self {
            counterparts,
            parents: skeleton.parents.clone(),
            rest_model: rest.iter().map(|m| m.rotation()).collect(),
            axis,
        }
    }

    /// Joint `joint`'s counterpart (itself for a middle joint).
    #[must_use]
    pub fn counterpart(&self, joint: usize) -> usize {
        self.counterparts.get(joint).copied().unwrap_or(joint)
    }

    /// The model axis (0: x, 1: y, 2: z) normal to the mirror plane.
    #[must_use]
    pub fn axis(&self) -> usize {
        self.axis
    }

    /// `v` reflected in the plane: its component along the axis negated.
    #[must_use]
    pub fn reflect_vector(&self, v: Vec3) -> Vec3 {
        let mut a = [v.x, v.y, v.z];
        a[self.axis] = -a[self.axis];
        Vec3::new(a[0], a[1], a[2])
    }

    /// The rotation M·R(q)·M that a reflection M makes of q's: for q = (w, v), (w, −Mv), so
    /// the axis's own component stays and the other two change sign.
    #[must_use]
    pub fn reflect_rotation(&self, q: Quat) -> Quat {
        let v = self.reflect_vector(q.vector());
        Quat::from_scalar_vector(q.w, -v)
    }

    /// Writes into `output` the mirror image of `input`: joint j's model rotation is
    /// D′·Q₀(j), D′ = M·D(c)·M the reflected change from rest of its counterpart c,
    /// D(c) = Q(c)·Q₀(c)⁻¹ (Q model rotations, Q₀ the rest's); a root's translation is
    /// its counterpart's reflected, any other joint's is its counterpart's offset from its
    /// parent reflected in model space and brought into its own parent's frame; scales are
    /// the counterpart's. For a skeleton whose rest pose is symmetric in the plane, each
    /// joint's model position in `output` is then its counterpart's in `input`, reflected.
    /// Mirroring twice gives `input` back. `scratch` holds `input`'s model rotations.
    ///
    /// Contract: `input`, `output` and `scratch` have the skeleton's joint count; scale is
    /// not mirrored through rotated parents. No allocation.
    ///
    /// # Errors
    /// [`PoseError::TooShort`] for a pose, output or scratch of another length.
    pub fn mirror_pose(
        &self,
        input: &LocalPose,
        scratch: &mut [Quat],
        output: &mut LocalPose,
    ) -> Result<(), PoseError> {
        const JOB: &str = "mirror_pose";
        let joints = self.parents.len();
        crate::pose::require(JOB, "the input", joints, input.len())?;
        crate::pose::require(JOB, "the output", joints, output.len())?;
        crate::pose::require(JOB, "the scratch", joints, scratch.len())?;
        let model_of =
            |scratch: &[Quat], parent: Option<usize>| parent.map_or(Quat::IDENTITY, |p| scratch[p]);
        for j in 0..joints {
            scratch[j] = model_of(scratch, self.parents[j]) * input.rotations()[j];
        }
        // The output's model rotation of joint j, from the input's model rotations alone.
        let mirrored_model = |j: usize| {
            let c = self.counterparts[j];
            let change = scratch[c] * self.rest_model[c].conjugate();
            (self.reflect_rotation(change) * self.rest_model[j]).normalize()
        };
        for j in 0..joints {
            let c = self.counterparts[j];
            let parent_out = self.parents[j].map_or(Quat::IDENTITY, mirrored_model);
            let rotation = (parent_out.conjugate() * mirrored_model(j)).normalize();
            let offset = input.translations()[c];
            let translation = match (self.parents[j], self.parents[c]) {
                (None, _) => self.reflect_vector(offset),
                (Some(_), parent_in) => {
                    let in_model = model_of(scratch, parent_in).rotate_vector(offset);
                    parent_out
                        .conjugate()
                        .rotate_vector(self.reflect_vector(in_model))
                }
            };
            let scale = input.scales()[c];
            output.rotations_mut()[j] = rotation;
            output.translations_mut()[j] = translation;
            output.scales_mut()[j] = scale;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pose::{Affine3, local_to_model};

    /// The walking actor's skeleton (left is −z).
    fn actor() -> Skeleton {
        type Row = (&'static str, Option<usize>, (f32, f32, f32));
        let joints: [Row; 11] = [
            ("pelvis", None, (0.0, 1.04, 0.0)),
            ("spine", Some(0), (0.0, 0.10, 0.0)),
            ("l_shoulder", Some(1), (0.0, 0.19, -0.06)),
            ("l_upper_arm", Some(2), (0.0, 0.0, -0.13)),
            ("r_shoulder", Some(1), (0.0, 0.19, 0.06)),
            ("r_upper_arm", Some(4), (0.0, 0.0, 0.13)),
            ("l_thigh", Some(0), (0.0, -0.06, -0.09)),
            ("l_shin", Some(6), (0.0, -0.46, 0.0)),
            ("r_thigh", Some(0), (0.0, -0.06, 0.09)),
            ("r_shin", Some(8), (0.0, -0.46, 0.0)),
            ("head", Some(1), (0.05, 0.3, 0.0)),
        ];
        Skeleton::from_offsets(
            joints
                .iter()
                .map(|&(n, p, (x, y, z))| (n, p, Vec3::new(x, y, z))),
        )
    }

    fn random_pose(skeleton: &Skeleton, seed: u32) -> LocalPose {
        let mut pose = skeleton.rest.clone();
        let mut s = seed.wrapping_mul(2_654_435_761).wrapping_add(1);
        let mut next = move || {
            s ^= s << 13;
            s ^= s >> 17;
            s ^= s << 5;
            (s as f32 / u32::MAX as f32) * 2.0 - 1.0
        };
        for j in 0..pose.len() {
            let axis = Vec3::new(next(), next(), next());
            pose.rotations_mut()[j] = Quat::from_axis_angle(axis, next() * 2.0);
        }
        pose.translations_mut()[0] = Vec3::new(next(), 1.0 + next() * 0.1, next());
        pose
    }

    fn models(skeleton: &Skeleton, pose: &LocalPose) -> Vec<Affine3> {
        let mut out = vec![Affine3::IDENTITY; pose.len()];
        local_to_model(pose, &skeleton.parents, &Affine3::IDENTITY, &mut out).unwrap();
        out
    }

    #[test]
    fn counterparts_and_plane_come_from_the_roles() {
        let skeleton = actor();
        let (map, _) = HumanoidMap::auto(skeleton.names.iter().map(String::as_str));
        let mirror = Mirror::new(&skeleton, &map);
        assert_eq!(mirror.axis(), 2);
        assert_eq!(mirror.counterpart(6), 8);
        assert_eq!(mirror.counterpart(3), 5);
        assert_eq!(mirror.counterpart(1), 1);
    }

    #[test]
    fn each_joint_lands_where_its_counterpart_was_reflected() {
        let skeleton = actor();
        let (map, _) = HumanoidMap::auto(skeleton.names.iter().map(String::as_str));
        let mirror = Mirror::new(&skeleton, &map);
        let mut scratch = vec![Quat::IDENTITY; skeleton.len()];
        for seed in 0..50 {
            let pose = random_pose(&skeleton, seed);
            let mut out = skeleton.rest.clone();
            mirror.mirror_pose(&pose, &mut scratch, &mut out).unwrap();
            let (before, after) = (models(&skeleton, &pose), models(&skeleton, &out));
            for (j, model) in after.iter().enumerate() {
                let c = mirror.counterpart(j);
                let expected = mirror.reflect_vector(before[c].translation);
                let got = model.translation;
                assert!(
                    (got - expected).length() < 1e-5,
                    "seed {seed}, joint {}: {got:?} against {expected:?}",
                    skeleton.names[j]
                );
            }
            let mut back = skeleton.rest.clone();
            mirror.mirror_pose(&out, &mut scratch, &mut back).unwrap();
            for j in 0..skeleton.len() {
                let (a, b) = (back.rotations()[j], pose.rotations()[j]);
                assert!(a.angle_between(b) < 1e-4, "seed {seed}: twice is not once");
                assert!((back.translations()[j] - pose.translations()[j]).length() < 1e-5);
            }
        }
    }

    #[test]
    fn a_reflected_rotation_is_the_reflected_matrix() {
        let skeleton = actor();
        let (map, _) = HumanoidMap::auto(skeleton.names.iter().map(String::as_str));
        let mirror = Mirror::new(&skeleton, &map);
        let q = Quat::from_axis_angle(Vec3::new(0.3, -0.5, 0.8), 1.1);
        let v = Vec3::new(0.2, 0.7, -0.4);
        // M·R·M·v computed by hand with M = diag(1, 1, −1).
        let expected = mirror.reflect_vector(q.rotate_vector(mirror.reflect_vector(v)));
        let got = mirror.reflect_rotation(q).rotate_vector(v);
        assert!((got - expected).length() < 1e-6, "{got:?} {expected:?}");
    }
}
