//! Blend spaces in the plugin: the [`BlendSpace`] asset (`*.blend.ron`, or built in code)
//! and [`PlayBlendSpace`], which plays one on a skeleton as a group of layers under its
//! [`PlayClip`](super::PlayClip)'s own, kept in the plugin's [`ClipBlend`] (never in the `PlayClip`).
//!
//! A blend space adds no path of its own through the pipeline: it is a producer of layer
//! weights and times (as the design has it). Each of its clips is an override layer; every
//! frame, before the clocks advance, [`PlayBlendSpace`] weighs the clips for its parameters
//! (see [`quat_anim::blend_space`]), turns those weights (which share the group's weight
//! side by side) into the stacked weights layers use, and sets each clip's clock to run at
//! the rate that lands it on the clips' common phase this frame. So the clips play in step
//! (by sync markers, or normalised time), markers fire as the clips cross them, and root
//! motion comes out of each clip's clock sweep, blended by the weights like any layer's.

use super::crossfade::ClipBlend;
use super::play_clip::{ClipLayer, LayerMask};
use crate::clip::{
    Changes, ClipFormatError, KeyframeClip, RonAssetLoadError, changed_assets, error_at_offset,
    load_error_message, parse_ron, read_text,
};
use crate::schedule::OnMainThread;
use crate::skeleton::AnimationClock;
use bevy::asset::{AssetLoader, AssetPath, LoadContext, LoadState, io::Reader};
use bevy::ecs::system::SystemParam;
use bevy::prelude::*;
use quat_anim::blend_space::{
    BlendSpace1D, BlendSpace2D, BlendSpaceError, SyncCycle, blended_phase_rate,
};
use serde::Deserialize;

pub use quat_anim::blend_space::Space;

/// Clips placed at parameter values (idle at 0 m/s, walk at 1.0, run at 2.8; or speed and
/// direction for strafing), played in step. Load one from a `*.blend.ron` file or build it
/// with [`one_d`](Self::one_d) or [`two_d`](Self::two_d); play it with [`PlayBlendSpace`].
///
/// ```ron
/// (
///     sync_markers: ["left_foot_down", "right_foot_down"], // optional
///     match_speed: true,           // optional: parameter 0 is the root speed to reach
///     clips: [
///         (clip: "idle.qanim.ron", at: 0.0),        // paths relative to this file
///         (clip: "walk.qanim.ron", at: 1.0),
///         (clip: "run.qanim.ron", at: 2.8),          // two parameters: at: (2.8, 45.0)
///     ],
/// )
/// ```
#[derive(Asset, TypePath, Clone, Debug)]
pub struct BlendSpace {
    /// The clips, in the order of the space's points.
    pub clips: Vec<Handle<KeyframeClip>>,
    /// Where they are.
    pub space: Space,
    /// The markers the clips are synced by, in the order they come round each cycle: a clip
    /// that has all of them is synced by them; one that lacks any keeps its own time (an
    /// idle breathes at its own pace under a walk), unless no clip has them all, when every
    /// clip is synced by normalised time.
    pub sync_markers: Vec<String>,
    /// Whether parameter 0 is the root's speed: the clips' playback rate is scaled so their
    /// blended root motion moves at that speed (their natural speeds at their own points;
    /// between them, blending the poses alone would not).
    pub match_speed: bool,
    /// Where the file the space was loaded from names each clip, in the order of `clips`
    /// (empty for a space built in code): what an error about a clip points at.
    pub references: Vec<ClipFormatError>,
}

impl BlendSpace {
    /// A 1D blend space of `clips`, each at its parameter value.
    ///
    /// # Errors
    /// [`BlendSpaceError`] for no clips, a value that is not finite, or two at one value.
    pub fn one_d(
        clips: impl IntoIterator<Item = (Handle<KeyframeClip>, f32)>,
    ) -> Result<Self, BlendSpaceError> {
        let (clips, at): (Vec<_>, Vec<_>) = clips.into_iter().unzip();
        Ok(Self::new(clips, Space::OneD(BlendSpace1D::new(at)?)))
    }

    /// A 2D blend space of `clips`, each at its two parameter values.
    ///
    /// # Errors
    /// [`BlendSpaceError`] for no clips, values that are not finite, or two at one place.
    pub fn two_d(
        clips: impl IntoIterator<Item = (Handle<KeyframeClip>, [f32; 2])>,
    ) -> Result<Self, BlendSpaceError> {
        let (clips, at): (Vec<_>, Vec<_>) = clips.into_iter().unzip();
        Ok(Self::new(clips, Space::TwoD(BlendSpace2D::new(at)?)))
    }

    fn new(clips: Vec<Handle<KeyframeClip>>, space: Space) -> Self {
        Self {
            clips,
            space,
            sync_markers: Vec::new(),
            match_speed: false,
            references: Vec::new(),
        }
    }

    /// The clips that failed to load, each as an error at the place the file names it
    /// (`path:line:column: clip "…" did not load: why`), or at the file's start for a space
    /// built in code.
    #[must_use]
    pub fn failed_clips(&self, server: &AssetServer) -> Vec<ClipFormatError> {
        self.clips
            .iter()
            .enumerate()
            .filter_map(|(i, handle)| {
                let LoadState::Failed(why) = server.load_state(handle) else {
                    return None;
                };
                let mut at = self.references.get(i).cloned().unwrap_or(ClipFormatError {
                    path: handle.path().map_or_else(String::new, ToString::to_string),
                    line: 1,
                    column: 1,
                    message: String::new(),
                });
                at.message = format!("{} did not load: {}", at.message, load_error_message(&why));
                Some(at)
            })
            .collect()
    }

    /// The same, synced by `markers` (in the order they come round each cycle).
    #[must_use]
    pub fn with_sync_markers(
        mut self,
        markers: impl IntoIterator<Item = impl Into<String>>,
    ) -> Self {
        self.sync_markers = markers.into_iter().map(Into::into).collect();
        self
    }

    /// The same, its parameter 0 the root speed to reach (see [`match_speed`](Self::match_speed)).
    #[must_use]
    pub fn with_speed_matching(mut self) -> Self {
        self.match_speed = true;
        self
    }

    /// Writes each clip's weight for `parameters` into `weights` (one per clip; a 1D space
    /// reads `parameters.x`).
    ///
    /// # Errors
    /// [`BlendSpaceError::Length`] when `weights` has not one entry per clip.
    pub fn weights(&self, parameters: Vec2, weights: &mut [f32]) -> Result<(), BlendSpaceError> {
        self.space.weights(parameters.to_array(), weights)
    }
}

/// Plays a [`BlendSpace`] on the skeleton whose root holds this and a [`PlayClip`](super::PlayClip): its
/// clips become override layers under the `PlayClip`'s own, once every clip has loaded (the
/// plugin's, in [`ClipBlend::driven_layers`]: the `PlayClip` stays as the user wrote it, and a
/// layer over the arms stays on top), weighted for `parameters` and played in step. At `weight` 1 and without a mask the blend
/// space is the whole pose (the `PlayClip`'s own clip shows only where no clip of the space
/// animates a joint); below 1 it blends over what is under it, as a layer does.
///
/// The `PlayClip`'s own clip must be a loaded clip (the idle, say): its layers, these among
/// them, are bound with it.
///
/// Set `parameters` every frame (a speed from the controller); the clips' clocks are driven
/// from here (their `speed` is overwritten each frame), at the skeleton clock's speed
/// (negative plays the blend backward) and pause. Each clip with weight fires its own
/// markers ([`MarkerCrossed`](crate::MarkerCrossed) names its layer): synced clips cross
/// their sync markers in the same frame.
#[derive(Component, Clone, Debug)]
pub struct PlayBlendSpace {
    /// The blend space.
    pub space: Handle<BlendSpace>,
    /// Its parameters (a 1D space reads `x`).
    pub parameters: Vec2,
    /// The group's weight over what is under it.
    pub weight: f32,
    /// The joints the group covers, or `None` for all its clips animate (set before the
    /// layers are made).
    pub mask: Option<LayerMask>,
    /// The common phase in [0, 1).
    phase: f32,
    /// Phase per second of the skeleton's clock, this frame.
    rate: f32,
    /// Each clip's weight this frame, side by side (summing to 1).
    weights: Vec<f32>,
    /// Where the clips' layers start in the skeleton's layers, and what they were made from.
    bound: Option<Bound>,
    /// Whether the clips that stop this skeleton's blend space (they failed to load) have
    /// been reported: once per skeleton.
    reported: bool,
}

/// The layers a [`PlayBlendSpace`] made, and each clip's cycle.
#[derive(Clone, Debug)]
struct Bound {
    space: AssetId<BlendSpace>,
    first_layer: usize,
    /// Per clip, its cycle, or `None` for a clip that keeps its own time.
    cycles: Vec<Option<SyncCycle>>,
    /// Per clip, its root's ground speed (metres per second of clip time).
    speeds: Vec<f32>,
}

impl PlayBlendSpace {
    /// Plays `space` at `parameters`, at full weight over every joint its clips animate.
    #[must_use]
    pub fn new(space: Handle<BlendSpace>, parameters: Vec2) -> Self {
        Self {
            space,
            parameters,
            weight: 1.0,
            mask: None,
            phase: 0.0,
            rate: 0.0,
            weights: Vec::new(),
            bound: None,
            reported: false,
        }
    }

    /// The same at `weight`.
    #[must_use]
    pub fn with_weight(mut self, weight: f32) -> Self {
        self.weight = weight;
        self
    }

    /// The same, masked.
    #[must_use]
    pub fn with_mask(mut self, mask: LayerMask) -> Self {
        self.mask = Some(mask);
        self
    }

    /// The clips' common phase in [0, 1): 0 at the first sync marker (or a clip's start).
    #[must_use]
    pub fn phase(&self) -> f32 {
        self.phase
    }

    /// Phase per second this frame (at the skeleton clock's speed 1): the blended rate, the
    /// weighted mean of the synced clips' rates (scaled to the speed with `match_speed`).
    #[must_use]
    pub fn rate(&self) -> f32 {
        self.rate
    }

    /// Each clip's weight this frame, in the blend space's order, side by side (they sum to
    /// 1 before the group's `weight`). Empty until the clips have loaded.
    #[must_use]
    pub fn weights(&self) -> &[f32] {
        &self.weights
    }

    /// Where the clips' layers start in the skeleton's layers ([`ClipBlend::layers`]: the
    /// drivers' first, so also in [`ClipBlend::driven_layers`]), once made.
    #[must_use]
    pub fn first_layer(&self) -> Option<usize> {
        self.bound.as_ref().map(|b| b.first_layer)
    }
}

/// Each clip's cycle for `space`: by the sync markers where a clip has them all, its own
/// time where it lacks some (`None`), by normalised time for all when none has them all.
pub(crate) fn cycles(space: &BlendSpace, clips: &[&KeyframeClip]) -> Vec<Option<SyncCycle>> {
    let by_markers: Vec<Option<SyncCycle>> = clips
        .iter()
        .map(|clip| {
            let times: Option<Vec<f32>> = space
                .sync_markers
                .iter()
                .map(|name| {
                    clip.markers()
                        .iter()
                        .find(|m| &m.name == name)
                        .map(|m| m.time)
                })
                .collect();
            times
                .filter(|t| !t.is_empty())
                .and_then(|t| SyncCycle::with_markers(clip.duration(), &t).ok())
        })
        .collect();
    if by_markers.iter().any(Option::is_some) {
        return by_markers;
    }
    clips
        .iter()
        .map(|clip| SyncCycle::normalized(clip.duration()).ok())
        .collect()
}

/// What driving blend spaces reads and writes on a root.
type Driving = (
    Entity,
    &'static mut PlayBlendSpace,
    &'static AnimationClock,
    &'static mut ClipBlend,
);

/// Makes each blend space's layers once its clips load, then each frame weighs its clips,
/// advances the common phase and sets each clip's clock to land on it; before the clocks
/// advance.
pub(crate) fn drive_blend_spaces(
    _: OnMainThread,
    time: Res<Time>,
    mut assets: DrivenAssets,
    mut roots: Query<Driving>,
) {
    let dt = time.delta_secs();
    // Edited or reloaded: a blend space, or a clip whose markers or motion its cycles hold.
    let edited_spaces: Vec<_> =
        changed_assets(&mut assets.space_events, Changes::Modified).collect();
    let edited_clips: Vec<_> = changed_assets(&mut assets.clip_events, Changes::Modified).collect();
    let DrivenAssets {
        spaces,
        clips,
        server,
        ..
    } = &assets;
    for (root, mut player, clock, mut blend) in &mut roots {
        if blend.waiting_for_assets() {
            continue; // Bound and driven once its clips have loaded.
        }
        let player = &mut *player;
        let Some(space) = spaces.get(&player.space) else {
            continue;
        };
        let stale = player.bound.as_ref().is_none_or(|b| {
            b.space != player.space.id()
                || edited_spaces.contains(&b.space)
                || space.clips.iter().any(|c| edited_clips.contains(&c.id()))
        });
        if stale && !bind_layers(root, player, &mut blend, space, clips, server.as_deref()) {
            continue;
        }
        if player.bound.is_none() {
            continue;
        }
        if space
            .weights(player.parameters, &mut player.weights)
            .is_err()
        {
            continue;
        }
        let step = if clock.paused { 0.0 } else { dt * clock.speed };
        player.rate = phase_rate(player, space);
        let advance = player.rate * step;
        let next = (player.phase + advance).rem_euclid(1.0);
        drive_layers(player, &mut blend, (advance, step, next));
        player.phase = next;
    }
}

/// The assets driving reads: the blend spaces, their clips, the edits to either, and the
/// asset server (to say which clip failed to load).
#[derive(SystemParam)]
pub(crate) struct DrivenAssets<'w, 's> {
    spaces: Res<'w, Assets<BlendSpace>>,
    clips: Res<'w, Assets<KeyframeClip>>,
    space_events: MessageReader<'w, 's, AssetEvent<BlendSpace>>,
    clip_events: MessageReader<'w, 's, AssetEvent<KeyframeClip>>,
    server: Option<Res<'w, AssetServer>>,
}

/// Makes `space`'s clips into the drivers' layers (under the `PlayClip`'s own), once every clip has loaded
/// (a space bound before, another one or an edited one, has its old layers taken out
/// first). Whether it bound; a clip that failed to load is reported once, naming the line of
/// the file that names it.
fn bind_layers(
    root: Entity,
    player: &mut PlayBlendSpace,
    blend: &mut ClipBlend,
    space: &BlendSpace,
    clips: &Assets<KeyframeClip>,
    server: Option<&AssetServer>,
) -> bool {
    let loaded: Option<Vec<&KeyframeClip>> = space.clips.iter().map(|h| clips.get(h)).collect();
    let Some(loaded) = loaded else {
        // Bound once every clip is in; one that failed never comes.
        if let Some(server) = server.filter(|_| !player.reported) {
            for failure in space.failed_clips(server) {
                error!("skeleton {root}: its blend space cannot play: {failure}");
                player.reported = true;
            }
        }
        return false;
    };
    if let Some(old) = player.bound.take() {
        let end = (old.first_layer + old.cycles.len()).min(blend.driven.len());
        blend.driven.drain(old.first_layer.min(end)..end);
    }
    // Under the other layers: a wave over the arms stays on top of the locomotion.
    let first_layer = 0;
    let cycles = cycles(space, &loaded);
    for (i, (handle, cycle)) in space.clips.iter().zip(&cycles).enumerate() {
        // Each clip starts where the common phase has it.
        let start = cycle.as_ref().map_or(0.0, |c| c.time(player.phase));
        let mut layer = ClipLayer::new(handle.clone())
            .with_weight(0.0)
            .with_clock(AnimationClock::default().with_time(start));
        layer.mask = player.mask.clone();
        blend.driven.insert(first_layer + i, layer);
    }
    blend.driven_revision = blend.driven_revision.wrapping_add(1);
    player.bound = Some(Bound {
        space: player.space.id(),
        first_layer,
        cycles,
        speeds: loaded
            .iter()
            .map(|c| c.root_motion().map_or(0.0, |r| r.motion.speed()))
            .collect(),
    });
    player.weights = vec![0.0; space.clips.len()];
    info!(
        "skeleton {root}: blend space of {} clips bound",
        space.clips.len()
    );
    true
}

/// The common phase's rate this frame: the synced clips' weighted mean rate, or with speed
/// matching the rate at which the blended root motion covers parameter 0's speed (where the
/// weighted clips move at all).
fn phase_rate(player: &PlayBlendSpace, space: &BlendSpace) -> f32 {
    let Some(bound) = player.bound.as_ref() else {
        return 0.0;
    };
    let phase = player.phase;
    let synced = (bound.cycles.iter().zip(&player.weights))
        .filter_map(|(cycle, &w)| Some((cycle.as_ref()?, w)));
    let rate = blended_phase_rate(synced, phase);
    // Metres the weighted clips' root motion covers per unit of phase.
    let per_phase_speed: f32 = bound
        .cycles
        .iter()
        .zip(&player.weights)
        .zip(&bound.speeds)
        .filter_map(|((cycle, &w), &speed)| {
            let cycle = cycle.as_ref().filter(|_| w > 0.0)?;
            Some(w * speed / cycle.phase_rate(phase))
        })
        .sum();
    if space.match_speed && per_phase_speed > 1e-6 {
        player.parameters.x.max(0.0) / per_phase_speed
    } else {
        rate
    }
}

/// Sets each clip's layer for this frame: its stacked weight (side-by-side shares turned
/// into the weights layers stack by, bottom up: each takes its share of everything under
/// it) and its clock's speed, so that its own advance of `step` lands it on the common
/// phase `next`, `advance` phase ahead.
fn drive_layers(
    player: &PlayBlendSpace,
    blend: &mut Mut<ClipBlend>,
    (advance, step, next): (f32, f32, f32),
) {
    let Some(bound) = player.bound.as_ref() else {
        return;
    };
    let group = player.weight.max(0.0);
    let mut below = (1.0 - group).max(0.0);
    let layers = &mut blend.bypass_change_detection().driven[bound.first_layer..];
    for (i, layer) in layers.iter_mut().take(bound.cycles.len()).enumerate() {
        let share = group * player.weights[i];
        below += share;
        layer.weight = if below > 0.0 { share / below } else { 0.0 };
        let Some(own) = layer.clock.as_mut() else {
            continue;
        };
        own.speed = match bound.cycles[i].as_ref() {
            // Lands on the common phase: the clip time from where it is to there, in
            // the direction of travel, whole loops included.
            // (Below a ten-thousandth of a cycle it holds: a clock already on the phase
            // could read a whole loop ahead from rounding.)
            Some(cycle) if advance.abs() > 1e-4 => {
                let duration = cycle.duration();
                let target = cycle.time(next);
                let loops = advance.abs().floor() * duration;
                let ahead = if advance >= 0.0 {
                    (target - own.time).rem_euclid(duration) + loops
                } else {
                    -((own.time - target).rem_euclid(duration) + loops)
                };
                ahead / step
            }
            Some(_) => 0.0,
            None => 1.0,
        };
    }
}

/// One clip of a blend space file and its place.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ClipAt {
    clip: String,
    at: At,
}

/// A clip's place in the file: a number on a line, or a pair on a plane.
enum At {
    One(f32),
    Two((f32, f32)),
}

impl<'de> Deserialize<'de> for At {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        deserializer.deserialize_any(AtVisitor)
    }
}

/// Reads [`At`], naming both forms when the value is neither (an untagged enum would say
/// only that no variant matched).
struct AtVisitor;

impl<'de> serde::de::Visitor<'de> for AtVisitor {
    type Value = At;

    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("a number, or a pair (x, y) for 2D")
    }

    fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<At, E> {
        Ok(At::One(v as f32))
    }

    fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<At, E> {
        Ok(At::One(v as f32))
    }

    fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<At, E> {
        Ok(At::One(v as f32))
    }

    fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> Result<At, A::Error> {
        let mut next = |i| {
            seq.next_element::<f32>()?
                .ok_or_else(|| serde::de::Error::invalid_length(i, &self))
        };
        let (x, y) = (next(0)?, next(1)?);
        if seq.next_element::<serde::de::IgnoredAny>()?.is_some() {
            return Err(serde::de::Error::invalid_length(3, &self));
        }
        Ok(At::Two((x, y)))
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct BlendSpaceFile {
    #[serde(default)]
    sync_markers: Vec<String>,
    #[serde(default)]
    match_speed: bool,
    clips: Vec<ClipAt>,
}

/// Loads [`BlendSpace`]s from `*.blend.ron` files; the clips they name load as dependencies,
/// their paths relative to the file.
#[derive(Default, TypePath)]
pub struct BlendSpaceLoader;

impl AssetLoader for BlendSpaceLoader {
    type Asset = BlendSpace;
    type Settings = ();
    type Error = RonAssetLoadError;

    async fn load(
        &self,
        reader: &mut dyn Reader,
        _settings: &(),
        load_context: &mut LoadContext<'_>,
    ) -> Result<BlendSpace, Self::Error> {
        let (text, path) = read_text(reader, load_context).await?;
        let file: BlendSpaceFile = parse_ron(&text, &path)?;
        let references = clip_references(&file, &text, &path);
        let fail = |error: BlendSpaceError| located(error, &references, &text, &path);
        let base = load_context.path().clone();
        let mut handles = Vec::with_capacity(file.clips.len());
        for entry in &file.clips {
            let resolved = base.resolve_embed(&AssetPath::parse(&entry.clip));
            handles.push(load_context.load::<KeyframeClip>(resolved));
        }
        let space = space_of(&file, handles).map_err(fail)?;
        let mut space = space.with_sync_markers(file.sync_markers);
        space.match_speed = file.match_speed;
        space.references = references;
        Ok(space)
    }

    fn extensions(&self) -> &[&str] {
        &["blend.ron"]
    }
}

/// Where the file names each clip, in order (a clip named twice is found twice), so errors
/// about a clip point at its line.
fn clip_references(file: &BlendSpaceFile, text: &str, path: &str) -> Vec<ClipFormatError> {
    let mut from = 0;
    file.clips
        .iter()
        .map(|entry| {
            let quoted = format!("\"{}\"", entry.clip);
            let offset = text[from..].find(&quoted).map_or(0, |i| from + i);
            from = offset + quoted.len();
            error_at_offset(text, path, offset, format!("clip {quoted}"))
        })
        .collect()
}

/// A blend space's points' error at the clip it is about (or the file's `clips`).
fn located(
    error: BlendSpaceError,
    references: &[ClipFormatError],
    text: &str,
    path: &str,
) -> ClipFormatError {
    let point = match error {
        BlendSpaceError::NotFinite { index, .. } => Some(index),
        BlendSpaceError::Duplicate { second, .. } => Some(second),
        BlendSpaceError::Empty | BlendSpaceError::Length { .. } => None,
    };
    let mut at = point
        .and_then(|i| references.get(i).cloned())
        .unwrap_or_else(|| {
            error_at_offset(text, path, text.find("clips").unwrap_or(0), String::new())
        });
    at.message = error.to_string();
    at
}

/// The space the file's places make of `handles`: 1D where every place is a number, else 2D
/// (a number then being (x, 0)).
fn space_of(
    file: &BlendSpaceFile,
    handles: Vec<Handle<KeyframeClip>>,
) -> Result<BlendSpace, BlendSpaceError> {
    let ones: Option<Vec<f32>> = file
        .clips
        .iter()
        .map(|c| match c.at {
            At::One(x) => Some(x),
            At::Two(_) => None,
        })
        .collect();
    if let Some(at) = ones {
        BlendSpace::one_d(handles.into_iter().zip(at))
    } else {
        let at = file.clips.iter().map(|c| match c.at {
            At::One(x) => [x, 0.0],
            At::Two((x, y)) => [x, y],
        });
        BlendSpace::two_d(handles.into_iter().zip(at))
    }
}
