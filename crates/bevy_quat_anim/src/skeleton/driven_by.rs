//! Which clock drives each joint: the nearest ancestor with an [`AnimationClock`], kept as a
//! relationship so no system walks the hierarchy per frame.

use super::clock::AnimationClock;
use super::joint::Joint;
use bevy::ecs::system::SystemParam;
use bevy::prelude::*;

/// Which clock drives this joint: the nearest ancestor (or the joint itself) that has an
/// [`AnimationClock`]. Kept up to date by the plugin when joints are spawned or re-parented
/// and when clocks are added or removed, so no system walks the hierarchy per frame.
#[derive(Component, Clone, Copy, Debug, PartialEq, Eq, Reflect)]
#[reflect(Component, Debug, Clone)]
#[relationship(relationship_target = AnimatedJoints)]
pub struct AnimatedBy(pub Entity);

/// The joints a clock drives: the other side of [`AnimatedBy`], maintained by Bevy.
#[derive(Component, Clone, Debug, Default, PartialEq, Eq, Reflect)]
#[reflect(Component, Debug, Clone)]
#[relationship_target(relationship = AnimatedBy)]
pub struct AnimatedJoints(Vec<Entity>);

/// What re-pointing joints at their clocks reads, and the commands it writes.
#[derive(SystemParam)]
pub(crate) struct ClockResolver<'w, 's> {
    parents: Query<'w, 's, &'static ChildOf>,
    children: Query<'w, 's, &'static Children>,
    joints: Query<'w, 's, Option<&'static AnimatedBy>, With<Joint>>,
    clocks: Query<'w, 's, (), With<AnimationClock>>,
    commands: Commands<'w, 's>,
}

impl ClockResolver<'_, '_> {
    /// The nearest entity, from `entity` up through its ancestors, that has a clock other
    /// than `except` (a clock being removed).
    fn nearest_clock(&self, entity: Entity, except: Option<Entity>) -> Option<Entity> {
        std::iter::once(entity)
            .chain(self.parents.iter_ancestors(entity))
            .find(|&e| Some(e) != except && self.clocks.contains(e))
    }

    /// Points `entity` (if a joint) and every joint below it at their nearest clock, leaving
    /// out `except`.
    fn resolve_subtree(&mut self, entity: Entity, except: Option<Entity>) {
        let subtree: Vec<Entity> = std::iter::once(entity)
            .chain(self.children.iter_descendants(entity))
            .collect();
        for e in subtree {
            let Ok(current) = self.joints.get(e) else {
                continue;
            };
            let wanted = self.nearest_clock(e, except);
            match (wanted, current.map(|a| a.0)) {
                (Some(clock), Some(now)) if clock == now => {}
                (Some(clock), _) => {
                    self.commands.entity(e).try_insert(AnimatedBy(clock));
                }
                (None, Some(_)) => {
                    self.commands.entity(e).try_remove::<AnimatedBy>();
                }
                (None, None) => {}
            }
        }
    }
}

/// A joint was spawned or re-parented: re-resolve it and the joints below it.
pub(crate) fn on_joint_or_parent_changed(
    event: On<Insert, (Joint, ChildOf)>,
    mut resolver: ClockResolver,
) {
    resolver.resolve_subtree(event.entity, None);
}

/// A clock was added: the joints below it may now be driven by it.
pub(crate) fn on_clock_added(event: On<Add, AnimationClock>, mut resolver: ClockResolver) {
    resolver.resolve_subtree(event.entity, None);
}

/// A clock is being removed (alone, or with its entity): the joints below it fall back to the
/// next clock up, if any. The clock is still present while this runs, so it is left out.
pub(crate) fn on_clock_removed(event: On<Remove, AnimationClock>, mut resolver: ClockResolver) {
    resolver.resolve_subtree(event.entity, Some(event.entity));
}
