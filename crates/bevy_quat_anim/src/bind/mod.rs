//! The Bind step: what each skeleton plays, bound to its joints once, into the slots of its
//! pose: clips by joint name ([`clips`]), joints' own tracks ([`joint_tracks`]). Only where
//! something that decides a binding changed; weights, speeds, times and pause never rebind.

mod clips;
mod joint_tracks;

use crate::schedule::QuatAnimSystems;
use bevy::prelude::*;

/// Adds the binding systems and what they keep between frames.
pub(crate) fn build(app: &mut App) {
    app.init_resource::<joint_tracks::ChangedTracks>()
        .init_resource::<joint_tracks::PackedTrackSets>()
        .add_observer(joint_tracks::on_track_inserted)
        .add_observer(joint_tracks::on_track_removed)
        .add_systems(
            PostUpdate,
            // Disjoint skeletons (with and without a clip): side by side.
            (clips::bind_clips, joint_tracks::bind_joint_tracks).in_set(QuatAnimSystems::Bind),
        );
}
