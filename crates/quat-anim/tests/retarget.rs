//! Retargeting: an A-pose arm driving a T-pose arm worked by hand; properties over random
//! poses (a skeleton onto itself is the identity; onto a copy with other local axes, other
//! proportions and another facing, every joint lands where the source's does, scaled);
//! foot locking offline and live on a take whose planted feet slide; the ground; errors.

mod common;

use common::*;
use proptest::prelude::*;
use quat_anim::humanoid::{BoneRole, HumanoidMap};
use quat_anim::pose::{Affine3, JointTransform, LocalPose, local_to_model};
use quat_anim::retarget::{FootLock, LiveFeet, Retarget, RetargetError, Side, stances};
use quat_anim::skeleton::Skeleton;
use quat_anim::{Quat, Vec3};

/// The test figure's joints: name, parent, offset. Facing +Z, left +X, standing on y = 0
/// (ankles 7 cm up), arms straight out (a T-pose).
const FIGURE: [(&str, Option<usize>, [f32; 3]); 19] = [
    ("pelvis", None, [0.0, 0.95, 0.0]),
    ("spine", Some(0), [0.0, 0.1, 0.0]),
    ("chest", Some(1), [0.0, 0.2, 0.0]),
    ("neck", Some(2), [0.0, 0.25, 0.0]),
    ("head", Some(3), [0.0, 0.1, 0.0]),
    ("l_shoulder", Some(2), [0.05, 0.2, 0.0]),
    ("l_upper_arm", Some(5), [0.12, 0.0, 0.0]),
    ("l_forearm", Some(6), [0.28, 0.0, 0.0]),
    ("l_hand", Some(7), [0.25, 0.0, 0.0]),
    ("r_shoulder", Some(2), [-0.05, 0.2, 0.0]),
    ("r_upper_arm", Some(9), [-0.12, 0.0, 0.0]),
    ("r_forearm", Some(10), [-0.28, 0.0, 0.0]),
    ("r_hand", Some(11), [-0.25, 0.0, 0.0]),
    ("l_thigh", Some(0), [0.09, -0.05, 0.0]),
    ("l_shin", Some(13), [0.0, -0.42, 0.0]),
    ("l_foot", Some(14), [0.0, -0.41, 0.0]),
    ("r_thigh", Some(0), [-0.09, -0.05, 0.0]),
    ("r_shin", Some(16), [0.0, -0.42, 0.0]),
    ("r_foot", Some(17), [0.0, -0.41, 0.0]),
];
const L_UPPER_ARM: usize = 6;
const L_FOREARM: usize = 7;
const L_THIGH: usize = 13;
const L_SHIN: usize = 14;
const L_FOOT: usize = 15;
const R_THIGH: usize = 16;
const R_SHIN: usize = 17;
const R_FOOT: usize = 18;

/// The figure with each offset transformed by `offset`.
fn figure(offset: impl Fn(usize, Vec3) -> Vec3) -> Skeleton {
    Skeleton {
        names: FIGURE.iter().map(|j| j.0.to_owned()).collect(),
        parents: FIGURE.iter().map(|j| j.1).collect(),
        rest: LocalPose::from_joints(FIGURE.iter().enumerate().map(|(i, j)| JointTransform {
            translation: offset(i, Vec3::from_array(j.2)),
            ..JointTransform::IDENTITY
        })),
    }
}

fn t_pose() -> Skeleton {
    figure(|_, o| o)
}

/// The figure with its left arm hanging 45° below the horizontal (an A-pose).
fn a_pose() -> Skeleton {
    let down = Quat::from_axis_angle(Vec3::Z, (-45f32).to_radians());
    figure(|i, o| {
        if matches!(i, L_FOREARM | 8) {
            down.rotate_vector(o)
        } else {
            o
        }
    })
}

fn map(skeleton: &Skeleton) -> HumanoidMap {
    HumanoidMap::auto(skeleton.names.iter().map(String::as_str)).0
}

fn retarget(source: &Skeleton, target: &Skeleton) -> Retarget {
    Retarget::new(source, &map(source), target, &map(target)).unwrap()
}

fn model(skeleton: &Skeleton, pose: &LocalPose) -> Vec<Affine3> {
    let mut out = vec![Affine3::IDENTITY; pose.len()];
    local_to_model(pose, &skeleton.parents, &Affine3::IDENTITY, &mut out).unwrap();
    out
}

/// `source` posed by `pose` onto `target`: the target's pose and model transforms.
fn transfer(retarget: &Retarget, target: &Skeleton, pose: &LocalPose) -> (LocalPose, Vec<Affine3>) {
    let mut scratch = retarget.scratch();
    let mut out = target.rest.clone();
    retarget.transfer(pose, &mut scratch, &mut out).unwrap();
    let m = model(target, &out);
    (out, m)
}

#[test]
fn an_a_pose_arm_drives_a_t_pose_arm_worked_by_hand() {
    let (source, target) = (a_pose(), t_pose());
    let retarget = retarget(&source, &target);
    // The source's arm at rest hangs 45° down: the target's turns from straight out to
    // there, −45° about z, and its forearm (already aligned with the upper arm) does not bend.
    let (out, m) = transfer(&retarget, &target, &source.rest);
    let down = Quat::from_axis_angle(Vec3::Z, (-45f32).to_radians());
    assert_rotation_eq!(out.rotations()[L_UPPER_ARM], down, 1e-5);
    assert_rotation_eq!(out.rotations()[L_FOREARM], Quat::IDENTITY, 1e-5);
    let elbow = m[L_FOREARM].translation - m[L_UPPER_ARM].translation;
    assert_vec3_eq!(elbow, down.rotate_vector(Vec3::new(0.28, 0.0, 0.0)), 1e-5);
    // The source raises its arm 45° (about +z), to straight out: the target's is at rest.
    let mut raised = source.rest.clone();
    raised.rotations_mut()[L_UPPER_ARM] = down.inverse();
    let (out, _) = transfer(&retarget, &target, &raised);
    assert_rotation_eq!(out.rotations()[L_UPPER_ARM], Quat::IDENTITY, 1e-5);
    // Everything else of a rest source is the target's rest.
    for j in (0..FIGURE.len()).filter(|&j| j != L_UPPER_ARM) {
        assert_rotation_eq!(out.rotations()[j], Quat::IDENTITY, 1e-5, "joint {j}");
    }
    assert_eq!(retarget.scale(), 1.0);
}

/// A random pose of the figure: every joint turned, the hips moved.
fn any_pose() -> impl Strategy<Value = (Vec<Quat>, Vec3)> {
    (
        prop::collection::vec(unit_quat(), FIGURE.len()),
        prop::array::uniform3(-2.0f32..2.0).prop_map(Vec3::from_array),
    )
}

fn posed(skeleton: &Skeleton, rotations: &[Quat], hips: Vec3) -> LocalPose {
    let mut pose = skeleton.rest.clone();
    pose.rotations_mut().copy_from_slice(rotations);
    pose.translations_mut()[0] = hips;
    pose
}

proptest! {
    #![proptest_config(config(128))]

    #[test]
    fn a_skeleton_retargeted_onto_itself_keeps_its_pose((rotations, hips) in any_pose()) {
        let figure = t_pose();
        let retarget = retarget(&figure, &figure);
        let pose = posed(&figure, &rotations, hips);
        let (out, _) = transfer(&retarget, &figure, &pose);
        for j in 0..FIGURE.len() {
            assert_rotation_eq!(out.rotations()[j], pose.rotations()[j], 2e-3, "joint {j}");
        }
        assert_vec3_eq!(out.translations()[0], hips, 1e-5);
    }

    /// The target has the source's shape, but every joint its own local axes (rest rotations
    /// with the child offsets turned back, so the rest is the same figure), `k` times the
    /// size, and turned `yaw` at its root: it is turned to face as the source does, and then
    /// every joint lands at k times the source's.
    #[test]
    fn other_axes_proportions_and_facing_come_out_right(
        (rotations, hips) in any_pose(),
        axes in prop::collection::vec(unit_quat(), FIGURE.len()),
        k in 0.5f32..2.0,
        yaw in -3.1f32..3.1,
    ) {
        let source = t_pose();
        let mut target = figure(|_, o| o * k);
        let turn = Quat::from_axis_angle(Vec3::Y, yaw);
        for j in 0..FIGURE.len() {
            let parent_axes = FIGURE[j].1.map_or(Quat::IDENTITY, |p| axes[p]);
            let parent_turn = if j == 0 { turn } else { Quat::IDENTITY };
            let t = target.rest.translations()[j];
            target.rest.translations_mut()[j] = parent_axes.inverse().rotate_vector(t);
            target.rest.rotations_mut()[j] =
                (parent_turn * parent_axes.inverse() * axes[j]).normalize();
        }
        let retarget = retarget(&source, &target);
        prop_assert!((retarget.scale() - k).abs() < 1e-4);
        let pose = posed(&source, &rotations, hips);
        let expected = model(&source, &pose);
        let (_, got) = transfer(&retarget, &target, &pose);
        for j in 0..FIGURE.len() {
            assert_vec3_eq!(got[j].translation, expected[j].translation * k, 2e-4 * k, "joint {j}");
        }
    }
}

#[test]
fn unmapped_joints_keep_their_rest() {
    // A tail the map knows nothing of, hung from the pelvis at a rest turn of its own.
    let source = t_pose();
    let mut target = t_pose();
    let tail_rest = Quat::from_axis_angle(Vec3::X, 2.0);
    target.names.push("tail".into());
    target.parents.push(Some(0));
    let mut joints: Vec<JointTransform> = target.rest.joints().collect();
    joints.push(JointTransform {
        rotation: tail_rest,
        translation: Vec3::new(0.0, 0.0, -0.1),
        ..JointTransform::IDENTITY
    });
    target.rest = LocalPose::from_joints(joints);
    let retarget = retarget(&source, &target);
    assert!(!retarget.driven_joints().any(|j| j == FIGURE.len()));
    let mut pose = source.rest.clone();
    pose.rotations_mut()[0] = Quat::from_axis_angle(Vec3::Y, 1.0);
    let (out, m) = transfer(&retarget, &target, &pose);
    assert_eq!(out.rotations()[FIGURE.len()], tail_rest);
    // It turns with the pelvis it hangs from.
    assert_rotation_eq!(
        m[FIGURE.len()].rotation(),
        pose.rotations()[0] * tail_rest,
        1e-5
    );
}

/// A take of 40 frames at 30 fps whose hips glide forward 3.6 mm a frame, knees bent 50°
/// with the ankles 2 cm above their rest height: both feet planted (and so sliding with the
/// hips) until frame 30, when the left leg lifts.
fn sliding_take(skeleton: &Skeleton) -> Vec<LocalPose> {
    let about_x = |degrees: f32| Quat::from_axis_angle(Vec3::X, degrees.to_radians());
    (0..40)
        .map(|f| {
            let mut pose = skeleton.rest.clone();
            pose.translations_mut()[0] = Vec3::new(0.0, 0.892, 0.0036 * f as f32);
            for (thigh, shin) in [(L_THIGH, L_SHIN), (R_THIGH, R_SHIN)] {
                pose.rotations_mut()[thigh] = about_x(-25.0);
                pose.rotations_mut()[shin] = about_x(50.0);
            }
            if f >= 30 {
                pose.rotations_mut()[L_THIGH] = about_x(-60.0);
            }
            pose
        })
        .collect()
}

/// The largest horizontal distance of `foot` from where it was at `frames.start`.
fn slide(poses: &[Vec<Affine3>], foot: usize, frames: std::ops::Range<usize>) -> f32 {
    let first = poses[frames.start][foot].translation;
    frames
        .map(|f| {
            let d = poses[f][foot].translation - first;
            Vec3::new(d.x, 0.0, d.z).length()
        })
        .fold(0.0, f32::max)
}

#[test]
fn locked_feet_stay_where_their_stance_began_and_ease_out_after_it() {
    let source = t_pose();
    let target = figure(|_, o| o * 1.2);
    let retarget = retarget(&source, &target);
    let take = sliding_take(&source);
    let frame_time = 1.0 / 30.0;
    let models = |poses: &[LocalPose]| -> Vec<Vec<Affine3>> {
        poses.iter().map(|p| model(&target, p)).collect()
    };
    let free = models(&retarget.frames(&take, frame_time, None).unwrap());
    let lock = FootLock::default();
    let locked = models(&retarget.frames(&take, frame_time, Some(&lock)).unwrap());
    // Unlocked, the target's feet slide as the source's do, scaled; locked, they stand.
    assert!(
        slide(&free, L_FOOT, 0..30) > 0.12,
        "{}",
        slide(&free, L_FOOT, 0..30)
    );
    assert!(slide(&locked, L_FOOT, 0..30) < 1e-4);
    assert!(slide(&locked, R_FOOT, 0..40) < 1e-4);
    // Pinned, each foot's sole is put on the ground: the foot pitched 25° (thigh −25°, shin
    // +50°), its heel point 1.2 × 7 cm below the ankle turns with it.
    for foot in [L_FOOT, R_FOOT] {
        let y = locked[10][foot].translation.y;
        assert!((y - 0.084 * 25f32.to_radians().cos()).abs() < 1e-4, "{y}");
        assert!((free[10][foot].translation.y - 0.108).abs() < 1e-3);
    }
    for f in 0..40 {
        // A pinned foot keeps the orientation the motion gives it.
        let (a, b) = (locked[f][R_FOOT].rotation(), free[f][R_FOOT].rotation());
        assert_rotation_eq!(a, b, 1e-4, "frame {f}");
    }
    // After the stance the left foot eases back to the motion over 0.2 s (6 frames): no
    // frame moves it by more than its own motion plus a sixth of the pin's offset.
    let offset = locked[29][L_FOOT].translation - free[29][L_FOOT].translation;
    for f in 30..40 {
        let step = |poses: &[Vec<Affine3>]| {
            poses[f][L_FOOT]
                .translation
                .distance(poses[f - 1][L_FOOT].translation)
        };
        assert!(
            step(&locked) <= step(&free) + offset.length() / 6.0 + 1e-4,
            "frame {f}: {} against {}",
            step(&locked),
            step(&free)
        );
    }
    let after = locked[37][L_FOOT].translation;
    assert_vec3_eq!(after, free[37][L_FOOT].translation, 1e-4);
}

#[test]
fn live_locking_pins_a_planted_foot_as_it_plants() {
    let source = t_pose();
    let target = figure(|_, o| o * 1.2);
    let retarget = retarget(&source, &target);
    let take = sliding_take(&source);
    let lock = FootLock::default();
    let mut feet = LiveFeet::default();
    let mut scratch = retarget.scratch();
    let mut poses = Vec::new();
    for (f, frame) in take.iter().enumerate() {
        let mut out = target.rest.clone();
        retarget
            .live(frame, 1.0 / 30.0, &lock, &mut feet, &mut scratch, &mut out)
            .unwrap();
        assert_eq!(feet.pinned(), [f < 30, true], "frame {f}");
        poses.push(model(&target, &out));
    }
    assert!(slide(&poses, L_FOOT, 0..30) < 1e-4);
    assert!(slide(&poses, R_FOOT, 0..40) < 1e-4);
}

#[test]
fn feet_are_kept_above_the_ground() {
    // The source sinks its hips 20 cm with straight legs: its ankles go 13 cm underground.
    // The target's soles (the ground under its rest ankles) stay on it.
    let source = t_pose();
    let target = figure(|_, o| o * 0.8);
    let retarget = retarget(&source, &target);
    let mut sunk = source.rest.clone();
    sunk.translations_mut()[0] = Vec3::new(0.3, 0.75, 0.0);
    let out = &retarget.frames(&[sunk], 1.0 / 30.0, None).unwrap()[0];
    let m = model(&target, out);
    for foot in [L_FOOT, R_FOOT] {
        assert!(
            (m[foot].translation.y - 0.07 * 0.8).abs() < 1e-4,
            "{:?}",
            m[foot].translation
        );
    }
    assert!(
        (m[0].translation.y - 0.75 * 0.8).abs() < 1e-5,
        "the hips stay put"
    );
}

#[test]
fn stances_are_runs_near_the_lowest_height() {
    let heights = [
        0.5, 0.1, 0.105, 0.1, 0.1, 0.1, 0.3, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1,
    ];
    assert_eq!(stances(&heights, 0.01, 5), [1..6, 7..13]);
    assert_eq!(stances(&heights, 0.01, 6), vec![7usize..13]);
    assert!(stances(&[], 0.01, 5).is_empty());
}

#[test]
fn skeletons_that_cannot_be_retargeted_say_why() {
    let figure = t_pose();
    let mut no_knee = map(&figure);
    no_knee.joints.remove("l_shin");
    assert_eq!(
        Retarget::new(&figure, &map(&figure), &figure, &no_knee),
        Err(RetargetError::MissingRole {
            side: Side::Target,
            role: BoneRole::LeftShin
        })
    );
    let mut short = figure.clone();
    short.parents.pop();
    let error = Retarget::new(&short, &map(&figure), &figure, &map(&figure)).unwrap_err();
    assert!(
        error.to_string().starts_with("the source skeleton:"),
        "{error}"
    );
    let retarget = retarget(&figure, &figure);
    let mut scratch = retarget.scratch();
    let mut out = LocalPose::identity(3);
    assert!(
        retarget
            .transfer(&figure.rest, &mut scratch, &mut out)
            .is_err()
    );
}
