//! Marker events: a clip's named times, reported as the playhead crosses them.

use crate::{AnimationClock, KeyframeClip};
use bevy::prelude::*;

/// Triggered on a skeleton's root each time its clock crosses a marker of the clip it plays:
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
}

/// Triggers [`MarkerCrossed`] on `root` for every marker of `clip` its clock's last advance
/// crossed.
pub(crate) fn trigger_markers(
    root: Entity,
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
        });
    }
}
