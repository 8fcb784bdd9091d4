//! Binding a skeleton's float tracks: every target its clips animate laid out once, each
//! resolved to what it writes, whenever the skeleton's clips are bound anew.

use super::property::PropertyTargets;
use super::{ClipCurves, CurveBinding, CurveLayer, Output, PlayingCurves, Rebound, Written};
use crate::clip::{CurveTarget, KeyframeClip};
use crate::play::{ClipBlend, PlayClip};
use crate::schedule::OnMainThread;
use bevy::prelude::*;
use quat_anim::TrackCursor;
use std::collections::BTreeMap;

#[cfg(feature = "morph")]
pub(crate) use super::morph::MorphTargets;

/// Without the `morph` feature no entity's morph weights can be found.
#[cfg(not(feature = "morph"))]
#[derive(bevy::ecs::system::SystemParam)]
pub(crate) struct MorphTargets<'w, 's> {
    unused: Query<'w, 's, ()>,
}

#[cfg(not(feature = "morph"))]
impl MorphTargets<'_, '_> {
    /// Never found: the weights are not written.
    pub(super) fn find(&self, _root: Entity, _name: &str) -> Result<(Entity, Vec<f32>), String> {
        let _ = &self.unused;
        Err("writing morph weights needs bevy_quat_anim's `morph` feature".into())
    }

    /// Never: nothing to retry.
    pub(super) fn arrived(&self) -> bool {
        false
    }
}

/// Binds the float tracks of every skeleton whose clips were bound anew this frame (and,
/// where a target was missing, of those whose entities may have arrived): lays out the
/// targets its clips animate, finds what each writes, and gives each layer its cursors and
/// buffers. A target found nowhere is warned about once per binding and left unwritten.
/// Only skeletons with float tracks are sampled for them ([`PlayingCurves`]).
pub(crate) fn bind_curves(
    _: OnMainThread,
    mut rebound: ResMut<Rebound>,
    mut missing: Local<Vec<Entity>>,
    clips: Res<Assets<KeyframeClip>>,
    mut roots: Query<(&PlayClip, &ClipBlend, &mut CurveBinding, &mut ClipCurves)>,
    (morphs, properties): (MorphTargets, PropertyTargets),
    mut playing: ResMut<PlayingCurves>,
) {
    // Whether targets arrived is asked only while some are missing: the question visits every
    // named entity's change tick, which a crowd's frame would pay for nothing.
    let retry = if !missing.is_empty() && (morphs.arrived() || properties.arrived()) {
        std::mem::take(&mut *missing)
    } else {
        Vec::new()
    };
    let first_tries = rebound.0.drain(..).map(|root| (root, true));
    let todo: Vec<(Entity, bool)> = first_tries
        .chain(retry.into_iter().map(|r| (r, false)))
        .collect();
    for (root, first_try) in todo {
        let Ok((play, blend, mut binding, mut curves)) = roots.get_mut(root) else {
            continue;
        };
        let base = clips.get(&play.clip);
        let fading = blend.fade.as_ref().and_then(|f| clips.get(&f.from));
        let layers: Vec<Option<&KeyframeClip>> =
            blend.layers(play).map(|l| clips.get(&l.clip)).collect();
        let all = base.iter().chain(&fading).chain(layers.iter().flatten());
        // Every target, with the widest width any clip gives it.
        let mut widths: BTreeMap<&CurveTarget, usize> = BTreeMap::new();
        for clip in all {
            for (target, track) in clip.curves() {
                let width = widths.entry(target).or_default();
                *width = (*width).max(track.width());
            }
        }
        let names: Vec<String> = widths
            .keys()
            .filter_map(|t| match t {
                CurveTarget::Curve(name) => Some(name.clone()),
                CurveTarget::MorphWeights(_) | CurveTarget::Property(_) => None,
            })
            .collect();
        let mut outputs = Vec::with_capacity(widths.len());
        let mut defaults = Vec::new();
        let mut all_found = true;
        for (&target, &width) in &widths {
            let start = defaults.len();
            let mut adds = true;
            let written = match target {
                CurveTarget::Curve(name) => {
                    defaults.extend(std::iter::repeat_n(0.0, width));
                    names.binary_search(name).ok().map(Written::Curve)
                }
                CurveTarget::MorphWeights(name) => match morphs.find(root, name) {
                    Ok((entity, held)) => {
                        // What the entity held when it was first bound, kept across
                        // rebindings (it holds the blend since).
                        let kept = binding.kept_default(entity, width);
                        let held = kept.unwrap_or(held);
                        defaults.extend((0..width).map(|i| held.get(i).copied().unwrap_or(0.0)));
                        Some(Written::Morph(entity))
                    }
                    Err(why) => {
                        all_found = false;
                        if first_try {
                            warn!("bevy_quat_anim: {root}: the morph weights of {name:?}: {why}");
                        }
                        defaults.extend(std::iter::repeat_n(0.0, width));
                        None
                    }
                },
                CurveTarget::Property(path) => match properties.find(root, path, width) {
                    Ok((entity, property)) => {
                        adds = property.kind.adds();
                        playing.1 = true;
                        let written = Written::Property(entity, property);
                        // Kept across rebindings; else read from the field when first
                        // written (`property::write_properties`).
                        match binding.kept_default_of(&written, width) {
                            Some(kept) => defaults.extend(kept),
                            None => defaults.extend(std::iter::repeat_n(f32::NAN, width)),
                        }
                        Some(written)
                    }
                    Err(why) => {
                        all_found = false;
                        if first_try {
                            let what = format!("{}.{}", path.component, path.field);
                            warn!(
                                "bevy_quat_anim: {root}: the property {what} of {:?}: {why}",
                                path.entity
                            );
                        }
                        defaults.extend(std::iter::repeat_n(0.0, width));
                        None
                    }
                },
            };
            outputs.push(Output {
                target: target.clone(),
                written,
                start,
                width,
                adds,
            });
        }
        let floats = defaults.len();
        let layer_of = |clip: &KeyframeClip| {
            let tracks = clip.shared_curves().clone();
            let lands = tracks
                .keys()
                .map(|t| outputs.iter().position(|o| o.target == *t).unwrap_or(0))
                .collect();
            CurveLayer {
                cursors: vec![TrackCursor::default(); tracks.len()],
                tracks,
                lands,
                values: vec![0.0; floats],
                weights: vec![0.0; floats],
            }
        };
        if !all_found && !missing.contains(&root) {
            missing.push(root);
        }
        let listed = playing.0.iter().position(|&r| r == root);
        match (outputs.is_empty(), listed) {
            (false, None) => playing.0.push(root),
            (true, Some(at)) => {
                playing.0.swap_remove(at);
            }
            _ => {}
        }
        let bound = CurveBinding {
            base: base.map(layer_of),
            fading: fading.map(layer_of),
            layers: layers.iter().map(|c| c.map(layer_of)).collect(),
            blended: defaults.clone(),
            remaining: vec![1.0; floats],
            defaults,
            outputs,
        };
        *binding = bound;
        let values = names.iter().map(|n| curves.get(n).unwrap_or(0.0)).collect();
        *curves = ClipCurves { names, values };
    }
}

impl CurveBinding {
    /// The default this binding gave `entity`'s morph weights, as `width` floats, if it
    /// wrote them.
    fn kept_default(&self, entity: Entity, width: usize) -> Option<Vec<f32>> {
        self.kept_default_of(&Written::Morph(entity), width)
    }

    /// The default this binding gave what `written` writes, as `width` floats, if it wrote
    /// it.
    fn kept_default_of(&self, written: &Written, width: usize) -> Option<Vec<f32>> {
        let output = self
            .outputs
            .iter()
            .find(|o| o.written.as_ref() == Some(written))?;
        let kept = &self.defaults[output.start..output.start + output.width];
        Some(
            (0..width)
                .map(|i| kept.get(i).copied().unwrap_or(0.0))
                .collect(),
        )
    }
}
