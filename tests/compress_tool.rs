//! The `compress` example's work (`src/compression.rs`): every animation of a glTF file to
//! its own clip file, a BVH take's units guessed, a take written back as BVH, bad input
//! refused naming the file. Skips, saying so, without `../shared/data`.

use bevy_quat_anim::quat_anim::bvh::Bvh;
use bevy_quat_anim::quat_anim::compress::CompressedClip;
use bevy_quat_anim_workspace::compression::{
    Input, bvh_metres_per_unit, compress_file, decompressed_bvh, output_path,
};
use bevy_quat_anim_workspace::data::{FOX, MIXAMO_BVH};
use std::path::Path;

#[test]
fn every_animation_of_a_gltf_file_becomes_a_clip_file_named_after_it() {
    let Some(path) = FOX.for_test() else { return };
    let (clips, input) = compress_file(&path, 0.01, Some(0.01)).expect("compresses");
    assert!(matches!(input, Input::Other));
    let names: Vec<_> = clips
        .iter()
        .map(|c| c.name.clone().unwrap_or_default())
        .collect();
    assert_eq!(names, ["Survey", "Walk", "Run"]);
    for c in &clips {
        assert!(c.report.worst_error <= 0.0001, "{:?}", c.report);
        let bytes = c.clip.to_bytes();
        assert_eq!(
            CompressedClip::from_bytes(&bytes).expect("reads back"),
            c.clip
        );
        // The Fox is about 61 of its units tall: centimetres, as `--units 0.01` says.
        assert!(
            (50.0..80.0).contains(&c.rest_height()),
            "{}",
            c.rest_height()
        );
    }
    let out = output_path(Path::new("/tmp/fox.qanim.bin"), Some("Walk cycle"));
    assert_eq!(out, Path::new("/tmp/fox.Walk_cycle.qanim.bin"));
    assert_eq!(
        output_path(Path::new("a/take.qanim.bin"), None),
        Path::new("a/take.qanim.bin")
    );
}

#[test]
fn a_bvh_take_guesses_its_units_and_writes_back_decompressed() {
    let Some(path) = MIXAMO_BVH.for_test() else {
        return;
    };
    let (clips, input) = compress_file(&path, 0.01, None).expect("compresses");
    let Input::Bvh(bvh) = input else {
        panic!("a BVH take")
    };
    // Mixamo's take is in centimetres.
    let unit = bvh_metres_per_unit(&bvh);
    assert!((0.008..0.012).contains(&unit), "{unit}");
    let [compressed] = clips.as_slice() else {
        panic!("one clip")
    };
    let written = Bvh::parse(&decompressed_bvh(&bvh, compressed).to_bvh_string()).expect("parses");
    assert_eq!(written.frame_count(), bvh.frame_count());
    let mut worst = 0.0f32;
    for f in 0..bvh.frame_count() {
        let (a, b) = (bvh.positions(f), written.positions(f));
        for (p, q) in a.joints.iter().zip(&b.joints) {
            worst = worst.max((*p - *q).length() * unit);
        }
    }
    assert!(worst <= 0.0002, "{worst} m");
}

#[test]
fn a_file_that_is_not_a_clip_is_refused_naming_it() {
    let dir = std::env::temp_dir().join(format!("compress_tool_{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a temporary folder");
    let broken = dir.join("broken.bvh");
    std::fs::write(&broken, "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0\n").expect("written");
    let message = compress_file(&broken, 0.01, None).unwrap_err();
    assert!(
        message.contains("broken.bvh") && message.contains("line"),
        "{message}"
    );
    let missing = compress_file(&dir.join("none.glb"), 0.01, None).unwrap_err();
    assert!(missing.contains("none.glb"), "{missing}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_take_compressed_plays_its_joints_channels_and_motion_within_the_budget() {
    use bevy_quat_anim::quat_anim::compress::{Channel, ChannelForm, CompressionSettings};
    use bevy_quat_anim::quat_anim::pose::{self, SamplingContext};
    use bevy_quat_anim_workspace::data::CMU_WALK;
    use bevy_quat_anim_workspace::mocap::load_take;
    let Some(text) = CMU_WALK.read_text_for_test() else {
        return;
    };
    let (take, _) = load_take(&text).expect("the take loads");
    let (clip, report) = take
        .clip
        .compress(&take.rest, &CompressionSettings::default())
        .expect("compresses");
    assert!(
        report.worst_error <= 0.0001 && report.ratio() > 10.0,
        "{report:?}"
    );
    let compressed = clip.compressed().expect("compressed");
    assert_eq!(report.compressed_bytes, compressed.to_bytes().len());
    assert_eq!(clip.duration(), take.clip.duration());
    assert_eq!(clip.root_motion(), take.clip.root_motion());
    assert_eq!(clip.markers(), take.clip.markers());
    let (raw, ours) = (take.clip.playback(), clip.playback());
    let (mut raw_context, mut our_context) =
        (SamplingContext::new(raw), SamplingContext::new(ours));
    let mut raw_pose = pose::LocalPose::identity(take.clip.track_count());
    let mut our_pose = take.rest.rest.clone();
    for step in 0..60 {
        let t = step as f32 * 0.0731 % take.clip.duration();
        pose::sample(raw, t, &mut raw_context, &mut raw_pose).unwrap();
        pose::sample(ours, t, &mut our_context, &mut our_pose).unwrap();
        for (name, source) in take.clip.tracks() {
            let (r, j) = (
                take.clip.track_index(name).unwrap(),
                clip.track_index(name).expect("the same joints"),
            );
            let has = compressed.form(j, Channel::Translation) != ChannelForm::Absent;
            assert_eq!(has, source.translation.is_some(), "{name}");
            // A leaf's vertices 3 cm out move 0.01 cm at most: its angle within 1/300 rad.
            let angle = our_pose.rotations()[j].angle_between(raw_pose.rotations()[r]);
            assert!(angle < 0.0034, "{name} at {t}: {angle}");
            if has {
                let moved = our_pose.translations()[j].max_abs_diff(raw_pose.translations()[r]);
                assert!(moved < 0.0002, "{name} at {t}: {moved}");
            }
        }
    }
}

#[test]
fn a_project_clip_compresses_on_its_own_joints() {
    let walk = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/clips/walk.qanim.ron");
    let (clips, input) = compress_file(&walk, 0.01, None).expect("compresses");
    assert!(matches!(input, Input::Other));
    let [clip] = clips.as_slice() else {
        panic!("one clip")
    };
    assert_eq!(clip.name, None);
    assert_eq!(clip.metres_per_unit, 1.0);
    assert!(clip.report.worst_error <= 0.0001, "{:?}", clip.report);
    assert!(clip.report.compressed_bytes < clip.report.raw_bytes);
    assert!(clip.clip.track_of("pelvis").is_some() && clip.clip.track_of("hips").is_none());
}
