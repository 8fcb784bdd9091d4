//! A skeleton's local pose as columns, one joint's transform, and model-space affines.

use crate::math::{Mat3, Quat, Vec3};

/// One joint's local transform: rotation, translation and scale, applied scale first, then
/// rotation, then translation (as Bevy's `Transform` and glTF's TRS are).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointTransform {
    /// The rotation, unit.
    pub rotation: Quat,
    /// The translation from the parent's origin, in the parent's frame.
    pub translation: Vec3,
    /// The scale per axis.
    pub scale: Vec3,
}

impl JointTransform {
    /// No rotation, no translation, unit scale.
    pub const IDENTITY: Self = Self {
        rotation: Quat::IDENTITY,
        translation: Vec3::ZERO,
        scale: Vec3::ONE,
    };
}

impl Default for JointTransform {
    #[inline]
    fn default() -> Self {
        Self::IDENTITY
    }
}

/// The local transforms of a skeleton's joints, stored as three parallel columns (rotations,
/// translations, scales) so that jobs run over contiguous arrays. The three columns always
/// have the same length, the number of joints.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LocalPose {
    rotations: Vec<Quat>,
    translations: Vec<Vec3>,
    scales: Vec<Vec3>,
}

impl LocalPose {
    /// `len` joints at the identity transform.
    #[must_use]
    pub fn identity(len: usize) -> Self {
        Self {
            rotations: vec![Quat::IDENTITY; len],
            translations: vec![Vec3::ZERO; len],
            scales: vec![Vec3::ONE; len],
        }
    }

    /// A pose of the given joints' transforms, in order.
    #[must_use]
    pub fn from_joints(joints: impl IntoIterator<Item = JointTransform>) -> Self {
        let mut pose = Self::default();
        for joint in joints {
            pose.rotations.push(joint.rotation);
            pose.translations.push(joint.translation);
            pose.scales.push(joint.scale);
        }
        pose
    }

    /// The number of joints.
    #[inline]
    #[must_use]
    pub fn len(&self) -> usize {
        self.rotations.len()
    }

    /// Whether the pose has no joints.
    #[inline]
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.rotations.is_empty()
    }

    /// Grows (with identity transforms) or shrinks the pose to `len` joints.
    pub fn resize(&mut self, len: usize) {
        self.rotations.resize(len, Quat::IDENTITY);
        self.translations.resize(len, Vec3::ZERO);
        self.scales.resize(len, Vec3::ONE);
    }

    /// Joint `joint`'s transform, `None` past the end.
    #[inline]
    #[must_use]
    pub fn joint(&self, joint: usize) -> Option<JointTransform> {
        Some(JointTransform {
            rotation: *self.rotations.get(joint)?,
            translation: self.translations[joint],
            scale: self.scales[joint],
        })
    }

    /// Sets joint `joint`'s transform; does nothing past the end.
    #[inline]
    pub fn set_joint(&mut self, joint: usize, transform: JointTransform) {
        if joint < self.len() {
            self.rotations[joint] = transform.rotation;
            self.translations[joint] = transform.translation;
            self.scales[joint] = transform.scale;
        }
    }

    /// Every joint's transform, in order.
    pub fn joints(&self) -> impl ExactSizeIterator<Item = JointTransform> + '_ {
        (0..self.len()).map(|j| JointTransform {
            rotation: self.rotations[j],
            translation: self.translations[j],
            scale: self.scales[j],
        })
    }

    /// The rotations, one per joint.
    #[inline]
    #[must_use]
    pub fn rotations(&self) -> &[Quat] {
        &self.rotations
    }

    /// The translations, one per joint.
    #[inline]
    #[must_use]
    pub fn translations(&self) -> &[Vec3] {
        &self.translations
    }

    /// The scales, one per joint.
    #[inline]
    #[must_use]
    pub fn scales(&self) -> &[Vec3] {
        &self.scales
    }

    /// The rotations, to edit in place.
    #[inline]
    #[must_use]
    pub fn rotations_mut(&mut self) -> &mut [Quat] {
        &mut self.rotations
    }

    /// The translations, to edit in place.
    #[inline]
    #[must_use]
    pub fn translations_mut(&mut self) -> &mut [Vec3] {
        &mut self.translations
    }

    /// The scales, to edit in place.
    #[inline]
    #[must_use]
    pub fn scales_mut(&mut self) -> &mut [Vec3] {
        &mut self.scales
    }

    /// All three columns at once, to edit in place.
    #[inline]
    #[must_use]
    pub fn columns_mut(&mut self) -> (&mut [Quat], &mut [Vec3], &mut [Vec3]) {
        (
            &mut self.rotations,
            &mut self.translations,
            &mut self.scales,
        )
    }
}

/// A model-space transform: a linear part (rotation times scale, and the shear that
/// non-uniform scale under a rotated parent makes) and a translation, x ↦ `linear`·x +
/// `translation`. Composes exactly as 4x4 affine matrices do, so it equals what a scene
/// graph's propagation computes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Affine3 {
    /// The linear part, row-major (`linear.rows[i][j]` is row i, column j).
    pub linear: Mat3,
    /// The translation.
    pub translation: Vec3,
}

impl Affine3 {
    /// The identity.
    pub const IDENTITY: Self = Self {
        linear: Mat3::IDENTITY,
        translation: Vec3::ZERO,
    };

    /// The affine of a joint's transform: T · R(h) · S, i.e. the columns of R(h) scaled by
    /// the scale's components, and the translation.
    #[inline]
    #[must_use]
    pub fn from_joint(joint: &JointTransform) -> Self {
        let r = joint.rotation.to_rotation_matrix();
        let s = joint.scale;
        Self {
            linear: Mat3::from_cols(r.col(0) * s.x, r.col(1) * s.y, r.col(2) * s.z),
            translation: joint.translation,
        }
    }

    /// `self` after `local`: (A₁, t₁)·(A₂, t₂) = (A₁A₂, A₁t₂ + t₁).
    #[inline]
    #[must_use]
    pub fn mul_affine(&self, local: &Self) -> Self {
        Self {
            linear: self.linear * local.linear,
            translation: self.linear.mul_vec3(local.translation) + self.translation,
        }
    }

    /// The rotation of the linear part, its scale divided out of each column: exact for a
    /// rotation times a per-axis scale (a joint's own T·R·S, or a chain without shear).
    #[must_use]
    pub fn rotation(&self) -> Quat {
        let columns = [0, 1, 2].map(|i| {
            let c = self.linear.col(i);
            c.try_normalize().unwrap_or(c)
        });
        Quat::from_rotation_matrix(&Mat3::from_cols(columns[0], columns[1], columns[2]))
    }

    /// The inverse transform (A⁻¹, −A⁻¹t), `None` where the linear part is singular.
    #[must_use]
    pub fn try_inverse(&self) -> Option<Self> {
        let linear = self.linear.try_inverse()?;
        Some(Self {
            linear,
            translation: -linear.mul_vec3(self.translation),
        })
    }

    /// The image of the point `p`.
    #[inline]
    #[must_use]
    pub fn transform_point(&self, p: Vec3) -> Vec3 {
        self.linear.mul_vec3(p) + self.translation
    }

    /// The largest absolute difference of any entry from `other`'s.
    #[inline]
    #[must_use]
    pub fn max_abs_diff(&self, other: &Self) -> f32 {
        self.linear
            .max_abs_diff(&other.linear)
            .max(self.translation.max_abs_diff(other.translation))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_affine_is_translation_after_rotation_after_scale() {
        // 90° about z, scale (2, 3, 1), at (1, 0, 0): x̂ scales to 2x̂, turns to 2ŷ, moves.
        let joint = JointTransform {
            rotation: Quat::from_axis_angle(Vec3::Z, 90f32.to_radians()),
            translation: Vec3::new(1.0, 0.0, 0.0),
            scale: Vec3::new(2.0, 3.0, 1.0),
        };
        let a = Affine3::from_joint(&joint);
        assert!(
            a.transform_point(Vec3::X)
                .max_abs_diff(Vec3::new(1.0, 2.0, 0.0))
                < 1e-6
        );
        assert!(
            a.transform_point(Vec3::Y)
                .max_abs_diff(Vec3::new(-2.0, 0.0, 0.0))
                < 1e-6
        );
        let twice = a.mul_affine(&a);
        let p = Vec3::new(0.3, -0.2, 0.5);
        let expected = a.transform_point(a.transform_point(p));
        assert!(twice.transform_point(p).max_abs_diff(expected) < 1e-6);
    }

    #[test]
    fn a_pose_keeps_its_columns_the_same_length() {
        let mut pose = LocalPose::identity(2);
        let bent = JointTransform {
            rotation: Quat::from_axis_angle(Vec3::X, 0.5),
            translation: Vec3::Y,
            scale: Vec3::splat(2.0),
        };
        pose.set_joint(1, bent);
        pose.set_joint(7, bent);
        assert_eq!(pose.joint(1), Some(bent));
        assert_eq!(pose.joint(2), None);
        pose.resize(3);
        assert_eq!(pose.joint(2), Some(JointTransform::IDENTITY));
        assert_eq!(LocalPose::from_joints(pose.joints()), pose);
        assert_eq!(
            (
                pose.rotations().len(),
                pose.translations().len(),
                pose.scales().len()
            ),
            (3, 3, 3)
        );
    }
}
