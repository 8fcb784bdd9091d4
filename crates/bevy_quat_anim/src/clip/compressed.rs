//! Compressed clips as assets: `*.qanim.bin` files ([`quat_anim::compress`], written by the
//! `compress` example) loaded by the asset server as [`KeyframeClip`]s that play their
//! compressed keys ([`KeyframeClip::from_compressed`]), reloaded when the file changes.

use super::KeyframeClip;
use bevy::asset::{AssetLoader, LoadContext, io::Reader};
use bevy::prelude::*;
use quat_anim::compress::{ClipFileError, CompressedClip};
use std::sync::Arc;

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

/// Loads [`KeyframeClip`]s from `*.qanim.bin` files: `asset_server.load("walk.qanim.bin")`
/// gives a handle [`PlayClip`](crate::PlayClip), layers, blend spaces and state machines
/// play as they play any clip.
#[derive(Default, TypePath)]
pub struct CompressedClipLoader;

impl AssetLoader for CompressedClipLoader {
    type Asset = KeyframeClip;
    type Settings = ();
    type Error = CompressedClipLoadError;

    async fn load(
        &self,
        reader: &mut dyn Reader,
        _settings: &(),
        load_context: &mut LoadContext<'_>,
    ) -> Result<KeyframeClip, CompressedClipLoadError> {
        let path = load_context.path().to_string();
        let mut bytes = Vec::new();
        if let Err(source) = reader.read_to_end(&mut bytes).await {
            return Err(CompressedClipLoadError::Io { path, source });
        }
        let clip = CompressedClip::from_bytes(&bytes)
            .map_err(|source| CompressedClipLoadError::File { path, source })?;
        Ok(KeyframeClip::from_compressed(Arc::new(clip)))
    }

    fn extensions(&self) -> &[&str] {
        &["qanim.bin"]
    }
}
