//! Real captured motion through the plugin, on three skeletons side by side: a BVH take (by
//! default the CMU walk, `data::CMU_WALK`, read where it lies:
//! `../shared/data/mocap/cmu_131_01.bvh` beside the workspace or under the folder in
//! `QUAT_ANIM_DATA`) on its own capsule skeleton, retargeted offline onto the walking actor
//! (a clip made once, feet locked or free, chosen in the panel), and retargeted live onto
//! Khronos' CesiumMan (`data::CESIUM_MAN`, its pose copied from the take's skeleton every
//! frame). The animation panel's character menu chooses which one it drives; its clip menu
//! offers the take as captured, keyframe-reduced, and (once compressed, in a second or two)
//! compressed at 0.01 cm, its compressed keys played as they are, with its size. The
//! "Retarget" window gives each target's figures and CesiumMan's foot locking.
//!
//! ```text
//! cargo run --release --example mocap [-- FILE.bvh]
//! cargo run --release --example mocap -- --screenshot docs/mocap.png --frames 240
//! cargo run --release --example mocap -- --headless --frames 600 [--on humanoid|cesium]
//! ```
//!
//! Headless, it prints the walking example's line per 60 fps frame for the skeleton `--on`
//! names (the take's own without it): `t=… root=(x, y, z) left_foot=(x, y, z)
//! right_foot=(x, y, z)`, metres, `root` being the hips (the joint the take moves), the feet
//! the ankles. CMU takes are in CMU units: the skeleton is scaled by 0.056444 to metres.
//! CesiumMan: © Cesium, CC BY 4.0.

use bevy::asset::AssetPath;
use bevy::prelude::*;
use bevy::tasks::{AsyncComputeTaskPool, Task, futures::check_ready};
use bevy::world_serialization::WorldAssetRoot;
use bevy_egui::{EguiContexts, EguiPrimaryContextPass, egui};
use bevy_quat_anim::debug::panel::{AnimationPanel, PanelCharacter};
use bevy_quat_anim::prelude::*;
use bevy_quat_anim::quat_anim::compress::{CompressionReport, CompressionSettings};
use bevy_quat_anim::quat_anim::retarget::{FootLock, Retarget};
use bevy_quat_anim::retarget::RetargetFrom;
use bevy_quat_anim_workspace::body::{bone_capsule, bones};
use bevy_quat_anim_workspace::cli::{self, Mode};
use bevy_quat_anim_workspace::compression::{REDUCE_DEGREES, REDUCE_METRES};
use bevy_quat_anim_workspace::data::{CESIUM_MAN, CMU_WALK};
use bevy_quat_anim_workspace::mocap::{
    ACTOR_SKELETON, Figures, Played, Take, Target, figures, load_take, retargeted_clip,
    retargeted_frames, run_headless,
};
use bevy_quat_anim_workspace::orbit_camera::OrbitCamera;
use bevy_quat_anim_workspace::screenshot::run_rendering;
use bevy_quat_anim_workspace::stage::{example_app_with_sources, folder_and_file, spawn_stage};
use std::sync::Arc;

/// How far apart the three stand, across the take's walk (metres along x).
const SPACING: f32 = 1.5;

/// A target's figures, with and without foot locking.
struct TargetFigures {
    name: &'static str,
    scale: f32,
    locked: Figures,
    free: Figures,
}

/// What the window shows: the take, the actor's clips, CesiumMan's retarget and file.
#[derive(Resource)]
struct Scene {
    take: Take,
    actor_locked: KeyframeClip,
    actor_free: KeyframeClip,
    cesium: Option<(AssetPath<'static>, Arc<Retarget>)>,
    figures: Vec<TargetFigures>,
    /// Which character the panel drives first (`--on`).
    first: usize,
}

// Loading the take and the targets, each failure reported where it happens.
fn main() -> AppExit {
    let parsed = match cli::from_env() {
        Ok(parsed) => parsed,
        Err(exit) => return exit,
    };
    let path = match CMU_WALK.locate(parsed.free.first().map(String::as_str)) {
        Ok(path) => path,
        Err(missing) => return missing.exit(),
    };
    let take = match std::fs::read_to_string(&path)
        .map_err(|e| e.to_string())
        .and_then(|text| load_take(&text))
    {
        Ok((take, warnings)) => {
            for warning in warnings {
                eprintln!("warning: {}: {warning}", path.display());
            }
            take
        }
        Err(message) => {
            eprintln!("{}: {message}", path.display());
            return AppExit::error();
        }
    };
    let needs_cesium = parsed.on.as_deref() == Some("cesium");
    let cesium = match CESIUM_MAN.locate(None) {
        Ok(path) => match std::fs::read(&path)
            .map_err(|e| e.to_string())
            .and_then(|bytes| Target::cesium(&bytes))
        {
            Ok(target) => Some((path, target)),
            Err(message) => {
                eprintln!("{}: {message}", path.display());
                return AppExit::error();
            }
        },
        Err(missing) if needs_cesium => return missing.exit(),
        Err(missing) => {
            eprintln!("{missing}; the take plays on two skeletons");
            None
        }
    };
    let first = match parsed.on.as_deref() {
        None => 0,
        Some("humanoid") => 1,
        Some("cesium") => 2,
        Some(other) => {
            eprintln!("--on {other}: the take plays --on humanoid or --on cesium");
            return AppExit::error();
        }
    };
    let result = match parsed.mode {
        Mode::Headless { frames } => {
            let label = path
                .file_stem()
                .map_or_else(String::new, |s| s.to_string_lossy().into_owned());
            let jsonl = parsed.jsonl.then_some(label.as_str());
            headless(&take, first, cesium.map(|(_, t)| t), (frames, jsonl))
        }
        mode => return window(take, cesium, first, mode),
    };
    match result {
        Ok(()) => AppExit::Success,
        Err(message) => {
            eprintln!("{message}");
            AppExit::error()
        }
    }
}

/// Prints the chosen skeleton's line per frame (with `jsonl`, its JSON object, the take's
/// name as its state).
fn headless(
    take: &Take,
    on: usize,
    cesium: Option<Target>,
    (frames, jsonl): (usize, Option<&str>),
) -> Result<(), String> {
    let played = match (on, cesium) {
        (0, _) => Played::own(take),
        (1, _) => Played::retargeted(take, &Target::actor())?,
        (_, Some(cesium)) => Played::retargeted(take, &cesium)?,
        (_, None) => return Err("CesiumMan is not there".into()),
    };
    for record in run_headless(&played, frames)? {
        match jsonl {
            Some(label) => println!("{}", record.jsonl(label)),
            None => println!("{record}"),
        }
    }
    Ok(())
}

/// Retargets onto `target` with and without locking and measures both.
fn measure(take: &Take, target: &Target, retarget: &Retarget) -> Result<TargetFigures, String> {
    let mut out = [None, None];
    for (slot, lock) in out.iter_mut().zip([Some(FootLock::default()), None]) {
        let (sources, targets) = retargeted_frames(take, retarget, lock.as_ref())?;
        *slot = Some(figures(take, target, &sources, &targets));
    }
    let [Some(locked), Some(free)] = out else {
        unreachable!("both measured")
    };
    Ok(TargetFigures {
        name: target.name,
        scale: retarget.scale(),
        locked,
        free,
    })
}

fn window(
    take: Take,
    cesium: Option<(std::path::PathBuf, Target)>,
    first: usize,
    mode: Mode,
) -> AppExit {
    let prepared = (|| -> Result<Scene, String> {
        let actor = Target::actor();
        let retarget = actor.retarget(&take).map_err(|e| e.to_string())?;
        let clip = |lock: Option<&FootLock>| {
            retargeted_clip(&take, &retarget, lock).map_err(|e| e.to_string())
        };
        let (actor_locked, actor_free) = (clip(Some(&FootLock::default()))?, clip(None)?);
        let mut figures = vec![measure(&take, &actor, &retarget)?];
        let cesium = match &cesium {
            Some((path, target)) => {
                let retarget = target.retarget(&take).map_err(|e| e.to_string())?;
                figures.push(measure(&take, target, &retarget)?);
                let (_, file) = folder_and_file(path);
                let asset = AssetPath::from(file).with_source("cesium");
                Some((asset, Arc::new(retarget)))
            }
            None => None,
        };
        Ok(Scene {
            take,
            actor_locked,
            actor_free,
            cesium,
            figures,
            first,
        })
    })();
    let scene = match prepared {
        Ok(scene) => scene,
        Err(message) => {
            eprintln!("{message}");
            return AppExit::error();
        }
    };
    let folder = cesium.as_ref().map(|(path, _)| folder_and_file(path).0);
    let sources: Vec<(&'static str, &std::path::Path)> =
        folder.iter().map(|f| ("cesium", f.as_path())).collect();
    let mut app = example_app_with_sources("bevy_quat_anim: motion capture, retargeted", &sources);
    app.insert_resource(scene)
        .add_systems(Startup, setup)
        .add_systems(Update, offer_compressed_take)
        .add_systems(EguiPrimaryContextPass, retarget_window);
    run_rendering(app, mode)
}

/// The take on its way to compression, and the skeleton that plays the take.
#[derive(Resource)]
struct CompressingTake {
    task: Option<Task<Result<(KeyframeClip, CompressionReport), String>>>,
    skeleton: Entity,
}

/// Adds the compressed take to the clip menu of every character that plays the take once
/// it is ready, its size against the raw take's in the label.
fn offer_compressed_take(
    mut compressing: ResMut<CompressingTake>,
    mut clips: ResMut<Assets<KeyframeClip>>,
    mut panel: ResMut<AnimationPanel>,
) {
    let Some(done) = compressing.task.as_mut().and_then(check_ready) else {
        return;
    };
    compressing.task = None;
    let (clip, report) = match done {
        Ok(done) => done,
        Err(message) => {
            warn!("the take did not compress: {message}");
            return;
        }
    };
    let label = format!(
        "compressed ({:.1} KB of {:.0} KB, {:.1}:1, worst {:.3} cm)",
        report.compressed_bytes as f32 / 1000.0,
        report.raw_bytes as f32 / 1000.0,
        report.ratio(),
        report.worst_error * 100.0,
    );
    info!("the clip menu offers the take {label}");
    let handle = clips.add(clip);
    let skeleton = compressing.skeleton;
    for character in panel.characters.iter_mut().filter(|c| c.root == skeleton) {
        character.clips.push((label.clone(), handle.clone()));
    }
    if panel.target == Some(skeleton) {
        panel.clips.push((label, handle));
    }
}

/// Materials of the capsule skeletons.
struct Body {
    bone: Handle<StandardMaterial>,
    joint: Handle<StandardMaterial>,
    sphere: Handle<Mesh>,
}

/// Spawns `desc` under `root` as spheres at the joints and capsules along the bones.
fn spawn_capsules(
    commands: &mut Commands,
    meshes: &mut Assets<Mesh>,
    body: &Body,
    desc: &SkeletonDesc,
    root: Entity,
) -> Vec<Entity> {
    desc.spawn_with(commands, root, |joint, entity| {
        entity.insert(Visibility::default());
        let mut parts = vec![(
            body.sphere.clone(),
            body.joint.clone(),
            Transform::default(),
        )];
        for offset in bones(desc, joint) {
            if let Some((mesh, at)) = bone_capsule(meshes, offset, 0.022) {
                parts.push((mesh, body.bone.clone(), at));
            }
        }
        entity.with_children(|children| {
            for (mesh, material, at) in parts {
                children.spawn((Mesh3d(mesh), MeshMaterial3d(material), at));
            }
        });
    })
}

// The scene, one character after another, in the order they stand on the board.
fn setup(
    mut commands: Commands,
    scene: Res<Scene>,
    server: Res<AssetServer>,
    mut clips: ResMut<Assets<KeyframeClip>>,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<StandardMaterial>>,
    mut panel: ResMut<AnimationPanel>,
) {
    let take = &scene.take;
    let original = take.clip.clone();
    // The compressed take joins the clip menu when it is ready (a second or two).
    let (clip, rest) = (original.clone(), take.rest.clone());
    let compressing = AsyncComputeTaskPool::get().spawn(async move {
        clip.compress(&rest, &CompressionSettings::default())
            .map_err(|e| e.to_string())
    });
    let reduced = original.reduce(REDUCE_DEGREES.to_radians(), REDUCE_METRES);
    let take_clips = vec![
        (
            format!("original ({} keys)", original.key_count()),
            clips.add(original),
        ),
        (
            format!("reduced {REDUCE_DEGREES}° ({} keys)", reduced.key_count()),
            clips.add(reduced),
        ),
    ];
    let actor_clips = vec![
        (
            "retargeted, feet locked".to_owned(),
            clips.add(scene.actor_locked.clone()),
        ),
        (
            "retargeted, feet free".to_owned(),
            clips.add(scene.actor_free.clone()),
        ),
    ];
    let material = |materials: &mut Assets<StandardMaterial>, color: Color| {
        materials.add(StandardMaterial {
            base_color: color,
            perceptual_roughness: 0.6,
            ..default()
        })
    };
    let body = |materials: &mut Assets<StandardMaterial>, meshes: &mut Assets<Mesh>, color| Body {
        bone: material(materials, color),
        joint: material(materials, Color::srgb(0.15, 0.15, 0.18)),
        sphere: meshes.add(Sphere::new(0.025)),
    };
    let at = |slot: f32| Transform::from_xyz(slot * SPACING, 0.0, 0.0);

    let source = commands
        .spawn((
            PlayClip::new(take_clips[0].1.clone()),
            at(0.0),
            Visibility::default(),
        ))
        .id();
    let source_body = body(&mut materials, &mut meshes, Color::srgb(0.85, 0.55, 0.3));
    let source_joints = spawn_capsules(
        &mut commands,
        &mut meshes,
        &source_body,
        &take.skeleton,
        source,
    );

    let actor = commands
        .spawn((
            PlayClip::new(actor_clips[0].1.clone()),
            at(1.0),
            Visibility::default(),
        ))
        .id();
    let actor_body = body(&mut materials, &mut meshes, Color::srgb(0.35, 0.6, 0.85));
    let actor_desc = SkeletonDesc::from_ron_str(ACTOR_SKELETON, "humanoid.skeleton.ron")
        .expect("the actor's skeleton parses");
    spawn_capsules(&mut commands, &mut meshes, &actor_body, &actor_desc, actor);

    let mut characters = vec![
        PanelCharacter {
            name: "the take's own skeleton".into(),
            root: source,
            clips: take_clips,
            plot_joint: "LeftKnee".into(),
        },
        PanelCharacter {
            name: "humanoid (retargeted clip)".into(),
            root: actor,
            clips: actor_clips,
            plot_joint: "l_shin".into(),
        },
    ];
    if let Some((asset, retarget)) = &scene.cesium {
        let cesium = commands
            .spawn((
                WorldAssetRoot(server.load(GltfAssetLabel::Scene(0).from_asset(asset.clone()))),
                RetargetFrom::new(source, retarget.clone()),
                at(-1.0),
            ))
            .id();
        // Live: CesiumMan plays what the take's skeleton plays, so the panel drives that.
        characters.push(PanelCharacter {
            name: "CesiumMan (live, follows the take)".into(),
            root: source,
            clips: characters[0].clips.clone(),
            plot_joint: "LeftKnee".into(),
        });
        commands.entity(cesium).insert(Name::new("CesiumMan"));
    }
    commands.insert_resource(CompressingTake {
        task: Some(compressing),
        skeleton: source,
    });
    let first = characters
        .get(scene.first)
        .unwrap_or(&characters[0])
        .clone();
    panel.drive(&first, None);
    panel.characters = characters;
    commands.spawn((
        Camera3d::default(),
        OrbitCamera {
            follow: source_joints.first().copied(),
            // Off to the left of the three, so they stand clear of the panel's windows.
            focus: Vec3::new(-2.6, -0.35, 0.9),
            yaw: 0.35,
            pitch: 0.22,
            distance: 7.5,
        },
        Transform::default(),
    ));
    spawn_stage(&mut commands, &mut meshes, &mut materials, -8..8, -8..8);
}

/// Each target's figures; CesiumMan's live foot locking and which of its feet are pinned.
fn retarget_window(
    mut contexts: EguiContexts,
    scene: Res<Scene>,
    mut live: Query<&mut RetargetFrom>,
) -> Result {
    egui::Window::new("Retarget")
        .default_pos([10.0, 520.0])
        .show(contexts.ctx_mut()?, |ui| {
            for f in &scene.figures {
                ui.strong(format!("{} (scale {:.3})", f.name, f.scale));
                ui.label(format!(
                    "stance slide: {:.1} cm locked, {:.1} cm free ({} stances)",
                    f.locked.slide * 100.0,
                    f.free.slide * 100.0,
                    f.locked.stances
                ));
                // Rounding's −0.0 (a sole a micrometre under) reads as 0.
                let sole = f.locked.lowest_sole * 100.0;
                let sole = if sole.abs() < 0.05 { 0.0 } else { sole };
                ui.label(format!(
                    "bone directions: mean cosine {:.4}; lowest sole {sole:.1} cm",
                    f.locked.mean_cosine,
                ));
            }
            for mut from in &mut live {
                let mut locking = from.lock.is_some();
                if ui
                    .checkbox(&mut locking, "CesiumMan: lock feet (live)")
                    .changed()
                {
                    from.lock = locking.then(FootLock::default);
                }
                let [left, right] = from.pinned();
                let pin = |p: bool| if p { "pinned" } else { "free" };
                ui.label(format!(
                    "left foot {}, right foot {}",
                    pin(left),
                    pin(right)
                ));
            }
        });
    Ok(())
}
