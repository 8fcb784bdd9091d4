//! The local-to-model job: a skeleton's model-space transforms in one pass over its joints.

use super::error::{PoseError, require};
use super::local_pose::{Affine3, LocalPose};

/// Computes each joint's model-space transform into `output`: M(j) = M(parent(j)) · L(j),
/// where L(j) = T · R(h) · S is the joint's local transform and a joint without a parent
/// hangs from `root` (the skeleton's own transform; [`Affine3::IDENTITY`] for model space).
/// One pass in index order, which is why parents must come before their children.
///
/// Contract: `parents` has an entry per joint of `pose`, each `None` or an index below the
/// joint's own; `output` holds at least `pose.len()` transforms. No allocation.
///
/// # Errors
/// [`PoseError::TooShort`] when `parents` or `output` is shorter than the pose,
/// [`PoseError::ParentNotBefore`] for a parent at or after its child; nothing is written.
pub fn local_to_model(
    pose: &LocalPose,
    parents: &[Option<usize>],
    root: &Affine3,
    output: &mut [Affine3],
) -> Result<(), PoseError> {
    let joints = pose.len();
    require("local_to_model", "the parents", joints, parents.len())?;
    require("local_to_model", "the output", joints, output.len())?;
    for (joint, parent) in parents[..joints].iter().enumerate() {
        if let Some(parent) = *parent
            && parent >= joint
        {
            return Err(PoseError::ParentNotBefore {
                job: "local_to_model",
                joint,
                parent,
            });
        }
    }
    for (joint, local) in pose.joints().enumerate() {
        let local = Affine3::from_joint(&local);
        output[joint] = match parents[joint] {
            Some(parent) => output[parent].mul_affine(&local),
            None => root.mul_affine(&local),
        };
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{Quat, Vec3};
    use crate::pose::local_pose::JointTransform;

    #[test]
    fn an_arm_by_hand() {
        // Shoulder at (0, 1.5, 0) turned 90° about z; elbow 0.3 along its x; hand 0.25 along
        // the elbow's x, the elbow bent 90° about z too, the hand scaled 2.
        let quarter = Quat::from_axis_angle(Vec3::Z, 90f32.to_radians());
        let pose = LocalPose::from_joints([
            JointTransform {
                rotation: quarter,
                translation: Vec3::new(0.0, 1.5, 0.0),
                scale: Vec3::ONE,
            },
            JointTransform {
                rotation: quarter,
                translation: Vec3::new(0.3, 0.0, 0.0),
                scale: Vec3::ONE,
            },
            JointTransform {
                rotation: Quat::IDENTITY,
                translation: Vec3::new(0.25, 0.0, 0.0),
                scale: Vec3::splat(2.0),
            },
        ]);
        let root = Affine3 {
            translation: Vec3::new(10.0, 0.0, 0.0),
            ..Affine3::IDENTITY
        };
        let mut model = [Affine3::IDENTITY; 3];
        local_to_model(&pose, &[None, Some(0), Some(1)], &root, &mut model).unwrap();
        // The shoulder's x points up: the elbow is 0.3 above it. The elbow's x points to −x:
        // the hand is 0.25 towards −x from the elbow.
        let at = |j: usize| model[j].translation;
        assert!(at(0).max_abs_diff(Vec3::new(10.0, 1.5, 0.0)) < 1e-6);
        assert!(at(1).max_abs_diff(Vec3::new(10.0, 1.8, 0.0)) < 1e-6);
        assert!(at(2).max_abs_diff(Vec3::new(9.75, 1.8, 0.0)) < 1e-6);
        // The hand's own x axis, scaled 2, points to −x.
        let hand_x = model[2].linear.mul_vec3(Vec3::X);
        assert!(hand_x.max_abs_diff(Vec3::new(-2.0, 0.0, 0.0)) < 1e-6);
    }

    #[test]
    fn parents_after_children_and_short_slices_are_refused() {
        let pose = LocalPose::identity(3);
        let mut model = [Affine3::IDENTITY; 3];
        let root = Affine3::IDENTITY;
        assert_eq!(
            local_to_model(&pose, &[None, Some(2), Some(0)], &root, &mut model),
            Err(PoseError::ParentNotBefore {
                job: "local_to_model",
                joint: 1,
                parent: 2
            })
        );
        assert!(local_to_model(&pose, &[None, Some(1), None], &root, &mut model).is_err());
        assert!(local_to_model(&pose, &[None, Some(0)], &root, &mut model).is_err());
        assert!(local_to_model(&pose, &[None; 3], &root, &mut model[..2]).is_err());
    }
}
