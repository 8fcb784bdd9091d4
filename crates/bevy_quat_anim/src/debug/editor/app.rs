//! The editor in a running app: the [`ClipEditor`] resource holding the session, the
//! skeleton it poses (its pose written in place of what it plays), playback, the keys, saving
//! with the asset reloaded, and the plugin that adds the windows and the viewport's gizmos.

use super::command::{EditCommand, Joints};
use super::session::EditSession;
use super::state::ClipEditor;
use crate::clip::{KeyframeClip, KeyframeTrack};
use crate::debug::panel::AnimationPanel;
use crate::play::PlayClip;
use crate::pose::{EditsPose, PoseSlot, SkeletonPose};
use crate::schedule::QuatAnimSystems;
use crate::skeleton::{AnimatedJoints, AnimationClock, Joint};
use bevy::prelude::*;
use bevy_egui::EguiPrimaryContextPass;
use quat_anim::RotationTrack;

/// Adds the editor: its windows (needs `bevy_egui::EguiPlugin`), the viewport's picking and
/// gizmos, the keys, and the systems that show the pose and reload saved clips.
///
/// Keys, while no text field has focus: K keys the selected joint at the playhead, Shift+K
/// every joint; Delete deletes the selected keys (or the selected joint's at the playhead);
/// Ctrl+Z undoes, Ctrl+Shift+Z or Ctrl+Y redoes; Ctrl+C and Ctrl+V copy and paste a pose;
/// M mirrors it; Space plays and pauses; Ctrl+S saves.
#[derive(Default)]
pub struct ClipEditorPlugin;

impl Plugin for ClipEditorPlugin {
    fn build(&self, app: &mut App) {
        app.init_resource::<ClipEditor>()
            .add_systems(
                Update,
                (
                    attach,
                    play,
                    keys.run_if(not(bevy_egui::input::egui_wants_any_keyboard_input)),
                    super::viewport::pick_and_drag
                        .run_if(not(bevy_egui::input::egui_wants_any_pointer_input)),
                    reload_saved,
                )
                    .chain(),
            )
            .add_systems(
                PostUpdate,
                show_pose
                    .after(QuatAnimSystems::Ik)
                    .before(QuatAnimSystems::WriteTransforms),
            )
            .add_systems(
                Startup,
                super::viewport::gizmos_in_front.run_if(super::viewport::gizmos_ready),
            )
            .add_systems(
                PostUpdate,
                super::viewport::draw
                    .after(bevy::transform::TransformSystems::Propagate)
                    .run_if(super::viewport::gizmos_ready),
            )
            .add_systems(EguiPrimaryContextPass, super::sheet::editor_windows);
    }

    // After every plugin is built, so the gizmos' plugin is known whatever the order.
    fn finish(&self, app: &mut App) {
        if app.is_plugin_added::<bevy::gizmos::GizmoPlugin>() {
            app.init_gizmo_group::<super::viewport::EditorGizmos>();
        }
    }
}

/// The clip the skeleton plays while edited: the document's tracks as authored (no root
/// motion, so the body travels as the keys say), every other joint held at its rest so that
/// a joint keyed for the first time is bound already.
fn preview_clip(session: &EditSession) -> KeyframeClip {
    let authored = session.document().authored();
    let mut clip = authored.clone();
    let rig = session.rig();
    for joint in 0..rig.len() {
        let name = rig.name(joint);
        if authored.track(name).is_some() {
            continue;
        }
        let rest = rig.skeleton().rest.rotations()[joint];
        if let Ok(track) = RotationTrack::new(vec![0.0], vec![rest], Default::default()) {
            clip = clip.with_track(name, KeyframeTrack::new(track));
        }
    }
    clip
}

/// Puts the preview on the edited skeleton once, paused, and rebuilds it when the text
/// changes (an edit, an undo).
fn attach(
    mut editor: ResMut<ClipEditor>,
    mut commands: Commands,
    mut clips: ResMut<Assets<KeyframeClip>>,
    mut clocks: Query<&mut AnimationClock>,
    panel: Option<ResMut<AnimationPanel>>,
) {
    let editor = &mut *editor;
    let (Some(session), Some(root)) = (editor.session.as_ref(), editor.root) else {
        if let Some(mut panel) = panel.filter(|p| !p.show) {
            panel.show = true;
        }
        return;
    };
    if let Some(mut panel) = panel.filter(|p| p.show) {
        panel.show = false;
    }
    let text = session.document().text();
    match &editor.preview {
        None => {
            let handle = clips.add(preview_clip(session));
            commands
                .entity(root)
                .insert((PlayClip::new(handle.clone()), EditsPose));
            editor.preview = Some(handle);
            editor.previewed = text.to_owned();
        }
        Some(handle) if editor.previewed != text => {
            let _ = clips.insert(handle, preview_clip(session));
            editor.previewed = text.to_owned();
        }
        Some(_) => {}
    }
    if let Ok(mut clock) = clocks.get_mut(root)
        && !clock.paused
    {
        clock.paused = true;
    }
}

/// Advances the playhead while playing, looping over the clip.
fn play(time: Res<Time>, mut editor: ResMut<ClipEditor>) {
    if !editor.playing {
        return;
    }
    let Some(session) = editor.session() else {
        return;
    };
    let duration = session.document().duration();
    if duration <= 0.0 {
        return;
    }
    let next = (session.time() + time.delta_secs()) % duration;
    editor.apply(EditCommand::Time(next));
}

/// The editor's keys (see [`ClipEditorPlugin`]).
fn keys(input: Res<ButtonInput<KeyCode>>, mut editor: ResMut<ClipEditor>) {
    if !editor.is_open() {
        return;
    }
    let ctrl = input.any_pressed([KeyCode::ControlLeft, KeyCode::ControlRight]);
    let shift = input.any_pressed([KeyCode::ShiftLeft, KeyCode::ShiftRight]);
    let pressed = |key| input.just_pressed(key);
    let command = if pressed(KeyCode::KeyK) {
        Some(EditCommand::SetKey(if shift {
            Joints::All
        } else {
            Joints::Selected
        }))
    } else if ctrl && pressed(KeyCode::KeyZ) {
        Some(if shift {
            EditCommand::Redo
        } else {
            EditCommand::Undo
        })
    } else if ctrl && pressed(KeyCode::KeyY) {
        Some(EditCommand::Redo)
    } else if ctrl && pressed(KeyCode::KeyC) {
        Some(EditCommand::Copy)
    } else if ctrl && pressed(KeyCode::KeyV) {
        Some(EditCommand::Paste)
    } else if ctrl && pressed(KeyCode::KeyS) {
        Some(EditCommand::Save(None))
    } else if pressed(KeyCode::KeyM) {
        Some(EditCommand::Mirror)
    } else {
        None
    };
    if let Some(command) = command {
        editor.apply(command);
    }
    if pressed(KeyCode::Delete) {
        let commands = super::sheet::take_deletion(&mut editor);
        editor.apply_all(&commands);
    }
    if pressed(KeyCode::Space) {
        editor.playing = !editor.playing;
    }
}

/// After a save, the clip's asset is read again: whatever plays it plays the saved file.
fn reload_saved(mut editor: ResMut<ClipEditor>, server: Res<AssetServer>) {
    if std::mem::take(&mut editor.reload)
        && let Some(path) = editor.asset.clone()
    {
        server.reload(path);
    }
}

/// Writes the session's pose at the playhead over the edited skeleton's sampled one.
fn show_pose(
    editor: Res<ClipEditor>,
    mut roots: Query<(&mut SkeletonPose, &AnimatedJoints)>,
    joints: Query<(&Joint, &PoseSlot)>,
) {
    let (Some(session), Some(root)) = (editor.session(), editor.root) else {
        return;
    };
    let Ok((mut pose, animated)) = roots.get_mut(root) else {
        return;
    };
    let posed = session.pose();
    for entity in animated.iter() {
        let Ok((joint, slot)) = joints.get(entity) else {
            continue;
        };
        let Some(index) = session.rig().index_of(&joint.name) else {
            continue;
        };
        if !slot.is_bound() || slot.skeleton() != root {
            continue;
        }
        pose.set_rotation(slot.index(), posed.rotations()[index].into());
        pose.set_translation(slot.index(), posed.translations()[index].into());
    }
}
