//! Keyframe tracks: validated keys sampled at a time, the engine-agnostic core of playback.
//!
//! A track that exists is valid: [`RotationTrack::new`] and [`Vec3Track::new`] check every key
//! and return a [`TrackError`] naming the first one at fault, so sampling never fails and never
//! checks. Keys are stored once, contiguously; the only per-instance state of playback is a
//! [`TrackCursor`], which makes forward (or backward) playback O(1) per sample. A
//! [`TrackSet`] packs a whole skeleton's tracks into shared arrays for playback, the runtime
//! form of a clip.

mod error;
mod float_track;
mod hermite;
mod interpolation;
mod key_times;
mod reduce;
mod rotation_track;
mod track_set;
mod vec3_track;

pub use error::TrackError;
pub use float_track::FloatTrack;
pub use interpolation::{Interpolation, Vec3Interpolation};
pub use key_times::TrackCursor;
pub(crate) use key_times::{Segment, locate_with_cursor};
pub use rotation_track::RotationTrack;
pub use track_set::{JointTracks, TrackSet};
pub use vec3_track::Vec3Track;
