//! Clips: the RON format and its errors, loading and hot reload through the asset server,
//! binding by joint name, crossfades, the additive layer and markers.

mod common;

use bevy::prelude::*;
use bevy_quat_anim::ClipFormatError;
use bevy_quat_anim::prelude::*;
use bevy_quat_anim::quat_anim::{self as qa, EulerOrder};
use common::*;

const CLIP: &str = r#"(
    duration: 1.0,
    markers: [(name: "b", time: 0.5), (name: "a", time: 0.25)],
    tracks: {
        "hips": (
            times: [0.0, 0.5],
            rotations: [Quat(2.0, 0.0, 0.0, 0.0), AxisAngle(axis: (0.0, 2.0, 0.0), degrees: 90.0)],
            translation: Some((times: [0.0, 1.0], values: [(0.0, 1.0, 0.0), (1.0, 1.0, 0.0)])),
            scale: Some((times: [0.0, 1.0], values: [(1.0, 1.0, 1.0), (1.0, 2.0, 1.0)])),
        ),
        "knee": (
            times: [0.0, 1.0],
            rotations: [Euler(order: ZYX, degrees: (30.0, -20.0, 60.0)), Euler(order: XZY, degrees: (0.0, 0.0, 0.0))],
            interpolation: Squad,
        ),
        "extra": (times: [0.0], rotations: [Quat(1.0, 0.0, 0.0, 0.0)]),
    },
)"#;

fn deg(d: f32) -> f32 {
    d.to_radians()
}

#[test]
fn every_rotation_notation_reads_as_its_rotation() {
    let clip = KeyframeClip::from_ron_str(CLIP, "test.qanim.ron").unwrap();
    assert_eq!(clip.duration(), 1.0);
    let markers: Vec<(&str, f32)> = clip
        .markers()
        .iter()
        .map(|m| (m.name.as_str(), m.time))
        .collect();
    assert_eq!(markers, vec![("a", 0.25), ("b", 0.5)]);
    let hips = clip.track("hips").unwrap();
    assert_eq!(hips.rotation.keys()[0], qa::Quat::IDENTITY); // Quat(2, 0, 0, 0), normalised
    let quarter = hips.rotation.keys()[1];
    let h = std::f32::consts::FRAC_1_SQRT_2;
    assert!(quarter.max_abs_diff(qa::Quat::new(h, 0.0, h, 0.0)) < 1e-6);
    assert_eq!(
        hips.translation.as_ref().unwrap().sample(0.5),
        qa::Vec3::new(0.5, 1.0, 0.0)
    );
    assert_eq!(
        hips.scale.as_ref().unwrap().sample(0.5),
        qa::Vec3::new(1.0, 1.5, 1.0)
    );
    // Euler ZYX (30, −20, 60) degrees: about Z, then the new Y, then the new X.
    let knee = clip.track("knee").unwrap();
    let expected = qa::Quat::from_axis_angle(qa::Vec3::Z, deg(30.0))
        * qa::Quat::from_axis_angle(qa::Vec3::Y, deg(-20.0))
        * qa::Quat::from_axis_angle(qa::Vec3::X, deg(60.0));
    assert!(knee.rotation.keys()[0].max_abs_diff(expected) < 1e-6);
    assert_eq!(knee.rotation.interpolation(), qa::Interpolation::Squad);
    assert!(knee.rotation.keys()[1].angle_between(qa::Quat::IDENTITY) < 1e-6);
    let _ = EulerOrder::XZY;
}

fn error_of(text: &str) -> ClipFormatError {
    KeyframeClip::from_ron_str(text, "clips/bad.qanim.ron").unwrap_err()
}

#[test]
fn malformed_clips_name_file_line_column_and_what_was_expected() {
    let missing_comma =
        "(\n  tracks: {\n    \"a\": (times: [0.0] rotations: [Quat(1.0, 0.0, 0.0, 0.0)]),\n  },\n)";
    let e = error_of(missing_comma);
    assert_eq!((e.path.as_str(), e.line), ("clips/bad.qanim.ron", 3));
    assert!(e.column > 10, "{e}");
    assert!(e.to_string().starts_with("clips/bad.qanim.ron:3:"), "{e}");

    let unsorted = "(\n  tracks: {\n    \"knee\": (times: [0.0, 2.0, 1.0], rotations: [Quat(1.0, 0.0, 0.0, 0.0), Quat(1.0, 0.0, 0.0, 0.0), Quat(1.0, 0.0, 0.0, 0.0)]),\n  },\n)";
    let e = error_of(unsorted);
    assert_eq!(e.line, 3);
    assert!(
        e.message.contains("track \"knee\"") && e.message.contains("key time 2 is 1"),
        "{e}"
    );

    let zero_axis = "(tracks: {\"a\": (times: [0.0], rotations: [AxisAngle(axis: (0.0, 0.0, 0.0), degrees: 10.0)])})";
    assert!(
        error_of(zero_axis)
            .message
            .contains("rotation 0: axis (0.0, 0.0, 0.0) has no direction")
    );

    let unknown_field = "(tracks: {}, speed: 2.0)";
    assert!(
        error_of(unknown_field).message.contains("speed"),
        "{}",
        error_of(unknown_field)
    );

    let unknown_notation = "(tracks: {\"a\": (times: [0.0], rotations: [Degrees(10.0)])})";
    let e = error_of(unknown_notation);
    assert!(e.message.contains("Degrees"), "{e}");

    let late_marker =
        "(\n duration: 1.0,\n markers: [(name: \"step\", time: 2.0)],\n tracks: {},\n)";
    let e = error_of(late_marker);
    assert_eq!(e.line, 3);
    assert!(e.message.contains("after the clip's end"), "{e}");

    let negative = "(duration: -1.0, tracks: {})";
    assert!(error_of(negative).message.contains("0 or more seconds"));
    let mismatched =
        "(tracks: {\"a\": (times: [0.0, 1.0], rotations: [Quat(1.0, 0.0, 0.0, 0.0)])})";
    assert!(
        error_of(mismatched)
            .message
            .contains("1 values for 2 key times")
    );
}

/// A skeleton root playing `clip`, with joints `hips` → `knee` and `toe` (which the clip
/// lacks). Returns (root, hips, knee, toe).
fn spawn_skeleton(app: &mut App, clip: Handle<KeyframeClip>) -> (Entity, Entity, Entity, Entity) {
    let root = app.world_mut().spawn(PlayClip::new(clip)).id();
    let hips = app
        .world_mut()
        .spawn((Joint::new("hips"), ChildOf(root)))
        .id();
    let knee = app
        .world_mut()
        .spawn((Joint::new("knee"), ChildOf(hips)))
        .id();
    let toe = app
        .world_mut()
        .spawn((Joint::new("toe"), ChildOf(knee)))
        .id();
    (root, hips, knee, toe)
}

fn rotation(app: &App, e: Entity) -> Quat {
    app.world().get::<Transform>(e).unwrap().rotation
}

/// Whether `joint` takes its pose from a skeleton's binding.
fn is_bound(app: &App, joint: Entity) -> bool {
    app.world()
        .get::<PoseSlot>(joint)
        .is_some_and(|s| s.is_bound())
}

/// The time of the first layer of `root`'s `PlayClip`.
fn layer_time(app: &App, root: Entity) -> f32 {
    let clock = app.world().get::<AnimationClock>(root).unwrap();
    app.world().get::<PlayClip>(root).unwrap().layers[0].time(clock)
}

/// The weight of the crossfade `root` is in, if one is under way.
fn crossfade_weight(app: &App, root: Entity) -> Option<f32> {
    app.world().get::<ClipBlend>(root)?.crossfade_weight()
}

fn time(app: &App, root: Entity) -> f32 {
    app.world().get::<AnimationClock>(root).unwrap().time
}

#[test]
fn a_clip_file_loads_binds_by_name_and_reports_mismatches() {
    let dir = asset_dir("load");
    std::fs::write(dir.join("walk.qanim.ron"), CLIP).unwrap();
    let mut app = file_app(&dir);
    let handle: Handle<KeyframeClip> = app.world().resource::<AssetServer>().load("walk.qanim.ron");
    let (root, hips, knee, toe) = spawn_skeleton(&mut app, handle.clone());
    update_until(&mut app, "the clip to bind", |app| is_bound(app, knee));
    step(&mut app, 3);
    let clip = app
        .world()
        .resource::<Assets<KeyframeClip>>()
        .get(&handle)
        .unwrap()
        .clone();
    let t = time(&app, root);
    assert!(t > 0.0);
    for (name, joint) in [("hips", hips), ("knee", knee)] {
        let expected = to_bevy(clip.track(name).unwrap().rotation.sample(t));
        assert!(
            rotation_diff(rotation(&app, joint), expected) < 1e-6,
            "{name}"
        );
    }
    assert_eq!(rotation(&app, toe), Quat::IDENTITY);
    let blend = app.world().get::<ClipBlend>(root).unwrap();
    assert_eq!(blend.unmatched_tracks(), ["extra"]);
    assert_eq!(blend.unanimated_joints(), ["toe"]);
    // The clip's duration drives the clock.
    assert_eq!(
        app.world().get::<AnimationClock>(root).unwrap().duration(),
        1.0
    );
}

#[test]
fn hot_reload_rebinds_and_a_broken_edit_keeps_the_last_good_clip() {
    let dir = asset_dir("reload");
    let path = dir.join("walk.qanim.ron");
    std::fs::write(&path, CLIP).unwrap();
    let mut app = file_app(&dir);
    let handle: Handle<KeyframeClip> = app.world().resource::<AssetServer>().load("walk.qanim.ron");
    let (root, _, knee, _) = spawn_skeleton(&mut app, handle.clone());
    update_until(&mut app, "the first load", |app| is_bound(app, knee));
    app.world_mut()
        .get_mut::<AnimationClock>(root)
        .unwrap()
        .paused = true;

    // Edit: the knee now holds 45° about x.
    let edited = CLIP.replace(
        "Euler(order: ZYX, degrees: (30.0, -20.0, 60.0)), Euler(order: XZY, degrees: (0.0, 0.0, 0.0))",
        "AxisAngle(axis: (1.0, 0.0, 0.0), degrees: 45.0), AxisAngle(axis: (1.0, 0.0, 0.0), degrees: 45.0)",
    );
    assert_ne!(edited, CLIP);
    std::fs::write(&path, &edited).unwrap();
    app.world()
        .resource::<AssetServer>()
        .reload("walk.qanim.ron");
    let bent = Quat::from_rotation_x(45f32.to_radians());
    update_until(&mut app, "the edit to play", |app| {
        rotation_diff(rotation(app, knee), bent) < 1e-6
    });

    // A broken edit: the error is logged, the last good clip keeps playing, the app runs on.
    std::fs::write(&path, "(tracks: { \"knee\": (times: [0.0] ").unwrap();
    app.world()
        .resource::<AssetServer>()
        .reload("walk.qanim.ron");
    update_until(&mut app, "the broken reload to fail", |app| {
        app.world()
            .resource::<AssetServer>()
            .load_state(&handle)
            .is_failed()
    });
    step(&mut app, 10);
    assert!(rotation_diff(rotation(&app, knee), bent) < 1e-6);
    let clip = app
        .world()
        .resource::<Assets<KeyframeClip>>()
        .get(&handle)
        .unwrap();
    assert!(clip.track("knee").is_some());
}

#[test]
fn a_missing_or_malformed_file_leaves_the_app_running() {
    let dir = asset_dir("missing");
    std::fs::write(dir.join("bad.qanim.ron"), "(tracks: {\"a\": oops})").unwrap();
    let mut app = file_app(&dir);
    let server = app.world().resource::<AssetServer>().clone();
    let bad: Handle<KeyframeClip> = server.load("bad.qanim.ron");
    let missing: Handle<KeyframeClip> = server.load("missing.qanim.ron");
    let (root, _, knee, _) = spawn_skeleton(&mut app, bad.clone());
    app.world_mut().spawn(PlayClip::new(missing.clone()));
    update_until(&mut app, "both loads to fail", |app| {
        let server = app.world().resource::<AssetServer>();
        server.load_state(&bad).is_failed() && server.load_state(&missing).is_failed()
    });
    step(&mut app, 10);
    assert!(!is_bound(&app, knee));
    assert_eq!(
        time(&app, root),
        0.0,
        "no clip, no duration: the clock holds"
    );
}

/// A skeleton's time starts the frame what it plays has loaded, however long that takes:
/// while a layer's clip is still loading its clock holds at 0 (the base clip is there
/// already); from the frame the layer arrives it advances a frame's time a frame. A layer
/// whose clip failed to load does not hold it.
#[test]
fn the_clock_starts_when_the_clips_have_loaded_and_a_failed_layer_does_not_hold_it() {
    use std::sync::Arc;
    use std::sync::atomic::{AtomicBool, Ordering};
    let dir = asset_dir("hold");
    let mut app = file_app(&dir);
    let base = app
        .world_mut()
        .resource_mut::<Assets<KeyframeClip>>()
        .add(turn_clip("knee", qa::Vec3::X, 90.0));
    let server = app.world().resource::<AssetServer>().clone();
    // A clip that stays loading until the test lets it arrive.
    let arrive = Arc::new(AtomicBool::new(false));
    let released = arrive.clone();
    let layer = server.add_async(async move {
        while !released.load(Ordering::SeqCst) {
            bevy::tasks::futures_lite::future::yield_now().await;
        }
        Ok::<_, std::io::Error>(turn_clip("knee", qa::Vec3::Y, 30.0))
    });
    let missing: Handle<KeyframeClip> = server.load("missing.qanim.ron");
    let play = PlayClip::new(base)
        .with_layer(ClipLayer::new(layer.clone()).with_weight(0.5))
        .with_layer(ClipLayer::new(missing.clone()));
    let root = app.world_mut().spawn(play).id();
    let waiting = |app: &App| {
        app.world()
            .get::<ClipBlend>(root)
            .unwrap()
            .waiting_for_assets()
    };
    update_until(&mut app, "the missing clip to fail", |app| {
        app.world()
            .resource::<AssetServer>()
            .load_state(&missing)
            .is_failed()
    });
    step(&mut app, 5);
    assert!(waiting(&app), "a layer's clip is still loading");
    assert_eq!(time(&app, root), 0.0, "held while it loads");
    arrive.store(true, Ordering::SeqCst);
    update_until(&mut app, "the clock to start", |app| !waiting(app));
    // The frame it started in advanced it once; each frame after, once more.
    assert_eq!(time(&app, root), FRAME);
    step(&mut app, 3);
    assert_eq!(time(&app, root), 4.0 * FRAME);
}

/// A two-key clip turning `joint` about `axis` from 0 to `degrees` over 1 s.
fn turn_clip(joint: &str, axis: qa::Vec3, degrees: f32) -> KeyframeClip {
    let track = qa::RotationTrack::new(
        vec![0.0, 1.0],
        vec![
            qa::Quat::IDENTITY,
            qa::Quat::from_axis_angle(axis, degrees.to_radians()),
        ],
        qa::Interpolation::Slerp,
    )
    .unwrap();
    KeyframeClip::new().with_track(joint, KeyframeTrack::new(track))
}

#[test]
fn crossfade_weights_at_start_middle_and_end() {
    let mut app = app();
    let (walk, idle) = {
        let mut clips = app.world_mut().resource_mut::<Assets<KeyframeClip>>();
        (
            clips.add(turn_clip("knee", qa::Vec3::X, 90.0)),
            clips.add(turn_clip("knee", qa::Vec3::Z, 60.0)),
        )
    };
    let (root, _, knee, _) = spawn_skeleton(&mut app, walk.clone());
    step(&mut app, 32); // walk at 0.5
    app.world_mut()
        .get_mut::<PlayClip>(root)
        .unwrap()
        .crossfade_to(idle.clone(), 0.5);
    let (walk_clip, idle_clip) = {
        let clips = app.world().resource::<Assets<KeyframeClip>>();
        (
            clips.get(&walk).unwrap().clone(),
            clips.get(&idle).unwrap().clone(),
        )
    };
    let check = |app: &App, expected_weight: f32| {
        let blend = app.world().get::<ClipBlend>(root).unwrap();
        let weight = blend.crossfade_weight().unwrap();
        assert!(
            (weight - expected_weight).abs() < 1e-5,
            "weight {weight}, expected {expected_weight}"
        );
        let old = walk_clip
            .track("knee")
            .unwrap()
            .rotation
            .sample(blend.fading_time().unwrap());
        let new = idle_clip
            .track("knee")
            .unwrap()
            .rotation
            .sample(time(app, root));
        // Two override layers at weights 1 − w and w: their normalised sum, nlerp.
        let expected = to_bevy(old.nlerp(new, weight));
        assert!(rotation_diff(rotation(app, knee), expected) < 1e-6);
    };
    app.update();
    // First frame of the fade: elapsed 1/64 of 0.5 s.
    let u = FRAME / 0.5;
    check(&app, u * u * (3.0 - 2.0 * u));
    assert_eq!(time(&app, root), FRAME, "the new clip starts at 0");
    assert_eq!(
        app.world().get::<ClipBlend>(root).unwrap().fading_time(),
        Some(0.5 + FRAME)
    );
    step(&mut app, 15);
    check(&app, 0.5); // smoothstep(½) = ½
    step(&mut app, 16);
    assert_eq!(crossfade_weight(&app, root), None);
    let expected = to_bevy(
        idle_clip
            .track("knee")
            .unwrap()
            .rotation
            .sample(time(&app, root)),
    );
    assert!(rotation_diff(rotation(&app, knee), expected) < 1e-6);
}

/// A skeleton whose knee walks (90° about X over 1 s) with a wave (40° about Y) added at
/// `weight`: the app, the root and the knee.
fn knee_walking_with_a_wave(weight: f32) -> (App, Entity, Entity) {
    let mut app = app();
    let (walk, wave) = {
        let mut clips = app.world_mut().resource_mut::<Assets<KeyframeClip>>();
        (
            clips.add(turn_clip("knee", qa::Vec3::X, 90.0)),
            clips.add(turn_clip("knee", qa::Vec3::Y, 40.0)),
        )
    };
    let (root, _, knee, _) = spawn_skeleton(&mut app, walk.clone());
    app.world_mut()
        .entity_mut(root)
        .insert(PlayClip::new(walk).with_additive(wave, weight));
    (app, root, knee)
}

#[test]
fn an_additive_layer_adds_its_offset_scaled_by_weight() {
    let (mut app, root, knee) = knee_walking_with_a_wave(0.5);
    step(&mut app, 16);
    let t = time(&app, root);
    let additive_time = layer_time(&app, root);
    assert_eq!(t, additive_time);
    let base = qa::Quat::from_axis_angle(qa::Vec3::X, (90.0 * t).to_radians());
    let offset = qa::Quat::from_axis_angle(qa::Vec3::Y, (0.5 * 40.0 * additive_time).to_radians());
    assert!(rotation_diff(rotation(&app, knee), to_bevy(base * offset)) < 1e-5);
}

#[test]
fn changing_the_additive_weight_every_frame_never_rebinds() {
    let (mut app, root, knee) = knee_walking_with_a_wave(0.0);
    step(&mut app, 2);
    let bindings = |app: &App| app.world().get::<SkeletonPose>(root).unwrap().bindings();
    let bound = bindings(&app);
    assert!(bound >= 1, "bound once the clips are in");
    for frame in 0..24 {
        let weight = frame as f32 / 23.0;
        let mut play = app.world_mut().get_mut::<PlayClip>(root).unwrap();
        play.layers[0].weight = weight;
        step(&mut app, 1);
        assert_eq!(
            bindings(&app),
            bound,
            "frame {frame}: a weight is not a binding"
        );
        // The weight set this frame is the one played this frame.
        let (t, additive_time) = (time(&app, root), layer_time(&app, root));
        let base = qa::Quat::from_axis_angle(qa::Vec3::X, (90.0 * t).to_radians());
        let offset =
            qa::Quat::from_axis_angle(qa::Vec3::Y, (weight * 40.0 * additive_time).to_radians());
        assert!(
            rotation_diff(rotation(&app, knee), to_bevy(base * offset)) < 1e-5,
            "frame {frame}"
        );
    }
    // Speed and pause are parameters too; another clip is a binding.
    app.world_mut()
        .get_mut::<AnimationClock>(root)
        .unwrap()
        .speed = 0.5;
    step(&mut app, 1);
    assert_eq!(bindings(&app), bound);
    let idle = app
        .world_mut()
        .resource_mut::<Assets<KeyframeClip>>()
        .add(turn_clip("knee", qa::Vec3::Z, 10.0));
    app.world_mut()
        .get_mut::<PlayClip>(root)
        .unwrap()
        .crossfade_to(idle, 0.25);
    step(&mut app, 1);
    assert_eq!(bindings(&app), bound + 1, "a crossfade binds the new clip");
}

/// The markers crossed, in order, as the observer saw them.
#[derive(Resource, Default)]
struct Crossed(Vec<String>);

fn marker_app(clock: AnimationClock) -> (App, Entity) {
    let mut app = app();
    app.init_resource::<Crossed>();
    app.add_observer(|event: On<MarkerCrossed>, mut crossed: ResMut<Crossed>| {
        crossed.0.push(event.marker.clone());
    });
    let clip = KeyframeClip::from_ron_str(CLIP, "markers").unwrap();
    let handle = app
        .world_mut()
        .resource_mut::<Assets<KeyframeClip>>()
        .add(clip);
    let root = app.world_mut().spawn((PlayClip::new(handle), clock)).id();
    (app, root)
}

fn take_crossed(app: &mut App) -> Vec<String> {
    std::mem::take(&mut app.world_mut().resource_mut::<Crossed>().0)
}

#[test]
fn markers_fire_once_per_crossing() {
    // Forward through two loops, one frame at a time: a, b, a, b (the wrap crosses none).
    let (mut app, _) = marker_app(AnimationClock::default());
    step(&mut app, 128);
    assert_eq!(take_crossed(&mut app), ["a", "b", "a", "b"]);

    // One 2.25 s frame from 0: a b | a b | a.
    let (mut app, _) = marker_app(AnimationClock::default());
    set_frame(&mut app, 2.25);
    app.update();
    assert_eq!(take_crossed(&mut app), ["a", "b", "a", "b", "a"]);

    // Backward from 0.75 to 0.125: b then a.
    let (mut app, _) = marker_app(AnimationClock::default().with_speed(-1.0).with_time(0.75));
    step(&mut app, 40);
    assert_eq!(take_crossed(&mut app), ["b", "a"]);

    // Ping-pong over one second and a half: a b, then back past b.
    let (mut app, _) = marker_app(AnimationClock::default().with_repeat(Repeat::PingPong));
    step(&mut app, 96);
    assert_eq!(take_crossed(&mut app), ["a", "b", "b"]);

    // Paused: nothing, however long.
    let (mut app, root) = marker_app(AnimationClock::default());
    app.world_mut()
        .get_mut::<AnimationClock>(root)
        .unwrap()
        .paused = true;
    step(&mut app, 100);
    assert!(take_crossed(&mut app).is_empty());

    // Scrubbing over a marker fires nothing; playing on from there fires what comes next.
    app.world_mut()
        .get_mut::<AnimationClock>(root)
        .unwrap()
        .paused = false;
    app.world_mut()
        .get_mut::<AnimationClock>(root)
        .unwrap()
        .time = 0.4;
    step(&mut app, 8); // 0.4 → 0.525
    assert_eq!(take_crossed(&mut app), ["b"]);
}

/// A clip whose "hips" travel at `speed` from heading +X over 1 s at 0.9 m up, turning
/// `degrees` about +Y on the way (so along an arc), with a "knee" that bends.
fn travelling_clip(speed: f32, degrees: f32) -> KeyframeClip {
    let turn = degrees.to_radians();
    let keys = 16;
    let times: Vec<f32> = (0..=keys).map(|i| i as f32 / keys as f32).collect();
    let steady = qa::root_motion::RootMotion {
        start: qa::Vec3::ZERO,
        velocity: qa::Vec3::new(speed, 0.0, 0.0),
        turn_rate: turn,
    };
    let at = |t: f32| steady.position(t) + qa::Vec3::new(0.0, 0.9, 0.0);
    let translation = qa::Vec3Track::new(
        times.clone(),
        times.iter().map(|&t| at(t)).collect::<Vec<_>>(),
        qa::Vec3Interpolation::Linear,
    )
    .unwrap();
    let rotation = qa::RotationTrack::new(
        times.clone(),
        times
            .iter()
            .map(|&t| qa::Quat::from_axis_angle(qa::Vec3::Y, turn * t))
            .collect::<Vec<_>>(),
        qa::Interpolation::Slerp,
    )
    .unwrap();
    turn_clip("knee", qa::Vec3::X, 10.0)
        .with_track(
            "hips",
            KeyframeTrack::new(rotation).with_translation(translation),
        )
        .with_duration(1.0)
        .with_root_motion_from("hips")
        .unwrap()
}

/// A root with a "hips" joint playing `clip`, facing `facing`.
fn travelling_root(app: &mut App, clip: KeyframeClip, facing: Transform) -> (Entity, Entity) {
    let handle = app
        .world_mut()
        .resource_mut::<Assets<KeyframeClip>>()
        .add(clip);
    let root = app.world_mut().spawn((PlayClip::new(handle), facing)).id();
    let hips = app
        .world_mut()
        .spawn((Joint::new("hips"), ChildOf(root)))
        .id();
    (root, hips)
}

#[test]
fn root_motion_from_the_hips_moves_the_root_and_keeps_the_hips_over_it() {
    let mut app = app();
    let facing_z = Transform::from_rotation(Quat::from_rotation_y(-std::f32::consts::FRAC_PI_2));
    let (root, hips) = travelling_root(&mut app, travelling_clip(1.5, 0.0), facing_z);
    for _ in 0..96 {
        // One and a half play-throughs, across a loop wrap: the hips stay over the root.
        step(&mut app, 1);
        let local = app.world().get::<Transform>(hips).unwrap().translation;
        assert!(
            (local - Vec3::new(0.0, 0.9, 0.0)).length() < 1e-4,
            "{local}"
        );
    }
    let at = app.world().get::<Transform>(root).unwrap().translation;
    // 2.25 m along the root's own +X, which faces world +Z.
    assert!((at - Vec3::new(0.0, 0.0, 2.25)).length() < 1e-3, "{at}");
    // The reported move: this frame's 1.5 m/s, in the root's frame.
    let delta = *app.world().get::<RootMotionDelta>(root).unwrap();
    let expected = Vec3::new(1.5 * FRAME, 0.0, 0.0);
    assert!((delta.translation - expected).length() < 1e-5, "{delta:?}");
    assert!(delta.rotation.angle_between(Quat::IDENTITY) < 1e-6);
    // Backward play walks back; pausing stands still.
    app.world_mut()
        .get_mut::<AnimationClock>(root)
        .unwrap()
        .speed = -1.0;
    step(&mut app, 32);
    let back = app.world().get::<Transform>(root).unwrap().translation;
    assert!((back - Vec3::new(0.0, 0.0, 1.5)).length() < 1e-3, "{back}");
    app.world_mut()
        .get_mut::<AnimationClock>(root)
        .unwrap()
        .paused = true;
    step(&mut app, 10);
    assert_eq!(
        app.world().get::<Transform>(root).unwrap().translation,
        back
    );
    assert_eq!(
        app.world()
            .get::<RootMotionDelta>(root)
            .unwrap()
            .translation,
        Vec3::ZERO
    );
}

#[test]
fn a_turning_clip_turns_the_root_and_a_controller_can_take_the_move_instead() {
    let mut app = app();
    // A quarter turn to the left on an arc of radius 1 m in 1 s: arc length π/2.
    let clip = travelling_clip(std::f32::consts::FRAC_PI_2, 90.0);
    let (root, _) = travelling_root(&mut app, clip.clone(), Transform::default());
    let frames = (1.0 / FRAME).round() as usize; // one play-through
    step(&mut app, frames);
    let t = *app.world().get::<Transform>(root).unwrap();
    let facing = t.rotation * Vec3::X;
    assert!(
        (facing - Vec3::new(0.0, 0.0, -1.0)).length() < 1e-3,
        "{facing}"
    );
    assert!(
        (t.translation - Vec3::new(1.0, 0.0, -1.0)).length() < 2e-3,
        "{}",
        t.translation
    );
    // Reported only: the root stays, the deltas add up to the same quarter circle.
    let mut app = common::app();
    let (root, _) = travelling_root(&mut app, clip, Transform::default());
    app.world_mut()
        .get_mut::<RootMotionDelta>(root)
        .unwrap()
        .apply = false;
    let mut controller = Transform::default();
    for _ in 0..frames {
        step(&mut app, 1);
        let delta = *app.world().get::<RootMotionDelta>(root).unwrap();
        assert!(!delta.apply);
        controller.translation += controller.rotation * delta.translation;
        controller.rotation *= delta.rotation;
    }
    assert_eq!(
        *app.world().get::<Transform>(root).unwrap(),
        Transform::default()
    );
    assert!((controller.translation - Vec3::new(1.0, 0.0, -1.0)).length() < 2e-3);
}

#[test]
fn root_motion_blends_through_a_crossfade() {
    let mut app = app();
    let (slow, fast) = {
        let mut clips = app.world_mut().resource_mut::<Assets<KeyframeClip>>();
        (
            clips.add(travelling_clip(1.0, 0.0)),
            clips.add(travelling_clip(3.0, 0.0)),
        )
    };
    let root = app
        .world_mut()
        .spawn((PlayClip::new(slow), Joint::new("unused")))
        .id();
    step(&mut app, 10);
    app.world_mut()
        .get_mut::<PlayClip>(root)
        .unwrap()
        .crossfade_to(fast, 0.5);
    step(&mut app, 15);
    let weight = app
        .world()
        .get::<ClipBlend>(root)
        .unwrap()
        .crossfade_weight()
        .unwrap();
    assert!(weight > 0.2 && weight < 0.8, "{weight}");
    let delta = app
        .world()
        .get::<RootMotionDelta>(root)
        .unwrap()
        .translation;
    let expected = ((1.0 - weight) * 1.0 + weight * 3.0) * FRAME;
    assert!(
        (delta.x - expected).abs() < 1e-5,
        "{} against {expected}",
        delta.x
    );
}

#[test]
fn root_motion_from_a_joint_without_a_track_is_an_error_naming_it() {
    let err = turn_clip("knee", qa::Vec3::X, 10.0)
        .with_root_motion_from("hips")
        .unwrap_err();
    assert_eq!(err.joint, "hips");
    assert!(err.to_string().contains("no track"), "{err}");
    let text = "(\n    root_motion: \"pelvis\",\n    tracks: {\n        \"knee\": (times: [0.0], rotations: [Quat(1.0, 0.0, 0.0, 0.0)]),\n    },\n)";
    let err = KeyframeClip::from_ron_str(text, "clips/bad.qanim.ron").unwrap_err();
    assert_eq!((err.line, err.column), (2, 18), "{err}");
    assert!(err.message.contains("pelvis"), "{err}");
}

/// Two tracks: `first` turning about X, `second` about Z, each by its own angle over 1 s.
fn two_joint_clip(first: (&str, f32), second: (&str, f32)) -> KeyframeClip {
    let track =
        |axis: qa::Vec3, degrees: f32| turn_clip("x", axis, degrees).track("x").unwrap().clone();
    KeyframeClip::new()
        .with_track(first.0, track(qa::Vec3::X, first.1))
        .with_track(second.0, track(qa::Vec3::Z, second.1))
}

#[test]
fn layers_blend_by_joint_name_whatever_the_clips_track_order() {
    // The walk packs [hips, knee], the idle [knee, toe] and the wave [aa_unused, knee]: the
    // knee is a different track index in each, and only it is shared by all three.
    let mut app = app();
    let (walk, idle, wave) = {
        let mut clips = app.world_mut().resource_mut::<Assets<KeyframeClip>>();
        (
            clips.add(two_joint_clip(("hips", 30.0), ("knee", 90.0))),
            clips.add(two_joint_clip(("knee", -60.0), ("toe", 45.0))),
            clips.add(two_joint_clip(("aa_unused", 80.0), ("knee", 40.0))),
        )
    };
    let (root, hips, knee, toe) = spawn_skeleton(&mut app, walk.clone());
    app.world_mut()
        .entity_mut(root)
        .insert(PlayClip::new(walk.clone()).with_additive(wave.clone(), 0.5));
    step(&mut app, 16);
    app.world_mut()
        .get_mut::<PlayClip>(root)
        .unwrap()
        .crossfade_to(idle.clone(), 0.5);
    step(&mut app, 8);
    let clips = app.world().resource::<Assets<KeyframeClip>>();
    let sample = |clip: &Handle<KeyframeClip>, joint: &str, t: f32| {
        clips
            .get(clip)
            .unwrap()
            .track(joint)
            .unwrap()
            .rotation
            .sample(t)
    };
    let blend = app.world().get::<ClipBlend>(root).unwrap();
    let (weight, old_time) = (
        blend.crossfade_weight().unwrap(),
        blend.fading_time().unwrap(),
    );
    let (t, additive_time) = (time(&app, root), layer_time(&app, root));
    let offset = qa::Quat::IDENTITY.slerp(sample(&wave, "knee", additive_time), 0.5);
    let knee_expected = sample(&walk, "knee", old_time).nlerp(sample(&idle, "knee", t), weight);
    assert!(rotation_diff(rotation(&app, knee), to_bevy(knee_expected * offset)) < 1e-6);
    // The toe is only in the incoming clip: covered by it alone, played as it is (its weight
    // is above the rest threshold), and no additive.
    assert!(weight > 0.1, "weight {weight}");
    assert!(rotation_diff(rotation(&app, toe), to_bevy(sample(&idle, "toe", t))) < 1e-6);
    let pose = app.world().get::<SkeletonPose>(root).unwrap();
    assert_eq!(pose.len(), 3, "a slot per joint any bound clip animates");
    // The hips are only in the outgoing clip: as it fades out, they settle at their rest.
    step(&mut app, 40);
    assert!(
        app.world()
            .get::<ClipBlend>(root)
            .unwrap()
            .crossfade_weight()
            .is_none()
    );
    assert!(rotation_diff(rotation(&app, hips), Quat::IDENTITY) < 1e-6);
}

#[test]
fn removing_play_clip_stops_the_clip_and_the_joints_own_tracks_play_again() {
    let (mut app, root, knee) = knee_walking_with_a_wave(1.0);
    step(&mut app, 8);
    let blend = app.world().get::<ClipBlend>(root).unwrap();
    assert_eq!(blend.bound_joints(), ["knee"]);
    // The clip's tracks are bound, not copied onto the joints.
    assert!(app.world().get::<KeyframeTrack>(knee).is_none());
    assert!(is_bound(&app, knee));
    app.world_mut().entity_mut(root).remove::<PlayClip>();
    step(&mut app, 1);
    let held = rotation(&app, knee);
    step(&mut app, 7);
    // No clip and no track of its own: the knee is unbound and holds its last pose, and the
    // clock has nothing to play (no duration).
    assert!(!is_bound(&app, knee));
    assert_eq!(rotation(&app, knee), held);
    let clock = app.world().get::<AnimationClock>(root).unwrap();
    assert_eq!(clock.duration(), 0.0);
    // And a new track inserted now plays.
    let still = KeyframeTrack::new(
        qa::RotationTrack::new(
            vec![0.0],
            vec![qa::Quat::from_axis_angle(qa::Vec3::Z, 0.5)],
            qa::Interpolation::Step,
        )
        .unwrap(),
    );
    app.world_mut().entity_mut(knee).insert(still);
    app.update();
    assert!(rotation_diff(rotation(&app, knee), Quat::from_rotation_z(0.5)) < 1e-6);
}

/// A clip turning each of `joints` about `axis` by `degrees` over 1 s, with a marker at
/// 0.5 s named `marker`.
fn turns(joints: &[&str], axis: qa::Vec3, degrees: f32, marker: &str) -> KeyframeClip {
    joints
        .iter()
        .fold(KeyframeClip::new(), |clip, joint| {
            let one = turn_clip(joint, axis, degrees);
            clip.with_track(*joint, one.track(joint).unwrap().clone())
        })
        .with_marker(marker, 0.5)
}

/// A body: hips, with a leg and a spine below, an arm below the spine; it walks (every joint
/// 90° about X) with a wave (spine, arm and leg 60° about Z) as an override layer masked to
/// the spine and everything below it, at `weight`.
fn body_walking_with_a_masked_wave(weight: f32) -> (App, Entity, [Entity; 4]) {
    let mut app = app();
    let (walk, wave) = {
        let mut clips = app.world_mut().resource_mut::<Assets<KeyframeClip>>();
        (
            clips.add(turns(
                &["hips", "leg", "spine", "arm"],
                qa::Vec3::X,
                90.0,
                "step",
            )),
            clips.add(turns(&["leg", "spine", "arm"], qa::Vec3::Z, 60.0, "wave")),
        )
    };
    let wave = ClipLayer::new(wave)
        .with_weight(weight)
        .with_mask(LayerMask::new().with_below("spine", 1.0));
    let (root, joints) = spawn_body(&mut app, PlayClip::new(walk).with_layer(wave));
    (app, root, joints)
}

/// The body's root playing `play`, with hips, a leg and a spine below them and an arm below
/// the spine: the root and the four joints.
fn spawn_body(app: &mut App, play: PlayClip) -> (Entity, [Entity; 4]) {
    let root = app.world_mut().spawn(play).id();
    let mut spawn = |name: &str, parent: Entity| {
        app.world_mut()
            .spawn((Joint::new(name), ChildOf(parent)))
            .id()
    };
    let hips = spawn("hips", root);
    let leg = spawn("leg", hips);
    let spine = spawn("spine", hips);
    let arm = spawn("arm", spine);
    (root, [hips, leg, spine, arm])
}

/// A layer over a few of a skeleton's joints is blended over those alone (the base sampled
/// straight into the pose): an additive lean of the spine and the arm (30° about Y) and a wave
/// over the arm (60° about Z) at `weight`, over the body's walk. Each joint is what the
/// formulas give, the ones no layer covers the walk's exactly.
#[test]
fn layers_over_a_few_joints_blend_those_and_leave_the_rest_the_walks() {
    let mut app = app();
    let [walk, lean, wave] = {
        let mut clips = app.world_mut().resource_mut::<Assets<KeyframeClip>>();
        let walk = turns(&["hips", "leg", "spine", "arm"], qa::Vec3::X, 90.0, "step");
        [
            clips.add(walk),
            clips.add(turns(&["spine", "arm"], qa::Vec3::Y, 30.0, "lean")),
            clips.add(turns(&["arm"], qa::Vec3::Z, 60.0, "wave")),
        ]
    };
    let weight = 0.4;
    let play = PlayClip::new(walk)
        .with_layer(ClipLayer::new(wave).with_weight(weight))
        .with_additive(lean, 0.5);
    let (root, [hips, leg, spine, arm]) = spawn_body(&mut app, play);
    for frame in 0..6 {
        step(&mut app, 5);
        let t = time(&app, root);
        let about = |axis, degrees: f32| qa::Quat::from_axis_angle(axis, degrees.to_radians());
        let walk = about(qa::Vec3::X, 90.0 * t);
        let clock = app.world().get::<AnimationClock>(root).unwrap();
        let lean_time = app.world().get::<PlayClip>(root).unwrap().layers[1].time(clock);
        let lean = about(qa::Vec3::Y, 0.5 * 30.0 * lean_time);
        let wave = about(qa::Vec3::Z, 60.0 * t);
        for joint in [hips, leg] {
            assert!(
                rotation_diff(rotation(&app, joint), to_bevy(walk)) < 1e-6,
                "frame {frame}: untouched"
            );
        }
        let leaning = to_bevy(walk * lean);
        assert!(
            rotation_diff(rotation(&app, spine), leaning) < 1e-5,
            "frame {frame}"
        );
        let waving = to_bevy(walk.nlerp(wave, weight) * lean);
        assert!(
            rotation_diff(rotation(&app, arm), waving) < 1e-5,
            "frame {frame}"
        );
    }
}

#[test]
fn an_upper_body_layer_masked_to_the_spine_and_below_waves_over_the_walk() {
    let (mut app, root, [hips, leg, spine, arm]) = body_walking_with_a_masked_wave(0.25);
    let bindings = app.world().get::<SkeletonPose>(root).map(|p| p.bindings());
    let mut last_bindings = bindings;
    for (frame, weight) in [0.25, 0.25, 1.0, 0.6, 0.0, 0.8].into_iter().enumerate() {
        app.world_mut().get_mut::<PlayClip>(root).unwrap().layers[0].weight = weight;
        step(&mut app, 4);
        let t = time(&app, root);
        let walk = qa::Quat::from_axis_angle(qa::Vec3::X, (90.0 * t).to_radians());
        let wave = qa::Quat::from_axis_angle(qa::Vec3::Z, (60.0 * t).to_radians());
        // The spine and the arm below it: the wave's share is its weight.
        let upper = to_bevy(walk.nlerp(wave, weight));
        for joint in [spine, arm] {
            assert!(
                rotation_diff(rotation(&app, joint), upper) < 1e-5,
                "frame {frame}, weight {weight}"
            );
        }
        // The hips and the leg are outside the mask (the wave animates the leg too).
        for joint in [hips, leg] {
            assert!(
                rotation_diff(rotation(&app, joint), to_bevy(walk)) < 1e-5,
                "frame {frame}"
            );
        }
        let now = app.world().get::<SkeletonPose>(root).map(|p| p.bindings());
        if frame > 0 {
            assert_eq!(now, last_bindings, "weights never rebind");
        }
        last_bindings = now;
    }
    // A mask entry's weight scales the layer's share there, also without rebinding.
    let before = last_bindings;
    app.world_mut().get_mut::<PlayClip>(root).unwrap().layers[0]
        .mask
        .as_mut()
        .unwrap()
        .entries[0]
        .weight = 0.5;
    step(&mut app, 2);
    let t = time(&app, root);
    let walk = qa::Quat::from_axis_angle(qa::Vec3::X, (90.0 * t).to_radians());
    let wave = qa::Quat::from_axis_angle(qa::Vec3::Z, (60.0 * t).to_radians());
    let upper = to_bevy(walk.nlerp(wave, 0.8 * 0.5));
    assert!(rotation_diff(rotation(&app, arm), upper) < 1e-5);
    assert_eq!(
        app.world().get::<SkeletonPose>(root).map(|p| p.bindings()),
        before
    );
}

#[test]
fn markers_fire_from_every_layer_with_weight_naming_the_layer() {
    let (mut app, root, _) = body_walking_with_a_masked_wave(1.0);
    #[derive(Resource, Default)]
    struct Seen(Vec<(String, Option<usize>)>);
    app.init_resource::<Seen>();
    app.add_observer(|event: On<MarkerCrossed>, mut seen: ResMut<Seen>| {
        seen.0.push((event.marker.clone(), event.layer));
    });
    step(&mut app, 40); // past 0.5 s
    let seen = std::mem::take(&mut app.world_mut().resource_mut::<Seen>().0);
    assert_eq!(
        seen,
        [("step".to_owned(), None), ("wave".to_owned(), Some(0))]
    );
    // At weight 0 the layer is silent; the base keeps its markers.
    app.world_mut().get_mut::<PlayClip>(root).unwrap().layers[0].weight = 0.0;
    step(&mut app, 64);
    let seen = std::mem::take(&mut app.world_mut().resource_mut::<Seen>().0);
    assert_eq!(seen, [("step".to_owned(), None)]);
}

#[test]
fn masks_follow_joints_reparented_or_renamed_through_joints_nothing_animates() {
    let (mut app, root, [_, leg, _, arm]) = body_walking_with_a_masked_wave(1.0);
    step(&mut app, 4);
    let wave_now = |app: &App| {
        let t = time(app, root);
        to_bevy(qa::Quat::from_axis_angle(
            qa::Vec3::Z,
            (60.0 * t).to_radians(),
        ))
    };
    let walk_now = |app: &App| {
        let t = time(app, root);
        to_bevy(qa::Quat::from_axis_angle(
            qa::Vec3::X,
            (90.0 * t).to_radians(),
        ))
    };
    assert!(rotation_diff(rotation(&app, leg), walk_now(&app)) < 1e-5);
    // The leg moved under an elbow no clip animates, below the arm: now below the spine,
    // so the wave (at full weight) has it.
    let bindings = app.world().get::<SkeletonPose>(root).unwrap().bindings();
    let elbow = app
        .world_mut()
        .spawn((Joint::new("elbow"), ChildOf(arm)))
        .id();
    step(&mut app, 1);
    app.world_mut().entity_mut(leg).insert(ChildOf(elbow));
    step(&mut app, 3);
    assert!(rotation_diff(rotation(&app, leg), wave_now(&app)) < 1e-5);
    let rebound = app.world().get::<SkeletonPose>(root).unwrap().bindings();
    assert!(rebound > bindings, "re-parenting rebinds");
    // The arm renamed: no track has its new name, so it is not animated any more, and the
    // leg below it is still below the spine.
    app.world_mut().entity_mut(arm).insert(Joint::new("wrist"));
    step(&mut app, 3);
    assert!(!app.world().get::<PoseSlot>(arm).unwrap().is_bound());
    assert!(app.world().get::<PoseSlot>(leg).unwrap().is_bound());
    assert!(rotation_diff(rotation(&app, leg), wave_now(&app)) < 1e-5);
    // Its old name back: animated again, by the wave.
    app.world_mut().entity_mut(arm).insert(Joint::new("arm"));
    step(&mut app, 3);
    assert!(rotation_diff(rotation(&app, arm), wave_now(&app)) < 1e-5);
}

/// An unmasked override layer over every joint at full weight (a state machine resting in
/// one clip) hides the base: the pose is exactly what the blend job makes of that layer alone
/// (its rotations normalised, the channels it lacks at the rest), bit for bit, though the
/// plugin samples it straight into the pose; and the base's own channels (the walk's
/// translation of the hips) do not linger once the layer takes over.
#[test]
fn a_layer_over_every_joint_at_full_weight_is_the_blend_of_it_alone() {
    let mut app = app();
    let joints = ["hips", "leg", "spine", "arm"];
    let [walk, wave] = {
        let mut clips = app.world_mut().resource_mut::<Assets<KeyframeClip>>();
        let mut walk = turns(&joints, qa::Vec3::X, 90.0, "step");
        let hips = walk.track("hips").unwrap().clone();
        let stride = qa::Vec3Track::new(
            vec![0.0, 1.0],
            [qa::Vec3::ZERO, qa::Vec3::new(0.0, 0.0, 2.0)],
            qa::Vec3Interpolation::Linear,
        )
        .unwrap();
        walk = walk.with_track("hips", hips.with_translation(stride));
        [
            clips.add(walk),
            clips.add(turns(&joints, qa::Vec3::Z, 70.0, "wave")),
        ]
    };
    let play = PlayClip::new(walk).with_layer(ClipLayer::new(wave.clone()).with_weight(0.0));
    let (root, body) = spawn_body(&mut app, play);
    step(&mut app, 12);
    let pose = |app: &App| {
        app.world()
            .get::<SkeletonPose>(root)
            .unwrap()
            .local_pose()
            .clone()
    };
    let hips_slot = app.world().get::<PoseSlot>(body[0]).unwrap().index();
    assert!(
        pose(&app).translations()[hips_slot].z > 0.0,
        "the walk strides first"
    );
    for (frame, weight) in [1.0, 1.0, 1.5, 1.0].into_iter().enumerate() {
        app.world_mut().get_mut::<PlayClip>(root).unwrap().layers[0].weight = weight;
        step(&mut app, 7);
        let t = layer_time(&app, root);
        let clips = app.world().resource::<Assets<KeyframeClip>>();
        let wave = clips.get(&wave).unwrap();
        let mut alone = qa::pose::LocalPose::identity(pose(&app).len());
        for (joint, name) in body.iter().zip(joints) {
            let slot = app.world().get::<PoseSlot>(*joint).unwrap().index();
            alone.rotations_mut()[slot] = wave.track(name).unwrap().rotation.sample(t);
        }
        let rest = qa::pose::LocalPose::identity(alone.len());
        let mut expected = qa::pose::LocalPose::identity(alone.len());
        let layers = [qa::pose::BlendLayer::new(&alone, 1.0)];
        qa::pose::blend(&layers, &[], &rest, 0.1, &mut expected).unwrap();
        assert_eq!(pose(&app), expected, "frame {frame}, weight {weight}");
        assert_eq!(pose(&app).translations()[hips_slot], qa::Vec3::ZERO);
    }
}

/// A crossfade into a clip without a channel the clip before had (a translation of the knee)
/// leaves that channel at the rest once it ends, as the clip alone plays it: not at the
/// crossfade's last blend of it.
#[test]
fn a_channel_the_new_clip_lacks_returns_to_the_rest_after_a_crossfade() {
    let mut app = app();
    let (walk, idle) = {
        let mut clips = app.world_mut().resource_mut::<Assets<KeyframeClip>>();
        let walk = turn_clip("knee", qa::Vec3::X, 90.0);
        let knee = walk.track("knee").unwrap().clone();
        let lift = qa::Vec3Track::new(
            vec![0.0, 1.0],
            [qa::Vec3::new(0.0, 1.0, 0.0), qa::Vec3::new(0.0, 3.0, 0.0)],
            qa::Vec3Interpolation::Linear,
        )
        .unwrap();
        (
            clips.add(walk.with_track("knee", knee.with_translation(lift))),
            clips.add(turn_clip("knee", qa::Vec3::Z, 60.0)),
        )
    };
    let (root, _, knee, _) = spawn_skeleton(&mut app, walk);
    let at_rest = app.world().get::<JointRest>(knee).unwrap().0.translation;
    step(&mut app, 32);
    let lifted = app.world().get::<Transform>(knee).unwrap().translation;
    assert!(lifted.y > 1.5, "the walk lifts the knee: {lifted}");
    app.world_mut()
        .get_mut::<PlayClip>(root)
        .unwrap()
        .crossfade_to(idle, 0.25);
    step(&mut app, 40);
    assert_eq!(crossfade_weight(&app, root), None);
    assert_eq!(
        app.world().get::<Transform>(knee).unwrap().translation,
        at_rest
    );
}
