//! Importers: animation made elsewhere as the plugin's clips and skeletons. glTF/GLB files
//! (feature `gltf`) through an asset loader and [`gltf::GltfAnimated`]; BVH motion capture
//! through [`bvh`].

pub mod bvh;
#[cfg(feature = "gltf")]
pub mod gltf;

use bevy::prelude::*;

/// Adds the glTF loader and its binding system (where the feature is on).
pub(crate) fn build(app: &mut App) {
    #[cfg(feature = "gltf")]
    gltf::build(app);
    #[cfg(not(feature = "gltf"))]
    let _ = app;
}
