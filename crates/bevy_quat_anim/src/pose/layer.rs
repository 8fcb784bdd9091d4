//! One bound layer: a shared clip (a [`TrackSet`] or a compressed clip) as one skeleton plays
//! it, with its cursors, where each track lands in the pose, and the buffers it is sampled
//! and weighed into.

use crate::play::LayerMask;
pub use crate::play::MAX_LAYERS;
use quat_anim::TrackSet;
use quat_anim::pose::{self, BlendLayer, ClipSource, LocalPose, SamplingContext, SharedClip};
use std::sync::Arc;

/// One shared clip as one skeleton plays it: the shared keys, this skeleton's cursors, where
/// each track lands in the pose, and the buffers the layer is sampled and weighed into.
#[derive(Clone, Debug, Default)]
pub(crate) struct BoundLayer {
    pub(super) set: SharedClip,
    pub(super) context: SamplingContext,
    /// Whether sampling may leave a covered slot's rotation as the pose holds it (a
    /// compressed clip's rotations at the rest): a pose sampled into must hold the rest's
    /// rotations there first.
    pub(super) leaves_rotations: bool,
    /// Per track, the slot it lands in (`None`: no joint of that name).
    slots: Vec<Option<u32>>,
    /// Per slot, the mask entry that weighs it, for masked layers.
    mask_entries: Option<Vec<Option<u16>>>,
    /// The tracks that land in a slot its mask (if any) names, each with that slot, in
    /// order: what sampling reads and where it writes, resolved at binding.
    covered: Vec<(u32, u32)>,
    /// Those slots, in the same order: the joints the layer can weigh on.
    covered_slots: Vec<u32>,
    /// Whether those are the slots 0, 1, 2, ... in order (a base, a state machine's clip
    /// over the whole skeleton): then the per-slot steps run over plain slices, which the
    /// compiler vectorises, instead of by index.
    in_order: bool,
    /// Whether the layer holds offsets (missing channels are no offset) or a pose (missing
    /// channels are the rest).
    additive: bool,
    /// The blending buffers, made by [`prepare`](Self::prepare) the first time the layer is
    /// blended (a base that plays alone never needs them, and stays small and dense).
    buffers: Option<Box<LayerBuffers>>,
}

/// What blending a layer needs beyond its cursors.
#[derive(Clone, Debug, Default)]
struct LayerBuffers {
    /// The layer in slot order, sampled straight into it; a channel a track lacks holds the
    /// rest (override layers) or no offset (additive ones), as does a slot it does not
    /// cover.
    pose: LocalPose,
    /// Per slot, this frame's weight (coverage, 1 where a track lands and its mask if any
    /// names the slot, times the mask's entry; then its stacked share); 0 on the slots it
    /// does not cover, which are never written.
    joint_weights: Vec<f32>,
}

impl BoundLayer {
    /// A layer of `set` whose track `i` lands in `slots[i]`. An additive layer's missing
    /// channels are no offset; an override layer's, the rest.
    pub(crate) fn new(
        set: SharedClip,
        slots: Vec<Option<u32>>,
        additive: bool,
        mask_entries: Option<Vec<Option<u16>>>,
    ) -> Self {
        // A track weighs on nothing where it lands in no slot, or in one its mask leaves out
        // (its weight there is 0 whatever the mask's entries say): never sampled.
        let covered: Vec<(u32, u32)> = (0..set.track_count())
            .filter_map(|track| {
                let slot = slots.get(track).copied().flatten()?;
                let named = mask_entries
                    .as_ref()
                    .is_none_or(|e| e.get(slot as usize).copied().flatten().is_some());
                Some((u32::try_from(track).ok()?, slot)).filter(|_| named)
            })
            .collect();
        let covered_slots: Vec<u32> = covered.iter().map(|&(_, slot)| slot).collect();
        let in_order = covered_slots
            .iter()
            .enumerate()
            .all(|(i, &slot)| slot as usize == i);
        Self {
            in_order,
            leaves_rotations: set.leaves_rotations(),
            context: SamplingContext::new(&set),
            slots,
            mask_entries,
            covered,
            covered_slots,
            additive,
            buffers: None,
            set,
        }
    }

    /// The slots the layer can weigh on (its tracks' that its mask names), in its tracks'
    /// order.
    pub(super) fn covered_slots(&self) -> &[u32] {
        &self.covered_slots
    }

    /// Makes the blending buffers for a pose of `rest.len()` slots, once per binding.
    fn prepare(&mut self, rest: &LocalPose) {
        let additive = self.additive;
        self.buffers.get_or_insert_with(|| {
            let pose = if additive {
                LocalPose::identity(rest.len())
            } else {
                rest.clone()
            };
            // Every frame writes the covered slots' weights before the blend reads them
            // (`weigh`, `take_remaining`); the others stay 0.
            Box::new(LayerBuffers {
                pose,
                joint_weights: vec![0.0; rest.len()],
            })
        });
    }

    /// The base of a skeleton built from joints' own tracks: track `i` is slot `i`.
    pub(crate) fn base(set: Arc<TrackSet>) -> Self {
        let slots = (0..set.len()).map(|i| u32::try_from(i).ok()).collect();
        Self::new(SharedClip::Tracks(set), slots, false, None)
    }

    /// The number of tracks of its clip.
    pub(super) fn track_count(&self) -> usize {
        self.set.track_count()
    }

    /// Whether the layer, unmasked, lands a track in each of the first `slots` slots in
    /// order and nowhere else: at full weight it hides every other layer under it.
    pub(super) fn covers_every_slot(&self, slots: usize, masked: bool) -> bool {
        !masked
            && self.mask_entries.is_none()
            && slots_in_order((self.in_order, &self.covered_slots), slots) == Some(slots)
    }

    /// Samples the layer at `t` straight into `out`, each covered track into its slot; the
    /// other channels and slots of `out` keep what they hold. What a layer that hides
    /// everything under it is sampled into instead of its buffers.
    pub(super) fn sample_into(&mut self, t: f32, out: &mut LocalPose) {
        let sampled = pose::sample_tracks(&self.set, t, &self.covered, &mut self.context, out);
        debug_assert!(sampled.is_ok(), "pose sized at binding: {sampled:?}");
    }

    /// The time of the clip's last key.
    pub(crate) fn duration(&self) -> f32 {
        self.set.duration()
    }

    /// The slots of the tracks that have a translation (or, with `scale`, a scale) channel:
    /// the slots whose `Transform` channel the plugin writes.
    pub(super) fn channel_slots(&self, scale: bool) -> impl Iterator<Item = usize> + '_ {
        self.slots
            .iter()
            .enumerate()
            .filter_map(move |(track, slot)| {
                let has = if scale {
                    self.set.has_scale(track)
                } else {
                    self.set.has_translation(track)
                };
                slot.filter(|_| has).map(|s| s as usize)
            })
    }

    /// Samples the layer at `t` into its pose, in slot order: only the tracks it covers
    /// ([`covered_slots`](Self::covered_slots)), each straight into its slot, so a layer
    /// masked to a leg reads the leg's.
    pub(super) fn sample(&mut self, t: f32, rest: &LocalPose) {
        self.prepare(rest);
        let Some(buffers) = self.buffers.as_deref_mut() else {
            return;
        };
        let sampled = pose::sample_tracks(
            &self.set,
            t,
            &self.covered,
            &mut self.context,
            &mut buffers.pose,
        );
        debug_assert!(sampled.is_ok(), "buffers sized at binding: {sampled:?}");
    }

    /// [`sample`](Self::sample), unless the layers above leave it no share of any slot it
    /// covers (a state machine's or a blend space's clip at full weight over every joint
    /// under it): then its keys are not read. Its weights, stacked on or taken from
    /// `remaining`, then come out 0, so what its buffers held last is never blended in.
    pub(super) fn sample_unless_covered(&mut self, t: f32, rest: &LocalPose, remaining: &[f32]) {
        let hidden = self.buffers.is_some()
            && match slots_in_order((self.in_order, &self.covered_slots), remaining.len()) {
                Some(n) => remaining[..n].iter().all(|&left| left <= 0.0),
                None => self
                    .covered_slots
                    .iter()
                    .all(|&slot| remaining.get(slot as usize).is_none_or(|&left| left <= 0.0)),
            };
        if !hidden {
            self.sample(t, rest);
        }
    }

    /// The layer's last sampled pose, by slot (`None` before it is first sampled).
    pub(super) fn pose(&self) -> Option<&LocalPose> {
        self.buffers.as_deref().map(|b| &b.pose)
    }

    /// Its pose buffer, to write a transformed pose into.
    pub(super) fn pose_mut(&mut self) -> Option<&mut LocalPose> {
        self.buffers.as_deref_mut().map(|b| &mut b.pose)
    }

    /// This frame's per-slot weights: the coverage, times the mask's entry weights where the
    /// layer is masked. Only the covered slots are visited: the others' weights stay 0.
    pub(super) fn weigh(&mut self, mask: Option<&LayerMask>) {
        let Some(buffers) = self.buffers.as_deref_mut() else {
            return;
        };
        let masked = self.mask_entries.as_ref().zip(mask);
        if let (None, Some(n)) = (
            masked,
            slots_in_order(
                (self.in_order, &self.covered_slots),
                buffers.joint_weights.len(),
            ),
        ) {
            // The coverage, 1, at each slot.
            buffers.joint_weights[..n].fill(1.0);
            return;
        }
        for &slot in &self.covered_slots {
            let slot = slot as usize;
            let entry = masked.map(|(entries, mask)| {
                entries
                    .get(slot)
                    .copied()
                    .flatten()
                    .and_then(|e| mask.entries.get(e as usize))
                    .map_or(0.0, |e| e.weight)
            });
            // The coverage (1 here) times the entry's weight.
            buffers.joint_weights[slot] = entry.unwrap_or(1.0);
        }
    }

    /// Stacks this override layer, at `weight`, over what lies under it: at each slot it
    /// takes the share m = weight × mask (in [0, 1]) of what `remaining` (the share the
    /// layers above left) still holds, and leaves 1 − m of it for the layers below. Only the
    /// covered slots are visited: elsewhere m is 0, which leaves `remaining` as it is.
    pub(super) fn stack(&mut self, weight: f32, remaining: &mut [f32]) {
        let Some(buffers) = self.buffers.as_deref_mut() else {
            return;
        };
        let take = |w: &mut f32, left: &mut f32| {
            let m = (weight * *w).clamp(0.0, 1.0);
            *w = m * *left;
            *left *= 1.0 - m;
        };
        let len = buffers.joint_weights.len().min(remaining.len());
        if let Some(n) = slots_in_order((self.in_order, &self.covered_slots), len) {
            let weights = buffers.joint_weights[..n].iter_mut();
            weights
                .zip(&mut remaining[..n])
                .for_each(|(w, left)| take(w, left));
            return;
        }
        for &slot in &self.covered_slots {
            take(
                &mut buffers.joint_weights[slot as usize],
                &mut remaining[slot as usize],
            );
        }
    }

    /// The bottom of the stack (the base, or the clip fading out): all that the layers above
    /// left, where it covers a slot (the others' weights stay 0).
    pub(super) fn take_remaining(&mut self, remaining: &[f32]) {
        let Some(buffers) = self.buffers.as_deref_mut() else {
            return;
        };
        // The coverage (1 here) times what is left.
        let len = buffers.joint_weights.len().min(remaining.len());
        if let Some(n) = slots_in_order((self.in_order, &self.covered_slots), len) {
            buffers.joint_weights[..n].copy_from_slice(&remaining[..n]);
            return;
        }
        for &slot in &self.covered_slots {
            buffers.joint_weights[slot as usize] = remaining[slot as usize];
        }
    }

    /// The layer as the blend job takes it, once sampled (`None` before).
    pub(super) fn blend_layer(&self, weight: f32) -> Option<BlendLayer<'_>> {
        let buffers = self.buffers.as_deref()?;
        Some(BlendLayer::new(&buffers.pose, weight).masked(&buffers.joint_weights))
    }
}

/// How many slots a layer covers (`covered`, and whether they are in order), where they are
/// the first ones in order and `len` (an array's length) holds them all: the per-slot steps'
/// slice form. A free function, so that it borrows those two fields only.
fn slots_in_order((in_order, covered): (bool, &[u32]), len: usize) -> Option<usize> {
    (in_order && covered.len() <= len).then_some(covered.len())
}

#[cfg(test)]
mod tests {
    use super::*;
    use quat_anim::{Interpolation, Quat, RotationTrack};

    /// A layer of three still tracks landing in slots 0, 1, 2 of a five-slot pose.
    fn layer() -> (BoundLayer, LocalPose) {
        let still = RotationTrack::new(vec![0.0], vec![Quat::IDENTITY], Interpolation::Slerp)
            .expect("one key");
        let set = Arc::new(TrackSet::new([(&still, None); 3]));
        let layer = BoundLayer::new(
            SharedClip::Tracks(set),
            vec![Some(0), Some(1), Some(2)],
            false,
            None,
        );
        (layer, LocalPose::identity(5))
    }

    #[test]
    fn slots_in_order_take_the_slice_form_with_the_same_results_as_by_index() {
        let (fast, rest) = layer();
        assert!(fast.in_order);
        let mut by_index = fast.clone();
        by_index.in_order = false;
        let mut outcomes = Vec::new();
        for mut layer in [fast, by_index] {
            layer.sample(0.0, &rest);
            layer.weigh(None);
            let mut remaining = vec![1.0, 0.5, 0.0, 0.8, 1.0];
            layer.stack(0.7, &mut remaining);
            let stacked = layer.blend_layer(1.0).expect("sampled").joint_weights;
            let stacked = stacked.expect("weighed").to_vec();
            layer.take_remaining(&remaining);
            let taken = layer
                .buffers
                .as_ref()
                .expect("sampled")
                .joint_weights
                .clone();
            outcomes.push((stacked, remaining, taken));
        }
        assert_eq!(outcomes[0], outcomes[1]);
        // Slot 0: m = 0.7 of 1; slot 1: 0.7 of 0.5; slot 2: nothing left; 3 and 4 untouched.
        let (stacked, remaining, _) = &outcomes[0];
        assert_eq!(stacked[..3], [0.7, 0.35, 0.0]);
        assert_eq!(stacked[3..], [0.0, 0.0]);
        assert!((remaining[0] - 0.3).abs() < 1e-6 && (remaining[1] - 0.15).abs() < 1e-6);
        assert_eq!(remaining[2..], [0.0, 0.8, 1.0]);
    }

    #[test]
    fn a_layer_whose_slots_are_not_the_first_in_order_goes_by_index() {
        let still = RotationTrack::new(vec![0.0], vec![Quat::IDENTITY], Interpolation::Slerp)
            .expect("one key");
        let set = Arc::new(TrackSet::new([(&still, None); 2]));
        let layer = BoundLayer::new(SharedClip::Tracks(set), vec![Some(1), Some(0)], false, None);
        assert!(!layer.in_order);
    }
}
