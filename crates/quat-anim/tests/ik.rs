//! The two-bone IK job: hand-worked cases, then properties over random chains and targets
//! (reach, straight towards an unreachable target, the middle joint in the pole's plane,
//! bone lengths kept, continuity as the target crosses the pole's line), and degenerate input.

mod common;

use common::*;
use proptest::prelude::*;
use quat_anim::pose::{
    Affine3, AimIk, AimJoint, JointTransform, LocalPose, POLE_BLEND_SINE, PoseError, TwoBoneIk,
    aim_ik, local_to_model, two_bone_ik,
};
use quat_anim::{Quat, Vec3};

/// `root` and, below it in a line, a joint per `(rotation, offset)`: (pose, parents).
fn line(root: JointTransform, links: &[(Quat, Vec3)]) -> (LocalPose, Vec<Option<usize>>) {
    let joints = links.iter().map(|&(rotation, translation)| JointTransform {
        rotation,
        translation,
        scale: Vec3::ONE,
    });
    let pose = LocalPose::from_joints(std::iter::once(root).chain(joints));
    let parents = (0..pose.len()).map(|i| i.checked_sub(1)).collect();
    (pose, parents)
}

/// A hip → knee → ankle → toe chain below a root joint: (pose, parents). The root places the
/// chain; the toe checks that what hangs below the tip follows it.
fn chain(
    root: JointTransform,
    rotations: [Quat; 3],
    thigh: Vec3,
    shin: Vec3,
) -> (LocalPose, Vec<Option<usize>>) {
    line(
        root,
        &[
            (rotations[0], Vec3::new(0.1, 0.0, 0.0)),
            (rotations[1], thigh),
            (rotations[2], shin),
            (Quat::IDENTITY, Vec3::new(0.0, 0.0, 0.15)),
        ],
    )
}

const HIP: usize = 1;
const KNEE: usize = 2;
const ANKLE: usize = 3;

fn models(pose: &LocalPose, parents: &[Option<usize>]) -> Vec<Affine3> {
    let mut out = vec![Affine3::IDENTITY; pose.len()];
    local_to_model(pose, parents, &Affine3::IDENTITY, &mut out).unwrap();
    out
}

fn job(target: Vec3, pole: Vec3) -> TwoBoneIk {
    TwoBoneIk {
        start: HIP,
        mid: KNEE,
        end: ANKLE,
        target,
        pole,
        weight: 1.0,
        soften: 1.0,
    }
}

/// Solves and returns the new model transforms.
fn solve(pose: &mut LocalPose, parents: &[Option<usize>], job: &TwoBoneIk) -> Vec<Affine3> {
    let before = models(pose, parents);
    two_bone_ik(job, parents, &before, pose).unwrap();
    models(pose, parents)
}

/// The chain at rest: hip at (0.1, 0, 0), thigh and shin 0.5 straight down.
fn straight_leg() -> (LocalPose, Vec<Option<usize>>) {
    chain(
        JointTransform::IDENTITY,
        [Quat::IDENTITY; 3],
        Vec3::new(0.0, -0.5, 0.0),
        Vec3::new(0.0, -0.5, 0.0),
    )
}

fn position(models: &[Affine3], joint: usize) -> Vec3 {
    models[joint].translation
}

#[test]
fn a_straight_leg_bends_its_knee_forward_to_reach_a_target_by_hand() {
    // Hip at (0.1, 0, 0), thigh and shin 0.5 down each; the target 0.6 below the hip: by the
    // law of cosines the knee is 0.3 down and 0.4 forward (3-4-5), the ankle on the target.
    let (mut pose, parents) = straight_leg();
    let target = Vec3::new(0.1, -0.6, 0.0);
    let after = solve(&mut pose, &parents, &job(target, Vec3::Z));
    assert_vec3_eq!(position(&after, KNEE), Vec3::new(0.1, -0.3, 0.4), 1e-5);
    assert_vec3_eq!(position(&after, ANKLE), target, 1e-5);
    assert_vec3_eq!(position(&after, HIP), Vec3::new(0.1, 0.0, 0.0), 1e-6);
    // The toe keeps its offset from the ankle, turned with it.
    let toe = (position(&after, 4) - position(&after, ANKLE)).length();
    assert_close!("toe offsets", (toe - 0.15).abs(), toe, 0.15, 1e-5);
}

#[test]
fn weight_zero_and_bad_input_leave_the_pose_finite_and_as_it_was() {
    let (pose, parents) = straight_leg();
    let before = models(&pose, &parents);
    for (what, job) in [
        (
            "weight 0",
            TwoBoneIk {
                weight: 0.0,
                ..job(Vec3::new(0.3, -0.5, 0.0), Vec3::Z)
            },
        ),
        ("NaN target", job(Vec3::new(f32::NAN, 0.0, 0.0), Vec3::Z)),
        (
            "infinite pole",
            job(
                Vec3::new(0.3, -0.5, 0.0),
                Vec3::new(f32::INFINITY, 0.0, 0.0),
            ),
        ),
    ] {
        let mut p = pose.clone();
        let report = two_bone_ik(&job, &parents, &before, &mut p).unwrap();
        assert!(!report.solved, "{what}");
        assert_eq!(p, pose, "{what}");
    }
    // A zero-length shin: nothing to bend.
    let (short, parents) = chain(
        JointTransform::IDENTITY,
        [Quat::IDENTITY; 3],
        Vec3::new(0.0, -0.5, 0.0),
        Vec3::ZERO,
    );
    let mut p = short.clone();
    let m = models(&short, &parents);
    assert!(
        !two_bone_ik(
            &job(Vec3::new(0.5, 0.0, 0.0), Vec3::Z),
            &parents,
            &m,
            &mut p
        )
        .unwrap()
        .solved
    );
    assert_eq!(p, short);
    // Target at the hip, on the pole's line, a zero pole: solved, finite.
    for (what, target, pole) in [
        ("target at the root", Vec3::new(0.1, 0.0, 0.0), Vec3::Z),
        (
            "target on the pole's line",
            Vec3::new(0.1, 0.0, 0.7),
            Vec3::Z,
        ),
        ("zero pole", Vec3::new(0.4, -0.5, 0.0), Vec3::ZERO),
        (
            "straight chain, target on its line",
            Vec3::new(0.1, -0.7, 0.0),
            Vec3::Y,
        ),
    ] {
        let mut p = pose.clone();
        let after = solve(&mut p, &parents, &job(target, pole));
        assert!(after.iter().all(|m| m.translation.is_finite()), "{what}");
        assert!(p.rotations().iter().all(|q| q.is_finite()), "{what}");
        let thigh = (position(&after, KNEE) - position(&after, HIP)).length();
        assert_close!(
            "thigh lengths",
            (thigh - 0.5).abs(),
            thigh,
            0.5,
            1e-4,
            "{what}"
        );
    }
}

#[test]
fn a_chain_that_is_not_one_is_refused() {
    let (mut pose, parents) = straight_leg();
    let m = models(&pose, &parents);
    let wrong = TwoBoneIk {
        start: KNEE,
        mid: HIP,
        ..job(Vec3::ZERO, Vec3::Z)
    };
    assert_eq!(
        two_bone_ik(&wrong, &parents, &m, &mut pose),
        Err(PoseError::NotAChain {
            job: "two_bone_ik",
            joint: HIP,
            ancestor: KNEE
        })
    );
    let past = TwoBoneIk {
        end: 9,
        ..job(Vec3::ZERO, Vec3::Z)
    };
    assert!(matches!(
        two_bone_ik(&past, &parents, &m, &mut pose),
        Err(PoseError::TooShort { .. })
    ));
}

#[test]
fn softening_keeps_the_knee_bent_near_full_extension_and_is_continuous() {
    let (pose, parents) = straight_leg();
    let mut last: Option<Vec3> = None;
    for k in 0..=200 {
        let depth = 0.8 + 0.4 * k as f32 / 200.0; // 0.8 to 1.2 below the hip, through full reach
        let mut p = pose.clone();
        let job = TwoBoneIk {
            soften: 0.9,
            ..job(Vec3::new(0.1, -depth, 0.0), Vec3::Z)
        };
        let after = solve(&mut p, &parents, &job);
        let knee = position(&after, KNEE);
        let reach = (position(&after, ANKLE) - position(&after, HIP)).length();
        assert!(
            reach < 1.0 - 1e-4,
            "never fully straight: {reach} at {depth}"
        );
        if let Some(last) = last {
            assert!((knee - last).length() < 0.01, "a jump at depth {depth}");
        }
        last = Some(knee);
    }
}

/// A random chain: root placement, local rotations, bone vectors 0.2-1.5 long.
fn any_chain() -> impl Strategy<Value = (LocalPose, Vec<Option<usize>>)> {
    (
        unit_quat(),
        any_vec3(),
        [unit_quat(), unit_quat(), unit_quat()],
        unit_dvec3(),
        unit_dvec3(),
        0.2f32..1.5,
        0.2f32..1.5,
    )
        .prop_map(|(root_rotation, root_at, rotations, thigh, shin, a, b)| {
            let root = JointTransform {
                rotation: root_rotation,
                translation: root_at * 0.3,
                scale: Vec3::ONE,
            };
            chain(root, rotations, thigh.as_vec3() * a, shin.as_vec3() * b)
        })
}

proptest! {
    #![proptest_config(config(400))]

    #[test]
    fn a_reachable_target_is_reached_in_the_poles_plane_with_lengths_kept(
        (mut pose, parents) in any_chain(),
        direction in unit_dvec3(),
        reach in 0.05f32..0.95,
        pole in unit_dvec3(),
    ) {
        let before = models(&pose, &parents);
        let (s, m, e) = (position(&before, HIP), position(&before, KNEE), position(&before, ANKLE));
        let (a, b) = ((m - s).length(), (e - m).length());
        let (low, high) = ((a - b).abs(), a + b);
        let distance = low + (high - low) * reach;
        let direction = direction.as_vec3();
        let pole = pole.as_vec3();
        // Away from the pole's line, where the plane is the pole's exactly.
        prop_assume!(direction.cross(pole).length() > 2.0 * POLE_BLEND_SINE);
        let target = s + direction * distance;
        let report = two_bone_ik(&job(target, pole), &parents, &before, &mut pose).unwrap();
        prop_assert!(report.reachable && report.solved);
        let after = models(&pose, &parents);
        let (s2, m2, e2) = (position(&after, HIP), position(&after, KNEE), position(&after, ANKLE));
        let length = a + b;
        prop_assert!((e2 - target).length() < 1e-4 * length.max(1.0), "missed by {}", (e2 - target).length());
        prop_assert!((s2 - s).length() < 1e-5);
        prop_assert!(((m2 - s2).length() - a).abs() < 1e-4 * length.max(1.0));
        prop_assert!(((e2 - m2).length() - b).abs() < 1e-4 * length.max(1.0));
        let normal = direction.cross(pole).normalize();
        prop_assert!(normal.dot(m2 - s2).abs() < 1e-4 * length.max(1.0), "off the plane by {}", normal.dot(m2 - s2));
        // On the pole's side of the line to the target.
        let side = pole - direction * direction.dot(pole);
        prop_assert!(side.dot(m2 - s2) >= -1e-4);
        // The toe still hangs 0.15 from the ankle.
        prop_assert!(((position(&after, 4) - e2).length() - 0.15).abs() < 1e-4);
    }

    #[test]
    fn an_unreachable_target_leaves_the_chain_straight_and_pointing_at_it(
        (mut pose, parents) in any_chain(),
        direction in unit_dvec3(),
        beyond in 1.05f32..3.0,
        pole in unit_dvec3(),
    ) {
        let before = models(&pose, &parents);
        let (s, m, e) = (position(&before, HIP), position(&before, KNEE), position(&before, ANKLE));
        let length = (m - s).length() + (e - m).length();
        let direction = direction.as_vec3();
        let target = s + direction * (length * beyond);
        let report = two_bone_ik(&job(target, pole.as_vec3()), &parents, &before, &mut pose).unwrap();
        prop_assert!(!report.reachable && report.solved);
        let after = models(&pose, &parents);
        let (s2, e2) = (position(&after, HIP), position(&after, ANKLE));
        prop_assert!(((e2 - s2).length() - length).abs() < 1e-4 * length.max(1.0), "not straight");
        prop_assert!((e2 - s2).normalize().cross(direction).length() < 1e-3, "not pointing at it");
        prop_assert!((e2 - s2).dot(direction) > 0.0);
    }

    #[test]
    fn the_knee_swings_round_continuously_as_the_target_crosses_the_poles_line(
        (pose, parents) in any_chain(),
        pole in unit_dvec3(),
        across in unit_dvec3(),
        reach in 0.2f32..0.8,
    ) {
        let before = models(&pose, &parents);
        let (s, m, e) = (position(&before, HIP), position(&before, KNEE), position(&before, ANKLE));
        let (a, b) = ((m - s).length(), (e - m).length());
        let pole = pole.as_vec3();
        let across = across.as_vec3() - pole * pole.dot(across.as_vec3());
        prop_assume!(across.length() > 0.1);
        let across = across.normalize();
        // The one target direction without a bend (1.1° off the pole's line towards the
        // chain's current bend, see POLE_BLEND_SINE) lies on paths heading along that bend:
        // cross the line any other way.
        let bent = (m - s) - pole * pole.dot(m - s);
        prop_assume!(bent.length() > 1e-3 && across.dot(bent.normalize()).abs() < 0.94);
        let distance = (a - b).abs() + ((a + b) - (a - b).abs()) * reach;
        // From 0.2 rad on one side of the pole's line to 0.2 on the other, 4 000 steps.
        let mut last: Option<Vec3> = None;
        let mut worst = 0.0f32;
        for k in 0..=4000 {
            let angle = -0.2 + 0.4 * k as f32 / 4000.0;
            let direction = pole * angle.cos() + across * angle.sin();
            let mut p = pose.clone();
            two_bone_ik(&job(s + direction * distance, pole), &parents, &before, &mut p).unwrap();
            let knee = position(&models(&p, &parents), KNEE);
            if let Some(last) = last {
                worst = worst.max((knee - last).length());
            }
            last = Some(knee);
        }
        // A flip moves the knee by up to twice its height h ≤ a off the line in one step.
        // The swing round the line is fastest where the path passes the bendless direction,
        // at least 0.019 · sin 20° ≈ 0.0065 rad away here: about h / 0.0065 per radian,
        // 0.015 h per 1e-4 rad step.
        prop_assert!(worst < 0.1 * a, "the knee jumped {worst} (thigh {a})");
    }
}

/// A spine → neck → head chain above a random root: (pose, parents); joints 1, 2, 3.
fn neck(
    root: JointTransform,
    rotations: [Quat; 3],
    bones: [Vec3; 3],
) -> (LocalPose, Vec<Option<usize>>) {
    line(root, &[0, 1, 2].map(|i| (rotations[i], bones[i])))
}

fn look(joint: usize, weight: f32) -> AimJoint {
    AimJoint {
        joint,
        forward: Vec3::Z,
        up: Vec3::Y,
        weight,
    }
}

fn model_rotation(models: &[Affine3], joint: usize) -> Quat {
    // No scale in these chains: the linear part is the rotation.
    Quat::from_rotation_matrix(&models[joint].linear)
}

#[test]
fn a_head_turns_to_look_at_a_target_by_hand() {
    // The head at (0, 1.6, 0) faces +z; the target is to its left at (1, 1.6, 0): a quarter
    // turn about +y, the up axis staying up.
    let (mut pose, parents) = neck(
        JointTransform::IDENTITY,
        [Quat::IDENTITY; 3],
        [
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::new(0.0, 0.4, 0.0),
            Vec3::new(0.0, 0.2, 0.0),
        ],
    );
    let before = models(&pose, &parents);
    let chain = [look(3, 1.0)];
    let job = AimIk {
        chain: &chain,
        target: Vec3::new(1.0, 1.6, 0.0),
        up: Vec3::Y,
        limit: std::f32::consts::PI,
    };
    let report = aim_ik(&job, &parents, &before, &mut pose).unwrap();
    assert!(report.solved && report.reachable);
    assert_rotation_eq!(
        pose.rotations()[3],
        Quat::from_axis_angle(Vec3::Y, 90f32.to_radians()),
        1e-5
    );
    // Limited to 30°: a third of the way, and not reachable.
    let (mut limited, _) = neck(
        JointTransform::IDENTITY,
        [Quat::IDENTITY; 3],
        [
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::new(0.0, 0.4, 0.0),
            Vec3::new(0.0, 0.2, 0.0),
        ],
    );
    let job = AimIk {
        limit: 30f32.to_radians(),
        ..job
    };
    assert!(
        !aim_ik(&job, &parents, &before, &mut limited)
            .unwrap()
            .reachable
    );
    assert_rotation_eq!(
        limited.rotations()[3],
        Quat::from_axis_angle(Vec3::Y, 30f32.to_radians()),
        1e-5
    );
}

#[test]
fn aim_with_bad_input_is_finite_and_leaves_the_pose() {
    let (pose, parents) = neck(
        JointTransform::IDENTITY,
        [Quat::IDENTITY; 3],
        [Vec3::Y, Vec3::Y, Vec3::Y],
    );
    let before = models(&pose, &parents);
    let chain = [look(1, 0.5), look(2, 0.5), look(3, 1.0)];
    let head = before[3].translation;
    for (what, target, up) in [
        ("NaN target", Vec3::new(f32::NAN, 0.0, 0.0), Vec3::Y),
        ("infinite up", Vec3::X, Vec3::new(0.0, f32::INFINITY, 0.0)),
    ] {
        let mut p = pose.clone();
        let job = AimIk {
            chain: &chain,
            target,
            up,
            limit: 1.0,
        };
        assert!(
            !aim_ik(&job, &parents, &before, &mut p).unwrap().solved,
            "{what}"
        );
        assert_eq!(p, pose, "{what}");
    }
    // The target at the head, up along the aim, zero weights: finite.
    for (target, up, weight) in [
        (head, Vec3::Y, 1.0),
        (head + Vec3::Y, Vec3::Y, 1.0),
        (Vec3::X * 5.0, Vec3::Y, 0.0),
    ] {
        let mut p = pose.clone();
        let chain = [look(1, weight), look(2, weight), look(3, weight)];
        aim_ik(
            &AimIk {
                chain: &chain,
                target,
                up,
                limit: 3.0,
            },
            &parents,
            &before,
            &mut p,
        )
        .unwrap();
        assert!(p.rotations().iter().all(|q| q.is_finite()));
    }
    let wrong = [look(3, 1.0), look(1, 1.0)];
    let mut p = pose.clone();
    assert_eq!(
        aim_ik(
            &AimIk {
                chain: &wrong,
                target: Vec3::X,
                up: Vec3::Y,
                limit: 1.0
            },
            &parents,
            &before,
            &mut p
        ),
        Err(PoseError::NotAChain {
            job: "aim_ik",
            joint: 1,
            ancestor: 3
        })
    );
}

fn any_neck() -> impl Strategy<Value = (LocalPose, Vec<Option<usize>>)> {
    (
        unit_quat(),
        any_vec3(),
        [unit_quat(), unit_quat(), unit_quat()],
        [any_vec3(), any_vec3(), any_vec3()],
    )
        .prop_map(|(root_rotation, root_at, rotations, bones)| {
            let root = JointTransform {
                rotation: root_rotation,
                translation: root_at * 0.3,
                scale: Vec3::ONE,
            };
            neck(root, rotations, bones.map(|b| b * 0.05))
        })
}

proptest! {
    #![proptest_config(config(400))]

    #[test]
    fn the_heads_forward_ends_on_the_target_up_in_the_plane_turns_within_the_limit(
        (mut pose, parents) in any_neck(),
        target in any_vec3(),
        up in unit_dvec3(),
        spine in 0.0f32..1.0,
        limit in 0.05f32..3.0,
    ) {
        let before = models(&pose, &parents);
        let up = up.as_vec3();
        let chain = [look(1, spine), look(2, spine), look(3, 1.0)];
        let job = AimIk { chain: &chain, target, up, limit: std::f32::consts::PI };
        let mut limited = pose.clone();
        aim_ik(&job, &parents, &before, &mut pose).unwrap();
        let after = models(&pose, &parents);
        let head = after[3].translation;
        prop_assume!((target - head).length() > 0.1);
        let aim = (target - head).normalize();
        let forward = model_rotation(&after, 3).rotate_vector(Vec3::Z);
        prop_assert!(forward.dot(aim) > 1.0 - 1e-5, "the head looks {} rad off", forward.dot(aim).min(1.0).acos());
        // Its up axis in the half plane of the aim and the reference up.
        let flat_up = up - aim * aim.dot(up);
        prop_assume!(flat_up.length() > 0.1);
        let head_up = model_rotation(&after, 3).rotate_vector(Vec3::Y);
        prop_assert!(head_up.dot(aim.cross(flat_up.normalize())).abs() < 1e-4);
        prop_assert!(head_up.dot(flat_up) > 0.0);
        // The base of the chain does not move; the joints keep their distances.
        prop_assert!((after[1].translation - before[1].translation).length() < 1e-5);
        for j in 2..4 {
            let (was, is) = (before[j].translation - before[j - 1].translation, after[j].translation - after[j - 1].translation);
            prop_assert!((was.length() - is.length()).abs() < 1e-5);
        }
        // With a limit, no joint turns more than it from its input (in model space).
        let job = AimIk { limit, ..job };
        aim_ik(&job, &parents, &before, &mut limited).unwrap();
        let after = models(&limited, &parents);
        for link in &chain {
            let j = link.joint;
            // A joint's own turn is its model rotation's change less its parent's.
            let parent = parents[j].unwrap();
            let own = |m: &[Affine3]| model_rotation(m, parent).conjugate() * model_rotation(m, j);
            let turned = own(&before).angle_between(own(&after));
            prop_assert!(turned <= limit + 1e-4, "joint {j} turned {turned} > {limit}");
        }
    }
}
