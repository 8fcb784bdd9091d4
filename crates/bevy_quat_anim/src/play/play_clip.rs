//! What a user asks a skeleton to play: a clip, layers over it (override or additive,
//! masked, on their own clocks) and crossfades.

use super::TransitionMode;
use crate::clip::KeyframeClip;
use crate::skeleton::AnimationClock;
use bevy::prelude::*;

/// Plays a [`KeyframeClip`] on the skeleton below this entity (its root), whose
/// [`AnimationClock`] gives the time, with any number of [`ClipLayer`]s over it. The clips
/// are bound to the joints by name when they load, when they are hot-reloaded, when the
/// clips played (or the layers' mask joints) change and when joints join; weights, speeds,
/// times and pause are read every frame and never rebind.
///
/// ```no_run
/// # use bevy::prelude::*;
/// # use bevy_quat_anim::prelude::*;
/// fn start(mut commands: Commands, assets: Res<AssetServer>) {
///     let wave = ClipLayer::new(assets.load("clips/wave.qanim.ron"))
///         .with_mask(LayerMask::new().with_below("spine", 1.0));
///     commands.spawn(PlayClip::new(assets.load("clips/walk.qanim.ron")).with_layer(wave));
/// }
/// fn stop_walking(mut players: Query<&mut PlayClip>, assets: Res<AssetServer>) {
///     for mut player in &mut players {
///         player.crossfade_to(assets.load("clips/idle.qanim.ron"), 0.4);
///     }
/// }
/// ```
#[derive(Component, Clone, Debug, Reflect)]
#[reflect(Component, Debug, Clone)]
// Its `ClipBlend` and `RootMotionDelta`, the plugin's state beside it, are required by
// `play::build` (they name this file, not it them).
#[require(AnimationClock)]
pub struct PlayClip {
    /// The clip playing: the base layer, at the skeleton's clock, covering its joints fully.
    pub clip: Handle<KeyframeClip>,
    /// Layers over the base, each over those before it: an override layer at weight w (times
    /// its mask) takes that share of each joint it covers from everything under it (weight 1
    /// replaces, as Unity's and Unreal's layers do), then the additive layers add their
    /// offsets on top. Joints no layer covers are at their rest ([`JointRest`](crate::JointRest)).
    pub layers: Vec<ClipLayer>,
    /// A crossfade requested by [`crossfade_to`](Self::crossfade_to), started at the next
    /// binding. (Not reflected: the mode is quat-anim's, which knows nothing of Bevy.)
    #[reflect(ignore)]
    pub(crate) pending_crossfade: Option<(Handle<KeyframeClip>, f32, TransitionMode)>,
}

/// How a [`ClipLayer`] combines with what is under it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Reflect)]
pub enum BlendMode {
    /// A pose over what is under it: at weight w (times its mask) it takes the share w of
    /// each joint it covers (1 replaces, 0.5 is half and half), the rotations blended by
    /// their normalised weighted sum.
    #[default]
    Override,
    /// Offsets (a clip made of offsets from a reference, e.g. with
    /// [`quat_anim::pose::make_additive`]) applied on top as base · offset^weight,
    /// base + weight · offset for translations.
    Additive,
}

/// The most layers a skeleton blends (the crossfade's two included); more are bound but not
/// played, with a warning.
pub const MAX_LAYERS: usize = 16;

/// Which joints a [`ClipLayer`] plays, each with a weight. A joint takes the weight of the
/// entry naming it, else of the nearest ancestor's entry marked `below`, else 0.
#[derive(Clone, Debug, Default, PartialEq, Reflect)]
pub struct LayerMask {
    /// The entries; their weights may change every frame, their joints decide the binding.
    pub entries: Vec<MaskEntry>,
}

/// One joint of a [`LayerMask`].
#[derive(Clone, Debug, PartialEq, Reflect)]
pub struct MaskEntry {
    /// The joint's name.
    pub joint: String,
    /// Whether the entry also covers every joint below this one (down to a joint with an
    /// entry of its own).
    pub below: bool,
    /// The weight, usually in [0, 1].
    pub weight: f32,
}

impl LayerMask {
    /// A mask of no joints.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// The same with `joint` alone at `weight`.
    #[must_use]
    pub fn with(mut self, joint: impl Into<String>, weight: f32) -> Self {
        self.entries.push(MaskEntry {
            joint: joint.into(),
            below: false,
            weight,
        });
        self
    }

    /// The same with `joint` and everything below it at `weight`.
    #[must_use]
    pub fn with_below(mut self, joint: impl Into<String>, weight: f32) -> Self {
        self.entries.push(MaskEntry {
            joint: joint.into(),
            below: true,
            weight,
        });
        self
    }

    /// The joints that decide a binding: each entry's name and reach.
    pub(crate) fn shape(&self) -> impl Iterator<Item = (&str, bool)> {
        self.entries.iter().map(|e| (e.joint.as_str(), e.below))
    }
}

/// A layer of a [`PlayClip`]: a clip, its weight, how it blends, which joints it covers and
/// which clock plays it.
#[derive(Clone, Debug, Reflect)]
pub struct ClipLayer {
    /// The clip.
    pub clip: Handle<KeyframeClip>,
    /// The layer's weight, read every frame: 0 leaves the layer out (and unsampled).
    pub weight: f32,
    /// Override or additive.
    pub mode: BlendMode,
    /// The joints it covers, with weights; `None` for every joint its clip animates.
    pub mask: Option<LayerMask>,
    /// Its own clock (advanced by the frame's time times the skeleton's speed, paused with
    /// the skeleton, its duration its clip's), or `None` to play at the skeleton's time.
    pub clock: Option<AnimationClock>,
    /// What the panel calls it ("wave"); `None` numbers it.
    pub name: Option<String>,
}

impl ClipLayer {
    /// An override layer of `clip` at weight 1 on the skeleton's clock, over the joints its
    /// clip animates.
    #[must_use]
    pub fn new(clip: Handle<KeyframeClip>) -> Self {
        Self {
            clip,
            weight: 1.0,
            mode: BlendMode::Override,
            mask: None,
            clock: None,
            name: None,
        }
    }

    /// An additive layer of `clip` at `weight`, looping on its own clock.
    #[must_use]
    pub fn additive(clip: Handle<KeyframeClip>, weight: f32) -> Self {
        Self {
            weight,
            mode: BlendMode::Additive,
            clock: Some(AnimationClock::default()),
            ..Self::new(clip)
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

    /// The same on its own clock.
    #[must_use]
    pub fn with_clock(mut self, clock: AnimationClock) -> Self {
        self.clock = Some(clock);
        self
    }

    /// The same, named (what the panel shows).
    #[must_use]
    pub fn with_name(mut self, name: impl Into<String>) -> Self {
        self.name = Some(name.into());
        self
    }

    /// The time the layer is sampled at, given the skeleton's.
    #[must_use]
    pub fn time(&self, skeleton: &AnimationClock) -> f32 {
        self.clock.as_ref().map_or(skeleton.time, |c| c.time)
    }
}

/// The weights of override layers (bottom first) that give the pose in the shares
/// `shares`, side by side, over what lies under them holding `under`: stacking makes each
/// layer take its weight of everything beneath it, so a layer's weight is its share over
/// the sum of its own and all below it (0 where that sum is 0). How a state machine lays
/// its weighed clips on layers, and what a game setting blends by hand calls.
///
/// ```
/// use bevy_quat_anim::weights_from_shares;
/// // 30 % of the first layer's clip, 70 % of the second's, none of the third's, nothing
/// // left to the base: the first layer at 1 (over the base), the second at 0.7 of it.
/// let weights: Vec<f32> = weights_from_shares(0.0, [0.3, 0.7, 0.0]).collect();
/// assert_eq!(weights, [1.0, 0.7, 0.0]);
/// ```
pub fn weights_from_shares(
    under: f32,
    shares: impl IntoIterator<Item = f32>,
) -> impl Iterator<Item = f32> {
    shares.into_iter().scan(under, |below, share| {
        *below += share;
        Some(if *below > 0.0 { share / *below } else { 0.0 })
    })
}

impl PlayClip {
    /// Plays `clip`.
    #[must_use]
    pub fn new(clip: Handle<KeyframeClip>) -> Self {
        Self {
            clip,
            layers: Vec::new(),
            pending_crossfade: None,
        }
    }

    /// The same with a layer over it.
    #[must_use]
    pub fn with_layer(mut self, layer: ClipLayer) -> Self {
        self.layers.push(layer);
        self
    }

    /// The same with an additive layer of `clip` at `weight`, looping on its own clock
    /// ([`ClipLayer::additive`]).
    #[must_use]
    pub fn with_additive(self, clip: Handle<KeyframeClip>, weight: f32) -> Self {
        self.with_layer(ClipLayer::additive(clip, weight))
    }

    /// Switches to `clip` over `duration` seconds: the current clip keeps playing while its
    /// weight falls smoothly (smoothstep) to 0 and the new one, started at time 0, rises to 1,
    /// the two blended as two override layers. A duration of 0 switches at once.
    pub fn crossfade_to(&mut self, clip: Handle<KeyframeClip>, duration: f32) {
        self.transition_to(clip, duration, TransitionMode::Crossfade);
    }

    /// Switches to `clip` (started at time 0) by `mode` over `duration` seconds: a crossfade
    /// as [`crossfade_to`](Self::crossfade_to), an inertialization (the new clip at once,
    /// the joints' differences from the old one decaying, only the new clip sampled), or a
    /// cut. Interrupting an inertialization under way, an inertialization starts from its
    /// output and a crossfade fades out of its output (its offsets decaying on in the clip
    /// fading out); a cut ends its offsets with it.
    pub fn transition_to(
        &mut self,
        clip: Handle<KeyframeClip>,
        duration: f32,
        mode: TransitionMode,
    ) {
        let from = std::mem::replace(&mut self.clip, clip);
        self.pending_crossfade = Some((from, duration.max(0.0), mode));
    }
}
