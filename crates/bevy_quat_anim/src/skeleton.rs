//! Skeleton descriptions: joint names, parents and rest offsets, in code or RON, that spawn
//! the joint hierarchy.

use crate::clip_format::{error_at_name, ron_error, ron_options};
use crate::{ClipFormatError, Joint};
use bevy::ecs::system::EntityCommands;
use bevy::prelude::*;
use serde::{Deserialize, Serialize};

/// One joint of a [`SkeletonDesc`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Reflect)]
#[serde(deny_unknown_fields)]
pub struct JointDesc {
    /// The joint's name, unique in the skeleton; clips bind by it.
    pub name: String,
    /// The parent joint's name; `None` for a root. A parent is listed before its children.
    #[serde(default)]
    pub parent: Option<String>,
    /// The rest offset from the parent's origin, in the parent's frame (metres).
    pub offset: (f32, f32, f32),
}

/// A skeleton as data: joints in parent-before-child order. Spawns the hierarchy with
/// [`spawn`](Self::spawn); load it from a `*.skeleton.ron` file:
///
/// ```ron
/// (joints: [
///     (name: "pelvis", offset: (0.0, 0.95, 0.0)),
///     (name: "spine", parent: "pelvis", offset: (0.0, 0.12, 0.0)),
/// ])
/// ```
#[derive(Asset, Reflect, Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[reflect(Debug, Clone, Default)]
#[serde(deny_unknown_fields)]
pub struct SkeletonDesc {
    /// The joints, every parent before its children.
    pub joints: Vec<JointDesc>,
}

impl SkeletonDesc {
    /// Reads and checks a skeleton from RON; `path` only names the file in errors.
    ///
    /// # Errors
    /// [`ClipFormatError`] with line and column for malformed RON, and for a joint that
    /// repeats a name or names a parent not listed before it.
    pub fn from_ron_str(text: &str, path: &str) -> Result<Self, ClipFormatError> {
        let desc: Self = ron_options()
            .from_str(text)
            .map_err(|e| ron_error(path, e))?;
        desc.validate().map_err(|(index, message)| {
            error_at_name(text, path, &desc.joints[index].name, message)
        })?;
        Ok(desc)
    }

    /// Checks names are unique and parents come first; on failure, the joint index and why.
    pub fn validate(&self) -> Result<(), (usize, String)> {
        for (i, joint) in self.joints.iter().enumerate() {
            let earlier = &self.joints[..i];
            if earlier.iter().any(|j| j.name == joint.name) {
                return Err((i, format!("joint {:?} is listed twice", joint.name)));
            }
            if let Some(parent) = &joint.parent
                && !earlier.iter().any(|j| &j.name == parent)
            {
                return Err((
                    i,
                    format!(
                        "joint {:?} names parent {parent:?}, which is not listed before it",
                        joint.name
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The index of the joint called `name`.
    #[must_use]
    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// Spawns the joints (each a [`Joint`] with its rest `Transform`) as children of
    /// `parent` (roots) and of each other, returning the entities in the order of `joints`.
    pub fn spawn(&self, commands: &mut Commands, parent: Entity) -> Vec<Entity> {
        self.spawn_with(commands, parent, |_, _| {})
    }

    /// [`spawn`](Self::spawn), calling `per_joint` on each joint's entity to add more (a mesh
    /// per bone, a marker component).
    pub fn spawn_with(
        &self,
        commands: &mut Commands,
        parent: Entity,
        mut per_joint: impl FnMut(&JointDesc, &mut EntityCommands),
    ) -> Vec<Entity> {
        let mut entities: Vec<Entity> = Vec::with_capacity(self.joints.len());
        for joint in &self.joints {
            let parent_entity = joint
                .parent
                .as_ref()
                .and_then(|p| self.index_of(p))
                .filter(|&i| i < entities.len())
                .map_or(parent, |i| entities[i]);
            let (x, y, z) = joint.offset;
            let mut e = commands.spawn((
                Joint::new(joint.name.clone()),
                Transform::from_xyz(x, y, z),
                ChildOf(parent_entity),
            ));
            per_joint(joint, &mut e);
            entities.push(e.id());
        }
        entities
    }
}
