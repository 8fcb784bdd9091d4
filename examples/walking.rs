//! The thesis's digital actor, walking: a 19-joint skeleton driven by interpolated keyframes.
//!
//! ```text
//! cargo run --release --example walking                          # a window, with the panel
//! cargo run --release --example walking -- --headless --frames 120
//! cargo run --release --example walking -- --headless --frames 600 --terrain
//! cargo run --release --example walking -- --headless --frames 300 --speed 2.5
//! cargo run --release --example walking -- --headless --frames 600 --speed-ramp 0.3:3
//! cargo run --release --example walking -- --headless --frames 480 --speed 1 --turn 45
//! cargo run --release --example walking -- --headless --frames 420 --script "0:speed=1;2:jump;3.5:wave;5:speed=2.5;7:speed=0"
//! cargo run --release --example walking -- --screenshot docs/walking.png --frames 40
//! ```
//!
//! `--headless` runs the same scene and clips without rendering at a fixed 1/60 s step and
//! prints one line per frame: `t=<clock time> root=(x, y, z) left_foot=(x, y, z)
//! right_foot=(x, y, z)` (metres; the feet are the ankle joints), ending ` state=<name>`, the
//! machine's state; with `--terrain` the actor
//! walks across uneven ground (`terrain`: a slope, steps of 10 and 15 cm) with its feet placed
//! on it, and each line ends ` left_ground=<h> right_ground=<h>`, the ground's height under
//! each ankle. `--speed S` walks (or runs) at S m/s, `--speed-ramp A:B` ramps the speed from A
//! to B over the frames, `--turn D` turns at D degrees per second (left positive), `--script
//! "<seconds>:<name>[=<value>];…"` sets `speed`, `turn` or a parameter of the actor's state
//! machine at those times (`jump` jumps, `wave` waves; the window and `--screenshot` play it
//! too), `--jsonl` prints one JSON object per frame instead,
//! `{"t":…,"state":"…","root":[x,y,z],"joints":{"<name>":[x,y,z],…}}` (every joint's world
//! position); the line stays the same, `t` being the time in the walk's cycle. `--screenshot` renders
//! `--frames` frames, saves a PNG and exits; under `xvfb-run` it uses software Vulkan.
//!
//! The window's walk crosses uneven ground (`terrain`: a slope, steps of 10 and 15 cm) with
//! the feet placed on it (`ik::FootPlacement`; the "Ground" window turns it off to compare)
//! and the head looking at a yellow ball (`ik::LookAt`) that the arrow keys move about.
//!
//! Space jumps (the machine's `jump` state: crouch, take-off, flight, landing), E waves the
//! right hand once, over whatever the legs do (a one-shot). The actor is
//! steered: W and S speed it up and slow it down (0 to 3 m/s: idle, walk, run,
//! by its state machine `assets/states/actor.states.ron`, whose locomotion is the blend space
//! `assets/clips/locomotion.blend.ron`, root motion moving it), A and D turn it (about the
//! planted foot); the camera follows. The panel shows the machine: its state, its
//! parameters, its clips' weights and its graph.
//!
//! Controls: drag with the left mouse button to orbit, wheel to zoom; arrows move the ball;
//! the panel plays, pauses, steps, scrubs, changes speed, loop mode, clip (with crossfade) and
//! interpolation, toggles bone gizmos and keyframe ghosts, and plots a joint's angles.

use bevy::prelude::*;
use bevy_egui::{EguiContexts, EguiPrimaryContextPass, egui};
use bevy_quat_anim::PlayStateMachine;
use bevy_quat_anim::debug::panel::AnimationPanel;
use bevy_quat_anim::ik::{FootPlacement, IkTarget, LookAt, LookAtJoint};
use bevy_quat_anim_workspace::cli::{self, Mode};
use bevy_quat_anim_workspace::editing::{self, EditingPlugin};
use bevy_quat_anim_workspace::orbit_camera::OrbitCamera;
use bevy_quat_anim_workspace::props::PropsPlugin;
use bevy_quat_anim_workspace::screenshot::ScreenshotPlugin;
use bevy_quat_anim_workspace::stage::{example_app, spawn_stage};
use bevy_quat_anim_workspace::terrain;
use bevy_quat_anim_workspace::walking::{
    Actor, ActorAssets, ActorPlugin, Ground, GroundPlugin, Plan, ScriptPlugin, Steering,
    SteeringPlugin, Transitions, WaveClip, jump, run_headless_scripted, wave,
};

// The modes, one arm each: headless, screenshot and window share the parsed line.
fn main() -> AppExit {
    let (mode, terrain, plan, script, jsonl, edit) = match cli::from_env() {
        Ok(cli::Args {
            edit: Some(clip),
            edit_script: Some(commands),
            save,
            mode: Mode::Window | Mode::Headless { .. },
            ..
        }) => {
            return match editing::run_edit_script(&clip, &commands, save.as_deref()) {
                Ok(()) => AppExit::Success,
                Err(message) => {
                    eprintln!("{message}");
                    AppExit::error()
                }
            };
        }
        Ok(parsed) => {
            let plan = Plan {
                speed: parsed.speed.unwrap_or(Plan::default().speed),
                turn_degrees: parsed.turn.unwrap_or(0.0),
                transition: parsed.transition,
            };
            let script = parsed.script.unwrap_or_default();
            let edit = parsed.edit.map(|clip| (clip, parsed.edit_script));
            (
                parsed.mode,
                parsed.terrain,
                plan,
                script,
                parsed.jsonl,
                edit,
            )
        }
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
        return match run_headless_scripted(frames, ground, plan, &script) {
            Ok(records) => {
                for record in records {
                    if jsonl {
                        println!("{}", record.jsonl(""));
                    } else {
                        println!("{record}");
                    }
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
        PropsPlugin,
        SteeringPlugin,
        EditingPlugin(edit),
        GroundPlugin(Ground::Terrain {
            foot_placement: true,
        }),
    ))
    .insert_resource(Transitions(plan.transition))
    .add_systems(Startup, setup_scene)
    .add_systems(
        Update,
        (
            offer_clips,
            keep_on_the_ground,
            (move_the_ball, steer_by_keys).run_if(editing::not_editing),
        ),
    )
    .add_systems(
        EguiPrimaryContextPass,
        (ground_window, steering_window).run_if(editing::not_editing),
    );
    // `--speed` (or the start of `--speed-ramp`) and `--turn` set the window's steering too.
    let start = plan.at(0, 2);
    app.add_systems(
        Update,
        move |mut actors: Query<&mut Steering, Added<Steering>>| {
            for mut steering in &mut actors {
                *steering = start;
            }
        },
    );
    if let Mode::Screenshot { path, frames } = mode {
        app.add_plugins(ScreenshotPlugin { path, frames });
    }
    // A `--script` plays in the window too (a screenshot of a jump: `--script "0:jump"`).
    app.add_plugins(ScriptPlugin(script));
    app.run()
}

fn setup_scene(
    mut commands: Commands,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<StandardMaterial>>,
) {
    commands.spawn((
        Camera3d::default(),
        // The whole actor in view, a jump's height above its head to spare, between the
        // panel on the left and the windows on the right.
        OrbitCamera {
            focus: Vec3::new(0.0, 0.95, 0.0),
            yaw: 0.45,
            pitch: 0.12,
            distance: 3.9,
            ..default()
        },
        Transform::default(),
    ));
    // A checkerboard along the walk, the terrain on it.
    spawn_stage(&mut commands, &mut meshes, &mut materials, -32..32, -32..32);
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
        Ball { side: 0.5 },
        Mesh3d(meshes.add(Sphere::new(0.06))),
        MeshMaterial3d(materials.add(Color::srgb(0.95, 0.8, 0.1))),
        Transform::from_xyz(1.2, 1.3, 0.5),
    ));
}

/// What the head looks at.
#[derive(Component)]
struct Ball {
    /// Metres to the actor's right of straight ahead.
    side: f32,
}

/// The ball, never the actor (both have a `Transform` the same system reads).
type TheBall = (With<Ball>, Without<Actor>);

/// The ball keeps 1.2 m ahead of the actor (along its heading); the arrows move it left,
/// right, up and down. Once the actor and the ball exist, the actor's head looks at it.
fn move_the_ball(
    mut commands: Commands,
    keys: Res<ButtonInput<KeyCode>>,
    time: Res<Time>,
    mut ball: Query<(Entity, &mut Ball, &mut Transform), TheBall>,
    actors: Query<(Entity, &Transform, Has<LookAt>), With<Actor>>,
) {
    let (Ok((ball_entity, mut place, mut ball)), Ok((actor, at, looking))) =
        (ball.single_mut(), actors.single())
    else {
        return;
    };
    let step = time.delta_secs();
    let axis = |minus, plus| f32::from(keys.pressed(plus)) - f32::from(keys.pressed(minus));
    place.side += axis(KeyCode::ArrowLeft, KeyCode::ArrowRight) * step;
    let height =
        (ball.translation.y + axis(KeyCode::ArrowDown, KeyCode::ArrowUp) * step).clamp(0.2, 3.0);
    // Ahead of the actor whichever way it faces (its +X), `side` to its right (+Z).
    let ahead = at.translation + at.rotation * Vec3::new(1.2, 0.0, place.side);
    ball.translation = Vec3::new(ahead.x, height, ahead.z);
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

/// W and S speed the actor up and slow it down (1 m/s a second, 0 to 3), A and D turn it
/// left and right at 60°/s while held; Space jumps, E waves.
fn steer_by_keys(
    keys: Res<ButtonInput<KeyCode>>,
    time: Res<Time>,
    mut actors: Query<(&mut Steering, &mut PlayStateMachine, Option<&WaveClip>), With<Actor>>,
) {
    let axis = |minus, plus| f32::from(keys.pressed(plus)) - f32::from(keys.pressed(minus));
    let turning = [KeyCode::KeyA, KeyCode::KeyD];
    for (mut steering, mut machine, clip) in &mut actors {
        if let (true, Some(clip)) = (keys.just_pressed(KeyCode::KeyE), clip) {
            wave(&mut machine, clip);
        }
        if keys.just_pressed(KeyCode::Space) {
            jump(&mut machine);
        }
        let speed = (steering.speed + axis(KeyCode::KeyS, KeyCode::KeyW) * time.delta_secs())
            .clamp(0.0, 3.0);
        // The keys turn while held and stop the turn when let go; untouched, the turn (say
        // from `--turn`) stays.
        let turn = if keys.any_pressed(turning) || keys.any_just_released(turning) {
            axis(KeyCode::KeyD, KeyCode::KeyA) * 60f32.to_radians()
        } else {
            steering.turn
        };
        if (speed, turn) != (steering.speed, steering.turn) {
            steering.speed = speed;
            steering.turn = turn;
        }
    }
}

/// The "Steering" window: the speed and turn asked, and the keys.
fn steering_window(
    mut contexts: EguiContexts,
    mut actors: Query<&mut Steering, With<Actor>>,
) -> Result {
    let ctx = contexts.ctx_mut()?;
    // Both windows keep to the top right corner, clear of the actor the camera frames.
    egui::Window::new("Steering")
        .pivot(egui::Align2::RIGHT_TOP)
        .default_pos((1272.0, 80.0))
        .show(ctx, |ui| {
            for mut steering in &mut actors {
                let mut speed = steering.speed;
                if ui
                    .add(egui::Slider::new(&mut speed, 0.0..=3.0).text("speed (m/s)"))
                    .changed()
                {
                    steering.speed = speed;
                }
                ui.label(format!("turning {:+.0}°/s", steering.turn.to_degrees()));
                ui.label("W / S: faster, slower; A / D: turn left, right; Space: jump; E: wave");
            }
        });
    Ok(())
}

/// The "Ground" window: foot placement on or off.
fn ground_window(mut contexts: EguiContexts, mut feet: Query<&mut FootPlacement>) -> Result {
    let ctx = contexts.ctx_mut()?;
    egui::Window::new("Ground")
        .pivot(egui::Align2::RIGHT_TOP)
        .default_pos((1272.0, 8.0))
        .show(ctx, |ui| {
            for mut placement in &mut feet {
                ui.checkbox(&mut placement.enabled, "foot placement");
            }
        });
    Ok(())
}

/// Once the actor exists: the camera follows it and the panel offers its clips (as the
/// base under the locomotion).
fn offer_clips(
    assets: Option<Res<ActorAssets>>,
    mut panel: ResMut<AnimationPanel>,
    actors: Query<Entity, Added<Actor>>,
    mut cameras: Query<&mut OrbitCamera>,
) {
    let Some(assets) = assets else { return };
    for actor in &actors {
        panel.target = Some(actor);
        // The base clip, under the locomotion's blend space (which the panel shows below it).
        panel.clips = vec![
            ("idle".into(), assets.idle.clone()),
            ("walk".into(), assets.walk.clone()),
            ("run".into(), assets.run.clone()),
        ];
        panel.set_playing(0);
        panel.plot_joint = "l_thigh".into();
        for mut camera in &mut cameras {
            camera.follow = Some(actor);
        }
    }
}

/// The checkerboard is 64 m square: a walker who reaches an edge comes back in at the other.
fn keep_on_the_ground(mut actors: Query<&mut Transform, With<Actor>>) {
    for mut transform in &mut actors {
        let at = transform.translation;
        let wrapped = |v: f32| {
            if v.abs() > 28.0 {
                v - 56.0 * v.signum()
            } else {
                v
            }
        };
        if wrapped(at.x) != at.x || wrapped(at.z) != at.z {
            transform.translation.x = wrapped(at.x);
            transform.translation.z = wrapped(at.z);
        }
    }
}
