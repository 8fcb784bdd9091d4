//! Marker events: a clip's named times, reported as the playhead crosses them.

use bevy::prelude::*;

/// Triggered on a skeleton's root each time its clock crosses a marker of the clip it plays
/// (and each time a layer with weight crosses one of its clip's, naming the layer):
/// once per crossing, in order, also across a loop wrap, several times in one long frame,
/// and when playing backward; never while paused or when the time is set by hand.
///
/// Observe it on the root (`commands.entity(root).observe(|m: On<MarkerCrossed>| …)`) or
/// globally with `app.add_observer`. It is triggered through `Commands` in
/// [`QuatAnimSystems::AdvanceTime`](crate::QuatAnimSystems::AdvanceTime), so the observers
/// run at `PostUpdate`'s next sync point (at the latest when `PostUpdate` ends), in the same
/// frame.
#[derive(EntityEvent, Clone, Debug, PartialEq, Reflect)]
pub struct MarkerCrossed {
    /// The root whose clock crossed the marker.
    pub entity: Entity,
    /// The marker's name.
    pub marker: String,
    /// The marker's time in the clip.
    pub time: f32,
    /// The layer whose clip has the marker: `None` for the base clip, `Some(i)` for
    /// `PlayClip::layers[i]` (markers of layers fire while the layer has weight).
    pub layer: Option<usize>,
}
