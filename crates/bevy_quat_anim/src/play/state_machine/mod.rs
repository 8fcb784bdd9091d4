//! State machines in the plugin: the [`AnimationStateMachine`] asset (`*.states.ron`) and
//! [`PlayStateMachine`], which runs machines on a skeleton (a base, and masked layers over
//! it) as producers of layer weights and times, like the blend space: each machine's clips
//! become the plugin's driven layers, and nothing else changes in sampling or blending.

mod asset;
mod drive;
mod play;

pub use asset::{AnimationStateMachine, StateMachineLoader};
pub(crate) use drive::drive_state_machines;
pub use drive::{OneShotEnded, StateEntered, StateExited, TransitionStarted};
pub use play::{MachineLayer, OneShot, PlayStateMachine};
