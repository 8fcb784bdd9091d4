//! A running state machine: one per character (or per masked layer), its state and times
//! its own, its definition shared.

use super::definition::{Check, Machine, Motion, StateMachine};
use super::desc::{Curve, Interruption, TransitionMode};
use super::parameters::Parameters;
use crate::blend_space::{SyncCycle, blended_phase_rate};
use std::sync::Arc;

/// The most states fading out at once (interrupted transitions stack up to this many; past
/// it the faintest goes, its share handed to the others).
pub const MAX_FADING: usize = 4;

/// Below this share a fading state is let go (its share handed to the others).
const FADED: f32 = 1e-4;

/// One clip's share of the pose a machine produces this step: what the plugin makes a
/// layer of.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WeightedClip {
    /// The caller's index for the clip ([`ClipMotion::clip`](super::ClipMotion::clip)).
    pub clip: usize,
    /// Its weight: a step's weights sum to 1.
    pub weight: f32,
    /// Where in the clip, seconds (wrapped into a looping clip, held at a one-shot's end).
    pub time: f32,
    /// How fast that time runs, clip seconds per second (for root motion and markers).
    pub rate: f32,
    /// Whether the clip loops here (false: played once, held at its end).
    pub looping: bool,
    /// The machine (0 the root) and state it plays for.
    pub machine: usize,
    /// The state.
    pub state: usize,
}

/// What happened in a step, for the game to react to.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum MachineEvent {
    /// A transition started (its index in its machine's list).
    TransitionStarted {
        /// The machine (0 the root).
        machine: usize,
        /// The transition's index.
        transition: usize,
        /// The state it leaves.
        from: usize,
        /// The state it enters.
        to: usize,
        /// How it goes: for [`TransitionMode::Inertialize`] the caller starts an
        /// inertialization of its pose over `duration`, the weights having switched at once.
        mode: TransitionMode,
        /// Its duration, seconds: the crossfade's, or the offsets' decay.
        duration: f32,
    },
    /// A state was entered (its transition started).
    StateEntered {
        /// The machine.
        machine: usize,
        /// The state.
        state: usize,
    },
    /// A state stopped playing (the transition away from it ended, or it faded out).
    StateExited {
        /// The machine.
        machine: usize,
        /// The state.
        state: usize,
    },
}

/// The transition a machine is in, as a panel shows it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TransitionProgress {
    /// Its index in the root machine's list.
    pub transition: usize,
    /// The state it leaves.
    pub from: usize,
    /// The state it enters (the current one).
    pub to: usize,
    /// How far it is, 0 to 1.
    pub progress: f32,
    /// The entered state's weight now (the curve at `progress`).
    pub weight: f32,
    /// How many earlier blends it interrupted and still fades out (besides `from`).
    pub interrupted: usize,
}

/// One state playing: its time and normalised time, and its share of what fades out.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Run {
    state: usize,
    /// Seconds of the state's own time (its speed applied).
    time: f32,
    /// Its normalised time before this step's advance and after: loops of its motion,
    /// unwrapped (a blend space's: its phase).
    norm_before: f32,
    norm: f32,
    /// Its share of the fading mix (the current state's is 1).
    share: f32,
}

/// The blend of a transition under way.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Blend {
    transition: usize,
    from: usize,
    elapsed: f32,
    duration: f32,
    curve: Curve,
    interruption: Interruption,
}

impl Blend {
    fn progress(&self) -> f32 {
        if self.duration > 0.0 {
            (self.elapsed / self.duration).min(1.0)
        } else {
            1.0
        }
    }
}

/// One machine's running state (the root's, or a nested machine's).
#[derive(Clone, Debug, PartialEq)]
struct Level {
    current: Run,
    blend: Option<Blend>,
    fading: [Run; MAX_FADING],
    fading_count: usize,
    /// Per state, its blend space's point weights (empty for other motions).
    weights: Vec<Vec<f32>>,
    /// Per state, its nested machine's running state.
    inner: Vec<Option<Level>>,
}

impl Level {
    fn new(machine: &Machine) -> Self {
        let weights = machine
            .states
            .iter()
            .map(|s| match &s.motion {
                Motion::Blend { clips, .. } => vec![0.0; clips.len()],
                _ => Vec::new(),
            })
            .collect();
        let inner = machine
            .states
            .iter()
            .map(|s| match &s.motion {
                Motion::Machine(m) => Some(Level::new(m)),
                _ => None,
            })
            .collect();
        Self {
            current: Run {
                state: machine.entry,
                share: 1.0,
                ..Run::default()
            },
            blend: None,
            fading: [Run::default(); MAX_FADING],
            fading_count: 0,
            weights,
            inner,
        }
    }

    /// Back at the entry, time 0, nothing fading, nested machines too: in place, keeping
    /// the buffers.
    fn reset(&mut self, machine: &Machine) {
        self.current = Run {
            state: machine.entry,
            share: 1.0,
            ..Run::default()
        };
        self.blend = None;
        self.fading_count = 0;
        for (inner, state) in self.inner.iter_mut().zip(&machine.states) {
            if let (Some(inner), Motion::Machine(m)) = (inner, &state.motion) {
                inner.reset(m);
            }
        }
    }

    fn fading(&self) -> &[Run] {
        &self.fading[..self.fading_count]
    }

    /// The current state's weight (the rest is the fading mix's).
    fn current_weight(&self) -> f32 {
        self.blend.map_or(1.0, |b| b.curve.weight(b.progress()))
    }

    /// Whether `state` plays (current, or fading out).
    fn plays(&self, state: usize) -> bool {
        self.current.state == state || self.fading().iter().any(|r| r.state == state)
    }
}

/// The most clips one machine's step can weigh: each playing run's clips.
fn most_clips(machine: &Machine) -> usize {
    let per_state = machine
        .states
        .iter()
        .map(|s| match &s.motion {
            Motion::Clip(_) => 1,
            Motion::Blend { clips, .. } => clips.len(),
            Motion::Machine(m) => most_clips(m),
        })
        .max()
        .unwrap_or(0);
    per_state * (1 + MAX_FADING)
}

/// How many machines `machine` is, itself and nested.
fn machines(machine: &Machine) -> usize {
    1 + machine
        .states
        .iter()
        .map(|s| match &s.motion {
            Motion::Machine(m) => machines(m),
            _ => 0,
        })
        .sum::<usize>()
}

/// A state machine running: the current state, the transition under way and the blends it
/// interrupted, each state's time, the triggers consumed. [`step`](Self::step) advances it
/// and weighs its clips, without allocating.
#[derive(Clone, Debug)]
pub struct StateMachineInstance {
    machine: Arc<StateMachine>,
    root: Level,
    /// Per parameter, the trigger requests consumed so far.
    consumed: Vec<u32>,
    clips: Vec<WeightedClip>,
    events: Vec<MachineEvent>,
    /// Every transition's mode, whatever the definition says (`None`: as it says).
    mode: Option<TransitionMode>,
}

/// What a step reads and writes besides a level.
struct Step<'a> {
    parameters: &'a Parameters,
    mode: Option<TransitionMode>,
    consumed: &'a mut [u32],
    clips: &'a mut Vec<WeightedClip>,
    events: &'a mut Vec<MachineEvent>,
}

impl StateMachineInstance {
    /// `machine` at its entry state (and each nested machine at its own), time 0.
    #[must_use]
    pub fn new(machine: Arc<StateMachine>) -> Self {
        let root = Level::new(&machine.root);
        let clips = Vec::with_capacity(capacity(&machine.root));
        // Per machine and step: a start, an entry, and the exits of two finished blends.
        let events = Vec::with_capacity(machines(&machine.root) * (2 * MAX_FADING + 4));
        let consumed = vec![0; machine.parameters.len()];
        Self {
            machine,
            root,
            consumed,
            clips,
            events,
            mode: None,
        }
    }

    /// Makes every transition go by `mode` from the next one on, whatever the definition
    /// names (`None`: as it names): a game's setting, or a tool comparing the modes.
    pub fn set_transition_mode(&mut self, mode: Option<TransitionMode>) {
        self.mode = mode;
    }

    /// The mode set by [`set_transition_mode`](Self::set_transition_mode).
    #[must_use]
    pub fn transition_mode(&self) -> Option<TransitionMode> {
        self.mode
    }

    /// The definition it runs.
    #[must_use]
    pub fn machine(&self) -> &Arc<StateMachine> {
        &self.machine
    }

    /// Advances `dt` seconds with `parameters`: the blend under way moves on, the states'
    /// times advance, then at most one transition per machine starts (the first, in
    /// priority order, whose conditions hold, that the blend under way lets interrupt it),
    /// consuming its triggers; an exit time crossed within the step starts its transition
    /// that far into the step, so the result does not depend on the step's length. Returns
    /// the clips weighed (their weights sum to 1). No allocation.
    pub fn step(&mut self, dt: f32, parameters: &Parameters) -> &[WeightedClip] {
        let dt = if dt.is_finite() { dt.max(0.0) } else { 0.0 };
        self.clips.clear();
        self.events.clear();
        let mut step = Step {
            parameters,
            mode: self.mode,
            consumed: &mut self.consumed,
            clips: &mut self.clips,
            events: &mut self.events,
        };
        advance(&mut self.root, &self.machine.root, dt, &mut step);
        weigh(&mut self.root, &self.machine.root, 1.0, &mut step);
        &self.clips
    }

    /// The clips the last step weighed.
    #[must_use]
    pub fn clips(&self) -> &[WeightedClip] {
        &self.clips
    }

    /// What happened in the last step.
    #[must_use]
    pub fn events(&self) -> &[MachineEvent] {
        &self.events
    }

    /// The root machine's current state.
    #[must_use]
    pub fn state(&self) -> usize {
        self.root.current.state
    }

    /// The current state of each machine down from the root, through the nested machine of
    /// each current state: (machine, state) pairs.
    pub fn state_path(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        let mut at = Some((&self.root, &self.machine.root));
        std::iter::from_fn(move || {
            let (level, machine) = at?;
            let state = level.current.state;
            at = match (&level.inner[state], &machine.states[state].motion) {
                (Some(inner), Motion::Machine(m)) => Some((inner, m)),
                _ => None,
            };
            Some((machine.id, state))
        })
    }

    /// Seconds in the root's current state (its speed applied).
    #[must_use]
    pub fn state_time(&self) -> f32 {
        self.root.current.time
    }

    /// The root's current state's normalised time (loops of its motion).
    #[must_use]
    pub fn normalized_time(&self) -> f32 {
        self.root.current.norm
    }

    /// The root machine's transition under way, if any.
    #[must_use]
    pub fn transition(&self) -> Option<TransitionProgress> {
        let blend = self.root.blend?;
        Some(TransitionProgress {
            transition: blend.transition,
            from: blend.from,
            to: self.root.current.state,
            progress: blend.progress(),
            weight: self.root.current_weight(),
            interrupted: self.root.fading_count.saturating_sub(1),
        })
    }
}

/// The room a machine's clips need, nested ones included.
fn capacity(machine: &Machine) -> usize {
    most_clips(machine).max(1)
}

/// Advances one machine by `dt`: the blend, the times, then a transition if one starts,
/// then its nested machines.
fn advance(level: &mut Level, machine: &Machine, dt: f32, step: &mut Step) {
    if let Some(blend) = level.blend.as_mut() {
        blend.elapsed += dt;
    }
    let current = level.current;
    level.current = run_forward(current, machine, level, dt, step.parameters);
    for i in 0..level.fading_count {
        level.fading[i] = run_forward(level.fading[i], machine, level, dt, step.parameters);
    }
    if level.blend.is_some_and(|b| b.progress() >= 1.0) {
        finish_blend(level, machine, step);
    }
    if let Some((index, overshoot)) = choose(level, machine, step) {
        start(level, machine, index, overshoot, step);
    }
    for state in 0..machine.states.len() {
        if let (true, Some(inner), Motion::Machine(m)) = (
            level.plays(state),
            level.inner[state].as_mut(),
            &machine.states[state].motion,
        ) {
            advance(inner, m, dt, step);
        }
    }
}

/// `run` advanced `dt` seconds: its time by its state's speed, its normalised time by its
/// motion's rate (a blend space's phase rate at its current weights).
fn run_forward(run: Run, machine: &Machine, level: &mut Level, dt: f32, p: &Parameters) -> Run {
    let state = &machine.states[run.state];
    let scaled = dt * state.speed;
    let rate = match &state.motion {
        Motion::Clip(clip) => 1.0 / clip.duration.max(f32::MIN_POSITIVE),
        Motion::Blend {
            cycles,
            root_speeds,
            parameters,
            ..
        } => {
            let weights = space_weights(level, machine, run.state, p);
            let phase = run.norm.rem_euclid(1.0);
            let speed = p.float(parameters[0]).unwrap_or(0.0);
            phase_rate(cycles, root_speeds.as_deref(), weights, phase, speed)
        }
        Motion::Machine(_) => 0.0,
    };
    Run {
        time: run.time + scaled,
        norm_before: run.norm,
        norm: run.norm + scaled * rate,
        ..run
    }
}

/// A blend space's phase rate at `phase`, its points weighed by `weights`: the clips'
/// blended rate, or where it matches `speed` ([`BlendSpaceMotion::root_speeds`]) the rate at
/// which the weighed clips' root motion covers it, r = v / Σ wᵢ·sᵢ/ρᵢ (sᵢ a clip's speed, ρᵢ
/// its phase rate), where they move at all.
///
/// [`BlendSpaceMotion::root_speeds`]: super::BlendSpaceMotion::root_speeds
fn phase_rate(
    cycles: &[SyncCycle],
    root_speeds: Option<&[f32]>,
    weights: &[f32],
    phase: f32,
    speed: f32,
) -> f32 {
    let blended = blended_phase_rate(cycles.iter().zip(weights.iter().copied()), phase);
    let Some(speeds) = root_speeds else {
        return blended;
    };
    let per_phase: f32 = cycles
        .iter()
        .zip(weights)
        .zip(speeds)
        .filter(|((_, w), _)| **w > 0.0)
        .map(|((cycle, w), s)| w * s / cycle.phase_rate(phase))
        .sum();
    if per_phase > 1e-6 {
        speed.max(0.0) / per_phase
    } else {
        blended
    }
}

/// State `state`'s blend space weights at the parameters now, in the level's buffer.
fn space_weights<'l>(
    level: &'l mut Level,
    machine: &Machine,
    state: usize,
    p: &Parameters,
) -> &'l [f32] {
    let weights = &mut level.weights[state];
    if let Motion::Blend {
        parameters, space, ..
    } = &machine.states[state].motion
    {
        let value = |i: usize| p.float(parameters[i]).unwrap_or(0.0);
        let filled = space.weights([value(0), value(1)], weights);
        debug_assert!(filled.is_ok(), "sized by the space at creation: {filled:?}");
    }
    weights
}

/// The blend under way ended: what faded out is gone.
fn finish_blend(level: &mut Level, machine: &Machine, step: &mut Step) {
    level.blend = None;
    let gone = level.fading_count;
    level.fading_count = 0;
    for i in 0..gone {
        let state = level.fading[i].state;
        let again = level.fading[..i].iter().any(|r| r.state == state);
        if !again && state != level.current.state {
            step.events.push(MachineEvent::StateExited {
                machine: machine.id,
                state,
            });
        }
    }
}

/// The transition that starts this step, if one does, and how far into the step (seconds
/// before its end) its exit time was crossed.
fn choose(level: &Level, machine: &Machine, step: &Step) -> Option<(usize, f32)> {
    let current = level.current;
    let left = level.blend.map(|b| (b.from, b.transition, b.interruption));
    let allowed = |from: Option<usize>| match (left, from) {
        (None, None) => true,
        (None, Some(f)) => f == current.state,
        (Some((_, _, Interruption::None)), _) => false,
        (Some(_), None) => true,
        (Some((_, _, Interruption::NextState)), Some(f)) => f == current.state,
        (Some((left, _, Interruption::Any)), Some(f)) => f == current.state || f == left,
    };
    for (index, t) in machine.transitions.iter().enumerate() {
        if !allowed(t.from) || left.is_some_and(|(_, active, _)| active == index) {
            continue;
        }
        // From any state to the current one only where a trigger asks for it.
        if t.from.is_none() && t.to == current.state && !t.triggered {
            continue;
        }
        let run = match t.from {
            Some(f) if f != current.state => {
                // The state the blend leaves: the latest of the fading mix to play it.
                match level.fading().iter().rev().find(|r| r.state == f) {
                    Some(run) => *run,
                    None => continue,
                }
            }
            _ => current,
        };
        if !t.checks.iter().all(|c| holds(*c, step)) {
            continue;
        }
        let overshoot = match t.exit_time {
            None => Some(0.0),
            Some(exit) => crossed(exit, &run, machine),
        };
        if let Some(overshoot) = overshoot {
            return Some((index, overshoot));
        }
    }
    None
}

/// Whether `check` holds for the parameters now.
fn holds(check: Check, step: &Step) -> bool {
    let p = step.parameters;
    match check {
        Check::Float(id, compare, value) => p.float(id).is_some_and(|v| compare.holds(v, value)),
        Check::Bool(id, value) => p.bool(id) == Some(value),
        Check::Trigger(id) => {
            p.requests(id).unwrap_or(0) != step.consumed.get(id).copied().unwrap_or(0)
        }
    }
}

/// Whether exit time `exit` is passed in `run`'s step, and if so how long before the step's
/// end, seconds: on a looping state, below one loop, the step must cross `exit` + k for some
/// whole k (each loop); otherwise the state's normalised time must have reached `exit` (the
/// crossing's overshoot, or 0 where it was reached before this step).
fn crossed(exit: f32, run: &Run, machine: &Machine) -> Option<f32> {
    let (before, now) = (run.norm_before, run.norm);
    let looping = match &machine.states[run.state].motion {
        Motion::Clip(clip) => clip.looping,
        Motion::Blend { .. } => true,
        Motion::Machine(_) => false,
    };
    let threshold = if looping && exit < 1.0 {
        // The first e + k above the normalised time before the step.
        let k = (before - exit).floor() + 1.0;
        let threshold = exit + k.max(0.0);
        if threshold > now {
            return None;
        }
        threshold
    } else {
        if now < exit {
            return None;
        }
        if before >= exit {
            return Some(0.0);
        }
        exit
    };
    // The normalised time runs at a steady rate within a step: the crossing's place in it.
    let span = now - before;
    let fraction = if span > 0.0 {
        ((now - threshold) / span).clamp(0.0, 1.0)
    } else {
        0.0
    };
    Some(fraction * run_seconds(run, span, machine))
}

/// The seconds of the step that advanced `run`'s normalised time by `span`.
fn run_seconds(run: &Run, span: f32, machine: &Machine) -> f32 {
    let state = &machine.states[run.state];
    match &state.motion {
        Motion::Clip(clip) => span * clip.duration / state.speed.max(f32::MIN_POSITIVE),
        // A blend space's rate changes with its weights: the step's own length is not kept,
        // so the crossing is placed by the mean rate over the step.
        _ => 0.0,
    }
}

/// Starts transition `index`, `overshoot` seconds into it: its triggers consumed, what
/// plays now becomes the fading mix (scaled by what it had), the state entered at its
/// start plus the overshoot. A transition that switches at once (inertialization, cut)
/// blends over no time: the state entered plays alone from this step.
fn start(level: &mut Level, machine: &Machine, index: usize, overshoot: f32, step: &mut Step) {
    let t = &machine.transitions[index];
    let mode = step.mode.unwrap_or(t.mode);
    let blend_duration = if mode.switches_at_once() {
        0.0
    } else {
        t.duration
    };
    for check in &t.checks {
        if let Check::Trigger(id) = *check
            && let Some(consumed) = step.consumed.get_mut(id)
        {
            *consumed = step.parameters.requests(id).unwrap_or(*consumed);
        }
    }
    let from = level.current.state;
    // Back to a state still fading out (A → B → A before B is in): that run plays on and
    // blends back in from the weight it has, so a quick change of mind neither restarts it
    // nor pops. A trigger asking for the current state starts it afresh instead.
    let back = (t.to != from)
        .then(|| level.fading().iter().rposition(|r| r.state == t.to))
        .flatten();
    let elapsed = match back {
        Some(i) => resume(level, i, t.curve) * blend_duration,
        None => {
            enter(level, machine, t.to, overshoot, step.parameters);
            overshoot
        }
    };
    level.blend = Some(Blend {
        transition: index,
        from,
        elapsed,
        duration: blend_duration,
        curve: t.curve,
        interruption: t.interruption,
    });
    step.events.push(MachineEvent::TransitionStarted {
        machine: machine.id,
        transition: index,
        from,
        to: t.to,
        mode,
        duration: t.duration,
    });
    step.events.push(MachineEvent::StateEntered {
        machine: machine.id,
        state: t.to,
    });
    if level.blend.is_some_and(|b| b.progress() >= 1.0) {
        finish_blend(level, machine, step);
    }
}

/// Makes the fading run `i` current again and what played the fading mix, each keeping its
/// weight: the resumed run's (1 − w)·share, the rest in proportion. The progress along
/// `curve` at which the new blend gives the resumed run that weight.
fn resume(level: &mut Level, i: usize, curve: Curve) -> f32 {
    let kept = level.current_weight();
    let resumed = level.fading[i];
    let weight = (1.0 - kept) * resumed.share;
    level.fading.copy_within(i + 1..level.fading_count, i);
    level.fading_count -= 1;
    // What else played keeps its weight: its shares of the rest, 1 − weight.
    let rest = (1.0 - weight).max(f32::MIN_POSITIVE);
    for run in &mut level.fading[..level.fading_count] {
        run.share *= (1.0 - kept) / rest;
    }
    push_fading(
        level,
        Run {
            share: kept / rest,
            ..level.current
        },
    );
    level.current = Run {
        share: 1.0,
        ..resumed
    };
    curve.progress_at(weight)
}

/// Enters state `to` afresh, `overshoot` seconds in: what plays becomes the fading mix
/// (scaled by the weight it had), a nested machine not playing already starts at its entry.
fn enter(level: &mut Level, machine: &Machine, to: usize, overshoot: f32, p: &Parameters) {
    let kept = level.current_weight();
    for run in &mut level.fading[..level.fading_count] {
        run.share *= 1.0 - kept;
    }
    push_fading(
        level,
        Run {
            share: kept,
            ..level.current
        },
    );
    if !level.plays_fading(to)
        && let (Some(inner), Motion::Machine(m)) =
            (level.inner[to].as_mut(), &machine.states[to].motion)
    {
        inner.reset(m);
    }
    level.current = Run {
        state: to,
        share: 1.0,
        ..Run::default()
    };
    level.current = run_forward(level.current, machine, level, overshoot, p);
}

impl Level {
    /// Whether `state` is in the fading mix.
    fn plays_fading(&self, state: usize) -> bool {
        self.fading().iter().any(|r| r.state == state)
    }
}

/// Adds `run` to the fading mix: runs faded below [`FADED`] go first, then, if it is full,
/// the faintest; the shares left are made to sum to 1 again.
fn push_fading(level: &mut Level, run: Run) {
    let mut kept = 0;
    for i in 0..level.fading_count {
        if level.fading[i].share >= FADED {
            level.fading[kept] = level.fading[i];
            kept += 1;
        }
    }
    level.fading_count = kept;
    if run.share >= FADED || kept == 0 {
        if level.fading_count == MAX_FADING {
            let faintest = (0..MAX_FADING)
                .min_by(|&a, &b| level.fading[a].share.total_cmp(&level.fading[b].share))
                .unwrap_or(0);
            level.fading.copy_within(faintest + 1.., faintest);
            level.fading_count -= 1;
        }
        level.fading[level.fading_count] = run;
        level.fading_count += 1;
    }
    let total: f32 = level.fading().iter().map(|r| r.share).sum();
    if total > 0.0 {
        for r in &mut level.fading[..level.fading_count] {
            r.share /= total;
        }
    } else if let Some(last) = level.fading[..level.fading_count].last_mut() {
        last.share = 1.0; // Nothing had weight: what played last fades out.
    }
}

/// Writes one machine's weighed clips, scaled by `scale` (its state's weight in the machine
/// above).
fn weigh(level: &mut Level, machine: &Machine, scale: f32, step: &mut Step) {
    let w = level.current_weight();
    let current = level.current;
    weigh_run(level, machine, &current, scale * w, step);
    for i in 0..level.fading_count {
        let run = level.fading[i];
        weigh_run(level, machine, &run, scale * (1.0 - w) * run.share, step);
    }
}

/// Writes `run`'s clips at `weight`.
fn weigh_run(level: &mut Level, machine: &Machine, run: &Run, weight: f32, step: &mut Step) {
    if weight <= 0.0 {
        return;
    }
    let state = &machine.states[run.state];
    match &state.motion {
        Motion::Clip(clip) => {
            let time = if clip.looping {
                run.time.rem_euclid(clip.duration)
            } else {
                run.time.min(clip.duration)
            };
            let held = !clip.looping && run.time >= clip.duration;
            step.clips.push(WeightedClip {
                clip: clip.clip,
                weight,
                time,
                rate: if held { 0.0 } else { state.speed },
                looping: clip.looping,
                machine: machine.id,
                state: run.state,
            });
        }
        Motion::Blend {
            clips,
            cycles,
            root_speeds,
            parameters,
            ..
        } => {
            let phase = run.norm.rem_euclid(1.0);
            let speed = step.parameters.float(parameters[0]).unwrap_or(0.0);
            // Every run weighed was advanced this step (`run_forward`), which filled its
            // state's weights for these parameters.
            let weights = &level.weights[run.state];
            let rate = phase_rate(cycles, root_speeds.as_deref(), weights, phase, speed);
            for ((clip, cycle), &share) in clips.iter().zip(cycles).zip(weights) {
                if share > 0.0 {
                    step.clips.push(WeightedClip {
                        clip: clip.clip,
                        weight: weight * share,
                        time: cycle.time(phase),
                        rate: state.speed * rate / cycle.phase_rate(phase),
                        looping: true,
                        machine: machine.id,
                        state: run.state,
                    });
                }
            }
        }
        Motion::Machine(inner_machine) => {
            if let Some(mut inner) = level.inner[run.state].take() {
                weigh(&mut inner, inner_machine, weight, step);
                level.inner[run.state] = Some(inner);
            }
        }
    }
}
