//! Joints, their tracks, and which clock drives each.

use crate::pose::capture_rest;
use crate::{AnimationClock, JointRest, PoseSlot};
use bevy::ecs::system::SystemParam;
use bevy::prelude::*;
use quat_anim::{JointTracks, RotationTrack, Vec3Track};
use std::sync::Arc;

/// A bone of a skeleton. The hierarchy is Bevy's own (`ChildOf`/`Children`); the name is what
/// a [`KeyframeClip`](crate::KeyframeClip) binds its tracks by.
#[derive(Component, Clone, Debug, PartialEq, Eq, Hash, Reflect)]
#[reflect(Component, Debug, Clone)]
#[require(Transform, PoseSlot, JointRest)]
#[component(on_add = capture_rest)]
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

/// What a joint plays: a rotation track and optionally a translation and a scale track,
/// sampled at the time of the joint's clock. A channel without a track is left alone.
///
/// The tracks are shared (`Arc`): a clip bound to a thousand skeletons stores its keys once.
/// Insert one by hand for code-authored animation; a [`PlayClip`](crate::PlayClip) binds a
/// clip's tracks by joint name instead, without putting them on the joints (see
/// [`ClipBlend::bound_joints`](crate::ClipBlend::bound_joints)). Both become the same bound
/// data, sampled the same way.
///
/// Immutable as a component: to change what a joint plays, insert a new one. The plugin sees
/// every insertion and removal and packs the skeleton's tracks again; nothing is checked per
/// frame.
#[derive(Component, Clone, Debug, PartialEq, Reflect)]
#[component(immutable)]
#[reflect(opaque)]
#[reflect(Component, Debug, Clone)]
pub struct KeyframeTrack {
    /// The joint's local rotation over time.
    pub rotation: Arc<RotationTrack>,
    /// The joint's local translation over time, if it moves (a root, a hip).
    pub translation: Option<Arc<Vec3Track>>,
    /// The joint's local scale over time, if it changes.
    pub scale: Option<Arc<Vec3Track>>,
}

impl KeyframeTrack {
    /// Plays `rotation`, leaving the translation alone.
    #[must_use]
    pub fn new(rotation: RotationTrack) -> Self {
        Self {
            rotation: Arc::new(rotation),
            translation: None,
            scale: None,
        }
    }

    /// The same with a translation track.
    #[must_use]
    pub fn with_translation(mut self, translation: Vec3Track) -> Self {
        self.translation = Some(Arc::new(translation));
        self
    }

    /// The same with a scale track.
    #[must_use]
    pub fn with_scale(mut self, scale: Vec3Track) -> Self {
        self.scale = Some(Arc::new(scale));
        self
    }

    /// The longest of the tracks' durations.
    #[must_use]
    pub fn duration(&self) -> f32 {
        [&self.translation, &self.scale]
            .into_iter()
            .flatten()
            .fold(self.rotation.duration(), |d, t| d.max(t.duration()))
    }

    /// The tracks as [`TrackSet::new`](quat_anim::TrackSet::new) packs them.
    #[must_use]
    pub fn joint_tracks(&self) -> JointTracks<'_> {
        JointTracks {
            rotation: &self.rotation,
            translation: self.translation.as_deref(),
            scale: self.scale.as_deref(),
        }
    }
}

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
