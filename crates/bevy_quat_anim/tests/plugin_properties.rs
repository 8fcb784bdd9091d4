//! Property tracks: any reflected component's `f32`, `Vec3`, `Quat` or `Color` field on a
//! named entity under the root, played at the clock's time and blended through layers by the
//! pose's rule (a rotation by nlerp, not added to), each value checked against that rule
//! worked out here from the keys; files naming what is not there are refused at the line and
//! column, and an entity that is not there yet is bound when it comes.

mod common;

use bevy::prelude::*;
use bevy_quat_anim::prelude::*;
use bevy_quat_anim::property;
use bevy_quat_anim::quat_anim::{FloatTrack, Vec3Interpolation};
use common::*;

/// A lamp: what a property clip dims and tints.
#[derive(Component, Reflect, Clone, Debug, Default)]
#[reflect(Component)]
struct Lamp {
    intensity: f32,
    tint: Color,
    flicker: u32,
}

/// The app, the lamp type registered for reflection.
fn lamp_app() -> App {
    let mut app = app();
    app.register_type::<Lamp>();
    app
}

fn read_clip(app: &App, text: &str) -> Result<KeyframeClip, bevy_quat_anim::ClipFormatError> {
    let types = app.world().resource::<AppTypeRegistry>().read();
    KeyframeClip::from_ron_str_checked(text, "lamp.qanim.ron", Some(&types))
}

const CLIP: &str = r#"(
    duration: 2.0,
    tracks: {},
    properties: [
        (entity: "lamp", component: "Lamp", field: "intensity",
         times: [0.0, 2.0], values: [100.0, 300.0]),
        (entity: "lamp", component: "Lamp", field: "tint",
         times: [0.0, 2.0], values: [[1.0, 0.0, 0.0, 1.0], [0.0, 0.0, 1.0, 1.0]]),
        (entity: "door", component: "Transform", field: "rotation",
         times: [0.0, 2.0], rotations: [Euler(order: YXZ, degrees: (0.0, 0.0, 0.0)),
                                         Euler(order: YXZ, degrees: (90.0, 0.0, 0.0))]),
        (entity: "door", component: "Transform", field: "translation",
         times: [0.0, 2.0], values: [[0.0, 0.0, 0.0], [2.0, 4.0, 6.0]]),
    ],
)"#;

/// The lamp and the door under `root`.
fn spawn_props(app: &mut App, root: Entity) -> (Entity, Entity) {
    let world = app.world_mut();
    let lamp = world
        .spawn((Name::new("lamp"), Lamp::default(), ChildOf(root)))
        .id();
    let door = world
        .spawn((Name::new("door"), Transform::default(), ChildOf(root)))
        .id();
    (lamp, door)
}

#[test]
fn every_kind_of_field_plays_at_the_clocks_time() {
    let mut app = lamp_app();
    let clip = read_clip(&app, CLIP).unwrap();
    let (root, _) = spawn_playing(&mut app, clip);
    let (lamp, door) = spawn_props(&mut app, root);
    step(&mut app, 30);
    let t = app.world().get::<AnimationClock>(root).unwrap().time;
    let u = t / 2.0;
    let l = app.world().get::<Lamp>(lamp).unwrap();
    assert!(
        (l.intensity - (100.0 + 200.0 * u)).abs() < 1e-3,
        "{} at {t}",
        l.intensity
    );
    let tint = l.tint.to_linear();
    assert!(
        (tint.red - (1.0 - u)).abs() < 1e-5 && (tint.blue - u).abs() < 1e-5,
        "{tint:?}"
    );
    // The rotation: the keys' nlerp, 0° to 90° about y.
    let (a, b) = (Quat::IDENTITY, Quat::from_rotation_y(90f32.to_radians()));
    let want = (a * (1.0 - u) + b * u).normalize();
    let d = app.world().get::<Transform>(door).unwrap();
    assert!(
        d.rotation.angle_between(want) < 1e-4,
        "{:?} vs {want:?}",
        d.rotation
    );
    assert!(d.translation.distance(Vec3::new(2.0, 4.0, 6.0) * u) < 1e-4);
    assert!(t > 0.0 && l.intensity > 100.0);
}

#[test]
fn layers_blend_fields_and_an_additive_layer_adds_to_all_but_a_rotation() {
    let mut app = lamp_app();
    let still = |value: f32| FloatTrack::scalar(vec![0.0], vec![value], Vec3Interpolation::Linear);
    let intensity = || property!("lamp", Lamp, intensity);
    let turned = |degrees: f32| {
        let q = Quat::from_rotation_y(degrees.to_radians());
        FloatTrack::new(
            vec![0.0],
            4,
            q.to_array().to_vec(),
            Vec3Interpolation::Linear,
        )
        .unwrap()
    };
    let rotation = || property!("door", Transform, rotation);
    let clip = |lamp: f32, door: f32| {
        KeyframeClip::new()
            .with_duration(1.0)
            .with_curve(intensity(), still(lamp).unwrap())
            .with_curve(rotation(), turned(door))
    };
    let mut clips = app.world_mut().resource_mut::<Assets<KeyframeClip>>();
    let (base, over, lean) = (
        clips.add(clip(100.0, 0.0)),
        clips.add(clip(300.0, 80.0)),
        clips.add(clip(10.0, 40.0)),
    );
    let play = PlayClip::new(base)
        .with_layer(ClipLayer::new(over).with_weight(0.25))
        .with_additive(lean, 0.5);
    let root = app.world_mut().spawn(play).id();
    let (lamp, door) = spawn_props(&mut app, root);
    step(&mut app, 3);
    // 0.25 of 300 over 0.75 of 100, plus half of 10.
    let got = app.world().get::<Lamp>(lamp).unwrap().intensity;
    assert!(
        (got - (0.25 * 300.0 + 0.75 * 100.0 + 5.0)).abs() < 1e-3,
        "{got}"
    );
    // The rotations' nlerp at those shares; the additive rotation leaves it.
    let (a, b) = (Quat::IDENTITY, Quat::from_rotation_y(80f32.to_radians()));
    let want = (a * 0.75 + b * 0.25).normalize();
    let d = app.world().get::<Transform>(door).unwrap().rotation;
    assert!(d.angle_between(want) < 1e-4, "{d:?} vs {want:?}");
}

#[test]
fn fields_that_are_not_there_are_refused_where_they_are_written() {
    let app = lamp_app();
    let cases = [
        (
            "component: \"Lamp\", field: \"intensity\"",
            "component: \"Lump\", field: \"intensity\"",
            "unknown component \"Lump\"",
        ),
        (
            "field: \"intensity\"",
            "field: \"brightness\"",
            "has no field \"brightness\"",
        ),
        (
            "field: \"intensity\"",
            "field: \"flicker\"",
            "properties animate f32, Vec3, Quat and Color",
        ),
        (
            "values: [100.0, 300.0]",
            "values: [[1.0, 2.0], [3.0, 4.0]]",
            "takes 1 floats a key",
        ),
    ];
    for (from, to, says) in cases {
        let text = CLIP.replacen(from, to, 1);
        let error = read_clip(&app, &text).unwrap_err();
        assert_eq!(error.line, 5, "{error}");
        assert!(error.message.contains(says), "{error}");
        assert!(
            error.to_string().starts_with("lamp.qanim.ron:5:"),
            "{error}"
        );
    }
}

#[test]
fn an_entity_that_comes_later_is_bound_and_one_despawned_is_let_go() {
    let mut app = lamp_app();
    let clip = read_clip(&app, CLIP).unwrap();
    let (root, _) = spawn_playing(&mut app, clip);
    step(&mut app, 5);
    let (lamp, door) = spawn_props(&mut app, root);
    step(&mut app, 5);
    let l = app.world().get::<Lamp>(lamp).unwrap().intensity;
    assert!(l > 100.0, "{l}");
    app.world_mut().entity_mut(door).despawn();
    step(&mut app, 5);
    assert!(
        app.world().get::<Lamp>(lamp).unwrap().intensity > l,
        "the lamp plays on"
    );
}

#[test]
fn the_asset_loader_checks_properties_against_the_apps_types() {
    use bevy_quat_anim::clip::load_error_message;
    let dir = asset_dir("properties-loader");
    let text = CLIP.replacen("field: \"intensity\"", "field: \"brightness\"", 1);
    std::fs::write(dir.join("lamp.qanim.ron"), text).unwrap();
    std::fs::write(dir.join("good.qanim.ron"), CLIP).unwrap();
    let mut app = file_app(&dir);
    app.register_type::<Lamp>();
    let server = app.world().resource::<AssetServer>().clone();
    let bad: Handle<KeyframeClip> = server.load("lamp.qanim.ron");
    let good: Handle<KeyframeClip> = server.load("good.qanim.ron");
    update_until(&mut app, "both loads to end", |app| {
        let server = app.world().resource::<AssetServer>();
        server.load_state(&bad).is_failed() && server.load_state(&good).is_loaded()
    });
    let bevy::asset::LoadState::Failed(error) = server.load_state(&bad) else {
        panic!("{:?}", server.load_state(&bad))
    };
    let message = load_error_message(&error);
    assert!(
        message.starts_with("lamp.qanim.ron:5:") && message.contains("no field \"brightness\""),
        "{message}"
    );
    let clips = app.world().resource::<Assets<KeyframeClip>>();
    assert_eq!(clips.get(&good).unwrap().curves().len(), 4);
}
