//! Animation state machines: which motion plays, decided by data. A machine has typed
//! parameters (float, bool, trigger), states that each play a clip, a blend space or a
//! machine of their own, and transitions (from a state or from any, in priority order)
//! that start when their conditions hold and blend over a duration along a curve; a blend
//! under way can be interrupted, by its interruption rule, and then fades out as a whole
//! while the new one blends in, so quick back-and-forth changes never freeze or pop.
//!
//! The machine is a producer of clip weights and times, as a blend space is: the plugin
//! makes layers of what [`StateMachineInstance::step`] weighs, and nothing else changes in
//! sampling or blending. The split is ozz-animation's: a [`MachineDesc`] (as written, every
//! reference a name) is resolved once into a [`StateMachine`], immutable and shared; each
//! character runs a [`StateMachineInstance`] over its own [`Parameters`]. A one-shot, a clip
//! played once over whatever plays, blends by a [`OneShotEnvelope`].
//!
//! ```
//! use quat_anim::state_machine::*;
//! use std::sync::Arc;
//!
//! struct Clips;
//! impl Motions for Clips {
//!     fn clip(&self, name: &str) -> Option<ClipMotion> {
//!         let (clip, duration, looping) = match name {
//!             "idle" => (0, 2.0, true),
//!             "wave" => (1, 1.0, false),
//!             _ => return None,
//!         };
//!         Some(ClipMotion { clip, duration, looping })
//!     }
//!     fn blend_space(&self, _: &str, _: usize) -> Option<BlendSpaceMotion> {
//!         None
//!     }
//! }
//!
//! let desc = MachineDesc {
//!     parameters: vec![ParameterDesc { name: "wave".into(), kind: ParameterKind::Trigger }],
//!     entry: "idle".into(),
//!     states: vec![
//!         StateDesc { name: "idle".into(), motion: MotionDesc::Clip("idle".into()), speed: 1.0, looping: true },
//!         StateDesc { name: "wave".into(), motion: MotionDesc::Clip("wave".into()), speed: 1.0, looping: false },
//!     ],
//!     transition_mode: None,
//!     transitions: vec![
//!         TransitionDesc {
//!             from: From::State("idle".into()),
//!             to: "wave".into(),
//!             when: vec![Condition::Trigger("wave".into())],
//!             exit_time: None,
//!             duration: 0.25,
//!             curve: Curve::Linear,
//!             interruption: Interruption::None,
//!             mode: None,
//!         },
//!         TransitionDesc {
//!             from: From::State("wave".into()),
//!             to: "idle".into(),
//!             when: vec![],
//!             exit_time: Some(0.9),
//!             duration: 0.25,
//!             curve: Curve::Linear,
//!             interruption: Interruption::None,
//!             mode: None,
//!         },
//!     ],
//! };
//! let machine = Arc::new(StateMachine::new(&desc, &Clips)?);
//! let mut parameters = Parameters::new(&machine);
//! let mut actor = StateMachineInstance::new(machine.clone());
//! parameters.trigger(machine.parameter("wave").unwrap());
//! actor.step(0.125, &parameters);
//! // Half way into the blend: idle and wave half and half.
//! let clips = actor.step(0.125, &parameters);
//! assert_eq!(clips.len(), 2);
//! assert!(clips.iter().all(|c| (c.weight - 0.5).abs() < 1e-6));
//! # Ok::<(), StateMachineError>(())
//! ```

mod definition;
mod desc;
mod error;
mod instance;
mod one_shot;
mod parameters;

pub use crate::blend_space::Space;
pub use definition::{BlendSpaceMotion, ClipMotion, Motions, ParameterId, StateMachine};
pub use desc::{
    Compare, Condition, Curve, From, Interruption, MachineDesc, MotionDesc, ParameterDesc,
    ParameterKind, StateDesc, TransitionDesc, TransitionMode,
};
pub use error::StateMachineError;
pub use instance::{
    MAX_FADING, MachineEvent, StateMachineInstance, TransitionProgress, WeightedClip,
};
pub use one_shot::OneShotEnvelope;
pub use parameters::Parameters;

#[cfg(test)]
mod tests;
