//! The Khronos Fox's animations imported as clips: names, key counts, durations, values, and
//! the errors for files that are not what they should be.

use bevy_quat_anim::import::gltf::{GltfImportError, clips_from_gltf, node_name};
use bevy_quat_anim::quat_anim::Quat;

use bevy_quat_anim_workspace::data::FOX;

#[test]
fn the_three_clips_import_with_their_names_keys_and_durations() {
    let Some(bytes) = FOX.read_for_test() else {
        return;
    };
    let clips = clips_from_gltf(&bytes).unwrap();
    let names: Vec<&str> = clips.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, ["Survey", "Walk", "Run"]);
    for ((name, clip), (keys, duration)) in
        clips.iter().zip([(83, 3.4167), (18, 0.7083), (25, 1.1583)])
    {
        assert!(
            (clip.duration() - duration).abs() < 1e-3,
            "{name}: {}",
            clip.duration()
        );
        for (joint, track) in clip.tracks() {
            if track.rotation.len() > 1 {
                assert_eq!(track.rotation.len(), keys, "{name}/{joint}");
            }
        }
        let hip = clip.track("b_Hip_01").expect("the hip is animated");
        assert_eq!(
            hip.translation.as_ref().map(|t| t.len()),
            Some(keys),
            "{name}: the hip's translation"
        );
        assert_eq!(
            clip.tracks()
                .filter(|(_, t)| t.rotation.len() == keys)
                .count(),
            20,
            "{name}: 20 rotation channels"
        );
    }
}

#[test]
fn a_sampled_rotation_equals_the_gltf_key_at_its_time() {
    let Some(bytes) = FOX.read_for_test() else {
        return;
    };
    let clips = clips_from_gltf(&bytes).unwrap();
    let file = gltf::Gltf::from_slice(&bytes).unwrap();
    let walk = file
        .document
        .animations()
        .find(|a| a.name() == Some("Walk"))
        .unwrap();
    let channel = walk
        .channels()
        .find(|c| c.target().property() == gltf::animation::Property::Rotation)
        .unwrap();
    let reader = channel.reader(|_| file.blob.as_deref());
    let times: Vec<f32> = reader.read_inputs().unwrap().collect();
    let gltf::animation::util::ReadOutputs::Rotations(values) = reader.read_outputs().unwrap()
    else {
        panic!("a rotation channel")
    };
    let values: Vec<[f32; 4]> = values.into_f32().collect();
    let node = node_name(&channel.target().node());
    let clip = &clips.iter().find(|(n, _)| n == "Walk").unwrap().1;
    let track = &clip.track(&node).unwrap().rotation;
    for k in [0, 5, times.len() - 1] {
        let [x, y, z, w] = values[k];
        let expected = Quat::new(w, x, y, z).normalize();
        let sampled = track.sample(times[k]);
        assert!(sampled.angle_between(expected) < 1e-5, "{node} key {k}");
    }
    // Between keys it is the slerp of the two, as glTF's LINEAR rotation is.
    let mid = 0.5 * (times[3] + times[4]);
    let [x, y, z, w] = values[3];
    let [x2, y2, z2, w2] = values[4];
    let expected = Quat::new(w, x, y, z)
        .normalize()
        .slerp(Quat::new(w2, x2, y2, z2).normalize(), 0.5);
    assert!(track.sample(mid).angle_between(expected) < 1e-5);
}

#[test]
fn files_without_animations_or_with_bad_targets_are_errors() {
    let no_animations = br#"{"asset": {"version": "2.0"}, "nodes": [{"name": "a"}]}"#;
    assert!(matches!(
        clips_from_gltf(no_animations),
        Err(GltfImportError::NoAnimations)
    ));
    let missing_node = br#"{"asset": {"version": "2.0"}, "animations": [{"channels": [{"sampler": 0, "target": {"node": 7, "path": "rotation"}}], "samplers": [{"input": 0, "output": 1}]}]}"#;
    let error = clips_from_gltf(missing_node).unwrap_err();
    assert!(matches!(error, GltfImportError::Parse(_)), "{error}");
    assert!(clips_from_gltf(b"not a model").is_err());
}
