//! Sampling a skeleton's float tracks each frame: every playing layer's at its time,
//! weighed as its pose is, blended, and written.

use super::{ClipCurves, CurveBinding, CurveLayer, Output, PlayingCurves, Rebound, Written};
use crate::play::{BlendMode, ClipBlend, LayerMask, MAX_LAYERS, PlayClip};
use crate::schedule::OnMainThread;
use crate::skeleton::AnimationClock;
use bevy::prelude::*;
use quat_anim::pose::{FloatLayer, blend_floats};

/// Below this total weight of the override layers at a float, its default makes up the
/// difference: the pose's rule for a joint ([`REST_THRESHOLD`](crate::pose)).
const DEFAULT_THRESHOLD: f32 = 0.1;

#[cfg(feature = "morph")]
type MorphWrite<'w, 's> = Query<'w, 's, &'static mut bevy::mesh::morph::MorphWeights>;
#[cfg(not(feature = "morph"))]
type MorphWrite<'w, 's> = Query<'w, 's, ()>;

impl CurveLayer {
    /// Samples every track at `t` into the layer's values.
    fn sample(&mut self, t: f32, outputs: &[Output]) {
        let tracks = self.tracks.values().zip(&self.lands).zip(&mut self.cursors);
        for ((track, &output), cursor) in tracks {
            let Some(o) = outputs.get(output) else {
                continue;
            };
            track.sample_into(t, cursor, &mut self.values[o.start..o.start + o.width]);
        }
    }

    /// This frame's coverage of each float: 1 where the layer has a track (as wide as the
    /// track), times the weight of the mask's entry naming its target where the layer is
    /// masked (0 where none does), 0 elsewhere.
    fn weigh(&mut self, outputs: &[Output], mask: Option<&LayerMask>) {
        self.weights.fill(0.0);
        for ((target, track), &output) in self.tracks.iter().zip(&self.lands) {
            let Some(o) = outputs.get(output) else {
                continue;
            };
            let coverage = mask.map_or(1.0, |m| {
                let entry = m.entries.iter().find(|e| e.joint == target.name());
                entry.map_or(0.0, |e| e.weight)
            });
            let n = track.width().min(o.width);
            self.weights[o.start..o.start + n].fill(coverage);
        }
    }

    /// This additive layer's weights at `weight`: 0 where an offset is not a sum (a
    /// rotation property), which it leaves as the layers under it blend it.
    fn add_at(&mut self, weight: f32, outputs: &[Output]) {
        for output in outputs {
            let share = if output.adds { weight } else { 0.0 };
            for w in &mut self.weights[output.start..output.start + output.width] {
                *w *= share;
            }
        }
    }

    /// Stacks this override layer at `weight` over what lies under it (the pose's rule: at
    /// each float it takes m = weight × coverage of what `remaining` holds, and leaves
    /// 1 − m of it below).
    fn stack(&mut self, weight: f32, remaining: &mut [f32]) {
        for (w, left) in self.weights.iter_mut().zip(remaining) {
            let m = (weight * *w).clamp(0.0, 1.0);
            *w = m * *left;
            *left *= 1.0 - m;
        }
    }

    /// The bottom of the stack: `share` of what the layers above left, where it covers a
    /// float.
    fn take_remaining(&mut self, share: f32, remaining: &[f32]) {
        for (w, left) in self.weights.iter_mut().zip(remaining) {
            *w *= share * left;
        }
    }

    fn as_float_layer(&self) -> FloatLayer<'_> {
        FloatLayer {
            values: &self.values,
            weights: &self.weights,
        }
    }
}

/// Up to [`MAX_LAYERS`] float layers (the base and the clip fading out among them) as the
/// blend job takes them, on the stack: no allocation per frame.
struct FloatLayers<'a> {
    layers: [FloatLayer<'a>; MAX_LAYERS],
    len: usize,
}

impl<'a> FloatLayers<'a> {
    fn new() -> Self {
        let none = FloatLayer {
            values: &[],
            weights: &[],
        };
        Self {
            layers: [none; MAX_LAYERS],
            len: 0,
        }
    }

    fn push(&mut self, layer: FloatLayer<'a>) {
        if let Some(slot) = self.layers.get_mut(self.len) {
            *slot = layer;
            self.len += 1;
        }
    }

    fn as_slice(&self) -> &[FloatLayer<'a>] {
        &self.layers[..self.len]
    }
}

/// Samples every skeleton's float tracks at its layers' times, blends them by its layers'
/// weights and writes them: its curves into its [`ClipCurves`], morph weights into their
/// entities' `MorphWeights`, properties by the command it queues while any is bound. A target entity gone since its binding is bound again next
/// frame (and warned about there, then written no more).
pub(crate) fn sample_curves(
    _: OnMainThread,
    mut roots: Query<(
        &AnimationClock,
        &PlayClip,
        &ClipBlend,
        &mut CurveBinding,
        &mut ClipCurves,
    )>,
    mut morphs: MorphWrite,
    mut rebound: ResMut<Rebound>,
    mut playing: ResMut<PlayingCurves>,
    mut commands: Commands,
) {
    if playing.1 {
        commands.queue(super::property::write_properties);
    }
    // A root despawned (or its clip taken away) since it was bound leaves the list.
    playing.0.retain(|&root| roots.contains(root));
    for &root in &playing.0 {
        let Ok((clock, play, blend, mut binding, mut curves)) = roots.get_mut(root) else {
            continue;
        };
        let binding = &mut *binding;
        blend_skeleton(clock, play, blend, binding);
        #[cfg_attr(not(feature = "morph"), allow(unused_mut))]
        let mut lost = false;
        for output in &binding.outputs {
            let values = &binding.blended[output.start..output.start + output.width];
            match &output.written {
                Some(Written::Curve(i)) => {
                    if let Some(value) = curves.values.get_mut(*i) {
                        *value = values[0];
                    }
                }
                Some(Written::Morph(entity)) => {
                    #[cfg(feature = "morph")]
                    {
                        lost |= !super::morph::write(&mut morphs, *entity, values);
                    }
                    #[cfg(not(feature = "morph"))]
                    let _ = (entity, &mut morphs);
                }
                // Written through reflection after this (`property::write_properties`).
                Some(Written::Property(..)) | None => {}
            }
        }
        if lost {
            rebound.0.push(root);
        }
    }
}

/// One skeleton's floats sampled and blended into its binding's `blended`.
fn blend_skeleton(
    clock: &AnimationClock,
    play: &PlayClip,
    blend: &ClipBlend,
    binding: &mut CurveBinding,
) {
    let CurveBinding {
        outputs,
        defaults,
        blended,
        remaining,
        base,
        fading,
        layers,
        ..
    } = binding;
    remaining.fill(1.0);
    let bound_layers = blend.layer_count(play).min(layers.len());
    let playing = |i: usize| blend.layer(play, i).filter(|l| l.weight > 0.0);
    for i in (0..bound_layers).rev() {
        let (Some(layer), Some(bound)) = (playing(i), layers[i].as_mut()) else {
            continue;
        };
        bound.sample(layer.time(clock), outputs);
        bound.weigh(outputs, layer.mask.as_ref());
        match layer.mode {
            BlendMode::Override => bound.stack(layer.weight, remaining),
            BlendMode::Additive => bound.add_at(layer.weight, outputs),
        }
    }
    let fade = blend.crossfade_weight().zip(blend.fading_time());
    let base_share = fade.map_or(1.0, |(w, _)| w);
    if let Some(base) = base.as_mut() {
        base.sample(clock.time, outputs);
        base.weigh(outputs, None);
        base.take_remaining(base_share, remaining);
    }
    let fading = fade.zip(fading.as_mut()).map(|((w, time), fading)| {
        fading.sample(time, outputs);
        fading.weigh(outputs, None);
        fading.take_remaining(1.0 - w, remaining);
        &*fading
    });
    let (mut overrides, mut additives) = (FloatLayers::new(), FloatLayers::new());
    for under in base.as_ref().into_iter().chain(fading) {
        overrides.push(under.as_float_layer());
    }
    for (i, bound) in layers[..bound_layers].iter().enumerate() {
        let (Some(layer), Some(bound)) = (playing(i), bound.as_ref()) else {
            continue;
        };
        match layer.mode {
            BlendMode::Override => overrides.push(bound.as_float_layer()),
            BlendMode::Additive => additives.push(bound.as_float_layer()),
        }
    }
    let done = blend_floats(
        overrides.as_slice(),
        additives.as_slice(),
        defaults,
        DEFAULT_THRESHOLD,
        blended,
    );
    debug_assert!(done.is_ok(), "floats sized at binding: {done:?}");
}
