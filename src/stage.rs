//! The stage the examples share: sky, a shadowing sun, ambient light and a checkerboard.

use crate::orbit_camera::OrbitCameraPlugin;
use crate::walking::ASSETS;
use bevy::asset::io::AssetSourceBuilder;
use bevy::prelude::*;
use bevy_egui::EguiPlugin;
use bevy_quat_anim::QuatAnimPlugin;
use bevy_quat_anim::debug::panel::AnimationPanelPlugin;
use std::ops::Range;
use std::path::Path;

/// The sky colour behind every example.
pub const SKY: Color = Color::srgb(0.62, 0.74, 0.86);

/// The windowed app every example starts from: Bevy's default plugins reading the project's
/// assets, a 1280x720 window titled `title`, egui, this plugin with its panel, the orbit
/// camera's input, and the sky.
pub fn example_app(title: impl Into<String>) -> App {
    with_example_plugins(App::new(), title)
}

/// The folder and file name of `path`, for an asset source at the folder
/// ([`example_app_with_sources`]).
#[must_use]
pub fn folder_and_file(path: &Path) -> (std::path::PathBuf, String) {
    let folder = path.parent().unwrap_or(Path::new(".")).to_owned();
    let file = path
        .file_name()
        .unwrap_or_default()
        .to_string_lossy()
        .into_owned();
    (folder, file)
}

/// [`example_app`] that also reads assets from each `(source, folder)`, as
/// `<source>://<file name>` (`fox://Fox.glb`): third-party files found by [`crate::data`],
/// each loaded where it lies, outside the project's assets.
pub fn example_app_with_sources(
    title: impl Into<String>,
    sources: &[(&'static str, &Path)],
) -> App {
    let mut app = App::new();
    for &(source, folder) in sources {
        // Relative folders would be read against Bevy's asset root, not the working directory.
        let folder = std::path::absolute(folder).unwrap_or_else(|_| folder.to_owned());
        app.register_asset_source(
            source,
            AssetSourceBuilder::platform_default(&folder.to_string_lossy(), None),
        );
    }
    with_example_plugins(app, title)
}

fn with_example_plugins(mut app: App, title: impl Into<String>) -> App {
    app.add_plugins((
        DefaultPlugins
            .set(AssetPlugin {
                file_path: ASSETS.to_owned(),
                ..default()
            })
            .set(WindowPlugin {
                primary_window: Some(Window {
                    title: title.into(),
                    resolution: (1280, 720).into(),
                    ..default()
                }),
                ..default()
            }),
        EguiPlugin::default(),
        QuatAnimPlugin,
        AnimationPanelPlugin,
        OrbitCameraPlugin,
    ))
    .insert_resource(ClearColor(SKY));
    app
}

/// Spawns the sun (with shadows) and ambient light, and a checkerboard of 1 m squares over
/// `x` × `z` (in squares), so motion reads against the ground.
pub fn spawn_stage(
    commands: &mut Commands,
    meshes: &mut Assets<Mesh>,
    materials: &mut Assets<StandardMaterial>,
    x: Range<i32>,
    z: Range<i32>,
) {
    commands.spawn((
        DirectionalLight {
            illuminance: 9_000.0,
            shadow_maps_enabled: true,
            ..default()
        },
        Transform::from_xyz(4.0, 8.0, 6.0).looking_at(Vec3::ZERO, Vec3::Y),
    ));
    commands.insert_resource(GlobalAmbientLight {
        brightness: 450.0,
        ..default()
    });
    let tile = meshes.add(Plane3d::default().mesh().size(1.0, 1.0));
    let ground = |materials: &mut Assets<StandardMaterial>, (r, g, b)| {
        materials.add(StandardMaterial {
            base_color: Color::srgb(r, g, b),
            perceptual_roughness: 0.95,
            ..default()
        })
    };
    let light = ground(materials, (0.82, 0.82, 0.78));
    let dark = ground(materials, (0.45, 0.47, 0.45));
    for i in x {
        for k in z.clone() {
            let material = if (i + k).rem_euclid(2) == 0 {
                light.clone()
            } else {
                dark.clone()
            };
            commands.spawn((
                Mesh3d(tile.clone()),
                MeshMaterial3d(material),
                Transform::from_xyz(i as f32 + 0.5, 0.0, k as f32 + 0.5),
            ));
        }
    }
}
