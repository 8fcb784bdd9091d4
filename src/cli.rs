//! The command line the examples share: `--headless`, `--screenshot PATH`, `--frames N`,
//! `--terrain` (the walking example's uneven ground), `--on TARGET` (the skeleton the mocap
//! example plays its take on), and free arguments (a file to play).

use bevy::app::AppExit;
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
}

/// The process's own arguments, [`parse`]d. A bad one is printed to stderr and comes back as
/// the error exit an example's `main` returns.
///
/// # Errors
/// `AppExit::error()` for an unknown option or a missing or malformed value.
pub fn from_env() -> Result<Args, AppExit> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    parse(&args).map_err(|message| {
        eprintln!("{message}");
        AppExit::error()
    })
}

/// Parses `args` (without the program name).
///
/// # Errors
/// A message for an unknown option or a missing or malformed value.
pub fn parse(args: &[String]) -> Result<Args, String> {
    let mut frames = None;
    let mut screenshot = None;
    let mut headless = false;
    let mut terrain = false;
    let mut on = None;
    let mut free = Vec::new();
    let mut it = args.iter();
    while let Some(arg) = it.next() {
        match arg.as_str() {
            "--headless" => headless = true,
            "--terrain" => terrain = true,
            "--frames" => {
                let v = it.next().ok_or("--frames needs a number")?;
                frames = Some(
                    v.parse::<usize>()
                        .map_err(|e| format!("--frames {v}: {e}"))?,
                );
            }
            "--on" => on = Some(it.next().ok_or("--on needs a skeleton")?.clone()),
            "--screenshot" => {
                screenshot = Some(PathBuf::from(it.next().ok_or("--screenshot needs a path")?))
            }
            other if other.starts_with("--") => {
                return Err(format!(
                    "unknown option {other}: use --headless, --screenshot PATH, --frames N, --terrain, --on TARGET"
                ));
            }
            other => free.push(other.to_owned()),
        }
    }
    let mode = match (headless, screenshot) {
        (true, _) => Mode::Headless {
            frames: frames.unwrap_or(120),
        },
        (false, Some(path)) => Mode::Screenshot {
            path,
            frames: frames.unwrap_or(60),
        },
        (false, None) => Mode::Window,
    };
    Ok(Args {
        mode,
        free,
        terrain,
        on,
    })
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
        let on = parse(&args("--on cesium --headless")).unwrap();
        assert_eq!(on.on.as_deref(), Some("cesium"));
        assert!(parse(&args("--on")).is_err());
        assert!(parse(&args("--fast")).is_err());
    }
}
