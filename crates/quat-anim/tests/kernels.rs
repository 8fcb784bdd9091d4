//! The jobs' four-lane kernels against their joint-by-joint references (`pose::scalar`):
//! bit for bit on x86-64, where each kernel keeps its reference's operations in their order,
//! and within 1e-6 elsewhere. Joint counts run past multiples of 4 (a short last block),
//! weights include 0, negatives, NaN and additive weights past 1 (the out-of-line powf
//! lanes), masks include 0, rotations come in both signs; and sampling's four-lane slerps,
//! nlerps and lerps of tracks keyed alike against each track sampled alone.

mod common;

use common::*;
use proptest::prelude::*;
use quat_anim::pose::{self, Affine3, BlendLayer, JointTransform, LocalPose, scalar};
use quat_anim::{Interpolation, Quat, RotationTrack, TrackSet, Vec3, Vec3Interpolation, Vec3Track};

/// A weight: mostly in (0, 2), sometimes exactly 0, 1, negative or NaN.
fn weight() -> impl Strategy<Value = f32> {
    prop_oneof![
        6 => (1u32..2000).prop_map(|k| k as f32 / 1000.0),
        1 => Just(0.0f32),
        1 => Just(1.0f32),
        1 => Just(-0.5f32),
        1 => Just(f32::NAN),
    ]
}

/// A mask entry: 0, 1 or in between.
fn mask_entry() -> impl Strategy<Value = f32> {
    prop_oneof![
        Just(0.0f32),
        Just(1.0f32),
        (1u32..1000).prop_map(|k| k as f32 / 1000.0)
    ]
}

/// Any joint transform: any unit rotation in either sign, any translation, a positive scale.
fn any_joint() -> impl Strategy<Value = JointTransform> {
    (
        unit_quat(),
        any::<bool>(),
        any_vec3(),
        prop::array::uniform3(1u32..400),
    )
        .prop_map(|(q, flip, translation, scale)| JointTransform {
            rotation: if flip { -q } else { q },
            translation,
            scale: Vec3::from_array(scale.map(|k| k as f32 / 100.0)),
        })
}

fn any_pose(joints: usize) -> impl Strategy<Value = LocalPose> {
    prop::collection::vec(any_joint(), joints).prop_map(LocalPose::from_joints)
}

/// A blend's inputs for `joints` joints: up to four override layers and two additive ones,
/// each with a weight and an optional mask, and a rest pose.
#[derive(Clone, Debug)]
struct Inputs {
    overrides: Vec<(LocalPose, f32, Option<Vec<f32>>)>,
    additive: Vec<(LocalPose, f32, Option<Vec<f32>>)>,
    rest: LocalPose,
    output: LocalPose,
    under: Vec<f32>,
}

fn inputs() -> impl Strategy<Value = Inputs> {
    (1usize..14).prop_flat_map(|joints| {
        let layer = move || {
            (
                any_pose(joints),
                weight(),
                prop::option::of(prop::collection::vec(mask_entry(), joints)),
            )
        };
        (
            prop::collection::vec(layer(), 0..5),
            prop::collection::vec(layer(), 0..3),
            any_pose(joints),
            any_pose(joints),
            prop::collection::vec(weight(), joints),
        )
            .prop_map(|(overrides, additive, rest, output, under)| Inputs {
                overrides,
                additive,
                rest,
                output,
                under,
            })
    })
}

fn blend_layers(layers: &[(LocalPose, f32, Option<Vec<f32>>)]) -> Vec<BlendLayer<'_>> {
    layers
        .iter()
        .map(|(pose, w, mask)| match mask {
            Some(mask) => BlendLayer::new(pose, *w).masked(mask),
            None => BlendLayer::new(pose, *w),
        })
        .collect()
}

/// The same bits (NaN with NaN) on x86-64; within 1e-6 elsewhere.
fn same(a: f32, b: f32) -> bool {
    if cfg!(target_arch = "x86_64") {
        a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
    } else {
        (a - b).abs() <= 1e-6 || (a.is_nan() && b.is_nan())
    }
}

fn poses_agree(kernel: &LocalPose, reference: &LocalPose) -> Result<(), TestCaseError> {
    for j in 0..reference.len() {
        let (k, r) = (kernel.joint(j).unwrap(), reference.joint(j).unwrap());
        let pairs = k
            .rotation
            .to_array()
            .into_iter()
            .zip(r.rotation.to_array())
            .chain(
                k.translation
                    .to_array()
                    .into_iter()
                    .zip(r.translation.to_array()),
            )
            .chain(k.scale.to_array().into_iter().zip(r.scale.to_array()));
        for (c, (a, b)) in pairs.enumerate() {
            prop_assert!(
                same(a, b),
                "joint {} component {}: {} against {}",
                j,
                c,
                a,
                b
            );
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(config(400))]

    #[test]
    fn the_blend_kernel_gives_the_reference_blend(
        inputs in inputs(),
        threshold in prop_oneof![Just(0.0f32), (1u32..500).prop_map(|k| k as f32 / 1000.0)],
    ) {
        let (overrides, additive) = (blend_layers(&inputs.overrides), blend_layers(&inputs.additive));
        let mut kernel = inputs.output.clone();
        let mut reference = inputs.output.clone();
        pose::blend(&overrides, &additive, &inputs.rest, threshold, &mut kernel).unwrap();
        scalar::blend(&overrides, &additive, &inputs.rest, threshold, &mut reference).unwrap();
        poses_agree(&kernel, &reference)?;
    }

    #[test]
    fn the_blend_onto_kernel_gives_the_reference_at_the_listed_joints(
        inputs in inputs(),
        listed in prop::collection::vec(any::<bool>(), 14),
        threshold in prop_oneof![Just(0.0f32), (1u32..500).prop_map(|k| k as f32 / 1000.0)],
    ) {
        let (overrides, additive) = (blend_layers(&inputs.overrides), blend_layers(&inputs.additive));
        let joints: Vec<u32> = (0..inputs.rest.len() as u32).filter(|&j| listed[j as usize]).collect();
        let mut kernel = inputs.output.clone();
        let mut reference = inputs.output.clone();
        let under = &inputs.under;
        pose::blend_onto(under, &overrides, &additive, &inputs.rest, threshold, &joints, &mut kernel).unwrap();
        scalar::blend_onto(under, &overrides, &additive, &inputs.rest, threshold, &joints, &mut reference).unwrap();
        poses_agree(&kernel, &reference)?;
        // The joints not listed are untouched by either.
        for j in (0..inputs.rest.len()).filter(|&j| !listed[j]) {
            prop_assert_eq!(kernel.joint(j), inputs.output.joint(j));
        }
    }

    #[test]
    fn sampling_tracks_keyed_alike_four_at_a_time_gives_each_track_alone(
        keys in prop::collection::vec(prop::collection::vec((unit_quat(), any::<bool>(), any_vec3()), 5), 1..14),
        steps in prop::collection::vec(1u32..400, 4),
        nlerp in any::<bool>(),
        translated in any::<bool>(),
        times in prop::collection::vec(-200i32..1400, 6),
    ) {
        // Tracks of 5 keys on one run of times (any spacing), rotations in both signs by slerp
        // or nlerp, translations by lerp on every track or none: the four-lane forms, from 1 to
        // 13 tracks; sampled before, on, between and past the keys, forward and back.
        let mut at = 0.0f32;
        let key_times: Vec<f32> = std::iter::once(0.0)
            .chain(steps.iter().map(|&s| { at += s as f32 / 100.0; at }))
            .collect();
        let mode = if nlerp { Interpolation::Nlerp } else { Interpolation::Slerp };
        let tracks: Vec<(RotationTrack, Option<Vec3Track>)> = keys
            .iter()
            .map(|track| {
                let rotations: Vec<Quat> = track.iter().map(|&(q, flip, _)| if flip { -q } else { q }).collect();
                let moves = track.iter().map(|&(_, _, v)| v);
                (
                    RotationTrack::new(key_times.clone(), rotations, mode).unwrap(),
                    translated.then(|| Vec3Track::new(key_times.clone(), moves, Vec3Interpolation::Linear).unwrap()),
                )
            })
            .collect();
        let set = TrackSet::new(tracks.iter().map(|(r, t)| (r, t.as_ref())));
        let mut context = pose::SamplingContext::new(&set);
        let mut sampled = LocalPose::identity(tracks.len());
        let mut seen = times.iter().map(|&k| k as f32 / 100.0).collect::<Vec<_>>();
        seen.push(key_times[2]);
        for t in seen {
            pose::sample(&set, t, &mut context, &mut sampled).unwrap();
            for (j, (rotation, translation)) in tracks.iter().enumerate() {
                let alone = rotation.sample(t).to_array();
                for (c, (a, b)) in sampled.rotations()[j].to_array().into_iter().zip(alone).enumerate() {
                    prop_assert!(same(a, b), "track {} component {} at {}: {} against {}", j, c, t, a, b);
                }
                if let Some(track) = translation {
                    let alone = track.sample(t).to_array();
                    for (a, b) in sampled.translations()[j].to_array().into_iter().zip(alone) {
                        prop_assert!(same(a, b), "track {} translation at {}: {} against {}", j, t, a, b);
                    }
                }
            }
        }
    }

    #[test]
    fn the_local_to_model_kernel_gives_the_reference_transforms(
        parents in parents(19),
        pose in any_pose(19),
        root in any_joint(),
    ) {
        let n = parents.len();
        let pose = LocalPose::from_joints((0..n).map(|j| pose.joint(j).unwrap()));
        let root = Affine3::from_joint(&root);
        let mut kernel = vec![Affine3::IDENTITY; n];
        let mut reference = vec![Affine3::IDENTITY; n];
        pose::local_to_model(&pose, &parents, &root, &mut kernel).unwrap();
        scalar::local_to_model(&pose, &parents, &root, &mut reference).unwrap();
        for j in 0..n {
            let flat = |a: &Affine3| {
                let mut v: Vec<f32> = a.linear.rows.iter().flatten().copied().collect();
                v.extend(a.translation.to_array());
                v
            };
            for (c, (a, b)) in flat(&kernel[j]).into_iter().zip(flat(&reference[j])).enumerate() {
                prop_assert!(same(a, b), "joint {} entry {}: {} against {}", j, c, a, b);
            }
        }
    }
}

#[test]
fn an_additive_weight_past_one_takes_the_power_in_every_lane_it_reaches() {
    // Six joints: the second block is short (two joints, repeated), and the additive
    // layer's mask sends joints 1 and 4 past weight 1, so the out-of-line powf lanes run in
    // both blocks.
    let offset = LocalPose::from_joints((0..6).map(|j| JointTransform {
        rotation: Quat::from_axis_angle(Vec3::new(1.0, j as f32, 2.0).normalize(), 0.4),
        translation: Vec3::new(0.1, 0.0, j as f32),
        scale: Vec3::splat(1.5),
    }));
    let base = LocalPose::from_joints((0..6).map(|j| JointTransform {
        rotation: Quat::from_axis_angle(Vec3::Y, j as f32 * 0.3),
        translation: Vec3::ZERO,
        scale: Vec3::ONE,
    }));
    let mask = [1.0, 2.5, 0.5, 0.0, 1.75, 1.0];
    let rest = LocalPose::identity(6);
    let (mut kernel, mut reference) = (LocalPose::identity(6), LocalPose::identity(6));
    let layers = [BlendLayer::new(&base, 1.0)];
    let additive = [BlendLayer::new(&offset, 1.0).masked(&mask)];
    pose::blend(&layers, &additive, &rest, 0.1, &mut kernel).unwrap();
    scalar::blend(&layers, &additive, &rest, 0.1, &mut reference).unwrap();
    assert_eq!(kernel, reference);
    // Joint 1 at weight 2.5: the base, then 2.5 × 0.4 rad about the offset's axis.
    let expected =
        base.rotations()[1] * Quat::from_axis_angle(Vec3::new(1.0, 1.0, 2.0).normalize(), 1.0);
    assert!(kernel.rotations()[1].angle_between(expected) < 1e-5);
    // Joint 3 is masked out of the additive layer: the base alone (renormalised).
    assert!(kernel.rotations()[3].angle_between(base.rotations()[3]) < 1e-6);
    assert_eq!(kernel.translations()[3], Vec3::ZERO);
}
