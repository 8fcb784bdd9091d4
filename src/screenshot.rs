//! `--screenshot PATH --frames N` for the examples: render N frames at a fixed 1/60 s step
//! once a clip is playing, save the window as a PNG, exit.

use bevy::prelude::*;
use bevy::render::view::screenshot::{Screenshot, ScreenshotCaptured, save_to_disk};
use bevy::time::TimeUpdateStrategy;
use bevy_quat_anim::PlayClip;
use std::path::PathBuf;
use std::time::Duration;

/// Takes the screenshot.
pub struct ScreenshotPlugin {
    /// Where the PNG goes.
    pub path: PathBuf,
    /// How many frames after the first clip starts.
    pub frames: usize,
}

/// Runs `app` as `mode` asks of an example that only renders: in a window, or taking a
/// screenshot; `--headless` is refused with a message.
pub fn run_rendering(mut app: App, mode: crate::cli::Mode) -> AppExit {
    match mode {
        crate::cli::Mode::Screenshot { path, frames } => {
            app.add_plugins(ScreenshotPlugin { path, frames });
        }
        crate::cli::Mode::Headless { .. } => {
            eprintln!("--headless is the walking example's; this one renders (try --screenshot)");
            return AppExit::error();
        }
        crate::cli::Mode::Window => {}
    }
    app.run()
}

#[derive(Resource)]
struct ScreenshotPlan {
    path: PathBuf,
    frames: usize,
    frame: usize,
    saved: bool,
}

impl Plugin for ScreenshotPlugin {
    fn build(&self, app: &mut App) {
        // A fixed step, so frame N shows the pose at N/60 s whatever the renderer's speed.
        app.insert_resource(TimeUpdateStrategy::ManualDuration(Duration::from_secs_f64(
            1.0 / 60.0,
        )))
        .insert_resource(ScreenshotPlan {
            path: self.path.clone(),
            frames: self.frames,
            frame: 0,
            saved: false,
        })
        .add_systems(Update, take_screenshot);
    }
}

fn take_screenshot(
    mut commands: Commands,
    mut plan: ResMut<ScreenshotPlan>,
    players: Query<(), With<PlayClip>>,
    mut exit: MessageWriter<AppExit>,
) {
    if players.is_empty() {
        return; // Count frames from when something plays.
    }
    plan.frame += 1;
    if plan.frame == plan.frames.max(1) {
        if let Some(dir) = plan.path.parent() {
            let _ = std::fs::create_dir_all(dir);
        }
        let mut save = save_to_disk(plan.path.clone());
        commands.spawn(Screenshot::primary_window()).observe(
            move |captured: On<ScreenshotCaptured>, mut plan: ResMut<ScreenshotPlan>| {
                save(captured);
                plan.saved = true;
            },
        );
    }
    if plan.saved {
        exit.write(AppExit::Success);
    } else if plan.frame > plan.frames + 600 {
        error!("the screenshot {} was not captured", plan.path.display());
        exit.write(AppExit::error());
    }
}
