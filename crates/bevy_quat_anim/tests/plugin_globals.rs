//! Skeletons' `GlobalTransform`s computed by the plugin against Bevy's own propagation: the
//! same scene, stepped the same way in two apps (one with `SkeletonPropagation::Bevy`), over
//! 100 frames of animation with a moving parent, entities re-parented inside, out of, into
//! and between skeletons, joints and attached children despawned and spawned, a skeleton
//! nested under another's joint, taken out and nested again.

mod common;

use bevy::prelude::*;
use bevy::transform::components::TransformTreeChanged;
use bevy_quat_anim::prelude::*;
use bevy_quat_anim::propagation::{SkeletonComputed, SkeletonPropagation};
use bevy_quat_anim::quat_anim::{
    Interpolation, Quat as Q, RotationTrack, Vec3 as V, Vec3Interpolation, Vec3Track,
};
use common::*;

/// A joint's track: a swing about `axis`, and for the first joint a bob up and down.
fn track(axis: V, bob: bool) -> KeyframeTrack {
    let rotation = RotationTrack::new(
        vec![0.0, 0.5, 1.0],
        vec![
            Q::IDENTITY,
            Q::from_axis_angle(axis.normalize(), 1.2),
            Q::IDENTITY,
        ],
        Interpolation::Slerp,
    )
    .unwrap();
    let track = KeyframeTrack::new(rotation);
    if bob {
        let up = Vec3Track::new(
            vec![0.0, 0.5, 1.0],
            [
                V::new(0.0, 1.0, 0.0),
                V::new(0.2, 1.3, 0.0),
                V::new(0.0, 1.0, 0.0),
            ],
            Vec3Interpolation::Linear,
        )
        .unwrap();
        track.with_translation(up)
    } else {
        track
    }
}

/// The app: the plugin's pass, or Bevy's propagation alone.
fn scene_app(bevy_propagates: bool) -> App {
    let mut app = App::new();
    if bevy_propagates {
        app.insert_resource(SkeletonPropagation::Bevy);
    }
    app.add_plugins((
        MinimalPlugins,
        AssetPlugin::default(),
        TransformPlugin,
        QuatAnimPlugin,
    ));
    set_frame(&mut app, 1.0 / 60.0);
    app.update();
    let world = app.world_mut();
    let at = |x: f32, y: f32, z: f32| Transform::from_xyz(x, y, z);
    // A carrier that moves (a vehicle), the first skeleton's clock under it, turned and scaled.
    let carrier = world.spawn((Name::new("carrier"), at(0.0, 0.0, 0.0))).id();
    let clock = world
        .spawn((
            Name::new("clock_a"),
            AnimationClock::default(),
            at(1.0, 0.0, 0.0)
                .with_rotation(Quat::from_rotation_y(0.4))
                .with_scale(Vec3::splat(1.5)),
            ChildOf(carrier),
        ))
        .id();
    let mut parent = clock;
    for (i, axis) in [V::X, V::Z, V::new(1.0, 1.0, 0.0), V::Y, V::X]
        .into_iter()
        .enumerate()
    {
        parent = world
            .spawn((
                Name::new(format!("a{i}")),
                Joint::new(format!("a{i}")),
                at(0.0, 0.4, 0.1),
                track(axis, i == 0),
                ChildOf(parent),
            ))
            .id();
    }
    let a = |world: &mut World, i: usize| find(world, &format!("a{i}"));
    let a3 = a(world, 3);
    let sword = world
        .spawn((
            Name::new("sword"),
            at(0.1, 0.0, 0.0).with_rotation(Quat::from_rotation_z(0.7)),
            ChildOf(a3),
        ))
        .id();
    world.spawn((Name::new("gem"), at(0.0, 0.3, 0.0), ChildOf(sword)));
    // A skeleton hanging from a joint of this one (a flail in the hand): nested.
    let clock_c = world
        .spawn((
            Name::new("clock_c"),
            AnimationClock::default(),
            at(0.0, -0.2, 0.1),
            ChildOf(a3),
        ))
        .id();
    let mut parent = clock_c;
    for i in 0..2 {
        parent = world
            .spawn((
                Name::new(format!("c{i}")),
                Joint::new(format!("c{i}")),
                at(0.0, -0.3, 0.0),
                track(V::X, i == 0),
                ChildOf(parent),
            ))
            .id();
    }
    let a1 = a(world, 1);
    world.spawn((
        Name::new("capsule"),
        at(0.0, 0.2, 0.0).with_scale(Vec3::new(1.0, 2.0, 1.0)),
        ChildOf(a1),
    ));
    // A second skeleton at the root, and a plain entity outside both.
    let clock_b = world
        .spawn((
            Name::new("clock_b"),
            AnimationClock::default(),
            at(-2.0, 0.0, 1.0),
        ))
        .id();
    let mut parent = clock_b;
    for i in 0..3 {
        parent = world
            .spawn((
                Name::new(format!("b{i}")),
                Joint::new(format!("b{i}")),
                at(0.0, 0.5, 0.0),
                track(V::Z, false),
                ChildOf(parent),
            ))
            .id();
    }
    world.spawn((Name::new("post"), at(3.0, 1.0, 0.0)));
    app
}

/// The entity called `name`.
fn find(world: &mut World, name: &str) -> Entity {
    let mut q = world.query::<(Entity, &Name)>();
    q.iter(world)
        .find(|(_, n)| n.as_str() == name)
        .map(|(e, _)| e)
        .unwrap_or_else(|| panic!("no {name}"))
}

/// Re-parents `child` under `parent`, by name.
fn reparent(app: &mut App, child: &str, parent: &str) {
    let world = app.world_mut();
    let (child, parent) = (find(world, child), find(world, parent));
    world.entity_mut(child).insert(ChildOf(parent));
}

/// What happens at `frame`, the same in both apps.
fn events(app: &mut App, frame: usize) {
    let world = app.world_mut();
    let carrier = find(world, "carrier");
    let mut t = world.get_mut::<Transform>(carrier).unwrap();
    t.translation.x = frame as f32 * 0.05;
    t.rotation = Quat::from_rotation_y(frame as f32 * 0.02);
    match frame {
        20 => reparent(app, "sword", "a1"),   // within the skeleton
        35 => reparent(app, "sword", "post"), // out of it
        50 => reparent(app, "sword", "b2"),   // into the other
        60 => {
            let a4 = find(app.world_mut(), "a4");
            app.world_mut().entity_mut(a4).despawn();
        }
        70 => {
            let world = app.world_mut();
            let a2 = find(world, "a2");
            let new = world
                .spawn((
                    Name::new("a_new"),
                    Joint::new("a_new"),
                    Transform::from_xyz(0.2, 0.1, 0.0),
                    track(V::Y, false),
                    ChildOf(a2),
                ))
                .id();
            world.spawn((
                Name::new("a_new_child"),
                Transform::from_xyz(0.0, 0.1, 0.0),
                ChildOf(new),
            ));
        }
        80 => reparent(app, "a2", "b1"), // a joint and its subtree (the flail too) to the other
        85 => reparent(app, "clock_c", "post"), // the nested skeleton on its own
        92 => reparent(app, "clock_c", "b0"), // and nested again
        90 => {
            let capsule = find(app.world_mut(), "capsule");
            app.world_mut().entity_mut(capsule).despawn();
        }
        95 => {
            // A new Transform on a skeleton's entity brings Bevy's marker back.
            let b0 = find(app.world_mut(), "b0");
            app.world_mut()
                .entity_mut(b0)
                .insert(Transform::from_xyz(0.0, 0.6, 0.0));
        }
        _ => {}
    }
}

/// Every named entity's `GlobalTransform`.
fn globals(app: &mut App) -> Vec<(String, GlobalTransform)> {
    let world = app.world_mut();
    let mut q = world.query::<(&Name, &GlobalTransform)>();
    let mut out: Vec<(String, GlobalTransform)> =
        q.iter(world).map(|(n, g)| (n.to_string(), *g)).collect();
    out.sort_by(|a, b| a.0.cmp(&b.0));
    out
}

#[test]
fn skeletons_global_transforms_equal_bevys_propagation_through_hierarchy_changes() {
    let mut ours = scene_app(false);
    let mut bevys = scene_app(true);
    let mut computed_frames = 0;
    for frame in 0..100 {
        events(&mut ours, frame);
        events(&mut bevys, frame);
        ours.update();
        bevys.update();
        let (a, b) = (globals(&mut ours), globals(&mut bevys));
        assert_eq!(
            a.iter().map(|x| &x.0).collect::<Vec<_>>(),
            b.iter().map(|x| &x.0).collect::<Vec<_>>(),
            "frame {frame}"
        );
        for ((name, g), (_, expected)) in a.iter().zip(&b) {
            let (m, e) = (g.affine(), expected.affine());
            let diff = (m.matrix3 - e.matrix3)
                .to_cols_array()
                .iter()
                .chain((m.translation - e.translation).to_array().iter())
                .fold(0.0f32, |d, x| d.max(x.abs()));
            // Exactly: the pass forms the product Bevy's propagation forms, in its order.
            assert!(
                diff == 0.0,
                "frame {frame}, {name}: {g:?} against Bevy's {expected:?}"
            );
        }
        // Our side really computes them: the joints carry the mark and not Bevy's marker.
        let world = ours.world_mut();
        if frame == 88 {
            // On its own, the flail's skeleton computes its joints.
            let (c0, clock_c) = (find(world, "c0"), find(world, "clock_c"));
            assert_eq!(
                world.get::<SkeletonComputed>(c0),
                Some(&SkeletonComputed(clock_c))
            );
        }
        let mut marked =
            world.query_filtered::<(), (With<SkeletonComputed>, Without<TransformTreeChanged>)>();
        if marked.iter(world).count() >= 8 {
            computed_frames += 1;
        }
    }
    assert!(
        computed_frames > 90,
        "computed by the plugin in {computed_frames} frames"
    );
    // The sword that left for the post and came back to the other skeleton is marked by it,
    // and so are the flail's joints, nested under it again.
    let world = ours.world_mut();
    let clock_b = find(world, "clock_b");
    for name in ["sword", "c0", "c1"] {
        let entity = find(world, name);
        assert_eq!(
            world.get::<SkeletonComputed>(entity),
            Some(&SkeletonComputed(clock_b)),
            "{name}"
        );
    }
}

#[test]
fn an_entity_leaving_every_skeleton_goes_back_to_bevys_propagation() {
    let mut app = scene_app(false);
    step(&mut app, 3);
    reparent(&mut app, "gem", "post");
    step(&mut app, 2);
    let world = app.world_mut();
    let gem = find(world, "gem");
    assert!(world.get::<SkeletonComputed>(gem).is_none());
    assert!(world.get::<TransformTreeChanged>(gem).is_some());
    // Bevy moves it with the post now.
    let post = find(world, "post");
    world.get_mut::<Transform>(post).unwrap().translation.y = 5.0;
    app.update();
    let g = app.world().get::<GlobalTransform>(gem).unwrap();
    assert!((g.translation().y - 5.3).abs() < 1e-5, "{g:?}");
}
