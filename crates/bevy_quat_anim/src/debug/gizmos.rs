//! Bone gizmos (feature `gizmos`): a line from each joint to its parent joint, and the
//! joint's axes.

use crate::skeleton::Joint;
use bevy::prelude::*;
use bevy::transform::TransformSystems;

/// Whether and how the bone gizmos are drawn.
#[derive(Resource, Clone, Debug, PartialEq, Reflect)]
#[reflect(Resource, Debug, Clone)]
pub struct BoneGizmos {
    /// Draw them at all.
    pub enabled: bool,
    /// The length of each joint's x/y/z axis lines, metres (0 hides them).
    pub axis_length: f32,
    /// The colour of the bone lines.
    pub bone_color: Color,
}

impl Default for BoneGizmos {
    fn default() -> Self {
        Self {
            enabled: true,
            axis_length: 0.06,
            bone_color: Color::srgb(1.0, 0.85, 0.2),
        }
    }
}

fn draw_bones(
    settings: Res<BoneGizmos>,
    mut gizmos: Gizmos,
    joints: Query<(&GlobalTransform, Option<&ChildOf>), With<Joint>>,
    parents: Query<&GlobalTransform, With<Joint>>,
) {
    if !settings.enabled {
        return;
    }
    for (global, parent) in &joints {
        if let Some(parent_global) = parent.and_then(|p| parents.get(p.parent()).ok()) {
            gizmos.line(
                parent_global.translation(),
                global.translation(),
                settings.bone_color,
            );
        }
        if settings.axis_length > 0.0 {
            gizmos.axes(*global, settings.axis_length);
        }
    }
}

/// Adds the gizmo settings and the system that draws them.
pub(crate) fn build(app: &mut App) {
    app.init_resource::<BoneGizmos>()
        .register_type::<BoneGizmos>()
        // Headless apps (no GizmoPlugin) simply draw nothing.
        .add_systems(
            PostUpdate,
            draw_bones
                .after(TransformSystems::Propagate)
                .run_if(resource_exists::<bevy::gizmos::config::GizmoConfigStore>),
        );
}
