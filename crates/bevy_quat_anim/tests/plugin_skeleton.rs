//! Skeleton descriptions: RON, validation with located errors, and the spawned hierarchy.

mod common;

use bevy::ecs::system::RunSystemOnce;
use bevy::prelude::*;
use bevy_quat_anim::AnimatedJoints;
use bevy_quat_anim::prelude::*;
use common::*;

const ARM: &str = r#"(joints: [
    (name: "shoulder", offset: (0.2, 1.4, 0.0)),
    (name: "elbow", parent: "shoulder", offset: (0.0, -0.3, 0.0)),
    (name: "wrist", parent: "elbow", offset: (0.0, -0.25, 0.0)),
    (name: "thumb", parent: "wrist", offset: (0.02, -0.05, 0.0)),
])"#;

#[test]
fn a_described_skeleton_spawns_its_hierarchy_at_rest() {
    let desc = SkeletonDesc::from_ron_str(ARM, "arm.skeleton.ron").unwrap();
    assert_eq!(desc.index_of("wrist"), Some(2));
    let mut app = app();
    let root = app
        .world_mut()
        .spawn((AnimationClock::default(), Transform::default()))
        .id();
    let mut spawned = Vec::new();
    app.world_mut()
        .run_system_once(move |mut commands: Commands| desc.spawn(&mut commands, root))
        .map(|entities| spawned = entities)
        .unwrap();
    app.update();
    assert_eq!(spawned.len(), 4);
    let world = app.world();
    assert_eq!(world.get::<Joint>(spawned[3]).unwrap().name, "thumb");
    assert_eq!(
        world.get::<ChildOf>(spawned[3]).unwrap().parent(),
        spawned[2]
    );
    assert_eq!(world.get::<ChildOf>(spawned[0]).unwrap().parent(), root);
    // Every joint is driven by the root's clock, and the rest offsets compose.
    assert_eq!(world.get::<AnimatedJoints>(root).unwrap().len(), 4);
    let thumb = world
        .get::<GlobalTransform>(spawned[3])
        .unwrap()
        .translation();
    assert!(
        (thumb - Vec3::new(0.22, 0.8, 0.0)).length() < 1e-6,
        "{thumb}"
    );
}

#[test]
fn spawn_with_adds_per_joint_components() {
    #[derive(Component)]
    struct Bone(usize);
    let desc = SkeletonDesc::from_ron_str(ARM, "arm").unwrap();
    let mut app = app();
    let root = app.world_mut().spawn(AnimationClock::default()).id();
    app.world_mut()
        .run_system_once(move |mut commands: Commands| {
            let mut count = 0;
            desc.spawn_with(&mut commands, root, |joint, entity| {
                entity.insert(Bone(joint.name.len()));
                count += 1;
            });
            count
        })
        .unwrap();
    app.update();
    let mut bones = app.world_mut().query::<&Bone>();
    let mut lengths: Vec<usize> = bones.iter(app.world()).map(|b| b.0).collect();
    lengths.sort();
    assert_eq!(lengths, [5, 5, 5, 8]);
}

#[test]
fn bad_skeletons_are_located() {
    let twice = "(joints: [\n  (name: \"a\", offset: (0.0, 0.0, 0.0)),\n  (name: \"b\", parent: \"a\", offset: (0.0, 1.0, 0.0)),\n  (name: \"a\", offset: (0.0, 0.0, 0.0)),\n])";
    let e = SkeletonDesc::from_ron_str(twice, "s.skeleton.ron").unwrap_err();
    assert!(e.message.contains("listed twice"), "{e}");
    let orphan = "(joints: [\n  (name: \"a\", offset: (0.0, 0.0, 0.0)),\n  (name: \"b\", parent: \"z\", offset: (0.0, 1.0, 0.0)),\n])";
    let e = SkeletonDesc::from_ron_str(orphan, "s.skeleton.ron").unwrap_err();
    assert_eq!(e.line, 3);
    assert!(e.message.contains("parent \"z\""), "{e}");
    let syntax = "(joints: [(name: \"a\", offset: (0.0, 0.0))])";
    let e = SkeletonDesc::from_ron_str(syntax, "s.skeleton.ron").unwrap_err();
    assert_eq!((e.line, e.path.as_str()), (1, "s.skeleton.ron"));
}

/// Every system the plugin adds to `PostUpdate` runs on the schedule's thread, so the frame
/// pays no hand-off between them (see `QuatAnimSystems`): a new system without
/// `OnMainThread` would bring back a wake-up per frame (70 µs for one skeleton, measured).
#[test]
fn the_plugins_frame_systems_all_run_on_the_schedules_thread() {
    use bevy::ecs::schedule::Schedules;
    let mut app = common::app();
    app.update();
    let schedules = app.world().resource::<Schedules>();
    let post_update = schedules.get(PostUpdate).unwrap();
    let ours: Vec<(String, bool)> = post_update
        .systems()
        .unwrap()
        .map(|(_, system)| (system.name().to_string(), system.is_send()))
        .filter(|(name, _)| {
            name.starts_with("bevy_quat_anim::")
                && !name.contains("gizmos")
                && !name.contains("panel")
        })
        .collect();
    assert!(ours.len() >= 5, "{ours:?}");
    for (name, send) in &ours {
        assert!(!send, "{name} can run on another thread");
    }
}
