//! Driving state machines: each frame, before the clocks advance, every running machine
//! steps and its weighed clips become the skeleton's driven layers (weights, and clocks set
//! to land on the machine's times); its events are triggered on the root.

use super::asset::AnimationStateMachine;
use super::play::{MachineClip, MachineLayer, OneShot, PlayStateMachine, Running, Shot, apply};
use crate::clip::{Changes, KeyframeClip, changed_assets};
use crate::play::blend_space::{BlendSpace, cycles};
use crate::play::{ClipBlend, ClipLayer, weights_from_shares};
use crate::schedule::OnMainThread;
use crate::skeleton::{AnimationClock, Repeat};
use bevy::ecs::system::SystemParam;
use bevy::prelude::*;
use quat_anim::blend_space::SyncCycle;
use quat_anim::state_machine::{
    BlendSpaceMotion, ClipMotion, Curve, MachineEvent, Motions, OneShotEnvelope, Parameters,
    StateMachine, StateMachineInstance, TransitionMode, WeightedClip,
};
use std::cell::RefCell;
use std::sync::Arc;

/// A state of one of a skeleton's machines was entered (its transition started).
#[derive(EntityEvent, Clone, Debug, PartialEq, Eq)]
pub struct StateEntered {
    /// The skeleton's root.
    pub entity: Entity,
    /// Which of its [`PlayStateMachine`]'s machines (0 the base).
    pub layer: usize,
    /// The state's name (in a nested machine: its own name there).
    pub state: String,
}

/// A state of one of a skeleton's machines stopped playing (the transition away from it
/// ended).
#[derive(EntityEvent, Clone, Debug, PartialEq, Eq)]
pub struct StateExited {
    /// The skeleton's root.
    pub entity: Entity,
    /// Which machine.
    pub layer: usize,
    /// The state's name.
    pub state: String,
}

/// A transition of one of a skeleton's machines started.
#[derive(EntityEvent, Clone, Debug, PartialEq, Eq)]
pub struct TransitionStarted {
    /// The skeleton's root.
    pub entity: Entity,
    /// Which machine.
    pub layer: usize,
    /// The state it leaves.
    pub from: String,
    /// The state it enters.
    pub to: String,
}

/// A one-shot ended: played to its end, or interrupted by another on its slot.
#[derive(EntityEvent, Clone, Debug, PartialEq, Eq)]
pub struct OneShotEnded {
    /// The skeleton's root.
    pub entity: Entity,
    /// Its slot.
    pub slot: String,
    /// Its clip.
    pub clip: AssetId<KeyframeClip>,
    /// Whether another one-shot cut it short (it then fades out from where it was).
    pub interrupted: bool,
}

/// The assets driving reads, and the edits to them.
#[derive(SystemParam)]
pub(crate) struct MachineAssets<'w, 's> {
    machines: Res<'w, Assets<AnimationStateMachine>>,
    spaces: Res<'w, Assets<BlendSpace>>,
    clips: Res<'w, Assets<KeyframeClip>>,
    machine_events: MessageReader<'w, 's, AssetEvent<AnimationStateMachine>>,
    clip_events: MessageReader<'w, 's, AssetEvent<KeyframeClip>>,
}

/// What driving reads and writes on a root.
type Driving = (
    Entity,
    &'static mut PlayStateMachine,
    &'static AnimationClock,
    &'static mut ClipBlend,
);

/// Starts each machine once its motions have loaded, then steps every running machine and
/// lays its weighed clips out as driven layers; before the clocks advance.
pub(crate) fn drive_state_machines(
    _: OnMainThread,
    time: Res<Time>,
    mut assets: MachineAssets,
    mut roots: Query<Driving>,
    mut commands: Commands,
) {
    let dt = time.delta_secs();
    // Edited or reloaded: a machine, or a clip whose length its states hold.
    let edited: Vec<_> = changed_assets(&mut assets.machine_events, Changes::Modified).collect();
    let edited_clips: Vec<_> = changed_assets(&mut assets.clip_events, Changes::Modified).collect();
    for (root, mut play, clock, mut blend) in &mut roots {
        if blend.waiting_for_assets() {
            continue; // Started once what it plays has loaded.
        }
        let play = &mut *play;
        let step = if clock.paused {
            0.0
        } else {
            (dt * clock.speed).max(0.0)
        };
        // The weights an inertialized switch this frame starts from.
        blend.bypass_change_detection().keep_weights_before();
        let revision = blend.driven_revision;
        let mut switch = None;
        // The machines' layers are the last of the driven ones but the one-shots', in the
        // machines' order.
        let ours = play.shot_layers.len()
            + play
                .machines
                .iter()
                .filter_map(|m| m.running.as_ref())
                .map(|r| r.layers)
                .sum::<usize>();
        let Some(mut first) = blend.driven.len().checked_sub(ours) else {
            // The driven layers were replaced (a new `ClipBlend`): start again.
            warn!("skeleton {root}: its state machines' layers are gone; starting again");
            forget_layers(play);
            continue;
        };
        for (index, layer) in play.machines.iter_mut().enumerate() {
            let stale = layer.running.as_ref().is_some_and(|r| {
                edited.contains(&r.asset)
                    || r.clips
                        .iter()
                        .any(|c| edited_clips.contains(&c.handle.id()))
            });
            if stale && let Some(old) = layer.running.take() {
                blend.remove_driven(first..first + old.layers);
            }
            if layer.running.is_none() {
                layer.running = start(root, layer, &assets, &play.waiting).map(Box::new);
                if let Some(running) = layer.running.as_deref_mut() {
                    make_layers(running, layer.mask.as_ref(), first, &mut blend);
                }
            }
            let Some(running) = layer.running.as_deref_mut() else {
                continue;
            };
            running.instance.set_transition_mode(layer.transition_mode);
            running.instance.step(step, &running.parameters);
            let inertialized = inertialized(&running.instance);
            switch = longest(switch, inertialized);
            lay_out(
                running,
                (layer.weight, layer.mask.as_ref()),
                (first, inertialized.is_some()),
                step,
                &mut blend,
            );
            trigger_events(root, index, &running.instance, &mut commands);
            first += running.layers;
        }
        if play.machines.iter().all(|m| m.running.is_some()) {
            play.waiting.clear();
        }
        let shots = play_one_shots(root, play, &assets.clips, step, &mut blend, &mut commands);
        switch = longest(switch, shots);
        let rebinding = blend.driven_revision != revision;
        blend
            .bypass_change_detection()
            .drive_switch(switch, step, rebinding);
    }
}

/// The duration of the inertialized transition the machine's last step started, if any (the
/// longest, where nested machines started one too).
fn inertialized(instance: &StateMachineInstance) -> Option<f32> {
    instance
        .events()
        .iter()
        .filter_map(|event| match *event {
            MachineEvent::TransitionStarted {
                mode: TransitionMode::Inertialize,
                duration,
                ..
            } => Some(duration),
            _ => None,
        })
        .reduce(f32::max)
}

/// The switch a one-shot's blend by `mode` over `seconds` asks for: one of that duration
/// where it inertializes.
fn inertialized_over(mode: TransitionMode, seconds: f32) -> Option<f32> {
    (mode == TransitionMode::Inertialize).then_some(seconds)
}

/// The longer of two switches' durations asked for in one frame (one switch serves both).
fn longest(a: Option<f32>, b: Option<f32>) -> Option<f32> {
    match (a, b) {
        (Some(a), Some(b)) => Some(a.max(b)),
        _ => a.or(b),
    }
}

/// Forgets every machine's run and one-shot of `play` (their layers are gone), so each
/// starts again from its entry.
fn forget_layers(play: &mut PlayStateMachine) {
    for layer in &mut play.machines {
        layer.running = None;
    }
    play.shots.clear();
    play.shot_layers.clear();
}

/// Starts the one-shots asked for (each interrupting the one on its slot), advances those
/// playing, sets their layers' weights by their envelopes, and lets go of those done. The
/// duration of the inertialized switch a one-shot's start or end asks for, if any.
fn play_one_shots(
    root: Entity,
    play: &mut PlayStateMachine,
    clips: &Assets<KeyframeClip>,
    step: f32,
    blend: &mut Mut<ClipBlend>,
    commands: &mut Commands,
) -> Option<f32> {
    if play.requested.is_empty() && play.shots.is_empty() {
        return None;
    }
    let mut switch = None;
    for shot in std::mem::take(&mut play.requested) {
        let Some(clip) = clips.get(&shot.clip) else {
            warn!(
                "skeleton {root}: one-shot {:?} skipped: its clip is not loaded",
                shot.slot
            );
            continue;
        };
        let mode = play.shot_mode.unwrap_or(shot.mode);
        switch = longest(switch, interrupt_slot(root, play, &shot.slot, commands));
        let layer = shot_layer(play, blend, &shot);
        let (blend_in, blend_out) = (shot.blend_in.max(0.0), shot.blend_out.max(0.0));
        let envelope = if mode.switches_at_once() {
            // In at once, out at once where a crossfade's blend-out would begin.
            OneShotEnvelope {
                duration: (clip.duration() - blend_out).max(0.0),
                blend_in: 0.0,
                blend_out: 0.0,
                curve: Curve::SmoothStep,
            }
        } else {
            OneShotEnvelope {
                duration: clip.duration(),
                blend_in,
                blend_out,
                curve: Curve::SmoothStep,
            }
        };
        switch = longest(switch, inertialized_over(mode, blend_in));
        play.shots.push(Shot {
            envelope,
            slot: shot.slot,
            clip: shot.clip,
            layer,
            time: 0.0,
            interrupted: None,
            mode,
            blend_out,
        });
    }
    longest(switch, advance_shots(root, play, step, blend, commands))
}

/// The one-shot playing on `slot`, if any, interrupted: it fades out from where it is (one
/// that switches at once leaves at once). The inertialized switch it asks for, if any.
fn interrupt_slot(
    root: Entity,
    play: &mut PlayStateMachine,
    slot: &str,
    commands: &mut Commands,
) -> Option<f32> {
    let mut switch = None;
    for playing in &mut play.shots {
        if playing.slot == slot && playing.interrupted.is_none() {
            let weight = if playing.mode.switches_at_once() {
                0.0
            } else {
                playing.envelope.weight(playing.time)
            };
            switch = longest(switch, inertialized_over(playing.mode, playing.blend_out));
            playing.interrupted = Some((weight, 0.0));
            commands.trigger(OneShotEnded {
                entity: root,
                slot: playing.slot.clone(),
                clip: playing.clip.id(),
                interrupted: true,
            });
        }
    }
    switch
}

/// A one-shot layer for `shot`, its clock at 0: a free one of its clip, or a new one (which
/// rebinds once). Its index among the one-shot layers.
fn shot_layer(play: &mut PlayStateMachine, blend: &mut Mut<ClipBlend>, shot: &OneShot) -> usize {
    let id = shot.clip.id();
    let free = play
        .shot_layers
        .iter()
        .position(|&(c, busy)| c == id && !busy);
    let layer = free.unwrap_or_else(|| {
        let clock = AnimationClock::default();
        blend
            .driven
            .push(silent_layer(&shot.clip, shot.mask.as_ref(), clock));
        blend.driven_revision = blend.driven_revision.wrapping_add(1);
        play.shot_layers.push((id, true));
        play.shot_layers.len() - 1
    });
    play.shot_layers[layer].1 = true;
    let first = blend.driven.len() - play.shot_layers.len();
    blend.bypass_change_detection().driven[first + layer].clock = Some(
        AnimationClock::default()
            .with_repeat(Repeat::Once)
            .with_time(0.0),
    );
    layer
}

/// Each one-shot advanced by `step`, its layer weighed by its envelope (or, interrupted, by
/// its fade over its blend-out); those done end (an event for one that played to its end)
/// and free their layers. The inertialized switch an ending one asks for, if any.
fn advance_shots(
    root: Entity,
    play: &mut PlayStateMachine,
    step: f32,
    blend: &mut Mut<ClipBlend>,
    commands: &mut Commands,
) -> Option<f32> {
    let mut switch = None;
    let first = blend.driven.len() - play.shot_layers.len();
    let layers = &mut blend.bypass_change_detection().driven[first..];
    let free = &mut play.shot_layers;
    play.shots.retain_mut(|shot| {
        // Its time after this frame's advance, as its layer's clock has it when sampled.
        shot.time += step;
        let envelope = shot.envelope;
        let (weight, done) = match shot.interrupted.as_mut() {
            Some((from, since)) => {
                *since += step;
                let weight = envelope.interrupted(*from, *since, envelope.blend_out.max(1e-3));
                (weight, weight <= 0.0)
            }
            None => (envelope.weight(shot.time), shot.time >= envelope.duration),
        };
        if done && shot.interrupted.is_none() {
            switch = longest(switch, inertialized_over(shot.mode, shot.blend_out));
            commands.trigger(OneShotEnded {
                entity: root,
                slot: shot.slot.clone(),
                clip: shot.clip.id(),
                interrupted: false,
            });
        }
        layers[shot.layer].weight = if done { 0.0 } else { weight };
        if done {
            free[shot.layer].1 = false;
        }
        !done
    });
    switch
}

/// `layer`'s machine running, once it and everything it plays have loaded: resolved against
/// the loaded clips and blend spaces, with the parameters set while it loaded. `None` while
/// something is loading; a machine its motions do not fit is reported (and retried when an
/// asset changes).
fn start(
    root: Entity,
    layer: &MachineLayer,
    assets: &MachineAssets,
    waiting: &[(String, super::play::Setting)],
) -> Option<Running> {
    let asset = assets.machines.get(&layer.machine)?;
    let loaded = Loaded {
        asset,
        clips: &assets.clips,
        spaces: &assets.spaces,
        table: RefCell::new(Vec::new()),
    };
    let machine = match StateMachine::new(&asset.desc, &loaded) {
        Ok(machine) => Arc::new(machine),
        Err(why) => {
            // Checked as it loaded: what is missing is a motion still loading (or failed).
            debug!("skeleton {root}: state machine not started yet: {why}");
            return None;
        }
    };
    let mut running = Running {
        asset: layer.machine.id(),
        parameters: Parameters::new(&machine),
        instance: StateMachineInstance::new(machine),
        clips: loaded.table.into_inner(),
        layers: 0,
        layer_clips: Vec::new(),
    };
    for (name, setting) in waiting {
        apply(&mut running, name, *setting);
    }
    info!(
        "skeleton {root}: state machine of {} states started",
        running.instance.machine().states().count()
    );
    Some(running)
}

/// The motions a machine's states name, found among the loaded assets; each clip found is
/// given the next index of the machine's table.
struct Loaded<'a> {
    asset: &'a AnimationStateMachine,
    clips: &'a Assets<KeyframeClip>,
    spaces: &'a Assets<BlendSpace>,
    table: RefCell<Vec<MachineClip>>,
}

impl Loaded<'_> {
    /// The table's index for `handle`, added if new, with its clip.
    fn index(&self, handle: &Handle<KeyframeClip>) -> Option<(usize, &KeyframeClip)> {
        let clip = self.clips.get(handle)?;
        let mut table = self.table.borrow_mut();
        let index = match table.iter().position(|c| c.handle == *handle) {
            Some(i) => i,
            None => {
                table.push(MachineClip {
                    handle: handle.clone(),
                    duration: clip.duration(),
                });
                table.len() - 1
            }
        };
        Some((index, clip))
    }
}

impl Motions for Loaded<'_> {
    fn clip(&self, name: &str) -> Option<ClipMotion> {
        let (clip, loaded) = self.index(self.asset.clip(name)?)?;
        Some(ClipMotion {
            clip,
            duration: loaded.duration(),
            looping: true,
        })
    }

    fn blend_space(&self, name: &str, _: usize) -> Option<BlendSpaceMotion> {
        let space = self.spaces.get(self.asset.space(name)?)?;
        let mut clips = Vec::with_capacity(space.clips.len());
        let mut loaded = Vec::with_capacity(space.clips.len());
        for handle in &space.clips {
            let (clip, asset) = self.index(handle)?;
            clips.push(ClipMotion {
                clip,
                duration: asset.duration(),
                looping: true,
            });
            loaded.push(asset);
        }
        // A clip that keeps its own time in a blend space (it lacks the sync markers) is
        // synced by normalised time here: a machine's states run on one phase.
        let cycles = cycles(space, &loaded)
            .into_iter()
            .zip(&clips)
            .map(|(cycle, clip)| cycle.or_else(|| SyncCycle::normalized(clip.duration).ok()))
            .collect::<Option<Vec<_>>>()?;
        let root_speeds = space.match_speed.then(|| {
            loaded
                .iter()
                .map(|c| c.root_motion().map_or(0.0, |r| r.motion.speed()))
                .collect()
        });
        Some(BlendSpaceMotion {
            space: space.space.clone(),
            clips,
            cycles,
            root_speeds,
        })
    }
}

/// A layer for each of a machine's clips, made as it starts, so each is bound before the
/// machine first weighs it (a layer made later, for a clip playing twice at once, is
/// sampled from the next frame).
fn make_layers(
    running: &mut Running,
    mask: Option<&crate::play::LayerMask>,
    first: usize,
    blend: &mut Mut<ClipBlend>,
) {
    for index in 0..running.clips.len().min(MOST_LAYERS) {
        add_layer(running, index, (mask, 0.0), first, blend);
    }
}

/// A layer for the machine's clip `index` after its others, `first` on in the driven layers,
/// its clock at `time` (which rebinds once). Its index among the machine's layers.
fn add_layer(
    running: &mut Running,
    index: usize,
    (mask, time): (Option<&crate::play::LayerMask>, f32),
    first: usize,
    blend: &mut Mut<ClipBlend>,
) -> usize {
    let clock = AnimationClock::default().with_time(time);
    let layer = silent_layer(&running.clips[index].handle, mask, clock);
    blend.insert_driven(first + running.layers, layer);
    running.layer_clips.push(index);
    running.layers += 1;
    running.layers - 1
}

/// An override layer of `clip` at weight 0 on its own `clock`, over `mask`: what a driver
/// makes before it weighs it.
fn silent_layer(
    clip: &Handle<KeyframeClip>,
    mask: Option<&crate::play::LayerMask>,
    clock: AnimationClock,
) -> ClipLayer {
    let mut layer = ClipLayer::new(clip.clone())
        .with_weight(0.0)
        .with_clock(clock);
    layer.mask = mask.cloned();
    layer
}

/// The most layers one machine lays its clips on.
const MOST_LAYERS: usize = 32;

/// Lays the machine's weighed clips out on its layers, `first` on in the driven layers
/// ([`assign_layers`]), the layers' weights stacked from the clips' shares side by side at
/// the machine's `weight`, each clock set to land on its clip's time after this frame's
/// `step`. A layer left unused is held, except on the frame of an inertialized switch
/// (`switching`), when the layers the switch leaves run on one more frame at their rates:
/// its source is sampled where they would be.
fn lay_out(
    running: &mut Running,
    (weight, mask): (f32, Option<&crate::play::LayerMask>),
    (first, switching): (usize, bool),
    step: f32,
    blend: &mut Mut<ClipBlend>,
) {
    let layer_of = assign_layers(running, mask, first, step, blend);
    let clips = running.instance.clips();
    let blend = blend.bypass_change_detection();
    let before = &blend.weights_before;
    let left = |j: usize| switching && before.get(first + j).is_some_and(|&w| w > 0.0);
    let layers = &mut blend.driven[first..first + running.layers];
    let mut shares = [0.0f32; MOST_LAYERS];
    for (clip, &j) in clips.iter().zip(&layer_of) {
        if j < MOST_LAYERS {
            shares[j] = clip.weight * weight.clamp(0.0, 1.0);
            set_clock(
                &mut layers[j],
                clip,
                running.clips[clip.clip].duration,
                step,
            );
        }
    }
    // Side by side into stacked, over what the machine's weight leaves under it.
    let under = (1.0 - weight.clamp(0.0, 1.0)).max(0.0);
    let share = |j: usize| shares.get(j).copied().unwrap_or(0.0);
    let stacked = weights_from_shares(under, (0..layers.len()).map(share));
    for (j, (layer, stacked)) in layers.iter_mut().zip(stacked).enumerate() {
        layer.weight = stacked;
        if share(j) <= 0.0
            && !left(j)
            && let Some(own) = layer.clock.as_mut()
        {
            own.speed = 0.0; // Unused this frame: held, unsampled.
        }
    }
}

/// Per weighed clip, the machine's layer it plays on (`usize::MAX`: none, past
/// [`MOST_LAYERS`]): the free layer of its clip whose time is nearest where the clip was
/// before this frame's `step`, or a layer added (with `mask`) where none is free, which
/// rebinds once.
fn assign_layers(
    running: &mut Running,
    mask: Option<&crate::play::LayerMask>,
    first: usize,
    step: f32,
    blend: &mut Mut<ClipBlend>,
) -> [usize; MOST_LAYERS] {
    let mut layer_of = [usize::MAX; MOST_LAYERS];
    let mut taken = [false; MOST_LAYERS];
    let count = running.instance.clips().len().min(MOST_LAYERS);
    for (k, layer) in layer_of.iter_mut().enumerate().take(count) {
        // A copy: adding a layer below changes the machine's run.
        let clip = running.instance.clips()[k];
        let was = clip.time - clip.rate * step;
        let distance = |j: usize| {
            blend.driven[first + j]
                .clock
                .as_ref()
                .map_or(f32::INFINITY, |c| (c.time - was).abs())
        };
        let nearest = (0..running.layers.min(MOST_LAYERS))
            .filter(|&j| !taken[j] && running.layer_clips[j] == clip.clip)
            .min_by(|&a, &b| distance(a).total_cmp(&distance(b)));
        let j = match nearest {
            Some(j) => j,
            None if running.layers < MOST_LAYERS => {
                add_layer(running, clip.clip, (mask, was.max(0.0)), first, blend)
            }
            None => continue,
        };
        taken[j] = true;
        *layer = j;
    }
    layer_of
}

/// Sets `layer`'s clock to land on `clip`'s time after advancing `step`: at the rate that
/// covers the distance forward (round the loop for a looping clip), or, where the clip's
/// time is not ahead within reach (a state entered again from its start), set there.
fn set_clock(layer: &mut ClipLayer, clip: &WeightedClip, duration: f32, step: f32) {
    let own = layer.clock.get_or_insert_with(AnimationClock::default);
    own.repeat = if clip.looping {
        Repeat::Loop
    } else {
        Repeat::Once
    };
    if step <= 0.0 {
        own.speed = 0.0;
        return;
    }
    let ahead = if clip.looping && duration > 0.0 {
        (clip.time - own.time).rem_euclid(duration)
    } else {
        clip.time - own.time
    };
    let expected = clip.rate * step;
    if ahead >= 0.0 && ahead <= 2.0 * expected + 0.05 {
        own.speed = ahead / step;
    } else {
        own.time = (clip.time - expected).max(0.0);
        own.speed = clip.rate;
    }
}

/// Triggers the events of machine `layer`'s last step on `root`.
fn trigger_events(
    root: Entity,
    layer: usize,
    instance: &StateMachineInstance,
    commands: &mut Commands,
) {
    let machine = instance.machine();
    let name = |m: usize, s: usize| machine.state_name(m, s).unwrap_or_default().to_owned();
    for event in instance.events() {
        match *event {
            MachineEvent::StateEntered { machine: m, state } => commands.trigger(StateEntered {
                entity: root,
                layer,
                state: name(m, state),
            }),
            MachineEvent::StateExited { machine: m, state } => commands.trigger(StateExited {
                entity: root,
                layer,
                state: name(m, state),
            }),
            MachineEvent::TransitionStarted {
                machine: m,
                from,
                to,
                ..
            } => commands.trigger(TransitionStarted {
                entity: root,
                layer,
                from: name(m, from),
                to: name(m, to),
            }),
        }
    }
}
