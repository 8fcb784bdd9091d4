//! Real glTF characters through this plugin instead of `bevy_animation`: the Khronos Fox
//! (Walk, Run and Survey) and CesiumMan (its walk), each a scene spawned by Bevy's glTF
//! loader and animated by one `GltfAnimated` component on its root; the panel switches
//! between them and crossfades the Fox's clips. Behind them the Khronos AnimatedMorphCube
//! plays its morph-target weights (its `Square` animation) through the same component.
//!
//! ```text
//! cargo run --release --example fox [-- FILE.glb]
//! cargo run --release --example fox -- --screenshot docs/fox.png --frames 40
//! ```
//!
//! The models are third-party data, read where they lie: by default
//! `../shared/data/models/Fox.glb`, `CesiumMan.glb` and `AnimatedMorphCube.glb` beside the
//! workspace, or under the folder in `QUAT_ANIM_DATA` (see `data::FOX`, `data::CESIUM_MAN`,
//! `data::ANIMATED_MORPH_CUBE`); Bevy's own repository ships the Fox as
//! `assets/models/animated/Fox.glb`. Without the other two the Fox plays alone.
//!
//! Fox: low-poly model by PixelMannen (CC0), rigging and animation by @tomkranis (CC BY 4.0),
//! glTF conversion by @AsoboStudio and @scurest. CesiumMan: © Cesium, CC BY 4.0.
//! AnimatedMorphCube: Microsoft, CC0 1.0.

use bevy::asset::AssetPath;
use bevy::prelude::*;
use bevy::world_serialization::WorldAssetRoot;
use bevy_quat_anim::debug::panel::{AnimationPanel, PanelCharacter};
use bevy_quat_anim::import::gltf::{GltfAnimated, GltfClips};
use bevy_quat_anim_workspace::cli;
use bevy_quat_anim_workspace::data::{ANIMATED_MORPH_CUBE, CESIUM_MAN, FOX};
use bevy_quat_anim_workspace::orbit_camera::OrbitCamera;
use bevy_quat_anim_workspace::screenshot::run_rendering;
use bevy_quat_anim_workspace::stage::{example_app_with_sources, folder_and_file, spawn_stage};

/// A character of the example: its file as the asset server reads it, where it stands, its
/// scale, the clip it starts with and the joint the panel plots (`None`: not in the panel,
/// as the morph cube, which has no joints).
struct Character {
    name: &'static str,
    asset: AssetPath<'static>,
    at: Vec3,
    scale: f32,
    clip: &'static str,
    plot_joint: Option<&'static str>,
}

/// The characters to spawn.
#[derive(Resource)]
struct Characters(Vec<Character>);

/// A spawned character's root and what the panel offers for it, once its clips load.
#[derive(Component)]
struct Offered {
    name: &'static str,
    plot_joint: &'static str,
    done: bool,
}

fn main() -> AppExit {
    let parsed = match cli::from_env() {
        Ok(parsed) => parsed,
        Err(exit) => return exit,
    };
    let fox = match FOX.locate(parsed.free.first().map(String::as_str)) {
        Ok(path) => folder_and_file(&path),
        Err(missing) => return missing.exit(),
    };
    let cesium = match CESIUM_MAN.locate(None) {
        Ok(path) => Some(folder_and_file(&path)),
        Err(missing) => {
            eprintln!("{missing}; the Fox plays alone");
            None
        }
    };
    let mut morph = None;
    let mut sources = vec![("fox", fox.0.as_path())];
    let mut characters = vec![Character {
        name: "Fox",
        asset: AssetPath::from(fox.1.clone()).with_source("fox"),
        at: Vec3::new(-1.0, 0.0, 0.0),
        scale: 0.02,
        clip: "Walk",
        plot_joint: Some("b_LeftLeg01_015"),
    }];
    if let Some((folder, file)) = &cesium {
        sources.push(("cesium", folder.as_path()));
        characters.push(Character {
            name: "CesiumMan",
            asset: AssetPath::from(file.clone()).with_source("cesium"),
            at: Vec3::new(1.0, 0.0, 0.0),
            scale: 1.0,
            clip: "Animation0",
            plot_joint: Some("leg_joint_L_2"),
        });
    }
    match ANIMATED_MORPH_CUBE.locate(None) {
        Ok(path) => {
            let (folder, file) = folder_and_file(&path);
            morph = Some((folder, file));
        }
        Err(missing) => eprintln!("{missing}; no morph cube"),
    }
    if let Some((folder, file)) = &morph {
        sources.push(("morph", folder.as_path()));
        characters.push(Character {
            name: "AnimatedMorphCube",
            asset: AssetPath::from(file.clone()).with_source("morph"),
            at: Vec3::new(2.3, 0.45, -0.4),
            // The file's node is scaled 100x over a 2 cm cube: 0.7 m a side here.
            scale: 0.35,
            clip: "Square",
            plot_joint: None,
        });
    }
    let mut app = example_app_with_sources("bevy_quat_anim: glTF characters", &sources);
    app.insert_resource(Characters(characters))
        .add_systems(Startup, setup)
        .add_systems(Update, offer_in_panel);
    run_rendering(app, parsed.mode)
}

fn setup(
    mut commands: Commands,
    server: Res<AssetServer>,
    characters: Res<Characters>,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<StandardMaterial>>,
) {
    for character in &characters.0 {
        let scene = GltfAssetLabel::Scene(0).from_asset(character.asset.clone());
        let clips: Handle<GltfClips> = server.load(character.asset.clone());
        let mut spawned = commands.spawn((
            WorldAssetRoot(server.load(scene)),
            GltfAnimated::new(clips, character.clip),
            Transform::from_translation(character.at).with_scale(Vec3::splat(character.scale)),
        ));
        if let Some(plot_joint) = character.plot_joint {
            spawned.insert(Offered {
                name: character.name,
                plot_joint,
                done: false,
            });
        }
    }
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

/// Puts each character in the panel's menu once its clips have loaded; the first one in is
/// the one the panel drives.
fn offer_in_panel(
    mut offered: Query<(Entity, &GltfAnimated, &mut Offered)>,
    files: Res<Assets<GltfClips>>,
    mut panel: ResMut<AnimationPanel>,
) {
    for (root, animated, mut offer) in &mut offered {
        let Some(file) = files.get(&animated.clips).filter(|_| !offer.done) else {
            continue;
        };
        offer.done = true;
        let character = PanelCharacter {
            name: offer.name.to_owned(),
            root,
            clips: file.clips.clone(),
            plot_joint: offer.plot_joint.to_owned(),
        };
        if panel.target.is_none() {
            panel.drive(&character, file.get(&animated.clip));
        }
        panel.characters.push(character);
    }
}
