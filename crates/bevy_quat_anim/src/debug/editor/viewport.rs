//! The editor in the 3D view: a click picks the bone under the cursor; the selected joint
//! gets a rotation gizmo (a ring per axis, its own or the model's) and, where it can move,
//! a translation gizmo (an arrow per axis); dragging either poses the joint as the
//! `rotate` and `translate` commands do, one undo step a drag. Pinned feet and the ghost
//! poses at the neighbouring keys are drawn here too.

use super::command::{EditCommand, Space};
use super::session::EditSession;
use super::state::{ClipEditor, GizmoDrag, GizmoHandle};
use crate::debug::panel::{Ghost, GhostNode};
use bevy::gizmos::config::{GizmoConfigGroup, GizmoConfigStore};
use bevy::platform::collections::HashMap;
use bevy::prelude::*;
use bevy::window::PrimaryWindow;
use quat_anim::pose::Affine3;

/// The rings' radius, metres.
const RING_RADIUS: f32 = 0.16;
/// The arrows' length, metres.
const ARROW_LENGTH: f32 = 0.3;
/// How near the cursor's ray must pass a handle or bone, as a fraction of the distance to it
/// (so the tolerance is the same on screen whatever the zoom): about 1.2°.
const PICK_SLOPE: f32 = 0.02;

/// The editor's gizmos: drawn over the bodies (a negative depth bias), so a ring behind
/// the chest is still seen and grabbed.
#[derive(Default, Reflect, GizmoConfigGroup)]
pub struct EditorGizmos;

/// Whether [`EditorGizmos`] can be drawn (the app has Bevy's gizmos).
pub(crate) fn gizmos_ready(store: Option<Res<GizmoConfigStore>>) -> bool {
    store.is_some_and(|s| {
        s.get_config_dyn(&std::any::TypeId::of::<EditorGizmos>())
            .is_some()
    })
}

/// Draws [`EditorGizmos`] in front of everything.
pub(crate) fn gizmos_in_front(mut store: ResMut<GizmoConfigStore>) {
    let (config, _) = store.config_mut::<EditorGizmos>();
    config.depth_bias = -1.0;
}

/// The selected joint's place and axes in the world: (centre, the three ring axes).
fn selected_frame(
    session: &EditSession,
    models: &[Affine3],
    root: &GlobalTransform,
    space: Space,
) -> Option<(usize, Vec3, [Vec3; 3])> {
    let joint = session.selected()?;
    let model = models.get(joint)?;
    let centre = root.transform_point(Vec3::from(model.translation));
    let frame = match space {
        Space::Local => root.rotation() * Quat::from(model.rotation()),
        Space::World => root.rotation(),
    };
    Some((
        joint,
        centre,
        [frame * Vec3::X, frame * Vec3::Y, frame * Vec3::Z],
    ))
}

/// Each joint's world position, from the pose's model transforms.
fn joint_positions(models: &[Affine3], root: &GlobalTransform) -> Vec<Vec3> {
    models
        .iter()
        .map(|m| root.transform_point(Vec3::from(m.translation)))
        .collect()
}

/// The distance from the ray to the segment a–b, and how far along the ray the nearest
/// point is.
pub(crate) fn ray_to_segment(ray: Ray3d, a: Vec3, b: Vec3) -> (f32, f32) {
    let (o, d) = (ray.origin, *ray.direction);
    let u = b - a;
    let w = o - a;
    let (uu, ud, uw, dw) = (u.dot(u), u.dot(d), u.dot(w), d.dot(w));
    let denominator = uu - ud * ud;
    // The segment's parameter nearest the ray's line (clamped to the segment), then the
    // ray's nearest point to that.
    let s = if denominator.abs() < 1e-9 || uu < 1e-12 {
        0.0
    } else {
        ((uw - ud * dw) / denominator).clamp(0.0, 1.0)
    };
    let on_segment = a + u * s;
    let t = (on_segment - o).dot(d).max(0.0);
    ((o + d * t - on_segment).length(), t)
}

/// Where the ray crosses the plane through `centre` normal to `axis`; `None` nearly edge-on
/// or behind.
pub(crate) fn ray_on_plane(ray: Ray3d, centre: Vec3, axis: Vec3) -> Option<Vec3> {
    let facing = ray.direction.dot(axis);
    if facing.abs() < 0.05 {
        return None;
    }
    let t = (centre - ray.origin).dot(axis) / facing;
    (t > 0.0).then(|| ray.origin + *ray.direction * t)
}

/// How far along the line through `centre` along `axis` the point nearest the ray is.
pub(crate) fn along_axis(ray: Ray3d, centre: Vec3, axis: Vec3) -> Option<f32> {
    let d = *ray.direction;
    let w = centre - ray.origin;
    let ad = axis.dot(d);
    let denominator = 1.0 - ad * ad;
    if denominator < 1e-4 {
        return None; // Looking down the axis.
    }
    Some((ad * d.dot(w) - axis.dot(w)) / denominator)
}

/// The signed angle, degrees, from `from` to `to` about `axis` (both in its plane).
pub(crate) fn swept_degrees(from: Vec3, to: Vec3, axis: Vec3) -> f32 {
    from.cross(to).dot(axis).atan2(from.dot(to)).to_degrees()
}

/// The handle under the ray, nearest first.
fn handle_under(
    ray: Ray3d,
    centre: Vec3,
    axes: [Vec3; 3],
    arrows: bool,
) -> Option<(GizmoHandle, Vec3)> {
    let mut best: Option<(f32, GizmoHandle, Vec3)> = None;
    for (i, axis) in axes.iter().enumerate() {
        if let Some(hit) = ray_on_plane(ray, centre, *axis) {
            let off = ((hit - centre).length() - RING_RADIUS).abs();
            let tolerance = PICK_SLOPE * (hit - ray.origin).length();
            if off < tolerance && best.is_none_or(|b| off < b.0) {
                best = Some((
                    off,
                    GizmoHandle::Ring(i),
                    (hit - centre).normalize_or_zero(),
                ));
            }
        }
    }
    if arrows {
        for (i, axis) in [Vec3::X, Vec3::Y, Vec3::Z].into_iter().enumerate() {
            let (off, t) = ray_to_segment(ray, centre, centre + axis * ARROW_LENGTH);
            if off < PICK_SLOPE * t && best.is_none_or(|b| off < b.0) {
                let at = along_axis(ray, centre, axis).unwrap_or(0.0);
                best = Some((off, GizmoHandle::Arrow(i), Vec3::splat(at)));
            }
        }
    }
    best.map(|(_, handle, at)| (handle, at))
}

/// The joint whose bone (to any child), or whose own point, the ray passes nearest.
fn bone_under(ray: Ray3d, session: &EditSession, positions: &[Vec3]) -> Option<usize> {
    let parents = &session.rig().skeleton().parents;
    let mut best: Option<(f32, usize)> = None;
    let mut consider = |joint: usize, off: f32, t: f32| {
        if off < PICK_SLOPE * t * 1.5 && best.is_none_or(|b| off < b.0) {
            best = Some((off, joint));
        }
    };
    for (child, parent) in parents.iter().enumerate() {
        if let Some(parent) = *parent {
            let (off, t) = ray_to_segment(ray, positions[parent], positions[child]);
            consider(parent, off, t);
        }
    }
    for (joint, &at) in positions.iter().enumerate() {
        let (off, t) = ray_to_segment(ray, at, at);
        consider(joint, off * 0.8, t);
    }
    best.map(|(_, joint)| joint)
}

/// Picks a bone on a click, and drags the gizmo's handles.
pub(crate) fn pick_and_drag(
    buttons: Res<ButtonInput<MouseButton>>,
    window: Option<Single<&Window, With<PrimaryWindow>>>,
    cameras: Query<(&Camera, &GlobalTransform), With<Camera3d>>,
    roots: Query<&GlobalTransform>,
    mut editor: ResMut<ClipEditor>,
) {
    let (Some(window), Some(root)) = (window, editor.root()) else {
        return;
    };
    let Ok(root) = roots.get(root).copied() else {
        return;
    };
    let ray = window.cursor_position().and_then(|cursor| {
        cameras
            .iter()
            .find(|(camera, _)| camera.is_active)
            .and_then(|(camera, at)| camera.viewport_to_world(at, cursor).ok())
    });
    // A press and its release can fall in one frame (a quick click on a slow frame): the
    // press is handled first, and a release ends only a drag begun before it.
    let released =
        buttons.just_released(MouseButton::Left) && !buttons.just_pressed(MouseButton::Left);
    let let_go = editor.drag.is_some()
        && !buttons.pressed(MouseButton::Left)
        && !buttons.just_pressed(MouseButton::Left);
    if released || let_go {
        if let Some(drag) = editor.drag.take()
            && let Some(session) = editor.session_mut()
        {
            session.squash_undo_since(drag.mark);
        }
        return;
    }
    let Some(ray) = ray else {
        return;
    };
    let space = editor.space;
    let Some(session) = editor.session() else {
        return;
    };
    let models = session.models();
    let frame = selected_frame(session, &models, &root, space);
    if buttons.just_pressed(MouseButton::Left) {
        let arrows = frame.is_some_and(|(joint, _, _)| session.can_translate(joint));
        let hit = frame.and_then(|(_, centre, axes)| handle_under(ray, centre, axes, arrows));
        if let Some((handle, last)) = hit {
            let mark = session.undo_mark();
            editor.drag = Some(GizmoDrag { handle, mark, last });
            editor.playing = false;
        } else {
            let positions = joint_positions(&models, &root);
            if let Some(joint) = bone_under(ray, session, &positions) {
                let name = session.rig().name(joint).to_owned();
                editor.apply(EditCommand::Select(name));
            }
        }
        return;
    }
    let (Some(mut drag), Some((_, centre, axes))) = (editor.drag, frame) else {
        return;
    };
    let command = match drag.handle {
        GizmoHandle::Ring(i) => {
            let Some(hit) = ray_on_plane(ray, centre, axes[i]) else {
                return;
            };
            let now = (hit - centre).normalize_or_zero();
            let degrees = swept_degrees(drag.last, now, axes[i]);
            drag.last = now;
            (degrees.abs() > 1e-4).then_some(EditCommand::Rotate {
                axis: i,
                degrees,
                space,
            })
        }
        GizmoHandle::Arrow(i) => {
            let axis = [Vec3::X, Vec3::Y, Vec3::Z][i];
            let Some(at) = along_axis(ray, centre, axis) else {
                return;
            };
            // `centre` moves with the joint and the grab point with it, so the cursor's
            // distance along the arrow past the grab point is the step still to make.
            let step = at - drag.last.x;
            let model = root.rotation().inverse() * (axis * step);
            (step.abs() > 1e-6).then_some(EditCommand::Translate(quat_anim::Vec3::from(model)))
        }
    };
    editor.drag = Some(drag);
    if let Some(command) = command {
        editor.apply(command);
    }
}

/// The gizmos: the selected joint's rings (and arrows), the pinned feet, and the ghosts.
pub(crate) fn draw(
    editor: Res<ClipEditor>,
    roots: Query<&GlobalTransform>,
    children: Query<&Children>,
    nodes: Query<GhostNode>,
    mut gizmos: Gizmos<EditorGizmos>,
    mut world: Local<HashMap<Entity, GlobalTransform>>,
) {
    let (Some(session), Some(root_entity)) = (editor.session(), editor.root()) else {
        return;
    };
    let Ok(root) = roots.get(root_entity).copied() else {
        return;
    };
    let models = session.models();
    let positions = joint_positions(&models, &root);
    for (child, parent) in session.rig().skeleton().parents.iter().enumerate() {
        if let Some(parent) = *parent {
            let color = if session.selected() == Some(parent) {
                Color::srgb(1.0, 0.55, 0.1)
            } else {
                Color::srgba(1.0, 1.0, 1.0, 0.5)
            };
            gizmos.line(positions[parent], positions[child], color);
        }
    }
    let dragged = editor.drag.map(|d| d.handle);
    if let Some((joint, centre, axes)) = selected_frame(session, &models, &root, editor.space) {
        let colors = [
            Color::srgb(0.95, 0.2, 0.2),
            Color::srgb(0.2, 0.9, 0.3),
            Color::srgb(0.25, 0.45, 1.0),
        ];
        let held = Color::srgb(1.0, 0.95, 0.2);
        for (i, axis) in axes.iter().enumerate() {
            let color = if dragged == Some(GizmoHandle::Ring(i)) {
                held
            } else {
                colors[i]
            };
            let facing = Quat::from_rotation_arc(Vec3::Z, *axis);
            gizmos
                .circle(Isometry3d::new(centre, facing), RING_RADIUS, color)
                .resolution(48);
        }
        if session.can_translate(joint) {
            for (i, axis) in [Vec3::X, Vec3::Y, Vec3::Z].into_iter().enumerate() {
                let color = if dragged == Some(GizmoHandle::Arrow(i)) {
                    held
                } else {
                    colors[i]
                };
                gizmos.arrow(centre, centre + axis * ARROW_LENGTH, color);
            }
        }
    }
    for side in super::rig::LegSide::BOTH {
        if let Some(pin) = session.pin(side) {
            let at = root.transform_point(Vec3::from(pin.position));
            gizmos.sphere(
                Isometry3d::from_translation(at),
                0.035,
                Color::srgb(1.0, 0.2, 0.9),
            );
        }
    }
    if editor.onion_skin {
        let below: Vec<Entity> = children.iter_descendants(root_entity).collect();
        let ghost = Ghost {
            root: root_entity,
            root_world: root,
            below: &below,
            nodes: &nodes,
        };
        let clip = session.document().authored();
        let [before, after] = session.neighbouring_keys();
        let tints = [
            Color::srgba(1.0, 0.5, 0.4, 0.5),
            Color::srgba(0.4, 0.8, 1.0, 0.5),
        ];
        for (time, tint) in [before, after].into_iter().zip(tints) {
            if let Some(time) = time {
                ghost.draw(clip, time, tint, &mut world, &mut gizmos);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ray(origin: Vec3, toward: Vec3) -> Ray3d {
        Ray3d::new(origin, Dir3::new(toward - origin).unwrap())
    }

    #[test]
    fn a_ray_passing_a_segment() {
        // Down the z axis at x = 0.3 over a segment along x from 0 to 1 at z = 0: it passes
        // through it.
        let r = ray(Vec3::new(0.3, 0.0, 5.0), Vec3::new(0.3, 0.0, 0.0));
        let (off, t) = ray_to_segment(r, Vec3::ZERO, Vec3::X);
        assert!(off < 1e-6 && (t - 5.0).abs() < 1e-5, "{off} {t}");
        // 0.2 above it, past its end: the nearest point is the end.
        let r = ray(Vec3::new(1.5, 0.2, 5.0), Vec3::new(1.5, 0.2, 0.0));
        let (off, _) = ray_to_segment(r, Vec3::ZERO, Vec3::X);
        let expected = Vec2::new(0.5, 0.2).length();
        assert!((off - expected).abs() < 1e-5, "{off}");
    }

    #[test]
    fn planes_axes_and_angles() {
        let r = ray(Vec3::new(0.0, 5.0, 1.0), Vec3::new(0.0, 0.0, 1.0));
        assert_eq!(
            ray_on_plane(r, Vec3::ZERO, Vec3::Y),
            Some(Vec3::new(0.0, 0.0, 1.0))
        );
        assert_eq!(ray_on_plane(r, Vec3::ZERO, Vec3::X), None, "edge-on");
        // A ray crossing the y axis's line at height 2, from the side.
        let r = ray(Vec3::new(4.0, 2.0, 0.0), Vec3::new(0.0, 2.0, 0.0));
        let at = along_axis(r, Vec3::ZERO, Vec3::Y).unwrap();
        assert!((at - 2.0).abs() < 1e-5, "{at}");
        assert!((swept_degrees(Vec3::X, Vec3::Y, Vec3::Z) - 90.0).abs() < 1e-4);
        assert!((swept_degrees(Vec3::Y, Vec3::X, Vec3::Z) + 90.0).abs() < 1e-4);
    }

    #[test]
    fn a_ring_is_picked_on_its_rim_not_inside() {
        let axes = [Vec3::X, Vec3::Y, Vec3::Z];
        // Looking down −z at the point (R, 0): on the z ring's rim.
        let rim = ray(
            Vec3::new(RING_RADIUS, 0.0, 3.0),
            Vec3::new(RING_RADIUS, 0.0, 0.0),
        );
        assert_eq!(
            handle_under(rim, Vec3::ZERO, axes, false).map(|h| h.0),
            Some(GizmoHandle::Ring(2))
        );
        let inside = ray(Vec3::new(0.05, 0.03, 3.0), Vec3::new(0.05, 0.03, 0.0));
        assert_eq!(handle_under(inside, Vec3::ZERO, axes, false), None);
    }
}
