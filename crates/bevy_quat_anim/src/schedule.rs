//! The plugin's schedule: the steps of a frame ([`QuatAnimSystems`]), the thread they run on,
//! and who computes skeletons' `GlobalTransform`s. A leaf: it imports nothing from the crate,
//! so every area can name its step without an import running back up.

use bevy::ecs::system::SystemParam;
use bevy::prelude::*;
use bevy::transform::systems::StaticTransformOptimizations;

/// The parameter that keeps a [`QuatAnimSystems`] system on the thread running the schedule
/// (see there for why): a system with a `!Send` parameter runs on the main thread.
pub(crate) type OnMainThread = bevy::ecs::system::NonSendMarker;

/// The plugin's systems, in `PostUpdate`, chained in this order and all before
/// `TransformSystems::Propagate`, so the `GlobalTransform`s of the same frame see the pose.
/// The sets add no sync point of their own: what they change, they change in place, and
/// their only commands (marker events) are applied at the schedule's next one.
///
/// The systems of these sets run on the thread that runs the schedule (the main thread),
/// one after another, as a chain does anyway; their parallel loops still spread over the
/// compute task pool. Handing each system of a chain to another thread costs a wake-up per
/// hand-off and moves the pose between cores' caches (`BENCHMARKS.md` measures what that
/// keeps off a frame). Your own systems can order around the sets as usual.
///
/// To run it beside `bevy_animation`, order the sets against its `AnimationSystems` (e.g.
/// `app.configure_sets(PostUpdate, QuatAnimSystems::WriteTransforms.after(AnimationSystems))`),
/// so the last writer of a `Transform` is the one you choose.
#[derive(SystemSet, Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum QuatAnimSystems {
    /// Binds what each skeleton plays to its joints, only where something that decides a
    /// binding changed: a clip loaded or reloaded, joints joined or left, a skeleton plays
    /// other clips, a joint's own track was inserted or removed. Weights, speeds, times and
    /// pause never rebind ([`SkeletonPose::bindings`](crate::SkeletonPose::bindings) counts the bindings).
    Bind,
    /// Advances the clocks (reading `Res<Time>`), moves roots by their clips' root motion,
    /// triggers markers.
    AdvanceTime,
    /// Samples each skeleton's tracks at its clock's time into its [`SkeletonPose`](crate::SkeletonPose): those
    /// with [`EditsPose`](crate::EditsPose) (which the IK components require) and those whose
    /// `GlobalTransform`s Bevy computes. The others are sampled in `WriteTransforms`.
    Sample,
    /// Solves each skeleton's IK ([`TwoBoneIkChains`](crate::ik::TwoBoneIkChains),
    /// [`LookAt`](crate::ik::LookAt)) on its sampled pose. Order your own pose edits before
    /// or after it, on skeletons with [`EditsPose`](crate::EditsPose).
    Ik,
    /// Writes each joint's slot of its skeleton's pose into its `Transform`, and (with
    /// `TransformPlugin`) computes each skeleton's `GlobalTransform`s, its joints' and
    /// everything's under them, in one pass over a flat list, sampling each skeleton without
    /// [`EditsPose`](crate::EditsPose) right before it; Bevy's propagation then leaves those entities alone:
    /// see [`crate::propagation`].
    WriteTransforms,
    /// Retargets live: each [`RetargetFrom`](crate::retarget::RetargetFrom) skeleton takes
    /// its source's pose, as just written, onto its own joints' `Transform`s.
    Retarget,
}

/// The drivers: producers of layer weights, times and speeds (the blend space today, a state
/// machine tomorrow), first in [`QuatAnimSystems::AdvanceTime`], before the clocks advance.
/// A driver writes into plugin-owned state and the layers it makes, never into what the
/// user asked for.
#[derive(SystemSet, Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) struct Drivers;

/// Who computes skeletons' `GlobalTransform`s: insert [`SkeletonPropagation::Bevy`] before
/// adding [`QuatAnimPlugin`](crate::QuatAnimPlugin) to leave it all to Bevy's propagation
/// (to compare, or beside a propagation of your own). See [`crate::propagation`].
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum SkeletonPropagation {
    /// The plugin, one flat pass per skeleton (the default).
    #[default]
    Plugin,
    /// Bevy's `TransformSystems::Propagate`, node by node.
    Bevy,
}

/// Whether the plugin's `GlobalTransform` pass runs this frame: where the app propagates at
/// all and has not chosen [`SkeletonPropagation::Bevy`]. The Sample step asks too, to leave
/// the pass the skeletons it samples itself.
#[derive(SystemParam)]
pub(crate) struct PassRuns<'w> {
    choice: Option<Res<'w, SkeletonPropagation>>,
    /// `TransformPlugin`'s resource: where Bevy does not propagate, neither do we.
    transforms: Option<Res<'w, StaticTransformOptimizations>>,
}

impl PassRuns<'_> {
    /// Whether the pass runs.
    pub(crate) fn runs(&self) -> bool {
        self.transforms.is_some()
            && self
                .choice
                .as_ref()
                .is_none_or(|c| **c == SkeletonPropagation::Plugin)
    }
}
