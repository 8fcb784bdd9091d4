//! The AdvanceTime step: clocks, crossfades and layers' own clocks move by the frame's time,
//! roots move by their clips' root motion, and markers crossed are triggered. Drivers (the
//! blend space) run first in the step and set the layers' weights and speeds.

mod hold;
mod markers;
mod root_motion;

use crate::clip::KeyframeClip;
use crate::play::{ClipBlend, PlayClip, RootMotionDelta};
use crate::pose::PoseBinding;
use crate::schedule::{Drivers, OnMainThread, QuatAnimSystems};
use crate::skeleton::{AnimationClock, Repeat};
use bevy::prelude::*;
use markers::MarkerFiring;
use root_motion::apply_root_motion;
use std::ops::DerefMut;

/// Adds the step's system, after the drivers (`Drivers`: the blend space's, in [`crate::play`]).
pub(crate) fn build(app: &mut App) {
    app.add_systems(
        PostUpdate,
        (
            hold::start_when_loaded.before(Drivers),
            advance_time.after(Drivers),
        )
            .in_set(QuatAnimSystems::AdvanceTime),
    );
}

/// What advancing time reads and writes on each clock entity: the clock, what it plays,
/// and for a skeleton playing a clip its blend state and the root's `Transform`.
type Advancing = (
    Entity,
    &'static mut AnimationClock,
    Option<&'static PoseBinding>,
    Option<(
        &'static mut PlayClip,
        &'static mut ClipBlend,
        &'static mut Transform,
        &'static mut RootMotionDelta,
    )>,
);

/// Advances every skeleton's time by the frame's: keeps the clock's derived duration,
/// advances the clock, its crossfade and its layers' own clocks, moves the root by its clip's
/// root motion and triggers the markers crossed. One pass over the clocks, so the frame
/// waits on one system here, not four.
pub(crate) fn advance_time(
    _: OnMainThread,
    time: Res<Time>,
    clips: Res<Assets<KeyframeClip>>,
    mut clocks: Query<Advancing>,
    mut markers: MarkerFiring,
    mut commands: Commands,
) {
    let dt = time.delta_secs();
    for (root, mut clock, binding, player) in &mut clocks {
        let clip = player.as_ref().and_then(|(play, ..)| clips.get(&play.clip));
        let derived = match (&player, clip) {
            (Some(_), clip) => clip.map_or(0.0, KeyframeClip::duration),
            (None, _) => binding.map_or(0.0, PoseBinding::duration),
        };
        keep_derived_duration(clock.reborrow(), derived);
        if player
            .as_ref()
            .is_some_and(|(_, blend, ..)| blend.waiting_for_assets())
        {
            continue; // Its time starts once what it plays has loaded.
        }
        clock.advance(dt);
        let Some((mut play, mut blend, mut transform, mut delta)) = player else {
            continue;
        };
        advance_layers(&clock, &mut play, &mut blend, dt, &clips);
        if let Some(clip) = clip {
            apply_root_motion(
                &clock,
                (&blend, &play),
                clip,
                &clips,
                (&mut transform, &mut delta),
            );
            markers.trigger(root, None, &clock, clip, &mut commands);
        }
        for (index, layer) in blend.layers(&play).enumerate() {
            if !fires_markers(&blend, index) {
                continue;
            }
            if let (true, Some(layer_clip)) = (layer.weight > 0.0, clips.get(&layer.clip)) {
                let layer_clock = layer.clock.as_ref().unwrap_or(&clock);
                markers.trigger(root, Some(index), layer_clock, layer_clip, &mut commands);
            }
        }
    }
}

/// Whether layer `index` of the skeleton's ([`ClipBlend::layers`]) fires its clip's markers:
/// each of the user's own, and of the drivers' layers (a blend space's clips, a state
/// machine's) only the heaviest of those over the same joints (the same mask). Those play one
/// motion between them, so a step blended from a walk and a run, or crossfaded from one to
/// the other, is one crossing, heard once, from the clip with the most say.
fn fires_markers(blend: &ClipBlend, index: usize) -> bool {
    let driven = blend.driven_layers();
    let Some(layer) = driven.get(index) else {
        return true;
    };
    // A layer's say is its share of the joints: override layers stack from the top, each
    // taking its weight of what the ones above leave (the sampling step's rule).
    let share = |k: usize| {
        let above = driven[k + 1..].iter().filter(|l| l.mask == driven[k].mask);
        let left: f32 = above.map(|l| 1.0 - l.weight.clamp(0.0, 1.0)).product();
        driven[k].weight.clamp(0.0, 1.0) * left
    };
    let mine = share(index);
    // The heaviest of its group; of equal shares, the first.
    !driven.iter().enumerate().any(|(j, other)| {
        j != index
            && other.mask == layer.mask
            && (share(j) > mine || (share(j) == mine && j < index))
    })
}

/// Advances a skeleton's crossfade and its layers' own clocks with its clock (the drivers'
/// layers' and the user's). The layers' clocks are the plugin's to move, so they move without
/// marking the `PlayClip` changed.
fn advance_layers(
    clock: &AnimationClock,
    play: &mut Mut<PlayClip>,
    blend: &mut ClipBlend,
    dt: f32,
    clips: &Assets<KeyframeClip>,
) {
    blend.last_step = 0.0;
    let step = dt * clock.speed;
    let moving = !clock.paused && step.is_finite();
    let own = play.bypass_change_detection().layers.iter_mut();
    for layer in blend.driven.iter_mut().chain(own) {
        let duration = clips.get(&layer.clip).map_or(0.0, KeyframeClip::duration);
        if let Some(own) = layer.clock.as_mut() {
            keep_derived_duration(&mut *own, duration);
            own.advance(if moving { step } else { 0.0 });
        }
    }
    if !moving {
        return;
    }
    blend.last_step = step;
    let mut finished = false;
    if let Some(fade) = blend.fade.as_mut() {
        fade.elapsed += dt;
        let from_duration = clips.get(&fade.from).map_or(0.0, KeyframeClip::duration);
        fade.from_time = advance_looping(fade.from_time, step, from_duration, clock.repeat);
        finished = fade.elapsed >= fade.duration;
    }
    if finished {
        blend.fade = None;
    }
}

/// Keeps `clock`'s derived duration at `derived` (its clip's or tracks'), where no explicit
/// one overrides it; a clock already there is left untouched (not marked changed).
fn keep_derived_duration(mut clock: impl DerefMut<Target = AnimationClock>, derived: f32) {
    if clock.duration.is_none() && clock.duration() != derived {
        clock.set_derived_duration(derived);
    }
}

/// A secondary layer's time: looped (or clamped, for `Once`) within its own duration.
fn advance_looping(time: f32, step: f32, duration: f32, repeat: Repeat) -> f32 {
    if duration <= 0.0 {
        return 0.0;
    }
    match repeat {
        Repeat::Once => (time + step).clamp(0.0, duration),
        Repeat::Loop | Repeat::PingPong => (time + step).rem_euclid(duration).min(duration),
    }
}
