//! glTF animations as clips (feature `gltf`): every animation of a glTF/GLB file becomes a
//! [`KeyframeClip`] whose tracks are named after the nodes they move, so a skinned character
//! plays through this plugin instead of `bevy_animation`.

use crate::{KeyframeClip, KeyframeTrack};
use gltf::animation::util::ReadOutputs;
use gltf::animation::{Interpolation as GltfInterpolation, Property};
use quat_anim::{
    Interpolation, Quat, RotationTrack, TrackError, Vec3, Vec3Interpolation, Vec3Track,
};
use std::collections::BTreeMap;

/// Why a glTF file's animations could not be imported.
#[derive(Debug, thiserror::Error)]
pub enum GltfImportError {
    /// The bytes are not a valid glTF or GLB file.
    #[error("not a valid glTF/GLB file: {0}")]
    Parse(#[from] gltf::Error),
    /// The file has no animations.
    #[error("the file has no animations")]
    NoAnimations,
    /// A channel's data is missing or its keys are invalid.
    #[error("animation {animation:?}, channel {channel} (node {node:?}): {what}")]
    Channel {
        /// The animation's name.
        animation: String,
        /// The channel's index in the animation.
        channel: usize,
        /// The name of the node it targets.
        node: String,
        /// What is wrong.
        what: String,
    },
}

/// The name a node's joint goes by: its glTF name, or `GltfNode{index}` as Bevy's glTF loader
/// names unnamed nodes.
#[must_use]
pub fn node_name(node: &gltf::Node<'_>) -> String {
    node.name()
        .map_or_else(|| format!("GltfNode{}", node.index()), str::to_owned)
}

/// What one animation moves of one node: its channels, and its rest rotation for a node
/// whose rotation is not animated.
struct NodeTracks {
    rotation: Option<RotationTrack>,
    translation: Option<Vec3Track>,
    scale: Option<Vec3Track>,
    rest: Quat,
}

/// The glTF interpolation as a [`Vec3Track`]'s (translation and scale alike).
fn vec3_interpolation(interpolation: GltfInterpolation) -> Vec3Interpolation {
    match interpolation {
        GltfInterpolation::Step => Vec3Interpolation::Step,
        GltfInterpolation::Linear => Vec3Interpolation::Linear,
        GltfInterpolation::CubicSpline => Vec3Interpolation::CubicSpline,
    }
}

/// Every animation in `bytes` (a `.glb`, or a `.gltf` with embedded buffers) as
/// `(animation name, clip)`: rotation, translation and scale channels, with STEP, LINEAR
/// (slerp for rotations) and CUBICSPLINE kept as they are (the plugin writes
/// `Transform::scale` for a joint with a scale track). Morph-target weight channels are left
/// out: the plugin animates joints' transforms only. A node whose rotation is not animated
/// keeps its rest rotation.
///
/// # Errors
/// [`GltfImportError`] for a file that does not parse, has no animations, or has a channel
/// without data or with invalid keys (naming the animation, channel and node).
pub fn clips_from_gltf(bytes: &[u8]) -> Result<Vec<(String, KeyframeClip)>, GltfImportError> {
    let file = gltf::Gltf::from_slice(bytes)?;
    let blob = file.blob.as_deref();
    let document = &file.document;
    if document.animations().len() == 0 {
        return Err(GltfImportError::NoAnimations);
    }
    let mut clips = Vec::new();
    for (index, animation) in document.animations().enumerate() {
        let animation_name = animation
            .name()
            .map_or_else(|| format!("Animation{index}"), str::to_owned);
        let mut per_node: BTreeMap<String, NodeTracks> = BTreeMap::new();
        for (channel_index, channel) in animation.channels().enumerate() {
            let node = channel.target().node();
            let name = node_name(&node);
            let fail = |what: String| GltfImportError::Channel {
                animation: animation_name.clone(),
                channel: channel_index,
                node: name.clone(),
                what,
            };
            let reader = channel.reader(|buffer| match buffer.source() {
                gltf::buffer::Source::Bin => blob,
                gltf::buffer::Source::Uri(_) => None,
            });
            let times: Vec<f32> = reader
                .read_inputs()
                .ok_or_else(|| fail("its key times cannot be read".into()))?
                .collect();
            let interpolation = channel.sampler().interpolation();
            let outputs = reader
                .read_outputs()
                .ok_or_else(|| fail("its values cannot be read".into()))?;
            let rest = {
                let (_, [x, y, z, w], _) = node.transform().decomposed();
                Quat::new(w, x, y, z)
            };
            let entry = per_node.entry(name.clone()).or_insert(NodeTracks {
                rotation: None,
                translation: None,
                scale: None,
                rest,
            });
            let invalid = |e: TrackError| fail(e.to_string());
            match (channel.target().property(), outputs) {
                (Property::Rotation, ReadOutputs::Rotations(values)) => {
                    let values = values.into_f32().map(|[x, y, z, w]| Quat::new(w, x, y, z));
                    let mode = match interpolation {
                        GltfInterpolation::Step => Interpolation::Step,
                        GltfInterpolation::Linear => Interpolation::Slerp,
                        GltfInterpolation::CubicSpline => Interpolation::CubicSpline,
                    };
                    entry.rotation =
                        Some(RotationTrack::new(times, values, mode).map_err(invalid)?);
                }
                (Property::Translation, ReadOutputs::Translations(values)) => {
                    let values = values.map(Vec3::from_array);
                    let mode = vec3_interpolation(interpolation);
                    entry.translation = Some(Vec3Track::new(times, values, mode).map_err(invalid)?);
                }
                (Property::Scale, ReadOutputs::Scales(values)) => {
                    let values = values.map(Vec3::from_array);
                    let mode = vec3_interpolation(interpolation);
                    entry.scale = Some(Vec3Track::new(times, values, mode).map_err(invalid)?);
                }
                _ => {}
            }
        }
        let mut clip = KeyframeClip::new();
        for (name, node) in per_node {
            let NodeTracks {
                rotation,
                translation,
                scale,
                rest,
            } = node;
            let rotation = match rotation {
                Some(r) => r,
                None if translation.is_some() || scale.is_some() => {
                    // A rest rotation the file wrote as zero (no rotation at all) reads as identity.
                    let rest = rest.try_normalize().unwrap_or(Quat::IDENTITY);
                    RotationTrack::new(vec![0.0], vec![rest], Interpolation::Step).map_err(|e| {
                        GltfImportError::Channel {
                            animation: animation_name.clone(),
                            channel: 0,
                            node: name.clone(),
                            what: format!("its rest rotation: {e}"),
                        }
                    })?
                }
                None => continue,
            };
            let mut track = KeyframeTrack::new(rotation);
            if let Some(t) = translation {
                track = track.with_translation(t);
            }
            if let Some(s) = scale {
                track = track.with_scale(s);
            }
            clip = clip.with_track(name, track);
        }
        clips.push((animation_name, clip));
    }
    Ok(clips)
}
