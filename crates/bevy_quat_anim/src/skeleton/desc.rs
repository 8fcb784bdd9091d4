//! Skeleton descriptions: joint names, parents and rest offsets, in code or RON, that spawn
//! the joint hierarchy.

use super::spawn::spawn_joints;
use crate::clip::{ClipFormatError, RonAsset, RonLoader, error_at_name, parse_ron};
use bevy::ecs::system::EntityCommands;
use bevy::prelude::*;
use quat_anim::skeleton::Skeleton;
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

/// What is wrong with a [`SkeletonDesc`]: the first joint at fault, by index and name.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum SkeletonError {
    /// A second joint with a name already listed.
    #[error("joint {name:?} is listed twice")]
    DuplicateName {
        /// The second joint's index.
        index: usize,
        /// The name.
        name: String,
    },
    /// A joint whose parent is not listed before it (or at all).
    #[error("joint {name:?} names parent {parent:?}, which is not listed before it")]
    ParentNotBefore {
        /// The joint's index.
        index: usize,
        /// The joint's name.
        name: String,
        /// The parent it names.
        parent: String,
    },
}

impl SkeletonError {
    /// The index of the joint at fault.
    #[must_use]
    pub fn index(&self) -> usize {
        match self {
            Self::DuplicateName { index, .. } | Self::ParentNotBefore { index, .. } => *index,
        }
    }

    /// The name of the joint at fault.
    #[must_use]
    pub fn name(&self) -> &str {
        match self {
            Self::DuplicateName { name, .. } | Self::ParentNotBefore { name, .. } => name,
        }
    }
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
        let desc: Self = parse_ron(text, path)?;
        desc.validate()
            .map_err(|e| error_at_name(text, path, e.name(), e.to_string()))?;
        Ok(desc)
    }

    /// Checks names are unique and parents come first.
    ///
    /// # Errors
    /// The first [`SkeletonError`]: a name listed twice, or a parent not listed before its
    /// child.
    pub fn validate(&self) -> Result<(), SkeletonError> {
        for (index, joint) in self.joints.iter().enumerate() {
            let earlier = &self.joints[..index];
            if earlier.iter().any(|j| j.name == joint.name) {
                return Err(SkeletonError::DuplicateName {
                    index,
                    name: joint.name.clone(),
                });
            }
            if let Some(parent) = &joint.parent
                && !earlier.iter().any(|j| &j.name == parent)
            {
                return Err(SkeletonError::ParentNotBefore {
                    index,
                    name: joint.name.clone(),
                    parent: parent.clone(),
                });
            }
        }
        Ok(())
    }

    /// The index of the joint called `name`.
    #[must_use]
    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// The skeleton as the pose jobs and retargeting read it: names, parent indices and the
    /// rest pose (each joint at its offset, unrotated). A parent not listed before its child
    /// (see [`validate`](Self::validate)) makes the child a root.
    #[must_use]
    pub fn rest_skeleton(&self) -> Skeleton {
        Skeleton::from_offsets(self.joints.iter().map(|j| {
            let parent = j.parent.as_ref().and_then(|p| self.index_of(p));
            let (x, y, z) = j.offset;
            (j.name.as_str(), parent, quat_anim::Vec3::new(x, y, z))
        }))
    }

    /// Spawns the joints (each a [`Joint`](crate::Joint) with its rest `Transform`) as children of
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
        let joints = self.joints.iter().map(|joint| {
            let above = joint.parent.as_ref().and_then(|p| self.index_of(p));
            let (x, y, z) = joint.offset;
            (joint.name.as_str(), above, Transform::from_xyz(x, y, z))
        });
        spawn_joints(commands, parent, joints, |i, entity| {
            per_joint(&self.joints[i], entity);
        })
    }
}

impl RonAsset for SkeletonDesc {
    const EXTENSIONS: &'static [&'static str] = &["skeleton.ron"];

    fn from_ron(text: &str, path: &str) -> Result<Self, ClipFormatError> {
        Self::from_ron_str(text, path)
    }
}

/// Loads [`SkeletonDesc`]s from `*.skeleton.ron` files.
pub type SkeletonDescLoader = RonLoader<SkeletonDesc>;

#[cfg(test)]
mod tests {
    use super::*;

    fn joint(name: &str, parent: Option<&str>) -> JointDesc {
        JointDesc {
            name: name.into(),
            parent: parent.map(Into::into),
            offset: (0.0, 1.0, 0.0),
        }
    }

    #[test]
    fn validation_names_the_joint_at_fault() {
        let twice = SkeletonDesc {
            joints: vec![
                joint("hip", None),
                joint("knee", Some("hip")),
                joint("hip", None),
            ],
        };
        let error = twice.validate().unwrap_err();
        assert_eq!(
            error,
            SkeletonError::DuplicateName {
                index: 2,
                name: "hip".into()
            }
        );
        assert_eq!((error.index(), error.name()), (2, "hip"));
        let orphan = SkeletonDesc {
            joints: vec![joint("knee", Some("hip")), joint("hip", None)],
        };
        let error = orphan.validate().unwrap_err();
        assert_eq!(
            error.to_string(),
            "joint \"knee\" names parent \"hip\", which is not listed before it"
        );
        assert_eq!(error.index(), 0);
        let fine = SkeletonDesc {
            joints: vec![joint("hip", None), joint("knee", Some("hip"))],
        };
        assert_eq!(fine.validate(), Ok(()));
    }
}
