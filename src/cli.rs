//! The command line the examples share: `--headless`, `--screenshot PATH`, `--frames N`,
//! `--terrain` (the walking example's uneven ground), `--speed S`, `--speed-ramp A:B` and
//! `--turn D` (how the walking example steers its actor), `--on TARGET` (the skeleton the
//! mocap example plays its take on), and free arguments (a file to play).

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
    /// `--speed S` (m/s): the speed at the first and last frame, equal; `--speed-ramp A:B`:
    /// from A to B.
    pub speed: Option<(f32, f32)>,
    /// `--turn D`: degrees per second, left positive.
    pub turn: Option<f32>,
}

/// A number after `option`, or a message naming both.
fn number(option: &str, value: Option<&String>) -> Result<f32, String> {
    let v = value.ok_or(format!("{option} needs a number"))?;
    v.parse::<f32>()
        .ok()
        .filter(|x| x.is_finite())
        .ok_or(format!("{option} {v}: not a number"))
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
    let (mut speed, mut turn) = (None, None);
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
            "--speed" => {
                let s = number("--speed", it.next())?;
                speed = Some((s, s));
            }
            "--speed-ramp" => {
                let v = it.next().ok_or("--speed-ramp needs A:B")?;
                let (a, b) = v
                    .split_once(':')
                    .ok_or(format!("--speed-ramp {v}: not A:B"))?;
                let (a, b) = (a.to_owned(), b.to_owned());
                speed = Some((
                    number("--speed-ramp", Some(&a))?,
                    number("--speed-ramp", Some(&b))?,
                ));
            }
            "--turn" => turn = Some(number("--turn", it.next())?),
            "--screenshot" => {
                screenshot = Some(PathBuf::from(it.next().ok_or("--screenshot needs a path")?))
            }
            other if other.starts_with("--") => {
                return Err(format!(
                    "unknown option {other}: use --headless, --screenshot PATH, --frames N, --terrain, \
                     --speed S, --speed-ramp A:B, --turn D, --on TARGET"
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
        speed,
        turn,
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
        let steer = parse(&args("--headless --speed 1.5 --turn -45")).unwrap();
        assert_eq!((steer.speed, steer.turn), (Some((1.5, 1.5)), Some(-45.0)));
        let ramp = parse(&args("--speed-ramp 0.3:3")).unwrap();
        assert_eq!(ramp.speed, Some((0.3, 3.0)));
        assert!(parse(&args("--speed-ramp 3")).is_err());
        assert!(parse(&args("--speed fast")).is_err());
        assert!(parse(&args("--turn")).is_err());
    }
}
