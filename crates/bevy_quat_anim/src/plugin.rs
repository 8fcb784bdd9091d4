//! The plugin: configures the steps of a frame and lets each area register itself.

use crate::schedule::{Drivers, QuatAnimSystems};
use bevy::prelude::*;
use bevy::transform::TransformSystems;

/// Animates hierarchical skeletons from quaternion keyframes:
/// `app.add_plugins(QuatAnimPlugin)`. Needs Bevy's `AssetPlugin` and `TransformPlugin` (both
/// in `DefaultPlugins`; add them to `MinimalPlugins` for a headless app).
#[derive(Default)]
pub struct QuatAnimPlugin;

impl Plugin for QuatAnimPlugin {
    fn build(&self, app: &mut App) {
        app.configure_sets(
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
                // costing one of their own (BENCHMARKS.md measures what one costs).
                .chain_ignore_deferred()
                .before(TransformSystems::Propagate),
        )
        .configure_sets(PostUpdate, Drivers.in_set(QuatAnimSystems::AdvanceTime));
        // Each area registers its own types, assets, observers and systems, in the order
        // the data flows.
        crate::clip::build(app);
        crate::skeleton::build(app);
        crate::play::build(app);
        crate::pose::build(app);
        crate::curves::build(app);
        crate::bind::build(app);
        crate::advance::build(app);
        crate::ik::build(app);
        crate::propagation::build(app);
        crate::retarget::build(app);
        crate::import::build(app);
        crate::debug::build(app);
    }
}
