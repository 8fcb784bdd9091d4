//! Marker events: a clip's named times, triggered as a clock's sweep crosses them, on the
//! root or the joint they name, with their payloads and the event types they are built into.

use crate::clip::{KeyframeClip, MarkerCrossed, MarkerEvents};
use crate::skeleton::{AnimatedJoints, AnimationClock, Joint};
use bevy::ecs::system::SystemParam;
use bevy::prelude::*;
use std::collections::HashSet;

/// What firing markers reads: the registered event types, each skeleton's joints (for a
/// marker on a joint), and the warnings given (each once).
#[derive(SystemParam)]
pub(crate) struct MarkerFiring<'w, 's> {
    events: Res<'w, MarkerEvents>,
    skeletons: Query<'w, 's, &'static AnimatedJoints>,
    joints: Query<'w, 's, &'static Joint>,
    warned: Local<'s, HashSet<String>>,
}

impl MarkerFiring<'_, '_> {
    /// The entity of `root`'s joint called `name`, if it has one.
    fn joint(&self, root: Entity, name: &str) -> Option<Entity> {
        let joints = self.skeletons.get(root).ok()?;
        joints
            .collection()
            .iter()
            .copied()
            .find(|&e| self.joints.get(e).is_ok_and(|j| j.name == name))
    }

    fn warn_once(&mut self, message: String) {
        if self.warned.insert(message.clone()) {
            warn!("{message}");
        }
    }

    /// Triggers [`MarkerCrossed`] for every marker of `clip` (the base's, or layer `layer`'s)
    /// that `clock`'s last advance crossed, on `root` or the joint it names, and the event
    /// type it names, if any, built from its payload.
    pub(crate) fn trigger(
        &mut self,
        root: Entity,
        layer: Option<usize>,
        clock: &AnimationClock,
        clip: &KeyframeClip,
        commands: &mut Commands,
    ) {
        let markers = clip.markers();
        let moved = clock.last_sweep().is_some() || clock.last_scrub().is_some();
        if !moved || markers.is_empty() {
            return;
        }
        for (index, time) in clock.crossed_markers(clip.marker_times()) {
            let marker = &markers[index];
            let entity = match marker.on.as_deref() {
                None => root,
                Some(joint) => self.joint(root, joint).unwrap_or_else(|| {
                    self.warn_once(format!(
                        "marker {:?} on {root}: no joint {joint:?}; it fires on the root",
                        marker.name
                    ));
                    root
                }),
            };
            commands.trigger(MarkerCrossed {
                entity,
                root,
                marker: marker.name.clone(),
                time,
                layer,
                payload: marker.payload.clone(),
            });
            if let Some(event) = marker.event.as_deref() {
                let payload = marker.payload.as_deref();
                if let Err(why) = self.events.fire(event, entity, payload, commands) {
                    self.warn_once(format!(
                        "marker {:?} on {root}: its event {event:?}: {why}",
                        marker.name
                    ));
                }
            }
        }
    }
}
