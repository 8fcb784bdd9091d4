//! The editor's state in a running app: the [`ClipEditor`] resource (the session, the
//! skeleton it poses, how the windows and gizmos are set) and what the windows and the
//! viewport keep between frames. A leaf of the editor's Bevy layer: the systems that read
//! and change it (`app`, `sheet`, `viewport`) import it, never each other's state.

use super::command::{EditCommand, Space};
use super::session::EditSession;
use crate::clip::KeyframeClip;
use bevy::asset::AssetPath;
use bevy::prelude::*;
use bevy_egui::egui;
use quat_anim::EulerOrder;

/// The editor's state: the clip open (if any), the skeleton showing it, and how the windows
/// and gizmos are set. Open a clip with [`ClipEditor::open`]; every edit goes through
/// [`ClipEditor::apply`] (the windows', the keys', a script's).
#[derive(Resource, Default)]
pub struct ClipEditor {
    pub(super) session: Option<EditSession>,
    pub(super) root: Option<Entity>,
    pub(super) asset: Option<AssetPath<'static>>,
    /// Playing the clip (the playhead advancing, looping) rather than posing it.
    pub playing: bool,
    /// The rotation gizmo's axes: the joint's own or the model's.
    pub space: Space,
    /// Ghost poses at the selected joint's keys either side of the playhead.
    pub onion_skin: bool,
    /// What the last command said: an error, or what a save did.
    pub status: String,
    pub(super) sheet: SheetState,
    pub(super) drag: Option<GizmoDrag>,
    pub(super) preview: Option<Handle<KeyframeClip>>,
    /// The text the preview clip was built from.
    pub(super) previewed: String,
    pub(super) reload: bool,
}

impl ClipEditor {
    /// Opens `session` on the skeleton whose root (the entity with its clock) is `root`.
    /// The editor plays its own preview of the clip on it, paused, and writes the pose at
    /// the playhead over it: take away whatever else drives that skeleton first (a state
    /// machine), and give it back after [`close`](Self::close). A save reloads `asset`
    /// (the clip's asset path), so whatever plays that clip elsewhere plays the saved one.
    pub fn open(&mut self, root: Entity, session: EditSession, asset: Option<AssetPath<'static>>) {
        *self = Self {
            session: Some(session),
            root: Some(root),
            asset,
            onion_skin: self.onion_skin,
            space: self.space,
            ..default()
        };
    }

    /// Closes the clip, giving back its session (saved or not: [`EditSession::is_dirty`]).
    pub fn close(&mut self) -> Option<EditSession> {
        self.root = None;
        self.preview = None;
        self.drag = None;
        self.playing = false;
        self.session.take()
    }

    /// The session, while a clip is open.
    #[must_use]
    pub fn session(&self) -> Option<&EditSession> {
        self.session.as_ref()
    }

    /// The skeleton's root the editor poses.
    #[must_use]
    pub fn root(&self) -> Option<Entity> {
        self.root
    }

    /// Whether a clip is open.
    #[must_use]
    pub fn is_open(&self) -> bool {
        self.session.is_some()
    }

    /// Runs `command` ([`EditSession::apply`]); its error, or what a save did, goes to
    /// [`status`](Self::status). A save reloads the clip's asset.
    pub fn apply(&mut self, command: EditCommand) {
        self.apply_all(std::slice::from_ref(&command));
    }

    /// Runs `commands` as one undo step ([`EditSession::apply_all`]).
    pub fn apply_all(&mut self, commands: &[EditCommand]) {
        if let Err(error) = self.try_apply_all(commands) {
            self.status = error.to_string();
        }
    }

    /// Runs the commands of `script`, one a line, as an edit script does
    /// ([`run_script`](super::run_script)): each its own undo step.
    ///
    /// # Errors
    /// The first line that does not read or whose command fails, as `line N: why`; the
    /// lines before it have been applied.
    pub fn run_script(&mut self, script: &str) -> Result<(), String> {
        super::script::run_lines(script, |command| {
            self.try_apply_all(std::slice::from_ref(command))
        })
    }

    /// [`apply_all`](Self::apply_all), giving back its error; a success clears the status,
    /// or says what a save did (and has the clip's asset reloaded).
    fn try_apply_all(&mut self, commands: &[EditCommand]) -> Result<(), super::EditError> {
        let Some(session) = self.session.as_mut() else {
            return Ok(());
        };
        session.apply_all(commands)?;
        if let Some(EditCommand::Save(path)) =
            commands.iter().find(|c| matches!(c, EditCommand::Save(_)))
        {
            let path = path.as_deref().unwrap_or(session.file());
            self.status = format!("saved {}", path.display());
            self.reload = true;
        } else if !commands.is_empty() {
            self.status.clear();
        }
        Ok(())
    }

    /// The session, to change directly (an edit not made of commands).
    pub(super) fn session_mut(&mut self) -> Option<&mut EditSession> {
        self.session.as_mut()
    }
}

/// What the windows keep between frames.
#[derive(Debug)]
pub(crate) struct SheetState {
    /// The keys selected in the sheet: (joint, time).
    pub selected_keys: Vec<(String, f32)>,
    pub(super) selected_marker: Option<String>,
    pub(super) marker_name: String,
    pub(super) euler_order: EulerOrder,
    pub(super) drag: Option<SheetDrag>,
    /// The undo mark when a dragged number field started, folded on release.
    pub(super) widget_mark: Option<usize>,
}

impl Default for SheetState {
    fn default() -> Self {
        Self {
            selected_keys: Vec::new(),
            selected_marker: None,
            marker_name: String::new(),
            euler_order: EulerOrder::ZYX,
            drag: None,
            widget_mark: None,
        }
    }
}

/// A drag in the sheet, from where it started.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum SheetDrag {
    /// The selected keys, in time.
    Keys(egui::Pos2),
    /// A marker, in time.
    Marker(egui::Pos2),
    /// A box selecting keys.
    Box(egui::Pos2),
    /// The playhead, along the ruler.
    Scrub,
}

/// What a drag holds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum GizmoHandle {
    /// The ring about axis 0, 1 or 2.
    Ring(usize),
    /// The arrow along model axis 0, 1 or 2.
    Arrow(usize),
}

/// A gizmo drag in progress: the handle, the undo mark to fold the drag's steps into one,
/// and where the cursor was on the handle last frame (a direction in the ring's plane, or a
/// distance along the arrow).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct GizmoDrag {
    pub handle: GizmoHandle,
    pub mark: usize,
    pub last: Vec3,
}

impl ClipEditor {
    /// Whether a gizmo is being dragged (a camera should not orbit with the same button).
    #[must_use]
    pub fn is_dragging(&self) -> bool {
        self.drag.is_some()
    }
}
