//! The Bind step: what each skeleton plays, bound to its joints once, into the slots of its
//! pose: clips by joint name ([`clips`]), joints' own tracks ([`joint_tracks`]). Only where
//! something that decides a binding changed; weights, speeds, times and pause never rebind.

mod clips;
mod joint_tracks;
mod stale;

use crate::schedule::QuatAnimSystems;
use bevy::prelude::*;

/// Adds the binding systems and what they keep between frames.
pub(crate) fn build(app: &mut App) {
    stale::build(app);
    app.init_resource::<joint_tracks::PackedTrackSets>()
        .add_systems(
            PostUpdate,
            // Disjoint skeletons (without and with a clip), one after the other since both read
            // the stale set, which the second empties; then the float tracks of the skeletons
            // the second bound.
            (
                joint_tracks::bind_joint_tracks,
                clips::bind_clips,
                crate::curves::bind_curves,
            )
                .chain()
                .in_set(QuatAnimSystems::Bind),
        );
}
