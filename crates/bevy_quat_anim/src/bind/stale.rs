//! Which skeletons must bind again for a reason their clocks cannot see: a joint's own track
//! inserted or removed, a joint renamed (a new `Joint` inserted), re-parented or orphaned
//! inside its skeleton (which changes its slot's parent, not the skeleton's joints).

use crate::clip::KeyframeTrack;
use crate::skeleton::{AnimatedBy, Joint};
use bevy::ecs::entity::EntityHashSet;
use bevy::prelude::*;

/// The clocks whose binding went stale since the Bind step last ran; it empties the set.
#[derive(Resource, Default)]
pub(crate) struct StaleBindings(pub(super) EntityHashSet);

impl StaleBindings {
    /// Marks the clock of `joint` (if it is a driven joint) for rebinding.
    fn mark(&mut self, joint: Entity, joints: &Query<&AnimatedBy>) {
        if let Ok(clock) = joints.get(joint) {
            self.0.insert(clock.0);
        }
    }

    /// Whether `clock` must bind again (asked of every skeleton every frame: most frames
    /// the set is empty, and nothing is hashed).
    pub(super) fn contains(&self, clock: Entity) -> bool {
        !self.0.is_empty() && self.0.contains(&clock)
    }
}

/// Adds the observers that mark stale bindings.
pub(super) fn build(app: &mut App) {
    app.init_resource::<StaleBindings>()
        .add_observer(on_track_inserted)
        .add_observer(on_track_removed)
        .add_observer(on_joint_moved)
        .add_observer(on_joint_unparented);
}

/// A joint's track was inserted or replaced (`KeyframeTrack` is immutable, so this sees
/// every change).
fn on_track_inserted(
    event: On<Insert, KeyframeTrack>,
    joints: Query<&AnimatedBy>,
    mut stale: ResMut<StaleBindings>,
) {
    stale.mark(event.entity, &joints);
}

/// A joint's track is being removed (or the joint despawned).
fn on_track_removed(
    event: On<Remove, KeyframeTrack>,
    joints: Query<&AnimatedBy>,
    mut stale: ResMut<StaleBindings>,
) {
    stale.mark(event.entity, &joints);
}

/// A joint was renamed (`Joint` is immutable: a new one was inserted) or re-parented. A
/// joint new to its skeleton is not driven yet; its skeleton rebinds when it joins.
fn on_joint_moved(
    event: On<Insert, (Joint, ChildOf)>,
    joints: Query<&AnimatedBy>,
    mut stale: ResMut<StaleBindings>,
) {
    stale.mark(event.entity, &joints);
}

/// A joint leaves its parent (re-parented or orphaned).
fn on_joint_unparented(
    event: On<Discard, ChildOf>,
    joints: Query<&AnimatedBy>,
    mut stale: ResMut<StaleBindings>,
) {
    stale.mark(event.entity, &joints);
}
