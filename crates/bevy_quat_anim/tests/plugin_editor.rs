//! The editor in a headless app: the edited skeleton shows the session's pose (keyed or
//! only posed), a save writes the file, and whatever else plays the clip plays the saved one.
#![cfg(feature = "editor")]

mod common;

use bevy::prelude::*;
use bevy_quat_anim::debug::editor::{
    ClipEditor, ClipEditorPlugin, EditCommand, EditRig, EditSession, Joints,
};
use bevy_quat_anim::prelude::*;
use common::*;

const SKELETON: &str = "(joints: [
    (name: \"hip\", offset: (0.0, 1.0, 0.0)),
    (name: \"knee\", parent: \"hip\", offset: (0.0, -0.5, 0.0)),
    (name: \"ankle\", parent: \"knee\", offset: (0.0, -0.5, 0.0)),
])";

const CLIP: &str = "// a knee bending
(
    tracks: {
        \"knee\": (
            times: [0.0, 1.0],
            rotations: [
                Euler(order: ZYX, degrees: (0.0, 0.0, 0.0)),
                Euler(order: ZYX, degrees: (0.0, 0.0, 40.0)),
            ],
        ),
    },
)
";

/// The rotation of the joint called `name` under `root`.
fn joint_rotation(app: &mut App, root: Entity, name: &str) -> Quat {
    let mut joints = app
        .world_mut()
        .query::<(&Joint, &Transform, &bevy_quat_anim::PoseSlot)>();
    joints
        .iter(app.world())
        .find(|(j, _, slot)| j.name == name && slot.skeleton() == root)
        .map(|(_, t, _)| t.rotation)
        .expect("the joint is bound")
}

#[test]
fn the_skeleton_shows_the_session_and_a_save_reloads_the_clip() {
    let dir = asset_dir("editor_reload");
    std::fs::write(dir.join("knee.qanim.ron"), CLIP).unwrap();
    let mut app = file_app(&dir);
    app.add_plugins((bevy::input::InputPlugin, ClipEditorPlugin))
        .init_resource::<bevy_egui::input::EguiWantsInput>();
    let desc = SkeletonDesc::from_ron_str(SKELETON, "skeleton").unwrap();
    let handle: Handle<KeyframeClip> = app.world().resource::<AssetServer>().load("knee.qanim.ron");
    // One skeleton plays the clip from the asset server; the other is edited.
    let spawn = |app: &mut App, play: Option<Handle<KeyframeClip>>| {
        let mut commands = app.world_mut().commands();
        let mut clock = AnimationClock::default().with_time(0.5);
        clock.paused = true;
        let root = commands.spawn(clock).id();
        if let Some(play) = play {
            commands.entity(root).insert(PlayClip::new(play));
        }
        desc.spawn(&mut commands, root);
        app.world_mut().flush();
        root
    };
    let player = spawn(&mut app, Some(handle.clone()));
    let edited = spawn(&mut app, None);
    update_until(&mut app, "the clip's load", |app| {
        app.world()
            .resource::<Assets<KeyframeClip>>()
            .get(&handle)
            .is_some()
    });
    let file = dir.join("knee.qanim.ron");
    let session = EditSession::open_file(&file, EditRig::new(desc.rest_skeleton()), None).unwrap();
    let asset = Some(bevy::asset::AssetPath::from("knee.qanim.ron").into_owned());
    app.world_mut()
        .resource_mut::<ClipEditor>()
        .open(edited, session, asset);
    let apply = |app: &mut App, command: EditCommand| {
        let mut editor = app.world_mut().resource_mut::<ClipEditor>();
        editor.apply(command);
        assert_eq!(editor.status, "", "{:?}", editor.status);
    };
    apply(&mut app, EditCommand::Time(0.5));
    apply(&mut app, EditCommand::Select("knee".into()));
    apply(
        &mut app,
        EditCommand::Rotate {
            axis: 0,
            degrees: 30.0,
            space: Default::default(),
        },
    );
    step(&mut app, 3);
    // Posed, not keyed: the edited skeleton shows it, the file and the player do not.
    let expected = Quat::from_axis_angle(Vec3::X, (20.0f32 + 30.0).to_radians());
    let shown = joint_rotation(&mut app, edited, "knee");
    assert!(rotation_diff(shown, expected) < 1e-4, "{shown:?}");
    let played = joint_rotation(&mut app, player, "knee");
    assert!(rotation_diff(played, Quat::from_axis_angle(Vec3::X, 20f32.to_radians())) < 1e-4);
    // Keyed and saved: the file has the key, and the player, reloaded, plays it.
    apply(&mut app, EditCommand::SetKey(Joints::Selected));
    app.world_mut()
        .resource_mut::<ClipEditor>()
        .apply(EditCommand::Save(None));
    let saved = std::fs::read_to_string(&file).unwrap();
    assert!(
        saved.contains("Euler(order: ZYX, degrees: (0.000, 0.000, 50.000)),"),
        "{saved}"
    );
    assert!(
        saved.starts_with("// a knee bending\n"),
        "the comment is kept"
    );
    update_until(&mut app, "the reload", |app| {
        let played = joint_rotation(app, player, "knee");
        rotation_diff(played, expected) < 1e-4
    });
    let editor = app.world().resource::<ClipEditor>();
    assert!(editor.status.starts_with("saved"), "{}", editor.status);
    assert!(!editor.session().unwrap().is_dirty());
}
