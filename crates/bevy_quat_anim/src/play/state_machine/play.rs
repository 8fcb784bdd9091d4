//! [`PlayStateMachine`]: the component that plays state machines on a skeleton, and the
//! parameters the game sets on it.

use super::asset::AnimationStateMachine;
use crate::clip::KeyframeClip;
use crate::play::LayerMask;
use bevy::prelude::*;
use quat_anim::state_machine::{
    Parameters, StateMachineInstance, TransitionMode, TransitionProgress,
};

/// Plays an [`AnimationStateMachine`] on the skeleton whose root holds this and a
/// [`PlayClip`](crate::PlayClip) (whose own clip, a loaded one, is what shows where no clip
/// of the machine animates a joint), and more machines over it on masked layers (an upper
/// body that waves while the legs walk, [`with_layer`](Self::with_layer)). Each machine's
/// clips become the plugin's layers ([`ClipBlend::driven_layers`](crate::ClipBlend)), weighted
/// and timed by it every frame before the clocks advance, so markers and root motion come
/// from them as from any layer's (root motion blended over a transition by its weights).
///
/// The machines run at the skeleton clock's speed and pause with it (a negative speed
/// holds them: a machine does not run backward).
///
/// Set parameters with [`set_float`](Self::set_float), [`set_bool`](Self::set_bool) and
/// [`trigger`](Self::trigger) (on every machine that has a parameter of that name and type;
/// before the machines load, they wait); read what plays with [`state`](Self::state) and
/// [`transition`](Self::transition). The events [`StateEntered`](super::StateEntered),
/// [`StateExited`](super::StateExited) and [`TransitionStarted`](super::TransitionStarted)
/// are triggered on the root.
#[derive(Component, Clone, Debug)]
pub struct PlayStateMachine {
    /// The machines: the base (index 0, over every joint at full weight) then the layers.
    pub(super) machines: Vec<MachineLayer>,
    /// Parameters set before the machines were running, applied once they are.
    pub(super) waiting: Vec<(String, Setting)>,
    /// One-shots asked for since the last frame.
    pub(super) requested: Vec<OneShot>,
    /// The one-shots playing or fading out, each on its layer.
    pub(super) shots: Vec<Shot>,
    /// Per one-shot layer (the last of the driven layers), its clip and whether a shot
    /// plays on it.
    pub(super) shot_layers: Vec<(AssetId<KeyframeClip>, bool)>,
    /// The mode every one-shot blends by, whatever it asks ([`set_transition_mode`]).
    ///
    /// [`set_transition_mode`]: Self::set_transition_mode
    pub(super) shot_mode: Option<TransitionMode>,
}

/// A clip played once over what the machines play, on a named slot (Unreal's montage
/// slot): blended in, held, blended out before its end, then gone, back to what plays under
/// it; [`OneShotEnded`](super::OneShotEnded) is triggered when it ends or another one-shot
/// on its slot interrupts it (which fades it out from where it was). Ask for one with
/// [`PlayStateMachine::play_once`]. (From the machine, a one-shot is a state whose clip does
/// not loop, with an exit time back, on a masked machine layer.)
#[derive(Clone, Debug)]
pub struct OneShot {
    /// The slot: a new one-shot on a busy slot interrupts the one playing there.
    pub slot: String,
    /// The clip, played once at the skeleton's speed.
    pub clip: Handle<KeyframeClip>,
    /// The joints it covers (`None`: all its clip animates).
    pub mask: Option<LayerMask>,
    /// Seconds to blend in.
    pub blend_in: f32,
    /// Seconds to blend out, before its end (or after an interruption).
    pub blend_out: f32,
    /// How it blends in and out: crossfaded over those seconds, or (inertialized or cut)
    /// at full weight at once from its start, leaving at once at its blend-out's start
    /// (`blend_out` before its end, or when interrupted), an inertialization's offsets
    /// decaying over the blend's seconds.
    pub mode: TransitionMode,
}

impl OneShot {
    /// `clip` once on `slot`, blended in and out over 0.2 s, over every joint it animates.
    #[must_use]
    pub fn new(slot: impl Into<String>, clip: Handle<KeyframeClip>) -> Self {
        Self {
            slot: slot.into(),
            clip,
            mask: None,
            blend_in: 0.2,
            blend_out: 0.2,
            mode: TransitionMode::Crossfade,
        }
    }

    /// The same, blending in and out by `mode`.
    #[must_use]
    pub fn with_mode(mut self, mode: TransitionMode) -> Self {
        self.mode = mode;
        self
    }

    /// The same, masked (an upper body's wave).
    #[must_use]
    pub fn with_mask(mut self, mask: LayerMask) -> Self {
        self.mask = Some(mask);
        self
    }

    /// The same, blended in over `blend_in` and out over `blend_out` seconds.
    #[must_use]
    pub fn with_blends(mut self, blend_in: f32, blend_out: f32) -> Self {
        self.blend_in = blend_in;
        self.blend_out = blend_out;
        self
    }
}

/// A one-shot playing (or fading out after an interruption) on one of the one-shot layers.
#[derive(Clone, Debug)]
pub(super) struct Shot {
    pub(super) slot: String,
    pub(super) clip: Handle<KeyframeClip>,
    pub(super) layer: usize,
    pub(super) envelope: quat_anim::state_machine::OneShotEnvelope,
    pub(super) time: f32,
    /// Its weight when interrupted, and the seconds since.
    pub(super) interrupted: Option<(f32, f32)>,
    /// How it blends in and out, and (inertialized) the offsets' decay as it leaves.
    pub(super) mode: TransitionMode,
    pub(super) blend_out: f32,
}

/// A parameter change waiting for the machines to load.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Setting {
    Float(f32),
    Bool(bool),
    Trigger,
}

/// One machine of a [`PlayStateMachine`]: the asset, its mask and weight, and (once its
/// motions load) its running instance.
#[derive(Clone, Debug)]
pub struct MachineLayer {
    /// The machine.
    pub machine: Handle<AnimationStateMachine>,
    /// Its weight over what is under it.
    pub weight: f32,
    /// The joints it covers (`None`: all its clips animate); set before it runs.
    pub mask: Option<LayerMask>,
    /// Every transition's mode, whatever the machine's asset names (`None`: as it names): a
    /// game's setting, the panel's, `walking --transition`.
    pub transition_mode: Option<TransitionMode>,
    pub(super) running: Option<Box<Running>>,
}

/// A machine running on a skeleton: its instance and parameters, and its layers.
#[derive(Clone, Debug)]
pub(super) struct Running {
    pub(super) asset: AssetId<AnimationStateMachine>,
    pub(super) instance: StateMachineInstance,
    pub(super) parameters: Parameters,
    /// Per clip index of the machine, its clip.
    pub(super) clips: Vec<MachineClip>,
    /// How many of the skeleton's driven layers are this machine's.
    pub(super) layers: usize,
    /// Per layer, the clip index it plays (its layer's clip).
    pub(super) layer_clips: Vec<usize>,
}

/// A clip a machine plays, at its index in the machine.
#[derive(Clone, Debug)]
pub(super) struct MachineClip {
    pub(super) handle: Handle<KeyframeClip>,
    pub(super) duration: f32,
}

impl MachineLayer {
    /// `machine` at full weight over every joint its clips animate.
    #[must_use]
    pub fn new(machine: Handle<AnimationStateMachine>) -> Self {
        Self {
            machine,
            weight: 1.0,
            mask: None,
            transition_mode: None,
            running: None,
        }
    }

    /// The same, masked (an upper body: `LayerMask::new().with_below("spine", 1.0)`).
    #[must_use]
    pub fn with_mask(mut self, mask: LayerMask) -> Self {
        self.mask = Some(mask);
        self
    }

    /// The same at `weight`.
    #[must_use]
    pub fn with_weight(mut self, weight: f32) -> Self {
        self.weight = weight;
        self
    }

    /// The path of its current states, root first (`locomotion`, or `air/flight` for a
    /// nested machine's), once it runs.
    #[must_use]
    pub fn state(&self) -> Option<String> {
        let running = self.running.as_ref()?;
        let machine = running.instance.machine();
        let names: Vec<&str> = running
            .instance
            .state_path()
            .filter_map(|(m, s)| machine.state_name(m, s))
            .collect();
        Some(names.join("/"))
    }

    /// The transition under way in its root machine, with its states' names.
    #[must_use]
    pub fn transition(&self) -> Option<(TransitionProgress, &str, &str)> {
        let running = self.running.as_ref()?;
        let progress = running.instance.transition()?;
        let machine = running.instance.machine();
        Some((
            progress,
            machine.state_name(0, progress.from)?,
            machine.state_name(0, progress.to)?,
        ))
    }

    /// Its running instance (states' times, the clips it weighs), once it runs.
    #[must_use]
    pub fn instance(&self) -> Option<&StateMachineInstance> {
        self.running.as_ref().map(|r| &r.instance)
    }

    /// The clips its last step weighed, with their weights (summing to 1) and the states
    /// they play for (a panel's bars), once it runs.
    pub fn weighed_clips(&self) -> impl Iterator<Item = (&Handle<KeyframeClip>, f32, &str)> {
        self.running.iter().flat_map(|running| {
            let machine = running.instance.machine();
            running.instance.clips().iter().filter_map(move |c| {
                let state = machine.state_name(c.machine, c.state)?;
                Some((&running.clips.get(c.clip)?.handle, c.weight, state))
            })
        })
    }

    /// Its parameters' values, once it runs.
    #[must_use]
    pub fn parameters(&self) -> Option<&Parameters> {
        self.running.as_ref().map(|r| &r.parameters)
    }
}

impl PlayStateMachine {
    /// Plays `machine` over the whole skeleton.
    #[must_use]
    pub fn new(machine: Handle<AnimationStateMachine>) -> Self {
        Self {
            machines: vec![MachineLayer::new(machine)],
            waiting: Vec::new(),
            requested: Vec::new(),
            shots: Vec::new(),
            shot_layers: Vec::new(),
            shot_mode: None,
        }
    }

    /// The same, with `layer` over the machines before it.
    #[must_use]
    pub fn with_layer(mut self, layer: MachineLayer) -> Self {
        self.machines.push(layer);
        self
    }

    /// The machines: the base first, then the layers.
    #[must_use]
    pub fn machines(&self) -> &[MachineLayer] {
        &self.machines
    }

    /// Makes every transition of every machine go by `mode`, whatever their assets name,
    /// and every one-shot started from now on blend in and out by it, whatever it asks
    /// (`None`: as they name and ask): [`MachineLayer::transition_mode`] on each, a game's
    /// setting, the panel's, `walking --transition`.
    pub fn set_transition_mode(&mut self, mode: Option<TransitionMode>) {
        for layer in &mut self.machines {
            layer.transition_mode = mode;
        }
        self.shot_mode = mode;
    }

    /// The mode the base machine's transitions are made to go by, if set
    /// ([`set_transition_mode`](Self::set_transition_mode)).
    #[must_use]
    pub fn transition_mode(&self) -> Option<TransitionMode> {
        self.machines.first()?.transition_mode
    }

    /// The base machine's current state path (see [`MachineLayer::state`]).
    #[must_use]
    pub fn state(&self) -> Option<String> {
        self.machines.first()?.state()
    }

    /// The base machine's transition under way (see [`MachineLayer::transition`]).
    #[must_use]
    pub fn transition(&self) -> Option<(TransitionProgress, &str, &str)> {
        self.machines.first()?.transition()
    }

    /// Plays `shot` once over what the machines play, from the next frame (see [`OneShot`]).
    pub fn play_once(&mut self, shot: OneShot) {
        self.requested.push(shot);
    }

    /// The one-shot playing on `slot` (not one fading out after an interruption), and how far
    /// into it, seconds.
    #[must_use]
    pub fn one_shot(&self, slot: &str) -> Option<(&Handle<KeyframeClip>, f32)> {
        self.shots
            .iter()
            .find(|s| s.slot == slot && s.interrupted.is_none())
            .map(|s| (&s.clip, s.time))
    }

    /// Sets float parameter `name` on every machine that has one; false where none has.
    pub fn set_float(&mut self, name: &str, value: f32) -> bool {
        self.set(name, Setting::Float(value))
    }

    /// Sets bool parameter `name` on every machine that has one.
    pub fn set_bool(&mut self, name: &str, value: bool) -> bool {
        self.set(name, Setting::Bool(value))
    }

    /// Sets trigger `name` on every machine that has one: the next transition that needs
    /// it consumes it.
    pub fn trigger(&mut self, name: &str) -> bool {
        self.set(name, Setting::Trigger)
    }

    /// Applies `setting` to the running machines that have `name`, and keeps it for those
    /// still loading. Whether a running machine took it (true too while any is loading).
    fn set(&mut self, name: &str, setting: Setting) -> bool {
        let mut taken = false;
        let mut loading = false;
        for layer in &mut self.machines {
            match layer.running.as_deref_mut() {
                Some(running) => taken |= apply(running, name, setting),
                None => loading = true,
            }
        }
        if loading {
            self.waiting
                .retain(|(n, s)| !(n == name && *s != Setting::Trigger));
            self.waiting.push((name.to_owned(), setting));
        }
        taken || loading
    }
}

/// `setting` applied to `running`'s parameter `name`, if it has one of that type.
pub(super) fn apply(running: &mut Running, name: &str, setting: Setting) -> bool {
    let Some(id) = running.instance.machine().parameter(name) else {
        return false;
    };
    let p = &mut running.parameters;
    match setting {
        Setting::Float(v) => p.set_float(id, v),
        Setting::Bool(v) => p.set_bool(id, v),
        Setting::Trigger => p.trigger(id),
    }
}
