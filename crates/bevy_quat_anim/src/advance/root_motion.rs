//! Root motion: a root's move this frame, blended over the clips that play.

use crate::clip::KeyframeClip;
use crate::play::{BlendMode, ClipBlend, PlayClip, RootMotionDelta};
use crate::skeleton::{AnimationClock, Repeat};
use bevy::prelude::*;
use quat_anim::root_motion::RootDelta;

/// The clip time `clock` covered in its last advance, signed (backward is negative), whole
/// loops included; `step` is the clip time it was asked to move (for `PingPong`, whose
/// sweep is folded onto clip time).
fn covered(clock: &AnimationClock, step: f32) -> f32 {
    match (clock.last_sweep(), clock.repeat) {
        (None, _) => 0.0,
        (Some(s), Repeat::Loop | Repeat::Once) => s.to - s.from,
        // Folded back onto clip time: exact unless the turn falls inside the frame.
        (Some(_), Repeat::PingPong) => step.abs() * if clock.time_is_rising() { 1.0 } else { -1.0 },
    }
}

/// Works out a root's move this frame from its clips' root motion, reports it in `delta` and
/// applies it unless told not to. Override layers whose clips have root motion take their
/// weight's share of it from the top down, each by the clip time its clock covered (a blend
/// space's clips are such layers); the base clip, and during a crossfade the clip fading
/// out by the crossfade's weights, move the root by what they leave. A masked layer without
/// root motion (a wave over the arms) leaves it alone; an unmasked one (a whole body that
/// stands: a state machine's idle beside its walk) takes its share and does not move it, so
/// the motion does not depend on the order of the layers.
pub(super) fn apply_root_motion(
    clock: &AnimationClock,
    (blend, play): (&ClipBlend, &PlayClip),
    clip: &KeyframeClip,
    clips: &Assets<KeyframeClip>,
    (transform, delta): (&mut Mut<Transform>, &mut Mut<RootMotionDelta>),
) {
    let mut remaining = 1.0f32;
    let mut motion = RootDelta::ZERO;
    for layer in blend.layers(play).rev() {
        if layer.mode != BlendMode::Override || layer.weight <= 0.0 {
            continue;
        }
        let Some(moving) = clips.get(&layer.clip).filter(|c| c.root_motion().is_some()) else {
            if layer.mask.is_none() {
                // A whole body that stands (an idle beside a walk): its share stays put.
                remaining -= layer.weight.min(1.0) * remaining;
            }
            continue;
        };
        let share = layer.weight.min(1.0) * remaining;
        remaining -= share;
        let tau = match layer.clock.as_ref() {
            Some(own) => covered(own, blend.last_step * own.speed),
            None => covered(clock, blend.last_step),
        };
        motion = RootDelta::weighted_sum([(motion, 1.0), (moving.root_delta(tau), share)]);
    }
    let mut base = clip.root_delta(covered(clock, blend.last_step));
    if let (Some(weight), Some(fade)) = (blend.crossfade_weight(), blend.fade.as_ref()) {
        let old = clips
            .get(&fade.from)
            .map_or(RootDelta::ZERO, |c| c.root_delta(blend.last_step));
        base = RootDelta::weighted_sum([(old, 1.0 - weight), (base, weight)]);
    }
    let motion = RootDelta::weighted_sum([(motion, 1.0), (base, remaining)]);
    let translation = Vec3::from(motion.translation);
    let rotation = Quat::from(motion.rotation());
    let reported = RootMotionDelta {
        translation,
        rotation,
        apply: delta.apply,
    };
    delta.set_if_neq(reported);
    // Only a root that moves is marked changed: a changed `Transform` costs Bevy's
    // propagation a walk up the hierarchy and a pass down it.
    if delta.apply && motion != RootDelta::ZERO {
        let step = transform.rotation * translation;
        transform.translation += step;
        transform.rotation = (transform.rotation * rotation).normalize();
    }
}
