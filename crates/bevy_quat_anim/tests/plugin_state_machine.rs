//! State machines in the plugin: a machine built in code driving a skeleton's layers
//! through a transition and back by its exit time, with its events; a file that loads and
//! one refused with its line; headless, stepped by fixed frames.

mod common;

use bevy::prelude::*;
use bevy_quat_anim::prelude::*;
use bevy_quat_anim::quat_anim::state_machine::{
    Condition, Curve, From, Interruption, MachineDesc, MotionDesc, ParameterDesc, ParameterKind,
    StateDesc, TransitionDesc,
};
use bevy_quat_anim::quat_anim::{self as qa, Interpolation, RotationTrack};
use common::*;

/// A clip holding joint "arm" at `degrees` about Z for `duration` seconds.
fn pose(degrees: f32, duration: f32) -> KeyframeClip {
    let q = qa::Quat::from_axis_angle(qa::Vec3::Z, degrees.to_radians());
    let track = RotationTrack::new(vec![0.0, duration], vec![q, q], Interpolation::Slerp).unwrap();
    KeyframeClip::new().with_track("arm", KeyframeTrack::new(track))
}

fn go(from: &str, to: &str, when: Vec<Condition>, exit_time: Option<f32>) -> TransitionDesc {
    TransitionDesc {
        from: From::State(from.into()),
        to: to.into(),
        when,
        exit_time,
        duration: 0.25,
        curve: Curve::Linear,
        interruption: Interruption::NextState,
        mode: None,
    }
}

/// idle (arm at 0°) ⇄ wave (arm at 90°, 1 s, once): to the wave by trigger, back at 0.5 of
/// it; a skeleton playing it.
fn waving() -> (App, Entity, Entity) {
    let mut app = app();
    let (idle, wave) = {
        let mut clips = app.world_mut().resource_mut::<Assets<KeyframeClip>>();
        (clips.add(pose(0.0, 2.0)), clips.add(pose(90.0, 1.0)))
    };
    let state = |name: &str, looping| StateDesc {
        name: name.into(),
        motion: MotionDesc::Clip(name.into()),
        speed: 1.0,
        looping,
    };
    let desc = MachineDesc {
        parameters: vec![ParameterDesc {
            name: "wave".into(),
            kind: ParameterKind::Trigger,
        }],
        entry: "idle".into(),
        states: vec![state("idle", true), state("wave", false)],
        transition_mode: None,
        transitions: vec![
            go(
                "idle",
                "wave",
                vec![Condition::Trigger("wave".into())],
                None,
            ),
            go("wave", "idle", vec![], Some(0.5)),
        ],
    };
    let machine = app
        .world_mut()
        .resource_mut::<Assets<AnimationStateMachine>>()
        .add(AnimationStateMachine {
            desc,
            clips: vec![("idle".into(), idle.clone()), ("wave".into(), wave)],
            spaces: vec![],
        });
    let root = app
        .world_mut()
        .spawn((PlayClip::new(idle), PlayStateMachine::new(machine)))
        .id();
    let arm = app
        .world_mut()
        .spawn((Joint::new("arm"), ChildOf(root)))
        .id();
    (app, root, arm)
}

/// The arm's angle about Z, degrees.
fn arm_degrees(app: &App, arm: Entity) -> f32 {
    let q = app.world().get::<Transform>(arm).unwrap().rotation;
    let (axis, angle) = q.to_axis_angle();
    (angle * axis.z.signum()).to_degrees()
}

#[derive(Resource, Default)]
struct Seen(Vec<String>);

#[test]
fn a_machine_blends_to_a_one_shot_and_back_by_its_exit_time_with_its_events() {
    let (mut app, root, arm) = waving();
    app.init_resource::<Seen>();
    app.add_observer(|e: On<TransitionStarted>, mut seen: ResMut<Seen>| {
        seen.0.push(format!("{} -> {}", e.from, e.to));
    });
    app.add_observer(|e: On<StateEntered>, mut seen: ResMut<Seen>| {
        seen.0.push(format!("entered {}", e.state));
    });
    app.add_observer(|e: On<StateExited>, mut seen: ResMut<Seen>| {
        seen.0.push(format!("exited {}", e.state));
    });
    step(&mut app, 4);
    let play = app.world().get::<PlayStateMachine>(root).unwrap();
    assert_eq!(play.state().as_deref(), Some("idle"));
    assert!(arm_degrees(&app, arm).abs() < 1e-3);
    assert!(
        app.world_mut()
            .get_mut::<PlayStateMachine>(root)
            .unwrap()
            .trigger("wave")
    );
    // The trigger is taken in the next frame: the blend starts there, at 0.
    step(&mut app, 1);
    assert_eq!(
        app.world().resource::<Seen>().0,
        ["idle -> wave", "entered wave"]
    );
    // 8 frames of 1/64 s = 0.125 s: half way through the 0.25 s blend, the arm at 45°.
    step(&mut app, 8);
    let (progress, from, to) = app
        .world()
        .get::<PlayStateMachine>(root)
        .unwrap()
        .transition()
        .map(|(p, f, t)| (p.progress, f.to_owned(), t.to_owned()))
        .unwrap();
    assert_eq!((from.as_str(), to.as_str()), ("idle", "wave"));
    assert!((progress - 0.5).abs() < 1e-4, "{progress}");
    assert!(
        (arm_degrees(&app, arm) - 45.0).abs() < 0.05,
        "{}",
        arm_degrees(&app, arm)
    );
    // The blend done, the wave alone; at 0.5 s into it, back to idle over 0.25 s.
    step(&mut app, 16);
    assert!((arm_degrees(&app, arm) - 90.0).abs() < 1e-3);
    let bindings = app.world().get::<SkeletonPose>(root).unwrap().bindings();
    step(&mut app, 32);
    assert!(
        arm_degrees(&app, arm).abs() < 1e-3,
        "{}",
        arm_degrees(&app, arm)
    );
    assert_eq!(
        app.world().resource::<Seen>().0,
        [
            "idle -> wave",
            "entered wave",
            "exited idle",
            "wave -> idle",
            "entered idle",
            "exited wave"
        ]
    );
    // A second wave plays on the layers the first made: no binding.
    app.world_mut()
        .get_mut::<PlayStateMachine>(root)
        .unwrap()
        .trigger("wave");
    step(&mut app, 30);
    assert!((arm_degrees(&app, arm) - 90.0).abs() < 1e-3);
    assert_eq!(
        app.world().get::<SkeletonPose>(root).unwrap().bindings(),
        bindings
    );
}

#[test]
fn parameters_set_before_the_machine_runs_wait_for_it() {
    let (mut app, root, arm) = waving();
    // Before the first update that runs the machine.
    app.world_mut()
        .get_mut::<PlayStateMachine>(root)
        .unwrap()
        .trigger("wave");
    // Blended in by 0.25 s, the wave held until 0.5 s into it.
    step(&mut app, 24);
    assert!((arm_degrees(&app, arm) - 90.0).abs() < 1e-3);
    assert!(
        !app.world_mut()
            .get_mut::<PlayStateMachine>(root)
            .unwrap()
            .set_float("nothing", 1.0),
        "no machine has it"
    );
}

#[test]
fn state_machine_files_load_and_bad_ones_are_refused_at_their_line() {
    use bevy_quat_anim::clip::load_error_message;
    let dir = asset_dir("state_machine_files");
    std::fs::create_dir_all(dir.join("states")).unwrap();
    let clip = "(tracks: {\"arm\": (times: [0.0, 1.0], rotations: [Quat(1.0, 0.0, 0.0, 0.0), Quat(1.0, 0.0, 0.0, 0.0)])})";
    std::fs::write(dir.join("states/idle.qanim.ron"), clip).unwrap();
    let good = "(\n    parameters: [(name: \"go\", kind: Bool(false))],\n    entry: \"idle\",\n    states: [\n        (name: \"idle\", motion: Clip(\"idle.qanim.ron\")),\n        (name: \"other\", motion: Clip(\"idle.qanim.ron\"), looping: false),\n    ],\n    transitions: [\n        (from: State(\"idle\"), to: \"other\", when: [Bool(\"go\", true)], duration: 0.2),\n    ],\n)";
    let bad = good.replace("to: \"other\"", "to: \"wlak\"");
    let typed = good.replace("Bool(\"go\", true)", "Float(\"go\", Greater, 1.0)");
    for (name, text) in [("good", good.to_owned()), ("bad", bad), ("typed", typed)] {
        std::fs::write(dir.join(format!("states/{name}.states.ron")), text).unwrap();
    }
    let mut app = file_app(&dir);
    let server = app.world().resource::<AssetServer>().clone();
    let [good, bad, typed] = ["good", "bad", "typed"]
        .map(|n| server.load::<AnimationStateMachine>(format!("states/{n}.states.ron")));
    update_until(&mut app, "the files to load or fail", |app| {
        let server = app.world().resource::<AssetServer>();
        [&good, &bad, &typed].into_iter().all(|h| {
            let state = server.recursive_dependency_load_state(h);
            state.is_loaded() || state.is_failed()
        })
    });
    let machines = app.world().resource::<Assets<AnimationStateMachine>>();
    let loaded = machines.get(&good).expect("the good file loads");
    assert_eq!(loaded.desc.states.len(), 2);
    assert_eq!(loaded.clips.len(), 1, "one clip, named twice");
    let failure = |handle: &Handle<AnimationStateMachine>| match server.load_state(handle) {
        bevy::asset::LoadState::Failed(why) => load_error_message(&why),
        state => panic!("{handle:?} did not fail: {state:?}"),
    };
    let unknown = failure(&bad);
    assert!(
        unknown.starts_with("states/bad.states.ron:9:")
            && unknown.contains("no state called \"wlak\""),
        "{unknown}"
    );
    let wrong = failure(&typed);
    assert!(
        wrong.starts_with("states/typed.states.ron:2:")
            && wrong.contains("parameter \"go\" is a bool, the condition needs a float"),
        "{wrong}"
    );
}

#[test]
fn a_blend_space_state_moves_the_root_at_its_speed_and_fires_its_markers_and_an_upper_body_machine_waves_over_it()
 {
    use bevy_quat_anim::play::blend_space::BlendSpace;
    let mut app = app();
    let (walk, run, wave, still) = {
        let mut clips = app.world_mut().resource_mut::<Assets<KeyframeClip>>();
        (
            clips.add(gait_clip(1.0, 1.0, Some((0.0, 0.5)))),
            clips.add(gait_clip(0.7, 2.8, Some((0.1, 0.45)))),
            clips.add(pose(90.0, 1.0)),
            clips.add(pose(0.0, 1.0)),
        )
    };
    let space = BlendSpace::one_d([(walk.clone(), 1.0), (run, 2.8)])
        .unwrap()
        .with_sync_markers(["left_foot_down", "right_foot_down"])
        .with_speed_matching();
    let space = app
        .world_mut()
        .resource_mut::<Assets<BlendSpace>>()
        .add(space);
    let state = |name: &str, motion| StateDesc {
        name: name.into(),
        motion,
        speed: 1.0,
        looping: true,
    };
    let locomotion = MachineDesc {
        parameters: vec![ParameterDesc {
            name: "speed".into(),
            kind: ParameterKind::Float(1.5),
        }],
        entry: "moving".into(),
        states: vec![state(
            "moving",
            MotionDesc::BlendSpace {
                space: "locomotion".into(),
                parameters: vec!["speed".into()],
            },
        )],
        transition_mode: None,
        transitions: vec![],
    };
    let arms = MachineDesc {
        parameters: vec![ParameterDesc {
            name: "wave".into(),
            kind: ParameterKind::Bool(false),
        }],
        entry: "down".into(),
        states: vec![
            state("down", MotionDesc::Clip("still".into())),
            state("wave", MotionDesc::Clip("wave".into())),
        ],
        transition_mode: None,
        transitions: vec![go(
            "down",
            "wave",
            vec![Condition::Bool("wave".into(), true)],
            None,
        )],
    };
    let mut machines = app
        .world_mut()
        .resource_mut::<Assets<AnimationStateMachine>>();
    let base = machines.add(AnimationStateMachine {
        desc: locomotion,
        clips: vec![],
        spaces: vec![("locomotion".into(), space)],
    });
    let upper = machines.add(AnimationStateMachine {
        desc: arms,
        clips: vec![("still".into(), still), ("wave".into(), wave)],
        spaces: vec![],
    });
    let play = PlayStateMachine::new(base)
        .with_layer(MachineLayer::new(upper).with_mask(LayerMask::new().with_below("arm", 1.0)));
    let root = app.world_mut().spawn((PlayClip::new(walk), play)).id();
    let hips = app
        .world_mut()
        .spawn((Joint::new("hips"), ChildOf(root)))
        .id();
    let knee = app
        .world_mut()
        .spawn((Joint::new("knee"), ChildOf(hips)))
        .id();
    let arm = app
        .world_mut()
        .spawn((Joint::new("arm"), ChildOf(hips)))
        .id();
    #[derive(Resource, Default)]
    struct Steps(usize);
    app.init_resource::<Steps>();
    app.add_observer(|m: On<MarkerCrossed>, mut steps: ResMut<Steps>| {
        if m.marker.ends_with("_foot_down") {
            steps.0 += 1;
        }
    });
    step(&mut app, 8);
    let start = app.world().get::<Transform>(root).unwrap().translation;
    app.world_mut().resource_mut::<Steps>().0 = 0;
    step(&mut app, 128); // 2 s at 1.5 m/s
    let end = app.world().get::<Transform>(root).unwrap().translation;
    assert!(((end - start).x - 3.0).abs() < 0.05, "{}", (end - start).x);
    // Feet fall twice a cycle; between walk (1 s) and run (0.7 s) at 1.5 m/s, a cycle
    // takes under a second: at least four steps in 2 s, from the walk's and the run's layers.
    assert!(
        app.world().resource::<Steps>().0 >= 4,
        "{}",
        app.world().resource::<Steps>().0
    );
    // The upper body waves on its own; the legs walk on.
    let knee_before = app.world().get::<Transform>(knee).unwrap().rotation;
    app.world_mut()
        .get_mut::<PlayStateMachine>(root)
        .unwrap()
        .set_bool("wave", true);
    step(&mut app, 24);
    assert!((arm_degrees(&app, arm) - 90.0).abs() < 1e-3);
    assert_ne!(
        app.world().get::<Transform>(knee).unwrap().rotation,
        knee_before
    );
    let play = app.world().get::<PlayStateMachine>(root).unwrap();
    assert_eq!(play.state().as_deref(), Some("moving"));
    assert_eq!(play.machines()[1].state().as_deref(), Some("wave"));
}

#[test]
fn a_one_shot_blends_in_plays_once_and_returns_to_what_played_and_an_interruption_fades_it() {
    let (mut app, root, arm) = waving();
    let salute = app
        .world_mut()
        .resource_mut::<Assets<KeyframeClip>>()
        .add(pose(-60.0, 1.0));
    #[derive(Resource, Default)]
    struct Ended(Vec<bool>);
    app.init_resource::<Ended>();
    app.add_observer(|e: On<OneShotEnded>, mut ended: ResMut<Ended>| {
        ended.0.push(e.interrupted);
    });
    step(&mut app, 4);
    let shot = OneShot::new("arms", salute.clone()).with_blends(0.25, 0.25);
    let play_once = |app: &mut App, shot: OneShot| {
        app.world_mut()
            .get_mut::<PlayStateMachine>(root)
            .unwrap()
            .play_once(shot);
    };
    play_once(&mut app, shot.clone());
    // 0.125 s in: half blended in (smooth step at its middle), over the idle's 0°.
    step(&mut app, 8);
    assert!(
        (arm_degrees(&app, arm) + 30.0).abs() < 0.05,
        "{}",
        arm_degrees(&app, arm)
    );
    step(&mut app, 16);
    assert!((arm_degrees(&app, arm) + 60.0).abs() < 1e-3);
    // Past its 1 s: ended, back to the idle under it.
    step(&mut app, 44);
    assert!(
        arm_degrees(&app, arm).abs() < 1e-3,
        "{}",
        arm_degrees(&app, arm)
    );
    assert_eq!(app.world().resource::<Ended>().0, [false]);
    let play = app.world().get::<PlayStateMachine>(root).unwrap();
    assert!(play.one_shot("arms").is_none());
    // Again, interrupted half way by another on its slot: the first fades from where it
    // was, the second blends in; no pop between frames, and no new layer for the first.
    let bindings = app.world().get::<SkeletonPose>(root).unwrap().bindings();
    play_once(&mut app, shot.clone());
    step(&mut app, 32);
    play_once(&mut app, OneShot::new("arms", salute.clone()));
    let mut last = arm_degrees(&app, arm);
    for _ in 0..20 {
        step(&mut app, 1);
        let now = arm_degrees(&app, arm);
        assert!((now - last).abs() < 6.0, "{last} → {now}");
        last = now;
    }
    assert_eq!(app.world().resource::<Ended>().0, [false, true]);
    let (_, time) = app
        .world()
        .get::<PlayStateMachine>(root)
        .unwrap()
        .one_shot("arms")
        .unwrap();
    assert!((time - 20.0 / 64.0).abs() < 1e-4, "{time}");
    assert_eq!(
        app.world().get::<SkeletonPose>(root).unwrap().bindings(),
        bindings + 1,
        "the second salute needed a layer of its own while the first faded out"
    );
}

#[test]
fn a_replaced_clip_blend_restarts_the_machines_instead_of_panicking() {
    let (mut app, root, arm) = waving();
    step(&mut app, 4);
    app.world_mut()
        .get_mut::<PlayStateMachine>(root)
        .unwrap()
        .trigger("wave");
    step(&mut app, 30);
    assert!((arm_degrees(&app, arm) - 90.0).abs() < 1e-3);
    // Its layers gone under it: the machine starts again from its entry.
    app.world_mut()
        .entity_mut(root)
        .insert(ClipBlend::default());
    step(&mut app, 30);
    let play = app.world().get::<PlayStateMachine>(root).unwrap();
    assert_eq!(play.state().as_deref(), Some("idle"));
    assert!(
        arm_degrees(&app, arm).abs() < 1e-3,
        "{}",
        arm_degrees(&app, arm)
    );
}
