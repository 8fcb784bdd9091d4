//! State machines' and one-shots' switches by `TransitionMode`, headless at 64 frames a
//! second: an arm turning at 2 rad/s in the machine's `turn` state switched to `hold` (the
//! arm held at −1 rad) by a trigger, and one-shots of a held arm over the turn. A cut snaps;
//! an inertialization carries the turn across the switch, settles exactly on the target at
//! its duration and never passes it; interrupting one, and a rebinding in the middle of one,
//! stay continuous.

mod common;

use bevy::prelude::*;
use bevy_quat_anim::prelude::*;
use bevy_quat_anim::quat_anim::state_machine::{
    Condition, Curve, From, Interruption, MachineDesc, MotionDesc, ParameterDesc, ParameterKind,
    StateDesc, TransitionDesc,
};
use bevy_quat_anim::quat_anim::{self as qa, Interpolation, RotationTrack};
use common::*;

/// The joint's angle about Z at key times, slerped.
fn turning(joint: &str, keys: &[(f32, f32)]) -> KeyframeClip {
    let (times, angles): (Vec<f32>, Vec<qa::Quat>) = keys
        .iter()
        .map(|&(t, a)| (t, qa::Quat::from_axis_angle(qa::Vec3::Z, a)))
        .unzip();
    let track = RotationTrack::new(times, angles, Interpolation::Slerp).unwrap();
    KeyframeClip::new().with_track(joint, KeyframeTrack::new(track))
}

/// The arm held at `angle` for `seconds`.
fn held(angle: f32, seconds: f32) -> KeyframeClip {
    turning("arm", &[(0.0, angle), (seconds, angle)])
}

fn angle(app: &App, joint: Entity) -> f32 {
    let q = app.world().get::<Transform>(joint).unwrap().rotation;
    let (axis, angle) = q.to_axis_angle();
    angle * axis.z.signum()
}

fn by_trigger(from: &str, to: &str, mode: Option<TransitionMode>) -> TransitionDesc {
    TransitionDesc {
        from: From::State(from.into()),
        to: to.into(),
        when: vec![Condition::Trigger(to.into())],
        exit_time: None,
        duration: 0.5,
        curve: Curve::SmoothStep,
        interruption: Interruption::Any,
        mode,
    }
}

/// A skeleton (its root, its arm, its hand) playing a machine whose `turn` turns the arm at
/// 2 rad/s for 4 s, `hold` holds it at −1 rad and `raise` at +2.5 rad; `hold` and `raise` are
/// entered by triggers of their names, in 0.5 s by `mode`, the machine's default `default`.
fn machine_app(
    mode: Option<TransitionMode>,
    default: Option<TransitionMode>,
) -> (App, Entity, Entity, Entity) {
    machine_app_by([mode, mode], default)
}

/// [`machine_app`] with `hold` entered by `modes[0]` and `raise` by `modes[1]`.
fn machine_app_by(
    [to_hold, to_raise]: [Option<TransitionMode>; 2],
    default: Option<TransitionMode>,
) -> (App, Entity, Entity, Entity) {
    let mut app = app();
    let [turn, hold, raise] = {
        let mut clips = app.world_mut().resource_mut::<Assets<KeyframeClip>>();
        let keys: Vec<(f32, f32)> = (0..=16)
            .map(|i| (i as f32 * 0.25, i as f32 * 0.5))
            .collect();
        [
            clips.add(turning("arm", &keys)),
            clips.add(held(-1.0, 2.0)),
            clips.add(held(2.5, 2.0)),
        ]
    };
    let state = |name: &str| StateDesc {
        name: name.into(),
        motion: MotionDesc::Clip(name.into()),
        speed: 1.0,
        looping: true,
    };
    let trigger = |name: &str| ParameterDesc {
        name: name.into(),
        kind: ParameterKind::Trigger,
    };
    let desc = MachineDesc {
        parameters: vec![trigger("hold"), trigger("raise")],
        entry: "turn".into(),
        states: vec![state("turn"), state("hold"), state("raise")],
        transition_mode: default,
        transitions: vec![
            by_trigger("turn", "hold", to_hold),
            by_trigger("hold", "raise", to_raise),
        ],
    };
    let machine = app
        .world_mut()
        .resource_mut::<Assets<AnimationStateMachine>>()
        .add(AnimationStateMachine {
            desc,
            clips: vec![
                ("turn".into(), turn.clone()),
                ("hold".into(), hold),
                ("raise".into(), raise),
            ],
            spaces: vec![],
        });
    let root = app
        .world_mut()
        .spawn((PlayClip::new(turn), PlayStateMachine::new(machine)))
        .id();
    let arm = app
        .world_mut()
        .spawn((Joint::new("arm"), ChildOf(root)))
        .id();
    let hand = app
        .world_mut()
        .spawn((Joint::new("hand"), ChildOf(arm)))
        .id();
    (app, root, arm, hand)
}

/// Something done to the app before one of the frames.
type Edit<'a> = &'a dyn Fn(&mut App, Entity);

fn machine(app: &mut App, root: Entity) -> Mut<'_, PlayStateMachine> {
    app.world_mut().get_mut::<PlayStateMachine>(root).unwrap()
}

/// The arm's angle on each of 80 frames, `hold` triggered before frame 32 (and `then` run on
/// the app before frame `at`, where given).
fn run(
    (mut app, root, arm, _): (App, Entity, Entity, Entity),
    then: Option<(usize, Edit)>,
) -> Vec<f32> {
    let mut angles = Vec::new();
    for frame in 0..80 {
        if frame == 32 {
            assert!(machine(&mut app, root).trigger("hold"));
        }
        if let Some((at, then)) = then
            && frame == at
        {
            then(&mut app, root);
        }
        app.update();
        angles.push(angle(&app, arm));
    }
    angles
}

/// The first frame on which the arm's step changes by more than `by` radians.
fn jump(angles: &[f32], after: usize, by: f32) -> usize {
    (after.max(2)..angles.len())
        .find(|&f| ((angles[f] - angles[f - 1]) - (angles[f - 1] - angles[f - 2])).abs() > by)
        .expect("a switch")
}

/// The change of the arm's step per frame across frame `at`: after against before.
fn step_change(angles: &[f32], at: usize) -> f32 {
    (angles[at] - angles[at - 1]) - (angles[at - 1] - angles[at - 2])
}

#[test]
fn an_inertialized_machine_transition_carries_the_turn_on_and_settles_exactly() {
    let cut = run(machine_app(Some(TransitionMode::Cut), None), None);
    let inertial = run(machine_app(Some(TransitionMode::Inertialize), None), None);
    let fade = run(machine_app(None, None), None);
    let switch = jump(&cut, 3, 0.5);
    let cut_jump = step_change(&cut, switch);
    assert!(cut_jump.abs() > 1.5, "{cut_jump}");
    let before = inertial[switch - 1] - inertial[switch - 2];
    assert!((before - 2.0 * FRAME).abs() < 1e-3, "the turn: {before}");
    // Across the switch the step changes by a hundredth of the cut's; the arm turns on.
    let change = step_change(&inertial, switch);
    assert!(
        change.abs() <= 0.01 * cut_jump.abs(),
        "{change} against the cut's {cut_jump}"
    );
    // Never past the hold, on it exactly at the duration (32 frames), as are the others.
    assert!(inertial.iter().all(|&a| a >= -1.0 - 1e-4), "{inertial:?}");
    for (name, frames) in [("inertial", &inertial), ("fade", &fade), ("cut", &cut)] {
        assert!(
            (frames[switch + 32] + 1.0).abs() < 1e-5,
            "{name}: {}",
            frames[switch + 32]
        );
    }
    // Neither the cut nor the crossfade in between.
    let mid = switch + 8;
    assert!((inertial[mid] - cut[mid]).abs() > 0.05 && (inertial[mid] - fade[mid]).abs() > 0.01);
}

#[test]
fn the_machine_switches_its_weights_at_once_and_the_panel_reads_the_decay() {
    let (mut app, root, _, _) = machine_app(None, Some(TransitionMode::Inertialize));
    step(&mut app, 8);
    machine(&mut app, root).trigger("hold");
    step(&mut app, 1);
    let play = app.world().get::<PlayStateMachine>(root).unwrap();
    assert_eq!(play.state().as_deref(), Some("hold"));
    assert!(play.transition().is_none(), "no blend of weights under way");
    let weights: Vec<(f32, &str)> = play.machines()[0]
        .weighed_clips()
        .map(|(_, w, s)| (w, s))
        .collect();
    assert_eq!(weights, [(1.0, "hold")]);
    let blend = app.world().get::<ClipBlend>(root).unwrap();
    assert_eq!(blend.switch_inertialization(), Some((0.0, 0.5)));
    step(&mut app, 16);
    let (elapsed, _) = app
        .world()
        .get::<ClipBlend>(root)
        .unwrap()
        .switch_inertialization()
        .unwrap();
    assert!((elapsed - 0.25).abs() < 1e-5, "{elapsed}");
    step(&mut app, 17);
    assert_eq!(
        app.world()
            .get::<ClipBlend>(root)
            .unwrap()
            .switch_inertialization(),
        None
    );
}

#[test]
fn the_layers_mode_overrides_the_assets_for_every_transition() {
    let mut app = machine_app(Some(TransitionMode::Crossfade), None);
    machine(&mut app.0, app.1).set_transition_mode(Some(TransitionMode::Inertialize));
    let inertial = run(app, None);
    let reference = run(machine_app(Some(TransitionMode::Inertialize), None), None);
    for (a, b) in inertial.iter().zip(&reference) {
        assert!((a - b).abs() < 1e-6, "{a} against {b}");
    }
}

/// The arm's angle on each of 80 frames (as [`run`]), `raise` triggered before frame 40,
/// `hold` entered by `modes[0]` and `raise` by `modes[1]`.
fn raised_at_40(modes: [Option<TransitionMode>; 2]) -> Vec<f32> {
    let raise = |app: &mut App, root: Entity| {
        machine(app, root).trigger("raise");
    };
    run(machine_app_by(modes, None), Some((40, &raise)))
}

/// The raise's frame in `cut` (both switches cut), asserting that across it `angles`' step
/// per frame changes by at most 5 % of the cut's jump: no pop.
fn continuous_across_the_raise(angles: &[f32], cut: &[f32]) -> usize {
    let second = jump(cut, 36, 0.5);
    assert_eq!(second, 40, "the raise starts on its frame");
    let cut_jump = step_change(cut, second).abs();
    let change = step_change(angles, second).abs();
    assert!(
        change <= 0.05 * cut_jump,
        "{change} against the cut's {cut_jump}"
    );
    second
}

#[test]
fn interrupting_an_inertialization_with_another_stays_continuous() {
    let angles = raised_at_40([Some(TransitionMode::Inertialize); 2]);
    let cut = raised_at_40([Some(TransitionMode::Cut); 2]);
    let second = continuous_across_the_raise(&angles, &cut);
    // It was turning back towards the hold; now it comes round to the raise, on it exactly
    // 0.5 s after, never past it.
    assert!(angles[second - 1] < angles[second - 2], "{angles:?}");
    assert!(
        (angles[second + 32] - 2.5).abs() < 1e-5,
        "{}",
        angles[second + 32]
    );
    assert!(
        angles[second..].iter().all(|&a| a <= 2.5 + 1e-4),
        "{angles:?}"
    );
}

#[test]
fn a_crossfade_or_a_cut_interrupting_an_inertialization_leaves_its_offsets_decaying() {
    let by = |then| raised_at_40([Some(TransitionMode::Inertialize), Some(then)]);
    let cut_only = raised_at_40([Some(TransitionMode::Cut); 2]);
    let (fade, cut) = (by(TransitionMode::Crossfade), by(TransitionMode::Cut));
    // The crossfade starts from the output, the first's offsets still in it: no pop.
    let second = continuous_across_the_raise(&fade, &cut_only);
    // The cut jumps by the clips' difference alone: the offsets (about a radian then) go on
    // in its output rather than vanishing with a second jump.
    let offset = fade[second - 1] - cut_only[second - 1];
    assert!(offset.abs() > 0.3, "an offset under way: {offset}");
    assert!(
        (cut[second] - (cut_only[second] + offset)).abs() < 0.1,
        "{} against {} + {offset}",
        cut[second],
        cut_only[second]
    );
    // Both on the raise once the first's offsets are spent and the crossfade is done.
    for angles in [&fade, &cut] {
        assert!((angles[second + 32] - 2.5).abs() < 1e-5, "{angles:?}");
    }
}

#[test]
fn a_rebinding_in_the_middle_of_an_inertialization_keeps_its_offsets() {
    // A one-shot of a clip new to the skeleton (the hand's) makes a layer: the skeleton
    // binds again four frames into the switch.
    let wave = |app: &mut App, root: Entity| {
        let clip = app
            .world_mut()
            .resource_mut::<Assets<KeyframeClip>>()
            .add(turning("hand", &[(0.0, 0.0), (1.0, 1.0)]));
        machine(app, root).play_once(OneShot::new("hand", clip));
    };
    let plain = run(machine_app(Some(TransitionMode::Inertialize), None), None);
    let (mut app, root, arm, hand) = machine_app(Some(TransitionMode::Inertialize), None);
    let bindings = |app: &App| app.world().get::<SkeletonPose>(root).unwrap().bindings();
    step(&mut app, 32);
    machine(&mut app, root).trigger("hold");
    step(&mut app, 4);
    let before = bindings(&app);
    wave(&mut app, root);
    let mut arm_angles = plain[..36].to_vec();
    for _ in 36..80 {
        step(&mut app, 1);
        arm_angles.push(angle(&app, arm));
    }
    assert!(bindings(&app) > before, "the one-shot's layer rebinds");
    assert!(angle(&app, hand).abs() > 0.01, "the hand's one-shot plays");
    // The arm goes on exactly as without the rebinding.
    for (f, (a, b)) in arm_angles.iter().zip(&plain).enumerate() {
        assert!((a - b).abs() < 1e-5, "frame {f}: {a} against {b}");
    }
}

/// The arm's angle on each of 112 frames over the turn, a one-shot holding it at −1 rad
/// for 1 s (blends 0.25 s in and out by `mode`) asked for before frame 16.
fn one_shot(mode: TransitionMode) -> Vec<f32> {
    let (mut app, root, arm, _) = machine_app(None, None);
    let hold = app
        .world_mut()
        .resource_mut::<Assets<KeyframeClip>>()
        .add(held(-1.0, 1.0));
    let mut angles = Vec::new();
    for frame in 0..112 {
        if frame == 16 {
            let shot = OneShot::new("arm", hold.clone())
                .with_blends(0.25, 0.25)
                .with_mode(mode);
            machine(&mut app, root).play_once(shot);
        }
        app.update();
        angles.push(angle(&app, arm));
    }
    angles
}

#[test]
fn an_inertialized_one_shot_comes_in_and_goes_out_carrying_the_motion() {
    let cut = one_shot(TransitionMode::Cut);
    let inertial = one_shot(TransitionMode::Inertialize);
    // In: the cut snaps to −1 on the frame the one-shot starts.
    let start = jump(&cut, 3, 0.5);
    // Out: at its blend-out's start, 0.75 s in, the cut snaps back to the turn. (It was
    // asked for before frame 16 and started there: its layer, new, first shows a frame
    // later, and the inertialization starts with it.)
    assert_eq!(start, 17);
    let end = jump(&cut, start + 2, 0.5);
    assert_eq!(end, 16 + 47);
    for at in [start, end] {
        let (cut_jump, change) = (step_change(&cut, at), step_change(&inertial, at));
        assert!(
            change.abs() <= 0.02 * cut_jump.abs(),
            "frame {at}: {change} against the cut's {cut_jump}"
        );
    }
    // On the one-shot exactly 0.25 s after it starts; on the turn exactly 0.25 s after it
    // leaves.
    assert!(
        (inertial[start + 16] + 1.0).abs() < 1e-5,
        "{}",
        inertial[start + 16]
    );
    let turn = |f: usize| cut[f];
    assert!((inertial[end + 16] - turn(end + 16)).abs() < 1e-5);
}
