//! Morph-target weights (feature `morph`): the entity a clip's weights track names, found
//! under the skeleton's root, and its `MorphWeights` written.

use bevy::ecs::system::SystemParam;
use bevy::mesh::morph::MorphWeights;
use bevy::prelude::*;

/// The entities with morph weights, by name, and whether any arrived this frame.
#[derive(SystemParam)]
pub(crate) struct MorphTargets<'w, 's> {
    named: Query<'w, 's, (Entity, &'static Name, &'static MorphWeights)>,
    parents: Query<'w, 's, &'static ChildOf>,
    added: Query<'w, 's, (), Added<MorphWeights>>,
}

impl MorphTargets<'_, '_> {
    /// The entity called `name` with morph weights at or under `root`, and the weights it
    /// holds; or why there is none.
    pub(super) fn find(&self, root: Entity, name: &str) -> Result<(Entity, Vec<f32>), String> {
        self.named
            .iter()
            .find(|(entity, n, _)| {
                n.as_str() == name && super::under_root(&self.parents, root, *entity)
            })
            .map(|(entity, _, weights)| (entity, weights.weights().to_vec()))
            .ok_or_else(|| "no entity of that name with MorphWeights under the root".into())
    }

    /// Whether an entity got morph weights since the last frame: a target missing at its
    /// binding may be there now (a glTF scene spawns after its clips load).
    pub(super) fn arrived(&self) -> bool {
        !self.added.is_empty()
    }
}

/// Writes `values` into `entity`'s morph weights, as many as both hold; `false` where the
/// entity is gone or has none.
pub(super) fn write(
    weights: &mut Query<&mut MorphWeights>,
    entity: Entity,
    values: &[f32],
) -> bool {
    let Ok(mut morph) = weights.get_mut(entity) else {
        return false;
    };
    let held = morph.weights_mut();
    let n = held.len().min(values.len());
    held[..n].copy_from_slice(&values[..n]);
    true
}
