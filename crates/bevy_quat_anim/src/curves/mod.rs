//! Float tracks in play: each skeleton's clips' user curves and morph weights
//! ([`CurveTarget`]), bound to what they write when the skeleton's clips are bound, then
//! sampled at the layers' times and blended by the layers' weights every frame
//! ([`quat_anim::pose::blend_floats`]), into the root's [`ClipCurves`] and the named
//! entities' `MorphWeights`.
//!
//! The weights are the pose's: override layers stack from the top (each takes its weight of
//! what is under it), the base and the clip fading out share what is left by the
//! crossfade's weights, additive layers add their weight of their values. A float no layer
//! plays is at its default (0 for a curve; for morph weights, what the entity held when
//! first bound), and one whose layers fade out slides there. A masked layer plays a float
//! only where an entry of its mask names it (the curve's or the entity's name), at that
//! entry's weight. An inertialized switch takes the new clip's floats at once.

mod bind;
#[cfg(feature = "morph")]
mod morph;
mod property;
mod sample;

pub(crate) use bind::bind_curves;

use crate::clip::CurveTarget;
use crate::play::PlayClip;
use crate::schedule::QuatAnimSystems;
use bevy::prelude::*;
use quat_anim::{FloatTrack, TrackCursor};
use std::collections::BTreeMap;
use std::sync::Arc;

/// A skeleton's user curves this frame (its clips' [`CurveTarget::Curve`] tracks), blended by
/// its layers' weights: on the entity with the [`PlayClip`], written in the
/// [`Sample`](QuatAnimSystems::Sample) step, for game code and the IK step to read.
///
/// ```no_run
/// # use bevy::prelude::*;
/// # use bevy_quat_anim::ClipCurves;
/// fn read(actors: Query<&ClipCurves>) {
///     for curves in &actors {
///         let ik = curves.get("left_foot_ik").unwrap_or(1.0);
///     }
/// }
/// ```
#[derive(Component, Clone, Debug, Default, PartialEq, Reflect)]
#[reflect(Component, Default, Debug)]
pub struct ClipCurves {
    /// The curves' names, sorted.
    names: Vec<String>,
    /// Their values, in the same order.
    values: Vec<f32>,
}

impl ClipCurves {
    /// The value of the curve called `name`, if a bound clip has one.
    #[must_use]
    pub fn get(&self, name: &str) -> Option<f32> {
        let i = self.names.binary_search_by(|n| n.as_str().cmp(name)).ok()?;
        self.values.get(i).copied()
    }

    /// Every (name, value), sorted by name.
    pub fn iter(&self) -> impl ExactSizeIterator<Item = (&str, f32)> {
        self.names
            .iter()
            .map(String::as_str)
            .zip(self.values.iter().copied())
    }

    /// The number of curves.
    #[must_use]
    pub fn len(&self) -> usize {
        self.names.len()
    }

    /// Whether no bound clip has a curve.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }
}

/// Curves set by hand, sorted by name (the last of a name kept): for a skeleton that plays
/// no clip, whose game code weighs its feet itself. On a [`PlayClip`]'s root the Sample step
/// overwrites them with its clips'.
impl FromIterator<(String, f32)> for ClipCurves {
    fn from_iter<I: IntoIterator<Item = (String, f32)>>(iter: I) -> Self {
        let sorted: BTreeMap<String, f32> = iter.into_iter().collect();
        let (names, values) = sorted.into_iter().unzip();
        Self { names, values }
    }
}

/// Where a blended float set goes: a curve of the root's [`ClipCurves`] (by index), the
/// `MorphWeights` of an entity, or a component's field on one.
#[derive(Clone, Debug, PartialEq)]
enum Written {
    Curve(usize),
    #[cfg_attr(not(feature = "morph"), allow(dead_code))]
    Morph(Entity),
    Property(Entity, Arc<property::BoundProperty>),
}

/// One thing the skeleton's floats write: where its floats start among them, how many, and
/// whether additive layers add to it (not to a rotation).
#[derive(Clone, Debug, PartialEq)]
struct Output {
    target: CurveTarget,
    written: Option<Written>,
    start: usize,
    width: usize,
    adds: bool,
}

/// Whether `entity` is `root` or below it.
fn under_root(parents: &Query<&ChildOf>, root: Entity, entity: Entity) -> bool {
    entity == root || parents.iter_ancestors(entity).any(|a| a == root)
}

/// One layer's float tracks as this skeleton plays them: the clip's shared tracks, where
/// each lands, a cursor each, and the buffers it is sampled and weighed into.
#[derive(Clone, Debug, Default)]
struct CurveLayer {
    tracks: Arc<BTreeMap<CurveTarget, FloatTrack>>,
    /// Per track (in the map's order), its output's index.
    lands: Vec<usize>,
    cursors: Vec<TrackCursor>,
    /// The layer's value of every float (those it has no track for are never weighed).
    values: Vec<f32>,
    /// Its weight at every float this frame.
    weights: Vec<f32>,
}

/// A skeleton's float tracks, bound: on its root, beside its [`PlayClip`].
#[derive(Component, Clone, Debug, Default)]
pub(crate) struct CurveBinding {
    outputs: Vec<Output>,
    /// Per float, its value where no layer plays it.
    defaults: Vec<f32>,
    /// Per float, this frame's blend.
    blended: Vec<f32>,
    /// Per float, the share the override layers stacked so far leave.
    remaining: Vec<f32>,
    /// The base's, the clip fading out's, then each layer's (in [`ClipBlend::layers`]'
    /// order; `None` where its clip is not loaded).
    ///
    /// [`ClipBlend::layers`]: crate::ClipBlend::layers
    base: Option<CurveLayer>,
    fading: Option<CurveLayer>,
    layers: Vec<Option<CurveLayer>>,
}

/// The skeleton roots whose clips were bound this frame (by the Bind step's clip binding), or
/// whose float targets went missing: what [`bind_curves`](bind::bind_curves) binds, so a
/// frame without a rebinding touches no skeleton for the float tracks.
#[derive(Resource, Default)]
pub(crate) struct Rebound(pub(crate) Vec<Entity>);

/// The skeleton roots whose clips have float tracks: the ones the Sample step samples for
/// them, so a crowd without curves costs it nothing; and whether any has bound a property
/// (until one has, the reflection writer is never queued).
#[derive(Resource, Default)]
pub(crate) struct PlayingCurves(Vec<Entity>, bool);

/// Registers the curves' components and resources and adds their sampling, in the Sample
/// step. Their binding ([`bind_curves`]) runs in the Bind step, right after the clips'
/// (`bind::build` orders it).
pub(crate) fn build(app: &mut App) {
    app.register_type::<ClipCurves>()
        .init_resource::<PlayingCurves>()
        .init_resource::<property::Writes>()
        .init_resource::<Rebound>()
        .register_required_components::<PlayClip, ClipCurves>()
        .register_required_components::<PlayClip, CurveBinding>()
        .add_systems(
            PostUpdate,
            sample::sample_curves.in_set(QuatAnimSystems::Sample),
        );
}
