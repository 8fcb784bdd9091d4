//! The plugin: registers the types, the asset loaders and the systems.

use crate::joint::{on_clock_added, on_clock_removed, on_joint_or_parent_changed};
use crate::loader::{KeyframeClipLoader, SkeletonDescLoader};
use crate::player::{advance_time, bind_clips};
use crate::pose::{
    ChangedTracks, PackedTrackSets, bind_joint_tracks, on_track_inserted, on_track_removed,
    sample_skeletons, write_transforms,
};
use crate::*;
use bevy::prelude::*;
use bevy::transform::TransformSystems;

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
/// hand-off and moves the pose between cores' caches: on the 2-core machine of
/// `BENCHMARKS.md` this keeps 70 µs a frame (1 skeleton) to 150 µs (1 000 Foxes) off the
/// frame. Your own systems can order around the sets as usual.
///
/// To run it beside `bevy_animation`, order the sets against its `AnimationSystems` (e.g.
/// `app.configure_sets(PostUpdate, QuatAnimSystems::WriteTransforms.after(AnimationSystems))`),
/// so the last writer of a `Transform` is the one you choose.
#[derive(SystemSet, Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum QuatAnimSystems {
    /// Binds what each skeleton plays to its joints, only where something that decides a
    /// binding changed: a clip loaded or reloaded, joints joined or left, a skeleton plays
    /// other clips, a joint's own track was inserted or removed. Weights, speeds, times and
    /// pause never rebind ([`SkeletonPose::bindings`] counts the bindings).
    Bind,
    /// Advances the clocks (reading `Res<Time>`), moves roots by their clips' root motion,
    /// triggers markers.
    AdvanceTime,
    /// Samples each skeleton's tracks at its clock's time into its [`SkeletonPose`]: those
    /// with [`EditsPose`] (which the IK components require) and those whose
    /// `GlobalTransform`s Bevy computes. The others are sampled in `WriteTransforms`.
    Sample,
    /// Solves each skeleton's IK ([`TwoBoneIkChains`](crate::ik::TwoBoneIkChains),
    /// [`LookAt`](crate::ik::LookAt)) on its sampled pose. Order your own pose edits before
    /// or after it, on skeletons with [`EditsPose`].
    Ik,
    /// Writes each joint's slot of its skeleton's pose into its `Transform`, and (with
    /// `TransformPlugin`) computes each skeleton's `GlobalTransform`s, its joints' and
    /// everything's under them, in one pass over a flat list, sampling each skeleton without
    /// [`EditsPose`] right before it; Bevy's propagation then leaves those entities alone:
    /// see [`crate::global`].
    WriteTransforms,
    /// Retargets live: each [`RetargetFrom`](crate::retarget::RetargetFrom) skeleton takes
    /// its source's pose, as just written, onto its own joints' `Transform`s.
    Retarget,
}

/// Animates hierarchical skeletons from quaternion keyframes:
/// `app.add_plugins(QuatAnimPlugin)`. Needs Bevy's `AssetPlugin` and `TransformPlugin` (both
/// in `DefaultPlugins`; add them to `MinimalPlugins` for a headless app).
#[derive(Default)]
pub struct QuatAnimPlugin;

impl Plugin for QuatAnimPlugin {
    fn build(&self, app: &mut App) {
        app.init_asset::<KeyframeClip>()
            .init_asset::<SkeletonDesc>()
            .init_asset_loader::<KeyframeClipLoader>()
            .init_asset_loader::<SkeletonDescLoader>()
            .init_asset::<BlendSpace>()
            .init_asset_loader::<BlendSpaceLoader>()
            .register_type::<Joint>()
            .register_type::<KeyframeTrack>()
            .register_type::<AnimatedBy>()
            .register_type::<AnimatedJoints>()
            .register_type::<AnimationClock>()
            .register_type::<Repeat>()
            .register_type::<PlayClip>()
            .register_type::<EditsPose>()
            .register_type::<RootMotionDelta>()
            .register_type::<ClipBlend>()
            .register_type::<MarkerCrossed>()
            .register_type::<KeyframeClip>()
            .register_type::<SkeletonDesc>()
            .register_type::<JointDesc>()
            .register_type::<ClipMarker>()
            .add_observer(on_joint_or_parent_changed)
            .add_observer(on_clock_added)
            .add_observer(on_clock_removed)
            .init_resource::<ChangedTracks>()
            .init_resource::<PackedTrackSets>()
            .add_observer(on_track_inserted)
            .add_observer(on_track_removed)
            .configure_sets(
                PostUpdate,
                (
                    QuatAnimSystems::Bind,
                    QuatAnimSystems::AdvanceTime,
                    QuatAnimSystems::Sample,
                    QuatAnimSystems::Ik,
                    QuatAnimSystems::WriteTransforms,
                    QuatAnimSystems::Retarget,
                )
                    // Binding and sampling change only the components they query, in place;
                    // the marker events wait for the schedule's next sync point instead of
                    // costing one of their own (about 0.04 ms a frame on a small machine).
                    .chain_ignore_deferred()
                    .before(TransformSystems::Propagate),
            )
            .add_systems(
                PostUpdate,
                (
                    // Disjoint skeletons (with and without a clip): side by side.
                    (bind_clips, bind_joint_tracks).in_set(QuatAnimSystems::Bind),
                    (crate::blend_space::drive_blend_spaces, advance_time)
                        .chain()
                        .in_set(QuatAnimSystems::AdvanceTime),
                    sample_skeletons.in_set(QuatAnimSystems::Sample),
                    crate::ik::solve_ik.in_set(QuatAnimSystems::Ik),
                    write_transforms.in_set(QuatAnimSystems::WriteTransforms),
                    crate::retarget::retarget_live.in_set(QuatAnimSystems::Retarget),
                ),
            );
        #[cfg(feature = "gltf")]
        app.init_asset::<crate::gltf::GltfClips>()
            .init_asset_loader::<crate::gltf::GltfClipLoader>()
            .add_systems(
                PostUpdate,
                crate::gltf::bind_gltf_animated.before(QuatAnimSystems::Bind),
            );
        #[cfg(feature = "gizmos")]
        crate::gizmos::build(app);
        crate::global::build(app);
    }
}
