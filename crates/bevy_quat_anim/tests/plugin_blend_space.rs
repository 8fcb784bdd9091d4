//! Blend spaces played by the plugin: clips of different lengths kept in step by their sync
//! markers (their markers fire in the same frames, their phases agree), the blended phase
//! rate of the weights, speed matching (the root moves at the parameter's speed), root
//! motion blended by the weights, a 2D space, the RON file and its errors.

mod common;

use bevy::prelude::*;
use bevy_quat_anim::play::blend_space::BlendSpace;
use bevy_quat_anim::prelude::*;
use bevy_quat_anim::quat_anim::blend_space::{BlendSpace1D, SyncCycle};
use bevy_quat_anim::quat_anim::{self as qa};
use common::*;
use std::sync::{Arc, Mutex};

/// Idle (3 s, still, no markers), walk (1.0 s at 1 m/s, feet down at 0 and 0.5) and run
/// (0.7 s at 2.8 m/s, feet down at 0.1 and 0.45), added to the app.
fn locomotion(app: &mut App) -> [Handle<KeyframeClip>; 3] {
    let mut clips = app.world_mut().resource_mut::<Assets<KeyframeClip>>();
    [
        clips.add(gait_clip(3.0, 0.0, None)),
        clips.add(gait_clip(1.0, 1.0, Some((0.0, 0.5)))),
        clips.add(gait_clip(0.7, 2.8, Some((0.1, 0.45)))),
    ]
}

/// The locomotion blend space (idle 0, walk 1, run 2.8), synced by the feet.
fn space(clips: &[Handle<KeyframeClip>; 3], match_speed: bool) -> BlendSpace {
    let space = BlendSpace::one_d([
        (clips[0].clone(), 0.0),
        (clips[1].clone(), 1.0),
        (clips[2].clone(), 2.8),
    ])
    .unwrap()
    .with_sync_markers(["left_foot_down", "right_foot_down"]);
    if match_speed {
        space.with_speed_matching()
    } else {
        space
    }
}

/// A root playing `space` at `speed`, with the two joints.
fn spawn(app: &mut App, space: BlendSpace, speed: f32, idle: Handle<KeyframeClip>) -> Entity {
    let handle = app
        .world_mut()
        .resource_mut::<Assets<BlendSpace>>()
        .add(space);
    let root = app
        .world_mut()
        .spawn((
            PlayClip::new(idle),
            PlayBlendSpace::new(handle, Vec2::new(speed, 0.0)),
        ))
        .id();
    let hips = app
        .world_mut()
        .spawn((Joint::new("hips"), ChildOf(root)))
        .id();
    app.world_mut().spawn((Joint::new("knee"), ChildOf(hips)));
    // Bind the layers, then the clips to them.
    step(app, 3);
    root
}

fn player(app: &App, root: Entity) -> &PlayBlendSpace {
    app.world().get::<PlayBlendSpace>(root).unwrap()
}

fn layer_time(app: &App, root: Entity, clip: usize) -> f32 {
    let first = player(app, root).first_layer().unwrap();
    let blend = app.world().get::<ClipBlend>(root).unwrap();
    blend.driven_layers()[first + clip]
        .clock
        .as_ref()
        .unwrap()
        .time
}

fn phase_gap(a: f32, b: f32) -> f32 {
    let d = (a - b).rem_euclid(1.0);
    d.min(1.0 - d)
}

/// Asserts the walk's and the run's clocks are on the blend's common phase (by their
/// markers, as [`locomotion`] places them), at frame `f`.
fn assert_in_step(app: &App, root: Entity, f: usize) {
    let walk = SyncCycle::with_markers(1.0, &[0.0, 0.5]).unwrap();
    let run = SyncCycle::with_markers(0.7, &[0.1, 0.45]).unwrap();
    let phase = player(app, root).phase();
    let (w, r) = (layer_time(app, root, 1), layer_time(app, root, 2));
    assert!(
        phase_gap(walk.phase(w), phase) < 1e-3,
        "frame {f}: walk at {w}"
    );
    assert!(
        phase_gap(run.phase(r), phase) < 1e-3,
        "frame {f}: run at {r}"
    );
}

/// A marker crossed: the frame, the marker, the layer.
type Crossing = (usize, String, Option<usize>);

#[test]
fn walk_and_run_keep_in_step_by_their_markers() {
    let mut app = app();
    let clips = locomotion(&mut app);
    let root = spawn(&mut app, space(&clips, false), 1.9, clips[0].clone());
    let crossed: Arc<Mutex<Vec<Crossing>>> = Arc::default();
    let frame = Arc::new(Mutex::new(0usize));
    let (log, at) = (crossed.clone(), frame.clone());
    app.world_mut()
        .entity_mut(root)
        .observe(move |m: On<MarkerCrossed>| {
            let frame = *at.lock().unwrap();
            log.lock().unwrap().push((frame, m.marker.clone(), m.layer));
        });
    let weights = player(&app, root).weights().to_vec();
    assert!(
        (weights[1] - 0.5).abs() < 1e-6 && (weights[2] - 0.5).abs() < 1e-6,
        "{weights:?}"
    );
    for f in 0..200 {
        *frame.lock().unwrap() = f;
        app.update();
        assert_in_step(&app, root, f);
    }
    // The walk's and the run's feet come down in the same frames.
    let log = crossed.lock().unwrap();
    let first = player(&app, root).first_layer().unwrap();
    let frames_of = |layer: usize, marker: &str| -> Vec<usize> {
        log.iter()
            .filter(|(_, m, l)| m == marker && *l == Some(first + layer))
            .map(|(f, ..)| *f)
            .collect()
    };
    // In step (checked every frame above), the two clips' feet come down together: one step,
    // fired once, by the heavier clip (of equal weights, the first).
    for marker in ["left_foot_down", "right_foot_down"] {
        let (w, r) = (frames_of(1, marker), frames_of(2, marker));
        assert!(w.len() >= 3, "{marker}: {w:?}");
        assert!(r.is_empty(), "{marker}: the run's fire too: {r:?}");
        let mut once = w.clone();
        once.dedup();
        assert_eq!(once, w, "{marker}: twice in a frame");
    }
    drop(log);
    // Nearer the run, the run's markers fire and the walk's do not.
    crossed.lock().unwrap().clear();
    app.world_mut()
        .get_mut::<PlayBlendSpace>(root)
        .unwrap()
        .parameters
        .x = 2.4;
    for f in 200..320 {
        *frame.lock().unwrap() = f;
        app.update();
    }
    let log = crossed.lock().unwrap();
    let by = |layer: usize| {
        log.iter()
            .filter(|(_, m, l)| m == "left_foot_down" && *l == Some(first + layer))
            .count()
    };
    assert!(by(2) >= 2 && by(1) == 0, "walk {} run {}", by(1), by(2));
}

#[test]
fn the_phase_runs_at_the_weights_blended_rate() {
    let mut app = app();
    let clips = locomotion(&mut app);
    let root = spawn(&mut app, space(&clips, false), 1.9, clips[0].clone());
    // Half walk (1.0 s), half run (0.7 s): round once in 1/(0.5/1.0 + 0.5/0.7) s.
    let expected = 0.5 / 1.0 + 0.5 / 0.7;
    let before = player(&app, root).phase();
    step(&mut app, 10);
    let rate = player(&app, root).rate();
    assert!((rate - expected).abs() < 1e-4, "{rate}");
    let moved = (player(&app, root).phase() - before).rem_euclid(1.0);
    assert!((moved - 10.0 * FRAME * expected).abs() < 1e-4, "{moved}");
    // The clips' clocks go at their share: the run's clip time runs 0.7 times the walk's.
    let driven = app.world().get::<ClipBlend>(root).unwrap().driven_layers();
    let first = player(&app, root).first_layer().unwrap();
    let speed = |i: usize| driven[first + i].clock.as_ref().unwrap().speed;
    assert!(
        (speed(2) / speed(1) - 0.7).abs() < 1e-3,
        "{} {}",
        speed(1),
        speed(2)
    );
    // Idle has no markers: it keeps its own time.
    assert_eq!(speed(0), 1.0);
}

#[test]
fn with_speed_matching_the_root_moves_at_the_parameters_speed() {
    for target in [0.0f32, 0.5, 1.0, 1.9, 2.8] {
        let mut app = app();
        let clips = locomotion(&mut app);
        let root = spawn(&mut app, space(&clips, true), target, clips[0].clone());
        let start = app.world().get::<Transform>(root).unwrap().translation;
        let walk_time = layer_time(&app, root, 1);
        let frames = 128;
        step(&mut app, frames);
        if target == 0.0 {
            // Standing: the walk's clock holds where the phase left it (no loop from rounding).
            assert!((layer_time(&app, root, 1) - walk_time).abs() < 1e-5);
        }
        let end = app.world().get::<Transform>(root).unwrap().translation;
        let speed = (end - start).length() / (frames as f32 * FRAME);
        assert!(
            (speed - target).abs() < 0.01 * target.max(0.1),
            "{target}: {speed}"
        );
        // The reported move is the same motion, a frame of it.
        let delta = app.world().get::<RootMotionDelta>(root).unwrap();
        assert!(
            (delta.translation.length() - target * FRAME).abs() < 1e-3,
            "{target}"
        );
    }
}

#[test]
fn root_motion_blends_by_the_weights_and_layers_stack_to_them() {
    let mut app = app();
    let clips = locomotion(&mut app);
    let root = spawn(&mut app, space(&clips, false), 1.9, clips[0].clone());
    step(&mut app, 5);
    let p = player(&app, root);
    let (rate, weights, first) = (p.rate(), p.weights().to_vec(), p.first_layer().unwrap());
    // Each clip moves by its speed times its clip time this frame; the root by their blend.
    let driven = app.world().get::<ClipBlend>(root).unwrap().driven_layers();
    let clip_step = |i: usize| driven[first + i].clock.as_ref().unwrap().speed * FRAME;
    let expected = weights[1] * 1.0 * clip_step(1) + weights[2] * 2.8 * clip_step(2);
    let delta = app.world().get::<RootMotionDelta>(root).unwrap();
    assert!(
        (delta.translation.x - expected).abs() < 1e-5,
        "{} against {expected}",
        delta.translation.x
    );
    assert!(rate > 0.0);
    // The stacked layer weights give back the side-by-side weights, from the top down.
    let mut remaining = 1.0;
    let mut shares = [0.0f32; 3];
    for i in (0..3).rev() {
        shares[i] = driven[first + i].weight * remaining;
        remaining -= shares[i];
    }
    for i in 0..3 {
        assert!(
            (shares[i] - weights[i]).abs() < 1e-5,
            "{shares:?} against {weights:?}"
        );
    }
    // The weights follow the parameter, as the 1D space computes them.
    let reference = BlendSpace1D::new(vec![0.0, 1.0, 2.8]).unwrap();
    for speed in [0.0f32, 0.4, 1.0, 2.0, 3.5] {
        app.world_mut()
            .get_mut::<PlayBlendSpace>(root)
            .unwrap()
            .parameters
            .x = speed;
        app.update();
        let mut expected = [0.0; 3];
        reference.weights(speed, &mut expected).unwrap();
        assert_eq!(player(&app, root).weights(), &expected[..], "{speed}");
    }
}

#[test]
fn a_two_dimensional_space_weighs_three_clips_and_blends_their_motion() {
    let mut app = app();
    let (forward, left, still) = {
        let mut clips = app.world_mut().resource_mut::<Assets<KeyframeClip>>();
        // Forward at 1 m/s, and a clip whose hips travel along −Z (a sidestep) at 0.5 m/s.
        let mut side = gait_clip(1.0, 0.0, None);
        let hips = side.track("hips").unwrap().clone();
        let along_z = qa::Vec3Track::new(
            vec![0.0, 1.0],
            [qa::Vec3::new(0.0, 0.9, 0.0), qa::Vec3::new(0.0, 0.9, -0.5)],
            qa::Vec3Interpolation::Linear,
        )
        .unwrap();
        side = side
            .with_track(
                "hips",
                KeyframeTrack::new((*hips.rotation).clone()).with_translation(along_z),
            )
            .with_root_motion_from("hips")
            .unwrap();
        (
            clips.add(gait_clip(1.0, 1.0, None)),
            clips.add(side),
            clips.add(gait_clip(1.0, 0.0, None)),
        )
    };
    let space = BlendSpace::two_d([
        (still.clone(), [0.0, 0.0]),
        (forward, [1.0, 0.0]),
        (left, [0.0, 1.0]),
    ])
    .unwrap();
    let handle = app
        .world_mut()
        .resource_mut::<Assets<BlendSpace>>()
        .add(space);
    let root = app
        .world_mut()
        .spawn((
            PlayClip::new(still),
            PlayBlendSpace::new(handle, Vec2::new(0.25, 0.25)),
        ))
        .id();
    app.world_mut().spawn((Joint::new("hips"), ChildOf(root)));
    step(&mut app, 4);
    let weights = player(&app, root).weights().to_vec();
    assert!(
        (weights[0] - 0.5).abs() < 1e-5 && (weights[1] - 0.25).abs() < 1e-5,
        "{weights:?}"
    );
    // All three 1 s long, by normalised time at rate 1: the root moves by the blend.
    let delta = app
        .world()
        .get::<RootMotionDelta>(root)
        .unwrap()
        .translation;
    let expected = Vec3::new(0.25 * 1.0, 0.0, -0.25 * 0.5) * FRAME;
    assert!(
        (delta - expected).length() < 1e-5,
        "{delta} against {expected}"
    );
}

#[test]
fn blend_space_files_load_with_their_clips_and_bad_ones_name_the_file() {
    let dir = asset_dir("blend_space_files");
    let clip = |duration: f32, marks: (f32, f32)| {
        format!(
            "(duration: {duration}, markers: [(name: \"l\", time: {}), (name: \"r\", time: {})], \
             tracks: {{\"knee\": (times: [0.0, {duration}], rotations: [Quat(1.0, 0.0, 0.0, 0.0), \
             AxisAngle(axis: (1.0, 0.0, 0.0), degrees: 30.0)])}})",
            marks.0, marks.1
        )
    };
    std::fs::create_dir_all(dir.join("locomotion")).unwrap();
    std::fs::write(dir.join("locomotion/walk.qanim.ron"), clip(1.0, (0.0, 0.5))).unwrap();
    std::fs::write(dir.join("locomotion/run.qanim.ron"), clip(0.7, (0.1, 0.45))).unwrap();
    std::fs::write(
        dir.join("locomotion/gait.blend.ron"),
        "(sync_markers: [\"l\", \"r\"], clips: [(clip: \"walk.qanim.ron\", at: 1.0), (clip: \"run.qanim.ron\", at: 2.8)])",
    )
    .unwrap();
    std::fs::write(
        dir.join("locomotion/bad.blend.ron"),
        "(clips: [(clip: \"walk.qanim.ron\", at: 1.0), (clip: \"run.qanim.ron\", at: 1.0)])",
    )
    .unwrap();
    let mut app = file_app(&dir);
    let server = app.world().resource::<AssetServer>().clone();
    let good: Handle<BlendSpace> = server.load("locomotion/gait.blend.ron");
    let bad: Handle<BlendSpace> = server.load("locomotion/bad.blend.ron");
    let walk: Handle<KeyframeClip> = server.load("locomotion/walk.qanim.ron");
    let root = app
        .world_mut()
        .spawn((
            PlayClip::new(walk),
            PlayBlendSpace::new(good.clone(), Vec2::new(1.9, 0.0)),
        ))
        .id();
    app.world_mut().spawn((Joint::new("knee"), ChildOf(root)));
    update_until(&mut app, "the blend space and its clips", |app| {
        app.world()
            .get::<PlayBlendSpace>(root)
            .unwrap()
            .first_layer()
            .is_some()
    });
    let space = app
        .world()
        .resource::<Assets<BlendSpace>>()
        .get(&good)
        .unwrap();
    assert_eq!(space.sync_markers, ["l", "r"]);
    assert_eq!(space.clips.len(), 2);
    step(&mut app, 2);
    let weights = player(&app, root).weights().to_vec();
    assert!((weights[0] - 0.5).abs() < 1e-5, "{weights:?}");
    update_until(&mut app, "the bad file to fail", |app| {
        app.world()
            .resource::<AssetServer>()
            .load_state(&bad)
            .is_failed()
    });
    let state = format!(
        "{:?}",
        app.world().resource::<AssetServer>().load_state(&bad)
    );
    assert!(
        state.contains("bad.blend.ron") && state.contains("same place"),
        "{state}"
    );
}

#[test]
fn played_backward_the_blend_walks_back_in_step() {
    let mut app = app();
    let clips = locomotion(&mut app);
    let root = spawn(&mut app, space(&clips, true), 1.9, clips[0].clone());
    step(&mut app, 20);
    app.world_mut()
        .get_mut::<AnimationClock>(root)
        .unwrap()
        .speed = -1.0;
    let (start, phase) = (
        app.world().get::<Transform>(root).unwrap().translation,
        player(&app, root).phase(),
    );
    for f in 0..64 {
        app.update();
        assert_in_step(&app, root, f);
    }
    // A second back at 1.9 m/s, the phase gone back.
    let end = app.world().get::<Transform>(root).unwrap().translation;
    assert!((end.x - start.x + 1.9).abs() < 0.02, "{start} -> {end}");
    let back = (phase - player(&app, root).phase()).rem_euclid(1.0);
    assert!(back > 0.0, "the phase went back by {back}");
}

#[test]
fn an_edited_blend_space_rebinds_its_layers() {
    let mut app = app();
    let clips = locomotion(&mut app);
    let root = spawn(&mut app, space(&clips, true), 2.0, clips[0].clone());
    // The blend space's layers are the plugin's (the PlayClip stays as written).
    let layers = |app: &App| {
        let blend = app.world().get::<ClipBlend>(root).unwrap();
        assert!(app.world().get::<PlayClip>(root).unwrap().layers.is_empty());
        blend.driven_layers().len()
    };
    assert_eq!(layers(&app), 3);
    // Edited in place (as a reload would): walk and run only.
    let handle = app
        .world()
        .get::<PlayBlendSpace>(root)
        .unwrap()
        .space
        .clone();
    let edited = BlendSpace::one_d([(clips[1].clone(), 1.0), (clips[2].clone(), 3.0)])
        .unwrap()
        .with_sync_markers(["left_foot_down", "right_foot_down"])
        .with_speed_matching();
    *app.world_mut()
        .resource_mut::<Assets<BlendSpace>>()
        .get_mut(&handle)
        .unwrap() = edited;
    step(&mut app, 3);
    assert_eq!(layers(&app), 2);
    let weights = player(&app, root).weights().to_vec();
    assert!(
        (weights[0] - 0.5).abs() < 1e-6 && (weights[1] - 0.5).abs() < 1e-6,
        "{weights:?}"
    );
}

/// A blend space file's errors say where: a bad value at its line and column with what was
/// expected, two clips at one place at the second one's line, a clip that does not load at
/// the line that names it.
#[test]
fn blend_space_errors_name_the_file_the_line_and_what_was_expected() {
    use bevy_quat_anim::clip::load_error_message;
    let dir = asset_dir("blend_space_errors");
    std::fs::create_dir_all(dir.join("locomotion")).unwrap();
    std::fs::write(
        dir.join("locomotion/walk.qanim.ron"),
        "(tracks: {\"knee\": (times: [0.0, 1.0], rotations: [Quat(1.0, 0.0, 0.0, 0.0), Quat(1.0, 0.0, 0.0, 0.0)])})",
    )
    .unwrap();
    let files = [
        (
            "oops",
            "(clips: [\n    (clip: \"walk.qanim.ron\", at: oops),\n])",
        ),
        (
            "twice",
            "(clips: [\n    (clip: \"walk.qanim.ron\", at: 1.0),\n    (clip: \"walk.qanim.ron\", at: 1.0),\n])",
        ),
        (
            "missing",
            "(clips: [\n    (clip: \"walk.qanim.ron\", at: 0.0),\n    (clip: \"wlak.qanim.ron\", at: 1.0),\n])",
        ),
    ];
    for (name, text) in files {
        std::fs::write(dir.join(format!("locomotion/{name}.blend.ron")), text).unwrap();
    }
    let mut app = file_app(&dir);
    let server = app.world().resource::<AssetServer>().clone();
    let [oops, twice, missing] = ["oops", "twice", "missing"]
        .map(|n| server.load::<BlendSpace>(format!("locomotion/{n}.blend.ron")));
    update_until(&mut app, "the files to load or fail", |app| {
        let server = app.world().resource::<AssetServer>();
        let settled = |h: &Handle<BlendSpace>| {
            server.recursive_dependency_load_state(h).is_loaded()
                || server.recursive_dependency_load_state(h).is_failed()
        };
        [&oops, &twice, &missing].into_iter().all(settled)
    });
    let failure = |handle: &Handle<BlendSpace>| match server.load_state(handle) {
        bevy::asset::LoadState::Failed(why) => load_error_message(&why),
        state => panic!("{handle:?} did not fail: {state:?}"),
    };
    let oops_error = failure(&oops);
    assert!(
        oops_error.starts_with("locomotion/oops.blend.ron:2:")
            && oops_error.contains("a number, or a pair (x, y) for 2D")
            && !oops_error.contains('\n'),
        "{oops_error}"
    );
    let twice_error = failure(&twice);
    assert!(
        twice_error.starts_with("locomotion/twice.blend.ron:3:12: ")
            && twice_error.contains("same place"),
        "{twice_error}"
    );
    let spaces = app.world().resource::<Assets<BlendSpace>>();
    let failed = spaces.get(&missing).unwrap().failed_clips(&server);
    assert_eq!(failed.len(), 1, "{failed:?}");
    let text = failed[0].to_string();
    assert!(
        text.starts_with(
            "locomotion/missing.blend.ron:3:12: clip \"wlak.qanim.ron\" did not load: "
        ) && !text.contains('\n'),
        "{text}"
    );
}

/// A skeleton whose assets are all there at an app's very first frame (in which no time
/// passes) starts in its second, as one whose assets arrive later starts in the first frame
/// after they do: the first frame it plays always moves it, so two runs print the same
/// lines whenever their files load.
#[test]
fn a_skeleton_ready_at_the_first_frame_starts_when_time_first_passes() {
    let mut app = App::new();
    app.add_plugins((
        MinimalPlugins,
        AssetPlugin::default(),
        TransformPlugin,
        QuatAnimPlugin,
    ));
    set_frame(&mut app, FRAME);
    let clips = locomotion(&mut app);
    let handle = app
        .world_mut()
        .resource_mut::<Assets<BlendSpace>>()
        .add(space(&clips, true));
    let root = app
        .world_mut()
        .spawn((
            PlayClip::new(clips[0].clone()),
            PlayBlendSpace::new(handle, Vec2::new(1.0, 0.0)),
        ))
        .id();
    app.world_mut().spawn((Joint::new("hips"), ChildOf(root)));
    app.update(); // The first frame: no time passes.
    let blend = app.world().get::<ClipBlend>(root).unwrap();
    assert!(
        blend.waiting_for_assets(),
        "started in a frame without time"
    );
    assert_eq!(player(&app, root).first_layer(), None);
    app.update();
    assert!(
        !app.world()
            .get::<ClipBlend>(root)
            .unwrap()
            .waiting_for_assets()
    );
    let player = player(&app, root);
    assert!(
        player.first_layer().is_some() && player.phase() > 0.0,
        "{}",
        player.phase()
    );
    assert!(app.world().get::<AnimationClock>(root).unwrap().time > 0.0);
}
