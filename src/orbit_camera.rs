//! A small orbit camera for the examples: drag with the left mouse button to orbit, wheel
//! to zoom; it follows a target entity.

use bevy::input::mouse::{AccumulatedMouseMotion, AccumulatedMouseScroll};
use bevy::prelude::*;

/// Orbits `focus` (plus the position of `follow`, if set) at `distance`.
#[derive(Component, Clone, Debug)]
pub struct OrbitCamera {
    /// Added to the followed entity's position (or the origin): where the camera looks.
    pub focus: Vec3,
    /// The entity to follow.
    pub follow: Option<Entity>,
    /// Radians about +Y.
    pub yaw: f32,
    /// Radians above the horizon.
    pub pitch: f32,
    /// Metres from the focus.
    pub distance: f32,
}

impl Default for OrbitCamera {
    fn default() -> Self {
        Self {
            focus: Vec3::new(0.0, 1.0, 0.0),
            follow: None,
            yaw: 0.5,
            pitch: 0.25,
            distance: 4.5,
        }
    }
}

impl OrbitCamera {
    /// The camera transform for the current angles around `centre`.
    #[must_use]
    pub fn transform(&self, centre: Vec3) -> Transform {
        let offset = Quat::from_euler(EulerRot::YXZ, self.yaw, -self.pitch, 0.0)
            * Vec3::new(0.0, 0.0, self.distance);
        Transform::from_translation(centre + offset).looking_at(centre, Vec3::Y)
    }
}

/// Adds the orbit camera's input and follow systems.
pub struct OrbitCameraPlugin;

impl Plugin for OrbitCameraPlugin {
    fn build(&self, app: &mut App) {
        app.add_systems(
            Update,
            orbit_input
                .run_if(not(bevy_egui::input::egui_wants_any_pointer_input))
                .run_if(not_dragging_a_gizmo),
        )
        .add_systems(
            PostUpdate,
            follow.before(bevy::transform::TransformSystems::Propagate),
        );
    }
}

/// The left button drags the keyframe editor's gizmo rather than the view while it holds one.
fn not_dragging_a_gizmo(editor: Option<Res<bevy_quat_anim::debug::editor::ClipEditor>>) -> bool {
    editor.is_none_or(|e| !e.is_dragging())
}

fn orbit_input(
    buttons: Res<ButtonInput<MouseButton>>,
    motion: Res<AccumulatedMouseMotion>,
    scroll: Res<AccumulatedMouseScroll>,
    mut cameras: Query<&mut OrbitCamera>,
) {
    for mut camera in &mut cameras {
        if buttons.pressed(MouseButton::Left) {
            camera.yaw -= motion.delta.x * 0.005;
            camera.pitch = (camera.pitch + motion.delta.y * 0.005).clamp(-0.2, 1.4);
        }
        camera.distance = (camera.distance * (1.0 - scroll.delta.y * 0.1)).clamp(1.0, 30.0);
    }
}

fn follow(
    mut cameras: Query<(&OrbitCamera, &mut Transform)>,
    targets: Query<&Transform, Without<OrbitCamera>>,
) {
    for (camera, mut transform) in &mut cameras {
        let base = camera
            .follow
            .and_then(|e| targets.get(e).ok())
            .map_or(Vec3::ZERO, |t| t.translation);
        *transform = camera.transform(base + camera.focus);
    }
}
