//! Headless playback: what the plugin writes into `Transform`s equals what quat-anim and
//! forward kinematics computed independently say, frame by frame.

mod common;

use bevy::prelude::*;
use bevy_quat_anim::prelude::*;
use bevy_quat_anim::quat_anim::{
    self as qa, Interpolation, RotationTrack, Vec3Interpolation, Vec3Track,
};
use bevy_quat_anim::{AnimatedBy, AnimatedJoints};
use common::*;

/// Keys for a wandering rotation at uneven times.
fn rotation_track(mode: Interpolation) -> RotationTrack {
    let times = vec![0.0, 0.25, 0.625, 1.0];
    let keys: Vec<qa::Quat> = [(0.0, 0.0), (40.0, 10.0), (-20.0, 70.0), (10.0, 5.0)]
        .iter()
        .map(|&(a, b): &(f32, f32)| {
            qa::Quat::from_euler(qa::EulerOrder::ZYX, a.to_radians(), b.to_radians(), 0.3)
        })
        .collect();
    let rotations = if mode == Interpolation::CubicSpline {
        keys.iter()
            .flat_map(|&k| {
                [
                    qa::Quat::new(0.0, 0.1, 0.0, 0.0),
                    k,
                    qa::Quat::new(0.0, 0.0, -0.2, 0.0),
                ]
            })
            .collect()
    } else {
        keys
    };
    RotationTrack::new(times, rotations, mode).unwrap()
}

fn clock_time(app: &App, root: Entity) -> f32 {
    app.world().get::<AnimationClock>(root).unwrap().time
}

fn rotation_of(app: &App, e: Entity) -> Quat {
    app.world().get::<Transform>(e).unwrap().rotation
}

#[test]
fn joint_rotation_is_quat_anims_sample_in_every_mode() {
    for mode in Interpolation::ALL {
        let track = rotation_track(mode);
        let mut app = app();
        let root = app.world_mut().spawn(AnimationClock::default()).id();
        let joint = app
            .world_mut()
            .spawn((
                Joint::new("j"),
                KeyframeTrack::new(track.clone()),
                ChildOf(root),
            ))
            .id();
        for frame in 1..=80 {
            app.update();
            let t = clock_time(&app, root);
            let expected_time = (frame as f32 * FRAME) % 1.0;
            assert!(
                (t - expected_time).abs() < 1e-5,
                "{mode:?}: clock {t} at frame {frame}"
            );
            let expected = to_bevy(track.sample(t));
            assert!(
                rotation_diff(rotation_of(&app, joint), expected) < 1e-6,
                "{mode:?} at t = {t}"
            );
        }
    }
}

#[test]
fn chain_tip_matches_forward_kinematics_computed_here() {
    // Three joints, each offset 1 m along its parent's y, bending about x and z.
    let bend = |axis: qa::Vec3, deg: f32| {
        RotationTrack::new(
            vec![0.0, 1.0],
            vec![
                qa::Quat::IDENTITY,
                qa::Quat::from_axis_angle(axis, deg.to_radians()),
            ],
            Interpolation::Slerp,
        )
        .unwrap()
    };
    let tracks = [
        bend(qa::Vec3::X, 60.0),
        bend(qa::Vec3::Z, -45.0),
        bend(qa::Vec3::X, 30.0),
    ];
    let mut app = app();
    let root = app
        .world_mut()
        .spawn((
            AnimationClock::default(),
            Transform::from_xyz(2.0, 0.0, 0.0),
        ))
        .id();
    let mut parent = root;
    let mut chain = Vec::new();
    for (i, track) in tracks.iter().enumerate() {
        let offset = if i == 0 { Vec3::ZERO } else { Vec3::Y };
        let e = app
            .world_mut()
            .spawn((
                Joint::new(format!("j{i}")),
                KeyframeTrack::new(track.clone()),
                Transform::from_translation(offset),
                ChildOf(parent),
            ))
            .id();
        chain.push(e);
        parent = e;
    }
    let tip = app
        .world_mut()
        .spawn((Transform::from_xyz(0.0, 1.0, 0.0), ChildOf(parent)))
        .id();
    step(&mut app, 32); // t = 0.5
    let t = clock_time(&app, root);
    assert_eq!(t, 0.5);
    // Forward kinematics by hand, with rotation matrices built from axis and angle (not Quat).
    let rot = |axis: Vec3, deg: f32| Mat3::from_axis_angle(axis, (deg * t).to_radians());
    let r = [rot(Vec3::X, 60.0), rot(Vec3::Z, -45.0), rot(Vec3::X, 30.0)];
    let mut position = Vec3::new(2.0, 0.0, 0.0);
    let mut orientation = Mat3::IDENTITY;
    let offsets = [Vec3::ZERO, Vec3::Y, Vec3::Y];
    for i in 0..3 {
        position += orientation * offsets[i];
        orientation *= r[i];
    }
    position += orientation * Vec3::Y; // the tip
    let global = app
        .world()
        .get::<GlobalTransform>(tip)
        .unwrap()
        .translation();
    assert!(
        (global - position).length() < 1e-5,
        "{global} vs {position}"
    );
}

fn single_joint_app(clock: AnimationClock) -> (App, Entity, Entity, RotationTrack) {
    let track = rotation_track(Interpolation::Slerp);
    let mut app = app();
    let root = app.world_mut().spawn(clock).id();
    let joint = app
        .world_mut()
        .spawn((
            Joint::new("j"),
            KeyframeTrack::new(track.clone()),
            ChildOf(root),
        ))
        .id();
    (app, root, joint, track)
}

#[test]
fn loop_ping_pong_and_once_at_the_ends() {
    let (mut app, root, _, _) = single_joint_app(AnimationClock::default());
    step(&mut app, 64 + 16);
    assert_eq!(clock_time(&app, root), 0.25, "loop wraps");

    let (mut app, root, joint, track) =
        single_joint_app(AnimationClock::default().with_repeat(Repeat::PingPong));
    step(&mut app, 64 + 16);
    assert_eq!(clock_time(&app, root), 0.75, "ping-pong comes back");
    step(&mut app, 64);
    assert_eq!(clock_time(&app, root), 0.25, "and turns again at the start");
    assert!(rotation_diff(rotation_of(&app, joint), to_bevy(track.sample(0.25))) < 1e-6);

    let (mut app, root, joint, track) =
        single_joint_app(AnimationClock::default().with_repeat(Repeat::Once));
    step(&mut app, 200);
    let clock = app.world().get::<AnimationClock>(root).unwrap();
    assert_eq!(clock.time, 1.0);
    assert!(clock.is_finished());
    assert!(rotation_diff(rotation_of(&app, joint), to_bevy(track.sample(1.0))) < 1e-6);
}

#[test]
fn pause_negative_speed_and_a_ten_second_frame() {
    let (mut app, root, joint, _) = single_joint_app(AnimationClock::default());
    step(&mut app, 8);
    app.world_mut()
        .get_mut::<AnimationClock>(root)
        .unwrap()
        .paused = true;
    let before = rotation_of(&app, joint);
    step(&mut app, 10);
    assert_eq!(clock_time(&app, root), 0.125);
    assert_eq!(rotation_of(&app, joint), before);

    let (mut app, root, _, _) = single_joint_app(AnimationClock::default().with_speed(-0.5));
    step(&mut app, 16); // back by 0.125 from 0: wraps to 0.875
    assert_eq!(clock_time(&app, root), 0.875);

    let (mut app, root, joint, track) = single_joint_app(AnimationClock::default());
    set_frame(&mut app, 10.25);
    app.update();
    assert_eq!(clock_time(&app, root), 0.25);
    assert!(rotation_diff(rotation_of(&app, joint), to_bevy(track.sample(0.25))) < 1e-6);
}

#[test]
fn translation_tracks_move_the_joint() {
    let translation = Vec3Track::new(
        vec![0.0, 1.0],
        vec![qa::Vec3::new(0.0, 1.0, 0.0), qa::Vec3::new(2.0, 1.0, 0.0)],
        Vec3Interpolation::Linear,
    )
    .unwrap();
    let track =
        KeyframeTrack::new(rotation_track(Interpolation::Slerp)).with_translation(translation);
    let mut app = app();
    let root = app.world_mut().spawn(AnimationClock::default()).id();
    let joint = app
        .world_mut()
        .spawn((Joint::new("hips"), track, ChildOf(root)))
        .id();
    step(&mut app, 16);
    let t = app.world().get::<Transform>(joint).unwrap().translation;
    assert!((t - Vec3::new(0.5, 1.0, 0.0)).length() < 1e-6, "{t}");
}

#[test]
fn scale_tracks_scale_the_joint_and_leave_it_alone_without_one() {
    let grow = Vec3Track::new(
        vec![0.0, 1.0],
        vec![qa::Vec3::ONE, qa::Vec3::new(1.0, 3.0, 1.0)],
        Vec3Interpolation::Linear,
    )
    .unwrap();
    let mut app = app();
    let root = app.world_mut().spawn(AnimationClock::default()).id();
    let scaled = app
        .world_mut()
        .spawn((
            Joint::new("tail"),
            KeyframeTrack::new(rotation_track(Interpolation::Slerp)).with_scale(grow),
            ChildOf(root),
        ))
        .id();
    let unscaled = app
        .world_mut()
        .spawn((
            Joint::new("ear"),
            KeyframeTrack::new(rotation_track(Interpolation::Slerp)),
            Transform::from_scale(Vec3::splat(0.5)),
            ChildOf(root),
        ))
        .id();
    step(&mut app, 16); // 0.25 s: a quarter of the way from 1 to 3 in y
    let s = app.world().get::<Transform>(scaled).unwrap().scale;
    assert!((s - Vec3::new(1.0, 1.5, 1.0)).length() < 1e-6, "{s}");
    assert_eq!(
        app.world().get::<Transform>(unscaled).unwrap().scale,
        Vec3::splat(0.5)
    );
}

#[test]
fn children_macro_hierarchy_just_works() {
    let track = rotation_track(Interpolation::Slerp);
    let mut app = app();
    let root = app
        .world_mut()
        .spawn((
            AnimationClock::default(),
            children![(
                Joint::new("upper"),
                KeyframeTrack::new(track.clone()),
                children![(Joint::new("lower"), KeyframeTrack::new(track.clone()))]
            )],
        ))
        .id();
    step(&mut app, 10);
    let joints: Vec<Entity> = app
        .world()
        .get::<AnimatedJoints>(root)
        .unwrap()
        .iter()
        .collect();
    assert_eq!(joints.len(), 2);
    for e in joints {
        assert!(
            rotation_diff(
                rotation_of(&app, e),
                to_bevy(track.sample(clock_time(&app, root)))
            ) < 1e-6
        );
    }
}

#[test]
fn two_skeletons_with_their_own_clocks() {
    let track = rotation_track(Interpolation::Slerp);
    let mut app = app();
    let fast = app
        .world_mut()
        .spawn(AnimationClock::default().with_speed(2.0))
        .id();
    let slow = app
        .world_mut()
        .spawn(AnimationClock::default().with_speed(0.5))
        .id();
    let a = app
        .world_mut()
        .spawn((
            Joint::new("j"),
            KeyframeTrack::new(track.clone()),
            ChildOf(fast),
        ))
        .id();
    let b = app
        .world_mut()
        .spawn((
            Joint::new("j"),
            KeyframeTrack::new(track.clone()),
            ChildOf(slow),
        ))
        .id();
    step(&mut app, 16);
    assert_eq!(clock_time(&app, fast), 0.5);
    assert_eq!(clock_time(&app, slow), 0.125);
    assert!(rotation_diff(rotation_of(&app, a), to_bevy(track.sample(0.5))) < 1e-6);
    assert!(rotation_diff(rotation_of(&app, b), to_bevy(track.sample(0.125))) < 1e-6);
}

#[test]
fn a_joint_spawned_later_or_reparented_follows_the_nearest_clock() {
    let track = rotation_track(Interpolation::Slerp);
    let mut app = app();
    let outer = app.world_mut().spawn(AnimationClock::default()).id();
    let middle = app
        .world_mut()
        .spawn((Joint::new("m"), ChildOf(outer)))
        .id();
    let inner_root = app
        .world_mut()
        .spawn((AnimationClock::default().with_speed(0.5), ChildOf(middle)))
        .id();
    step(&mut app, 8);
    let late = app
        .world_mut()
        .spawn((
            Joint::new("late"),
            KeyframeTrack::new(track.clone()),
            ChildOf(inner_root),
        ))
        .id();
    app.update();
    assert_eq!(app.world().get::<AnimatedBy>(late).unwrap().0, inner_root);
    assert_eq!(app.world().get::<AnimatedBy>(middle).unwrap().0, outer);
    assert!(
        rotation_diff(
            rotation_of(&app, late),
            to_bevy(track.sample(clock_time(&app, inner_root)))
        ) < 1e-6
    );
    // Re-parented under the outer skeleton, it follows the outer clock.
    app.world_mut().entity_mut(late).insert(ChildOf(middle));
    app.update();
    assert_eq!(app.world().get::<AnimatedBy>(late).unwrap().0, outer);
    // A clock removed hands its joints to the next clock up.
    app.world_mut().entity_mut(late).insert(ChildOf(inner_root));
    app.update();
    app.world_mut()
        .entity_mut(inner_root)
        .remove::<AnimationClock>();
    app.update();
    assert_eq!(app.world().get::<AnimatedBy>(late).unwrap().0, outer);
}

#[test]
fn despawning_a_joint_or_the_whole_skeleton_mid_play() {
    let track = rotation_track(Interpolation::Squad);
    let mut app = app();
    let root = app.world_mut().spawn(AnimationClock::default()).id();
    let a = app
        .world_mut()
        .spawn((
            Joint::new("a"),
            KeyframeTrack::new(track.clone()),
            ChildOf(root),
        ))
        .id();
    let b = app
        .world_mut()
        .spawn((
            Joint::new("b"),
            KeyframeTrack::new(track.clone()),
            ChildOf(a),
        ))
        .id();
    step(&mut app, 5);
    app.world_mut().entity_mut(b).despawn();
    step(&mut app, 5);
    assert_eq!(app.world().get::<AnimatedJoints>(root).unwrap().len(), 1);
    assert!(
        rotation_diff(
            rotation_of(&app, a),
            to_bevy(track.sample(clock_time(&app, root)))
        ) < 1e-6
    );
    app.world_mut().entity_mut(root).despawn();
    step(&mut app, 5);
    assert!(app.world().get_entity(a).is_err());
}

#[test]
fn a_clock_with_zero_duration_holds_still() {
    let mut app = app();
    let root = app.world_mut().spawn(AnimationClock::default()).id();
    let joint = app.world_mut().spawn((Joint::new("j"), ChildOf(root))).id();
    step(&mut app, 10);
    assert_eq!(clock_time(&app, root), 0.0);
    assert_eq!(rotation_of(&app, joint), Quat::IDENTITY);
}

#[test]
fn inserting_a_new_track_replaces_the_old_and_removing_it_stops_the_joint() {
    let (slerp, step_track) = (
        rotation_track(Interpolation::Slerp),
        rotation_track(Interpolation::Step),
    );
    let mut app = app();
    let root = app.world_mut().spawn(AnimationClock::default()).id();
    let joint = app
        .world_mut()
        .spawn((
            Joint::new("j"),
            KeyframeTrack::new(slerp.clone()),
            ChildOf(root),
        ))
        .id();
    step(&mut app, 10);
    let t = clock_time(&app, root);
    assert!(rotation_diff(rotation_of(&app, joint), to_bevy(slerp.sample(t))) < 1e-6);
    // At t = 11/64 the two modes differ: slerp has left the first key, step has not.
    app.world_mut()
        .entity_mut(joint)
        .insert(KeyframeTrack::new(step_track.clone()));
    app.update();
    let t = clock_time(&app, root);
    assert_eq!(rotation_of(&app, joint), to_bevy(step_track.sample(t)));
    assert!(rotation_diff(to_bevy(slerp.sample(t)), to_bevy(step_track.sample(t))) > 1e-3);
    // Without a track the joint keeps whatever Transform it is given.
    app.world_mut().entity_mut(joint).remove::<KeyframeTrack>();
    app.update();
    let held = Quat::from_rotation_x(0.3);
    app.world_mut()
        .get_mut::<Transform>(joint)
        .unwrap()
        .rotation = held;
    step(&mut app, 5);
    assert_eq!(rotation_of(&app, joint), held);
    assert!(
        !app.world()
            .get::<bevy_quat_anim::PoseSlot>(joint)
            .unwrap()
            .is_bound()
    );
}

#[test]
fn a_system_between_sample_and_write_can_edit_the_pose() {
    let track = rotation_track(Interpolation::Slerp);
    let mut app = app();
    let spawn_skeleton = |app: &mut App, root: Entity| -> Vec<Entity> {
        (0..3)
            .map(|i| {
                app.world_mut()
                    .spawn((
                        Joint::new(format!("j{i}")),
                        KeyframeTrack::new(track.clone()),
                        ChildOf(root),
                    ))
                    .id()
            })
            .collect()
    };
    let root = app
        .world_mut()
        .spawn((AnimationClock::default(), EditsPose))
        .id();
    let joints = spawn_skeleton(&mut app, root);
    // Without `EditsPose`, the skeleton is sampled as its joints are written, after the edit.
    let unmarked = app.world_mut().spawn(AnimationClock::default()).id();
    let unmarked_joints = spawn_skeleton(&mut app, unmarked);
    let (edited, unmarked_edited) = (joints[1], unmarked_joints[1]);
    let look_at = Quat::from_rotation_y(1.0);
    app.add_systems(
        PostUpdate,
        (move |mut poses: Query<&mut SkeletonPose>, slots: Query<&bevy_quat_anim::PoseSlot>| {
            for joint in [edited, unmarked_edited] {
                let Ok(slot) = slots.get(joint) else {
                    continue;
                };
                if let Ok(mut pose) = poses.get_mut(slot.skeleton()) {
                    pose.set_rotation(slot.index(), look_at);
                }
            }
        })
        .after(QuatAnimSystems::Sample)
        .before(QuatAnimSystems::WriteTransforms),
    );
    step(&mut app, 7);
    let t = clock_time(&app, unmarked);
    assert!(rotation_diff(rotation_of(&app, unmarked_edited), to_bevy(track.sample(t))) < 1e-6);
    let t = clock_time(&app, root);
    let pose = app.world().get::<SkeletonPose>(root).unwrap();
    assert_eq!(pose.len(), 3);
    assert_eq!(pose.translation(0), None);
    assert_eq!(rotation_of(&app, edited), look_at);
    for &j in [joints[0], joints[2]].iter() {
        let slot = *app.world().get::<bevy_quat_anim::PoseSlot>(j).unwrap();
        assert_eq!(slot.skeleton(), root);
        assert_eq!(Some(rotation_of(&app, j)), pose.rotation(slot.index()));
        assert!(rotation_diff(rotation_of(&app, j), to_bevy(track.sample(t))) < 1e-6);
    }
}
