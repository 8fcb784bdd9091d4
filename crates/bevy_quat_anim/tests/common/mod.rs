//! A headless Bevy app with the plugin, stepped by exact, representable frame times.
#![allow(dead_code)]

use bevy::prelude::*;
use bevy::time::TimeUpdateStrategy;
use bevy_quat_anim::prelude::*;
use std::time::Duration;

/// One frame: 1/64 s, exactly representable, so expected clock times are exact.
pub const FRAME: f32 = 1.0 / 64.0;

/// `MinimalPlugins` + assets + transforms + the plugin, each update advancing time by `FRAME`.
pub fn app() -> App {
    app_with_assets(AssetPlugin::default())
}

/// [`app`] with a given asset plugin (e.g. a temporary asset folder).
pub fn app_with_assets(assets: AssetPlugin) -> App {
    let mut app = App::new();
    app.add_plugins((MinimalPlugins, assets, TransformPlugin, QuatAnimPlugin));
    set_frame(&mut app, FRAME);
    // Long frames are part of what is tested: let Time<Virtual> pass them whole.
    app.world_mut()
        .resource_mut::<Time<Virtual>>()
        .set_max_delta(Duration::from_secs(3600));
    // The first update starts the clock at zero elapsed time; step past it.
    app.update();
    app
}

/// Makes each following update advance time by `seconds`.
pub fn set_frame(app: &mut App, seconds: f32) {
    app.insert_resource(TimeUpdateStrategy::ManualDuration(Duration::from_secs_f32(
        seconds,
    )));
}

/// Runs `n` updates.
pub fn step(app: &mut App, n: usize) {
    for _ in 0..n {
        app.update();
    }
}

/// Converts a quat-anim rotation to Bevy's.
pub fn to_bevy(q: quat_anim::Quat) -> Quat {
    q.into()
}

/// The largest component difference of two rotations, folding the sign (q and −q agree).
pub fn rotation_diff(a: Quat, b: Quat) -> f32 {
    let b = if a.dot(b) < 0.0 { -b } else { b };
    Vec4::from(a - b).abs().max_element()
}

/// Adds `clip` to the app's clips and spawns a skeleton root playing it.
pub fn spawn_playing(app: &mut App, clip: KeyframeClip) -> (Entity, Handle<KeyframeClip>) {
    let handle = app
        .world_mut()
        .resource_mut::<Assets<KeyframeClip>>()
        .add(clip);
    let root = app.world_mut().spawn(PlayClip::new(handle.clone())).id();
    (root, handle)
}

/// A fresh folder for one test's asset files (`test` unique across the test binaries, which
/// run at the same time).
pub fn asset_dir(test: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("bevy_quat_anim-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// [`app`] reading its assets from `dir`.
pub fn file_app(dir: &std::path::Path) -> App {
    app_with_assets(AssetPlugin {
        file_path: dir.to_string_lossy().into_owned(),
        ..default()
    })
}

/// Updates until `done` holds, failing after a generous number of frames.
pub fn update_until(app: &mut App, what: &str, mut done: impl FnMut(&mut App) -> bool) {
    for _ in 0..500 {
        app.update();
        if done(app) {
            return;
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    panic!("timed out waiting for {what}");
}

/// A locomotion clip: `duration` seconds, its "hips" travelling at `speed` along +X (root
/// motion taken from them), a "knee" swinging, markers `left_foot_down` and
/// `right_foot_down` at the given times.
pub fn gait_clip(duration: f32, speed: f32, markers: Option<(f32, f32)>) -> KeyframeClip {
    let keys = 20;
    let times: Vec<f32> = (0..=keys)
        .map(|i| duration * i as f32 / keys as f32)
        .collect();
    let hips = quat_anim::Vec3Track::new(
        times.clone(),
        times
            .iter()
            .map(|&t| quat_anim::Vec3::new(speed * t, 0.9, 0.0))
            .collect::<Vec<_>>(),
        quat_anim::Vec3Interpolation::Linear,
    )
    .unwrap();
    let still = quat_anim::RotationTrack::new(
        vec![0.0],
        [quat_anim::Quat::IDENTITY],
        quat_anim::Interpolation::Slerp,
    )
    .unwrap();
    let swing = quat_anim::RotationTrack::new(
        times.clone(),
        times
            .iter()
            .map(|&t| {
                let a = (t / duration * std::f32::consts::TAU).sin() * 0.6;
                quat_anim::Quat::from_axis_angle(quat_anim::Vec3::X, a)
            })
            .collect::<Vec<_>>(),
        quat_anim::Interpolation::Slerp,
    )
    .unwrap();
    let mut clip = KeyframeClip::new()
        .with_track("hips", KeyframeTrack::new(still).with_translation(hips))
        .with_track("knee", KeyframeTrack::new(swing))
        .with_duration(duration);
    if let Some((left, right)) = markers {
        clip = clip
            .with_marker("left_foot_down", left)
            .with_marker("right_foot_down", right);
    }
    if speed > 0.0 {
        clip = clip.with_root_motion_from("hips").unwrap();
    }
    clip
}
