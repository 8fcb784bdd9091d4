//! The Bind step: what each skeleton plays, bound to its joints once, into the slots of its
//! pose: clips by joint name ([`clips`]), joints' own tracks ([`joint_tracks`]). Only where
//! something that decides a binding changed; weights, speeds, times and pause never rebind.

mod clips;
mod joint_tracks;
mod stale;

pub(crate) use clips::bind_clips;

/// The skeleton roots whose clips were bound this frame (or that asked to be bound again):
/// what binds the float tracks ([`crate::curves`]) reads, so a frame without a rebinding
/// touches no skeleton for them.
#[derive(Resource, Default)]
pub(crate) struct Rebound(pub(crate) Vec<Entity>);

use crate::schedule::QuatAnimSystems;
use bevy::prelude::*;

/// Adds the binding systems and what they keep between frames.
pub(crate) fn build(app: &mut App) {
    stale::build(app);
    app.init_resource::<joint_tracks::PackedTrackSets>()
        .init_resource::<Rebound>()
        .add_systems(
            PostUpdate,
            // Disjoint skeletons (without and with a clip), one after the other since both read
            // the stale set, which the second empties.
            (joint_tracks::bind_joint_tracks, clips::bind_clips)
                .chain()
                .in_set(QuatAnimSystems::Bind),
        );
}
