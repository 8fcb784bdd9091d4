//! The move a skeleton's clips gave its root this frame, reported on the root.

use bevy::prelude::*;

/// The move a skeleton's clips gave its root this frame (their root motion, see
/// [`KeyframeClip::with_root_motion_from`](crate::KeyframeClip::with_root_motion_from)): each clip's by the clip time its clock covered
/// (signed, so reverse playback moves back and a loop wrap is counted whole), blended by the
/// weights: override layers with root motion (a blend space's clips among them) take their
/// shares from the top down, the base clip and, during a crossfade, the clip fading out
/// (by the crossfade's weights) the rest. On every root with a [`PlayClip`](super::PlayClip);
/// a character controller reads it. The plugin applies it to the root's `Transform` in the
/// `AdvanceTime` step unless `apply` is `false`.
#[derive(Component, Clone, Copy, Debug, PartialEq, Reflect)]
#[reflect(Component, Default, Debug, Clone)]
pub struct RootMotionDelta {
    /// The ground-plane move, in the root's own frame as it was at the frame's start: the
    /// root's translation moves by its rotation times this.
    pub translation: Vec3,
    /// The turn about the root's +Y: its rotation is multiplied by this on the right.
    pub rotation: Quat,
    /// Whether the plugin moves the root by it (default `true`); `false` only reports it.
    pub apply: bool,
}

impl Default for RootMotionDelta {
    fn default() -> Self {
        Self {
            translation: Vec3::ZERO,
            rotation: Quat::IDENTITY,
            apply: true,
        }
    }
}
