//! The Khronos InterpolationTest (STEP, LINEAR and CUBICSPLINE on translation, rotation and
//! scale) imported as clips: every sampled value equals the glTF specification's formula
//! (Appendix C, "Animation Sampler Interpolation Modes") computed here, in f64, from the
//! file's own accessors read independently of the importer; and a scale track plays into
//! `Transform::scale`.

// The plugin's own test support: one headless app for both crates' suites.
#[path = "../crates/bevy_quat_anim/tests/common/mod.rs"]
mod common;

use bevy::prelude::*;
use bevy_quat_anim::CurveTarget;
use bevy_quat_anim::import::gltf::{clips_from_gltf, node_name};
use bevy_quat_anim::prelude::*;
use bevy_quat_anim_workspace::data::{ANIMATED_MORPH_CUBE, INTERPOLATION_TEST};
use common::*;
use gltf::animation::Interpolation as Mode;
use gltf::animation::util::ReadOutputs;

/// One channel as the file stores it: key times, and per key the value's components (for
/// CUBICSPLINE: in-tangent, value, out-tangent, in that order, as the specification lays out).
struct Channel {
    node: String,
    path: gltf::animation::Property,
    mode: Mode,
    times: Vec<f64>,
    outputs: Vec<Vec<f64>>,
}

fn channels(bytes: &[u8]) -> Vec<(String, Channel)> {
    let file = gltf::Gltf::from_slice(bytes).unwrap();
    // A GLB's binary chunk, or the one base64 buffer of a file written here.
    let decoded = file
        .document
        .buffers()
        .next()
        .and_then(|b| match b.source() {
            gltf::buffer::Source::Uri(uri) => {
                use base64::Engine as _;
                let data = uri.split_once(',')?.1;
                base64::engine::general_purpose::STANDARD.decode(data).ok()
            }
            gltf::buffer::Source::Bin => None,
        });
    let blob = file.blob.as_deref().or(decoded.as_deref());
    let mut out = Vec::new();
    for animation in file.document.animations() {
        for channel in animation.channels() {
            let reader = channel.reader(|_| blob);
            let keys = reader.read_inputs().unwrap().len();
            let times = reader.read_inputs().unwrap().map(f64::from).collect();
            let outputs: Vec<Vec<f64>> = match reader.read_outputs().unwrap() {
                ReadOutputs::Translations(v) | ReadOutputs::Scales(v) => v
                    .map(|c| c.iter().map(|&x| f64::from(x)).collect())
                    .collect(),
                ReadOutputs::Rotations(v) => v
                    .into_f32()
                    .map(|c| c.iter().map(|&x| f64::from(x)).collect())
                    .collect(),
                // One row per output element: a key's weights (for CUBICSPLINE its in-tangents,
                // weights and out-tangents, three rows a key), one per target.
                ReadOutputs::MorphTargetWeights(v) => {
                    let flat: Vec<f64> = v.into_f32().map(f64::from).collect();
                    let rows = if channel.sampler().interpolation() == Mode::CubicSpline {
                        3 * keys
                    } else {
                        keys
                    };
                    flat.chunks(flat.len() / rows)
                        .map(<[f64]>::to_vec)
                        .collect()
                }
            };
            out.push((
                animation.name().unwrap().to_owned(),
                Channel {
                    node: node_name(&channel.target().node()),
                    path: channel.target().property(),
                    mode: channel.sampler().interpolation(),
                    times,
                    outputs,
                },
            ));
        }
    }
    out
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// The specification's value of `channel` at `t` (clamped to the keys).
fn spec_value(channel: &Channel, t: f64) -> Vec<f64> {
    let cubic = channel.mode == Mode::CubicSpline;
    let value = |k: usize| {
        if cubic {
            channel.outputs[3 * k + 1].clone()
        } else {
            channel.outputs[k].clone()
        }
    };
    let times = &channel.times;
    let last = times.len() - 1;
    if t <= times[0] {
        return value(0);
    }
    if t >= times[last] {
        return value(last);
    }
    let k = times.iter().rposition(|&tk| tk <= t).unwrap();
    let td = times[k + 1] - times[k];
    let u = (t - times[k]) / td;
    let rotation = channel.path == gltf::animation::Property::Rotation;
    let (v0, v1) = (value(k), value(k + 1));
    let mix =
        |a: f64, b: f64| -> Vec<f64> { v0.iter().zip(&v1).map(|(x, y)| a * x + b * y).collect() };
    match channel.mode {
        Mode::Step => v0,
        Mode::Linear if !rotation => mix(1.0 - u, u),
        Mode::Linear => {
            // a = arccos(|d|), s = d / |d|: sin(a(1−u))/sin(a)·v₀ + s·sin(au)/sin(a)·v₁.
            let d = dot(&v0, &v1);
            let a = d.abs().min(1.0).acos();
            let s = d.signum();
            if a < 1e-9 {
                return mix(1.0 - u, s * u);
            }
            mix((a * (1.0 - u)).sin() / a.sin(), s * (a * u).sin() / a.sin())
        }
        Mode::CubicSpline => {
            let b0 = &channel.outputs[3 * k + 2]; // out-tangent of k
            let a1 = &channel.outputs[3 * (k + 1)]; // in-tangent of k + 1
            let (u2, u3) = (u * u, u * u * u);
            let p: Vec<f64> = (0..v0.len())
                .map(|c| {
                    (2.0 * u3 - 3.0 * u2 + 1.0) * v0[c]
                        + td * (u3 - 2.0 * u2 + u) * b0[c]
                        + (-2.0 * u3 + 3.0 * u2) * v1[c]
                        + td * (u3 - u2) * a1[c]
                })
                .collect();
            if rotation {
                let n = dot(&p, &p).sqrt();
                p.iter().map(|x| x / n).collect()
            } else {
                p
            }
        }
    }
}

/// Times to check: every key, points inside every segment, and either side of the keys.
fn sample_times(times: &[f64]) -> Vec<f64> {
    let mut out = vec![times[0] - 0.5, times[times.len() - 1] + 0.5];
    for pair in times.windows(2) {
        for u in [0.0, 0.1, 0.25, 0.5, 0.75, 0.9, 0.999] {
            out.push(pair[0] + u * (pair[1] - pair[0]));
        }
    }
    out.push(times[times.len() - 1]);
    out
}

#[test]
fn every_mode_and_path_samples_as_the_specification_computes() {
    let Some(bytes) = INTERPOLATION_TEST.read_for_test() else {
        return;
    };
    let clips = clips_from_gltf(&bytes).unwrap();
    let channels = channels(&bytes);
    assert_eq!(channels.len(), 9, "three modes on three paths");
    let mut checked = 0;
    for (animation, channel) in &channels {
        let clip = &clips.iter().find(|(n, _)| n == animation).unwrap().1;
        let track = clip.track(&channel.node).unwrap();
        for t in sample_times(&channel.times) {
            let want = spec_value(channel, t);
            let t32 = t as f32;
            let got: Vec<f64> = match channel.path {
                gltf::animation::Property::Rotation => {
                    let q = track.rotation.sample(t32);
                    // glTF stores x, y, z, w.
                    let q = [q.x, q.y, q.z, q.w].map(f64::from).to_vec();
                    if dot(&q, &want) < 0.0 {
                        q.iter().map(|x| -x).collect()
                    } else {
                        q
                    }
                }
                gltf::animation::Property::Translation => {
                    let v = track.translation.as_ref().unwrap().sample(t32);
                    [v.x, v.y, v.z].map(f64::from).to_vec()
                }
                gltf::animation::Property::Scale => {
                    let v = track.scale.as_ref().unwrap().sample(t32);
                    [v.x, v.y, v.z].map(f64::from).to_vec()
                }
                gltf::animation::Property::MorphTargetWeights => continue,
            };
            let error = got
                .iter()
                .zip(&want)
                .map(|(g, w)| (g - w).abs())
                .fold(0.0, f64::max);
            assert!(
                error < 1e-5,
                "{animation} ({:?} {:?}) at t = {t}: {got:?}, the specification gives {want:?}",
                channel.path,
                channel.mode
            );
            checked += 1;
        }
    }
    assert!(checked > 9 * 10, "{checked} values checked");
}

#[test]
fn a_scale_track_plays_into_the_joints_transform() {
    let Some(bytes) = INTERPOLATION_TEST.read_for_test() else {
        return;
    };
    let (_, clip) = clips_from_gltf(&bytes)
        .unwrap()
        .into_iter()
        .find(|(n, _)| n == "Linear Scale")
        .unwrap();
    let channel = channels(&bytes)
        .into_iter()
        .find(|(n, _)| n == "Linear Scale")
        .unwrap()
        .1;
    let mut app = app();
    let (root, _) = spawn_playing(&mut app, clip);
    let cube = app
        .world_mut()
        .spawn((Joint::new(&channel.node), ChildOf(root)))
        .id();
    step(&mut app, 40); // 0.625 s: inside the keys
    let clock_time = f64::from(app.world().get::<AnimationClock>(root).unwrap().time);
    let want = spec_value(&channel, clock_time);
    let got = app.world().get::<Transform>(cube).unwrap().scale;
    let error = [got.x, got.y, got.z]
        .iter()
        .zip(&want)
        .map(|(g, w)| (f64::from(*g) - w).abs())
        .fold(0.0, f64::max);
    assert!(error < 1e-5, "{got} vs {want:?} at {clock_time} s");
    assert!((got - Vec3::ONE).length() > 1e-3, "the scale moved: {got}");
}

/// A glTF file (JSON, its one buffer a base64 `data:` URI) of one node, `Face`, whose
/// `weights` are animated in `mode` by `times` and `outputs` (laid out as the
/// specification lays them out: per key its weights, or for CUBICSPLINE its in-tangents,
/// weights and out-tangents).
fn weights_file(mode: &str, times: &[f32], outputs: &[f32]) -> Vec<u8> {
    use base64::Engine as _;
    let bytes: Vec<u8> = times
        .iter()
        .chain(outputs)
        .flat_map(|v| v.to_le_bytes())
        .collect();
    let uri = format!(
        "data:application/octet-stream;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(&bytes)
    );
    let (k, o) = (times.len(), outputs.len());
    let (first, last) = (times[0], times[k - 1]);
    format!(
        r#"{{"asset": {{"version": "2.0"}}, "scene": 0, "scenes": [{{"nodes": [0]}}],
        "nodes": [{{"name": "Face"}}],
        "buffers": [{{"byteLength": {len}, "uri": "{uri}"}}],
        "bufferViews": [{{"buffer": 0, "byteOffset": 0, "byteLength": {tl}}},
                        {{"buffer": 0, "byteOffset": {tl}, "byteLength": {ol}}}],
        "accessors": [{{"bufferView": 0, "componentType": 5126, "count": {k}, "type": "SCALAR",
                        "min": [{first}], "max": [{last}]}},
                      {{"bufferView": 1, "componentType": 5126, "count": {o}, "type": "SCALAR"}}],
        "animations": [{{"name": "Blink",
            "samplers": [{{"input": 0, "output": 1, "interpolation": "{mode}"}}],
            "channels": [{{"sampler": 0, "target": {{"node": 0, "path": "weights"}}}}]}}]}}"#,
        len = bytes.len(),
        tl = 4 * k,
        ol = 4 * o,
    )
    .into_bytes()
}

/// Two targets over uneven keys (spans of 0.5, 0.75 and 0.75 s), in STEP, and in
/// CUBICSPLINE with tangents of every sign: spans other than 1 s show whether tangents are
/// scaled by them.
fn written_weights() -> Vec<Vec<u8>> {
    let times = [0.0, 0.5, 1.25, 2.0];
    let step = [0.0, 1.0, 0.6, 0.2, 1.0, 0.0, 0.3, 0.9];
    let mut cubic = Vec::new();
    for (key, pair) in step.chunks(2).enumerate() {
        let k = key as f32;
        cubic.extend([1.5 - k, -0.5 * k]); // in-tangents
        cubic.extend_from_slice(pair); // weights
        cubic.extend([-2.0 + k, 0.75]); // out-tangents
    }
    vec![
        weights_file("STEP", &times, &step),
        weights_file("CUBICSPLINE", &times, &cubic),
        weights_file("LINEAR", &times, &step),
    ]
}

#[test]
fn morph_weights_in_every_mode_sample_as_the_specification_computes() {
    let mut files = written_weights();
    files.extend(ANIMATED_MORPH_CUBE.read_for_test());
    let mut modes = Vec::new();
    for bytes in &files {
        let clips = clips_from_gltf(bytes).unwrap();
        for (animation, channel) in channels(bytes) {
            assert_eq!(channel.path, gltf::animation::Property::MorphTargetWeights);
            let clip = &clips.iter().find(|(n, _)| *n == animation).unwrap().1;
            let target = CurveTarget::MorphWeights(channel.node.clone());
            let track = clip
                .curve(&target)
                .expect("the weights channel is imported");
            let width = channel.outputs[0].len();
            assert_eq!(track.width(), width, "one float a target");
            for t in sample_times(&channel.times) {
                let want = spec_value(&channel, t);
                let mut got = vec![f32::NAN; width];
                track.sample_into(t as f32, &mut Default::default(), &mut got);
                let error = max_error(&got, &want);
                assert!(
                    error < 1e-5,
                    "{animation} ({:?}) at t = {t}: {got:?}, the specification gives {want:?}",
                    channel.mode
                );
            }
            modes.push(channel.mode);
        }
    }
    for mode in [Mode::Step, Mode::Linear, Mode::CubicSpline] {
        assert!(modes.contains(&mode), "{mode:?} checked");
    }
}

/// The largest difference between weights played and the specification's.
fn max_error(got: &[f32], want: &[f64]) -> f64 {
    got.iter()
        .zip(want)
        .map(|(g, w)| (f64::from(*g) - w).abs())
        .fold(0.0, f64::max)
}

/// The entity the written files' weights name, under `root`, its two weights at 0.
fn spawn_face(app: &mut App, root: Entity) -> Entity {
    let weights = bevy::mesh::morph::MorphWeights::new(vec![0.0, 0.0], None).unwrap();
    app.world_mut()
        .spawn((Name::new("Face"), weights, ChildOf(root)))
        .id()
}

#[test]
fn morph_weights_play_into_the_named_entitys_morph_weights() {
    use bevy::mesh::morph::MorphWeights;
    let bytes = &written_weights()[1];
    let (_, clip) = clips_from_gltf(bytes).unwrap().remove(0);
    let (_, channel) = channels(bytes).remove(0);
    let mut app = app();
    let (root, _) = spawn_playing(&mut app, clip);
    let face = spawn_face(&mut app, root);
    for _ in 0..4 {
        step(&mut app, 13);
        let clock_time = f64::from(app.world().get::<AnimationClock>(root).unwrap().time);
        let want = spec_value(&channel, clock_time);
        let got = app.world().get::<MorphWeights>(face).unwrap().weights();
        let error = max_error(got, &want);
        assert!(error < 1e-5, "{got:?} vs {want:?} at {clock_time} s");
        assert!(clock_time > 0.0 && got != [0.0, 0.0], "the weights moved");
    }
}

#[test]
fn an_entity_spawned_after_its_clip_binds_plays_and_one_despawned_is_let_go() {
    use bevy::mesh::morph::MorphWeights;
    let bytes = &written_weights()[2];
    let (_, clip) = clips_from_gltf(bytes).unwrap().remove(0);
    let (_, channel) = channels(bytes).remove(0);
    let mut app = app();
    let (root, _) = spawn_playing(&mut app, clip);
    // The clip binds with no such entity (as a glTF scene spawns after its clips load):
    // warned about, and the app runs on.
    step(&mut app, 5);
    let face = spawn_face(&mut app, root);
    step(&mut app, 20);
    let clock_time = f64::from(app.world().get::<AnimationClock>(root).unwrap().time);
    let want = spec_value(&channel, clock_time);
    let got = app
        .world()
        .get::<MorphWeights>(face)
        .unwrap()
        .weights()
        .to_vec();
    let error = max_error(&got, &want);
    assert!(error < 1e-5, "{got:?} vs {want:?} at {clock_time} s");
    app.world_mut().entity_mut(face).despawn();
    step(&mut app, 5);
    assert!(app.world().get::<AnimationClock>(root).unwrap().time > clock_time as f32);
}
