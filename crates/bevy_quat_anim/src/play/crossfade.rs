//! The plugin's blending state beside a [`PlayClip`](super::PlayClip): the crossfade in
//! progress, and what the last binding matched.

use super::play_clip::{ClipLayer, PlayClip};
use crate::clip::KeyframeClip;
use bevy::prelude::*;
use quat_anim::state_machine::{Curve, TransitionMode};

/// The fading-out side of a transition: a crossfade's old clip, or the clip an
/// inertialization left (sampled once, at the switch).
#[derive(Clone, Debug, Reflect)]
pub(crate) struct Fade {
    pub(crate) from: Handle<KeyframeClip>,
    /// The old clip's own time, advancing as it fades.
    pub(crate) from_time: f32,
    pub(crate) elapsed: f32,
    pub(crate) duration: f32,
    #[reflect(ignore)]
    pub(crate) mode: TransitionMode,
}

/// A skeleton's blending state, kept by the plugin beside [`PlayClip`](super::PlayClip): the crossfade in
/// progress and the additive layer's time. Read it for the weights a panel shows.
#[derive(Component, Clone, Debug, Reflect)]
#[reflect(Component, Default, Debug, Clone)]
pub struct ClipBlend {
    /// Whether the skeleton waits for what it plays to load before its time starts.
    waiting: bool,
    /// The layers drivers make (a blend space's clips), under the `PlayClip`'s own: the
    /// drivers' output, never written into what the user asked for.
    pub(crate) driven: Vec<ClipLayer>,
    /// Bumped when a driver adds or removes layers: what binding compares to rebind.
    pub(crate) driven_revision: u32,
    pub(crate) fade: Option<Fade>,
    /// The clip time the last frame moved by (signed), for the fading clip's root motion.
    pub(crate) last_step: f32,
    /// The clips already warned about, so each mismatch is reported once.
    pub(crate) warned: Vec<AssetId<KeyframeClip>>,
    pub(crate) unmatched_tracks: Vec<String>,
    pub(crate) unanimated_joints: Vec<String>,
    pub(crate) bound_joints: Vec<String>,
}

impl Default for ClipBlend {
    fn default() -> Self {
        Self {
            waiting: true,
            driven: Vec::new(),
            driven_revision: 0,
            fade: None,
            last_step: 0.0,
            warned: Vec::new(),
            unmatched_tracks: Vec::new(),
            unanimated_joints: Vec::new(),
            bound_joints: Vec::new(),
        }
    }
}

impl ClipBlend {
    /// Whether the skeleton's time has not started yet: until nothing it plays (its clip, its
    /// layers' clips, its blend space and that space's clips) is still loading, its clock,
    /// its layers' clocks, its drivers and its root motion hold. A run so starts the same
    /// frame after its assets arrive, however long they take.
    #[must_use]
    pub fn waiting_for_assets(&self) -> bool {
        self.waiting
    }

    /// The layers drivers play under the [`PlayClip`]'s own (a [`PlayBlendSpace`]'s clips,
    /// weighted and timed by it each frame), bottom first.
    ///
    /// [`PlayBlendSpace`]: super::PlayBlendSpace
    #[must_use]
    pub fn driven_layers(&self) -> &[ClipLayer] {
        &self.driven
    }

    /// Every layer the skeleton plays, bottom first: the drivers' then the [`PlayClip`]'s
    /// own. Layer `i` of this list is what [`MarkerCrossed::layer`](crate::MarkerCrossed)
    /// `Some(i)` names.
    pub fn layers<'a>(
        &'a self,
        play: &'a PlayClip,
    ) -> impl DoubleEndedIterator<Item = &'a ClipLayer> + Clone {
        self.driven.iter().chain(&play.layers)
    }

    /// The number of [`layers`](Self::layers).
    #[must_use]
    pub fn layer_count(&self, play: &PlayClip) -> usize {
        self.driven.len() + play.layers.len()
    }

    /// Layer `i` of [`layers`](Self::layers).
    #[must_use]
    pub fn layer<'a>(&'a self, play: &'a PlayClip, i: usize) -> Option<&'a ClipLayer> {
        match i.checked_sub(self.driven.len()) {
            None => self.driven.get(i),
            Some(own) => play.layers.get(own),
        }
    }

    /// Starts the skeleton's time: what it plays has loaded.
    pub(crate) fn start(&mut self) {
        self.waiting = false;
    }

    /// The weight of the incoming clip during a crossfade, rising smoothly from 0 to 1, or
    /// `None` when no crossfade is in progress.
    #[must_use]
    pub fn crossfade_weight(&self) -> Option<f32> {
        self.fade
            .as_ref()
            .filter(|f| f.mode == TransitionMode::Crossfade)
            .map(|f| smoothstep(f.elapsed, f.duration))
    }

    /// During an inertialization ([`TransitionMode::Inertialize`]), the seconds since the
    /// switch and its duration.
    #[must_use]
    pub fn inertialization(&self) -> Option<(f32, f32)> {
        self.fade
            .as_ref()
            .filter(|f| f.mode == TransitionMode::Inertialize)
            .map(|f| (f.elapsed, f.duration))
    }

    /// The time at which the fading-out clip is sampled, during a crossfade.
    #[must_use]
    pub fn fading_time(&self) -> Option<f32> {
        self.fade.as_ref().map(|f| f.from_time)
    }

    /// The clip's tracks that found no joint of that name at the last binding.
    #[must_use]
    pub fn unmatched_tracks(&self) -> &[String] {
        &self.unmatched_tracks
    }

    /// The skeleton's joints for which the clip had no track at the last binding.
    #[must_use]
    pub fn unanimated_joints(&self) -> &[String] {
        &self.unanimated_joints
    }

    /// The joints the clip's tracks were bound to at the last binding, in the order of the
    /// skeleton's joints: what plays them is `clip.track(name)` of the [`PlayClip`](super::PlayClip)'s clip
    /// (the plugin puts no copies of a clip's tracks on the joints).
    #[must_use]
    pub fn bound_joints(&self) -> &[String] {
        &self.bound_joints
    }
}

/// 3u² − 2u³ of u = elapsed/duration clamped to [0, 1] (the state machines' smooth-step
/// curve, [`Curve::SmoothStep`]): the weight curve of a crossfade, with zero slope at both
/// ends so the blend starts and stops without a jolt.
fn smoothstep(elapsed: f32, duration: f32) -> f32 {
    if duration <= 0.0 {
        return 1.0;
    }
    Curve::SmoothStep.weight(elapsed / duration)
}
