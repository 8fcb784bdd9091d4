//! Edit scripts: the editor's commands, one a line, run without a window.

use super::command::EditCommand;
use super::session::EditSession;

/// Runs `script` on `session` line by line (blank lines and `#` comments skipped).
///
/// # Errors
/// The first line that does not read or whose command fails, as `line N: why`; the lines
/// before it have been applied.
pub fn run_script(session: &mut EditSession, script: &str) -> Result<(), String> {
    for (number, line) in script.lines().enumerate() {
        let at = |why: String| format!("line {}: {why} ({:?})", number + 1, line.trim());
        let Some(command) = EditCommand::parse(line).map_err(|e| at(e.to_string()))? else {
            continue;
        };
        session.apply(&command).map_err(|e| at(e.to_string()))?;
    }
    Ok(())
}
