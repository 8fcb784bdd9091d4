//! Inertialization over whole poses: the switch continues the source, the offsets are gone at
//! the duration, they never overshoot, interruptions stay continuous, and the frame rate does
//! not matter. Joints move at constant (angular) velocities here, so each case's expected
//! output is known in closed form.

use proptest::prelude::*;
use quat_anim::pose::{Inertialization, LocalPose, PoseError};
use quat_anim::{Quat, Vec3};

/// A joint moving steadily: a rotation turning at `spin` (rad/s, parent frame) from `turn`,
/// and a translation moving at `velocity` from `at`.
#[derive(Clone, Copy, Debug)]
struct Motion {
    turn: Quat,
    spin: Vec3,
    at: Vec3,
    velocity: Vec3,
}

impl Motion {
    fn rotation(&self, t: f32) -> Quat {
        (Quat::from_scaled_axis(self.spin * t) * self.turn).normalize()
    }

    fn translation(&self, t: f32) -> Vec3 {
        self.at + self.velocity * t
    }
}

/// The pose of `motions` at `t`.
fn pose(motions: &[Motion], t: f32) -> LocalPose {
    let mut pose = LocalPose::identity(motions.len());
    let (rotations, translations, _) = pose.columns_mut();
    for (i, m) in motions.iter().enumerate() {
        rotations[i] = m.rotation(t);
        translations[i] = m.translation(t);
    }
    pose
}

fn vec3(range: f32) -> impl Strategy<Value = Vec3> {
    (-range..range, -range..range, -range..range).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

fn motion() -> impl Strategy<Value = Motion> {
    (vec3(2.5), vec3(3.0), vec3(1.0), vec3(2.0)).prop_map(|(turn, spin, at, velocity)| Motion {
        turn: Quat::from_scaled_axis(turn),
        spin,
        at,
        velocity,
    })
}

/// Starts an inertialization from `source` (its poses at the switch, 0, and at −dt) to
/// `target` (likewise) over `duration`.
fn started(source: &[Motion], target: &[Motion], dt: f32, duration: f32) -> Inertialization {
    let mut job = Inertialization::new(source.len());
    let (previous, before) = (pose(source, 0.0), pose(source, -dt));
    let (now, then) = (pose(target, 0.0), pose(target, -dt));
    job.start((&previous, &before), (&now, &then), dt, duration)
        .unwrap();
    job
}

/// The output `t` after the switch, the target moving on.
fn output(job: &Inertialization, target: &[Motion], t: f32) -> LocalPose {
    let mut out = LocalPose::identity(target.len());
    job.apply(t, &pose(target, t), &mut out).unwrap();
    out
}

/// The angle between two rotations, accurate when it is small (acos of a dot is not).
fn rotation_gap(a: Quat, b: Quat) -> f32 {
    let d = a.conjugate() * b;
    2.0 * d.vector().length().atan2(d.w.abs())
}

/// Every joint of `a` within `radians` of `b`'s rotation and `metres` of its translation.
fn poses_within(
    a: &LocalPose,
    b: &LocalPose,
    (radians, metres): (f32, f32),
) -> Result<(), TestCaseError> {
    for i in 0..a.len() {
        let turned = rotation_gap(a.rotations()[i], b.rotations()[i]);
        prop_assert!(turned < radians, "joint {}: {} rad", i, turned);
        let moved = a.translations()[i].max_abs_diff(b.translations()[i]);
        prop_assert!(moved < metres, "joint {}: {} m", i, moved);
    }
    Ok(())
}

proptest! {
    #[test]
    fn at_the_switch_the_output_is_the_sources_pose(
        source in prop::collection::vec(motion(), 1..6),
        target in prop::collection::vec(motion(), 6),
        duration in 0.1f32..0.6,
    ) {
        let target = &target[..source.len()];
        let job = started(&source, target, 1.0 / 60.0, duration);
        let out = output(&job, target, 0.0);
        poses_within(&out, &pose(&source, 0.0), (1e-5 * 4.0, 1e-5))?;
    }

    /// The translation's velocity carries on across the switch but for what the paper drops:
    /// the offset velocity's part across the offset, and its part along it when the offset
    /// was growing (v₀ > 0 is set to 0). Stated: |output′(0) − source′| ≤ |across| +
    /// max(v₀, 0) + 2e-3 m/s (the finite difference's own error).
    #[test]
    fn the_switch_keeps_the_velocity_along_a_shrinking_offset(
        source in prop::collection::vec(motion(), 1..6),
        target in prop::collection::vec(motion(), 6),
    ) {
        let target = &target[..source.len()];
        let dt = 1.0 / 60.0;
        let job = started(&source, target, dt, 0.5);
        let h = 1e-3;
        let (out0, out1) = (output(&job, target, 0.0), output(&job, target, h));
        for i in 0..source.len() {
            let away = source[i].at - target[i].at;
            if away.length() < 1e-2 {
                continue;
            }
            let direction = away.normalize();
            let relative = source[i].velocity - target[i].velocity;
            let along = relative.dot(direction);
            let across = (relative - direction * along).length();
            let velocity = (out1.translations()[i] - out0.translations()[i]) * (1.0 / h);
            let error = (velocity - source[i].velocity).length();
            // The quintic's acceleration over the step h: a₀ ≤ (8|v₀| t₁ + 20 x₀)/t₁².
            let curvature = (8.0 * along.abs() * 0.5 + 20.0 * away.length()) / 0.25 * h;
            prop_assert!(
                error <= across + along.max(0.0) + 2e-3 + curvature,
                "joint {i}: {error} m/s off, across {across}, along {along}"
            );
        }
    }

    #[test]
    fn the_offsets_are_exactly_zero_at_and_after_the_duration_and_never_overshoot(
        source in prop::collection::vec(motion(), 1..6),
        target in prop::collection::vec(motion(), 6),
        duration in 0.1f32..0.6,
    ) {
        let target = &target[..source.len()];
        let job = started(&source, target, 1.0 / 60.0, duration);
        prop_assert!(job.duration() <= duration);
        for t in [job.duration(), job.duration() + 0.01, duration + 1.0] {
            let (out, goal) = (output(&job, target, t), pose(target, t));
            prop_assert_eq!(out.rotations(), goal.rotations());
            prop_assert_eq!(out.translations(), goal.translations());
        }
        // Each translation offset stays on its side of the target (it never passes it); an
        // offset grows past its size at the switch only by what its start velocity carries
        // it over the duration.
        let first = output(&job, target, 0.0);
        let goal0 = pose(target, 0.0);
        for step in 1..60 {
            let t = job.duration() * step as f32 / 60.0;
            let (out, goal) = (output(&job, target, t), pose(target, t));
            for i in 0..source.len() {
                let start = first.translations()[i] - goal0.translations()[i];
                let now = out.translations()[i] - goal.translations()[i];
                // Near the end the size is a few f32 roundings of the quintic's large
                // coefficients: 1e-4 of the offset either side of zero is zero.
                let slack = 1e-4 * start.length_squared() + 1e-9;
                prop_assert!(now.dot(start) >= -slack, "joint {i} crossed its target at {t}");
                let growth = (source[i].velocity - target[i].velocity).length() * duration;
                prop_assert!(now.length() <= start.length() * (1.0 + 1e-4) + growth + 1e-6);
                let turned = rotation_gap(out.rotations()[i], goal.rotations()[i]);
                let turned0 = rotation_gap(first.rotations()[i], goal0.rotations()[i]);
                let spin = (source[i].spin.length() + target[i].spin.length()) * duration;
                prop_assert!(turned <= turned0 + spin + 1e-3, "joint {i}: {turned} > {turned0}");
            }
        }
    }

    /// A second transition started from the first's output at the switch and a frame before:
    /// it starts where the first had got to, the first's decaying offsets included.
    #[test]
    fn an_interruption_starts_from_the_output_and_stays_continuous(
        source in prop::collection::vec(motion(), 1..5),
        middle in prop::collection::vec(motion(), 5),
        last in prop::collection::vec(motion(), 5),
        frames in 2usize..20,
    ) {
        let n = source.len();
        let (middle, last) = (&middle[..n], &last[..n]);
        let dt = 1.0 / 60.0;
        let first = started(&source, middle, dt, 0.5);
        let at = |k: usize| k as f32 * dt;
        let previous = output(&first, middle, at(frames));
        let before = output(&first, middle, at(frames - 1));
        // The last clip, on its own clock from the interruption.
        let shifted: Vec<Motion> = last.to_vec();
        let mut second = Inertialization::new(n);
        second
            .start(
                (&previous, &before),
                (&pose(&shifted, 0.0), &pose(&shifted, -dt)),
                dt,
                0.4,
            )
            .unwrap();
        let out = output(&second, &shifted, 0.0);
        poses_within(&out, &previous, (4e-5, 1e-5))?;
    }

    /// The frame rate only decides when the output is looked at: the same switch seen at 30
    /// and at 60 frames a second gives the same poses at the same times. The step the rates
    /// are taken over matters only to second order: 1/120 s against 1/240 s agree within
    /// 1e-4 m (translations move steadily here) and 2e-3 rad (a rotation offset between two
    /// spinning joints turns about a moving axis, so its rate over a step differs by about
    /// half the step times its angular acceleration, up to some 25 rad/s² for these spins).
    #[test]
    fn the_result_does_not_depend_on_the_frame_rate(
        source in prop::collection::vec(motion(), 1..6),
        target in prop::collection::vec(motion(), 6),
    ) {
        let target = &target[..source.len()];
        let job = started(&source, target, 1.0 / 240.0, 0.5);
        let coarse = started(&source, target, 1.0 / 120.0, 0.5);
        for k in 0..15 {
            let (at_30, at_60) = (k as f32 / 30.0, (2 * k) as f32 / 60.0);
            let (a, b) = (output(&job, target, at_30), output(&job, target, at_60));
            prop_assert_eq!(a.rotations(), b.rotations());
            prop_assert_eq!(a.translations(), b.translations());
            poses_within(&a, &output(&coarse, target, at_30), (2e-2, 1e-4))?;
        }
    }
}

#[test]
fn poses_of_the_wrong_size_are_refused_and_nothing_is_written() {
    let mut job = Inertialization::new(3);
    let (three, two) = (LocalPose::identity(3), LocalPose::identity(2));
    let error = job.start((&three, &two), (&three, &three), 1.0 / 60.0, 0.3);
    assert!(matches!(
        error,
        Err(PoseError::TooShort {
            what: "before_previous",
            needed: 3,
            got: 2,
            ..
        })
    ));
    let mut out = LocalPose::identity(2);
    assert!(job.apply(0.1, &three, &mut out).is_err());
    assert_eq!(out, LocalPose::identity(2));
}

#[test]
fn a_joint_sliding_straight_at_its_target_keeps_its_speed_worked_by_hand() {
    // The source at x = 1 m moving at −2 m/s towards a still target at 0: x₀ = 1, v₀ = −2,
    // t₁ = min(0.5, 5/2) = 0.5, a₀ = (8·2·0.5 − 20)/0.25 = −48 → 0.
    let source = [Motion {
        turn: Quat::IDENTITY,
        spin: Vec3::ZERO,
        at: Vec3::new(1.0, 0.0, 0.0),
        velocity: Vec3::new(-2.0, 0.0, 0.0),
    }];
    let target = [Motion {
        velocity: Vec3::ZERO,
        at: Vec3::ZERO,
        ..source[0]
    }];
    let job = started(&source, &target, 1.0 / 60.0, 0.5);
    let h = 1e-4;
    let x = |t: f32| output(&job, &target, t).translations()[0].x;
    assert!((x(0.0) - 1.0).abs() < 1e-6);
    assert!(
        ((x(h) - x(0.0)) / h + 2.0).abs() < 1e-2,
        "{}",
        (x(h) - x(0.0)) / h
    );
    // With a₀ = 0: A = −(6·(−2)·0.5 + 12)/(2·0.5⁵) = −96, B = (16·(−2)·0.5 + 30)/(2·0.5⁴) =
    // 112, C = −(12·(−2)·0.5 + 20)/(2·0.5³) = −32: x = 1 − 2t − 32t³ + 112t⁴ − 96t⁵ (0 at 0.5).
    let t: f32 = 0.2;
    let expect = 1.0 - 2.0 * t - 32.0 * t.powi(3) + 112.0 * t.powi(4) - 96.0 * t.powi(5);
    assert!((x(t) - expect).abs() < 1e-5, "{} {expect}", x(t));
    assert_eq!(x(0.5), 0.0);
}

proptest! {
    #[test]
    fn remapped_offsets_follow_their_joints_to_their_new_slots(
        source in prop::collection::vec(motion(), 3),
        target in prop::collection::vec(motion(), 3),
        t in 0.0f32..0.4,
    ) {
        let job = started(&source, &target, 1.0 / 240.0, 0.4);
        let before = output(&job, &target, t);
        // Rebound: the old slots 2 and 0 now at 0 and 1, a new joint (no offset) at 2.
        let mut moved = job.clone();
        moved.remap(&[Some(2), Some(0), None]);
        let new_target = [target[2], target[0], target[1]];
        let after = output(&moved, &new_target, t);
        for (new, old) in [(0, 2), (1, 0)] {
            let (a, b) = (after.joint(new).unwrap(), before.joint(old).unwrap());
            prop_assert!(rotation_gap(a.rotation, b.rotation) < 1e-5);
            prop_assert!((a.translation - b.translation).length() < 1e-5);
        }
        let plain = after.joint(2).unwrap();
        prop_assert_eq!(plain.rotation, target[1].rotation(t));
        prop_assert_eq!(plain.translation, target[1].translation(t));
    }
}

proptest! {
    #[test]
    fn applying_in_place_gives_what_apply_writes(
        source in prop::collection::vec(motion(), 4),
        target in prop::collection::vec(motion(), 4),
        t in -0.1f32..0.6,
    ) {
        let job = started(&source, &target, 1.0 / 240.0, 0.4);
        let written = output(&job, &target, t);
        let mut in_place = pose(&target, t);
        job.apply_in_place(t, &mut in_place).unwrap();
        prop_assert_eq!(in_place, written);
    }
}
