//! The CMU take through the plugin: skeleton and clip conversion, played headless.

// The plugin's own test support: one headless app for both crates' suites.
#[path = "../crates/bevy_quat_anim/tests/common/mod.rs"]
mod common;

use bevy::ecs::system::RunSystemOnce;
use bevy::prelude::*;
use bevy_quat_anim::import::bvh::{clip_from_bvh, end_site_name, skeleton_from_bvh};
use bevy_quat_anim::prelude::*;
use bevy_quat_anim::quat_anim::Interpolation;
use bevy_quat_anim::quat_anim::bvh::Bvh;
use bevy_quat_anim_workspace::data::CMU_WALK;
use common::*;

const SCALE: f32 = 0.056444;

/// Spawns `desc`'s joints under `root`, in the description's order.
fn spawn_skeleton(app: &mut App, desc: SkeletonDesc, root: Entity) -> Vec<Entity> {
    app.world_mut()
        .run_system_once(move |mut commands: Commands| desc.spawn(&mut commands, root))
        .unwrap()
}

/// The CMU take, or `None` (the test skips) where the data is absent.
fn take() -> Option<Bvh> {
    Some(Bvh::parse(&CMU_WALK.read_text_for_test()?).unwrap())
}

#[test]
fn the_take_converts_to_a_skeleton_and_a_clip() {
    let Some(bvh) = take() else {
        return;
    };
    let desc = skeleton_from_bvh(&bvh, SCALE);
    assert_eq!(desc.joints.len(), 31 + 7);
    assert!(desc.validate().is_ok());
    let toe = desc.index_of(&end_site_name("LeftToe")).unwrap();
    assert_eq!(desc.joints[toe].parent.as_deref(), Some("LeftToe"));
    let clip = clip_from_bvh(&bvh, SCALE, Interpolation::Slerp).unwrap();
    assert!((clip.duration() - 993.0 * bvh.frame_time).abs() < 1e-4);
    assert_eq!(clip.key_count(), 31 * 994 + 994);
    let knee = bvh.skeleton.index_of("LeftKnee").unwrap();
    for frame in [0, 300, 993] {
        let t = frame as f32 * bvh.frame_time;
        let sampled = clip.track("LeftKnee").unwrap().rotation.sample(t);
        assert!(
            sampled.angle_between(bvh.local_rotation(frame, knee)) < 1e-5,
            "frame {frame}"
        );
    }
    let hips = clip
        .track("Hips")
        .unwrap()
        .translation
        .as_ref()
        .unwrap()
        .sample(0.0);
    assert!(
        (hips.y - 16.9002 * SCALE).abs() < 1e-4,
        "hip height {}",
        hips.y
    );
    let reduced = clip.reduce(0.5f32.to_radians(), 0.005);
    assert!(
        reduced.key_count() * 5 < clip.key_count(),
        "{} -> {}",
        clip.key_count(),
        reduced.key_count()
    );
}

#[test]
fn the_take_plays_on_its_skeleton_at_its_frame_rate() {
    let Some(bvh) = take() else {
        return;
    };
    let desc = skeleton_from_bvh(&bvh, SCALE);
    let clip = clip_from_bvh(&bvh, SCALE, Interpolation::Slerp).unwrap();
    let mut app = app();
    let (root, _) = spawn_playing(&mut app, clip);
    let joints = spawn_skeleton(&mut app, desc, root);
    step(&mut app, 64); // one second
    let hips = joints[0];
    let expected = bvh.positions(120).joints[0] * SCALE; // frame 120 = 1 s at 120 fps
    let got = app
        .world()
        .get::<GlobalTransform>(hips)
        .unwrap()
        .translation();
    let want = Vec3::new(expected.x, expected.y, expected.z);
    assert!((got - want).length() < 0.01, "{got} vs {want}");
}

/// A take written here whose every joint has six channels, and positions unlike the
/// offsets: played by the plugin, every joint stands where the file's positions put it.
#[test]
fn position_channels_on_every_joint_are_played_as_translations() {
    let text = "HIERARCHY\nROOT Hips\n{\n OFFSET 1 1 1\n CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n JOINT Knee\n {\n  OFFSET 0 -1 0\n  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n  JOINT Ankle\n  {\n   OFFSET 0 -1 0\n   CHANNELS 6 Zrotation Xrotation Yrotation Xposition Yposition Zposition\n   End Site\n   {\n    OFFSET 0 0 1\n   }\n  }\n }\n}\nMOTION\nFrames: 3\nFrame Time: 0.5\n10 0 0 0 0 0 0 -3 0 90 0 0 0 0 0 0 -2 0\n10 0 0 0 0 0 0 -3 0 0 0 0 90 0 0 0 -2 0.5\n10 0 0 0 0 0 0 -3 0 0 0 0 90 0 0 0 -2 0.5\n";
    let bvh = Bvh::parse(text).unwrap();
    let scale = 0.1;
    let clip = clip_from_bvh(&bvh, scale, Interpolation::Slerp).unwrap();
    for name in ["Hips", "Knee", "Ankle"] {
        assert!(clip.track(name).unwrap().translation.is_some(), "{name}");
    }
    let desc = skeleton_from_bvh(&bvh, scale);
    let mut app = app();
    let (root, _) = spawn_playing(&mut app, clip);
    let joints = spawn_skeleton(&mut app, desc, root);
    step(&mut app, 32); // 0.5 s: frame 1
    let positions = bvh.positions(1);
    let expected = positions
        .joints
        .iter()
        .copied()
        .chain(positions.end_sites[2]);
    // Joints in the description's order: Hips, Knee, Ankle, Ankle_end.
    for (joint, want) in joints.iter().zip(expected) {
        let got = app
            .world()
            .get::<GlobalTransform>(*joint)
            .unwrap()
            .translation();
        let want = Vec3::new(want.x, want.y, want.z) * scale;
        assert!((got - want).length() < 1e-5, "{got} vs {want}");
    }
}
