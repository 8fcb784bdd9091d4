//! The pose jobs against naive formulations written here: tracks sampled one by one, blends
//! summed in f64, additive layers as slerps from the identity, model space as products of
//! nalgebra 4x4 matrices up each joint's chain.

// The naive formulations index joints by number on purpose: they read as the formulas do.
#![allow(clippy::needless_range_loop)]

mod common;

use common::*;
use nalgebra as na;
use proptest::prelude::*;
use quat_anim::pose::{
    self, Affine3, BlendLayer, JointTransform, LocalPose, SamplingContext, first_frame,
    make_additive,
};
use quat_anim::{
    DQuat, Interpolation, JointTracks, Quat, RotationTrack, TrackSet, Vec3, Vec3Interpolation,
    Vec3Track,
};

/// Strictly increasing times from positive gaps, starting anywhere in [-0.5, 0.5].
fn key_times(max_keys: usize) -> impl Strategy<Value = Vec<f32>> {
    (
        -0.5f32..0.5,
        prop::collection::vec(0.05f32..0.6, 1..max_keys),
    )
        .prop_map(|(start, gaps)| {
            gaps.iter()
                .scan(start, |t, gap| {
                    let now = *t;
                    *t += gap;
                    Some(now)
                })
                .collect()
        })
}

/// A joint's tracks: a rotation in any mode, and maybe a translation and a scale.
#[derive(Clone, Debug)]
struct Joint {
    rotation: RotationTrack,
    translation: Option<Vec3Track>,
    scale: Option<Vec3Track>,
}

fn vec3_track<S: Strategy<Value = Vec3>>(values: fn() -> S) -> impl Strategy<Value = Vec3Track> {
    (key_times(6), 0..3usize).prop_flat_map(move |(times, mode)| {
        let mode = [
            Vec3Interpolation::Step,
            Vec3Interpolation::Linear,
            Vec3Interpolation::CubicSpline,
        ][mode];
        let per_key = if mode == Vec3Interpolation::CubicSpline {
            3
        } else {
            1
        };
        let n = times.len() * per_key;
        prop::collection::vec(values(), n)
            .prop_map(move |v| Vec3Track::new(times.clone(), v, mode).unwrap())
    })
}

fn scale_value() -> impl Strategy<Value = Vec3> {
    prop::array::uniform3(0.5f32..2.0).prop_map(Vec3::from_array)
}

fn joint() -> impl Strategy<Value = Joint> {
    let rotation = (key_times(7), 0..6usize).prop_flat_map(|(times, mode)| {
        let mode = Interpolation::ALL[mode];
        let per_key = if mode == Interpolation::CubicSpline {
            3
        } else {
            1
        };
        let n = times.len() * per_key;
        prop::collection::vec(unit_quat(), n)
            .prop_map(move |keys| RotationTrack::new(times.clone(), keys, mode).unwrap())
    });
    (
        rotation,
        prop::option::of(vec3_track(any_vec3)),
        prop::option::of(vec3_track(scale_value)),
    )
        .prop_map(|(rotation, translation, scale)| Joint {
            rotation,
            translation,
            scale,
        })
}

fn pack(joints: &[Joint]) -> TrackSet {
    TrackSet::new(joints.iter().map(|j| JointTracks {
        rotation: &j.rotation,
        translation: j.translation.as_ref(),
        scale: j.scale.as_ref(),
    }))
}

/// A joint transform whose rotation is within 60° of `centre`, in either sign.
fn transform_near(centre: Quat) -> impl Strategy<Value = JointTransform> {
    (
        unit_dvec3(),
        0.0f64..60f64.to_radians(),
        any::<bool>(),
        any_vec3(),
        scale_value(),
    )
        .prop_map(move |(axis, angle, flip, translation, scale)| {
            let q = centre * Quat::from_axis_angle(axis.as_vec3(), angle as f32);
            JointTransform {
                rotation: if flip { -q } else { q },
                translation,
                scale,
            }
        })
}

/// Up to four layers of `joints` joints, with weights, masks (zeros included) and a rest
/// pose, all within 60° of one rotation per joint, so that the naive sum (every rotation put
/// in the first one's hemisphere) is unambiguous.
fn layers(
    joints: usize,
) -> impl Strategy<Value = (Vec<LocalPose>, Vec<f32>, Vec<Vec<f32>>, LocalPose)> {
    prop::collection::vec(unit_quat(), joints).prop_flat_map(move |centres| {
        let pose = |centres: Vec<Quat>| {
            centres
                .into_iter()
                .map(transform_near)
                .collect::<Vec<_>>()
                .prop_map(LocalPose::from_joints)
        };
        let mask = prop::collection::vec(prop_oneof![Just(0.0f32), 0.0f32..1.0, Just(1.0)], joints);
        (
            prop::collection::vec(pose(centres.clone()), 1..5),
            prop::collection::vec(0.0f32..2.0, 4),
            prop::collection::vec(mask, 4),
            pose(centres),
        )
    })
}

proptest! {
    #![proptest_config(config(300))]

    #[test]
    fn sampling_a_set_equals_sampling_each_track(
        joints in prop::collection::vec(joint(), 1..12),
        times in prop::collection::vec(-1.0f32..4.0, 1..8),
    ) {
        let set = pack(&joints);
        let rest = JointTransform {
            rotation: Quat::IDENTITY,
            translation: Vec3::new(0.0, 7.0, 0.0),
            scale: Vec3::splat(3.0),
        };
        let mut pose = LocalPose::from_joints(vec![rest; joints.len()]);
        let mut context = SamplingContext::new(&set);
        for t in times {
            pose::sample(&set, t, &mut context, &mut pose).unwrap();
            for (j, joint) in joints.iter().enumerate() {
                let got = pose.joint(j).unwrap();
                prop_assert_eq!(got.rotation, joint.rotation.sample(t), "joint {} at {}", j, t);
                let translation = joint.translation.as_ref().map_or(rest.translation, |tr| tr.sample(t));
                prop_assert_eq!(got.translation, translation, "joint {} at {}", j, t);
                let scale = joint.scale.as_ref().map_or(rest.scale, |s| s.sample(t));
                prop_assert_eq!(got.scale, scale, "joint {} at {}", j, t);
            }
        }
    }

    #[test]
    fn sampling_listed_tracks_into_their_joints_gives_what_sampling_them_all_gives(
        joints in prop::collection::vec(joint(), 1..12),
        listed in prop::collection::vec(any::<bool>(), 12),
        times in prop::collection::vec(-1.0f32..4.0, 1..8),
    ) {
        let set = pack(&joints);
        let n = joints.len();
        // Each listed track lands on the joint n − 1 − track, past a spare first joint.
        let tracks: Vec<(u32, u32)> = (0..n as u32)
            .filter(|&i| listed[i as usize])
            .map(|i| (i, n as u32 - i))
            .collect();
        let untouched = JointTransform {
            rotation: Quat::from_axis_angle(Vec3::Y, 0.3),
            translation: Vec3::new(0.0, 7.0, 0.0),
            scale: Vec3::splat(3.0),
        };
        let mut all = LocalPose::from_joints(vec![untouched; n]);
        let mut some = LocalPose::from_joints(vec![untouched; n + 1]);
        let (mut all_context, mut some_context) = (SamplingContext::new(&set), SamplingContext::new(&set));
        for t in times {
            pose::sample(&set, t, &mut all_context, &mut all).unwrap();
            pose::sample_tracks(&set, t, &tracks, &mut some_context, &mut some).unwrap();
            for j in 0..=n {
                let track = n - j;
                let expected = if j > 0 && listed[track] { all.joint(track) } else { Some(untouched) };
                prop_assert_eq!(some.joint(j), expected, "joint {} at {}", j, t);
            }
        }
        let past_set = [(n as u32, 0)];
        prop_assert!(pose::sample_tracks(&set, 0.0, &past_set, &mut some_context, &mut some).is_err());
        let past_pose = [(0, n as u32 + 1)];
        prop_assert!(pose::sample_tracks(&set, 0.0, &past_pose, &mut some_context, &mut some).is_err());
    }

    #[test]
    fn blending_onto_the_output_at_listed_joints_is_the_blend_with_it_first(
        (poses, weights, masks, rest) in layers(5),
        additive_weight in 0.0f32..1.5,
        threshold in 0.0f32..0.5,
        listed in prop::collection::vec(any::<bool>(), 5),
    ) {
        let joints = rest.len();
        let under = &masks[0];
        let (base, others) = poses.split_first().unwrap();
        let layers: Vec<BlendLayer> = others
            .iter()
            .enumerate()
            .map(|(l, p)| BlendLayer::new(p, weights[l + 1]).masked(&masks[l + 1]))
            .collect();
        let additive = [BlendLayer::new(&poses[poses.len() - 1], additive_weight)];
        // The general blend, the base first at its joint weights.
        let all: Vec<BlendLayer> = std::iter::once(BlendLayer::new(base, 1.0).masked(under))
            .chain(layers.iter().copied())
            .collect();
        let mut expected = LocalPose::identity(joints);
        pose::blend(&all, &additive, &rest, threshold, &mut expected).unwrap();
        let listed_joints: Vec<u32> = (0..joints as u32).filter(|&j| listed[j as usize]).collect();
        let mut out = base.clone();
        pose::blend_onto(under, &layers, &additive, &rest, threshold, &listed_joints, &mut out).unwrap();
        for j in 0..joints {
            let want = if listed[j] { expected.joint(j) } else { base.joint(j) };
            prop_assert_eq!(out.joint(j), want, "joint {}", j);
        }
        let past = [joints as u32];
        prop_assert!(pose::blend_onto(under, &layers, &additive, &rest, threshold, &past, &mut out).is_err());
    }

    #[test]
    fn blending_equals_the_weighted_sums_in_f64(
        (poses, weights, masks, rest) in layers(5),
        threshold in 0.0f32..0.5,
    ) {
        let joints = rest.len();
        let layers: Vec<BlendLayer> = poses
            .iter()
            .enumerate()
            .map(|(l, p)| {
                let layer = BlendLayer::new(p, weights[l]);
                if l % 2 == 1 { layer.masked(&masks[l]) } else { layer }
            })
            .collect();
        let mut out = LocalPose::identity(joints);
        pose::blend(&layers, &[], &rest, threshold, &mut out).unwrap();
        for j in 0..joints {
            // The naive formulation: every contributor, the rest last, in f64.
            let mut contributors: Vec<(JointTransform, f64)> = layers
                .iter()
                .map(|l| {
                    let mask = l.joint_weights.map_or(1.0, |m| m[j]);
                    (l.pose.joint(j).unwrap(), f64::from(l.weight * mask))
                })
                .filter(|(_, w)| *w > 0.0)
                .collect();
            let total: f64 = contributors.iter().map(|(_, w)| w).sum();
            if total < f64::from(threshold) {
                contributors.push((rest.joint(j).unwrap(), f64::from(threshold) - total));
            }
            let total: f64 = contributors.iter().map(|(_, w)| w).sum();
            let got = out.joint(j).unwrap();
            if total < 1e-6 {
                prop_assert_eq!(got, rest.joint(j).unwrap());
                continue;
            }
            let first = contributors[0].0.rotation.as_dquat();
            let mut q = DQuat::ZERO;
            let mut t = [0.0f64; 3];
            let mut s = [0.0f64; 3];
            for (c, w) in &contributors {
                let r = c.rotation.as_dquat();
                q += if r.dot(first) < 0.0 { -r } else { r } * *w;
                for k in 0..3 {
                    t[k] += f64::from(c.translation.to_array()[k]) * w;
                    s[k] += f64::from(c.scale.to_array()[k]) * w;
                }
            }
            let expected = q.normalize().as_quat();
            assert_rotation_eq!(got.rotation, expected, 2e-5, "joint {j}");
            let mean = |v: [f64; 3]| Vec3::new((v[0] / total) as f32, (v[1] / total) as f32, (v[2] / total) as f32);
            assert_vec3_eq!(got.translation, mean(t), 1e-4, "joint {j}");
            assert_vec3_eq!(got.scale, mean(s), 1e-5, "joint {j}");
        }
    }

    #[test]
    fn an_additive_layer_is_the_base_times_a_slerp_from_the_identity(
        base in prop::collection::vec(transform_near(Quat::IDENTITY), 1..6),
        offsets in prop::collection::vec(transform_near(Quat::IDENTITY), 6),
        weight in 0.0f32..1.0,
    ) {
        let joints = base.len();
        let base = LocalPose::from_joints(base);
        let offset = LocalPose::from_joints(offsets.into_iter().take(joints));
        let mut out = LocalPose::identity(joints);
        let layers = [BlendLayer::new(&base, 1.0)];
        pose::blend(&layers, &[BlendLayer::new(&offset, weight)], &base, 0.1, &mut out).unwrap();
        for j in 0..joints {
            let (b, o, got) = (base.joint(j).unwrap(), offset.joint(j).unwrap(), out.joint(j).unwrap());
            let expected = b.rotation * Quat::IDENTITY.slerp(o.rotation, weight);
            assert_rotation_eq!(got.rotation, expected, 1e-5, "joint {j}, weight {weight}");
            assert_vec3_eq!(got.translation, b.translation + o.translation * weight, 1e-5);
            let s = Vec3::ONE.lerp(o.scale, weight);
            let expected = Vec3::new(b.scale.x * s.x, b.scale.y * s.y, b.scale.z * s.z);
            assert_vec3_eq!(got.scale, expected, 1e-5);
        }
    }

    #[test]
    fn an_additive_clip_samples_to_the_source_relative_to_its_reference(
        joints in prop::collection::vec(joint(), 1..8),
        reference in prop::collection::vec(transform_near(Quat::IDENTITY), 8),
        times in prop::collection::vec(-1.0f32..4.0, 1..6),
    ) {
        let set = pack(&joints);
        let reference = LocalPose::from_joints(reference.into_iter().take(joints.len()));
        let additive = make_additive(&set, &reference).unwrap();
        let n = joints.len();
        let (mut source, mut offset) = (LocalPose::identity(n), LocalPose::identity(n));
        let (mut a, mut b) = (SamplingContext::new(&set), SamplingContext::new(&additive));
        for t in times {
            pose::sample(&set, t, &mut a, &mut source).unwrap();
            pose::sample(&additive, t, &mut b, &mut offset).unwrap();
            for j in 0..n {
                let (r, s, o) = (reference.joint(j).unwrap(), source.joint(j).unwrap(), offset.joint(j).unwrap());
                assert_rotation_eq!(o.rotation, r.rotation.inverse() * s.rotation, 2e-5, "joint {j} at {t}");
                if joints[j].translation.is_some() {
                    assert_vec3_eq!(o.translation, s.translation - r.translation, 1e-4, "joint {j} at {t}");
                }
                if joints[j].scale.is_some() {
                    let ratio = Vec3::new(s.scale.x / r.scale.x, s.scale.y / r.scale.y, s.scale.z / r.scale.z);
                    assert_vec3_eq!(o.scale, ratio, 1e-4, "joint {j} at {t}");
                }
            }
        }
        // The first frame is each track's first key.
        let mut first = LocalPose::identity(n);
        first_frame(&set, &mut first).unwrap();
        for (j, joint) in joints.iter().enumerate() {
            prop_assert_eq!(first.rotations()[j], joint.rotation.keys()[0]);
        }
    }

    #[test]
    fn model_space_equals_the_matrix_product_up_each_chain(
        parents in parents(16),
        transforms in prop::collection::vec((unit_quat(), any_vec3(), scale_value()), 16),
        root in (unit_quat(), any_vec3()),
    ) {
        let n = parents.len();
        let pose = LocalPose::from_joints(transforms.iter().take(n).map(|&(rotation, translation, scale)| {
            JointTransform { rotation, translation: translation * 0.1, scale }
        }));
        let root_joint = JointTransform { rotation: root.0, translation: root.1, scale: Vec3::ONE };
        let mut model = vec![Affine3::IDENTITY; n];
        pose::local_to_model(&pose, &parents, &Affine3::from_joint(&root_joint), &mut model).unwrap();
        let matrix = |j: &JointTransform| {
            let q = j.rotation.as_dquat();
            let r = na::UnitQuaternion::from_quaternion(na::Quaternion::new(q.w, q.x, q.y, q.z));
            let [tx, ty, tz] = j.translation.to_array().map(f64::from);
            let [sx, sy, sz] = j.scale.to_array().map(f64::from);
            na::Matrix4::new_translation(&na::Vector3::new(tx, ty, tz))
                * r.to_homogeneous()
                * na::Matrix4::new_nonuniform_scaling(&na::Vector3::new(sx, sy, sz))
        };
        for j in 0..n {
            // The naive formulation: walk up to the root, multiplying on the left.
            let mut m = matrix(&pose.joint(j).unwrap());
            let mut at = j;
            while let Some(p) = parents[at] {
                m = matrix(&pose.joint(p).unwrap()) * m;
                at = p;
            }
            m = matrix(&root_joint) * m;
            let got = &model[j];
            for r in 0..3 {
                for c in 0..3 {
                    let diff = (f64::from(got.linear.rows[r][c]) - m[(r, c)]).abs();
                    prop_assert!(diff < 1e-4, "joint {} linear[{}][{}]: {} vs {}", j, r, c, got.linear.rows[r][c], m[(r, c)]);
                }
                let diff = (f64::from(got.translation.to_array()[r]) - m[(r, 3)]).abs();
                prop_assert!(diff < 1e-4, "joint {} translation[{}]: {:?} vs {}", j, r, got.translation, m[(r, 3)]);
            }
        }
    }
}
