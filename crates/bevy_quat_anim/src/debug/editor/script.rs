//! Edit scripts: the editor's commands, one a line, run without a window.

use super::command::EditCommand;
use super::document::EditError;
use super::session::EditSession;

/// Runs `script` on `session` line by line (blank lines and `#` comments skipped).
///
/// # Errors
/// The first line that does not read or whose command fails, as `line N: why`; the lines
/// before it have been applied.
pub fn run_script(session: &mut EditSession, script: &str) -> Result<(), String> {
    run_lines(script, |command| session.apply(command))
}

/// Reads `script` line by line and hands each command to `apply`, stopping at the first
/// line that does not read or whose command fails, as `line N: why ("the line")`: the one
/// reading of scripts, for a session and for the editor in an app.
pub(super) fn run_lines(
    script: &str,
    mut apply: impl FnMut(&EditCommand) -> Result<(), EditError>,
) -> Result<(), String> {
    for (number, line) in script.lines().enumerate() {
        let at = |why: String| format!("line {}: {why} ({:?})", number + 1, line.trim());
        let Some(command) = EditCommand::parse(line).map_err(|e| at(e.to_string()))? else {
            continue;
        };
        apply(&command).map_err(|e| at(e.to_string()))?;
    }
    Ok(())
}
