//! The humanoid description on real skeletons: each convention's file maps every role it has
//! (CMU and Mixamo all 21, CesiumMan all but the shoulders, our actor all but the toes), the
//! report lists the rest, and a map reads and writes as RON from joint names to roles.

use bevy_quat_anim::SkeletonDesc;
use bevy_quat_anim::quat_anim::bvh::Bvh;
use bevy_quat_anim::quat_anim::humanoid::{BoneRole, Convention, HumanoidMap};
use bevy_quat_anim_workspace::data::{CESIUM_MAN, CMU_WALK, MIXAMO_BVH};

fn check(names: &[String], convention: Convention, missing: &[BoneRole]) -> HumanoidMap {
    let (map, report) = HumanoidMap::auto(names.iter().map(String::as_str));
    assert_eq!(report.convention, Some(convention));
    assert_eq!(report.unmapped_roles, missing, "{convention:?}");
    assert_eq!(map.joints.len() + report.unmapped_joints.len(), names.len());
    map
}

fn bvh_names(text: &str) -> Vec<String> {
    Bvh::parse(text)
        .unwrap()
        .skeleton
        .joints
        .into_iter()
        .map(|j| j.name)
        .collect()
}

#[test]
fn the_cmu_take_maps_every_role() {
    let Some(text) = CMU_WALK.read_text_for_test() else {
        return;
    };
    let map = check(&bvh_names(&text), Convention::Cmu, &[]);
    assert_eq!(map.joint(BoneRole::LeftUpperArm), Some("LeftShoulder"));
    assert_eq!(map.joint(BoneRole::LeftShoulder), Some("LeftCollar"));
    assert_eq!(map.joint(BoneRole::RightShin), Some("RightKnee"));
}

#[test]
fn the_mixamo_rig_maps_every_role_and_leaves_the_fingers() {
    let Some(text) = MIXAMO_BVH.read_text_for_test() else {
        return;
    };
    let names = bvh_names(&text);
    let map = check(&names, Convention::Mixamo, &[]);
    assert_eq!(map.joint(BoneRole::LeftThigh), Some("mixamorig:LeftUpLeg"));
    let (_, report) = HumanoidMap::auto(names.iter().map(String::as_str));
    assert!(
        report
            .unmapped_joints
            .iter()
            .any(|j| j.contains("HandIndex"))
    );
}

#[test]
fn cesium_man_maps_all_but_the_shoulders() {
    let Some(bytes) = CESIUM_MAN.read_for_test() else {
        return;
    };
    let file = gltf::Gltf::from_slice(&bytes).unwrap();
    let skin = file.document.skins().next().unwrap();
    let names: Vec<String> = skin
        .joints()
        .map(|n| n.name().unwrap().to_owned())
        .collect();
    let map = check(
        &names,
        Convention::CesiumMan,
        &[BoneRole::LeftShoulder, BoneRole::RightShoulder],
    );
    assert_eq!(map.joint(BoneRole::Head), Some("Skeleton_neck_joint_2"));
}

#[test]
fn our_actor_maps_all_but_the_toes_and_a_map_is_ron() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/assets/skeletons/humanoid.skeleton.ron"
    );
    let desc = SkeletonDesc::from_ron_str(&std::fs::read_to_string(path).unwrap(), path).unwrap();
    let names: Vec<String> = desc.joints.iter().map(|j| j.name.clone()).collect();
    let map = check(
        &names,
        Convention::Actor,
        &[BoneRole::LeftToes, BoneRole::RightToes],
    );
    let text = ron::to_string(&map).unwrap();
    assert!(text.contains("\"l_thigh\":LeftThigh"), "{text}");
    let again: HumanoidMap = ron::from_str(&text).unwrap();
    assert_eq!(again, map);
    let authored: HumanoidMap =
        ron::from_str(r#"{"Bip01 Pelvis": Hips, "Bip01 L Thigh": LeftThigh}"#).unwrap();
    assert_eq!(authored.joint(BoneRole::LeftThigh), Some("Bip01 L Thigh"));
}
