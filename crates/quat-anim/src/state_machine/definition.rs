//! A state machine resolved from its description: names made indices, motions looked up,
//! everything checked, once. Immutable, shared by every instance that runs it.

use super::desc::{
    Compare, Condition, Curve, From, Interruption, MachineDesc, MotionDesc, ParameterKind,
    StateDesc, TransitionDesc, TransitionMode,
};
use super::error::StateMachineError;
use crate::blend_space::{BlendSpace1D, BlendSpace2D, Space, SyncCycle};
use std::collections::HashMap;

/// A clip as a state plays it: the caller's index for it, its length and whether it loops
/// (a clip state's own `looping` decides there; a blend space's clips loop).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClipMotion {
    /// The caller's index for the clip (the plugin: its handle's place in a list).
    pub clip: usize,
    /// Its length, seconds (above 0).
    pub duration: f32,
    /// Whether it loops; a clip that does not holds its last pose.
    pub looping: bool,
}

/// A blend space as a state plays it: its points, and per point a clip and its phase cycle
/// (the clips blended are kept in phase).
#[derive(Clone, Debug, PartialEq)]
pub struct BlendSpaceMotion {
    /// Its points.
    pub space: Space,
    /// Per point, its clip.
    pub clips: Vec<ClipMotion>,
    /// Per point, its clip's phase cycle.
    pub cycles: Vec<SyncCycle>,
    /// Per point, its clip's root speed (metres per second of clip time), where the space's
    /// first parameter is the speed to reach: the phase then runs so that the clips'
    /// blended root motion covers it (`None`: at the clips' blended phase rate).
    pub root_speeds: Option<Vec<f32>>,
}

/// Where a machine's clips and blend spaces come from: what its states name, looked up.
pub trait Motions {
    /// The clip called `name`, if there is one.
    fn clip(&self, name: &str) -> Option<ClipMotion>;
    /// The blend space called `name`, if there is one; a state reads it from `dimensions`
    /// parameters (a resolver that checks names only can make a space of that many).
    fn blend_space(&self, name: &str, dimensions: usize) -> Option<BlendSpaceMotion>;
}

/// A resolver that finds every clip and blend space (one clip of one second at each point):
/// what [`MachineDesc::check`] resolves with, to check the names and types alone.
struct AnyMotion;

impl Motions for AnyMotion {
    fn clip(&self, _: &str) -> Option<ClipMotion> {
        Some(ClipMotion {
            clip: 0,
            duration: 1.0,
            looping: true,
        })
    }

    fn blend_space(&self, _: &str, dimensions: usize) -> Option<BlendSpaceMotion> {
        let space = match dimensions {
            1 => Space::OneD(BlendSpace1D::new(vec![0.0]).ok()?),
            _ => Space::TwoD(BlendSpace2D::new(vec![[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]).ok()?),
        };
        let points = if dimensions == 1 { 1 } else { 3 };
        Some(BlendSpaceMotion {
            space,
            clips: vec![self.clip("")?; points],
            cycles: vec![SyncCycle::normalized(1.0).ok()?; points],
            root_speeds: None,
        })
    }
}

impl MachineDesc {
    /// Checks everything but the motions themselves: states, parameters and their types,
    /// the entry, the numbers (what a file's loader can check before its clips have loaded).
    /// The states no transition reaches ([`StateMachine::unreachable`]), for a warning.
    ///
    /// # Errors
    /// As [`StateMachine::new`]'s, but for unknown clips and blend spaces.
    pub fn check(&self) -> Result<Vec<String>, StateMachineError> {
        StateMachine::new(self, &AnyMotion).map(|m| m.unreachable())
    }

    /// Every clip and blend space its states name (nested machines' too), each once, in the
    /// order they first appear: (clips, blend spaces).
    #[must_use]
    pub fn motions(&self) -> (Vec<&str>, Vec<&str>) {
        let (mut clips, mut spaces) = (Vec::new(), Vec::new());
        self.collect_motions(&mut clips, &mut spaces);
        (clips, spaces)
    }

    fn collect_motions<'a>(&'a self, clips: &mut Vec<&'a str>, spaces: &mut Vec<&'a str>) {
        for state in &self.states {
            match &state.motion {
                MotionDesc::Clip(c) if !clips.contains(&c.as_str()) => clips.push(c),
                MotionDesc::BlendSpace { space, .. } if !spaces.contains(&space.as_str()) => {
                    spaces.push(space);
                }
                MotionDesc::Machine(inner) => inner.collect_motions(clips, spaces),
                _ => {}
            }
        }
    }
}

/// A parameter's index in its machine.
pub type ParameterId = usize;

/// A condition with its parameter resolved.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Check {
    Float(ParameterId, Compare, f32),
    Bool(ParameterId, bool),
    Trigger(ParameterId),
}

/// A transition with its states and parameters resolved.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Transition {
    /// The state it leaves (`None`: any).
    pub(super) from: Option<usize>,
    pub(super) to: usize,
    pub(super) checks: Vec<Check>,
    pub(super) exit_time: Option<f32>,
    pub(super) duration: f32,
    pub(super) curve: Curve,
    pub(super) interruption: Interruption,
    pub(super) triggered: bool,
    /// Its own mode, or its machine's.
    pub(super) mode: TransitionMode,
}

/// What a resolved state plays.
#[derive(Clone, Debug, PartialEq)]
pub(super) enum Motion {
    Clip(ClipMotion),
    Blend {
        /// The parameters read (the second unused in 1D).
        parameters: [ParameterId; 2],
        space: Space,
        clips: Vec<ClipMotion>,
        cycles: Vec<SyncCycle>,
        root_speeds: Option<Vec<f32>>,
    },
    Machine(Box<Machine>),
}

/// A resolved state.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct State {
    pub(super) name: String,
    pub(super) speed: f32,
    pub(super) motion: Motion,
}

/// One machine (the root, or a state's nested one), resolved.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Machine {
    /// Its place among the machines, depth first (the root is 0): what events name.
    pub(super) id: usize,
    pub(super) states: Vec<State>,
    pub(super) transitions: Vec<Transition>,
    pub(super) entry: usize,
}

/// A state machine, resolved and checked ([`new`](Self::new)): shared by every
/// [`StateMachineInstance`](super::StateMachineInstance) that runs it.
#[derive(Clone, Debug, PartialEq)]
pub struct StateMachine {
    pub(super) parameters: Vec<(String, ParameterKind)>,
    pub(super) root: Machine,
}

impl StateMachine {
    /// Resolves `desc`, its clips and blend spaces found in `motions`.
    ///
    /// # Errors
    /// A [`StateMachineError`] naming the first thing wrong: an unknown state, parameter,
    /// clip or blend space, a condition on a parameter of the wrong type, two states or
    /// parameters of one name, a machine without states, a transition with neither a
    /// condition nor an exit time, a negative or non-finite number.
    pub fn new(desc: &MachineDesc, motions: &impl Motions) -> Result<Self, StateMachineError> {
        let mut parameters: Vec<(String, ParameterKind)> = Vec::new();
        for p in &desc.parameters {
            if parameters.iter().any(|(n, _)| *n == p.name) {
                return Err(StateMachineError::Duplicate {
                    what: "parameter",
                    name: p.name.clone(),
                    at: "parameters".into(),
                });
            }
            parameters.push((p.name.clone(), p.kind));
        }
        let mut count = 0;
        let root = resolve(
            desc,
            "machine",
            &parameters,
            (motions, TransitionMode::Crossfade),
            &mut count,
        )?;
        Ok(Self { parameters, root })
    }

    /// The parameters, in order, with their types and defaults.
    pub fn parameters(&self) -> impl Iterator<Item = (&str, ParameterKind)> {
        self.parameters.iter().map(|(n, k)| (n.as_str(), *k))
    }

    /// The index of the parameter called `name`.
    #[must_use]
    pub fn parameter(&self, name: &str) -> Option<ParameterId> {
        self.parameters.iter().position(|(n, _)| n == name)
    }

    /// The root machine's states' names, in order.
    pub fn states(&self) -> impl Iterator<Item = &str> {
        self.root.states.iter().map(|s| s.name.as_str())
    }

    /// The root machine's transitions as (from, to) state indices (`None`: from any), in
    /// priority order: what a panel draws as arrows.
    pub fn transitions(&self) -> impl Iterator<Item = (Option<usize>, usize)> + '_ {
        self.root.transitions.iter().map(|t| (t.from, t.to))
    }

    /// The name of state `state` of machine `machine` (0 the root, the nested ones
    /// numbered depth first), as events name them.
    #[must_use]
    pub fn state_name(&self, machine: usize, state: usize) -> Option<&str> {
        self.root
            .find(machine)
            .and_then(|m| m.states.get(state))
            .map(|s| s.name.as_str())
    }

    /// The states no transition can reach from the entry, in every machine, each as its
    /// path (`air/flight`): each a warning for the file's author.
    #[must_use]
    pub fn unreachable(&self) -> Vec<String> {
        let mut out = Vec::new();
        self.root.unreachable("", &mut out);
        out
    }
}

impl Machine {
    /// The machine numbered `id`, this one or one nested in it.
    pub(super) fn find(&self, id: usize) -> Option<&Machine> {
        if id == self.id {
            return Some(self);
        }
        self.states.iter().find_map(|s| match &s.motion {
            Motion::Machine(inner) => inner.find(id),
            _ => None,
        })
    }

    /// Adds the paths of this machine's unreachable states (and its nested machines') to
    /// `out`, each under `prefix`.
    fn unreachable(&self, prefix: &str, out: &mut Vec<String>) {
        let n = self.states.len();
        let mut reached = vec![false; n];
        reached[self.entry] = true;
        let mut changed = true;
        while changed {
            changed = false;
            for t in &self.transitions {
                let from_reached = t.from.is_none_or(|f| reached[f]);
                if from_reached && !reached[t.to] {
                    reached[t.to] = true;
                    changed = true;
                }
            }
        }
        for (state, reached) in self.states.iter().zip(reached) {
            let path = format!("{prefix}{}", state.name);
            if !reached {
                out.push(path.clone());
            }
            if let Motion::Machine(inner) = &state.motion {
                inner.unreachable(&format!("{path}/"), out);
            }
        }
    }
}

/// A parameter's type, as errors name it.
fn type_name(kind: ParameterKind) -> &'static str {
    match kind {
        ParameterKind::Float(_) => "float",
        ParameterKind::Bool(_) => "bool",
        ParameterKind::Trigger => "trigger",
    }
}

/// A number that must be finite and not negative.
fn check_number(value: f32, what: &str, name: &str, at: &str) -> Result<(), StateMachineError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(StateMachineError::Invalid {
            why: format!("{what} {value} is not a finite number of at least 0"),
            name: name.to_owned(),
            at: at.to_owned(),
        })
    }
}

/// One machine of `desc` resolved, at path `at`, against the root's `parameters`, its
/// transitions' mode defaulting to `inherited` (its parent's) where it names none.
fn resolve(
    desc: &MachineDesc,
    at: &str,
    parameters: &[(String, ParameterKind)],
    (motions, inherited): (&impl Motions, TransitionMode),
    count: &mut usize,
) -> Result<Machine, StateMachineError> {
    let mode = desc.transition_mode.unwrap_or(inherited);
    let id = *count;
    *count += 1;
    if desc.states.is_empty() {
        return Err(StateMachineError::Invalid {
            why: "a machine needs a state".into(),
            name: desc.entry.clone(),
            at: at.to_owned(),
        });
    }
    let mut by_name: HashMap<&str, usize> = HashMap::new();
    let mut states = Vec::with_capacity(desc.states.len());
    for (i, state) in desc.states.iter().enumerate() {
        let here = format!("{at}, state {:?}", state.name);
        if by_name.insert(&state.name, i).is_some() {
            return Err(StateMachineError::Duplicate {
                what: "state",
                name: state.name.clone(),
                at: at.to_owned(),
            });
        }
        check_number(state.speed, "speed", &state.name, &here)?;
        let motion = resolve_motion(state, (at, &here), parameters, (motions, mode), count)?;
        states.push(State {
            name: state.name.clone(),
            speed: state.speed,
            motion,
        });
    }
    let find_state = |name: &str, at: &str| {
        by_name
            .get(name)
            .copied()
            .ok_or_else(|| StateMachineError::UnknownState {
                name: name.to_owned(),
                at: at.to_owned(),
            })
    };
    let entry = find_state(&desc.entry, &format!("{at}, entry"))?;
    let transitions = desc
        .transitions
        .iter()
        .enumerate()
        .map(|(i, t)| {
            let at = format!("{at}, transition {i}");
            transition(t, &at, &find_state, (parameters, mode))
        })
        .collect::<Result<_, _>>()?;
    Ok(Machine {
        id,
        states,
        transitions,
        entry,
    })
}

/// What `state` plays, resolved (`at` its machine's path, `here` the state's).
fn resolve_motion(
    state: &StateDesc,
    (at, here): (&str, &str),
    parameters: &[(String, ParameterKind)],
    (motions, mode): (&impl Motions, TransitionMode),
    count: &mut usize,
) -> Result<Motion, StateMachineError> {
    Ok(match &state.motion {
        MotionDesc::Clip(name) => {
            let clip = motions
                .clip(name)
                .ok_or_else(|| StateMachineError::UnknownMotion {
                    what: "clip",
                    name: name.clone(),
                    at: here.to_owned(),
                })?;
            Motion::Clip(ClipMotion {
                looping: state.looping,
                ..clip
            })
        }
        MotionDesc::BlendSpace {
            space: name,
            parameters: read,
        } => {
            let space = motions.blend_space(name, read.len()).ok_or_else(|| {
                StateMachineError::UnknownMotion {
                    what: "blend space",
                    name: name.clone(),
                    at: here.to_owned(),
                }
            })?;
            blend_motion(space, (name, read), here, parameters)?
        }
        MotionDesc::Machine(inner) => {
            let path = format!("{at}/{}", state.name);
            Motion::Machine(Box::new(resolve(
                inner,
                &path,
                parameters,
                (motions, mode),
                count,
            )?))
        }
    })
}

/// The index of the parameter called `name`, else an error at `at`.
fn find_parameter(
    parameters: &[(String, ParameterKind)],
    name: &str,
    at: &str,
) -> Result<ParameterId, StateMachineError> {
    parameters
        .iter()
        .position(|(n, _)| n == name)
        .ok_or_else(|| StateMachineError::UnknownParameter {
            name: name.to_owned(),
            at: at.to_owned(),
        })
}

/// A blend space checked against the parameters it reads.
fn blend_motion(
    space: BlendSpaceMotion,
    (name, read): (&str, &[String]),
    at: &str,
    parameters: &[(String, ParameterKind)],
) -> Result<Motion, StateMachineError> {
    let (points, needed) = (space.space.len(), space.space.dimensions());
    let speeds = space.root_speeds.as_ref().map_or(points, Vec::len);
    if read.len() != needed
        || space.clips.len() != points
        || space.cycles.len() != points
        || speeds != points
    {
        return Err(StateMachineError::Invalid {
            why: format!(
                "blend space {name:?} reads {} parameters (needs {needed}) for {} clips and {} cycles at {points} points",
                read.len(),
                space.clips.len(),
                space.cycles.len()
            ),
            name: name.to_owned(),
            at: at.to_owned(),
        });
    }
    let mut ids = [0; 2];
    for (id, parameter) in ids.iter_mut().zip(read) {
        *id = find_parameter(parameters, parameter, at)?;
        if !matches!(parameters[*id].1, ParameterKind::Float(_)) {
            return Err(StateMachineError::WrongType {
                name: parameter.clone(),
                is: type_name(parameters[*id].1),
                needs: "float",
                at: at.to_owned(),
            });
        }
    }
    Ok(Motion::Blend {
        parameters: ids,
        space: space.space,
        clips: space.clips,
        cycles: space.cycles,
        root_speeds: space.root_speeds,
    })
}

/// One transition resolved at `at`, its mode `machine_mode` unless it names its own.
fn transition(
    desc: &TransitionDesc,
    at: &str,
    find_state: &impl Fn(&str, &str) -> Result<usize, StateMachineError>,
    (parameters, machine_mode): (&[(String, ParameterKind)], TransitionMode),
) -> Result<Transition, StateMachineError> {
    let from = match &desc.from {
        From::State(name) => Some(find_state(name, at)?),
        From::Any => None,
    };
    let to = find_state(&desc.to, at)?;
    check_number(desc.duration, "duration", &desc.to, at)?;
    if let Some(exit) = desc.exit_time {
        check_number(exit, "exit time", &desc.to, at)?;
    }
    if desc.when.is_empty() && desc.exit_time.is_none() {
        return Err(StateMachineError::Invalid {
            why: "a transition needs a condition or an exit time (it would start on every step)"
                .into(),
            name: desc.to.clone(),
            at: at.to_owned(),
        });
    }
    let mut checks = Vec::with_capacity(desc.when.len());
    for condition in &desc.when {
        let (name, needs) = match condition {
            Condition::Float(n, ..) => (n, "float"),
            Condition::Bool(n, _) => (n, "bool"),
            Condition::Trigger(n) => (n, "trigger"),
        };
        let id = parameters
            .iter()
            .position(|(n, _)| n == name)
            .ok_or_else(|| StateMachineError::UnknownParameter {
                name: name.clone(),
                at: at.to_owned(),
            })?;
        let is = type_name(parameters[id].1);
        if is != needs {
            return Err(StateMachineError::WrongType {
                name: name.clone(),
                is,
                needs,
                at: at.to_owned(),
            });
        }
        checks.push(match *condition {
            Condition::Float(_, compare, value) => Check::Float(id, compare, value),
            Condition::Bool(_, value) => Check::Bool(id, value),
            Condition::Trigger(_) => Check::Trigger(id),
        });
    }
    Ok(Transition {
        from,
        to,
        triggered: checks.iter().any(|c| matches!(c, Check::Trigger(_))),
        checks,
        exit_time: desc.exit_time,
        duration: desc.duration,
        curve: desc.curve,
        interruption: desc.interruption,
        mode: desc.mode.unwrap_or(machine_mode),
    })
}
