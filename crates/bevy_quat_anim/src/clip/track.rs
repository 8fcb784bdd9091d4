//! A joint's own tracks: what a joint plays, or what a clip holds for a joint of its name.

use bevy::prelude::*;
use quat_anim::{JointTracks, RotationTrack, Vec3Track};
use std::sync::Arc;

/// What a joint plays: a rotation track and optionally a translation and a scale track,
/// sampled at the time of the joint's clock. A channel without a track is left alone.
///
/// The tracks are shared (`Arc`): a clip bound to a thousand skeletons stores its keys once.
/// Insert one by hand for code-authored animation; a [`PlayClip`](crate::PlayClip) binds a
/// clip's tracks by joint name instead, without putting them on the joints (see
/// [`ClipBlend::bound_joints`](crate::ClipBlend::bound_joints)). Both become the same bound
/// data, sampled the same way.
///
/// Immutable as a component: to change what a joint plays, insert a new one. The plugin sees
/// every insertion and removal and packs the skeleton's tracks again; nothing is checked per
/// frame.
#[derive(Component, Clone, Debug, PartialEq, Reflect)]
#[component(immutable)]
#[reflect(opaque)]
#[reflect(Component, Debug, Clone)]
pub struct KeyframeTrack {
    /// The joint's local rotation over time.
    pub rotation: Arc<RotationTrack>,
    /// The joint's local translation over time, if it moves (a root, a hip).
    pub translation: Option<Arc<Vec3Track>>,
    /// The joint's local scale over time, if it changes.
    pub scale: Option<Arc<Vec3Track>>,
}

impl KeyframeTrack {
    /// Plays `rotation`, leaving the translation alone.
    #[must_use]
    pub fn new(rotation: RotationTrack) -> Self {
        Self {
            rotation: Arc::new(rotation),
            translation: None,
            scale: None,
        }
    }

    /// The same with a translation track.
    #[must_use]
    pub fn with_translation(mut self, translation: Vec3Track) -> Self {
        self.translation = Some(Arc::new(translation));
        self
    }

    /// The same with a scale track.
    #[must_use]
    pub fn with_scale(mut self, scale: Vec3Track) -> Self {
        self.scale = Some(Arc::new(scale));
        self
    }

    /// The longest of the tracks' durations.
    #[must_use]
    pub fn duration(&self) -> f32 {
        [&self.translation, &self.scale]
            .into_iter()
            .flatten()
            .fold(self.rotation.duration(), |d, t| d.max(t.duration()))
    }

    /// The tracks as [`TrackSet::new`](quat_anim::TrackSet::new) packs them.
    #[must_use]
    pub fn joint_tracks(&self) -> JointTracks<'_> {
        JointTracks {
            rotation: &self.rotation,
            translation: self.translation.as_deref(),
            scale: self.scale.as_deref(),
        }
    }
}
