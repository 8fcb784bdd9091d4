//! Seeing what the animation does: bone gizmos (feature `gizmos`) and the animation panel
//! (feature `panel`, its own plugin), and the keyframe editor (feature `editor`).

#[cfg(feature = "editor")]
pub mod editor;
#[cfg(feature = "gizmos")]
mod gizmos;
#[cfg(feature = "panel")]
pub mod panel;

#[cfg(feature = "gizmos")]
pub use gizmos::BoneGizmos;

use bevy::prelude::*;

/// Adds the gizmos (where the feature is on).
pub(crate) fn build(app: &mut App) {
    #[cfg(feature = "gizmos")]
    gizmos::build(app);
    #[cfg(not(feature = "gizmos"))]
    let _ = app;
}
