//! Real captured motion through the plugin: a BVH take (by default the CMU walk,
//! `data::CMU_WALK`, read where it lies: `../shared/data/mocap/cmu_131_01.bvh` beside the
//! workspace or under the folder in `QUAT_ANIM_DATA`) on a capsule skeleton, at its real frame rate and scale, with the
//! animation panel and a choice between the original and a reduced clip.
//!
//! ```text
//! cargo run --release --example mocap [-- FILE.bvh]
//! cargo run --release --example mocap -- --screenshot docs/mocap.png --frames 240
//! ```
//!
//! CMU takes are in CMU units: the skeleton is scaled by 0.056444 to metres.

use bevy::prelude::*;
use bevy_quat_anim::bvh::{clip_from_bvh, skeleton_from_bvh};
use bevy_quat_anim::panel::AnimationPanel;
use bevy_quat_anim::prelude::*;
use bevy_quat_anim::quat_anim::Interpolation;
use bevy_quat_anim::quat_anim::bvh::Bvh;
use bevy_quat_anim_workspace::body::{bone_capsule, bones};
use bevy_quat_anim_workspace::cli;
use bevy_quat_anim_workspace::data::CMU_WALK;
use bevy_quat_anim_workspace::orbit_camera::OrbitCamera;
use bevy_quat_anim_workspace::screenshot::run_rendering;
use bevy_quat_anim_workspace::stage::{example_app, spawn_stage};
use std::path::Path;

/// CMU units to metres.
const CMU_SCALE: f32 = 0.056444;
/// The reduced clip's tolerances: half a degree, half a centimetre.
const REDUCE_DEGREES: f32 = 0.5;
const REDUCE_METRES: f32 = 0.005;

#[derive(Resource)]
struct Take {
    skeleton: SkeletonDesc,
    clips: Vec<(String, KeyframeClip)>,
}

fn main() -> AppExit {
    let parsed = match cli::from_env() {
        Ok(parsed) => parsed,
        Err(exit) => return exit,
    };
    let path = match CMU_WALK.locate(parsed.free.first().map(String::as_str)) {
        Ok(path) => path,
        Err(missing) => return missing.exit(),
    };
    let take = match load_take(&path) {
        Ok(take) => take,
        Err(message) => {
            eprintln!("{}: {message}", path.display());
            return AppExit::error();
        }
    };
    let mut app = example_app(format!("bevy_quat_anim: {}", path.display()));
    app.insert_resource(take).add_systems(Startup, setup);
    run_rendering(app, parsed.mode)
}

fn load_take(path: &Path) -> Result<Take, String> {
    let text = std::fs::read_to_string(path).map_err(|e| e.to_string())?;
    let (bvh, warnings) =
        Bvh::parse_with_warnings(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    for warning in warnings {
        eprintln!("warning: {}: {warning}", path.display());
    }
    let skeleton = skeleton_from_bvh(&bvh, CMU_SCALE);
    let original =
        clip_from_bvh(&bvh, CMU_SCALE, Interpolation::Slerp).map_err(|e| e.to_string())?;
    let reduced = original.reduce(REDUCE_DEGREES.to_radians(), REDUCE_METRES);
    let clips = vec![
        (
            format!("original ({} keys)", original.key_count()),
            original.clone(),
        ),
        (
            format!("reduced {REDUCE_DEGREES}° ({} keys)", reduced.key_count()),
            reduced,
        ),
    ];
    Ok(Take { skeleton, clips })
}

fn setup(
    mut commands: Commands,
    take: Res<Take>,
    mut clips: ResMut<Assets<KeyframeClip>>,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<StandardMaterial>>,
    mut panel: ResMut<AnimationPanel>,
) {
    let handles: Vec<(String, Handle<KeyframeClip>)> = take
        .clips
        .iter()
        .map(|(name, clip)| (name.clone(), clips.add(clip.clone())))
        .collect();
    let root = commands
        .spawn((
            PlayClip::new(handles[0].1.clone()),
            Transform::default(),
            Visibility::default(),
        ))
        .id();
    let bone = materials.add(StandardMaterial {
        base_color: Color::srgb(0.85, 0.55, 0.3),
        perceptual_roughness: 0.6,
        ..default()
    });
    let dark = materials.add(StandardMaterial {
        base_color: Color::srgb(0.15, 0.15, 0.18),
        ..default()
    });
    let sphere = meshes.add(Sphere::new(0.025));
    let desc = &take.skeleton;
    let joints = desc.spawn_with(&mut commands, root, |joint, entity| {
        entity.insert(Visibility::default());
        let mut parts: Vec<(Handle<Mesh>, Handle<StandardMaterial>, Transform)> =
            vec![(sphere.clone(), dark.clone(), Transform::default())];
        for offset in bones(desc, joint) {
            if let Some((mesh, at)) = bone_capsule(&mut meshes, offset, 0.022) {
                parts.push((mesh, bone.clone(), at));
            }
        }
        entity.with_children(|children| {
            for (mesh, material, at) in parts {
                children.spawn((Mesh3d(mesh), MeshMaterial3d(material), at));
            }
        });
    });
    panel.target = Some(root);
    panel.clips = handles;
    panel.plot_joint = "LeftKnee".into();
    commands.spawn((
        Camera3d::default(),
        OrbitCamera {
            follow: joints.first().copied(),
            focus: Vec3::ZERO,
            yaw: 0.9,
            pitch: 0.15,
            distance: 4.0,
        },
        Transform::default(),
    ));
    spawn_stage(&mut commands, &mut meshes, &mut materials, -8..8, -8..8);
}
