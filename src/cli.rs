//! The command line the examples share: `--headless`, `--screenshot PATH`, `--frames N`,
//! `--terrain` (the walking example's uneven ground), `--speed S`, `--speed-ramp A:B` and
//! `--turn D` (how the walking example steers its actor), `--on TARGET` (the skeleton the
//! mocap example plays its take on), `--edit CLIP`, `--edit-script FILE` and `--save OUT`
//! (the walking example's keyframe editor), and free arguments (a file to play). Parsed by clap, so
//! `--help` lists them and a bad one is named with the usage.

use crate::script::Script;
use bevy::app::AppExit;
use clap::Parser;
use std::path::PathBuf;

/// What the command line asked for.
#[derive(Clone, Debug, PartialEq)]
pub enum Mode {
    /// A window.
    Window,
    /// No rendering, `frames` fixed steps, printed.
    Headless {
        /// How many frames.
        frames: usize,
    },
    /// Render `frames` frames, save a PNG at `path`, exit.
    Screenshot {
        /// Where the PNG goes.
        path: PathBuf,
        /// After how many frames.
        frames: usize,
    },
}

/// The parsed command line: the mode and the arguments that are not options.
#[derive(Clone, Debug, PartialEq)]
pub struct Args {
    /// The mode.
    pub mode: Mode,
    /// Arguments that are not options, in order.
    pub free: Vec<String>,
    /// `--terrain`: walk across uneven ground (the walking example).
    pub terrain: bool,
    /// `--on TARGET`: the skeleton to play the take on (the mocap example: `humanoid`,
    /// `cesium`).
    pub on: Option<String>,
    /// `--speed S` (m/s): the speed at the first and last frame, equal; `--speed-ramp A:B`:
    /// from A to B.
    pub speed: Option<(f32, f32)>,
    /// `--turn D`: degrees per second, left positive.
    pub turn: Option<f32>,
    /// `--script "<seconds>:<name>[=<value>];…"`: cues for the walking actor
    /// ([`crate::script`]).
    pub script: Option<Script>,
    /// `--jsonl`: a headless run prints one JSON object per frame instead of the line.
    pub jsonl: bool,
    /// `--transition crossfade|inertialize|cut`: every transition of the walking actor's
    /// state machine (and its wave) by this mode, whatever its asset names.
    pub transition: Option<bevy_quat_anim::TransitionMode>,
    /// `--edit CLIP`: open the clip file in the keyframe editor (walking).
    pub edit: Option<PathBuf>,
    /// `--edit-script FILE`: run the editor's commands from FILE without a window, then
    /// exit (walking, with `--edit`).
    pub edit_script: Option<PathBuf>,
    /// `--save OUT`: where an edit script's `save` writes (and the end of the script).
    pub save: Option<PathBuf>,
}

/// The examples' options, as clap reads them (`--help` lists them).
#[derive(Parser, Debug)]
#[command(about = "A bevy_quat_anim example: a window by default, or --headless, or --screenshot")]
struct Cli {
    /// Run without rendering at a fixed 1/60 s step and print one line per frame.
    #[arg(long)]
    headless: bool,
    /// Render, save a PNG at PATH after --frames frames, and exit.
    #[arg(long, value_name = "PATH")]
    screenshot: Option<PathBuf>,
    /// How many frames a headless run prints (120) or a screenshot waits (60).
    #[arg(long, value_name = "N")]
    frames: Option<usize>,
    /// Walk across uneven ground, the feet placed on it (walking).
    #[arg(long)]
    terrain: bool,
    /// Walk (or run) at S m/s (walking).
    #[arg(long, value_name = "S", value_parser = finite, conflicts_with = "speed_ramp")]
    speed: Option<f32>,
    /// Ramp the speed from A to B m/s over the frames (walking).
    #[arg(long, value_name = "A:B", value_parser = ramp)]
    speed_ramp: Option<(f32, f32)>,
    /// Turn at D degrees per second, left positive (walking).
    #[arg(long, value_name = "D", value_parser = finite, allow_negative_numbers = true)]
    turn: Option<f32>,
    /// Cues "<seconds>:<name>[=<value>];…": speed (m/s), turn (°/s), or a parameter of the
    /// actor's state machine (a number, true/false, or bare for a trigger) (walking).
    #[arg(long, value_name = "CUES", value_parser = Script::parse)]
    script: Option<Script>,
    /// Print one JSON object per frame instead of the line: {"t","state","root","joints"}.
    #[arg(long)]
    jsonl: bool,
    /// Every transition by this mode: crossfade, inertialize or cut (walking).
    #[arg(long, value_name = "MODE", value_parser = transition_mode)]
    transition: Option<bevy_quat_anim::TransitionMode>,
    /// Open CLIP (a .qanim.ron file) in the keyframe editor (walking).
    #[arg(long, value_name = "CLIP")]
    edit: Option<PathBuf>,
    /// Run the editor's commands from FILE, one a line, without a window, and exit; with
    /// --screenshot, in the window, then take the screenshot (walking; needs --edit).
    #[arg(long, value_name = "FILE", requires = "edit")]
    edit_script: Option<PathBuf>,
    /// Where the edit script saves: its `save` lines, and once more when it ends (walking;
    /// needs --edit-script).
    #[arg(long, value_name = "OUT", requires = "edit_script")]
    save: Option<PathBuf>,
    /// The skeleton to play the take on: humanoid or cesium (mocap).
    #[arg(long, value_name = "TARGET")]
    on: Option<String>,
    /// A file to play (mocap: a BVH take; fox: a glTF file).
    #[arg(value_name = "FILE")]
    free: Vec<String>,
}

/// A finite number.
fn finite(text: &str) -> Result<f32, String> {
    text.parse::<f32>()
        .ok()
        .filter(|x| x.is_finite())
        .ok_or(format!("{text:?} is not a number"))
}

/// A transition mode by its name.
fn transition_mode(text: &str) -> Result<bevy_quat_anim::TransitionMode, String> {
    bevy_quat_anim::TransitionMode::ALL
        .into_iter()
        .find(|mode| mode.name() == text)
        .ok_or(format!(
            "{text:?} is not a transition mode (crossfade, inertialize or cut)"
        ))
}

/// `A:B`, two finite numbers.
fn ramp(text: &str) -> Result<(f32, f32), String> {
    let (a, b) = text
        .split_once(':')
        .ok_or(format!("{text:?} is not A:B (two speeds, e.g. 0.3:3)"))?;
    Ok((finite(a)?, finite(b)?))
}

/// The process's own arguments, [`parse`]d. `--help` prints the options and comes back as
/// a successful exit; a bad argument is printed to stderr with the usage and comes back as
/// the exit status 2 an example's `main` returns. A window or a screenshot without a display
/// says so in one line, with what to run instead, and exits with 2 too.
///
/// # Errors
/// The `AppExit` for `main` to return: success after `--help`, 2 for a bad argument or
/// no display.
pub fn from_env() -> Result<Args, AppExit> {
    let parsed = match Cli::try_parse() {
        Ok(cli) => Args::from(cli),
        Err(error) => {
            // Help and version go to stdout and succeed; errors list the usage on stderr.
            let _ = error.print();
            return Err(if error.use_stderr() {
                AppExit::from_code(2)
            } else {
                AppExit::Success
            });
        }
    };
    // A window and a screenshot both open one; winit would panic without a display. An
    // edit script opens none, unless a screenshot of its result is asked for.
    let edits_headless = parsed.edit_script.is_some() && parsed.mode == Mode::Window;
    if !matches!(parsed.mode, Mode::Headless { .. })
        && !edits_headless
        && let Some(message) = no_display(display_present())
    {
        eprintln!("{message}");
        return Err(AppExit::from_code(2));
    }
    Ok(parsed)
}

/// Whether the environment names a display a window can open on (X11 or Wayland).
fn display_present() -> bool {
    ["DISPLAY", "WAYLAND_DISPLAY"]
        .iter()
        .any(|name| std::env::var_os(name).is_some_and(|v| !v.is_empty()))
}

/// What a window example says where there is no display: one line, with what to run
/// instead (`None` where there is one).
#[must_use]
pub fn no_display(present: bool) -> Option<&'static str> {
    (!present).then_some(
        "no display (neither DISPLAY nor WAYLAND_DISPLAY is set): add --headless, or run \
         under xvfb-run -a -s \"-screen 0 1280x720x24\"",
    )
}

/// Parses `args` (without the program name).
///
/// # Errors
/// clap's message for an unknown option or a missing or malformed value; it lists the
/// usage.
pub fn parse(args: &[String]) -> Result<Args, String> {
    let line = std::iter::once("example").chain(args.iter().map(String::as_str));
    Cli::try_parse_from(line)
        .map(Args::from)
        .map_err(|e| e.to_string())
}

impl From<Cli> for Args {
    fn from(cli: Cli) -> Self {
        let mode = match (cli.headless, cli.screenshot) {
            (true, _) => Mode::Headless {
                frames: cli.frames.unwrap_or(120),
            },
            (false, Some(path)) => Mode::Screenshot {
                path,
                frames: cli.frames.unwrap_or(60),
            },
            (false, None) => Mode::Window,
        };
        Self {
            mode,
            free: cli.free,
            terrain: cli.terrain,
            on: cli.on,
            speed: cli.speed.map(|s| (s, s)).or(cli.speed_ramp),
            turn: cli.turn,
            script: cli.script,
            jsonl: cli.jsonl,
            transition: cli.transition,
            edit: cli.edit,
            edit_script: cli.edit_script,
            save: cli.save,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(line: &str) -> Vec<String> {
        line.split_whitespace().map(str::to_owned).collect()
    }

    #[test]
    fn modes_and_free_arguments() {
        assert_eq!(parse(&args("")).unwrap().mode, Mode::Window);
        assert_eq!(
            parse(&args("--headless --frames 7")).unwrap().mode,
            Mode::Headless { frames: 7 }
        );
        let shot = parse(&args("take.bvh --screenshot a.png --frames 3")).unwrap();
        assert_eq!(
            shot.mode,
            Mode::Screenshot {
                path: "a.png".into(),
                frames: 3
            }
        );
        assert_eq!(shot.free, ["take.bvh"]);
        assert!(parse(&args("--frames x")).is_err());
        assert_eq!(
            parse(&args("--headless --transition inertialize"))
                .unwrap()
                .transition,
            Some(bevy_quat_anim::TransitionMode::Inertialize)
        );
        let wrong = parse(&args("--transition blend")).unwrap_err();
        assert!(wrong.contains("crossfade, inertialize or cut"), "{wrong}");
        let on = parse(&args("--on cesium --headless")).unwrap();
        assert_eq!(on.on.as_deref(), Some("cesium"));
        assert!(parse(&args("--on")).is_err());
        assert!(parse(&args("--fast")).is_err());
        let steer = parse(&args("--headless --speed 1.5 --turn -45")).unwrap();
        assert_eq!((steer.speed, steer.turn), (Some((1.5, 1.5)), Some(-45.0)));
        let ramp = parse(&args("--speed-ramp 0.3:3")).unwrap();
        assert_eq!(ramp.speed, Some((0.3, 3.0)));
        assert!(parse(&args("--speed-ramp 3")).is_err());
        assert!(parse(&args("--speed fast")).is_err());
        assert!(parse(&args("--turn")).is_err());
        let edit = parse(&args(
            "--edit a.qanim.ron --edit-script s.txt --save b.qanim.ron",
        ))
        .unwrap();
        assert_eq!(edit.edit, Some("a.qanim.ron".into()));
        assert_eq!(edit.edit_script, Some("s.txt".into()));
        assert_eq!(edit.save, Some("b.qanim.ron".into()));
        assert!(parse(&args("--edit-script s.txt")).is_err(), "needs --edit");
        let error = parse(&args("--fast")).unwrap_err();
        assert!(
            error.contains("--fast") && error.contains("Usage"),
            "{error}"
        );
    }

    #[test]
    fn without_a_display_a_window_says_what_to_run_instead() {
        assert_eq!(no_display(true), None);
        let message = no_display(false).unwrap();
        assert!(message.contains("--headless") && message.contains("xvfb-run"));
        assert!(!message.contains('\n'), "one line");
    }
}
