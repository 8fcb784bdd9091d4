//! Plays the benchmark's Fox crowd headless for a fixed number of frames, whole frames with
//! transform propagation as `crowd_frame` times them, and prints the median frame: a driver
//! for profilers, which criterion's harness (it builds every crowd before filtering) buries
//! in setup.
//!
//! ```sh
//! cargo run --release --example crowd_profile -- [SKELETONS] [FRAMES] [quat_anim|bevy_animation|still]
//! cargo run --release --example crowd_profile -- 1000 200 --switching state_machine|hand_layers|bevy_transitions
//! cargo run --release --example crowd_profile -- 1000 200 --transitioning one_clip|inertialize|crossfade|cut
//! cargo run --release --example crowd_profile -- 1000 200 --layers additive_over_3_joints|masked_override_over_a_leg|four_layers
//! ```
//!
//! Defaults: 1 000 Foxes, 200 frames, this plugin. Ten frames settle first (binding, the first
//! propagation). Under cachegrind, which counts instructions exactly and so compares two
//! builds without this machine's drift, a frame's count is the difference of two runs
//! (BENCHMARKS.md has the recipe).

use bevy_quat_anim::TransitionMode;
use bevy_quat_anim_workspace::crowd::{
    Engine, FOX_STATES, Layering, Switching, crowd_app, fox, fox_with, switching_crowd_app,
    transitioning_crowd_app,
};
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
    /// Instead, the switching crowd of `crowd_state_machine` (Survey, Walk, Run at random
    /// times, without propagation), driven by state_machine, hand_layers or bevy_transitions.
    #[arg(long, value_parser = switching, conflicts_with = "transitioning")]
    switching: Option<Switching>,
    /// Instead, the crowd of `crowd_transition_paired` (a state machine per Fox, the whole
    /// frame): one_clip, or every Fox in a transition by inertialize, crossfade or cut.
    #[arg(long, value_parser = transitioning)]
    transitioning: Option<(Option<TransitionMode>, &'static str)>,
    /// With the default crowd: a layer stack over every Fox's walk (`crowd_layers_paired`'s).
    #[arg(long, value_parser = layering, conflicts_with_all = ["switching", "transitioning"])]
    layers: Option<Layering>,
    /// With --transitioning: every how many frames each Fox switches (the transitions' length
    /// in frames at 60 fps).
    #[arg(long, default_value_t = 18)]
    every: u32,
}

/// A transitioning crowd's mode by its name.
fn transitioning(id: &str) -> Result<(Option<TransitionMode>, &'static str), String> {
    match id {
        "one_clip" => Ok((None, "one clip")),
        "inertialize" => Ok((Some(TransitionMode::Inertialize), "inertializing")),
        "crossfade" => Ok((Some(TransitionMode::Crossfade), "crossfading")),
        "cut" => Ok((Some(TransitionMode::Cut), "cutting")),
        _ => Err(format!(
            "no mode {id:?} (one_clip, inertialize, crossfade or cut)"
        )),
    }
}

/// A layer stack by its id.
fn layering(id: &str) -> Result<Layering, String> {
    let ids = Layering::ALL.map(Layering::id).join(", ");
    Layering::ALL
        .into_iter()
        .find(|l| l.id() == id)
        .ok_or_else(|| format!("no layer stack {id:?} ({ids})"))
}

/// A switching crowd's driver by its id.
fn switching(id: &str) -> Result<Switching, String> {
    Switching::ALL
        .into_iter()
        .find(|s| s.id() == id)
        .ok_or_else(|| format!("no driver {id:?} (state_machine, hand_layers or bevy_transitions)"))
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
        switching,
        transitioning,
        layers,
        every,
    } = <Cli as clap::Parser>::parse();
    let frames = frames as usize;
    let path = match FOX.locate(None) {
        Ok(path) => path,
        Err(missing) => {
            eprintln!("{missing}");
            return ExitCode::from(2);
        }
    };
    let built = match (switching, transitioning) {
        (None, None) => fox(&path).map(|(rig, clip)| {
            let (mut app, _) = crowd_app(engine, count, true, &rig, &clip);
            if let Some(stack) = layers {
                stack.add(&mut app, &rig, &clip);
            }
            (app, layers.map_or(engine.id(), Layering::id))
        }),
        (Some(driver), _) => fox_with(&path, FOX_STATES).map(|(rig, clips)| {
            (
                switching_crowd_app(driver, count, &rig, &clips).0,
                driver.id(),
            )
        }),
        (None, Some((mode, id))) => fox_with(&path, FOX_STATES).map(|(rig, clips)| {
            let app = transitioning_crowd_app((mode, every), count, &rig, &clips);
            (app, id)
        }),
    };
    let (mut app, id) = match built {
        Ok(built) => built,
        Err(e) => {
            eprintln!("{e}");
            return ExitCode::FAILURE;
        }
    };
    // A transitioning crowd settles longer: every Fox well into its switching.
    let settle = if transitioning.is_some() { 40 } else { SETTLE };
    for _ in 0..settle {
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
        id,
        times[frames / 2],
        times[frames / 10],
        times[frames * 9 / 10],
    );
    ExitCode::SUCCESS
}
