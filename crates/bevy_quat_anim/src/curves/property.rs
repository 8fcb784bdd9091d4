//! Property tracks in play: the entity and field each names, found when the clips bind, and
//! the blended values written through reflection after the Sample step has blended them.

use super::{CurveBinding, PlayingCurves, Rebound, Written, under_root};
use crate::clip::{PropertyKind, PropertyPath, resolve_property};
use bevy::ecs::system::SystemParam;
use bevy::prelude::*;
use std::any::TypeId;
use std::collections::HashSet;
use std::sync::Arc;

/// A property bound: the component's type, the field's path in it and its kind.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct BoundProperty {
    component: TypeId,
    pub(super) kind: PropertyKind,
    field: String,
}

/// What binding a property reads: the named entities, their parents and the app's types.
#[derive(SystemParam)]
pub(crate) struct PropertyTargets<'w, 's> {
    named: Query<'w, 's, (Entity, &'static Name)>,
    parents: Query<'w, 's, &'static ChildOf>,
    types: Res<'w, AppTypeRegistry>,
    added: Query<'w, 's, (), Added<Name>>,
}

impl PropertyTargets<'_, '_> {
    /// Whether an entity got a name since the last frame: a property's entity missing at
    /// its binding may be there now.
    pub(super) fn arrived(&self) -> bool {
        !self.added.is_empty()
    }

    /// The entity `path` names under `root` and the field it animates there; or why not.
    pub(super) fn find(
        &self,
        root: Entity,
        path: &PropertyPath,
        width: usize,
    ) -> Result<(Entity, Arc<BoundProperty>), String> {
        let resolved = resolve_property(&self.types.read(), &path.component, &path.field)?;
        if resolved.kind.width() != width {
            return Err(format!(
                "{}.{} takes {} floats a key ({:?}); the track has {width}",
                path.component,
                path.field,
                resolved.kind.width(),
                resolved.kind
            ));
        }
        let entity = self
            .named
            .iter()
            .find(|(e, n)| n.as_str() == path.entity && under_root(&self.parents, root, *e))
            .map(|(e, _)| e)
            .ok_or_else(|| format!("no entity called {:?} under the root", path.entity))?;
        Ok((
            entity,
            Arc::new(BoundProperty {
                component: resolved.component,
                kind: resolved.kind,
                field: path.field.clone(),
            }),
        ))
    }
}

/// One property's write this frame.
struct Write {
    root: Entity,
    entity: Entity,
    property: Arc<BoundProperty>,
    /// Where its floats start among the skeleton's.
    start: usize,
    values: [f32; 4],
    /// Whether its default is yet to be read.
    unread: bool,
}

/// The writes of a frame, kept between frames so none allocates, and the warnings given.
#[derive(Resource, Default)]
pub(crate) struct Writes {
    writes: Vec<Write>,
    warned: HashSet<String>,
}

/// Writes every bound property's blended value into its entity's component, through
/// reflection: a command the Sample step queues while any property is bound, so it runs on
/// the world at the schedule's next sync point, in the same frame (an exclusive system in
/// the schedule would hold up every frame of a crowd that has none). A property's default
/// (what a layer fading out slides to) is what its field held when first written: read here,
/// so a frame blended before it was read and below the threshold (its value not a number)
/// writes nothing. A field or component that is gone is warned about once.
pub(crate) fn write_properties(world: &mut World) {
    world.resource_scope(|world, mut buffer: Mut<Writes>| write_with(world, &mut buffer));
}

/// [`write_properties`] with its buffers.
fn write_with(world: &mut World, buffer: &mut Writes) {
    let Writes { writes, warned } = buffer;
    writes.clear();
    world.resource_scope(|world, playing: Mut<PlayingCurves>| {
        for &root in &playing.0 {
            let Some(binding) = world.get::<CurveBinding>(root) else {
                continue;
            };
            for output in &binding.outputs {
                let Some(Written::Property(entity, property)) = &output.written else {
                    continue;
                };
                let mut values = [0.0; 4];
                let n = output.width.min(4);
                values[..n].copy_from_slice(&binding.blended[output.start..output.start + n]);
                writes.push(Write {
                    root,
                    entity: *entity,
                    property: property.clone(),
                    start: output.start,
                    values,
                    unread: binding.defaults[output.start].is_nan(),
                });
            }
        }
    });
    let mut lost = Vec::new();
    for write in writes.iter() {
        let BoundProperty {
            component,
            kind,
            field,
        } = &*write.property;
        let failed = |why: String| format!("property {field:?} of {}: {why}", write.entity);
        if write.unread {
            let mut held = [0.0; 4];
            let read = world
                .get_reflect(write.entity, *component)
                .map_err(|e| e.to_string())
                .and_then(|c| c.reflect_path(field.as_str()).map_err(|e| e.to_string()))
                .map(|value| kind.read(value, &mut held));
            match read {
                Ok(true) => {
                    if let Some(mut binding) = world.get_mut::<CurveBinding>(write.root) {
                        let n = kind.width();
                        binding.defaults[write.start..write.start + n].copy_from_slice(&held[..n]);
                    }
                }
                Ok(false) | Err(_) => {
                    let why = read.err().unwrap_or_else(|| "not readable".into());
                    if warned.insert(failed(why.clone())) {
                        warn!("bevy_quat_anim: {}", failed(why));
                    }
                    if world.get_entity(write.entity).is_err() {
                        lost.push(write.root);
                    }
                    continue;
                }
            }
        }
        if write.values.iter().any(|v| v.is_nan()) {
            continue;
        }
        let written = world
            .get_reflect_mut(write.entity, *component)
            .map_err(|e| e.to_string())
            .and_then(|mut c| {
                let value = c
                    .reflect_path_mut(field.as_str())
                    .map_err(|e| e.to_string())?;
                kind.write(&write.values, value)
                    .then_some(())
                    .ok_or_else(|| "not of its type".to_owned())
            });
        if let Err(why) = written {
            if warned.insert(failed(why.clone())) {
                warn!("bevy_quat_anim: {}", failed(why));
            }
            if world.get_entity(write.entity).is_err() {
                lost.push(write.root);
            }
        }
    }
    if !lost.is_empty() {
        world.resource_mut::<Rebound>().0.extend(lost);
    }
}
