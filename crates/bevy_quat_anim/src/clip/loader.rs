//! One asset loader for every RON asset of the plugin: clips (`*.qanim.ron`) here, skeletons
//! (`*.skeleton.ron`) in [`crate::skeleton`].

use super::format::ClipFormatError;
use super::keyframe_clip::KeyframeClip;
use bevy::asset::{AssetLoadError, AssetLoader, LoadContext, io::Reader};
use bevy::prelude::*;
use bevy::reflect::{TypeRegistry, TypeRegistryArc};
use std::marker::PhantomData;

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
pub(crate) async fn read_text(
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

/// An asset read from a RON text file: what [`RonLoader`] needs to know of it.
pub trait RonAsset: Asset + Sized {
    /// The file name endings it loads, without the leading dot.
    const EXTENSIONS: &'static [&'static str];

    /// Parses `text`, naming `path` (and the line and column) in any error.
    ///
    /// # Errors
    /// [`ClipFormatError`] for text that is not a valid asset of this kind.
    fn from_ron(text: &str, path: &str) -> Result<Self, ClipFormatError>;

    /// [`from_ron`](Self::from_ron) with the app's types at hand, for a format that names
    /// some (a clip's property tracks): what the loader calls.
    ///
    /// # Errors
    /// As [`from_ron`](Self::from_ron), and what the format checks against the types.
    fn from_ron_with_types(
        text: &str,
        path: &str,
        types: &TypeRegistry,
    ) -> Result<Self, ClipFormatError> {
        let _ = types;
        Self::from_ron(text, path)
    }
}

impl RonAsset for KeyframeClip {
    const EXTENSIONS: &'static [&'static str] = &["qanim.ron"];

    fn from_ron(text: &str, path: &str) -> Result<Self, ClipFormatError> {
        Self::from_ron_str(text, path)
    }

    fn from_ron_with_types(
        text: &str,
        path: &str,
        types: &TypeRegistry,
    ) -> Result<Self, ClipFormatError> {
        Self::from_ron_str_checked(text, path, Some(types))
    }
}

/// Loads a [`RonAsset`] from its files: one loader for clips and skeletons alike, with the
/// app's reflected types (where it has them) for formats that name some.
#[derive(TypePath)]
pub struct RonLoader<A: RonAsset>(PhantomData<fn() -> A>, Option<TypeRegistryArc>);

impl<A: RonAsset> FromWorld for RonLoader<A> {
    fn from_world(world: &mut World) -> Self {
        let types = world.get_resource::<AppTypeRegistry>().map(|t| t.0.clone());
        Self(PhantomData, types)
    }
}

impl<A: RonAsset> AssetLoader for RonLoader<A> {
    type Asset = A;
    type Settings = ();
    type Error = RonAssetLoadError;

    async fn load(
        &self,
        reader: &mut dyn Reader,
        _settings: &(),
        load_context: &mut LoadContext<'_>,
    ) -> Result<A, RonAssetLoadError> {
        let (text, path) = read_text(reader, load_context).await?;
        Ok(match &self.1 {
            Some(types) => A::from_ron_with_types(&text, &path, &types.read())?,
            None => A::from_ron(&text, &path)?,
        })
    }

    fn extensions(&self) -> &[&str] {
        A::EXTENSIONS
    }
}

/// Loads [`KeyframeClip`]s from `*.qanim.ron` files.
pub type KeyframeClipLoader = RonLoader<KeyframeClip>;

/// A failed load as one line a user can act on: the plugin's own loaders' errors as they
/// are (`path:line:column: what was expected`), any other loader's or reader's as Bevy words
/// it, without the backtrace Bevy's error type appends.
#[must_use]
pub fn load_error_message(error: &AssetLoadError) -> String {
    if let AssetLoadError::AssetLoaderError(failed) = error {
        let failed = failed.error();
        if let Some(ours) = failed.downcast_ref::<RonAssetLoadError>() {
            return ours.to_string();
        }
        if let Some(ours) = failed.downcast_ref::<super::CompressedClipLoadError>() {
            return ours.to_string();
        }
    }
    let text = error.to_string();
    text.lines()
        .next()
        .unwrap_or_default()
        .trim_end()
        .to_owned()
}

/// Which asset events a system rebinds on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Changes {
    /// An asset added, loaded or modified: what a binding is made of arrived or changed.
    Arrived,
    /// An asset modified (edited, hot-reloaded): what a binding made once must be made again.
    Modified,
}

/// The assets `events` reports as `changes` since the system last read them: the one filter
/// of asset events the plugin's systems share.
pub(crate) fn changed_assets<A: Asset>(
    events: &mut MessageReader<AssetEvent<A>>,
    changes: Changes,
) -> impl Iterator<Item = AssetId<A>> {
    events
        .read()
        .filter_map(move |event| match (*event, changes) {
            (AssetEvent::Modified { id }, _)
            | (
                AssetEvent::Added { id } | AssetEvent::LoadedWithDependencies { id },
                Changes::Arrived,
            ) => Some(id),
            _ => None,
        })
}
