//! What a skeleton plays, bound to its pose's slots: the rest, the base layer, the clip fading
//! out and the layers over them.

use super::layer::BoundLayer;
use super::skeleton_pose::{SCALED, SkeletonPose, TRANSLATED};
use crate::clip::KeyframeClip;
use bevy::prelude::*;
use quat_anim::pose::LocalPose;

/// What a skeleton plays, on its clock entity (a required component of the clock, so binding
/// changes it in place): the rest pose, the base layer, the clip fading out and the layers
/// over them.
#[derive(Component, Clone, Debug, Default)]
pub(crate) struct PoseBinding {
    /// The rest of each slot's joint (identity for a slot no joint takes).
    pub(crate) rest: LocalPose,
    pub(crate) base: BoundLayer,
    /// The clip fading out during a crossfade.
    pub(crate) fading: Option<BoundLayer>,
    /// The [`PlayClip`](crate::PlayClip)'s layers, in its order (`None` for a layer whose clip is not loaded).
    pub(crate) layers: Vec<Option<BoundLayer>>,
    /// What the binding was made from, so a changed `PlayClip` rebinds only when it differs.
    pub(crate) key: BindingKey,
    /// Per slot, the share of the joint the override layers stacked so far leave: a buffer
    /// of the sampling step.
    pub(super) remaining: Vec<f32>,
}

/// What decides a [`PlayClip`](crate::PlayClip) binding: the clips (base, fading, each layer's) and each
/// layer's mask joints. Weights are not part of it.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct BindingKey {
    pub(crate) clips: Vec<Option<AssetId<KeyframeClip>>>,
    pub(crate) masks: Vec<Option<Vec<(String, bool)>>>,
    /// The drivers' layers' revision ([`ClipBlend`](crate::ClipBlend)'s) bound.
    pub(crate) driven_revision: u32,
}

impl PoseBinding {
    /// Binds `base` (and no layers yet) over `rest` in place, and sizes `pose` to the rest's
    /// slots, counting the binding; [`mark_channels`](Self::mark_channels) follows once the
    /// layers are in.
    pub(crate) fn rebind(&mut self, pose: &mut SkeletonPose, rest: LocalPose, base: BoundLayer) {
        let bindings = pose.bindings.saturating_add(1);
        *pose = SkeletonPose {
            pose: rest.clone(),
            channels: vec![0; rest.len()],
            bindings,
        };
        *self = Self {
            remaining: vec![1.0; rest.len()],
            rest,
            base,
            fading: None,
            layers: Vec::new(),
            key: BindingKey::default(),
        };
    }

    /// Marks the slots whose translations and scales any bound layer animates, once the
    /// layers are in.
    pub(crate) fn mark_channels(&self, pose: &mut SkeletonPose) {
        let layers = std::iter::once(&self.base)
            .chain(self.fading.as_ref())
            .chain(self.layers.iter().flatten());
        for layer in layers {
            for slot in layer.channel_slots(false) {
                pose.channels[slot] |= TRANSLATED;
            }
            for slot in layer.channel_slots(true) {
                pose.channels[slot] |= SCALED;
            }
        }
    }

    /// The time of the base tracks' last key.
    pub(crate) fn duration(&self) -> f32 {
        self.base.duration()
    }
}
