//! Retargeting the CMU walk onto the walking actor and onto CesiumMan: the figures the
//! retargeting issue asks for (foot slide in the source's stances with and without foot
//! locking, bone directions, feet above the ground), the retargeted clip played by the
//! plugin, live retargeting in an app (with joints despawned), and CesiumMan's node tree.

// The plugin's own test support: one headless app for both crates' suites.
#[path = "../crates/bevy_quat_anim/tests/common/mod.rs"]
mod common;

use bevy::ecs::system::RunSystemOnce;
use bevy::prelude::*;
use bevy_quat_anim::SkeletonDesc;
use bevy_quat_anim::import::gltf::clips_from_gltf;
use bevy_quat_anim::import::gltf::rest_skeleton_from_gltf;
use bevy_quat_anim::quat_anim::humanoid::BoneRole;
use bevy_quat_anim::quat_anim::humanoid::HumanoidMap;
use bevy_quat_anim::quat_anim::pose::{Affine3, local_to_model};
use bevy_quat_anim::quat_anim::retarget::FootLock;
use bevy_quat_anim::quat_anim::skeleton::Skeleton;
use bevy_quat_anim::retarget::{RetargetFrom, spawn_skeleton};
use bevy_quat_anim_workspace::data::{CESIUM_MAN, CMU_WALK, MIXAMO_BVH};
use bevy_quat_anim_workspace::mocap::*;
use common::*;
use std::sync::Arc;

/// The CMU walk, or `None` (the test skips) where the data is absent.
fn take() -> Option<Take> {
    Some(load_take(&CMU_WALK.read_text_for_test()?).unwrap().0)
}

fn cesium() -> Option<Target> {
    Some(Target::cesium(&CESIUM_MAN.read_for_test()?).unwrap())
}

#[test]
fn the_walk_on_the_actor_and_on_cesium_man_keeps_its_feet_and_its_bones() {
    let (Some(take), Some(cesium)) = (take(), cesium()) else {
        return;
    };
    // The take's own feet, for comparison: how far they move in their own stances.
    let own = Target::new("the take's own skeleton", take.rest.clone());
    let (sources, _) = retargeted_frames(&take, &own.retarget(&take).unwrap(), None).unwrap();
    let itself = figures(&take, &own, &sources, &sources);
    eprintln!(
        "the take itself: {} stances, slide {:.2} cm",
        itself.stances,
        itself.slide * 100.0
    );
    assert!((itself.mean_cosine - 1.0).abs() < 1e-5);
    for target in [Target::actor(), cesium] {
        let retarget = target.retarget(&take).unwrap();
        let figures_with = |lock: Option<&FootLock>| {
            let (sources, targets) = retargeted_frames(&take, &retarget, lock).unwrap();
            figures(&take, &target, &sources, &targets)
        };
        let free = figures_with(None);
        let locked = figures_with(Some(&FootLock::default()));
        eprintln!(
            "{}: scale {:.4}; {} stances; slide {:.2} cm locked, {:.2} cm free; mean cosine {:.5} locked, {:.5} free; lowest sole {:.2} cm locked, {:.2} cm free",
            target.name,
            retarget.scale(),
            locked.stances,
            locked.slide * 100.0,
            free.slide * 100.0,
            locked.mean_cosine,
            free.mean_cosine,
            locked.lowest_sole * 100.0,
            free.lowest_sole * 100.0,
        );
        // The take: start, walk, stop; four stances a foot.
        assert_eq!(locked.stances, 8, "{}", target.name);
        assert!(locked.slide < 0.02, "{}: {locked:?}", target.name);
        assert!(
            free.slide > 0.05,
            "{}: locking matters: {free:?}",
            target.name
        );
        for f in [locked, free] {
            assert!(f.mean_cosine > 0.95, "{}: {f:?}", target.name);
            assert!(f.lowest_sole > -0.01, "{}: {f:?}", target.name);
        }
    }
}

/// Retargets `take` onto `target` (feet locked) and returns the figures.
fn locked_figures(take: &Take, target: &Target) -> Figures {
    let retarget = target.retarget(take).unwrap();
    let (sources, targets) =
        retargeted_frames(take, &retarget, Some(&FootLock::default())).unwrap();
    figures(take, target, &sources, &targets)
}

#[test]
fn other_sources_a_mixamo_bvh_and_cesium_mans_gltf_walk_retarget_too() {
    let (Some(mixamo), Some(cesium_bytes)) =
        (MIXAMO_BVH.read_text_for_test(), CESIUM_MAN.read_for_test())
    else {
        return;
    };
    // Mixamo's take is in centimetres, its joints `mixamorig:` names.
    let (mixamo, _) = load_take_scaled(&mixamo, 0.01).unwrap();
    // CesiumMan's own glTF walk, its node tree the source skeleton.
    let cesium = Target::cesium(&cesium_bytes).unwrap();
    let (_, walk) = clips_from_gltf(&cesium_bytes).unwrap().remove(0);
    let (map, _) = HumanoidMap::auto(cesium.rest.names.iter().map(String::as_str));
    let cesium_walk = Take {
        frame_time: 1.0 / 60.0,
        skeleton: SkeletonDesc::default(),
        clip: walk,
        rest: cesium.rest.clone(),
        map,
    };
    for (source, target) in [
        (&mixamo, Target::actor()),
        (&mixamo, cesium.clone()),
        (&cesium_walk, Target::actor()),
    ] {
        let f = locked_figures(source, &target);
        eprintln!("onto {}: {f:?}", target.name);
        assert!(f.mean_cosine > 0.95, "{}: {f:?}", target.name);
        assert!(f.lowest_sole > -0.01, "{}: {f:?}", target.name);
        assert!(f.slide < 0.02, "{}: {f:?}", target.name);
    }
}

#[test]
fn cesium_mans_node_tree_is_read_as_its_scene_spawns() {
    let Some(bytes) = CESIUM_MAN.read_for_test() else {
        return;
    };
    let skeleton = rest_skeleton_from_gltf(&bytes).unwrap();
    assert_eq!(skeleton.names.len(), 22);
    assert_eq!(
        &skeleton.names[..3],
        ["Z_UP", "Armature", "Skeleton_torso_joint_1"]
    );
    let index = |name: &str| skeleton.index_of(name).unwrap();
    assert_eq!(
        skeleton.parents[index("leg_joint_L_1")],
        Some(index("Skeleton_torso_joint_1"))
    );
    for (j, parent) in skeleton.parents.iter().enumerate() {
        assert!(parent.is_none_or(|p| p < j), "joint {j}");
    }
    // The Z_UP node turns the file's z up to y, the Armature node its x to −y: the hips at
    // the file's (0, 0.005, 0.679) in the armature's frame stand at (0.005, 0.679, 0), the
    // left ankle's (−0.005, 0.083, 0.086) at (0.083, 0.086, −0.005) (its left is +x).
    let mut model = vec![Affine3::IDENTITY; skeleton.rest.len()];
    local_to_model(
        &skeleton.rest,
        &skeleton.parents,
        &Affine3::IDENTITY,
        &mut model,
    )
    .unwrap();
    let at = |name: &str| Vec3::from(model[index(name)].translation);
    assert!(at("Skeleton_torso_joint_1").distance(Vec3::new(0.005, 0.679, 0.0)) < 1e-3);
    assert!(
        at("leg_joint_L_3").distance(Vec3::new(0.083, 0.086, -0.005)) < 1e-3,
        "{}",
        at("leg_joint_L_3")
    );
    assert!(rest_skeleton_from_gltf(b"not a glb").is_err());
}

#[test]
fn the_retargeted_clip_plays_in_the_plugin_as_computed_offline() {
    let Some(take) = take() else {
        return;
    };
    let target = Target::actor();
    let retarget = target.retarget(&take).unwrap();
    let lock = FootLock::default();
    let (_, frames) = retargeted_frames(&take, &retarget, Some(&lock)).unwrap();
    let played = Played::retargeted(&take, &target).unwrap();
    let records = run_headless(&played, 240).unwrap();
    let foot = target.rest.index_of("l_foot").unwrap();
    let hips = target.rest.index_of("pelvis").unwrap();
    let mut model = vec![Affine3::IDENTITY; target.rest.rest.len()];
    for record in records.iter().step_by(7) {
        // 60 fps steps land on the take's 120 fps keys.
        let frame = (record.time / take.frame_time).round() as usize;
        local_to_model(
            &frames[frame],
            &target.rest.parents,
            &Affine3::IDENTITY,
            &mut model,
        )
        .unwrap();
        let (ankle, pelvis) = (
            Vec3::from(model[foot].translation),
            Vec3::from(model[hips].translation),
        );
        assert!(
            record.left_foot.distance(ankle) < 1e-4,
            "t={}: {} vs {ankle}",
            record.time,
            record.left_foot
        );
        assert!(record.root.distance(pelvis) < 1e-4, "t={}", record.time);
    }
    // The headless line is the walking example's.
    let line = records[0].to_string();
    assert!(
        line.starts_with("t=") && line.contains(" root=(") && line.contains(" left_foot=("),
        "{line}"
    );
}

/// The angle-cosine between the bone `from → to` of two skeletons' joints, world space.
fn bone_cosine(app: &App, source: [Entity; 2], target: [Entity; 2]) -> f32 {
    let at = |e: Entity| app.world().get::<GlobalTransform>(e).unwrap().translation();
    let a = (at(source[1]) - at(source[0])).normalize();
    let b = (at(target[1]) - at(target[0])).normalize();
    a.dot(b)
}

#[test]
fn live_retargeting_follows_the_source_and_survives_despawned_joints() {
    let Some(take) = take() else {
        return;
    };
    let target = Target::actor();
    let retarget = Arc::new(target.retarget(&take).unwrap());
    let mut app = app();
    set_frame(&mut app, 1.0 / 60.0);
    let (source_root, _) = spawn_playing(&mut app, take.clip.clone());
    let spawn = |app: &mut App, root: Entity, rest: Skeleton| {
        app.world_mut()
            .run_system_once(move |mut commands: Commands| {
                spawn_skeleton(&mut commands, root, &rest)
            })
            .unwrap()
    };
    let sources = spawn(&mut app, source_root, take.rest.clone());
    let target_root = app
        .world_mut()
        .spawn((
            RetargetFrom::new(source_root, retarget.clone()),
            Transform::default(),
        ))
        .id();
    let targets = spawn(&mut app, target_root, target.rest.clone());
    let pair = |role_from: BoneRole, role_to: BoneRole| {
        let s = |r: BoneRole| sources[take.rest.index_of(take.map.joint(r).unwrap()).unwrap()];
        let t = |r: BoneRole| targets[target.rest.index_of(target.map.joint(r).unwrap()).unwrap()];
        ([s(role_from), s(role_to)], [t(role_from), t(role_to)])
    };
    let shin = pair(BoneRole::LeftShin, BoneRole::LeftFoot);
    let arm = pair(BoneRole::RightUpperArm, BoneRole::RightForearm);
    let mut pinned = 0;
    for _ in 0..120 {
        app.update();
        assert!(bone_cosine(&app, arm.0, arm.1) > 0.999);
        assert!(bone_cosine(&app, shin.0, shin.1) > 0.9);
        let from = app.world().get::<RetargetFrom>(target_root).unwrap();
        pinned += from.pinned().iter().filter(|&&p| p).count();
    }
    assert!(pinned > 60, "feet pinned in {pinned} foot-frames of 240");
    // A source joint despawned: it reads as its rest after rebinding, the rest follows.
    let elbow = take.rest.index_of("RightElbow").unwrap();
    app.world_mut().entity_mut(sources[elbow]).despawn();
    step(&mut app, 2);
    let wrist = take.rest.index_of("RightWrist").unwrap();
    assert!(
        app.world().get_entity(sources[wrist]).is_err(),
        "the wrist went with its parent"
    );
    assert!(bone_cosine(&app, shin.0, shin.1) > 0.9);
    // A target joint despawned: the others are still written.
    let hand = target.rest.index_of("r_hand").unwrap();
    app.world_mut().entity_mut(targets[hand]).despawn();
    step(&mut app, 2);
    assert!(bone_cosine(&app, shin.0, shin.1) > 0.9);
}
