//! Compressed clips as assets: `*.qanim.bin` files ([`quat_anim::compress`], written by the
//! `compress` example) loaded by the asset server, reloaded when the file changes. The
//! plugin does not play them yet: `PlayClip` takes a [`KeyframeClip`](super::KeyframeClip).

use bevy::asset::{AssetLoader, LoadContext, io::Reader};
use bevy::prelude::*;
use quat_anim::compress::{ClipFileError, CompressedClip};
use std::sync::Arc;

/// A compressed clip loaded from a `*.qanim.bin` file: immutable, shared by whatever samples
/// it (through [`quat_anim::pose::sample`], which takes it as it takes a `TrackSet`).
#[derive(Asset, TypePath, Clone, Debug)]
pub struct CompressedClipAsset {
    /// The clip.
    pub clip: Arc<CompressedClip>,
}

/// Why a `*.qanim.bin` file could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum CompressedClipLoadError {
    /// The file could not be read.
    #[error("could not read {path}: {source}")]
    Io {
        /// The asset path.
        path: String,
        /// What the reader said.
        source: std::io::Error,
    },
    /// The bytes are not a compressed clip: what is wrong and at which byte.
    #[error("{path}: {source}")]
    File {
        /// The asset path.
        path: String,
        /// What the format check found.
        source: ClipFileError,
    },
}

/// Loads [`CompressedClipAsset`]s from `*.qanim.bin` files.
#[derive(Default, TypePath)]
pub struct CompressedClipLoader;

impl AssetLoader for CompressedClipLoader {
    type Asset = CompressedClipAsset;
    type Settings = ();
    type Error = CompressedClipLoadError;

    async fn load(
        &self,
        reader: &mut dyn Reader,
        _settings: &(),
        load_context: &mut LoadContext<'_>,
    ) -> Result<CompressedClipAsset, CompressedClipLoadError> {
        let path = load_context.path().to_string();
        let mut bytes = Vec::new();
        if let Err(source) = reader.read_to_end(&mut bytes).await {
            return Err(CompressedClipLoadError::Io { path, source });
        }
        let clip = CompressedClip::from_bytes(&bytes)
            .map_err(|source| CompressedClipLoadError::File { path, source })?;
        Ok(CompressedClipAsset {
            clip: Arc::new(clip),
        })
    }

    fn extensions(&self) -> &[&str] {
        &["qanim.bin"]
    }
}
