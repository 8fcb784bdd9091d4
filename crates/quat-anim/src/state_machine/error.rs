//! What can be wrong with a state machine's description.

/// Why a [`MachineDesc`](super::MachineDesc) could not be made a
/// [`StateMachine`](super::StateMachine): each names what is wrong (and, through
/// [`name`](Self::name), the name a file's reader can point at) and where in the machine.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum StateMachineError {
    /// A transition or the entry names a state the machine does not have.
    #[error("{at}: no state called {name:?}")]
    UnknownState {
        /// The name.
        name: String,
        /// Where: the machine and the transition, or `entry`.
        at: String,
    },
    /// A condition or a blend space names a parameter the machine does not have.
    #[error("{at}: no parameter called {name:?}")]
    UnknownParameter {
        /// The name.
        name: String,
        /// Where.
        at: String,
    },
    /// A condition reads a parameter as a type it is not.
    #[error("{at}: parameter {name:?} is a {is}, the condition needs a {needs}")]
    WrongType {
        /// The parameter.
        name: String,
        /// Its type.
        is: &'static str,
        /// The type the condition reads.
        needs: &'static str,
        /// Where.
        at: String,
    },
    /// A state plays a clip or a blend space nobody has.
    #[error("{at}: no {what} called {name:?}")]
    UnknownMotion {
        /// "clip" or "blend space".
        what: &'static str,
        /// The name.
        name: String,
        /// Where: the state.
        at: String,
    },
    /// Two states of a machine, or two parameters, share a name.
    #[error("{at}: two {what}s are called {name:?}")]
    Duplicate {
        /// "state" or "parameter".
        what: &'static str,
        /// The name.
        name: String,
        /// Where.
        at: String,
    },
    /// A machine without states, or a number out of range (a negative or non-finite
    /// duration, speed or exit time), or a transition that would start on every step (no
    /// condition and no exit time), or a blend space reading the wrong number of parameters.
    #[error("{at}: {why}")]
    Invalid {
        /// What is wrong.
        why: String,
        /// The name a reader can point at (a state's, a parameter's).
        name: String,
        /// Where.
        at: String,
    },
}

impl StateMachineError {
    /// The name the error is about: a reader of the file points at it.
    #[must_use]
    pub fn name(&self) -> &str {
        match self {
            Self::UnknownState { name, .. }
            | Self::UnknownParameter { name, .. }
            | Self::WrongType { name, .. }
            | Self::UnknownMotion { name, .. }
            | Self::Duplicate { name, .. }
            | Self::Invalid { name, .. } => name,
        }
    }
}
