//! A skeleton as the pose jobs read it, ozz-animation's runtime skeleton: joint names,
//! parents in parent-first order, and the rest pose. What importers make (a glTF file's
//! nodes, a skeleton description) and what retargeting matches.

use crate::math::Vec3;
use crate::pose::{Affine3, JointTransform, LocalPose, PoseError, local_to_model};

/// Joint names, parents (each before its children) and the rest pose, in a model space with
/// +Y up where the skeleton stands on the ground (y = 0) at rest. Index `i` of each is joint
/// `i`: the slot order every pose of this skeleton has.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Skeleton {
    /// Each joint's name, as its [`HumanoidMap`](crate::humanoid::HumanoidMap) and its clips
    /// call it.
    pub names: Vec<String>,
    /// Each joint's parent, `None` for a root (hung from the model space's origin).
    pub parents: Vec<Option<usize>>,
    /// Each joint's rest transform, local to its parent.
    pub rest: LocalPose,
}

impl Skeleton {
    /// A skeleton of joints given as (name, parent, rest offset from the parent), each
    /// unrotated at rest. A parent at or after its child makes the child a root.
    #[must_use]
    pub fn from_offsets<'a>(
        joints: impl IntoIterator<Item = (&'a str, Option<usize>, Vec3)>,
    ) -> Self {
        let mut skeleton = Self::default();
        let mut rest = Vec::new();
        for (i, (name, parent, offset)) in joints.into_iter().enumerate() {
            skeleton.names.push(name.to_owned());
            skeleton.parents.push(parent.filter(|&p| p < i));
            rest.push(JointTransform {
                translation: offset,
                ..JointTransform::IDENTITY
            });
        }
        skeleton.rest = LocalPose::from_joints(rest);
        skeleton
    }

    /// The number of joints.
    #[must_use]
    pub fn len(&self) -> usize {
        self.names.len()
    }

    /// Whether it has no joints.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }

    /// The index of the joint called `name`.
    #[must_use]
    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }

    /// The rest pose in model space ([`local_to_model`] of the rest).
    ///
    /// # Errors
    /// [`PoseError`] where the parents and the rest differ in length, or a parent comes
    /// after its child.
    pub fn rest_model(&self) -> Result<Vec<Affine3>, PoseError> {
        let mut model = vec![Affine3::IDENTITY; self.rest.len()];
        local_to_model(&self.rest, &self.parents, &Affine3::IDENTITY, &mut model)?;
        Ok(model)
    }
}
