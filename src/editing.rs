//! The walking actor in the keyframe editor: `walking --edit CLIP` (a window) and
//! `walking --edit CLIP --edit-script FILE --save OUT` (none), both issuing the same
//! [`EditCommand`](bevy_quat_anim::debug::editor::EditCommand)s to an
//! [`EditSession`] on the actor's skeleton.

use crate::orbit_camera::OrbitCamera;
use crate::walking::{ASSETS, Actor, SKELETON};
use bevy::asset::AssetPath;
use bevy::prelude::*;
use bevy_egui::{EguiContexts, EguiPrimaryContextPass, egui};
use bevy_quat_anim::debug::editor::{
    ClipEditor, ClipEditorPlugin, EditRig, EditSession, run_script,
};
use bevy_quat_anim::ik::{FootPlacement, LookAt};
use bevy_quat_anim::{AnimationClock, PlayClip, PlayStateMachine, SkeletonDesc};
use std::path::{Path, PathBuf};

/// The actor's skeleton as the editor poses it.
///
/// # Errors
/// The skeleton file's read or format error, naming it.
pub fn actor_rig() -> Result<EditRig, String> {
    let path = Path::new(ASSETS).join(SKELETON);
    let text = std::fs::read_to_string(&path)
        .map_err(|e| format!("could not read {}: {e}", path.display()))?;
    let desc = SkeletonDesc::from_ron_str(&text, &path.display().to_string())
        .map_err(|e| e.to_string())?;
    Ok(EditRig::new(desc.rest_skeleton()))
}

/// Opens `clip` on the actor, saving to `save` where given (else to `clip` itself), runs
/// the commands of the file `script`, and, with `save`, writes the result there at the end.
///
/// # Errors
/// A file that does not read, a script line that fails (`line N: why`), or a save that
/// cannot be written, as one message.
pub fn run_edit_script(clip: &Path, script: &Path, save: Option<&Path>) -> Result<(), String> {
    let commands = std::fs::read_to_string(script)
        .map_err(|e| format!("could not read {}: {e}", script.display()))?;
    let mut session = open_for_script(clip, save)?;
    run_script(&mut session, &commands).map_err(|e| format!("{}: {e}", script.display()))?;
    if let Some(out) = save {
        session.save_to(out).map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// The session an edit script runs in: `clip` opened, saving to `save` (or `clip`).
///
/// # Errors
/// As [`run_edit_script`]'s, for the files.
pub fn open_for_script(clip: &Path, save: Option<&Path>) -> Result<EditSession, String> {
    let text = std::fs::read_to_string(clip)
        .map_err(|e| format!("could not read {}: {e}", clip.display()))?;
    let session = EditSession::open(&text, clip, actor_rig()?, None).map_err(|e| e.to_string())?;
    Ok(match save {
        Some(out) => session.saving_to(out),
        None => session,
    })
}

/// The clip files the window's "Edit" menu offers, under [`ASSETS`].
pub const EDITABLE: [&str; 5] = [
    crate::walking::WALK,
    crate::walking::RUN,
    crate::walking::IDLE,
    crate::walking::JUMP,
    "clips/props.qanim.ron",
];

/// The clip file the window should open in the editor next (`--edit`, or the "Edit"
/// window's button).
#[derive(Resource, Clone, Debug, Default, PartialEq)]
pub struct EditRequest(pub Option<PathBuf>);

/// What the actor played before the editor took it, given back when editing stops.
#[derive(Component)]
struct Stashed {
    play: PlayClip,
    machine: Option<PlayStateMachine>,
    place: Transform,
    /// The orbit camera's distance.
    distance: Option<f32>,
}

/// The walking window's editor: `--edit CLIP` opens CLIP on the actor once it exists (and
/// runs the commands of the file `--edit-script` names there, as a screenshot of them
/// wants), the "Edit" window opens any of [`EDITABLE`], "stop editing" gives the actor back
/// its machine. While editing, the actor stands at the origin, its feet and head free of IK.
pub struct EditingPlugin(pub Option<(PathBuf, Option<PathBuf>)>);

/// Commands to run once the requested clip is open.
#[derive(Resource, Clone, Debug, Default)]
struct OpeningScript(Option<PathBuf>);

impl Plugin for EditingPlugin {
    fn build(&self, app: &mut App) {
        let (clip, script) = self.0.clone().unzip();
        app.add_plugins(ClipEditorPlugin)
            .insert_resource(EditRequest(clip))
            .insert_resource(OpeningScript(script.flatten()))
            .add_systems(Update, (start_editing, fit_view))
            .add_systems(EguiPrimaryContextPass, edit_window);
    }
}

/// Whether the editor has a clip open: the actor's own controls stand down.
#[must_use]
pub fn not_editing(editor: Option<Res<ClipEditor>>) -> bool {
    editor.is_none_or(|e| !e.is_open())
}

/// The asset path of a file under [`ASSETS`], which the asset server reloads after a save.
fn asset_path_of(file: &Path) -> Option<AssetPath<'static>> {
    let assets = std::fs::canonicalize(ASSETS).ok()?;
    let file = std::fs::canonicalize(file).ok()?;
    let relative = file.strip_prefix(assets).ok()?;
    Some(AssetPath::from_path(relative).into_owned())
}

/// What editing takes from the actor: what it plays and where it stands.
type ToEdit = (
    Entity,
    &'static PlayClip,
    Option<&'static PlayStateMachine>,
    &'static mut Transform,
    Option<&'static mut FootPlacement>,
);

/// What stopping gives back.
type Edited = (
    Entity,
    &'static Stashed,
    &'static mut Transform,
    Option<&'static mut FootPlacement>,
    &'static mut AnimationClock,
);

/// Opens the requested clip on the actor once it exists, stashing what drove it.
fn start_editing(
    mut commands: Commands,
    mut request: ResMut<EditRequest>,
    mut editor: ResMut<ClipEditor>,
    registry: Res<AppTypeRegistry>,
    mut actors: Query<ToEdit, With<Actor>>,
    mut cameras: Query<&mut OrbitCamera>,
    mut script: ResMut<OpeningScript>,
) {
    let Some(file) = request.0.clone() else {
        return;
    };
    let Ok((actor, play, machine, mut place, feet)) = actors.single_mut() else {
        return;
    };
    request.0 = None;
    let session =
        actor_rig().and_then(|rig| EditSession::open_file(&file, rig, Some(registry.0.clone())));
    let session = match session {
        Ok(session) => session,
        Err(message) => {
            editor.status = message;
            return;
        }
    };
    if !editor.is_open() {
        let mut distance = None;
        for mut camera in &mut cameras {
            distance = Some(camera.distance);
            // The taller view `fit_view` renders magnifies; from farther the body fits
            // above the sheet.
            camera.distance = 9.0;
        }
        commands.entity(actor).insert(Stashed {
            play: play.clone(),
            machine: machine.cloned(),
            place: *place,
            distance,
        });
        commands
            .entity(actor)
            .remove::<(PlayStateMachine, LookAt)>();
    }
    *place = Transform::default();
    if let Some(mut feet) = feet {
        feet.enabled = false;
    }
    editor.open(actor, session, asset_path_of(&file));
    if let Some(path) = script.0.take() {
        let run = std::fs::read_to_string(&path)
            .map_err(|e| format!("could not be read: {e}"))
            .and_then(|lines| editor.run_script(&lines));
        if let Err(why) = run {
            editor.status = format!("{}: {why}", path.display());
        }
    }
}

/// The height the dope sheet takes at the window's bottom, logical pixels.
const SHEET_HEIGHT: f32 = 380.0;

/// While editing, the view's centre (where the orbit camera looks: the actor) is moved up to
/// the middle of the part of the window above the dope sheet, by rendering the window as
/// the lower part of a taller view (a sub-view), so the whole actor stays in sight.
fn fit_view(
    editor: Res<ClipEditor>,
    windows: Query<&Window, With<bevy::window::PrimaryWindow>>,
    mut cameras: Query<&mut Camera, With<OrbitCamera>>,
) {
    let Ok(window) = windows.single() else {
        return;
    };
    let sub_view = editor.is_open().then(|| {
        let (width, height) = (
            window.physical_width().max(1),
            window.physical_height().max(1),
        );
        let sheet = (SHEET_HEIGHT * window.scale_factor()) as u32;
        // The taller view's middle row is the middle of what the sheet leaves visible.
        let above = height.saturating_sub(sheet).max(1);
        let full = 2 * height - above;
        bevy::camera::SubCameraView {
            full_size: UVec2::new(width, full),
            offset: Vec2::new(0.0, (full - height) as f32),
            size: UVec2::new(width, height),
        }
    });
    for mut camera in &mut cameras {
        if camera.sub_camera_view != sub_view {
            camera.sub_camera_view = sub_view;
        }
    }
}

/// The "Edit" window: a clip to open, or, while one is, the way back to walking.
fn edit_window(
    mut contexts: EguiContexts,
    mut editor: ResMut<ClipEditor>,
    mut request: ResMut<EditRequest>,
    mut commands: Commands,
    mut actors: Query<Edited, With<Actor>>,
    mut cameras: Query<&mut OrbitCamera>,
    mut chosen: Local<usize>,
) -> Result {
    let ctx = contexts.ctx_mut()?;
    if editor.is_open() {
        egui::Window::new("Editing")
            .anchor(egui::Align2::LEFT_TOP, egui::vec2(8.0, 8.0))
            .show(ctx, |ui| {
                let unsaved = editor.session().is_some_and(EditSession::is_dirty);
                if unsaved {
                    ui.label("unsaved changes: save first to keep them");
                }
                if ui.button("stop editing").clicked() {
                    editor.close();
                    for (actor, stashed, mut place, feet, mut clock) in &mut actors {
                        let mut entity = commands.entity(actor);
                        entity.insert(stashed.play.clone()).remove::<Stashed>();
                        if let Some(machine) = &stashed.machine {
                            entity.insert(machine.clone());
                        }
                        *place = stashed.place;
                        if let Some(mut feet) = feet {
                            feet.enabled = true;
                        }
                        clock.paused = false;
                        for mut camera in &mut cameras {
                            camera.distance = stashed.distance.unwrap_or(camera.distance);
                        }
                    }
                }
            });
        return Ok(());
    }
    egui::Window::new("Edit")
        .pivot(egui::Align2::RIGHT_TOP)
        .default_pos((1272.0, 206.0))
        .show(ctx, |ui| {
            egui::ComboBox::from_label("clip")
                .selected_text(EDITABLE[*chosen % EDITABLE.len()])
                .show_ui(ui, |ui| {
                    for (i, file) in EDITABLE.iter().enumerate() {
                        ui.selectable_value(&mut *chosen, i, *file);
                    }
                });
            if ui.button("edit in the keyframe editor").clicked() {
                request.0 = Some(Path::new(ASSETS).join(EDITABLE[*chosen % EDITABLE.len()]));
            }
            if !editor.status.is_empty() {
                ui.colored_label(egui::Color32::from_rgb(255, 120, 110), &editor.status);
            }
        });
    Ok(())
}
