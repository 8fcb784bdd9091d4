//! The Sample step: each skeleton's layers sampled at its clocks' times and blended into its
//! pose.

use super::binding::PoseBinding;
use super::layer::BoundLayer;
use super::layer::MAX_LAYERS;
use super::skeleton_pose::EditsPose;
use super::skeleton_pose::SkeletonPose;
use crate::play::{BlendMode, ClipBlend, ClipLayer, PlayClip};
use crate::schedule::{OnMainThread, PassRuns};
use crate::skeleton::{AnimationClock, Repeat};
use bevy::prelude::*;
use quat_anim::pose::{self, BlendLayer, Inertialization, LocalPose};
use std::mem::MaybeUninit;

/// An inertialization under way on a skeleton ([`TransitionMode::Inertialize`]): the job,
/// started at its first sampled frame.
///
/// [`TransitionMode::Inertialize`]: crate::TransitionMode::Inertialize
#[derive(Clone, Debug)]
pub(crate) struct Inertia {
    job: Inertialization,
}

/// An inertialization taken from a binding a switch replaced: the state, each of its slots'
/// joint, and how far into it the switch came.
pub(crate) struct Carried {
    pub(crate) inertia: Box<Inertia>,
    pub(crate) joints: Vec<Entity>,
    pub(crate) since: f32,
}

/// An interrupted inertialization in a new binding, its offsets moved to the new binding's
/// slots of their joints.
#[derive(Clone, Debug)]
pub(crate) struct Interrupted {
    inertia: Box<Inertia>,
    /// Clip seconds into it at the switch that interrupted it.
    since: f32,
}

impl Interrupted {
    /// `carried` matched to the slots of `joints` (a new binding's, per slot).
    pub(crate) fn new(mut carried: Carried, joints: &[Entity]) -> Self {
        carried
            .inertia
            .job
            .remap(&old_slots(joints, &carried.joints));
        Self {
            inertia: carried.inertia,
            since: carried.since,
        }
    }

    /// `pose` (by the new binding's slots) with the interrupted offsets `after` clip seconds
    /// after the switch (negative: before it) added: what the interrupted transition would
    /// be outputting on that pose.
    fn carry_on(&self, pose: &mut LocalPose, after: f32) {
        let applied = self.inertia.job.apply_in_place(self.since + after, pose);
        debug_assert!(applied.is_ok(), "poses sized alike: {applied:?}");
    }
}

/// Per slot of a new binding (its joints `joints`), the slot of the same joint in an old one
/// (`old`), where it had one: how offsets follow their joints across a rebinding.
fn old_slots(joints: &[Entity], old: &[Entity]) -> Vec<Option<usize>> {
    joints
        .iter()
        .map(|joint| {
            (*joint != Entity::PLACEHOLDER)
                .then(|| old.iter().position(|j| j == joint))
                .flatten()
        })
        .collect()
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
        interrupted.carry_on(&mut source_before, -Inertialization::RATE_STEP);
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
    binding.inertia = Some(Box::new(Inertia { job }));
}

/// Adds the inertialization's decayed offsets to `target` (the new clip's pose now, by
/// slot), in place.
fn apply_inertia(inertia: &Inertia, since: f32, target: &mut LocalPose) {
    let applied = inertia.job.apply_in_place(since, target);
    debug_assert!(applied.is_ok(), "poses sized at binding: {applied:?}");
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

/// Samples one skeleton's layers at its clocks' times into its pose, blended, with the
/// offsets of an inertialized switch of its drivers' layers added.
fn sample_skeleton(
    clock: &AnimationClock,
    player: Option<(&PlayClip, &ClipBlend)>,
    binding: &mut PoseBinding,
    pose: &mut SkeletonPose,
) {
    sample_blend(
        clock,
        player,
        binding,
        Blending::NOW,
        (&mut pose.pose, &mut pose.rest_kept),
    );
    match player {
        Some((play, blend)) if blend.switch.is_some() => {
            inertialize_switch(clock, (play, blend), binding, &mut pose.pose);
            pose.rest_kept = false; // its offsets moved every channel
        }
        _ => binding.switch = None,
    }
}

/// Which weights and times a blend of a skeleton's layers takes: this frame's, or (for an
/// inertialized switch's start) those before the switch, a step back.
#[derive(Clone, Copy, Debug)]
struct Blending<'a> {
    /// Per driven layer, the weight it had before the switch, in place of its own (a layer
    /// past the list's end: 0); `None`: each layer's own.
    weights: Option<&'a [f32]>,
    /// Clip seconds of the skeleton's clock every clock steps back by, each at its own
    /// speed.
    back: f32,
}

impl Blending<'_> {
    /// This frame's weights and times.
    const NOW: Self = Self {
        weights: None,
        back: 0.0,
    };

    fn is_now(&self) -> bool {
        self.weights.is_none() && self.back == 0.0
    }

    /// Layer `i`'s weight (`driven` of the layers are the drivers').
    fn weight(&self, i: usize, driven: usize, layer: &ClipLayer) -> f32 {
        match self.weights {
            Some(before) if i < driven => before.get(i).copied().unwrap_or(0.0),
            _ => layer.weight,
        }
    }

    /// `time`, on a playhead moving at `rate` (clip seconds per second of the skeleton's
    /// clock, negative on its way back) by `repeat` over `duration`, stepped back.
    fn time(&self, time: f32, rate: f32, (repeat, duration): (Repeat, f32)) -> f32 {
        if self.back == 0.0 {
            return time;
        }
        let earlier = time - self.back * rate;
        match repeat {
            Repeat::Loop if duration > 0.0 => earlier.rem_euclid(duration),
            // A ping-pong's step back stays on the leg it is on (a turn within the step
            // is not unfolded).
            _ => earlier.clamp(0.0, duration.max(0.0)),
        }
    }
}

/// How fast `clock`'s playhead moves for each clip second of the skeleton's clock: its own
/// speed's size (1 for the skeleton's own clock), negative when it runs backward or on a
/// ping-pong's way back.
fn playhead_rate(clock: &AnimationClock, own_speed: f32) -> f32 {
    if clock.time_is_rising() {
        own_speed.abs()
    } else {
        -own_speed.abs()
    }
}

/// Starts the switch's inertialization on its frame (the pose blended at the weights before
/// it, and a step back, against `target` and a step back; the offsets of one it
/// interrupted kept in the source), then adds its decayed offsets to `target`, in place.
fn inertialize_switch(
    clock: &AnimationClock,
    (play, blend): (&PlayClip, &ClipBlend),
    binding: &mut PoseBinding,
    target: &mut LocalPose,
) {
    let Some(switch) = blend.switch.as_ref() else {
        return;
    };
    let n = target.len();
    let mut inertia = binding
        .switch
        .take()
        .filter(|i| i.job.len() == n)
        .unwrap_or_else(|| SwitchInertia::new(n, binding.skeleton.joints()));
    if switch.elapsed < 0.0 {
        // Its layers bind on the next frame, where it starts; the one it interrupts goes on.
        if let (Some(since), true) = (switch.interrupted, inertia.serial != 0) {
            let applied = inertia.job.apply_in_place(since + switch.elapsed, target);
            debug_assert!(applied.is_ok(), "poses sized alike: {applied:?}");
        }
        binding.switch = Some(inertia);
        return;
    }
    if inertia.serial != switch.serial {
        let step = Inertialization::RATE_STEP;
        let player = Some((play, blend));
        let poses = inertia
            .poses
            .get_or_insert_with(|| Box::new(std::array::from_fn(|_| LocalPose::identity(n))));
        let [source, source_before, target_before] = &mut **poses;
        let before = |back| Blending {
            weights: Some(&switch.source),
            back,
        };
        // Poses of their own, blended whole (never the base alone): what they held is never read.
        let mut kept = false;
        sample_blend(clock, player, binding, before(0.0), (source, &mut kept));
        sample_blend(
            clock,
            player,
            binding,
            before(step),
            (source_before, &mut kept),
        );
        let back = Blending {
            weights: None,
            back: step,
        };
        sample_blend(clock, player, binding, back, (target_before, &mut kept));
        if let (Some(since), true) = (switch.interrupted, inertia.serial != 0) {
            for (pose, at) in [(&mut *source, since), (&mut *source_before, since - step)] {
                let applied = inertia.job.apply_in_place(at, pose);
                debug_assert!(applied.is_ok(), "poses sized alike: {applied:?}");
            }
        }
        let started = inertia.job.start(
            (source, source_before),
            (target, target_before),
            step,
            switch.duration,
        );
        debug_assert!(started.is_ok(), "poses sized alike: {started:?}");
        inertia.serial = switch.serial;
    }
    let applied = inertia.job.apply_in_place(switch.elapsed, target);
    debug_assert!(applied.is_ok(), "poses sized alike: {applied:?}");
    binding.switch = Some(inertia);
}

/// An inertialized switch of a skeleton's drivers' layers under way (the `LayerSwitch` on
/// its [`ClipBlend`]): the job, the joint of each of its slots (it outlives a rebinding, its
/// offsets following their joints) and the poses its start is made from. Held in the
/// binding itself, not boxed: every frame of every inertializing skeleton reads it, and a
/// pointer to chase there stalled the frame on a cache miss per skeleton (perf: 80 % of the
/// Sample step's own time, on the first read of a boxed one).
#[derive(Clone, Debug)]
pub(crate) struct SwitchInertia {
    /// The switch it was started for (0: none yet).
    serial: u32,
    job: Inertialization,
    joints: Vec<Entity>,
    /// Only a start reads these: made at the first, kept for the next.
    poses: Option<Box<[LocalPose; 3]>>,
}

impl SwitchInertia {
    /// None started yet, for a pose of `n` slots whose joints are `joints`' first.
    fn new(n: usize, joints: &[Entity]) -> Self {
        Self {
            serial: 0,
            job: Inertialization::new(n),
            joints: joints.iter().copied().take(n).collect(),
            poses: None,
        }
    }

    /// The same for a skeleton bound again, `n` slots whose joints are `joints`' first: each
    /// slot keeps the offsets its joint had.
    pub(crate) fn rebound(mut self, n: usize, joints: &[Entity]) -> Self {
        let joints: Vec<Entity> = joints.iter().copied().take(n).collect();
        self.job.remap(&old_slots(&joints, &self.joints));
        self.joints = joints;
        self.poses = None;
        self
    }
}

/// Samples a skeleton's layers, by `blending`'s weights and times, blended into `out`;
/// `rest_kept` says whether `out` holds the rest in every translation and scale the base has
/// no track for, and is left saying so ([`SkeletonPose`]'s field of that name).
// The per-frame hot path: stack, sample and blend in one pass over the layers, with the
// buffers of each layer touched once while they are in the cache.
fn sample_blend(
    clock: &AnimationClock,
    player: Option<(&PlayClip, &ClipBlend)>,
    binding: &mut PoseBinding,
    blending: Blending,
    (out, rest_kept): (&mut LocalPose, &mut bool),
) {
    // The skeleton's layers (the drivers' then the user's), in the order they were bound.
    let layer_at = |i: usize| player.and_then(|(play, blend)| blend.layer(play, i));
    let driven = player.map_or(0, |(_, blend)| blend.driven.len());
    let weight_of = |i: usize, layer: &ClipLayer| blending.weight(i, driven, layer);
    let time_of = |layer: &ClipLayer, bound: &BoundLayer| {
        let own = layer.clock.as_ref().unwrap_or(clock);
        let rate = playhead_rate(own, layer.clock.as_ref().map_or(1.0, |c| c.speed));
        blending.time(layer.time(clock), rate, (own.repeat, bound.duration()))
    };
    let layer_count = player.map_or(0, |(play, blend)| blend.layer_count(play));
    let bound_layers = layer_count.min(binding.layers.len());
    let plays = |i: usize| layer_at(i).is_some_and(|layer| weight_of(i, layer) > 0.0);
    let fade = player.and_then(|(_, blend)| blend.crossfade_weight().zip(blend.fading_time()));
    let inertial = player.filter(|_| blending.is_now()).and_then(|(_, blend)| {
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
    let layered = (0..layer_count).any(plays);
    // The playing layers (weight above 0) and how many slots they cover between them, at
    // most: where that is fewer than the pose's, the base is sampled straight into the pose
    // and only those slots are blended (a layer over a leg, an additive lean), each at the
    // cost of a joint of the whole-pose blend.
    let covered: usize = (0..bound_layers)
        .filter(|&i| plays(i))
        .filter_map(|i| binding.layers[i].as_ref())
        .map(|l| l.covered_slots().len())
        .sum();
    let sparse = fade.is_none() && blending.is_now() && covered < binding.rest.len();
    // The one playing layer, where it is an unmasked override at full weight over every slot
    // and no transition is under way.
    let sole_cover = (blending.is_now() && fade.is_none() && inertial.is_none())
        .then(|| {
            let mut playing = (0..layer_count).filter(|&i| plays(i));
            let only = playing.next().filter(|_| playing.next().is_none())?;
            let layer = layer_at(only)?;
            let bound = binding.layers.get(only)?.as_ref()?;
            let full = layer.mode == BlendMode::Override && weight_of(only, layer) >= 1.0;
            let slots = binding.rest.len();
            (full && bound.covers_every_slot(slots, layer.mask.is_some())).then_some(only)
        })
        .flatten();
    if sparse {
        // The base at full weight: straight into the pose; the slots only other layers
        // animate, and the channels it has no track for, are at rest (as the base's own
        // buffers would hold them), put back there unless nothing else wrote them since.
        if !*rest_kept {
            copy_rest(&binding.rest, out, binding.base.leaves_rotations);
        }
        let base = &mut binding.base;
        let sampled = pose::sample(&base.set, clock.time, &mut base.context, out);
        debug_assert!(sampled.is_ok(), "pose sized at binding: {sampled:?}");
        for slot in base.track_count()..binding.rest.len() {
            if let Some(rest) = binding.rest.joint(slot) {
                out.set_joint(slot, rest);
            }
        }
        let inertia = inertial.zip(binding.inertia.as_deref());
        if let Some((at, inertia)) = inertia {
            apply_inertia(inertia, at.since, out);
        }
        // The base alone leaves the rest where it found it; offsets or a blend do not.
        *rest_kept = inertia.is_none() && !layered;
        if !layered {
            return;
        }
    }
    if let Some(i) = sole_cover {
        // One unmasked override layer over every slot at full weight (a state machine or a
        // blend space resting in one clip, a layer that replaces the base): it hides the
        // base and the rest everywhere, so the full blend would give each slot that layer's
        // pose normalised. It is sampled straight into the pose (the channels it lacks at
        // rest, as in its own buffers) and normalised there by `blend_onto` as the pose
        // under, at weight 1: the same operations on the same values, without the buffers.
        if let (Some(layer), Some(bound)) = (layer_at(i), binding.layers[i].as_mut()) {
            let time = time_of(layer, bound);
            let rest = &binding.rest;
            copy_rest(rest, out, bound.leaves_rotations);
            bound.sample_into(time, out);
            *rest_kept = false;
            binding.remaining.fill(1.0);
            let joints = bound.covered_slots();
            let blended = pose::blend_onto(
                &binding.remaining,
                &[],
                &[],
                rest,
                REST_THRESHOLD,
                joints,
                out,
            );
            debug_assert!(blended.is_ok(), "pose sized at binding: {blended:?}");
            return;
        }
    }
    // The blends below write every channel of the slots they cover.
    *rest_kept = false;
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
        let weight = weight_of(i, layer);
        let Some(bound) = binding.layers[i].as_mut().filter(|_| weight > 0.0) else {
            continue;
        };
        let time = time_of(layer, bound);
        match layer.mode {
            BlendMode::Override => {
                bound.sample_unless_covered(time, rest, &binding.remaining);
                bound.weigh(layer.mask.as_ref());
                bound.stack(weight, &mut binding.remaining);
            }
            // Added over the overrides' blend, never hidden by them.
            BlendMode::Additive => {
                bound.sample(time, rest);
                bound.weigh(layer.mask.as_ref());
            }
        }
    }
    if sparse {
        // Only the slots the playing layers cover are blended, the pose there the first layer.
        // One playing layer (the usual case) covers its own slots, each once; several are
        // gathered, each slot once. Every array a skeleton's frame touches is a cache miss
        // in a large crowd, so this reads only the layers' own lists.
        let mut playing = (0..bound_layers)
            .filter(|&i| plays(i))
            .filter_map(|i| binding.layers[i].as_ref());
        let (gathered, marks) = &mut binding.blended;
        let joints: &[u32] = match (playing.next(), playing.next()) {
            (None, _) => &[],
            (Some(only), None) => only.covered_slots(),
            (Some(first), Some(second)) => {
                gathered.clear();
                marks.resize(binding.rest.len(), false);
                for layer in [first, second].into_iter().chain(playing) {
                    for &slot in layer.covered_slots() {
                        if let Some(mark) = marks.get_mut(slot as usize).filter(|m| !**m) {
                            *mark = true;
                            gathered.push(slot);
                        }
                    }
                }
                for &slot in gathered.iter() {
                    marks[slot as usize] = false;
                }
                gathered
            }
        };
        // The base's share of each slot: what the layers above left where it covers the slot
        // (its tracks are the first slots, in order), none past them.
        let base_slots = binding.base.track_count().min(binding.remaining.len());
        binding.remaining[base_slots..].fill(0.0);
        let under = &binding.remaining;
        let (mut overrides, mut additives) = (LayerList::new(), LayerList::new());
        let lists = (&mut overrides, &mut additives);
        playing_layers(lists, &binding.layers[..bound_layers], &mut |i| {
            layer_at(i).map(|l| (l.mode, weight_of(i, l)))
        });
        let blended = pose::blend_onto(
            under,
            overrides.as_slice(),
            additives.as_slice(),
            rest,
            REST_THRESHOLD,
            joints,
            out,
        );
        debug_assert!(blended.is_ok(), "layers sized at binding: {blended:?}");
        return;
    }
    let base_rate = playhead_rate(clock, 1.0);
    let base_time = blending.time(
        clock.time,
        base_rate,
        (clock.repeat, binding.base.duration()),
    );
    binding
        .base
        .sample_unless_covered(base_time, rest, &binding.remaining);
    if let (Some(at), Some(inertia), Some(base)) = (
        inertial,
        binding.inertia.as_deref(),
        binding.base.pose_mut(),
    ) {
        apply_inertia(inertia, at.since, base);
    }
    binding.base.take_remaining(&binding.remaining);
    if let (Some((_, time)), Some(fading)) = (fade, binding.fading.as_mut()) {
        let time = blending.time(time, base_rate, (clock.repeat, fading.duration()));
        fading.sample_unless_covered(time, rest, &binding.remaining);
        // A crossfade that interrupted an inertialization fades out of its output: the
        // offsets decay on in the clip fading out.
        let elapsed = player.and_then(|(_, blend)| blend.crossfade_elapsed());
        if let (Some(interrupted), Some(pose), Some(elapsed)) =
            (binding.interrupted.as_deref(), fading.pose_mut(), elapsed)
        {
            interrupted.carry_on(pose, elapsed * clock.speed.abs() - blending.back);
        }
        fading.take_remaining(&binding.remaining);
    }
    let base_weight = fade.map_or(1.0, |(w, _)| w);
    let Some(base) = binding.base.blend_layer(base_weight) else {
        return;
    };
    let fading = fade.zip(binding.fading.as_ref());
    let fading = fading.and_then(|((w, _), f)| f.blend_layer(1.0 - w));
    let (mut overrides, mut additives) = (LayerList::new(), LayerList::new());
    // Under the layers: the base, then the clip fading out.
    for layer in std::iter::once(base).chain(fading) {
        overrides.push(layer);
    }
    let lists = (&mut overrides, &mut additives);
    playing_layers(lists, &binding.layers[..bound_layers], &mut |i| {
        layer_at(i).map(|l| (l.mode, weight_of(i, l)))
    });
    let blended = pose::blend(
        overrides.as_slice(),
        additives.as_slice(),
        &binding.rest,
        REST_THRESHOLD,
        out,
    );
    debug_assert!(blended.is_ok(), "layers sized at binding: {blended:?}");
}

/// `rest`'s translations and scales into `out` (as far as both go), and its rotations too
/// where the layer sampled next may leave some ([`BoundLayer::leaves_rotations`]).
fn copy_rest(rest: &LocalPose, out: &mut LocalPose, rotations: bool) {
    let (out_rotations, translations, scales) = out.columns_mut();
    for (column, at_rest) in [(translations, rest.translations()), (scales, rest.scales())] {
        // One copy of each column: by element it was 3 % of a small layer's frame.
        let n = column.len().min(at_rest.len());
        column[..n].copy_from_slice(&at_rest[..n]);
    }
    if rotations {
        let n = out_rotations.len().min(rest.len());
        out_rotations[..n].copy_from_slice(&rest.rotations()[..n]);
    }
}

/// Up to [`MAX_LAYERS`] layers as the blend job takes them. Its slots start uninitialised:
/// filling all sixteen with a placeholder was a kilobyte of stores per skeleton and frame
/// for the two lists, more than blending a layer over a few joints costs.
struct LayerList<'a> {
    layers: [MaybeUninit<BlendLayer<'a>>; MAX_LAYERS],
    len: usize,
}

impl<'a> LayerList<'a> {
    fn new() -> Self {
        Self {
            layers: [const { MaybeUninit::uninit() }; MAX_LAYERS],
            len: 0,
        }
    }

    /// Adds `layer` on top, unless the list is full.
    fn push(&mut self, layer: BlendLayer<'a>) {
        if let Some(slot) = self.layers.get_mut(self.len) {
            slot.write(layer);
            self.len += 1;
        }
    }

    fn as_slice(&self) -> &[BlendLayer<'a>] {
        // SAFETY: `push` wrote the first `len` slots (and `len` never passes the array's
        // length), and `MaybeUninit<T>` has `T`'s layout; `BlendLayer` is `Copy`, so
        // nothing needs dropping.
        unsafe { std::slice::from_raw_parts(self.layers.as_ptr().cast(), self.len) }
    }
}

/// Adds the bound layers playing this frame (`mode_and_weight(i)` for layer `i`, `None` where
/// it is not there) as the blend job takes them: the override layers (stacked already, so
/// their shares are in their joint weights) on top of the first list, the additive layers at
/// their weights on the second. The lists are the caller's: returning them would copy them.
fn playing_layers<'a>(
    (overrides, additives): (&mut LayerList<'a>, &mut LayerList<'a>),
    bound: &'a [Option<BoundLayer>],
    mode_and_weight: &mut dyn FnMut(usize) -> Option<(BlendMode, f32)>,
) {
    for (i, bound) in bound.iter().enumerate() {
        let Some((mode, weight)) = mode_and_weight(i) else {
            continue;
        };
        let Some(bound) = bound.as_ref().filter(|_| weight > 0.0) else {
            continue;
        };
        let (list, weight) = match mode {
            BlendMode::Override => (&mut *overrides, 1.0),
            BlendMode::Additive => (&mut *additives, weight),
        };
        if let Some(layer) = bound.blend_layer(weight) {
            list.push(layer);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_step_back_follows_the_playhead_backward_round_the_loop_and_on_a_ping_pongs_way_back() {
        let back = Blending {
            weights: None,
            back: 0.25,
        };
        let looping = (Repeat::Loop, 2.0);
        // Forward at twice the skeleton's rate, a step back past 0 wraps to the loop's end.
        let forward = AnimationClock::default().with_speed(2.0);
        assert_eq!(back.time(0.1, playhead_rate(&forward, 2.0), looping), 1.6);
        // Playing backward, a step back is later in the clip.
        let backward = AnimationClock::default().with_speed(-1.0);
        assert_eq!(
            back.time(1.0, playhead_rate(&backward, -1.0), looping),
            1.25
        );
        // On a ping-pong's way back (past its end, heading down), too; clamped at its end.
        let mut pong = AnimationClock::default().with_repeat(Repeat::PingPong);
        pong.set_derived_duration(2.0);
        pong.advance(2.5);
        assert!(!pong.time_is_rising());
        let rate = playhead_rate(&pong, 1.0);
        assert_eq!(back.time(1.5, rate, (Repeat::PingPong, 2.0)), 1.75);
        assert_eq!(back.time(1.9, rate, (Repeat::PingPong, 2.0)), 2.0);
        // This frame's time is never moved.
        assert_eq!(Blending::NOW.time(0.1, -3.0, looping), 0.1);
    }
}
