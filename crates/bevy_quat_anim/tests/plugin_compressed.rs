//! Compressed clips as assets: a `*.qanim.bin` loads through the asset server, reloads when
//! it changes, and a damaged one fails its load naming the file while the app runs on.

mod common;

use bevy::prelude::*;
use bevy_quat_anim::CompressedClipAsset;
use bevy_quat_anim::clip::load_error_message;
use bevy_quat_anim::quat_anim::compress::{CompressedClip, CompressionSettings, compress};
use bevy_quat_anim::quat_anim::{
    Interpolation, JointTracks, Quat as Q, RotationTrack, Skeleton, Vec3 as V,
};
use common::*;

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
    let handle: Handle<CompressedClipAsset> = server.load("swing.qanim.bin");
    let loaded = |app: &App| {
        app.world()
            .resource::<Assets<CompressedClipAsset>>()
            .get(&handle)
            .map(|a| (*a.clip).clone())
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
    let handle: Handle<CompressedClipAsset> = server.load("broken.qanim.bin");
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
