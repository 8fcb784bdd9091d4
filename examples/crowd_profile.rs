//! Plays the benchmark's Fox crowd headless for a fixed number of frames, whole frames with
//! transform propagation as `crowd_frame` times them, and prints the median frame: a driver
//! for profilers, which criterion's harness (it builds every crowd before filtering) buries
//! in setup.
//!
//! ```sh
//! cargo run --release --example crowd_profile -- [SKELETONS] [FRAMES] [quat_anim|bevy_animation|still]
//! ```
//!
//! Defaults: 1 000 Foxes, 200 frames, this plugin. Ten frames settle first (binding, the first
//! propagation). Under cachegrind, which counts instructions exactly and so compares two
//! builds without this machine's drift, a frame's count is the difference of two runs
//! (BENCHMARKS.md has the recipe).

use bevy_quat_anim_workspace::crowd::{Engine, crowd_app, fox};
use bevy_quat_anim_workspace::data::FOX;
use std::process::ExitCode;
use std::time::Instant;

/// Frames played before any is timed.
const SETTLE: usize = 10;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let number = |i: usize, default: usize| match args.get(i) {
        None => Ok(default),
        Some(a) => a
            .parse::<usize>()
            .map_err(|_| format!("not a count: {a:?}")),
    };
    let engine = match args.get(2).map(String::as_str) {
        None => Ok(Engine::QuatAnim),
        Some(id) => Engine::ALL
            .into_iter()
            .find(|e| e.id() == id)
            .ok_or_else(|| format!("no engine {id:?} (quat_anim, bevy_animation or still)")),
    };
    let (count, frames, engine) = match (number(0, 1_000), number(1, 200), engine) {
        (Ok(c), Ok(f), Ok(e)) if f > 0 => (c, f, e),
        (Err(e), ..) | (_, Err(e), _) | (.., Err(e)) => {
            eprintln!("{e}");
            return ExitCode::from(2);
        }
        _ => {
            eprintln!("FRAMES must be at least 1");
            return ExitCode::from(2);
        }
    };
    let path = match FOX.locate(None) {
        Ok(path) => path,
        Err(missing) => {
            eprintln!("{missing}");
            return ExitCode::from(2);
        }
    };
    let (rig, clip) = match fox(&path) {
        Ok(fox) => fox,
        Err(e) => {
            eprintln!("{e}");
            return ExitCode::FAILURE;
        }
    };
    let (mut app, _) = crowd_app(engine, count, true, &rig, &clip);
    for _ in 0..SETTLE {
        app.update();
    }
    let mut times: Vec<f64> = (0..frames)
        .map(|_| {
            let start = Instant::now();
            app.update();
            start.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    times.sort_by(f64::total_cmp);
    println!(
        "{} Foxes, {}: median frame {:.3} ms (10th-90th percentile {:.3}-{:.3} ms, {frames} frames)",
        count,
        engine.id(),
        times[frames / 2],
        times[frames / 10],
        times[frames * 9 / 10],
    );
    ExitCode::SUCCESS
}
