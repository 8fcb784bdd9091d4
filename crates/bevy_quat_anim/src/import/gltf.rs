//! glTF animations as clips (feature `gltf`): every animation of a glTF/GLB file becomes a
//! [`KeyframeClip`] whose tracks are named after the nodes they move, so a skinned character
//! plays through this plugin instead of `bevy_animation`.
//!
//! As assets: `asset_server.load::<GltfClips>("models/Fox.glb")` loads the file's animations
//! through [`GltfClipLoader`] (`.glb`, or `.gltf` with its buffers in an external `.bin` or
//! in base64 `data:` URIs), each a labelled [`KeyframeClip`] sub-asset (`Fox.glb#Walk`)
//! listed by name in the [`GltfClips`]. They load and hot-reload like the RON clips. The
//! loader is found by the asset type, never by the extension: `.glb` paths with a label
//! (`Fox.glb#Scene0`) stay Bevy's glTF loader's, so a scene and its clips load from one file.
//! From bytes already read: [`clips_from_gltf`].
//!
//! A glTF scene spawned by Bevy is animated by one component on its root, [`GltfAnimated`]:
//! once the scene and the clips are in, the nodes the clips animate become [`Joint`]s and the
//! root plays the named clip.

use crate::clip::{CurveTarget, KeyframeClip, KeyframeTrack};
use crate::play::PlayClip;
use crate::schedule::{OnMainThread, QuatAnimSystems};
use crate::skeleton::Joint;
use bevy::asset::{AssetLoader, LoadContext, io::Reader};
use bevy::prelude::*;
use gltf::animation::util::ReadOutputs;
use gltf::animation::{Interpolation as GltfInterpolation, Property};
use quat_anim::pose::{JointTransform, LocalPose};
use quat_anim::skeleton::Skeleton;
use quat_anim::{
    FloatTrack, Interpolation, Quat, RotationTrack, TrackError, Vec3, Vec3Interpolation, Vec3Track,
};
use std::collections::BTreeMap;

/// Adds the glTF clip asset, its loader, and the system that binds [`GltfAnimated`] scenes
/// before the Bind step.
pub(crate) fn build(app: &mut App) {
    app.init_asset::<GltfClips>()
        .init_asset_loader::<GltfClipLoader>()
        .add_systems(PostUpdate, bind_gltf_animated.before(QuatAnimSystems::Bind));
}

/// Why a glTF file's animations could not be imported.
#[derive(Debug, thiserror::Error)]
pub enum GltfImportError {
    /// The bytes are not a valid glTF or GLB file.
    #[error("not a valid glTF/GLB file: {0}")]
    Parse(#[from] gltf::Error),
    /// The file has no animations.
    #[error("the file has no animations")]
    NoAnimations,
    /// The file has no scene (so no node tree to read a skeleton from).
    #[error("the file has no scene")]
    NoScene,
    /// A buffer could not be had: an external file that is missing (or, from bytes alone,
    /// cannot be read), or a `data:` URI that is not base64.
    #[error("buffer {index} ({uri}): {what}")]
    Buffer {
        /// The buffer's index in the file.
        index: usize,
        /// Its URI, shortened for a `data:` URI (or `the GLB binary chunk`).
        uri: String,
        /// What is wrong.
        what: String,
    },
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
    /// Its morph targets' weights, one float a target.
    weights: Option<FloatTrack>,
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

/// Every animation in `bytes` (a `.glb`, or a `.gltf` whose buffers are `data:` URIs) as
/// `(animation name, clip)`: rotation, translation and scale channels, with STEP, LINEAR
/// (slerp for rotations) and CUBICSPLINE kept as they are (the plugin writes
/// `Transform::scale` for a joint with a scale track). A node whose rotation is not animated
/// keeps its rest rotation. A `weights` channel becomes the clip's
/// [`CurveTarget::MorphWeights`] track of the node, one float a morph target, in the same
/// interpolation (CUBICSPLINE's tangents as the file has them, per second, scaled by each
/// segment's length when sampled, as the specification's formula does).
///
/// # Errors
/// [`GltfImportError`] for a file that does not parse, has no animations, has a buffer in
/// an external file (the asset loader reads those) or a bad `data:` URI, or has a channel
/// without data or with invalid keys (naming the animation, channel and node).
pub fn clips_from_gltf(bytes: &[u8]) -> Result<Vec<(String, KeyframeClip)>, GltfImportError> {
    let file = gltf::Gltf::from_slice(bytes)?;
    let mut buffers = Vec::new();
    for buffer in file.document.buffers() {
        buffers.push(match buffer_source(&buffer, file.blob.as_deref())? {
            BufferSource::Bytes(bytes) => bytes,
            BufferSource::External(uri) => {
                return Err(buffer_error(
                    &buffer,
                    "an external file, which only the asset loader reads (GltfClipLoader)",
                    uri,
                ));
            }
        });
    }
    clips_from_document(&file.document, &buffers)
}

/// The node tree of the file's default scene (else its first) as a skeleton retargeting
/// reads: every node, parents before children, named as [`node_name`] names them (as the
/// nodes Bevy spawns are), its rest the node's transform (a matrix decomposed). Its model
/// space is the scene root's entity's: glTF's +Y up. Reads the JSON only, no buffers.
///
/// # Errors
/// [`GltfImportError::Parse`] for bytes that are not glTF, [`GltfImportError::NoScene`] for
/// a file without scenes.
pub fn rest_skeleton_from_gltf(bytes: &[u8]) -> Result<Skeleton, GltfImportError> {
    let file = gltf::Gltf::from_slice(bytes)?;
    let scene = file
        .document
        .default_scene()
        .or_else(|| file.document.scenes().next())
        .ok_or(GltfImportError::NoScene)?;
    let mut skeleton = Skeleton::default();
    let mut joints = Vec::new();
    let mut stack: Vec<(gltf::Node<'_>, Option<usize>)> =
        scene.nodes().map(|n| (n, None)).collect();
    stack.reverse();
    while let Some((node, parent)) = stack.pop() {
        let index = skeleton.names.len();
        let (t, r, s) = node.transform().decomposed();
        skeleton.names.push(node_name(&node));
        skeleton.parents.push(parent);
        joints.push(JointTransform {
            rotation: Quat::new(r[3], r[0], r[1], r[2]).normalize(),
            translation: Vec3::from_array(t),
            scale: Vec3::from_array(s),
        });
        let first = stack.len();
        stack.extend(node.children().map(|c| (c, Some(index))));
        stack[first..].reverse();
    }
    skeleton.rest = LocalPose::from_joints(joints);
    Ok(skeleton)
}

/// Where a buffer's bytes are: here already (the GLB chunk, a decoded `data:` URI), or in the
/// file at a URI relative to the glTF file (percent-decoded).
enum BufferSource {
    Bytes(Vec<u8>),
    External(String),
}

fn buffer_error(buffer: &gltf::Buffer<'_>, what: &str, uri: String) -> GltfImportError {
    GltfImportError::Buffer {
        index: buffer.index(),
        uri,
        what: what.to_owned(),
    }
}

fn buffer_source(
    buffer: &gltf::Buffer<'_>,
    blob: Option<&[u8]>,
) -> Result<BufferSource, GltfImportError> {
    use base64::Engine as _;
    match buffer.source() {
        gltf::buffer::Source::Bin => {
            blob.map(|b| BufferSource::Bytes(b.to_vec()))
                .ok_or_else(|| {
                    buffer_error(
                        buffer,
                        "the file has no binary chunk",
                        "the GLB binary chunk".into(),
                    )
                })
        }
        gltf::buffer::Source::Uri(uri) if uri.starts_with("data:") => {
            let short: String = uri.chars().take(40).collect();
            let Some((header, data)) = uri.split_once(',') else {
                return Err(buffer_error(buffer, "a data URI without a comma", short));
            };
            if !header.ends_with(";base64") {
                return Err(buffer_error(buffer, "a data URI that is not base64", short));
            }
            base64::engine::general_purpose::STANDARD
                .decode(data)
                .map(BufferSource::Bytes)
                .map_err(|e| buffer_error(buffer, &format!("bad base64: {e}"), short))
        }
        gltf::buffer::Source::Uri(uri) => Ok(BufferSource::External(percent_decode(uri))),
    }
}

/// `%20` and the like in a relative URI, decoded (anything malformed is kept as written).
fn percent_decode(uri: &str) -> String {
    let bytes = uri.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        let hex = bytes
            .get(i + 1..i + 3)
            .and_then(|h| std::str::from_utf8(h).ok())
            .and_then(|h| u8::from_str_radix(h, 16).ok());
        match (bytes[i], hex) {
            (b'%', Some(byte)) => {
                out.push(byte);
                i += 3;
            }
            (byte, _) => {
                out.push(byte);
                i += 1;
            }
        }
    }
    String::from_utf8(out).unwrap_or_else(|_| uri.to_owned())
}

/// Every animation of `document` as a clip, its buffers' bytes in `buffers` (by index).
fn clips_from_document(
    document: &gltf::Document,
    buffers: &[Vec<u8>],
) -> Result<Vec<(String, KeyframeClip)>, GltfImportError> {
    if document.animations().len() == 0 {
        return Err(GltfImportError::NoAnimations);
    }
    document
        .animations()
        .enumerate()
        .map(|(index, animation)| {
            let name = animation
                .name()
                .map_or_else(|| format!("Animation{index}"), str::to_owned);
            let per_node = read_channels(&animation, &name, buffers)?;
            Ok((name.clone(), clip_of(per_node, &name)?))
        })
        .collect()
}

/// Each node's tracks in one animation, its channels read and checked.
fn read_channels(
    animation: &gltf::Animation<'_>,
    animation_name: &str,
    buffers: &[Vec<u8>],
) -> Result<BTreeMap<String, NodeTracks>, GltfImportError> {
    let mut per_node: BTreeMap<String, NodeTracks> = BTreeMap::new();
    for (channel_index, channel) in animation.channels().enumerate() {
        let node = channel.target().node();
        let name = node_name(&node);
        let fail = |what: String| GltfImportError::Channel {
            animation: animation_name.to_owned(),
            channel: channel_index,
            node: name.clone(),
            what,
        };
        let reader = channel.reader(|buffer| buffers.get(buffer.index()).map(Vec::as_slice));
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
            weights: None,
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
                entry.rotation = Some(RotationTrack::new(times, values, mode).map_err(invalid)?);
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
            (Property::MorphTargetWeights, ReadOutputs::MorphTargetWeights(values)) => {
                let values: Vec<f32> = values.into_f32().collect();
                let mode = vec3_interpolation(interpolation);
                let per_key = if mode == Vec3Interpolation::CubicSpline {
                    3
                } else {
                    1
                };
                // The outputs hold a weight for each target at each key.
                let width = values.len() / (times.len() * per_key).max(1);
                let weights = FloatTrack::new(times, width, values, mode).map_err(invalid)?;
                entry.weights = Some(weights);
            }
            _ => {}
        }
    }
    Ok(per_node)
}

/// One animation's node tracks as a clip: a node moved or scaled but not turned holds its
/// rest rotation; a node with no track is left out; a node's weights are its morph-weights
/// track.
fn clip_of(
    per_node: BTreeMap<String, NodeTracks>,
    animation_name: &str,
) -> Result<KeyframeClip, GltfImportError> {
    let mut clip = KeyframeClip::new();
    for (name, node) in per_node {
        let NodeTracks {
            rotation,
            translation,
            scale,
            weights,
            rest,
        } = node;
        if let Some(weights) = weights {
            clip = clip.with_curve(CurveTarget::MorphWeights(name.clone()), weights);
        }
        let rotation = match rotation {
            Some(r) => r,
            None if translation.is_some() || scale.is_some() => {
                // A rest rotation the file wrote as zero (no rotation at all) reads as identity.
                let rest = rest.try_normalize().unwrap_or(Quat::IDENTITY);
                RotationTrack::new(vec![0.0], vec![rest], Interpolation::Step).map_err(|e| {
                    GltfImportError::Channel {
                        animation: animation_name.to_owned(),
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
    Ok(clip)
}

/// A glTF file's animations, each a labelled [`KeyframeClip`] sub-asset named after its
/// animation (`Fox.glb#Walk`; an unnamed one is `Animation{index}`): what
/// [`GltfClipLoader`] loads. Load it by its type:
///
/// ```no_run
/// # use bevy::prelude::*;
/// # use bevy_quat_anim::import::gltf::GltfClips;
/// fn load(server: Res<AssetServer>) {
///     let fox: Handle<GltfClips> = server.load("models/Fox.glb");
/// }
/// ```
#[derive(Asset, TypePath, Debug, Clone, Default)]
pub struct GltfClips {
    /// The clips, in the file's order, with their animations' names.
    pub clips: Vec<(String, Handle<KeyframeClip>)>,
}

impl GltfClips {
    /// The clip of the animation called `name`.
    #[must_use]
    pub fn get(&self, name: &str) -> Option<&Handle<KeyframeClip>> {
        self.clips.iter().find(|(n, _)| n == name).map(|(_, h)| h)
    }
}

/// Why [`GltfClipLoader`] could not load a file: its path and what was wrong.
#[derive(Debug, thiserror::Error)]
#[error("{path}: {error}")]
pub struct GltfClipLoadError {
    /// The asset path of the glTF file.
    pub path: String,
    /// What was wrong: the file, a buffer, or an animation's channel (named).
    pub error: GltfImportError,
}

/// Loads a `.glb` or `.gltf` file's animations as [`GltfClips`] (registered by
/// [`QuatAnimPlugin`](crate::QuatAnimPlugin) with the `gltf` feature). It claims no file
/// extension, so it is chosen by asset type only and never takes a `.glb` from Bevy's glTF
/// loader: `server.load::<GltfClips>("models/Fox.glb")` beside
/// `server.load(GltfAssetLabel::Scene(0).from_asset("models/Fox.glb"))`.
#[derive(Default, TypePath)]
pub struct GltfClipLoader;

impl AssetLoader for GltfClipLoader {
    type Asset = GltfClips;
    type Settings = ();
    type Error = GltfClipLoadError;

    async fn load(
        &self,
        reader: &mut dyn Reader,
        _settings: &(),
        load_context: &mut LoadContext<'_>,
    ) -> Result<GltfClips, GltfClipLoadError> {
        let path = load_context.path().to_string();
        let fail = |error: GltfImportError| GltfClipLoadError {
            path: path.clone(),
            error,
        };
        let mut bytes = Vec::new();
        reader.read_to_end(&mut bytes).await.map_err(|e| {
            fail(GltfImportError::Buffer {
                index: 0,
                uri: path.clone(),
                what: format!("the file cannot be read: {e}"),
            })
        })?;
        let file = gltf::Gltf::from_slice(&bytes).map_err(|e| fail(e.into()))?;
        let mut buffers = Vec::new();
        for buffer in file.document.buffers() {
            let bytes = match buffer_source(&buffer, file.blob.as_deref()).map_err(&fail)? {
                BufferSource::Bytes(bytes) => bytes,
                BufferSource::External(uri) => {
                    let beside = load_context.path().resolve_embed_str(&uri).map_err(|e| {
                        fail(buffer_error(
                            &buffer,
                            &format!("not a path: {e}"),
                            uri.clone(),
                        ))
                    })?;
                    load_context
                        .read_asset_bytes(beside)
                        .await
                        .map_err(|e| fail(buffer_error(&buffer, &e.to_string(), uri.clone())))?
                }
            };
            buffers.push(bytes);
        }
        let clips = clips_from_document(&file.document, &buffers).map_err(&fail)?;
        let clips = clips
            .into_iter()
            .map(|(name, clip)| {
                let handle = load_context.add_labeled_asset(name.clone(), clip);
                (name, handle)
            })
            .collect();
        Ok(GltfClips { clips })
    }

    fn extensions(&self) -> &[&str] {
        &[]
    }
}

/// Animates the glTF scene spawned under this entity (its `WorldAssetRoot`) with a file's
/// clips: when the [`GltfClips`] has loaded and the scene's nodes are in, every node a clip
/// animates (by `Name`) becomes a [`Joint`], and the entity plays the clip called `clip`
/// (a [`PlayClip`], unless it has one already). From then on drive it through its
/// `PlayClip` and `AnimationClock`, as any skeleton.
///
/// ```ignore
/// // Needs Bevy's glTF loader and scenes (the `fox` example runs this).
/// fn spawn(mut commands: Commands, server: Res<AssetServer>) {
///     let scene = GltfAssetLabel::Scene(0).from_asset("models/Fox.glb");
///     commands.spawn((
///         WorldAssetRoot(server.load(scene)),
///         GltfAnimated::new(server.load("models/Fox.glb"), "Walk"),
///     ));
/// }
/// ```
#[derive(Component, Clone, Debug)]
pub struct GltfAnimated {
    /// The file's clips.
    pub clips: Handle<GltfClips>,
    /// The animation to play once bound.
    pub clip: String,
    bound: bool,
}

impl GltfAnimated {
    /// Plays the animation `clip` of `clips` on the scene under this entity.
    pub fn new(clips: Handle<GltfClips>, clip: impl Into<String>) -> Self {
        Self {
            clips,
            clip: clip.into(),
            bound: false,
        }
    }

    /// Whether the scene's joints and the clip have been bound.
    #[must_use]
    pub fn is_bound(&self) -> bool {
        self.bound
    }
}

/// Binds each [`GltfAnimated`] whose clips and scene are in: joints on the animated nodes,
/// the named clip played (a scene whose clips only weigh its morph targets is in once such a
/// node is). Runs until bound, then leaves the entity alone. On the schedule's
/// thread with the plugin's other systems, which it runs just before (a hand-off to another
/// thread would cost the frame a wake-up: see `QuatAnimSystems`).
pub(crate) fn bind_gltf_animated(
    _: OnMainThread,
    mut commands: Commands,
    mut roots: Query<(Entity, &mut GltfAnimated, Has<PlayClip>)>,
    children: Query<&Children>,
    names: Query<&Name, Without<Joint>>,
    files: Res<Assets<GltfClips>>,
    clips: Res<Assets<KeyframeClip>>,
) {
    for (root, mut animated, playing) in &mut roots {
        if animated.bound {
            continue;
        }
        let Some(file) = files.get(&animated.clips) else {
            continue; // Not loaded (or failed: the asset server logs why).
        };
        let animates = |name: &str| {
            file.clips
                .iter()
                .filter_map(|(_, h)| clips.get(h))
                .any(|clip| clip.track(name).is_some())
        };
        // A node whose morph weights a clip animates is found by name when the clips bind.
        let weighs = |name: &str| {
            let target = CurveTarget::MorphWeights(name.to_owned());
            file.clips
                .iter()
                .filter_map(|(_, h)| clips.get(h))
                .any(|clip| clip.curve(&target).is_some())
        };
        let (mut joined, mut weighted) = (0, 0);
        for node in children.iter_descendants(root) {
            let Ok(name) = names.get(node) else {
                continue;
            };
            if animates(name.as_str()) {
                commands.entity(node).insert(Joint::new(name.as_str()));
                joined += 1;
            } else if weighs(name.as_str()) {
                weighted += 1;
            }
        }
        if joined + weighted == 0 {
            continue; // The scene has not spawned yet.
        }
        animated.bound = true;
        match file.get(&animated.clip) {
            Some(handle) if !playing => {
                commands.entity(root).insert(PlayClip::new(handle.clone()));
            }
            Some(_) => {}
            None => {
                let names: Vec<&str> = file.clips.iter().map(|(n, _)| n.as_str()).collect();
                warn!(
                    "GltfAnimated on {root}: no animation called {:?} (the file has {names:?}); its {joined} joints are bound, nothing plays",
                    animated.clip
                );
            }
        }
    }
}
