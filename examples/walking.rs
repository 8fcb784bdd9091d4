//! The thesis's digital actor, walking: a 19-joint skeleton driven by interpolated keyframes.
//!
//! ```text
//! cargo run --release --example walking                          # a window, with the panel
//! cargo run --release --example walking -- --headless --frames 120
//! cargo run --release --example walking -- --headless --frames 600 --terrain
//! cargo run --release --example walking -- --screenshot docs/walking.png --frames 40
//! ```
//!
//! `--headless` runs the same scene and clips without rendering at a fixed 1/60 s step and
//! prints one line per frame: `t=<clock time> root=(x, y, z) left_foot=(x, y, z)
//! right_foot=(x, y, z)` (metres; the feet are the ankle joints); with `--terrain` the actor
//! walks across uneven ground (`terrain`: a slope, steps of 10 and 15 cm) with its feet placed
//! on it, and each line ends ` left_ground=<h> right_ground=<h>`, the ground's height under
//! each ankle (the window does not show the terrain yet). `--screenshot` renders
//! `--frames` frames, saves a PNG and exits; under `xvfb-run` it uses software Vulkan.
//!
//! Controls: drag with the left mouse button to orbit, wheel to zoom; the panel plays,
//! pauses, steps, scrubs, changes speed, loop mode, clip (with crossfade) and interpolation,
//! toggles bone gizmos and keyframe ghosts, and plots a joint's angles.

use bevy::prelude::*;
use bevy_quat_anim::panel::AnimationPanel;
use bevy_quat_anim_workspace::cli::{self, Mode};
use bevy_quat_anim_workspace::orbit_camera::OrbitCamera;
use bevy_quat_anim_workspace::screenshot::ScreenshotPlugin;
use bevy_quat_anim_workspace::stage::{example_app, spawn_stage};
use bevy_quat_anim_workspace::walking::{Actor, ActorAssets, ActorPlugin, Ground, run_headless};

fn main() -> AppExit {
    let (mode, terrain) = match cli::from_env() {
        Ok(parsed) => (parsed.mode, parsed.terrain),
        Err(exit) => return exit,
    };
    if let Mode::Headless { frames } = mode {
        let ground = if terrain {
            Ground::Terrain {
                foot_placement: true,
            }
        } else {
            Ground::Flat
        };
        return match run_headless(frames, ground) {
            Ok(records) => {
                for record in records {
                    println!("{record}");
                }
                AppExit::Success
            }
            Err(message) => {
                eprintln!("{message}");
                AppExit::error()
            }
        };
    }
    let mut app = example_app("bevy_quat_anim: the walking actor");
    app.add_plugins(ActorPlugin { render: true })
        .add_systems(Startup, setup_scene)
        .add_systems(Update, (offer_clips, keep_on_the_ground));
    if let Mode::Screenshot { path, frames } = mode {
        app.add_plugins(ScreenshotPlugin { path, frames });
    }
    app.run()
}

fn setup_scene(
    mut commands: Commands,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<StandardMaterial>>,
) {
    commands.spawn((
        Camera3d::default(),
        OrbitCamera {
            yaw: 0.45,
            pitch: 0.12,
            distance: 3.4,
            ..default()
        },
        Transform::default(),
    ));
    // A checkerboard along the walk.
    spawn_stage(&mut commands, &mut meshes, &mut materials, -12..52, -6..6);
}

/// Once the actor exists: the camera follows it and the panel offers its clips.
fn offer_clips(
    assets: Option<Res<ActorAssets>>,
    mut panel: ResMut<AnimationPanel>,
    actors: Query<Entity, Added<Actor>>,
    mut cameras: Query<&mut OrbitCamera>,
) {
    let Some(assets) = assets else { return };
    for actor in &actors {
        panel.target = Some(actor);
        panel.clips = vec![
            ("walk".into(), assets.walk.clone()),
            ("idle".into(), assets.idle.clone()),
        ];
        panel.plot_joint = "l_thigh".into();
        for mut camera in &mut cameras {
            camera.follow = Some(actor);
        }
    }
}

/// The checkerboard is 64 m long: a walker who reaches its end starts again at the other.
fn keep_on_the_ground(mut actors: Query<&mut Transform, With<Actor>>) {
    for mut transform in &mut actors {
        if transform.translation.x > 46.0 {
            transform.translation.x -= 56.0;
        }
    }
}
