//! Compressed clips in the plugin: a `*.qanim.bin` loads through the asset server as a
//! `KeyframeClip`, reloads when it changes, and a damaged one fails its load naming the file
//! while the app runs on. Played, a compressed clip moves a skeleton as its source does,
//! within the budget, frame by frame: alone with its markers and root motion, under a
//! crossfade and a masked layer, in a blend space synced by its markers, and retargeted.

mod common;

use bevy::prelude::*;
use bevy_quat_anim::clip::load_error_message;
use bevy_quat_anim::play::blend_space::BlendSpace;
use bevy_quat_anim::prelude::*;
use bevy_quat_anim::quat_anim::compress::{
    Channel, ChannelForm, CompressedClip, CompressionSettings, compress,
};
use bevy_quat_anim::quat_anim::{
    Interpolation, JointTracks, Quat as Q, RotationTrack, Skeleton, Vec3 as V,
};
use common::*;

/// The skeleton the clips here play on: the hips 0.9 m up, a knee 0.45 m under them, a
/// toe under that (which no clip animates).
fn rig() -> Skeleton {
    Skeleton::from_offsets([
        ("hips", None, V::new(0.0, 0.9, 0.0)),
        ("knee", Some(0), V::new(0.0, -0.45, 0.0)),
        ("toe", Some(1), V::new(0.0, -0.45, 0.1)),
    ])
}

/// `clip` compressed for [`rig`] at the default budget (0.01 cm).
fn compressed(clip: &KeyframeClip) -> KeyframeClip {
    clip.compress(&rig(), &CompressionSettings::default())
        .unwrap()
        .0
}

/// A root with `play` and [`rig`]'s joints at their rest under it.
fn spawn_rig(app: &mut App, play: impl Bundle) -> (Entity, Vec<Entity>) {
    let root = app.world_mut().spawn(play).id();
    let skeleton = rig();
    let mut joints: Vec<Entity> = Vec::new();
    for (j, name) in skeleton.names.iter().enumerate() {
        let parent = skeleton.parents[j].map_or(root, |p| joints[p]);
        let offset = skeleton.rest.translations()[j];
        let joint = (
            Joint::new(name.clone()),
            Transform::from_translation(offset.into()),
            ChildOf(parent),
        );
        joints.push(app.world_mut().spawn(joint).id());
    }
    (root, joints)
}

fn add(app: &mut App, clip: KeyframeClip) -> Handle<KeyframeClip> {
    app.world_mut()
        .resource_mut::<Assets<KeyframeClip>>()
        .add(clip)
}

/// Every marker crossed, with the root that crossed it.
#[derive(Resource, Default)]
struct Crossed(Vec<(Entity, String)>);

/// An app that records the markers crossed.
fn marker_app() -> App {
    let mut app = app();
    app.init_resource::<Crossed>();
    app.add_observer(|event: On<MarkerCrossed>, mut crossed: ResMut<Crossed>| {
        crossed.0.push((event.entity, event.marker.clone()));
    });
    app
}

fn crossed_by(app: &App, root: Entity) -> Vec<String> {
    let crossed = &app.world().resource::<Crossed>().0;
    crossed
        .iter()
        .filter(|(e, _)| *e == root)
        .map(|(_, m)| m.clone())
        .collect()
}

/// Steps `frames` frames, holding the two skeletons' roots and joints (world transforms)
/// together within the budget after each: 0.01 cm at 3 cm from a joint allows a joint 0.02
/// cm from where its source puts it and a third of a milliradian's turn per centimetre, so
/// these bounds are a few times the budget and far under any mistake.
fn step_together(
    app: &mut App,
    raw: (Entity, &[Entity]),
    packed: (Entity, &[Entity]),
    frames: usize,
) {
    for frame in 0..frames {
        app.update();
        let world = app.world();
        let at = |e: Entity| world.get::<GlobalTransform>(e).unwrap().compute_transform();
        let pairs = std::iter::once((raw.0, packed.0))
            .chain(raw.1.iter().copied().zip(packed.1.iter().copied()));
        for (which, (a, b)) in pairs.enumerate() {
            let (a, b) = (at(a), at(b));
            let moved = a.translation.distance(b.translation);
            let turned = a.rotation.angle_between(b.rotation);
            assert!(
                moved < 5e-4 && turned < 5e-3,
                "frame {frame}, entity {which}: {a:?} against {b:?} ({moved} m, {turned} rad)"
            );
        }
    }
}

#[test]
fn a_compressed_clip_plays_as_its_source_with_its_markers_and_root_motion() {
    let source = gait_clip(1.0, 1.2, Some((0.25, 0.75)));
    let packed = compressed(&source);
    assert!(packed.compressed().is_some() && packed.tracks().len() == 0);
    assert_eq!(packed.markers(), source.markers());
    assert_eq!(packed.root_motion(), source.root_motion());
    assert_eq!(packed.duration(), source.duration());
    let mut app = marker_app();
    let (raw_clip, packed_clip) = (add(&mut app, source), add(&mut app, packed));
    let (raw, raw_joints) = spawn_rig(&mut app, PlayClip::new(raw_clip));
    let (ours, our_joints) = spawn_rig(&mut app, PlayClip::new(packed_clip));
    // Two loops and a half, forward.
    step_together(&mut app, (raw, &raw_joints), (ours, &our_joints), 160);
    assert_eq!(crossed_by(&app, ours), crossed_by(&app, raw));
    assert_eq!(crossed_by(&app, ours).len(), 5);
    let travelled = app.world().get::<Transform>(ours).unwrap().translation;
    assert!((travelled.x - 1.2 * 2.5).abs() < 1e-3, "{travelled}");
    // Backward, across the wrap.
    for root in [raw, ours] {
        app.world_mut()
            .get_mut::<AnimationClock>(root)
            .unwrap()
            .speed = -1.5;
    }
    step_together(&mut app, (raw, &raw_joints), (ours, &our_joints), 100);
    assert_eq!(crossed_by(&app, ours), crossed_by(&app, raw));
    // The joints it binds, by their names' hashes; the toe it has no track for.
    let blend = app.world().get::<ClipBlend>(ours).unwrap();
    assert_eq!(blend.bound_joints(), ["hips", "knee"]);
    assert_eq!(blend.unanimated_joints(), ["toe"]);
}

/// A clip bending the `joint` by `degrees` about X and holding it, on the hips' track.
fn bend(joint: &str, degrees: f32) -> KeyframeClip {
    let times = vec![0.0, 0.5, 1.0];
    let keys = [0.0, degrees, degrees].map(|d| Q::from_axis_angle(V::X, d.to_radians()));
    let track = RotationTrack::new(times, keys, Interpolation::Slerp).unwrap();
    KeyframeClip::new().with_track(joint, KeyframeTrack::new(track))
}

#[test]
fn a_crossfade_into_a_compressed_clip_puts_the_joints_it_leaves_at_rest_back_there() {
    // The knee held straight is the rest: stored as nothing at all.
    let straight = compressed(
        &bend("knee", 0.0).with_track("hips", bend("hips", 30.0).track("hips").unwrap().clone()),
    );
    let knee = straight.compressed().unwrap().track_of("knee").unwrap();
    let form = straight.compressed().unwrap().form(knee, Channel::Rotation);
    assert_eq!(form, ChannelForm::Default);
    let mut app = app();
    let (bent, straight) = (add(&mut app, bend("knee", 60.0)), add(&mut app, straight));
    let (root, joints) = spawn_rig(&mut app, PlayClip::new(bent));
    step(&mut app, 40);
    app.world_mut()
        .get_mut::<PlayClip>(root)
        .unwrap()
        .crossfade_to(straight, 0.25);
    step(&mut app, 32);
    let knee_now = app.world().get::<Transform>(joints[1]).unwrap().rotation;
    assert!(
        knee_now.angle_between(Quat::IDENTITY) < 1e-6,
        "{knee_now:?}"
    );
}

#[test]
fn a_masked_compressed_layer_and_a_crossfade_blend_as_their_sources_do() {
    let walk = gait_clip(1.0, 1.2, Some((0.25, 0.75)));
    let kick = bend("knee", 70.0);
    let mut app = marker_app();
    let handles = |app: &mut App, pack: bool| {
        let form = |clip: &KeyframeClip| if pack { compressed(clip) } else { clip.clone() };
        (add(app, form(&walk)), add(app, form(&kick)))
    };
    let spawn = |app: &mut App, pack: bool| {
        let (walk, kick) = handles(app, pack);
        let layer = ClipLayer::new(kick.clone())
            .with_weight(0.6)
            .with_mask(LayerMask::new().with_below("knee", 1.0));
        spawn_rig(app, PlayClip::new(walk).with_layer(layer))
    };
    let (raw, raw_joints) = spawn(&mut app, false);
    let (ours, our_joints) = spawn(&mut app, true);
    step_together(&mut app, (raw, &raw_joints), (ours, &our_joints), 50);
    // Then a crossfade from the walk to the kick under the layer.
    for root in [raw, ours] {
        let mut play = app.world_mut().get_mut::<PlayClip>(root).unwrap();
        let kick = play.layers[0].clip.clone();
        play.crossfade_to(kick, 0.3);
    }
    step_together(&mut app, (raw, &raw_joints), (ours, &our_joints), 40);
    assert_eq!(crossed_by(&app, ours), crossed_by(&app, raw));
}

#[test]
fn a_blend_space_of_compressed_clips_keeps_them_in_step_as_its_sources() {
    let sources = [
        gait_clip(3.0, 0.0, None),
        gait_clip(1.0, 1.0, Some((0.0, 0.5))),
        gait_clip(0.7, 2.8, Some((0.1, 0.45))),
    ];
    let mut app = marker_app();
    let spawn = |app: &mut App, pack: bool| {
        let clips = sources
            .clone()
            .map(|c| add(app, if pack { compressed(&c) } else { c }));
        let space = BlendSpace::one_d([
            (clips[0].clone(), 0.0),
            (clips[1].clone(), 1.0),
            (clips[2].clone(), 2.8),
        ])
        .unwrap()
        .with_sync_markers(["left_foot_down", "right_foot_down"])
        .with_speed_matching();
        let space = app
            .world_mut()
            .resource_mut::<Assets<BlendSpace>>()
            .add(space);
        let play = (
            PlayClip::new(clips[0].clone()),
            PlayBlendSpace::new(space, Vec2::new(1.9, 0.0)),
        );
        spawn_rig(app, play)
    };
    let (raw, raw_joints) = spawn(&mut app, false);
    let (ours, our_joints) = spawn(&mut app, true);
    step_together(&mut app, (raw, &raw_joints), (ours, &our_joints), 150);
    let markers = crossed_by(&app, ours);
    assert!(markers.len() >= 6, "{markers:?}");
    assert_eq!(markers, crossed_by(&app, raw));
}

#[test]
fn a_state_machine_of_compressed_clips_switches_and_blends_as_its_sources() {
    use bevy_quat_anim::quat_anim::state_machine::{
        Condition, Curve, From, Interruption, MachineDesc, MotionDesc, ParameterDesc,
        ParameterKind, StateDesc, TransitionDesc,
    };
    let (walk, kick) = (gait_clip(1.0, 1.2, Some((0.25, 0.75))), bend("knee", 70.0));
    let go = |from: &str, to: &str, when, mode| TransitionDesc {
        from: From::State(from.into()),
        to: to.into(),
        when,
        exit_time: None,
        duration: 0.25,
        curve: Curve::Linear,
        interruption: Interruption::NextState,
        mode,
    };
    let state = |name: &str| StateDesc {
        name: name.into(),
        motion: MotionDesc::Clip(name.into()),
        speed: 1.0,
        looping: true,
    };
    let kicking = |on| vec![Condition::Bool("kick".into(), on)];
    let desc = MachineDesc {
        parameters: vec![ParameterDesc {
            name: "kick".into(),
            kind: ParameterKind::Bool(false),
        }],
        entry: "walk".into(),
        states: vec![state("walk"), state("kick")],
        transition_mode: None,
        transitions: vec![
            go("walk", "kick", kicking(true), None),
            go(
                "kick",
                "walk",
                kicking(false),
                Some(TransitionMode::Inertialize),
            ),
        ],
    };
    let mut app = marker_app();
    let spawn = |app: &mut App, pack: bool| {
        let form = |clip: &KeyframeClip| if pack { compressed(clip) } else { clip.clone() };
        let (walk, kick) = (add(app, form(&walk)), add(app, form(&kick)));
        let machine = AnimationStateMachine {
            desc: desc.clone(),
            clips: vec![("walk".into(), walk.clone()), ("kick".into(), kick)],
            spaces: vec![],
        };
        let machine = app
            .world_mut()
            .resource_mut::<Assets<AnimationStateMachine>>()
            .add(machine);
        spawn_rig(app, (PlayClip::new(walk), PlayStateMachine::new(machine)))
    };
    let (raw, raw_joints) = spawn(&mut app, false);
    let (ours, our_joints) = spawn(&mut app, true);
    let set_kick = |app: &mut App, on: bool| {
        for root in [raw, ours] {
            let mut machine = app.world_mut().get_mut::<PlayStateMachine>(root).unwrap();
            assert!(machine.set_bool("kick", on));
        }
    };
    step_together(&mut app, (raw, &raw_joints), (ours, &our_joints), 30);
    // A crossfade to the kick, then an inertialized switch back to the walk.
    set_kick(&mut app, true);
    step_together(&mut app, (raw, &raw_joints), (ours, &our_joints), 40);
    let state = |app: &App, root| app.world().get::<PlayStateMachine>(root).unwrap().state();
    assert_eq!(state(&app, ours).as_deref(), Some("kick"));
    let knee = app
        .world()
        .get::<Transform>(our_joints[1])
        .unwrap()
        .rotation;
    assert!(
        knee.angle_between(Quat::IDENTITY) > 1.0,
        "the knee kicks: {knee:?}"
    );
    set_kick(&mut app, false);
    step_together(&mut app, (raw, &raw_joints), (ours, &our_joints), 40);
    assert_eq!(state(&app, ours).as_deref(), Some("walk"));
    assert_eq!(crossed_by(&app, ours), crossed_by(&app, raw));
}

#[test]
fn a_compressed_clip_retargets_as_its_source_does() {
    use bevy_quat_anim::quat_anim::humanoid::HumanoidMap;
    use bevy_quat_anim::quat_anim::retarget::Retarget;
    use bevy_quat_anim::retarget::{frame_times, source_poses};
    let legs = |size: f32| {
        Skeleton::from_offsets([
            ("pelvis", None, V::new(0.0, 0.9 * size, 0.0)),
            ("l_thigh", Some(0), V::new(0.1, -0.05, 0.0) * size),
            ("l_shin", Some(1), V::new(0.0, -0.4, 0.0) * size),
            ("l_foot", Some(2), V::new(0.0, -0.4, 0.0) * size),
            ("r_thigh", Some(0), V::new(-0.1, -0.05, 0.0) * size),
            ("r_shin", Some(4), V::new(0.0, -0.4, 0.0) * size),
            ("r_foot", Some(5), V::new(0.0, -0.4, 0.0) * size),
            ("chest", Some(0), V::new(0.0, 0.3, 0.0) * size),
        ])
    };
    let (small, big) = (legs(1.0), legs(1.5));
    let (map, _) = HumanoidMap::auto(small.names.iter().map(String::as_str));
    let retarget = Retarget::new(&small, &map, &big, &map).unwrap();
    let source = bend("l_shin", 50.0).with_track(
        "l_thigh",
        bend("l_thigh", -30.0).track("l_thigh").unwrap().clone(),
    );
    let packed = source
        .compress(&small, &CompressionSettings::default())
        .unwrap()
        .0;
    let times = frame_times(1.0, 1.0 / 30.0);
    let (a, b) = (
        source_poses(&source, &retarget, &times),
        source_poses(&packed, &retarget, &times),
    );
    for (pose_a, pose_b) in a.iter().zip(&b) {
        for (qa, qb) in pose_a.rotations().iter().zip(pose_b.rotations()) {
            assert!(qa.angle_between(*qb) < 5e-3, "{qa:?} against {qb:?}");
        }
    }
    // The shin bends: the poses are not all the rest.
    assert!(a[20].rotations()[2].angle_between(Q::IDENTITY) > 0.5);
}

/// A two-joint clip: the knee swinging `degrees` over a second.
fn swing(degrees: f32) -> CompressedClip {
    let skeleton = Skeleton::from_offsets([
        ("hip", None, V::ZERO),
        ("knee", Some(0), V::new(0.0, -0.5, 0.0)),
    ]);
    let times: Vec<f32> = (0..31).map(|i| i as f32 / 30.0).collect();
    let keys = times
        .iter()
        .map(|t| Q::from_axis_angle(V::X, (degrees * t).to_radians()));
    let knee = RotationTrack::new(times.clone(), keys, Interpolation::Slerp).unwrap();
    let still = RotationTrack::new(vec![0.0], vec![Q::IDENTITY], Interpolation::Slerp).unwrap();
    let tracks = [
        Some(JointTracks::from((&still, None))),
        Some(JointTracks::from((&knee, None))),
    ];
    compress(&skeleton, &tracks, &CompressionSettings::default())
        .unwrap()
        .0
}

#[test]
fn a_clip_file_loads_and_reloads_when_it_changes() {
    let dir = asset_dir("compressed-reload");
    std::fs::write(dir.join("swing.qanim.bin"), swing(90.0).to_bytes()).unwrap();
    let mut app = file_app(&dir);
    let server = app.world().resource::<AssetServer>().clone();
    let handle: Handle<KeyframeClip> = server.load("swing.qanim.bin");
    let loaded = |app: &App| {
        app.world()
            .resource::<Assets<KeyframeClip>>()
            .get(&handle)
            .and_then(|a| a.compressed().map(|c| (**c).clone()))
    };
    update_until(&mut app, "the load", |app| loaded(app).is_some());
    assert_eq!(loaded(&app), Some(swing(90.0)));
    assert_eq!(loaded(&app).and_then(|c| c.track_of("knee")), Some(1));

    std::fs::write(dir.join("swing.qanim.bin"), swing(30.0).to_bytes()).unwrap();
    server.reload("swing.qanim.bin");
    update_until(&mut app, "the reload", |app| {
        loaded(app) == Some(swing(30.0))
    });
}

#[test]
fn a_damaged_clip_file_fails_its_load_naming_it_and_the_app_runs_on() {
    let dir = asset_dir("compressed-damaged");
    let mut bytes = swing(90.0).to_bytes();
    bytes[30] ^= 0xff;
    std::fs::write(dir.join("broken.qanim.bin"), bytes).unwrap();
    let mut app = file_app(&dir);
    let server = app.world().resource::<AssetServer>().clone();
    let handle: Handle<KeyframeClip> = server.load("broken.qanim.bin");
    update_until(&mut app, "the load to fail", |app| {
        app.world()
            .resource::<AssetServer>()
            .load_state(&handle)
            .is_failed()
    });
    let state = server.load_state(&handle);
    let bevy::asset::LoadState::Failed(error) = state else {
        panic!("failed: {state:?}")
    };
    let message = load_error_message(&error);
    assert!(
        message.contains("broken.qanim.bin") && message.contains("checksum"),
        "{message}"
    );
    step(&mut app, 3);
}
