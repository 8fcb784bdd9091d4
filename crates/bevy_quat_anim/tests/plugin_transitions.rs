//! `PlayClip::transition_to` by each `TransitionMode`, headless at 64 frames a second: an arm
//! turning at 2 rad/s switched to a clip that holds it at −1 rad. A cut snaps it there; an
//! inertialization carries the turn on across the switch and settles exactly on the new
//! clip at the duration, never passing it; a crossfade settles there too.

mod common;

use bevy::prelude::*;
use bevy_quat_anim::prelude::*;
use bevy_quat_anim::quat_anim::{self as qa, Interpolation, RotationTrack};
use common::*;

/// The arm's angle about Z at key times, slerped.
fn turning(keys: &[(f32, f32)]) -> KeyframeClip {
    let (times, angles): (Vec<f32>, Vec<qa::Quat>) = keys
        .iter()
        .map(|&(t, a)| (t, qa::Quat::from_axis_angle(qa::Vec3::Z, a)))
        .unzip();
    let track = RotationTrack::new(times, angles, Interpolation::Slerp).unwrap();
    KeyframeClip::new().with_track("arm", KeyframeTrack::new(track))
}

fn arm_angle(app: &App, arm: Entity) -> f32 {
    let q = app.world().get::<Transform>(arm).unwrap().rotation;
    let (axis, angle) = q.to_axis_angle();
    angle * axis.z.signum()
}

/// An app whose skeleton's arm turns at 2 rad/s, and for each of `holds` a clip holding
/// the arm at that angle: the app, the root, the arm and the holding clips.
fn turning_arm<const N: usize>(
    holds: [f32; N],
) -> (App, Entity, Entity, [Handle<KeyframeClip>; N]) {
    let mut app = app();
    let turn = turning(&[(0.0, 0.0), (0.25, 0.5), (0.5, 1.0), (0.75, 1.5), (1.0, 2.0)]);
    let (root, _) = spawn_playing(&mut app, turn);
    let held = holds.map(|a| {
        app.world_mut()
            .resource_mut::<Assets<KeyframeClip>>()
            .add(turning(&[(0.0, a), (2.0, a)]))
    });
    let arm = app
        .world_mut()
        .spawn((Joint::new("arm"), ChildOf(root)))
        .id();
    (app, root, arm, held)
}

/// The arm's angle on each frame: 32 frames of the turn, then `mode` to the hold over 0.5 s,
/// 48 frames more.
fn run(mode: TransitionMode) -> Vec<f32> {
    let (mut app, root, arm, [hold]) = turning_arm([-1.0]);
    let mut angles = Vec::new();
    for frame in 0..80 {
        if frame == 32 {
            let mut play = app.world_mut().get_mut::<PlayClip>(root).unwrap();
            play.transition_to(hold.clone(), 0.5, mode);
        }
        app.update();
        angles.push(arm_angle(&app, arm));
    }
    angles
}

#[test]
fn an_inertialization_carries_the_turn_across_the_switch_and_settles_on_the_new_clip() {
    let (cut, fade, inertial) = (
        run(TransitionMode::Cut),
        run(TransitionMode::Crossfade),
        run(TransitionMode::Inertialize),
    );
    // The switch frame is the first whose angle the transition decides.
    let switch = (1..cut.len())
        .find(|&f| (cut[f] - cut[f - 1]).abs() > 0.5)
        .expect("the cut snaps");
    let before = inertial[switch - 1] - inertial[switch - 2];
    assert!(
        (before - 2.0 * FRAME).abs() < 1e-3,
        "the turn: {before} a frame"
    );
    let cut_jump = (cut[switch] - cut[switch - 1]) - before;
    assert!(cut_jump.abs() > 1.5, "{cut_jump}");
    // Across the switch the inertialization's step per frame changes by under a tenth of
    // the cut's.
    let after = inertial[switch] - inertial[switch - 1];
    assert!(
        (after - before).abs() <= 0.1 * cut_jump.abs(),
        "{before} then {after} a frame; the cut's change {cut_jump}"
    );
    // It turns on, comes round, never passes the hold, and is exactly on it at 0.5 s.
    assert!(
        inertial[switch] > inertial[switch - 1],
        "the turn carries on"
    );
    assert!(inertial.iter().all(|&a| a >= -1.0 - 1e-4), "never past −1");
    let settled = switch + 32;
    for frames in [&inertial, &fade, &cut] {
        assert!((frames[settled] + 1.0).abs() < 1e-5, "{}", frames[settled]);
    }
    // In between it is neither the cut nor the crossfade.
    let mid = switch + 8;
    assert!((inertial[mid] - cut[mid]).abs() > 0.05 && (inertial[mid] - fade[mid]).abs() > 0.01);
}

/// Through an inertialization the root moves by the new clip's root motion from the switch,
/// its path unbroken: each frame's step is the old clip's speed's before and the new one's
/// after, nothing in between jumps; the hips (in place over the root) keep their height.
#[test]
fn through_an_inertialization_the_root_moves_by_the_new_clips_motion_without_a_jump() {
    let mut app = app();
    let (root, _) = spawn_playing(&mut app, gait_clip(1.0, 1.0, None));
    let faster = app
        .world_mut()
        .resource_mut::<Assets<KeyframeClip>>()
        .add(gait_clip(0.5, 2.0, None));
    app.world_mut().spawn((Joint::new("hips"), ChildOf(root)));
    let x = |app: &App| app.world().get::<Transform>(root).unwrap().translation.x;
    let mut steps = Vec::new();
    for frame in 0..64 {
        if frame == 24 {
            let mut play = app.world_mut().get_mut::<PlayClip>(root).unwrap();
            play.transition_to(faster.clone(), 0.3, TransitionMode::Inertialize);
        }
        let before = x(&app);
        app.update();
        steps.push(x(&app) - before);
    }
    let slow = 1.0 * FRAME;
    let fast = 2.0 * FRAME;
    assert!(
        steps[4..24].iter().all(|s| (s - slow).abs() < 1e-4),
        "{steps:?}"
    );
    let switched = steps[24..]
        .iter()
        .position(|s| (s - fast).abs() < 1e-4)
        .unwrap()
        + 24;
    assert!(
        switched <= 26,
        "the new clip's speed from the switch: {steps:?}"
    );
    assert!(
        steps.iter().all(|&s| s > 0.0 && s <= fast + 1e-4),
        "no jump in the root's path: {steps:?}"
    );
    assert!(steps[switched..].iter().all(|s| (s - fast).abs() < 1e-4));
}

/// A second switch interrupting an inertialization starts from what it was outputting:
/// the arm, carried round by an inertialization towards −1 rad, is switched by `then` a
/// quarter of the way through to a clip holding it at +0.5 rad, and moves on without a pop,
/// the first's offsets decaying on in what it leaves (a crossfade's clip fading out).
fn interrupted_by(then: TransitionMode) {
    let (mut app, root, arm, [low, high]) = turning_arm([-1.0, 0.5]);
    let mut angles = Vec::new();
    for frame in 0..90 {
        let next = match frame {
            32 => Some((low.clone(), TransitionMode::Inertialize)),
            40 => Some((high.clone(), then)),
            _ => None,
        };
        if let Some((clip, mode)) = next {
            let mut play = app.world_mut().get_mut::<PlayClip>(root).unwrap();
            play.transition_to(clip, 0.5, mode);
        }
        app.update();
        angles.push(arm_angle(&app, arm));
    }
    // Around the second switch (the update of frame 40) the arm's step per frame changes by
    // about what it did on the frames before (the first's quintic bending it), not by the
    // first's remaining offset (about a radian).
    let steps: Vec<f32> = angles.windows(2).map(|w| w[1] - w[0]).collect();
    let bend = (steps[37] - steps[36])
        .abs()
        .max((steps[38] - steps[37]).abs());
    let across = (steps[39] - steps[38]).abs();
    assert!(
        across <= 2.0 * bend + 5e-3,
        "{then:?}: steps {:?}",
        &steps[34..44]
    );
    assert!(
        (angles[39] - angles[38]).abs() < 0.1,
        "{then:?}: no pop: {:?}",
        &angles[36..42]
    );
    // And it settles on the second clip.
    assert!(
        (angles[40 + 33] - 0.5).abs() < 1e-5,
        "{then:?}: {}",
        angles[73]
    );
}

#[test]
fn an_inertialization_interrupted_by_another_starts_from_the_output() {
    interrupted_by(TransitionMode::Inertialize);
}

#[test]
fn an_inertialization_interrupted_by_a_crossfade_fades_out_of_the_output() {
    interrupted_by(TransitionMode::Crossfade);
}
