//! glTF clips as assets: `GltfClips` loaded by type beside Bevy's glTF loader, from a `.glb`,
//! from a `.gltf` with its buffer in an external `.bin` (a name with a space, percent-encoded)
//! or in a base64 `data:` URI; hot reload of a labelled clip; errors that name the buffer.
//! The `.gltf` files are made here, in a temporary folder, from the Fox's own GLB.

// The plugin's own test support: one headless app for both crates' suites.
#[path = "../crates/bevy_quat_anim/tests/common/mod.rs"]
mod common;

use base64::Engine as _;
use bevy::asset::LoadState;
use bevy::prelude::*;
use bevy_quat_anim::import::gltf::{GltfAnimated, GltfClips, GltfImportError, clips_from_gltf};
use bevy_quat_anim::prelude::*;
use bevy_quat_anim_workspace::data::FOX;
use common::*;

/// A GLB's JSON chunk (parsed) and its binary chunk.
fn split_glb(glb: &[u8]) -> (serde_json::Value, Vec<u8>) {
    let u32_at = |at: usize| u32::from_le_bytes(glb[at..at + 4].try_into().unwrap()) as usize;
    let json_len = u32_at(12);
    let json = serde_json::from_slice(&glb[20..20 + json_len]).unwrap();
    let bin_at = 20 + json_len;
    let bin_len = u32_at(bin_at);
    (json, glb[bin_at + 8..bin_at + 8 + bin_len].to_vec())
}

/// The Fox as a `.gltf` whose buffer has the given URI.
fn fox_gltf(glb: &[u8], uri: &str) -> String {
    let (mut json, _) = split_glb(glb);
    json["buffers"][0]["uri"] = serde_json::Value::from(uri);
    json.to_string()
}

/// Updates until `handle` has loaded (or failed), failing the test after a generous wait.
fn wait_for(app: &mut App, handle: &Handle<GltfClips>) {
    update_until(app, "the load", |app| {
        let state = app.world().resource::<AssetServer>().load_state(handle);
        state.is_loaded() || state.is_failed()
    });
}

/// The clip of animation `name` of the loaded `file`.
fn clip_named(app: &App, file: &Handle<GltfClips>, name: &str) -> Option<Handle<KeyframeClip>> {
    let files = app.world().resource::<Assets<GltfClips>>();
    files.get(file)?.get(name).cloned()
}

/// The loaded clips by name, cloned out of the app.
fn loaded(app: &App, handle: &Handle<GltfClips>) -> Vec<(String, KeyframeClip)> {
    let world = app.world();
    let clips = world.resource::<Assets<KeyframeClip>>();
    world
        .resource::<Assets<GltfClips>>()
        .get(handle)
        .expect("loaded")
        .clips
        .iter()
        .map(|(name, h)| (name.clone(), clips.get(h).expect("its clip").clone()))
        .collect()
}

#[test]
fn a_glb_and_gltf_files_with_external_or_embedded_buffers_load_the_same_clips() {
    let Some(glb) = FOX.read_for_test() else {
        return;
    };
    let expected = clips_from_gltf(&glb).unwrap();
    let (_, bin) = split_glb(&glb);
    let dir = asset_dir("gltf-forms");
    std::fs::write(dir.join("Fox.glb"), &glb).unwrap();
    std::fs::write(dir.join("fox data.bin"), &bin).unwrap();
    std::fs::write(dir.join("external.gltf"), fox_gltf(&glb, "fox%20data.bin")).unwrap();
    let data_uri = format!(
        "data:application/octet-stream;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(&bin)
    );
    let embedded = fox_gltf(&glb, &data_uri);
    std::fs::write(dir.join("embedded.gltf"), &embedded).unwrap();
    // From bytes too: the data URI decodes, the external file is refused with its name.
    assert_eq!(clips_from_gltf(embedded.as_bytes()).unwrap(), expected);
    let external = fox_gltf(&glb, "fox%20data.bin");
    match clips_from_gltf(external.as_bytes()) {
        Err(GltfImportError::Buffer { index: 0, uri, .. }) => assert_eq!(uri, "fox data.bin"),
        other => panic!("{other:?}"),
    }

    let mut app = file_app(&dir);
    let server = app.world().resource::<AssetServer>().clone();
    for file in ["Fox.glb", "external.gltf", "embedded.gltf"] {
        let handle: Handle<GltfClips> = server.load(file);
        wait_for(&mut app, &handle);
        assert_eq!(loaded(&app, &handle), expected, "{file}");
        // Each clip is a labelled sub-asset, the animation's name its label.
        let walk = clip_named(&app, &handle, "Walk");
        let labelled = walk.unwrap().path().map(|p| p.label().map(str::to_owned));
        assert_eq!(labelled, Some(Some("Walk".to_owned())), "{file}");
    }
}

#[test]
fn a_loaded_clip_plays_and_hot_reloads() {
    let Some(glb) = FOX.read_for_test() else {
        return;
    };
    let (mut json, bin) = split_glb(&glb);
    let dir = asset_dir("gltf-reload");
    std::fs::write(dir.join("fox.bin"), &bin).unwrap();
    json["buffers"][0]["uri"] = "fox.bin".into();
    std::fs::write(dir.join("fox.gltf"), json.to_string()).unwrap();
    let mut app = file_app(&dir);
    let server = app.world().resource::<AssetServer>().clone();
    let handle: Handle<GltfClips> = server.load("fox.gltf");
    wait_for(&mut app, &handle);
    let walk = clip_named(&app, &handle, "Walk").unwrap();
    let duration = |app: &App| {
        app.world()
            .resource::<Assets<KeyframeClip>>()
            .get(&walk)
            .unwrap()
            .duration()
    };
    assert!((duration(&app) - 0.7083).abs() < 1e-3);
    let root = app.world_mut().spawn(PlayClip::new(walk.clone())).id();
    let hip = app
        .world_mut()
        .spawn((Joint::new("b_Hip_01"), ChildOf(root)))
        .id();
    step(&mut app, 3);
    assert!(app.world().get::<PoseSlot>(hip).unwrap().is_bound());
    let bindings = app.world().get::<SkeletonPose>(root).unwrap().bindings();

    // The edit: the animation called Walk is now the run's (the two names swapped).
    let names = ["Walk", "Run"].map(|n| {
        json["animations"]
            .as_array()
            .unwrap()
            .iter()
            .position(|a| a["name"] == n)
            .unwrap()
    });
    json["animations"][names[0]]["name"] = "Run".into();
    json["animations"][names[1]]["name"] = "Walk".into();
    std::fs::write(dir.join("fox.gltf"), json.to_string()).unwrap();
    server.reload("fox.gltf");
    update_until(&mut app, "the reload to reach the labelled clip", |app| {
        (duration(app) - 1.1583).abs() < 1e-3
    });
    step(&mut app, 2);
    assert!(
        app.world().get::<SkeletonPose>(root).unwrap().bindings() > bindings,
        "rebound"
    );
}

#[test]
fn a_missing_buffer_fails_the_load_naming_it_and_the_app_runs_on() {
    let Some(glb) = FOX.read_for_test() else {
        return;
    };
    let dir = asset_dir("gltf-missing");
    std::fs::write(dir.join("fox.gltf"), fox_gltf(&glb, "nowhere.bin")).unwrap();
    std::fs::write(dir.join("broken.glb"), b"glTF not really").unwrap();
    let mut app = file_app(&dir);
    let server = app.world().resource::<AssetServer>().clone();
    for (file, says) in [
        ("fox.gltf", "buffer 0 (nowhere.bin)"),
        ("broken.glb", "not a valid glTF"),
    ] {
        let handle: Handle<GltfClips> = server.load(file);
        wait_for(&mut app, &handle);
        let state = server.load_state(&handle);
        let LoadState::Failed(error) = state else {
            panic!("{file}: {state:?}");
        };
        let message = error.to_string();
        assert!(
            message.contains(file) && message.contains(says),
            "{message}"
        );
    }
    step(&mut app, 3);
}

/// A stand-in for the spawned scene: the Fox's nodes by name under `root`, flat.
fn spawn_nodes(app: &mut App, root: Entity, names: &[&'static str]) -> Vec<Entity> {
    names
        .iter()
        .map(|n| app.world_mut().spawn((Name::new(*n), ChildOf(root))).id())
        .collect()
}

#[test]
fn gltf_animated_binds_the_scene_when_it_arrives_and_plays_the_named_clip() {
    let Some(glb) = FOX.read_for_test() else {
        return;
    };
    let dir = asset_dir("gltf-animated");
    std::fs::write(dir.join("Fox.glb"), &glb).unwrap();
    let mut app = file_app(&dir);
    let server = app.world().resource::<AssetServer>().clone();
    let file: Handle<GltfClips> = server.load("Fox.glb");
    let root = app
        .world_mut()
        .spawn(GltfAnimated::new(file.clone(), "Walk"))
        .id();
    let missing = app
        .world_mut()
        .spawn(GltfAnimated::new(file.clone(), "Dance"))
        .id();
    wait_for(&mut app, &file);
    step(&mut app, 3);
    // No scene yet: nothing bound, nothing played.
    assert!(!app.world().get::<GltfAnimated>(root).unwrap().is_bound());
    assert!(app.world().get::<PlayClip>(root).is_none());

    let names = [
        "root",
        "b_Root_00",
        "b_Hip_01",
        "b_Spine01_02",
        "not_animated",
    ];
    let nodes = spawn_nodes(&mut app, root, &names);
    spawn_nodes(&mut app, missing, &names);
    step(&mut app, 3);
    let world = app.world();
    assert!(world.get::<GltfAnimated>(root).unwrap().is_bound());
    let walk = world
        .resource::<Assets<GltfClips>>()
        .get(&file)
        .unwrap()
        .get("Walk")
        .unwrap()
        .clone();
    assert_eq!(world.get::<PlayClip>(root).unwrap().clip, walk);
    let clip = world
        .resource::<Assets<KeyframeClip>>()
        .get(&walk)
        .unwrap()
        .clone();
    for (node, name) in nodes.iter().zip(names) {
        assert_eq!(
            world.get::<Joint>(*node).is_some(),
            clip.track(name).is_some(),
            "{name}"
        );
    }
    // The hip plays the walk at the clock's time.
    let hip = nodes[2];
    let t = world.get::<AnimationClock>(root).unwrap().time;
    let want = to_bevy(clip.track("b_Hip_01").unwrap().rotation.sample(t));
    let got = world.get::<Transform>(hip).unwrap().rotation;
    assert!(rotation_diff(got, want) < 1e-5, "{got} vs {want} at {t}");
    // An animation the file lacks: joints bound, nothing plays, the app runs on.
    assert!(world.get::<GltfAnimated>(missing).unwrap().is_bound());
    assert!(world.get::<PlayClip>(missing).is_none());
    step(&mut app, 3);
}
