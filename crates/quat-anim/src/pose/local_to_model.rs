//! The local-to-model job: a skeleton's model-space transforms in one pass over its joints.

use super::Kernel;
use super::error::{PoseError, require};
use super::local_pose::{Affine3, LocalPose};
use crate::math::lanes::{Block, F32x4, blocks_of, with_block};
use crate::math::{Mat3, Vec3};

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
    local_to_model_by(Kernel::Lanes, pose, parents, root, output)
}

/// [`local_to_model`] by the chosen kernel: the local transforms four joints at a time and
/// each product in four-lane rows, or joint by joint (the reference).
pub(crate) fn local_to_model_by(
    kernel: Kernel,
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
    match kernel {
        Kernel::Lanes => {
            for block in blocks_of(0..joints) {
                let (at, locals) = with_block!(block, b => (b.joints(), local_rows(pose, b)));
                for (lane, (&joint, local)) in at.iter().zip(locals).enumerate() {
                    if lane > 0 && joint == at[lane - 1] {
                        break; // a short block's repeated joint
                    }
                    let parent = parents[joint].map_or(root, |p| &output[p]);
                    output[joint] = compose(parent, local);
                }
            }
        }
        Kernel::Scalar => {
            for (joint, local) in pose.joints().enumerate() {
                let local = Affine3::from_joint(&local);
                output[joint] = match parents[joint] {
                    Some(parent) => output[parent].mul_affine(&local),
                    None => root.mul_affine(&local),
                };
            }
        }
    }
    Ok(())
}

/// Four joints' local transforms T · R(h) · S ([`Affine3::from_joint`]'s products, in its
/// order), computed in structure-of-arrays form and handed back per joint as three rows
/// `[l₀, l₁, l₂, t]` of the 3×4 affine.
#[inline(always)]
fn local_rows(pose: &LocalPose, at: impl Block) -> [[F32x4; 3]; 4] {
    let [w, x, y, z] = at.quats(pose.rotations());
    let [sx, sy, sz] = at.vecs(pose.scales());
    let [tx, ty, tz] = at.vecs(pose.translations());
    // R(h), as `to_rotation_matrix` forms it.
    let (x2, y2, z2) = (x + x, y + y, z + z);
    let (xx, yy, zz) = (x * x2, y * y2, z * z2);
    let (xy, xz, yz) = (x * y2, x * z2, y * z2);
    let (wx, wy, wz) = (w * x2, w * y2, w * z2);
    let one = F32x4::splat(1.0);
    let rows = [
        [(one - (yy + zz)) * sx, (xy - wz) * sy, (xz + wy) * sz, tx],
        [(xy + wz) * sx, (one - (xx + zz)) * sy, (yz - wx) * sz, ty],
        [(xz - wy) * sx, (yz + wx) * sy, (one - (xx + yy)) * sz, tz],
    ]
    .map(F32x4::transpose);
    core::array::from_fn(|lane| [rows[0][lane], rows[1][lane], rows[2][lane]])
}

/// `parent.mul_affine(local)` with `local` as rows `[l₀, l₁, l₂, t]`: row i of the product is
/// a_i0·row₀ + a_i1·row₁ + a_i2·row₂ + (−0, −0, −0, t_i), whose lanes are the scalar form's
/// sums in its order (the −0 adds nothing, not even to a −0), so the same bits.
#[inline(always)]
fn compose(parent: &Affine3, local: [F32x4; 3]) -> Affine3 {
    let a = &parent.linear.rows;
    let t = parent.translation.to_array();
    let row = |i: usize| {
        {
            let s = |j: usize| F32x4::splat(a[i][j]);
            ((s(0) * local[0] + s(1) * local[1]) + s(2) * local[2])
                + F32x4::from_array([-0.0, -0.0, -0.0, t[i]])
        }
        .to_array()
    };
    let rows = [row(0), row(1), row(2)];
    Affine3 {
        linear: Mat3::from_rows(rows.map(|[a, b, c, _]| [a, b, c])),
        translation: Vec3::new(rows[0][3], rows[1][3], rows[2][3]),
    }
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
