//! A real glTF character through this plugin instead of `bevy_animation`: the Khronos Fox's
//! Walk, Run and Survey, imported as `KeyframeClip`s, crossfaded from the panel.
//!
//! ```text
//! cargo run --release --example fox [-- FILE.glb]
//! cargo run --release --example fox -- --screenshot docs/fox.png --frames 40
//! ```
//!
//! The Fox is third-party data, read where it lies: by default `../shared/data/models/Fox.glb`
//! beside the workspace, or under the folder in `QUAT_ANIM_DATA` (see `data::FOX`); Bevy's own
//! repository ships it as `assets/models/animated/Fox.glb`.
//!
//! Fox: low-poly model by PixelMannen (CC0), rigging and animation by @tomkranis (CC BY 4.0),
//! glTF conversion by @AsoboStudio and @scurest.

use bevy::asset::AssetPath;
use bevy::prelude::*;
use bevy::world_serialization::{WorldAssetRoot, WorldInstanceReady};
use bevy_quat_anim::gltf::clips_from_gltf;
use bevy_quat_anim::panel::AnimationPanel;
use bevy_quat_anim::prelude::*;
use bevy_quat_anim_workspace::cli;
use bevy_quat_anim_workspace::data::FOX;
use bevy_quat_anim_workspace::orbit_camera::OrbitCamera;
use bevy_quat_anim_workspace::screenshot::run_rendering;
use bevy_quat_anim_workspace::stage::{DATA_SOURCE, example_app_with_data, spawn_stage};
use std::path::Path;

/// The fox: its file as the asset server reads it, and its clips by animation name.
#[derive(Resource)]
struct Fox {
    asset: AssetPath<'static>,
    clips: Vec<(String, KeyframeClip)>,
}

fn main() -> AppExit {
    let parsed = match cli::from_env() {
        Ok(parsed) => parsed,
        Err(exit) => return exit,
    };
    let path = match FOX.locate(parsed.free.first().map(String::as_str)) {
        Ok(path) => path,
        Err(missing) => return missing.exit(),
    };
    let clips = match std::fs::read(&path)
        .map_err(|e| e.to_string())
        .and_then(|bytes| clips_from_gltf(&bytes).map_err(|e| e.to_string()))
    {
        Ok(clips) => clips,
        Err(message) => {
            eprintln!("{}: {message}", path.display());
            return AppExit::error();
        }
    };
    let (folder, file) = (
        path.parent().unwrap_or(Path::new(".")),
        path.file_name().unwrap_or_default(),
    );
    let asset = AssetPath::from(file.to_string_lossy().into_owned()).with_source(DATA_SOURCE);
    let mut app = example_app_with_data("bevy_quat_anim: the Fox", folder);
    app.insert_resource(Fox { asset, clips })
        .add_systems(Startup, setup);
    run_rendering(app, parsed.mode)
}

fn setup(
    mut commands: Commands,
    server: Res<AssetServer>,
    fox: Res<Fox>,
    mut clips: ResMut<Assets<KeyframeClip>>,
    mut panel: ResMut<AnimationPanel>,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<StandardMaterial>>,
) {
    let handles: Vec<(String, Handle<KeyframeClip>)> = fox
        .clips
        .iter()
        .map(|(name, clip)| (name.clone(), clips.add(clip.clone())))
        .collect();
    let walk = handles.iter().position(|(n, _)| n == "Walk").unwrap_or(0);
    panel.set_playing(walk);
    panel.plot_joint = "b_LeftLeg01_015".into();
    let scene = WorldAssetRoot(server.load(GltfAssetLabel::Scene(0).from_asset(fox.asset.clone())));
    let fox_root = commands
        .spawn((
            scene,
            PlayClip::new(handles[walk].1.clone()),
            Transform::from_scale(Vec3::splat(0.02)),
        ))
        .observe(make_joints_when_ready)
        .id();
    panel.target = Some(fox_root);
    panel.clips = handles;
    commands.spawn((
        Camera3d::default(),
        OrbitCamera {
            focus: Vec3::new(0.0, 0.7, 0.0),
            yaw: 0.7,
            pitch: 0.2,
            distance: 6.5,
            ..default()
        },
        Transform::default(),
    ));
    spawn_stage(&mut commands, &mut meshes, &mut materials, -6..6, -6..6);
}

/// The scene is spawned: every node a clip animates becomes a [`Joint`] of the fox's skeleton.
fn make_joints_when_ready(
    ready: On<WorldInstanceReady>,
    mut commands: Commands,
    children: Query<&Children>,
    names: Query<&Name>,
    fox: Res<Fox>,
) {
    for entity in children.iter_descendants(ready.entity) {
        let Ok(name) = names.get(entity) else {
            continue;
        };
        if fox
            .clips
            .iter()
            .any(|(_, clip)| clip.track(name.as_str()).is_some())
        {
            commands.entity(entity).insert(Joint::new(name.as_str()));
        }
    }
}
