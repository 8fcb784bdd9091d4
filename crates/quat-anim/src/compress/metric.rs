//! The error a compressed clip is held to, as ACL measures it: virtual vertices a fixed
//! distance from each joint along its three axes, in model space, so that an error in a
//! parent counts at every joint below it.

use crate::math::Vec3;
use crate::pose::{Affine3, LocalPose, local_to_model};

/// `pose`'s model transforms into `model` and its virtual vertices into `out`: per joint,
/// its origin moved `distance` along each of its model-space axes (scale included). The
/// parents (each before its children) were checked before any pose was made.
pub(super) fn pose_vertices(
    pose: &LocalPose,
    parents: &[Option<usize>],
    distance: f32,
    model: &mut [Affine3],
    out: &mut Vec<[Vec3; 3]>,
) {
    let _ = local_to_model(pose, parents, &Affine3::IDENTITY, model);
    out.clear();
    out.extend(
        model
            .iter()
            .map(|m| [Vec3::X, Vec3::Y, Vec3::Z].map(|axis| m.transform_point(axis * distance))),
    );
}

/// The source clip at the times its error is measured at: per time, each joint's virtual
/// vertices, and the bounds the encoder prices a channel's error by.
pub(super) struct Reference {
    /// Per time, per joint.
    pub(super) vertices: Vec<Vec<[Vec3; 3]>>,
    /// Per time, per joint: the farthest any virtual vertex of the joint or below it lies
    /// from the joint's origin, an upper bound by the triangle inequality. A rotation error
    /// of chord c (|q − q'|) at the joint moves none of them more than 2c times it.
    pub(super) reach: Vec<Vec<f32>>,
    /// Per time, per joint: the largest scale of its parent's model transform (1 for a
    /// root), what a translation error is multiplied by in model space.
    pub(super) parent_scale: Vec<Vec<f32>>,
}

impl Reference {
    /// The reference of `poses` (local, one per time) over `parents` (each before its
    /// children), vertices at `distance`.
    pub(super) fn new(poses: &[LocalPose], parents: &[Option<usize>], distance: f32) -> Self {
        let n = parents.len();
        let mut model = vec![Affine3::IDENTITY; n];
        let mut reference = Self {
            vertices: Vec::with_capacity(poses.len()),
            reach: Vec::with_capacity(poses.len()),
            parent_scale: Vec::with_capacity(poses.len()),
        };
        for pose in poses {
            let mut at = Vec::new();
            pose_vertices(pose, parents, distance, &mut model, &mut at);
            let mut reach: Vec<f32> = at
                .iter()
                .zip(&model)
                .map(|(v, m)| {
                    v.iter()
                        .map(|p| (*p - m.translation).length())
                        .fold(0.0, f32::max)
                })
                .collect();
            for joint in (0..n).rev() {
                if let Some(parent) = parents[joint] {
                    let apart = (model[joint].translation - model[parent].translation).length();
                    reach[parent] = reach[parent].max(apart + reach[joint]);
                }
            }
            let parent_scale = parents
                .iter()
                .map(|p| p.map_or(1.0, |p| largest_scale(&model[p])))
                .collect();
            reference.vertices.push(at);
            reference.reach.push(reach);
            reference.parent_scale.push(parent_scale);
        }
        reference
    }
}

/// The longest column of a transform's linear part: its largest scale.
fn largest_scale(m: &Affine3) -> f32 {
    (0..3).map(|i| m.linear.col(i).length()).fold(0.0, f32::max)
}

/// The largest distance between two sets of virtual vertices, and the joint it is at.
pub(super) fn worst(a: &[[Vec3; 3]], b: &[[Vec3; 3]]) -> (f32, usize) {
    let mut worst = (0.0, 0);
    for (joint, (a, b)) in a.iter().zip(b).enumerate() {
        let d = joint_error(a, b);
        if d > worst.0 {
            worst = (d, joint);
        }
    }
    worst
}

/// The largest distance between one joint's two sets of virtual vertices.
pub(super) fn joint_error(a: &[Vec3; 3], b: &[Vec3; 3]) -> f32 {
    (0..3).map(|i| (a[i] - b[i]).length()).fold(0.0, f32::max)
}
