//! Asset loaders for clips (`*.qanim.ron`) and skeletons (`*.skeleton.ron`).

use crate::{ClipFormatError, KeyframeClip, SkeletonDesc};
use bevy::asset::{AssetLoader, LoadContext, io::Reader};
use bevy::prelude::*;

/// Why a clip or skeleton file could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum RonAssetLoadError {
    /// The file could not be read.
    #[error("could not read {path}: {source}")]
    Io {
        /// The asset path.
        path: String,
        /// What the reader said.
        source: std::io::Error,
    },
    /// The file is not valid UTF-8 text.
    #[error("{path}: not UTF-8 text ({source})")]
    NotText {
        /// The asset path.
        path: String,
        /// Where the bad bytes are.
        source: std::str::Utf8Error,
    },
    /// The text is not a valid clip or skeleton: the file, line, column and what was expected.
    #[error(transparent)]
    Format(#[from] ClipFormatError),
}

/// Reads the whole asset as text, naming the path in every error.
async fn read_text(
    reader: &mut dyn Reader,
    load_context: &LoadContext<'_>,
) -> Result<(String, String), RonAssetLoadError> {
    let path = load_context.path().to_string();
    let mut bytes = Vec::new();
    if let Err(source) = reader.read_to_end(&mut bytes).await {
        return Err(RonAssetLoadError::Io { path, source });
    }
    match String::from_utf8(bytes) {
        Ok(text) => Ok((text, path)),
        Err(e) => Err(RonAssetLoadError::NotText {
            path,
            source: e.utf8_error(),
        }),
    }
}

/// Loads [`KeyframeClip`]s from `*.qanim.ron` files.
#[derive(Default, TypePath)]
pub struct KeyframeClipLoader;

impl AssetLoader for KeyframeClipLoader {
    type Asset = KeyframeClip;
    type Settings = ();
    type Error = RonAssetLoadError;

    async fn load(
        &self,
        reader: &mut dyn Reader,
        _settings: &(),
        load_context: &mut LoadContext<'_>,
    ) -> Result<KeyframeClip, RonAssetLoadError> {
        let (text, path) = read_text(reader, load_context).await?;
        Ok(KeyframeClip::from_ron_str(&text, &path)?)
    }

    fn extensions(&self) -> &[&str] {
        &["qanim.ron"]
    }
}

/// Loads [`SkeletonDesc`]s from `*.skeleton.ron` files.
#[derive(Default, TypePath)]
pub struct SkeletonDescLoader;

impl AssetLoader for SkeletonDescLoader {
    type Asset = SkeletonDesc;
    type Settings = ();
    type Error = RonAssetLoadError;

    async fn load(
        &self,
        reader: &mut dyn Reader,
        _settings: &(),
        load_context: &mut LoadContext<'_>,
    ) -> Result<SkeletonDesc, RonAssetLoadError> {
        let (text, path) = read_text(reader, load_context).await?;
        Ok(SkeletonDesc::from_ron_str(&text, &path)?)
    }

    fn extensions(&self) -> &[&str] {
        &["skeleton.ron"]
    }
}
