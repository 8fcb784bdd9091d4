//! The one spawn of a skeleton's joints: from a description, from an imported or retargeted
//! skeleton, always through here.

use super::joint::Joint;
use bevy::ecs::system::EntityCommands;
use bevy::prelude::*;

/// Spawns `joints`, each (name, parent index, rest `Transform`) with every parent before its
/// children, as a [`Joint`] child of its parent's entity, or of `parent` for a root (or a
/// parent index that is not before it); calls `per_joint` with each joint's index and entity
/// to add more. Returns the entities in order.
pub(crate) fn spawn_joints<'a>(
    commands: &mut Commands,
    parent: Entity,
    joints: impl IntoIterator<Item = (&'a str, Option<usize>, Transform)>,
    mut per_joint: impl FnMut(usize, &mut EntityCommands),
) -> Vec<Entity> {
    let mut entities: Vec<Entity> = Vec::new();
    for (index, (name, above, rest)) in joints.into_iter().enumerate() {
        let above = above
            .and_then(|p| entities.get(p).copied())
            .unwrap_or(parent);
        let mut joint = commands.spawn((Joint::new(name), rest, ChildOf(above)));
        per_joint(index, &mut joint);
        entities.push(joint.id());
    }
    entities
}
