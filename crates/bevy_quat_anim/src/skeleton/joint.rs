//! A bone of a skeleton.

use super::rest::{JointRest, capture_rest};
use bevy::prelude::*;

/// A bone of a skeleton. The hierarchy is Bevy's own (`ChildOf`/`Children`); the name is what
/// a [`KeyframeClip`](crate::KeyframeClip) binds its tracks by. Immutable: to rename a joint,
/// insert a new `Joint`, which rebinds its skeleton (bindings resolve names once).
#[derive(Component, Clone, Debug, PartialEq, Eq, Hash, Reflect)]
#[reflect(Component, Debug, Clone)]
// Its pose slot is required by the pose step (`pose::build`), which this file does not know.
#[require(Transform, JointRest)]
#[component(immutable, on_add = capture_rest)]
pub struct Joint {
    /// The joint's name, unique within its skeleton.
    pub name: String,
}

impl Joint {
    /// A joint called `name`.
    #[must_use]
    pub fn new(name: impl Into<String>) -> Self {
        Self { name: name.into() }
    }
}
