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
//! each ankle. `--screenshot` renders
//! `--frames` frames, saves a PNG and exits; under `xvfb-run` it uses software Vulkan.
//!
//! The window's walk crosses uneven ground (`terrain`: a slope, steps of 10 and 15 cm) with
//! the feet placed on it (`ik::FootPlacement`; the "Ground" window turns it off to compare)
//! and the head looking at a yellow ball (`ik::LookAt`) that the arrow keys move about.
//!
//! Controls: drag with the left mouse button to orbit, wheel to zoom; arrows move the ball;
//! the panel plays, pauses, steps, scrubs, changes speed, loop mode, clip (with crossfade) and
//! interpolation, toggles bone gizmos and keyframe ghosts, and plots a joint's angles.

use bevy::prelude::*;
use bevy_egui::{EguiContexts, EguiPrimaryContextPass, egui};
use bevy_quat_anim::ik::{FootPlacement, IkTarget, LookAt, LookAtJoint};
use bevy_quat_anim::panel::AnimationPanel;
use bevy_quat_anim_workspace::cli::{self, Mode};
use bevy_quat_anim_workspace::orbit_camera::OrbitCamera;
use bevy_quat_anim_workspace::screenshot::ScreenshotPlugin;
use bevy_quat_anim_workspace::stage::{example_app, spawn_stage};
use bevy_quat_anim_workspace::terrain;
use bevy_quat_anim_workspace::walking::{
    Actor, ActorAssets, ActorPlugin, Ground, GroundPlugin, run_headless,
};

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
    app.add_plugins((
        ActorPlugin { render: true },
        GroundPlugin(Ground::Terrain {
            foot_placement: true,
        }),
    ))
    .add_systems(Startup, setup_scene)
    .add_systems(Update, (offer_clips, keep_on_the_ground, move_the_ball))
    .add_systems(EguiPrimaryContextPass, ground_window);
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
    // A checkerboard along the walk, the terrain on it.
    spawn_stage(&mut commands, &mut meshes, &mut materials, -12..52, -6..6);
    commands.spawn((
        Mesh3d(meshes.add(terrain::mesh(0.5, 9.5, 0.6))),
        MeshMaterial3d(materials.add(StandardMaterial {
            base_color: Color::srgb(0.55, 0.62, 0.5),
            perceptual_roughness: 0.9,
            double_sided: true,
            cull_mode: None,
            ..default()
        })),
        // A hair above the checkerboard where the two meet, so they do not flicker.
        Transform::from_xyz(0.0, 0.002, 0.0),
    ));
    commands.spawn((
        Ball,
        Mesh3d(meshes.add(Sphere::new(0.06))),
        MeshMaterial3d(materials.add(Color::srgb(0.95, 0.8, 0.1))),
        Transform::from_xyz(1.2, 1.3, 0.5),
    ));
}

/// What the head looks at.
#[derive(Component)]
struct Ball;

/// The ball, never the actor (both have a `Transform` the same system reads).
type TheBall = (With<Ball>, Without<Actor>);

/// The ball keeps 1.2 m ahead of the actor; the arrows move it left, right, up and down. Once
/// the actor and the ball exist, the actor's head looks at it.
fn move_the_ball(
    mut commands: Commands,
    keys: Res<ButtonInput<KeyCode>>,
    time: Res<Time>,
    mut ball: Query<(Entity, &mut Transform), TheBall>,
    actors: Query<(Entity, &Transform, Has<LookAt>), With<Actor>>,
) {
    let (Ok((ball_entity, mut ball)), Ok((actor, at, looking))) =
        (ball.single_mut(), actors.single())
    else {
        return;
    };
    let step = time.delta_secs();
    let axis = |minus, plus| f32::from(keys.pressed(plus)) - f32::from(keys.pressed(minus));
    ball.translation.z += axis(KeyCode::ArrowLeft, KeyCode::ArrowRight) * step;
    ball.translation.y =
        (ball.translation.y + axis(KeyCode::ArrowDown, KeyCode::ArrowUp) * step).clamp(0.2, 3.0);
    ball.translation.x = at.translation.x + 1.2;
    if !looking {
        let joint = |name: &str, weight| LookAtJoint {
            name: name.into(),
            forward: Vec3::X,
            up: Vec3::Y,
            weight,
        };
        commands.entity(actor).insert(LookAt {
            joints: vec![joint("spine", 0.2), joint("neck", 0.4), joint("head", 1.0)],
            target: IkTarget::Entity(ball_entity),
            up: Vec3::Y,
            limit: 70f32.to_radians(),
            weight: 1.0,
        });
    }
}

/// The "Ground" window: foot placement on or off.
fn ground_window(mut contexts: EguiContexts, mut feet: Query<&mut FootPlacement>) -> Result {
    let ctx = contexts.ctx_mut()?;
    egui::Window::new("Ground")
        .default_pos((1040.0, 8.0))
        .show(ctx, |ui| {
            for mut placement in &mut feet {
                ui.checkbox(&mut placement.enabled, "foot placement");
            }
        });
    Ok(())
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
