//! Marker events: a clip's named times, reported as the playhead crosses them.

use crate::{AnimationClock, KeyframeClip};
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

/// Triggers [`MarkerCrossed`] on `root` for every marker of `clip` (the base's, or layer
/// `layer`'s) that `clock`'s last advance crossed.
pub(crate) fn trigger_markers(
    root: Entity,
    layer: Option<usize>,
    clock: &AnimationClock,
    clip: &KeyframeClip,
    commands: &mut Commands,
) {
    let markers = clip.markers();
    if clock.last_sweep().is_none() || markers.is_empty() {
        return;
    }
    for (index, time) in clock.crossed_markers(clip.marker_times()) {
        commands.trigger(MarkerCrossed {
            entity: root,
            marker: markers[index].name.clone(),
            time,
            layer,
        });
    }
}
