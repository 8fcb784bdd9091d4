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

/// The command line: `--help` lists it.
#[derive(clap::Parser)]
#[command(about = "Plays the benchmark's Fox crowd headless and prints the median frame")]
struct Cli {
    /// How many Foxes.
    #[arg(default_value_t = 1_000)]
    skeletons: usize,
    /// How many frames are timed (after ten that settle).
    #[arg(default_value_t = 200, value_parser = clap::value_parser!(u32).range(1..))]
    frames: u32,
    /// Which engine plays them: quat_anim, bevy_animation or still.
    #[arg(default_value = "quat_anim", value_parser = engine)]
    engine: Engine,
}

/// An engine by its id.
fn engine(id: &str) -> Result<Engine, String> {
    Engine::ALL
        .into_iter()
        .find(|e| e.id() == id)
        .ok_or_else(|| format!("no engine {id:?} (quat_anim, bevy_animation or still)"))
}

fn main() -> ExitCode {
    let Cli {
        skeletons: count,
        frames,
        engine,
    } = <Cli as clap::Parser>::parse();
    let frames = frames as usize;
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
