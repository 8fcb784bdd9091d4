//! The Sample step: each skeleton's layers sampled at its clocks' times and blended into its
//! pose.

use super::binding::PoseBinding;
use super::layer::MAX_LAYERS;
use super::skeleton_pose::EditsPose;
use super::skeleton_pose::SkeletonPose;
use crate::play::{BlendMode, ClipBlend, PlayClip};
use crate::schedule::{OnMainThread, PassRuns};
use crate::skeleton::AnimationClock;
use bevy::prelude::*;
use quat_anim::pose::{self, Inertialization, LocalPose};

/// An inertialization under way on a skeleton ([`TransitionMode::Inertialize`]): the job,
/// started at its first sampled frame, and the pose buffer it writes into (by slot).
///
/// [`TransitionMode::Inertialize`]: crate::TransitionMode::Inertialize
#[derive(Clone, Debug)]
pub(crate) struct Inertia {
    job: Inertialization,
    /// Each frame's output, swapped with the pose it is made from.
    output: LocalPose,
}

/// An inertialization taken from a binding a switch replaced: the state, each of its slots'
/// joint, and how far into it the switch came.
pub(crate) struct Carried {
    pub(crate) inertia: Box<Inertia>,
    pub(crate) joints: Vec<Entity>,
    pub(crate) since: f32,
}

/// An interrupted inertialization in a new binding: its slot for each of the new binding's.
#[derive(Clone, Debug)]
pub(crate) struct Interrupted {
    inertia: Box<Inertia>,
    /// Per new slot, the interrupted one's slot of the same joint.
    old_slot: Vec<Option<usize>>,
    since: f32,
}

impl Interrupted {
    /// `carried` matched to the slots of `joints` (a new binding's, per slot).
    pub(crate) fn new(carried: Carried, joints: &[Entity]) -> Self {
        let old_slot = joints
            .iter()
            .map(|joint| {
                (*joint != Entity::PLACEHOLDER)
                    .then(|| carried.joints.iter().position(|j| j == joint))
                    .flatten()
            })
            .collect();
        Self {
            inertia: carried.inertia,
            old_slot,
            since: carried.since,
        }
    }

    /// `pose` (by the new binding's slots) with the interrupted offsets, `step` clip seconds
    /// before the switch, added: what the interrupted transition was outputting.
    fn carry_on(&self, pose: &mut LocalPose, step: f32) {
        let n = self.inertia.job.len();
        let mut old = LocalPose::identity(n);
        for (new, old_slot) in self.old_slot.iter().enumerate() {
            if let (Some(o), Some(joint)) = (*old_slot, pose.joint(new)) {
                old.set_joint(o, joint);
            }
        }
        let mut out = LocalPose::identity(n);
        let applied = self.inertia.job.apply(self.since - step, &old, &mut out);
        debug_assert!(applied.is_ok(), "poses sized alike: {applied:?}");
        for (new, old_slot) in self.old_slot.iter().enumerate() {
            if let Some(joint) = old_slot.and_then(|o| out.joint(o)) {
                pose.set_joint(new, joint);
            }
        }
    }
}

/// Where a skeleton's inertialization stands this frame: clip seconds since the switch, its
/// duration, and the old clip's time now.
#[derive(Clone, Copy, Debug)]
struct Inertial {
    since: f32,
    duration: f32,
    from_time: f32,
}

/// Starts `binding`'s inertialization if this is its first frame: the clip left (the fading
/// layer) sampled where it was at the switch and a step before (with the offsets of an
/// inertialization the switch interrupted added), the new base where it was at the switch
/// (its start: the same pose stands for a step before).
fn start_inertia(binding: &mut PoseBinding, clock: &AnimationClock, at: Inertial) {
    if binding.inertia.is_some() {
        return;
    }
    let rest = &binding.rest;
    let n = rest.len();
    let copy = |layer: &mut super::layer::BoundLayer, t: f32| {
        layer.sample(t.max(0.0), rest);
        layer.pose().cloned().unwrap_or_else(|| rest.clone())
    };
    let switch_from = at.from_time - at.since;
    let Some(fading) = binding.fading.as_mut() else {
        return;
    };
    let mut source = copy(fading, switch_from);
    let mut source_before = copy(fading, switch_from - Inertialization::RATE_STEP);
    // Interrupting one under way: the source is its output, offsets and all.
    if let Some(interrupted) = binding.interrupted.take() {
        interrupted.carry_on(&mut source, 0.0);
        interrupted.carry_on(&mut source_before, Inertialization::RATE_STEP);
    }
    let target = copy(&mut binding.base, clock.time - at.since);
    let mut job = Inertialization::new(n);
    let started = job.start(
        (&source, &source_before),
        (&target, &target),
        Inertialization::RATE_STEP,
        at.duration,
    );
    debug_assert!(started.is_ok(), "poses sized at binding: {started:?}");
    binding.inertia = Some(Box::new(Inertia {
        job,
        output: LocalPose::identity(n),
    }));
}

/// Adds the inertialization's decayed offsets to `target` (the new clip's pose now, by
/// slot), in place.
fn apply_inertia(inertia: &mut Inertia, since: f32, target: &mut LocalPose) {
    let applied = inertia.job.apply(since, target, &mut inertia.output);
    debug_assert!(applied.is_ok(), "poses sized at binding: {applied:?}");
    std::mem::swap(target, &mut inertia.output);
}

/// Below this total weight of the override layers at a joint, the rest pose makes up the
/// difference, so a joint whose layers fade out slides to rest instead of popping.
const REST_THRESHOLD: f32 = 0.1;

/// What sampling reads and writes on a clock entity.
pub(crate) type Sampling = (
    &'static AnimationClock,
    Option<(&'static PlayClip, &'static ClipBlend)>,
    &'static mut PoseBinding,
    &'static mut SkeletonPose,
);

/// Whether the `GlobalTransform` pass ([`crate::propagation`]) samples a skeleton itself,
/// right before it walks the skeleton's joints, while the pose is still in the cache: on
/// each clock, set by the pass when it builds the skeleton's list. The Sample step leaves
/// such a skeleton pending (unless something edits its pose in between, [`EditsPose`]), and
/// the pass samples it by [`sample_pending`]. A skeleton nested under another's joint is
/// never left to the pass: the outer walk reads its pose, in whatever order the two come.
#[derive(Component, Clone, Copy, Debug, Default)]
pub(crate) struct PassSampling {
    walked: bool,
    pending: bool,
}

impl PassSampling {
    /// Tells the Sample step whether the pass samples this skeleton from now on.
    pub(crate) fn set_walked(&mut self, walked: bool) {
        self.walked = walked;
    }
}

/// Samples every bound skeleton at its clocks' times into its [`SkeletonPose`]: each playing
/// layer sampled into its own buffer, then blended by [`pose::blend`] (override layers
/// normalised over the joints they cover, the crossfade as two of them, additive layers on
/// top, the rest pose where nothing covers a joint). A skeleton playing only its base at full
/// weight samples straight into its pose. Skeletons are independent, so this runs in
/// parallel on Bevy's task pool, one skeleton at a time per thread. Skeletons the
/// `GlobalTransform` pass samples are left pending for it ([`PassSampling`]).
pub(crate) fn sample_skeletons(
    _: OnMainThread,
    mut skeletons: Query<(Sampling, &mut PassSampling, Has<EditsPose>)>,
    pass: PassRuns,
) {
    let pass = pass.runs();
    skeletons.par_iter_mut().for_each(
        |((clock, player, mut binding, mut pose), mut deferral, edits)| {
            if pass && !edits && deferral.walked {
                deferral.pending = true;
                return;
            }
            sample_skeleton(clock, player, &mut binding, &mut pose);
        },
    );
}

/// Samples `clock`'s skeleton now if the Sample step left it pending ([`PassSampling`]).
pub(crate) fn sample_pending(
    clock: Entity,
    deferral: &mut PassSampling,
    poses: &mut Query<Sampling>,
) {
    if std::mem::take(&mut deferral.pending)
        && let Ok((time, player, mut binding, mut pose)) = poses.get_mut(clock)
    {
        sample_skeleton(time, player, &mut binding, &mut pose);
    }
}

/// Samples one skeleton's layers at its clocks' times into its pose, blended.
// The per-frame hot path: stack, sample and blend in one pass over the layers, with the
// buffers of each layer touched once while they are in the cache.
fn sample_skeleton(
    clock: &AnimationClock,
    player: Option<(&PlayClip, &ClipBlend)>,
    binding: &mut PoseBinding,
    pose: &mut SkeletonPose,
) {
    // The skeleton's layers (the drivers' then the user's), in the order they were bound.
    let layer_at = |i: usize| player.and_then(|(play, blend)| blend.layer(play, i));
    let bound_layers = player
        .map_or(0, |(play, blend)| blend.layer_count(play))
        .min(binding.layers.len());
    let fade = player.and_then(|(_, blend)| blend.crossfade_weight().zip(blend.fading_time()));
    let inertial = player.and_then(|(_, blend)| {
        let (elapsed, duration) = blend.inertialization()?;
        Some(Inertial {
            since: elapsed * clock.speed.abs(),
            duration,
            from_time: blend.fading_time()?,
        })
    });
    if let Some(at) = inertial {
        start_inertia(binding, clock, at);
    }
    let layered = player.is_some_and(|(play, blend)| blend.layers(play).any(|l| l.weight > 0.0));
    if fade.is_none() && !layered {
        // The base alone, at full weight: straight into the pose, no blend; the
        // slots only other layers animate are at rest.
        let base = &mut binding.base;
        let sampled = pose::sample(&base.set, clock.time, &mut base.context, &mut pose.pose);
        debug_assert!(sampled.is_ok(), "pose sized at binding: {sampled:?}");
        for slot in base.set.len()..binding.rest.len() {
            if let Some(rest) = binding.rest.joint(slot) {
                pose.pose.set_joint(slot, rest);
            }
        }
        if let (Some(at), Some(inertia)) = (inertial, binding.inertia.as_deref_mut()) {
            apply_inertia(inertia, at.since, &mut pose.pose);
        }
        return;
    }
    // Override layers stack from the top: each takes its weight's share of a joint
    // from everything under it; the base and the clip fading out share what is left
    // by the crossfade's weights. The blend job then normalises over the layers that
    // cover each joint, with the rest pose where none does.
    binding.remaining.fill(1.0);
    let rest = &binding.rest;
    for i in (0..bound_layers).rev() {
        let Some(layer) = layer_at(i) else {
            continue;
        };
        let Some(bound) = binding.layers[i].as_mut().filter(|_| layer.weight > 0.0) else {
            continue;
        };
        match layer.mode {
            BlendMode::Override => {
                bound.sample_unless_covered(layer.time(clock), rest, &binding.remaining);
                bound.weigh(layer.mask.as_ref());
                bound.stack(layer.weight, &mut binding.remaining);
            }
            // Added over the overrides' blend, never hidden by them.
            BlendMode::Additive => {
                bound.sample(layer.time(clock), rest);
                bound.weigh(layer.mask.as_ref());
            }
        }
    }
    binding
        .base
        .sample_unless_covered(clock.time, rest, &binding.remaining);
    if let (Some(at), Some(inertia), Some(base)) = (
        inertial,
        binding.inertia.as_deref_mut(),
        binding.base.pose_mut(),
    ) {
        apply_inertia(inertia, at.since, base);
    }
    binding.base.take_remaining(&binding.remaining);
    if let (Some((_, time)), Some(fading)) = (fade, binding.fading.as_mut()) {
        fading.sample_unless_covered(time, rest, &binding.remaining);
        fading.take_remaining(&binding.remaining);
    }
    let base_weight = fade.map_or(1.0, |(w, _)| w);
    let Some(base) = binding.base.blend_layer(base_weight) else {
        return;
    };
    let mut overrides = [base; MAX_LAYERS];
    let mut additives = overrides;
    let (mut n_over, mut n_add) = (1, 0);
    let fading = fade.zip(binding.fading.as_ref());
    if let Some(layer) = fading.and_then(|((w, _), f)| f.blend_layer(1.0 - w)) {
        overrides[n_over] = layer;
        n_over += 1;
    }
    for (i, bound) in binding.layers.iter().enumerate().take(bound_layers) {
        let Some(layer) = layer_at(i) else {
            continue;
        };
        let Some(bound) = bound.as_ref().filter(|_| layer.weight > 0.0) else {
            continue;
        };
        let (slots, count, weight) = match layer.mode {
            // Stacked already: its share is in its joint weights.
            BlendMode::Override => (&mut overrides, &mut n_over, 1.0),
            BlendMode::Additive => (&mut additives, &mut n_add, layer.weight),
        };
        if let (true, Some(blended)) = (*count < MAX_LAYERS, bound.blend_layer(weight)) {
            slots[*count] = blended;
            *count += 1;
        }
    }
    let blended = pose::blend(
        &overrides[..n_over],
        &additives[..n_add],
        &binding.rest,
        REST_THRESHOLD,
        &mut pose.pose,
    );
    debug_assert!(blended.is_ok(), "layers sized at binding: {blended:?}");
}
