//! User curves in play: sampled into the root's `ClipCurves` at the clock's time, and
//! blended through a crossfade, override and additive layers and masks by the pose's own
//! rule, each value checked against that rule worked out here from the tracks themselves.

mod common;

use bevy::prelude::*;
use bevy_quat_anim::prelude::*;
use bevy_quat_anim::quat_anim::{FloatTrack, Vec3Interpolation};
use common::*;

/// A curve rising linearly from `from` to `to` over 2 s.
fn ramp(from: f32, to: f32) -> FloatTrack {
    FloatTrack::scalar(vec![0.0, 2.0], vec![from, to], Vec3Interpolation::Linear).unwrap()
}

/// A clip of one curve, `name`, 2 s long.
fn curve_clip(name: &str, track: FloatTrack) -> KeyframeClip {
    KeyframeClip::new().with_curve(CurveTarget::Curve(name.into()), track)
}

fn add(app: &mut App, clip: KeyframeClip) -> Handle<KeyframeClip> {
    app.world_mut()
        .resource_mut::<Assets<KeyframeClip>>()
        .add(clip)
}

fn curve(app: &App, root: Entity, name: &str) -> Option<f32> {
    app.world().get::<ClipCurves>(root).unwrap().get(name)
}

fn clock_time(app: &App, root: Entity) -> f32 {
    app.world().get::<AnimationClock>(root).unwrap().time
}

#[test]
fn a_curve_plays_at_the_clocks_time() {
    let mut app = app();
    let track = ramp(0.0, 4.0);
    let (root, _) = spawn_playing(&mut app, curve_clip("left_foot_ik", track.clone()));
    for _ in 0..3 {
        step(&mut app, 20);
        let t = clock_time(&app, root);
        let want = track.sample_first(t);
        let got = curve(&app, root, "left_foot_ik").unwrap();
        assert!((got - want).abs() < 1e-6, "{got} vs {want} at {t} s");
        assert!(t > 0.0 && got > 0.0);
    }
    assert_eq!(curve(&app, root, "nothing"), None);
    let curves = app.world().get::<ClipCurves>(root).unwrap();
    assert_eq!(
        curves.iter().map(|(n, _)| n).collect::<Vec<_>>(),
        ["left_foot_ik"]
    );
}

#[test]
fn layers_blend_curves_as_they_blend_joints() {
    let mut app = app();
    let (base_track, over_track, lean_track) = (ramp(0.0, 2.0), ramp(10.0, 10.0), ramp(1.0, 3.0));
    let base = add(&mut app, curve_clip("ik", base_track.clone()));
    let over = add(&mut app, curve_clip("ik", over_track.clone()));
    let lean = add(&mut app, curve_clip("ik", lean_track.clone()));
    // Only in a layer: the base has no such curve.
    let only = add(&mut app, curve_clip("blink", ramp(1.0, 1.0)));
    let play = PlayClip::new(base)
        .with_layer(ClipLayer::new(over).with_weight(0.25))
        .with_additive(lean, 0.5)
        .with_layer(ClipLayer::new(only).with_weight(0.05));
    let root = app.world_mut().spawn(play).id();
    step(&mut app, 30);
    let t = clock_time(&app, root);
    // The additive layer runs on its own clock.
    let lean_time = {
        let play = app.world().get::<PlayClip>(root).unwrap();
        let clock = app.world().get::<AnimationClock>(root).unwrap();
        play.layers[1].time(clock)
    };
    let (b, o, l) = (
        base_track.sample_first(t),
        over_track.sample_first(t),
        lean_track.sample_first(lean_time),
    );
    // The override takes 0.25 of the base; the additive adds half its value.
    let want = 0.25 * o + 0.75 * b + 0.5 * l;
    let got = curve(&app, root, "ik").unwrap();
    assert!((got - want).abs() < 1e-5, "{got} vs {want} at {t} s");
    // A weight of 0.05, below the threshold 0.1: the default (0) makes up the rest.
    let blink = curve(&app, root, "blink").unwrap();
    assert!((blink - 0.5).abs() < 1e-6, "{blink}");
}

#[test]
fn a_masked_layer_plays_a_curve_only_where_its_mask_names_it() {
    let mut app = app();
    let base = add(&mut app, curve_clip("ik", ramp(0.0, 0.0)));
    let over = KeyframeClip::new()
        .with_curve(CurveTarget::Curve("ik".into()), ramp(8.0, 8.0))
        .with_curve(CurveTarget::Curve("other".into()), ramp(8.0, 8.0));
    let over = add(&mut app, over);
    let mask = LayerMask::new().with("ik", 0.5).with("left_arm", 1.0);
    let play = PlayClip::new(base).with_layer(ClipLayer::new(over).with_mask(mask));
    let root = app.world_mut().spawn(play).id();
    step(&mut app, 5);
    // Half of "ik" over the base's 0; "other" is not in the mask: nothing plays it.
    assert!((curve(&app, root, "ik").unwrap() - 4.0).abs() < 1e-6);
    assert_eq!(curve(&app, root, "other"), Some(0.0));
}

#[test]
fn a_crossfade_blends_the_clip_fading_out_with_the_new_one() {
    let mut app = app();
    let (from_track, to_track) = (ramp(0.0, 2.0), ramp(5.0, 5.0));
    let from = add(&mut app, curve_clip("ik", from_track.clone()));
    let to = add(&mut app, curve_clip("ik", to_track.clone()));
    let root = app.world_mut().spawn(PlayClip::new(from)).id();
    step(&mut app, 20);
    app.world_mut()
        .get_mut::<PlayClip>(root)
        .unwrap()
        .crossfade_to(to, 1.0);
    let mut seen = 0;
    for _ in 0..8 {
        step(&mut app, 6);
        let blend = app.world().get::<ClipBlend>(root).unwrap();
        let Some((w, from_time)) = blend.crossfade_weight().zip(blend.fading_time()) else {
            continue;
        };
        let t = clock_time(&app, root);
        let want = w * to_track.sample_first(t) + (1.0 - w) * from_track.sample_first(from_time);
        let got = curve(&app, root, "ik").unwrap();
        assert!((got - want).abs() < 1e-5, "{got} vs {want} at weight {w}");
        seen += 1;
    }
    assert!(seen >= 3, "{seen} frames of the crossfade checked");
    step(&mut app, 60);
    assert!(
        (curve(&app, root, "ik").unwrap() - 5.0).abs() < 1e-6,
        "the new clip's, after"
    );
}

#[test]
fn curves_are_read_from_ron_and_bad_ones_are_refused_where_they_are() {
    let text = r#"(
    tracks: {},
    curves: {
        "left_foot_ik": (times: [0.0, 0.5, 1.0], values: [1.0, 0.0, 1.0]),
    },
    morph_weights: {
        "face": (times: [0.0, 1.0], values: [[0.0, 1.0], [1.0, 0.0]], interpolation: Step),
    },
)"#;
    let clip = KeyframeClip::from_ron_str(text, "walk.qanim.ron").unwrap();
    let ik = clip
        .curve(&CurveTarget::Curve("left_foot_ik".into()))
        .unwrap();
    assert_eq!(ik.sample_first(0.25), 0.5);
    let face = clip
        .curve(&CurveTarget::MorphWeights("face".into()))
        .unwrap();
    assert_eq!(
        (face.width(), face.values()),
        (2, &[0.0, 1.0, 1.0, 0.0][..])
    );
    assert_eq!(clip.duration(), 1.0);
    let unsorted = text.replace("[0.0, 0.5, 1.0]", "[0.0, 1.0, 0.5]");
    let error = KeyframeClip::from_ron_str(&unsorted, "walk.qanim.ron").unwrap_err();
    assert_eq!(error.line, 4, "{error}");
    assert!(
        error.message.contains("curve \"left_foot_ik\"") && error.message.contains("time 2"),
        "{error}"
    );
    let ragged = text.replace("[1.0, 0.0]]", "[1.0]]");
    let error = KeyframeClip::from_ron_str(&ragged, "walk.qanim.ron").unwrap_err();
    assert!(
        error.to_string().starts_with("walk.qanim.ron:7:"),
        "{error}"
    );
    assert!(
        error.message.contains("morph weights of \"face\""),
        "{error}"
    );
}
