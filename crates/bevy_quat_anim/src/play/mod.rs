//! What users ask for: [`PlayClip`] (a clip, layers over it, masks, crossfades),
//! [`PlayBlendSpace`] and [`PlayStateMachine`]; and what the plugin keeps beside it for them to read: [`ClipBlend`]
//! (the crossfade in progress, what bound) and [`RootMotionDelta`] (the frame's move).
//! Drivers ([`blend_space`], [`state_machine`]) run first in the AdvanceTime step, before the clocks advance.

pub mod blend_space;
mod crossfade;
mod play_clip;
mod root_motion;
pub mod state_machine;

pub use blend_space::{BlendSpace, BlendSpaceLoader, PlayBlendSpace};
pub use crossfade::ClipBlend;
pub(crate) use crossfade::Fade;
pub use play_clip::{
    BlendMode, ClipLayer, LayerMask, MAX_LAYERS, MaskEntry, PlayClip, weights_from_shares,
};
/// How a switch goes: [`PlayClip::transition_to`]'s, a state machine's transitions', a
/// [`OneShot`]'s blend in and out (quat-anim's type, one for all three).
pub use quat_anim::state_machine::TransitionMode;
pub use root_motion::RootMotionDelta;
pub use state_machine::{
    AnimationStateMachine, MachineLayer, OneShot, OneShotEnded, PlayStateMachine, StateEntered,
    StateExited, StateMachineLoader, TransitionStarted,
};

use crate::schedule::Drivers;
use bevy::prelude::*;

/// Registers what users play with, the blend-space asset and its loader, and the drivers.
pub(crate) fn build(app: &mut App) {
    app.init_asset::<BlendSpace>()
        .init_asset_loader::<BlendSpaceLoader>()
        .init_asset::<AnimationStateMachine>()
        .init_asset_loader::<StateMachineLoader>()
        .register_required_components::<PlayClip, ClipBlend>()
        .register_required_components::<PlayClip, RootMotionDelta>()
        .register_type::<PlayClip>()
        .register_type::<ClipBlend>()
        .register_type::<RootMotionDelta>()
        .add_systems(
            PostUpdate,
            (
                blend_space::drive_blend_spaces,
                state_machine::drive_state_machines,
            )
                .chain()
                .in_set(Drivers),
        );
}
