//! IK in the plugin: a two-bone leg reaching a point and an entity, a head looking at an
//! entity, chains that name missing joints; headless, stepped by fixed frames.

mod common;

use bevy::prelude::*;
use bevy_quat_anim::ik::{
    FootPlacement, GroundHeight, IkTarget, Leg, LookAt, LookAtJoint, TwoBoneChain, TwoBoneIkChains,
};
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

/// A pelvis (with a translation track, 1 up) and two legs, knees a little bent by their
/// tracks: (root, pelvis, [left ankle, right ankle]).
fn legs(app: &mut App) -> (Entity, Entity, [Entity; 2]) {
    use bevy_quat_anim::quat_anim::{Vec3 as V, Vec3Interpolation, Vec3Track};
    let world = app.world_mut();
    let root = world
        .spawn((AnimationClock::default(), Transform::default()))
        .id();
    let pelvis_track = still().with_translation(
        Vec3Track::new(
            vec![0.0],
            vec![V::new(0.0, 0.95, 0.0)],
            Vec3Interpolation::Linear,
        )
        .unwrap(),
    );
    let pelvis = world
        .spawn((
            Joint::new("pelvis"),
            pelvis_track,
            Transform::from_xyz(0.0, 0.95, 0.0),
            ChildOf(root),
        ))
        .id();
    let bent = |degrees: f32| {
        KeyframeTrack::new(
            RotationTrack::new(
                vec![0.0],
                vec![Q::from_axis_angle(V::X, degrees.to_radians())],
                Interpolation::Slerp,
            )
            .unwrap(),
        )
    };
    let mut ankles = [Entity::PLACEHOLDER; 2];
    for (side, x) in [("l", -0.1), ("r", 0.1)] {
        let hip = world
            .spawn((
                Joint::new(format!("{side}_hip")),
                bent(-10.0),
                Transform::from_xyz(x, 0.0, 0.0),
                ChildOf(pelvis),
            ))
            .id();
        let knee = world
            .spawn((
                Joint::new(format!("{side}_knee")),
                bent(20.0),
                Transform::from_xyz(0.0, -0.45, 0.0),
                ChildOf(hip),
            ))
            .id();
        let ankle = world
            .spawn((
                Joint::new(format!("{side}_ankle")),
                bent(-10.0),
                Transform::from_xyz(0.0, -0.45, 0.0),
                ChildOf(knee),
            ))
            .id();
        ankles[usize::from(side == "r")] = ankle;
    }
    (root, pelvis, ankles)
}

fn placement(ground: impl Fn(Vec2) -> f32 + Send + Sync + 'static) -> FootPlacement {
    let leg = |s: &str| Leg {
        hip: format!("{s}_hip"),
        knee: format!("{s}_knee"),
        ankle: format!("{s}_ankle"),
        weight_curve: None,
    };
    FootPlacement {
        ground: GroundHeight::new(ground),
        legs: vec![leg("l"), leg("r")],
        pelvis: "pelvis".into(),
        ankle_roll: 1.0,
        enabled: true,
    }
}

/// The ankles' and pelvis' world transforms after a few frames with `feet` (or without).
fn stand(feet: Option<FootPlacement>) -> ([GlobalTransform; 2], GlobalTransform) {
    let mut app = app();
    let (root, pelvis, ankles) = legs(&mut app);
    if let Some(feet) = feet {
        app.world_mut().entity_mut(root).insert(feet);
    }
    step(&mut app, 3);
    let get = |e: Entity| *app.world().get::<GlobalTransform>(e).unwrap();
    (ankles.map(get), get(pelvis))
}

#[test]
fn feet_stand_on_the_ground_under_them_and_flat_ground_changes_nothing() {
    let (animated, pelvis) = stand(None);
    // Flat ground at the root's height: the animation, exactly.
    let (flat, flat_pelvis) = stand(Some(placement(|_| 0.0)));
    for (a, b) in animated.iter().zip(&flat) {
        assert!(a.translation().distance(b.translation()) < 1e-5);
        assert!(rotation_diff(a.rotation(), b.rotation()) < 1e-5);
    }
    assert!(pelvis.translation().distance(flat_pelvis.translation()) < 1e-6);
    // A 10 cm step under the left foot: that ankle 10 cm up, the other and the pelvis as animated.
    let (step_up, step_pelvis) = stand(Some(placement(|xz| if xz.x < 0.0 { 0.1 } else { 0.0 })));
    assert!(
        (step_up[0].translation() - animated[0].translation() - Vec3::Y * 0.1).length() < 1e-4,
        "{}",
        step_up[0].translation()
    );
    assert!(step_up[1].translation().distance(animated[1].translation()) < 1e-4);
    assert!(step_pelvis.translation().distance(pelvis.translation()) < 1e-6);
    // Ground 10 cm lower under the right foot: the pelvis lowered 10 cm so it reaches, both
    // ankles where their ground says.
    let (down, down_pelvis) = stand(Some(placement(|xz| if xz.x > 0.0 { -0.1 } else { 0.0 })));
    assert!((down_pelvis.translation() - pelvis.translation() + Vec3::Y * 0.1).length() < 1e-5);
    assert!(
        (down[1].translation() - animated[1].translation() + Vec3::Y * 0.1).length() < 1e-4,
        "{}",
        down[1].translation()
    );
    assert!(down[0].translation().distance(animated[0].translation()) < 1e-4);
}

#[test]
fn a_foots_weight_curve_gives_it_that_share_of_the_ground() {
    let (animated, _) = stand(None);
    let raised = |xz: Vec2| if xz.x < 0.0 { 0.1 } else { 0.0 };
    let weighed = |weight: f32| {
        let mut feet = placement(raised);
        feet.legs[0].weight_curve = Some("left_foot_ik".into());
        feet.legs[1].weight_curve = Some("right_foot_ik".into());
        let mut app = app();
        let (root, _, ankles) = legs(&mut app);
        let curves: ClipCurves = [("left_foot_ik".to_owned(), weight)].into_iter().collect();
        app.world_mut().entity_mut(root).insert((feet, curves));
        step(&mut app, 3);
        ankles.map(|e| app.world().get::<GlobalTransform>(e).unwrap().translation())
    };
    // Half the 10 cm step under the left foot; the right foot's curve is in no clip: 1.
    let half = weighed(0.5);
    let up = half[0] - animated[0].translation();
    assert!((up - Vec3::Y * 0.05).length() < 1e-4, "{up}");
    assert!(half[1].distance(animated[1].translation()) < 1e-4);
    // At 0 the leg is the animation's.
    let none = weighed(0.0);
    assert!(none[0].distance(animated[0].translation()) < 1e-5);
}

#[test]
fn ankles_tilt_to_the_slope_and_a_disabled_placement_is_the_animation() {
    let (animated, _) = stand(None);
    // A 20 % slope along x: the ground's normal turned about z by atan(0.2).
    let (sloped, _) = stand(Some(placement(|xz| 0.2 * xz.x)));
    let normal = Vec3::new(-0.2, 1.0, 0.0).normalize();
    for (a, s) in animated.iter().zip(&sloped) {
        let tilt = s.rotation() * a.rotation().inverse();
        assert!(
            (tilt * Vec3::Y - normal).length() < 1e-4,
            "{}",
            tilt * Vec3::Y
        );
        let rise = 0.2 * a.translation().x;
        assert!((s.translation().y - a.translation().y - rise).abs() < 1e-4);
    }
    let (off, _) = stand(Some(FootPlacement {
        enabled: false,
        ..placement(|_| 0.3)
    }));
    for (a, o) in animated.iter().zip(&off) {
        assert!(a.translation().distance(o.translation()) < 1e-6);
    }
}

#[test]
fn a_chain_below_a_joint_nothing_animates_and_a_renamed_hip_are_followed() {
    let mut app = app();
    let (root, hip, _, ankle, _) = skeleton(&mut app, Vec3::ZERO);
    // A waist without a track between the root and the hip, moved by hand: the chain's
    // path runs through it, posed by its `Transform`.
    let waist = app
        .world_mut()
        .spawn((
            Joint::new("waist"),
            Transform::from_xyz(0.2, 0.0, 0.0),
            ChildOf(root),
        ))
        .id();
    app.world_mut().entity_mut(hip).insert(ChildOf(waist));
    let target = Vec3::new(0.2, 0.4, 0.1);
    let chain = |start: &str| TwoBoneChain {
        soften: 1.0,
        ..TwoBoneChain::new(start, "knee", "ankle", IkTarget::Point(target), Vec3::Z)
    };
    app.world_mut()
        .entity_mut(root)
        .insert(TwoBoneIkChains(vec![chain("thigh")]));
    step(&mut app, 3);
    // No joint is called "thigh" yet: the animated leg hangs straight under the waist.
    assert!((position(&app, ankle) - Vec3::new(0.2, 0.0, 0.0)).length() < 1e-5);
    app.world_mut().entity_mut(hip).insert(Joint::new("thigh"));
    step(&mut app, 2);
    assert!(
        (position(&app, ankle) - target).length() < 1e-4,
        "{}",
        position(&app, ankle)
    );
    // The waist moved again: the chain reads its `Transform` the same frame.
    let moved = Vec3::new(0.1, 0.3, 0.0);
    app.world_mut()
        .entity_mut(root)
        .insert(TwoBoneIkChains(vec![TwoBoneChain {
            target: IkTarget::Point(moved),
            ..chain("thigh")
        }]));
    app.world_mut()
        .get_mut::<Transform>(waist)
        .unwrap()
        .translation = Vec3::new(0.1, 0.0, 0.0);
    step(&mut app, 1);
    assert!(
        (position(&app, ankle) - moved).length() < 1e-4,
        "{}",
        position(&app, ankle)
    );
}
