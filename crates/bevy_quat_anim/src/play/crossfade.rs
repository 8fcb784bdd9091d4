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

/// A switch of the drivers' layers inertialized ([`TransitionMode::Inertialize`]): a state
/// machine's transition or a one-shot's blend in or out. On its frame the layers' weights
/// jump to the new ones; sampling blends the pose once more at the weights before the switch
/// (the layers' clocks kept running through that frame), and the difference decays.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct LayerSwitch {
    /// Which switch (a new one each time), so sampling starts each once.
    pub(crate) serial: u32,
    /// Per driven layer, its weight before the switch (a layer past its end: 0).
    pub(crate) source: Vec<f32>,
    /// Clip seconds of the skeleton's clock since the switch: 0 on its frame, negative on
    /// the frame before where the switch made layers (they are bound, and the switch starts,
    /// on the next).
    pub(crate) elapsed: f32,
    /// How long its offsets take to decay.
    pub(crate) duration: f32,
    /// The switch still decaying that this one interrupted, and how far into it the frame
    /// of this one's `elapsed` 0 is: its offsets are part of where the joints are.
    pub(crate) interrupted: Option<f32>,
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
    /// The drivers' inertialized switch under way.
    #[reflect(ignore)]
    pub(crate) switch: Option<LayerSwitch>,
    /// The serial of the last switch.
    pub(crate) switches: u32,
    /// The driven layers' weights as the frame's drivers found them, for a switch's source.
    #[reflect(ignore)]
    pub(crate) weights_before: Vec<f32>,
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
            switch: None,
            switches: 0,
            weights_before: Vec::new(),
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

    /// During a crossfade, the seconds since it began.
    #[must_use]
    pub fn crossfade_elapsed(&self) -> Option<f32> {
        self.fade
            .as_ref()
            .filter(|f| f.mode == TransitionMode::Crossfade)
            .map(|f| f.elapsed)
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

    /// During an inertialized switch of the drivers' layers (a state machine's transition, a
    /// one-shot's blend in or out, by [`TransitionMode::Inertialize`]), the clip seconds since
    /// the switch and the offsets' duration.
    #[must_use]
    pub fn switch_inertialization(&self) -> Option<(f32, f32)> {
        self.switch
            .as_ref()
            .map(|s| (s.elapsed.max(0.0), s.duration))
    }

    /// Keeps the driven layers' weights as they are before the drivers change them: the
    /// source of a switch this frame may start.
    pub(crate) fn keep_weights_before(&mut self) {
        self.weights_before.clear();
        let weights = self.driven.iter().map(|l| l.weight);
        self.weights_before.extend(weights);
    }

    /// A driven layer inserted at `at` (it played nothing before this frame), which rebinds.
    pub(crate) fn insert_driven(&mut self, at: usize, layer: ClipLayer) {
        self.driven.insert(at, layer);
        if at <= self.weights_before.len() {
            self.weights_before.insert(at, 0.0);
        }
        self.driven_revision = self.driven_revision.wrapping_add(1);
    }

    /// The driven layers in `range` removed, which rebinds; a switch under way is dropped
    /// with them (its source weights are theirs).
    pub(crate) fn remove_driven(&mut self, range: std::ops::Range<usize>) {
        self.driven.drain(range.clone());
        let kept =
            range.start.min(self.weights_before.len())..range.end.min(self.weights_before.len());
        self.weights_before.drain(kept);
        self.switch = None;
        self.driven_revision = self.driven_revision.wrapping_add(1);
    }

    /// The frame's end of driving for the switch: a new one over `duration` (`Some`), from
    /// the weights [`keep_weights_before`](Self::keep_weights_before) kept, taking in the
    /// one under way (`step` clip seconds on from its last frame); else the one under way
    /// moves on by `step`, and ends once its offsets are spent. Where the drivers made
    /// layers this frame (`rebinding`), the new one starts on the next, once they are bound.
    pub(crate) fn drive_switch(&mut self, new: Option<f32>, step: f32, rebinding: bool) {
        let running = self
            .switch
            .take()
            .map(|mut s| {
                s.elapsed += step;
                s
            })
            .filter(|s| s.elapsed < s.duration);
        self.switch = match new {
            Some(duration) => {
                self.switches = self.switches.wrapping_add(1).max(1);
                let wait = if rebinding { step } else { 0.0 };
                Some(LayerSwitch {
                    serial: self.switches,
                    source: self.weights_before.clone(),
                    elapsed: -wait,
                    duration: duration.max(0.0),
                    interrupted: running.map(|s| s.elapsed + wait),
                })
            }
            None => running,
        };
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
