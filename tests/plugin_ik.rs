//! IK in the plugin: a two-bone leg reaching a point and an entity, a head looking at an
//! entity, chains that name missing joints; headless, stepped by fixed frames.

mod common;

use bevy::prelude::*;
use bevy_quat_anim::ik::{IkTarget, LookAt, LookAtJoint, TwoBoneChain, TwoBoneIkChains};
use bevy_quat_anim::prelude::*;
use bevy_quat_anim::quat_anim::{Interpolation, Quat as Q, RotationTrack};
use common::*;

/// A track that holds the identity: the joint is bound to the pose, at its rest rotation.
fn still() -> KeyframeTrack {
    KeyframeTrack::new(
        RotationTrack::new(vec![0.0], vec![Q::IDENTITY], Interpolation::Slerp).unwrap(),
    )
}

/// A skeleton root at `at` with hip (1 up) → knee (0.5 below) → ankle (0.5 below), and a
/// head (1.6 up): (root, hip, knee, ankle, head).
fn skeleton(app: &mut App, at: Vec3) -> (Entity, Entity, Entity, Entity, Entity) {
    let world = app.world_mut();
    let root = world
        .spawn((AnimationClock::default(), Transform::from_translation(at)))
        .id();
    let joint = |world: &mut World, name: &str, parent: Entity, offset: Vec3| {
        world
            .spawn((
                Joint::new(name),
                still(),
                Transform::from_translation(offset),
                ChildOf(parent),
            ))
            .id()
    };
    let hip = joint(world, "hip", root, Vec3::Y);
    let knee = joint(world, "knee", hip, Vec3::new(0.0, -0.5, 0.0));
    let ankle = joint(world, "ankle", knee, Vec3::new(0.0, -0.5, 0.0));
    let head = joint(world, "head", root, Vec3::new(0.0, 1.6, 0.0));
    (root, hip, knee, ankle, head)
}

fn position(app: &App, e: Entity) -> Vec3 {
    app.world().get::<GlobalTransform>(e).unwrap().translation()
}

#[test]
fn a_leg_reaches_a_point_and_follows_a_moving_entity_and_root() {
    let mut app = app();
    let (root, hip, knee, ankle, _) = skeleton(&mut app, Vec3::ZERO);
    // 0.6 below the hip: the knee 0.3 down and 0.4 forward (3-4-5), the ankle on the point.
    let chain = TwoBoneChain {
        soften: 1.0,
        ..TwoBoneChain::new(
            "hip",
            "knee",
            "ankle",
            IkTarget::Point(Vec3::new(0.0, 0.4, 0.0)),
            Vec3::Z,
        )
    };
    app.world_mut()
        .entity_mut(root)
        .insert(TwoBoneIkChains(vec![chain.clone()]));
    step(&mut app, 3);
    assert!(
        (position(&app, ankle) - Vec3::new(0.0, 0.4, 0.0)).length() < 1e-4,
        "{}",
        position(&app, ankle)
    );
    assert!(
        (position(&app, knee) - Vec3::new(0.0, 0.7, 0.4)).length() < 1e-4,
        "{}",
        position(&app, knee)
    );
    assert!((position(&app, hip) - Vec3::Y).length() < 1e-6);

    // An entity target, and the root moved this frame: reached in the same frame.
    let target = app
        .world_mut()
        .spawn(Transform::from_xyz(2.3, 0.3, 0.2))
        .id();
    step(&mut app, 1); // the target's GlobalTransform
    app.world_mut()
        .get_mut::<Transform>(root)
        .unwrap()
        .translation = Vec3::new(2.0, 0.0, 0.0);
    app.world_mut().get_mut::<TwoBoneIkChains>(root).unwrap().0[0].target =
        IkTarget::Entity(target);
    step(&mut app, 1);
    assert!(
        (position(&app, ankle) - Vec3::new(2.3, 0.3, 0.2)).length() < 1e-4,
        "{}",
        position(&app, ankle)
    );

    // Weight 0: the animated pose, straight down.
    app.world_mut().get_mut::<TwoBoneIkChains>(root).unwrap().0[0].weight = 0.0;
    step(&mut app, 1);
    assert!((position(&app, ankle) - Vec3::new(2.0, 0.0, 0.0)).length() < 1e-5);
}

#[test]
fn a_head_looks_at_an_entity() {
    let mut app = app();
    let (root, _, _, _, head) = skeleton(&mut app, Vec3::ZERO);
    let target = app
        .world_mut()
        .spawn(Transform::from_xyz(1.0, 1.6, 0.0))
        .id();
    app.world_mut().entity_mut(root).insert(LookAt {
        joints: vec![LookAtJoint {
            name: "head".into(),
            forward: Vec3::Z,
            up: Vec3::Y,
            weight: 1.0,
        }],
        target: IkTarget::Entity(target),
        up: Vec3::Y,
        limit: std::f32::consts::PI,
        weight: 1.0,
    });
    step(&mut app, 3);
    let rotation = app.world().get::<Transform>(head).unwrap().rotation;
    let quarter = Quat::from_rotation_y(90f32.to_radians());
    assert!(
        rotation_diff(rotation, quarter) < 1e-5,
        "{rotation} vs {quarter}"
    );
}

#[test]
fn chains_naming_missing_joints_are_skipped_and_the_app_runs() {
    let mut app = app();
    let (root, _, _, ankle, _) = skeleton(&mut app, Vec3::ZERO);
    let wrong = TwoBoneChain::new(
        "hip",
        "shin",
        "ankle",
        IkTarget::Point(Vec3::new(0.3, 0.4, 0.0)),
        Vec3::Z,
    );
    let not_a_chain = TwoBoneChain::new(
        "head",
        "knee",
        "ankle",
        IkTarget::Point(Vec3::new(0.3, 0.4, 0.0)),
        Vec3::Z,
    );
    app.world_mut()
        .entity_mut(root)
        .insert(TwoBoneIkChains(vec![wrong, not_a_chain]));
    step(&mut app, 3);
    assert!(
        (position(&app, ankle) - Vec3::ZERO).length() < 1e-6,
        "the animated pose stands"
    );
}
