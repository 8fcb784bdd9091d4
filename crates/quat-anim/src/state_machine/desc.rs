//! A state machine as it is written: everything named (parameters, states, clips, blend
//! spaces), the form of the `*.states.ron` files. [`StateMachine::new`](super::StateMachine::new)
//! resolves the names once.

/// A state machine as it is written, every reference a name: its parameters, its states,
/// its transitions and where it starts.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct MachineDesc {
    /// The parameters the conditions and blend spaces read, with their types and defaults
    /// (a nested machine's are its parent's: it names none of its own).
    #[cfg_attr(feature = "serde", serde(default))]
    pub parameters: Vec<ParameterDesc>,
    /// The state it starts in.
    pub entry: String,
    /// Its states.
    pub states: Vec<StateDesc>,
    /// Its transitions, in priority order: where several could start on one step, the first
    /// listed does (from any state or from the current state alike).
    #[cfg_attr(feature = "serde", serde(default))]
    pub transitions: Vec<TransitionDesc>,
    /// How its transitions that name no [`mode`](TransitionDesc::mode) of their own go.
    /// `None`: as the machine it is nested in has it, and at the root
    /// [`TransitionMode::Crossfade`].
    #[cfg_attr(feature = "serde", serde(default))]
    pub transition_mode: Option<TransitionMode>,
}

/// A named parameter and its type, with its default value.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ParameterDesc {
    /// Its name, unique in the machine.
    pub name: String,
    /// Its type and default.
    pub kind: ParameterKind,
}

/// A parameter's type, with its default value.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum ParameterKind {
    /// A number (a speed, a direction), compared by [`Compare`].
    Float(f32),
    /// A switch.
    Bool(bool),
    /// A request that one transition consumes ([`Condition::Trigger`]).
    Trigger,
}

/// One state: its name and what it plays.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct StateDesc {
    /// Its name, unique in its machine.
    pub name: String,
    /// What it plays.
    pub motion: MotionDesc,
    /// How fast its time runs (1: as authored).
    #[cfg_attr(feature = "serde", serde(default = "one"))]
    pub speed: f32,
    /// Whether its clip loops; false plays it once and holds its last pose (a jump, a
    /// wave). Blend spaces always loop.
    #[cfg_attr(feature = "serde", serde(default = "yes"))]
    pub looping: bool,
}

#[cfg(feature = "serde")]
fn one() -> f32 {
    1.0
}

#[cfg(feature = "serde")]
fn yes() -> bool {
    true
}

/// What a state plays.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum MotionDesc {
    /// A clip, by its name (the plugin: its path, relative to the file).
    Clip(String),
    /// A blend space, by its name (the plugin: its path), read from these float parameters
    /// (one for a line of clips, two for a plane); its clips are kept in phase.
    BlendSpace {
        /// The blend space's name.
        space: String,
        /// The parameters it reads.
        parameters: Vec<String>,
    },
    /// A machine of its own, reading its parent's parameters.
    Machine(Box<MachineDesc>),
}

/// Where a transition may start.
#[derive(Clone, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum From {
    /// From the state of this name.
    State(String),
    /// From whichever state is current (Unity's Any State). It never restarts the state it
    /// would leave, unless it has a trigger among its conditions (a trigger asks for it).
    Any,
}

/// A transition: from a state (or any), to a state, when its conditions hold.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct TransitionDesc {
    /// Where it may start.
    pub from: From,
    /// The state it goes to.
    pub to: String,
    /// What must all hold, on one step, for it to start.
    #[cfg_attr(feature = "serde", serde(default))]
    pub when: Vec<Condition>,
    /// The normalised time (loops of the state left: 0.5 is half way through its first
    /// loop) at which it may start. On a looping state, below 1: each loop, on the step that
    /// crosses it; otherwise once the state's normalised time has reached it.
    #[cfg_attr(feature = "serde", serde(default))]
    pub exit_time: Option<f32>,
    /// How long the blend from the state left to the state entered takes, seconds.
    #[cfg_attr(feature = "serde", serde(default))]
    pub duration: f32,
    /// The blend's shape over its duration.
    #[cfg_attr(feature = "serde", serde(default))]
    pub curve: Curve,
    /// Which transitions may interrupt it while it blends.
    #[cfg_attr(feature = "serde", serde(default))]
    pub interruption: Interruption,
    /// How it goes: a crossfade over its `duration`, an inertialization over it, or a cut.
    /// `None`: the machine's [`transition_mode`](MachineDesc::transition_mode).
    #[cfg_attr(feature = "serde", serde(default))]
    pub mode: Option<TransitionMode>,
}

/// How a switch from one motion to another goes: a transition's, a one-shot's blend in or
/// out, or [`PlayClip::transition_to`]'s in the plugin.
///
/// [`PlayClip::transition_to`]: https://docs.rs/bevy_quat_anim
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum TransitionMode {
    /// Both motions sampled and blended over the duration, the new one's weight rising
    /// along the transition's [`Curve`].
    #[default]
    Crossfade,
    /// The new motion alone at once (its weight 1 on the switch step), each joint's
    /// difference from where the old motion had it, and that difference's rate, decaying
    /// to zero over the duration along Bollo's quintic
    /// ([`Inertialization`](crate::pose::Inertialization)): only the new motion is sampled
    /// after the switch frame.
    Inertialize,
    /// The new motion alone at once, nothing carried over.
    Cut,
}

impl TransitionMode {
    /// Every mode, crossfade first.
    pub const ALL: [Self; 3] = [Self::Crossfade, Self::Inertialize, Self::Cut];

    /// The mode's name: `crossfade`, `inertialize` or `cut` (a command line's, a panel's).
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::Crossfade => "crossfade",
            Self::Inertialize => "inertialize",
            Self::Cut => "cut",
        }
    }

    /// Whether the new motion takes its full weight on the switch step (inertialization and
    /// cut): the weights jump, and the duration, if any, is the offsets' decay.
    #[must_use]
    pub fn switches_at_once(self) -> bool {
        self != Self::Crossfade
    }
}

/// A condition on the parameters.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Condition {
    /// A float parameter compared with a value.
    Float(String, Compare, f32),
    /// A bool parameter equal to a value.
    Bool(String, bool),
    /// A trigger parameter that has been set and not consumed: the transition that starts
    /// consumes it.
    Trigger(String),
}

/// How a float parameter is compared with a condition's value.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Compare {
    /// Strictly below.
    Less,
    /// Strictly above.
    Greater,
    /// At most.
    AtMost,
    /// At least.
    AtLeast,
}

impl Compare {
    /// Whether `value` compares so with `to` (false for NaN).
    #[must_use]
    pub fn holds(self, value: f32, to: f32) -> bool {
        match self {
            Self::Less => value < to,
            Self::Greater => value > to,
            Self::AtMost => value <= to,
            Self::AtLeast => value >= to,
        }
    }
}

/// A transition's blend weight w over its progress u in [0, 1].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Curve {
    /// w = u.
    Linear,
    /// w = 3u² − 2u³: starts and ends at rest.
    #[default]
    SmoothStep,
    /// w = u²: starts at rest.
    EaseIn,
    /// w = 1 − (1 − u)²: ends at rest.
    EaseOut,
}

impl Curve {
    /// The weight at progress `u` (clamped to [0, 1]).
    #[must_use]
    pub fn weight(self, u: f32) -> f32 {
        let u = if u.is_nan() { 1.0 } else { u.clamp(0.0, 1.0) };
        match self {
            Self::Linear => u,
            Self::SmoothStep => u * u * (3.0 - 2.0 * u),
            Self::EaseIn => u * u,
            Self::EaseOut => 1.0 - (1.0 - u) * (1.0 - u),
        }
    }

    /// The progress u at which the curve reaches `weight` (clamped to [0, 1]): its inverse,
    /// where a blend resumes from a weight it had.
    #[must_use]
    pub fn progress_at(self, weight: f32) -> f32 {
        let w = if weight.is_nan() {
            0.0
        } else {
            weight.clamp(0.0, 1.0)
        };
        match self {
            Self::Linear => w,
            Self::EaseIn => w.sqrt(),
            Self::EaseOut => 1.0 - (1.0 - w).sqrt(),
            Self::SmoothStep => {
                // Increasing on [0, 1]: bisection, to f32's precision in 24 halvings.
                let (mut low, mut high) = (0.0f32, 1.0f32);
                for _ in 0..24 {
                    let mid = 0.5 * (low + high);
                    if self.weight(mid) < w {
                        low = mid;
                    } else {
                        high = mid;
                    }
                }
                0.5 * (low + high)
            }
        }
    }

    /// The steepest dw/du anywhere: how far the weight can move in a step of du.
    #[must_use]
    pub fn max_slope(self) -> f32 {
        match self {
            Self::Linear => 1.0,
            Self::SmoothStep => 1.5,
            Self::EaseIn | Self::EaseOut => 2.0,
        }
    }
}

/// Which transitions may interrupt a transition while it blends. An interruption starts a
/// new blend from the mix playing at that moment (which keeps playing, fading out), so
/// nothing pops and no state freezes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Interruption {
    /// None: it runs to its end.
    None,
    /// Those of the state it goes to, and those from any state.
    #[default]
    NextState,
    /// Those of the state it leaves and of the state it goes to, and those from any state.
    Any,
}
