//! Rewrites the walking actor's clips, `assets/clips/{walk,run,jump,idle}.qanim.ron`, from the
//! gait model in `src/gait.rs` and the skeleton in `assets/skeletons/`.
//!
//! `cargo run --example author_clips`

use bevy_quat_anim::SkeletonDesc;
use bevy_quat_anim_workspace::gait;
use bevy_quat_anim_workspace::walking::{ASSETS, IDLE, JUMP, RUN, SKELETON, WALK};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = format!("{ASSETS}/{SKELETON}");
    let skeleton = SkeletonDesc::from_ron_str(&std::fs::read_to_string(&path)?, &path)?;
    for (name, (text, worst_miss)) in [
        (WALK, gait::walk_clip(&skeleton)),
        (RUN, gait::run_clip(&skeleton)),
        (JUMP, gait::jump_clip(&skeleton)),
    ] {
        if worst_miss > 1e-4 {
            return Err(format!(
                "{name}: the gait model asks the legs to reach {worst_miss} m too far"
            )
            .into());
        }
        std::fs::write(format!("{ASSETS}/{name}"), text)?;
    }
    std::fs::write(format!("{ASSETS}/{IDLE}"), gait::idle_clip(&skeleton))?;
    println!("wrote {ASSETS}/{WALK}, {ASSETS}/{RUN}, {ASSETS}/{JUMP} and {ASSETS}/{IDLE}");
    Ok(())
}
