//! Marker events: a clip's named times, triggered as a clock's sweep crosses them.

use crate::clip::{KeyframeClip, MarkerCrossed};
use crate::skeleton::AnimationClock;
use bevy::prelude::*;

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
