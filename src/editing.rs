//! The walking actor in the keyframe editor: `walking --edit CLIP` (a window) and
//! `walking --edit CLIP --edit-script FILE --save OUT` (none), both issuing the same
//! [`EditCommand`](bevy_quat_anim::debug::editor::EditCommand)s to an
//! [`EditSession`] on the actor's skeleton.

use crate::walking::{ASSETS, SKELETON};
use bevy_quat_anim::SkeletonDesc;
use bevy_quat_anim::debug::editor::{EditRig, EditSession, run_script};
use std::path::Path;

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
