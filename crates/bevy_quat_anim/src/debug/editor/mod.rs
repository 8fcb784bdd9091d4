//! The keyframe editor (feature `editor`): pose a skeleton at the playhead, key it, and
//! write the clip file back in the form it was authored in.
//!
//! The parts, from the file up:
//! - [`syntax`]: a lossless RON tree, so an unedited file saves byte for byte and an edit
//!   rewrites only what it touches;
//! - [`ClipDocument`]: the clip file's edits (keys set, moved, deleted; interpolation,
//!   duration, markers, root motion), each written in its neighbours' form (a key's Euler
//!   order and degrees, its quaternion or axis-angle);
//! - [`EditRig`]: the skeleton with its humanoid roles (mirroring, legs for pinned feet);
//! - [`EditSession`]: the pose at the playhead, the selection, pins, undo and redo, saving;
//!   every [`EditCommand`] goes through [`EditSession::apply`], whether the editor's window
//!   or a script ([`run_script`]) issued it;
//! - [`ClipEditorPlugin`] and the [`ClipEditor`] resource: the windows (a dope sheet, the
//!   joint window), picking bones, the rotation and translation gizmos (Bevy's gizmos: the
//!   `transform-gizmo` crates need a newer Rust than this workspace's 1.95), keys, playback,
//!   and the asset reloaded after a save.

mod app;
mod command;
mod document;
mod rig;
mod script;
mod session;
mod sheet;
mod state;
pub mod syntax;
mod viewport;

pub use app::ClipEditorPlugin;
pub use command::{CommandError, EditCommand, Joints, RotationInput, Space};
pub use document::{Channel, ClipDocument, EditError, KeyValue};
pub use rig::{EditRig, LegSide};
pub use script::run_script;
pub use session::{EditSession, SaveError, UNDO_STEPS};
pub use state::ClipEditor;
