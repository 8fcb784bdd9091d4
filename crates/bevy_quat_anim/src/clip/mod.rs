//! Clips: [`KeyframeClip`] assets (named joint tracks, a duration, markers, root motion),
//! each joint's [`KeyframeTrack`], marker events, the RON formats with their loaders, and
//! compressed clips (`*.qanim.bin`) as assets.

mod compressed;
mod format;
mod keyframe_clip;
mod loader;
mod markers;
mod property;
mod track;

pub use compressed::{CompressedClipLoadError, CompressedClipLoader};
pub use format::ClipFormatError;
pub(crate) use format::{error_at_name, error_at_offset, parse_ron};
pub use keyframe_clip::{
    ClipMarker, ClipRootMotion, CurveTarget, KeyframeClip, RootMotionError, RootMotionErrorKind,
};
pub(crate) use loader::{Changes, changed_assets, read_text};
pub use loader::{KeyframeClipLoader, RonAsset, RonAssetLoadError, RonLoader, load_error_message};
pub use markers::{MarkerCrossed, MarkerEvent, MarkerEventApp, MarkerEvents};
pub(crate) use property::resolve_property;
pub use property::{PropertyKind, PropertyPath};
pub use track::KeyframeTrack;

use bevy::prelude::*;

/// Registers the clip asset, its loader and the types a scene or an inspector reflects.
pub(crate) fn build(app: &mut App) {
    app.init_asset::<KeyframeClip>()
        .init_resource::<MarkerEvents>()
        .init_asset_loader::<KeyframeClipLoader>()
        .init_asset_loader::<CompressedClipLoader>()
        .register_type::<KeyframeTrack>()
        .register_type::<KeyframeClip>()
        .register_type::<ClipMarker>()
        .register_type::<MarkerCrossed>();
}
