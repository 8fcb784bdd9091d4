//! Skeletons compute their own `GlobalTransform`s, in one flat pass over each skeleton's
//! entities in parent-before-child order, instead of Bevy's general propagation walking
//! them node by node.
//!
//! # The mechanism, and why it is sound
//!
//! Bevy 0.19's propagation (`propagate_parent_transforms`) descends from each root through
//! `Children`, but visits only the children that match its node query, which requires the
//! `TransformTreeChanged` marker (a component `Transform` requires, so every entity with a
//! `Transform` starts with one). An entity without it is never visited, and neither is
//! anything below it; `mark_dirty_trees` stops its upward walk at it too. So the plugin
//! removes the marker from each skeleton's entities (its joints and everything under them:
//! a sword in a hand, a body's capsules, a skinned mesh's own entity) and from then on is the
//! only writer of their `GlobalTransform`s:
//!
//! - the pass is the `WriteTransforms` step for these skeletons: per skeleton, in one walk
//!   of its list, each bound joint's `Transform` is written from the pose (as for any other
//!   skeleton) and each entity's `GlobalTransform` is its parent's times its `Transform`,
//!   exactly the product Bevy's propagation forms, in the same order. What the skeleton
//!   hangs from (its clock's entity, a glTF scene's nodes) gets the `GlobalTransform` Bevy
//!   will give it this frame: the product of the `Transform`s from its root down, read
//!   then. So from `WriteTransforms` on, the joints' `GlobalTransform`s are this frame's, and
//!   everything after (`TransformSystems::Propagate`, visibility, rendering's extraction,
//!   gizmos) sees them as usual. (An ancestor moved by a system between `WriteTransforms`
//!   and `TransformSystems::Propagate` would reach the skeleton a frame late: move roots in
//!   `Update`, or before `QuatAnimSystems`.)
//! - a skeleton without [`EditsPose`](crate::EditsPose) is sampled in this pass, right
//!   before its walk, instead of in the `Sample` step: the walk then reads a pose that is
//!   still in the cache (at 10 000 Foxes the poses no longer fit it, and reading them back
//!   was a third of the walk). A skeleton nested under another's joint is sampled in the
//!   `Sample` step, since the outer walk reads its pose;
//! - these joints' `Transform`s are written without change detection: `Changed<Transform>`
//!   is what Bevy's propagation reads to walk up from each changed entity, a cost per joint
//!   (see BENCHMARKS.md) that would compute nothing. Read the pose from the
//!   `Transform`, the [`SkeletonPose`](crate::SkeletonPose) or the `GlobalTransform` (whose changes are tracked);
//! - the list is rebuilt when the hierarchy under a skeleton changes (an entity re-parented
//!   into, out of or inside it, spawned under it or despawned, a joint joining or leaving),
//!   and an entity that leaves gets its marker back (and, the frame it leaves, its
//!   `GlobalTransform` from this pass, since the marker comes back with the frame's commands
//!   and Bevy's propagation may run before them);
//! - an entity of a skeleton given a new `Transform` (which brings the marker back) loses
//!   the marker again, so Bevy never computes it twice.
//!
//! A skeleton under another skeleton's joint (a clock on a prop held in a hand) is computed
//! by the outer one's pass, as any other entity under that joint. The pass runs only where
//! `TransformPlugin` is (where Bevy propagates at all), and not where the app holds
//! [`SkeletonPropagation::Bevy`] from its first update on (then Bevy propagates everything,
//! as without this module).

pub use crate::pose::SkeletonComputed;
pub use crate::schedule::SkeletonPropagation;

use crate::pose::{PassSampling, PoseSlot, Sampling, sample_pending};
use crate::schedule::{OnMainThread, PassRuns, QuatAnimSystems};
use crate::skeleton::{AnimatedBy, AnimatedJoints, AnimationClock, Joint};
use bevy::ecs::entity::{EntityHashMap, EntityHashSet};
use bevy::ecs::system::SystemParam;
use bevy::prelude::*;
use bevy::transform::components::TransformTreeChanged;

/// Adds the pass and the observers that keep its lists (the plugin's `build`).
pub(crate) fn build(app: &mut App) {
    app.register_type::<SkeletonComputed>()
        .add_observer(on_clock_added_globals)
        .add_observer(on_clock_removed_globals)
        .add_observer(on_parent_inserted)
        .add_observer(on_parent_replaced)
        .add_observer(on_marker_added)
        .add_systems(
            PostUpdate,
            write_skeletons
                .in_set(QuatAnimSystems::WriteTransforms)
                .run_if(|pass: PassRuns| pass.runs()),
        );
}

/// An entry of a skeleton's list without a parent in the list: a top, whose parent (if it
/// has one) is outside the list (the clock's entity, a scene node), its `GlobalTransform`
/// Bevy's to compute.
const TOP: u32 = u32::MAX;

/// A skeleton's entities in parent-before-child order, each with its parent's index in the
/// list (or [`TOP`]), on its clock's entity: what the pass walks. Twelve bytes an entity, so
/// the lists of a large crowd stay small beside the components they lead to. Rebuilt only
/// when `dirty`.
#[derive(Component, Clone, Debug)]
pub(crate) struct SkeletonGlobals {
    entries: Vec<(Entity, u32)>,
    dirty: bool,
    /// Whether the skeleton hangs below another's joint (its list is then empty), as of the
    /// last rebuild.
    nested: bool,
}

impl Default for SkeletonGlobals {
    fn default() -> Self {
        Self {
            entries: Vec::new(),
            dirty: true,
            nested: false,
        }
    }
}

/// A clock was added: its entity gets the list the pass keeps.
pub(crate) fn on_clock_added_globals(event: On<Add, AnimationClock>, mut commands: Commands) {
    commands
        .entity(event.entity)
        .try_insert(SkeletonGlobals::default());
}

/// A clock is going: its entities go back to Bevy's propagation.
pub(crate) fn on_clock_removed_globals(
    event: On<Remove, AnimationClock>,
    globals: Query<&SkeletonGlobals>,
    marks: Query<&SkeletonComputed>,
    mut commands: Commands,
) {
    let Ok(list) = globals.get(event.entity) else {
        return;
    };
    for &(entity, _) in &list.entries {
        if marks.get(entity).is_ok_and(|m| m.0 == event.entity) {
            restore(&mut commands, entity);
        }
    }
    commands
        .entity(event.entity)
        .try_remove::<SkeletonGlobals>();
}

/// Hands `entity` back to Bevy's propagation.
fn restore(commands: &mut Commands, entity: Entity) {
    if let Ok(mut e) = commands.get_entity(entity) {
        e.try_remove::<SkeletonComputed>()
            .try_insert(TransformTreeChanged);
    }
}

/// The hierarchy changed at `entity` (a `ChildOf` inserted, replaced or removed, which a
/// despawn does too): the skeletons computing it or its parent rebuild their lists, and so
/// does `entity`'s own skeleton if it is a clock (it may have become nested, or stopped
/// being).
fn mark_dirty_at(
    entity: Entity,
    marks: &Query<&SkeletonComputed>,
    parents: &Query<&ChildOf>,
    globals: &mut Query<&mut SkeletonGlobals>,
) {
    if let Ok(mut own) = globals.get_mut(entity) {
        own.dirty = true;
    }
    let parent = parents.get(entity).ok().map(ChildOf::parent);
    for at in std::iter::once(entity).chain(parent) {
        if let Ok(mark) = marks.get(at)
            && let Ok(mut list) = globals.get_mut(mark.0)
        {
            list.dirty = true;
        }
    }
}

/// An entity joins a parent (spawned under it or re-parented): the skeleton computing the
/// new parent, and the one computing the entity, rebuild.
pub(crate) fn on_parent_inserted(
    event: On<Insert, ChildOf>,
    marks: Query<&SkeletonComputed>,
    parents: Query<&ChildOf>,
    mut globals: Query<&mut SkeletonGlobals>,
) {
    mark_dirty_at(event.entity, &marks, &parents, &mut globals);
}

/// An entity leaves its parent (re-parented, orphaned or despawned): the skeleton computing
/// the old parent, and the one computing the entity, rebuild.
pub(crate) fn on_parent_replaced(
    event: On<Discard, ChildOf>,
    marks: Query<&SkeletonComputed>,
    parents: Query<&ChildOf>,
    mut globals: Query<&mut SkeletonGlobals>,
) {
    mark_dirty_at(event.entity, &marks, &parents, &mut globals);
}

/// A skeleton's entity got the propagation marker back (a new `Transform` inserted brings
/// it): it is taken away again, so Bevy does not compute the entity as well.
pub(crate) fn on_marker_added(
    event: On<Add, TransformTreeChanged>,
    marks: Query<(), With<SkeletonComputed>>,
    mut commands: Commands,
) {
    if marks.contains(event.entity) {
        commands
            .entity(event.entity)
            .try_remove::<TransformTreeChanged>();
    }
}

/// What rebuilding the lists reads.
type Hierarchy<'w, 's> = (
    Query<'w, 's, &'static Children>,
    Query<'w, 's, &'static ChildOf>,
    Query<'w, 's, &'static AnimatedBy, With<Joint>>,
);

/// Whether `clock` hangs below a joint of another skeleton (whose list then holds it).
fn is_nested(clock: Entity, (_, parents, joints): &Hierarchy) -> bool {
    parents
        .iter_ancestors(clock)
        .any(|a| joints.get(a).is_ok_and(|by| by.0 != clock))
}

/// `clock`'s list: its joints and everything below them, each after its parent.
fn build_list(joints: &AnimatedJoints, (children, parents, _): &Hierarchy) -> Vec<(Entity, u32)> {
    let mut members = EntityHashSet::default();
    for joint in joints.iter() {
        members.insert(joint);
        members.extend(children.iter_descendants(joint));
    }
    let mut index: EntityHashMap<u32> = EntityHashMap::default();
    let mut entries = Vec::with_capacity(members.len());
    // Each top (an entity whose parent is outside), then its subtree depth first.
    let mut tops: Vec<Entity> = members
        .iter()
        .copied()
        .filter(|&e| {
            parents
                .get(e)
                .map_or(true, |p| !members.contains(&p.parent()))
        })
        .collect();
    tops.sort_unstable(); // a stable order from run to run
    for top in tops {
        let mut stack = vec![top];
        while let Some(entity) = stack.pop() {
            let parent = parents
                .get(entity)
                .ok()
                .and_then(|p| index.get(&p.parent()).copied())
                .unwrap_or(TOP);
            index.insert(entity, entries.len() as u32);
            entries.push((entity, parent));
            if let Ok(kids) = children.get(entity) {
                stack.extend(kids.iter().rev());
            }
        }
    }
    entries
}

/// What the pass reads and writes of each entity: its pose slot (a bound joint takes its
/// local transform from its skeleton's pose), its `Transform` and its `GlobalTransform`.
type Node = (
    Option<&'static PoseSlot>,
    &'static mut Transform,
    &'static mut GlobalTransform,
);

/// `entity`'s `GlobalTransform` as Bevy's propagation will compute it this frame: the
/// product of the `Transform`s from its root down, read now.
fn world_transform(
    entity: Entity,
    parents: &Query<&ChildOf>,
    nodes: &Query<Node>,
    chain: &mut Vec<Entity>,
) -> GlobalTransform {
    chain.clear();
    chain.push(entity);
    chain.extend(parents.iter_ancestors(entity));
    chain
        .iter()
        .rev()
        .fold(GlobalTransform::IDENTITY, |above, &e| {
            nodes
                .get(e)
                .map_or(above, |(_, local, _)| above.mul_transform(*local))
        })
}

/// What the pass reads and writes on a skeleton's clock: its joints, its list, its sampling.
type Listed = (
    Entity,
    Ref<'static, AnimatedJoints>,
    &'static mut SkeletonGlobals,
    &'static mut PassSampling,
);

/// The same on a clock whose joints all left.
type Orphaned = (
    Entity,
    &'static mut SkeletonGlobals,
    &'static mut PassSampling,
);

/// What the pass reads and writes: each skeleton's list, the hierarchy and the marks, the
/// poses, every entity's transforms, and what it keeps between frames so their allocations
/// are kept.
#[derive(SystemParam)]
pub(crate) struct SkeletonPass<'w, 's> {
    commands: Commands<'w, 's>,
    skeletons: Query<'w, 's, Listed>,
    orphans: Query<'w, 's, Orphaned, Without<AnimatedJoints>>,
    hierarchy: Hierarchy<'w, 's>,
    marks: Query<'w, 's, &'static SkeletonComputed>,
    poses: Query<'w, 's, Sampling>,
    nodes: Query<'w, 's, Node>,
    /// This frame's leavers: entities handed back to Bevy, whose `GlobalTransform` this pass
    /// still computes once.
    leavers: Local<'s, Vec<Entity>>,
    /// An entity and its ancestors, for [`world_transform`].
    chain: Local<'s, Vec<Entity>>,
    /// One skeleton's `GlobalTransform`s in list order while it is walked: a child reads its
    /// parent's here, from the cache.
    computed: Local<'s, Vec<GlobalTransform>>,
}

/// The pass: the lists that must be rebuilt are, then each skeleton is sampled if the Sample
/// step left that here (see [`EditsPose`](crate::EditsPose)) and walked once over its list,
/// writing each bound joint's `Transform` from the pose and every entity's `GlobalTransform`
/// (its parent's times its `Transform`); then the entities that left a list this frame get
/// theirs.
pub(crate) fn write_skeletons(_: OnMainThread, mut pass: SkeletonPass) {
    pass.empty_orphans();
    let joining = pass.rebuild_lists();
    pass.walk_skeletons();
    pass.compute_leavers(&joining);
}

impl SkeletonPass<'_, '_> {
    /// A clock whose joints all left keeps an empty list; its entities leave.
    // Out of line, so the walk keeps the inlining budget (see `walk_skeletons`).
    #[inline(never)]
    fn empty_orphans(&mut self) {
        for (clock, mut list, mut deferral) in &mut self.orphans {
            sample_pending(clock, &mut deferral, &mut self.poses);
            if !list.entries.is_empty() {
                self.leavers
                    .extend(list.entries.iter().map(|&(entity, _)| entity));
                list.entries.clear();
            }
        }
    }

    /// Rebuilds the lists that must be: every leaver handed back first, then every member
    /// marked, so an entity that moves from one skeleton to another ends up marked by the new
    /// one. The entities that joined a list this frame.
    // Out of line, so the walk keeps the inlining budget (see `walk_skeletons`).
    #[inline(never)]
    fn rebuild_lists(&mut self) -> EntityHashSet {
        let mut joined: Vec<(Entity, Entity)> = Vec::new();
        for (clock, joints, mut list, mut deferral) in &mut self.skeletons {
            if !(list.dirty || joints.is_changed()) {
                continue;
            }
            list.dirty = false;
            list.nested = is_nested(clock, &self.hierarchy);
            // The pass samples the skeletons it walks; the outer walk reads a nested one's
            // pose.
            deferral.set_walked(!list.nested);
            if list.nested {
                // Found nested only now: the outer skeleton's walk reads this pose.
                sample_pending(clock, &mut deferral, &mut self.poses);
            }
            let entries = if list.nested {
                Vec::new()
            } else {
                build_list(&joints, &self.hierarchy)
            };
            let now: EntityHashSet = entries.iter().map(|&(e, _)| e).collect();
            for &(entity, _) in &list.entries {
                if !now.contains(&entity) {
                    self.leavers.push(entity);
                }
            }
            for &(entity, _) in &entries {
                if !self.marks.get(entity).is_ok_and(|m| m.0 == clock) {
                    joined.push((entity, clock));
                }
            }
            list.entries = entries;
        }
        let joining: EntityHashSet = joined.iter().map(|&(e, _)| e).collect();
        for &entity in self.leavers.iter() {
            if !joining.contains(&entity) && self.marks.contains(entity) {
                restore(&mut self.commands, entity);
            }
        }
        for (entity, clock) in joined {
            if let Ok(mut e) = self.commands.get_entity(entity) {
                e.try_remove::<TransformTreeChanged>()
                    .try_insert(SkeletonComputed(clock));
            }
        }
        joining
    }

    /// Each skeleton sampled (if left to the pass) and walked once over its list.
    // Inlined into the system, as the walk was before it was a step of its own: its speed
    // rests on Bevy's entity lookups being inlined into it (BENCHMARKS.md, cachegrind).
    #[inline(always)]
    fn walk_skeletons(&mut self) {
        let Self {
            skeletons,
            hierarchy: (_, parents, _),
            poses,
            nodes,
            chain,
            computed,
            ..
        } = self;
        for (clock, _, mut list, mut deferral) in skeletons {
            let list = &mut *list;
            computed.clear();
            computed.resize(list.entries.len(), GlobalTransform::IDENTITY);
            // Sampled here, the pose is still in the cache when the walk reads it back.
            sample_pending(clock, &mut deferral, poses);
            let pose_of = |skeleton| poses.get(skeleton).ok().map(|(.., pose)| pose);
            let own_pose = pose_of(clock);
            let mut broken = false;
            for (i, &(entity, parent)) in list.entries.iter().enumerate() {
                let above = match parent {
                    TOP => parents
                        .get(entity)
                        .map_or(GlobalTransform::IDENTITY, |outside| {
                            world_transform(outside.parent(), parents, nodes, chain)
                        }),
                    p => computed[p as usize],
                };
                let Ok((slot, mut local, mut global)) = nodes.get_mut(entity) else {
                    broken = true; // Despawned since the list was built.
                    continue;
                };
                // Written without change detection: Bevy's propagation is the reader of
                // `Changed<Transform>` that matters, and it would pay a walk up the hierarchy
                // for each joint while computing nothing for it.
                let local = local.bypass_change_detection();
                if let Some(slot) = slot.filter(|s| s.is_bound()) {
                    let pose = if slot.skeleton() == clock {
                        own_pose
                    } else {
                        pose_of(slot.skeleton()) // a joint of a nested skeleton
                    };
                    if let Some(pose) = pose {
                        pose.write(*slot, local);
                    }
                }
                let result = above.mul_transform(*local);
                global.set_if_neq(result);
                computed[i] = result;
            }
            if broken {
                list.dirty = true;
            }
        }
    }

    /// Those that left a list this frame: Bevy's propagation will skip them (they have no
    /// marker yet), so their `GlobalTransform`s, and their subtrees', come from here once.
    // Out of line, so the walk keeps the inlining budget (see `walk_skeletons`).
    #[inline(never)]
    fn compute_leavers(&mut self, joining: &EntityHashSet) {
        let (children, parents, _) = &self.hierarchy;
        for entity in self.leavers.drain(..) {
            if joining.contains(&entity) || !self.nodes.contains(entity) {
                continue;
            }
            let start = world_transform(entity, parents, &self.nodes, &mut self.chain);
            let mut stack = vec![(entity, start)];
            while let Some((at, computed)) = stack.pop() {
                if let Ok((_, _, mut global)) = self.nodes.get_mut(at) {
                    global.set_if_neq(computed);
                }
                for &child in children.get(at).into_iter().flatten() {
                    if let Ok((_, local, _)) = self.nodes.get(child) {
                        stack.push((child, computed.mul_transform(*local)));
                    }
                }
            }
        }
    }
}
