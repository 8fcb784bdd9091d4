//! The `*.qanim.ron` clip format: keys authored as quaternions, axis-angle or Euler angles, in
//! degrees, with every error reported at its file, line and column.

use super::keyframe_clip::{ClipMarker, CurveTarget, KeyframeClip};
use super::property::{PropertyPath, resolve_property};
use super::track::KeyframeTrack;
use bevy::reflect::TypeRegistry;
use quat_anim::{
    EulerOrder, FloatTrack, Interpolation, Quat, RotationTrack, Vec3, Vec3Interpolation, Vec3Track,
};
use serde::Deserialize;
use serde::de::{self, Deserializer, MapAccess, Visitor};
use std::fmt;
use std::sync::Arc;

/// Why a clip file could not be read: the file, the line and column (1-based) where reading
/// stopped, and what was expected there.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{path}:{line}:{column}: {message}")]
pub struct ClipFormatError {
    /// The file, as given to the reader (the asset path when loaded by the asset server).
    pub path: String,
    /// The line, from 1.
    pub line: usize,
    /// The column, from 1.
    pub column: usize,
    /// What was wrong, and what was expected.
    pub message: String,
}

/// One rotation key as authored.
#[derive(Deserialize)]
enum RotationKey {
    /// `Quat(w, x, y, z)`: normalised on load.
    Quat(f32, f32, f32, f32),
    /// `AxisAngle(axis: (x, y, z), degrees: d)`: `d` degrees about the axis (normalised).
    AxisAngle { axis: (f32, f32, f32), degrees: f32 },
    /// `Euler(order: ZYX, degrees: (a, b, c))`: intrinsic, as `Quat::from_euler`.
    Euler {
        order: EulerOrder,
        degrees: (f32, f32, f32),
    },
}

impl RotationKey {
    fn to_quat(&self) -> Result<Quat, String> {
        Ok(match *self {
            Self::Quat(w, x, y, z) => Quat::new(w, x, y, z),
            Self::AxisAngle {
                axis: (x, y, z),
                degrees,
            } => {
                let axis = Vec3::new(x, y, z);
                if axis.try_normalize().is_none() {
                    return Err(format!(
                        "axis {:?} has no direction (zero or not finite)",
                        (x, y, z)
                    ));
                }
                Quat::from_axis_angle(axis, degrees.to_radians())
            }
            Self::Euler {
                order,
                degrees: (a, b, c),
            } => Quat::from_euler(order, a.to_radians(), b.to_radians(), c.to_radians()),
        })
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Vec3TrackFile {
    times: Vec<f32>,
    values: Vec<(f32, f32, f32)>,
    #[serde(default)]
    interpolation: Vec3Interpolation,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TrackFile {
    times: Vec<f32>,
    rotations: Vec<RotationKey>,
    #[serde(default)]
    interpolation: Interpolation,
    #[serde(default)]
    translation: Option<Vec3TrackFile>,
    #[serde(default)]
    scale: Option<Vec3TrackFile>,
}

impl TrackFile {
    fn build(self) -> Result<KeyframeTrack, String> {
        let rotations = self
            .rotations
            .iter()
            .enumerate()
            .map(|(i, key)| key.to_quat().map_err(|e| format!("rotation {i}: {e}")))
            .collect::<Result<Vec<_>, _>>()?;
        let rotation = RotationTrack::new(self.times, rotations, self.interpolation)
            .map_err(|e| format!("rotations: {e}"))?;
        let mut track = KeyframeTrack::new(rotation);
        let vector = |file: Vec3TrackFile, what: &str| {
            let values = file.values.into_iter().map(|(x, y, z)| Vec3::new(x, y, z));
            Vec3Track::new(file.times, values, file.interpolation)
                .map_err(|e| format!("{what}: {e}"))
        };
        if let Some(file) = self.translation {
            track = track.with_translation(vector(file, "translation")?);
        }
        if let Some(file) = self.scale {
            track = track.with_scale(vector(file, "scale")?);
        }
        Ok(track)
    }
}

/// The `tracks` map, validated entry by entry so an error names its joint and the reader's
/// position is still at it.
struct TracksFile(Vec<(String, KeyframeTrack)>);

impl<'de> Deserialize<'de> for TracksFile {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct TracksVisitor;
        impl<'de> Visitor<'de> for TracksVisitor {
            type Value = TracksFile;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a map from joint name to track")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<TracksFile, A::Error> {
                let mut tracks: Vec<(String, KeyframeTrack)> = Vec::new();
                while let Some(name) = map.next_key::<String>()? {
                    let raw: TrackFile = map.next_value()?;
                    let track = raw
                        .build()
                        .map_err(|e| de::Error::custom(format!("track {name:?}: {e}")))?;
                    if tracks.iter().any(|(n, _)| *n == name) {
                        return Err(de::Error::custom(format!("track {name:?} appears twice")));
                    }
                    tracks.push((name, track));
                }
                Ok(TracksFile(tracks))
            }
        }
        deserializer.deserialize_map(TracksVisitor)
    }
}

/// A user curve as written: one float a key (three for `CubicSpline`: in-tangent, value,
/// out-tangent).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CurveFile {
    times: Vec<f32>,
    values: Vec<f32>,
    #[serde(default)]
    interpolation: Vec3Interpolation,
}

/// Morph-target weights as written: a list of weights a key (for `CubicSpline`, the key's
/// in-tangents, weights and out-tangents in one list, as glTF lays them out).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct MorphWeightsFile {
    times: Vec<f32>,
    values: Vec<Vec<f32>>,
    #[serde(default)]
    interpolation: Vec3Interpolation,
}

/// A float track's form in a file, built (and checked) as it is read.
trait FloatTrackFile: serde::de::DeserializeOwned {
    /// What the map's keys name.
    const WHAT: &'static str;
    fn build(self) -> Result<FloatTrack, String>;
}

impl FloatTrackFile for CurveFile {
    const WHAT: &'static str = "curve";
    fn build(self) -> Result<FloatTrack, String> {
        FloatTrack::scalar(self.times, self.values, self.interpolation).map_err(|e| e.to_string())
    }
}

/// Keys written a list each, laid end to end: their width (key 0's) and the floats; an error
/// naming the first key of another width.
fn flatten_keys<'a>(
    keys: impl IntoIterator<Item = &'a [f32]>,
) -> Result<(usize, Vec<f32>), String> {
    let mut keys = keys.into_iter().enumerate().peekable();
    let width = keys.peek().map_or(0, |(_, row)| row.len());
    let mut floats = Vec::new();
    for (key, row) in keys {
        if row.len() != width {
            return Err(format!(
                "key {key} has {} values, key 0 has {width}: every key needs as many",
                row.len()
            ));
        }
        floats.extend_from_slice(row);
    }
    Ok((width, floats))
}

impl FloatTrackFile for MorphWeightsFile {
    const WHAT: &'static str = "morph weights of";
    fn build(self) -> Result<FloatTrack, String> {
        let per_key = if self.interpolation == Vec3Interpolation::CubicSpline {
            3
        } else {
            1
        };
        let (row, values) = flatten_keys(self.values.iter().map(Vec::as_slice))?;
        if !row.is_multiple_of(per_key) {
            return Err(format!(
                "{row} values a key: CubicSpline needs in-tangents, weights and out-tangents, \
                 as many of each"
            ));
        }
        FloatTrack::new(self.times, row / per_key, values, self.interpolation)
            .map_err(|e| e.to_string())
    }
}

/// A map from a name to a float track, validated entry by entry so an error names its entry
/// and the reader's position is still at it.
struct FloatTracksFile<F>(Vec<(String, FloatTrack)>, std::marker::PhantomData<F>);

impl<F> Default for FloatTracksFile<F> {
    fn default() -> Self {
        Self(Vec::new(), std::marker::PhantomData)
    }
}

impl<'de, F: FloatTrackFile> Deserialize<'de> for FloatTracksFile<F> {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct FloatsVisitor<F>(std::marker::PhantomData<F>);
        impl<'de, F: FloatTrackFile> Visitor<'de> for FloatsVisitor<F> {
            type Value = FloatTracksFile<F>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                write!(f, "a map from name to track ({})", F::WHAT)
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
                let mut tracks: Vec<(String, FloatTrack)> = Vec::new();
                while let Some(name) = map.next_key::<String>()? {
                    let raw: F = map.next_value()?;
                    let what = F::WHAT;
                    let track = raw
                        .build()
                        .map_err(|e| de::Error::custom(format!("{what} {name:?}: {e}")))?;
                    if tracks.iter().any(|(n, _)| *n == name) {
                        return Err(de::Error::custom(format!("{what} {name:?} appears twice")));
                    }
                    tracks.push((name, track));
                }
                Ok(FloatTracksFile(tracks, std::marker::PhantomData))
            }
        }
        deserializer.deserialize_map(FloatsVisitor(std::marker::PhantomData))
    }
}

/// A property key as written: one float, or a list of them (a `Vec3`'s three, a colour's
/// four in linear RGBA).
#[derive(Deserialize)]
#[serde(untagged)]
enum PropertyValue {
    One(f32),
    Many(Vec<f32>),
}

/// A property track as written: the entity, the component and the field it animates, and its
/// keys: `values`, or for a `Quat` field `rotations` authored as the joints' are.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PropertyFile {
    entity: String,
    component: String,
    field: String,
    times: Vec<f32>,
    #[serde(default)]
    values: Vec<PropertyValue>,
    #[serde(default)]
    rotations: Vec<RotationKey>,
    #[serde(default)]
    interpolation: Vec3Interpolation,
}

impl PropertyFile {
    /// The path and its track: rotations as `x, y, z, w`, each in the hemisphere of the one
    /// before (so their lerp is the short way).
    fn build(self) -> Result<(PropertyPath, FloatTrack), String> {
        let path = PropertyPath {
            entity: self.entity,
            component: self.component,
            field: self.field,
        };
        let (width, floats) = if self.rotations.is_empty() {
            let (width, floats) = flatten_keys(self.values.iter().map(|value| match value {
                PropertyValue::One(v) => std::slice::from_ref(v),
                PropertyValue::Many(v) => v.as_slice(),
            }))?;
            // No keys at all: one float a key, as the track's own check then reports.
            (width.max(1), floats)
        } else {
            let mut floats = Vec::with_capacity(self.rotations.len() * 4);
            let mut previous: Option<Quat> = None;
            for (key, rotation) in self.rotations.iter().enumerate() {
                let q = rotation
                    .to_quat()
                    .map_err(|e| format!("rotation {key}: {e}"))?;
                let q = match previous {
                    Some(p) if p.dot(q) < 0.0 => -q,
                    _ => q,
                };
                previous = Some(q);
                floats.extend([q.x, q.y, q.z, q.w]);
            }
            (4, floats)
        };
        let track = FloatTrack::new(self.times, width, floats, self.interpolation)
            .map_err(|e| e.to_string())?;
        Ok((path, track))
    }
}

/// The `properties` list, each entry built (and checked) as it is read, so an error names
/// it and the reader's position is still at it.
#[derive(Default)]
struct PropertiesFile(Vec<(PropertyPath, FloatTrack)>);

impl<'de> Deserialize<'de> for PropertiesFile {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct PropertiesVisitor;
        impl<'de> Visitor<'de> for PropertiesVisitor {
            type Value = PropertiesFile;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a list of property tracks")
            }
            fn visit_seq<A: de::SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
                let mut built = Vec::new();
                while let Some(raw) = seq.next_element::<PropertyFile>()? {
                    let named = format!("{}.{} of {:?}", raw.component, raw.field, raw.entity);
                    let track = raw
                        .build()
                        .map_err(|e| de::Error::custom(format!("property {named}: {e}")))?;
                    built.push(track);
                }
                Ok(PropertiesFile(built))
            }
        }
        deserializer.deserialize_seq(PropertiesVisitor)
    }
}

/// Seconds that must be finite and not negative.
struct Seconds(f32);

impl<'de> Deserialize<'de> for Seconds {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let value = f32::deserialize(deserializer)?;
        if value.is_finite() && value >= 0.0 {
            Ok(Self(value))
        } else {
            Err(de::Error::custom(format!(
                "expected a time of 0 or more seconds, found {value}"
            )))
        }
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct MarkerFile {
    name: String,
    time: Seconds,
    #[serde(default)]
    payload: Option<ron::Value>,
    #[serde(default)]
    on: Option<String>,
    #[serde(default)]
    event: Option<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ClipFile {
    #[serde(default)]
    duration: Option<Seconds>,
    #[serde(default)]
    markers: Vec<MarkerFile>,
    #[serde(default)]
    root_motion: Option<String>,
    tracks: TracksFile,
    #[serde(default)]
    curves: FloatTracksFile<CurveFile>,
    #[serde(default)]
    morph_weights: FloatTracksFile<MorphWeightsFile>,
    #[serde(default)]
    properties: PropertiesFile,
}

/// RON as this crate reads it: optional fields may be written bare (`duration: 1.0`, not
/// `duration: Some(1.0)`; `Some(…)` still works).
fn ron_options() -> ron::Options {
    ron::Options::default().with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME)
}

/// `text` read as a `T` with this crate's RON options; a malformed text is an error at its
/// file (`path`), line and column: what every RON format of the plugin starts with.
pub(crate) fn parse_ron<T: serde::de::DeserializeOwned>(
    text: &str,
    path: &str,
) -> Result<T, ClipFormatError> {
    ron_options().from_str(text).map_err(|e| ron_error(path, e))
}

/// A RON reader's error as a located [`ClipFormatError`].
fn ron_error(path: &str, e: ron::error::SpannedError) -> ClipFormatError {
    ClipFormatError {
        path: path.to_owned(),
        line: e.span.start.line,
        column: e.span.start.col,
        message: e.code.to_string(),
    }
}

/// An error about a name in `text` (a marker, a joint), located at its first quoted
/// occurrence: the reader has no position for checks made after reading.
pub(crate) fn error_at_name(
    text: &str,
    path: &str,
    name: &str,
    message: String,
) -> ClipFormatError {
    let quoted = format!("\"{name}\"");
    error_at_offset(text, path, text.find(&quoted).unwrap_or(0), message)
}

/// An error at byte `offset` of `text`, located by its line and column.
pub(crate) fn error_at_offset(
    text: &str,
    path: &str,
    offset: usize,
    message: String,
) -> ClipFormatError {
    let (line, column) = line_and_column(text, offset);
    ClipFormatError {
        path: path.to_owned(),
        line,
        column,
        message,
    }
}

/// The 1-based line and column of byte `offset` in `text`.
fn line_and_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before
        .rfind('\n')
        .map_or(before.len(), |nl| before.len() - nl - 1)
        + 1;
    (line, column)
}

impl KeyframeClip {
    /// Reads a clip from the `*.qanim.ron` format; `path` only names the file in errors.
    ///
    /// ```ron
    /// (
    ///     duration: 1.0,                       // optional: else the longest track's
    ///     root_motion: "hips",                 // optional: the joint whose ground travel and
    ///                                          // turn move the root (its track kept in place)
    ///     markers: [
    ///         (name: "left_foot_down", time: 0.0),
    ///         // optional: a payload (any RON value), the joint it fires on, and a
    ///         // registered event type the payload is built into
    ///         (name: "step", time: 0.5, payload: (foot: "left"), on: "left_foot",
    ///          event: "Footstep"),
    ///     ],
    ///     tracks: {
    ///         "left_knee": (
    ///             times: [0.0, 0.5, 1.0],
    ///             rotations: [
    ///                 Euler(order: ZYX, degrees: (0.0, 0.0, 5.0)),
    ///                 AxisAngle(axis: (1.0, 0.0, 0.0), degrees: 60.0),
    ///                 Quat(1.0, 0.0, 0.0, 0.0),   // w, x, y, z
    ///             ],
    ///             interpolation: Slerp,            // optional: Step, Nlerp, Slerp (default),
    ///                                              // FastSlerp, Squad, CubicSpline
    ///         ),
    ///         "hips": (
    ///             times: [0.0],
    ///             rotations: [Quat(1.0, 0.0, 0.0, 0.0)],
    ///             translation: (times: [0.0, 1.0], values: [(0.0, 0.9, 0.0), (0.0, 0.92, 0.0)]),
    ///             scale: (times: [0.0, 1.0], values: [(1.0, 1.0, 1.0), (1.0, 1.1, 1.0)]),
    ///         ),
    ///     },
    ///     curves: {                            // optional: named floats for game code
    ///         "left_foot_ik": (times: [0.0, 0.5], values: [1.0, 0.0]),
    ///     },                                   // (interpolation: Step, Linear, CubicSpline)
    ///     morph_weights: {                     // optional: an entity's morph targets
    ///         "face": (times: [0.0, 1.0], values: [[0.0, 1.0], [1.0, 0.0]]),
    ///     },
    ///     properties: [                        // optional: any component's field
    ///         (entity: "lamp", component: "PointLight", field: "intensity",
    ///          times: [0.0, 1.0], values: [800.0, 1200.0]),
    ///         (entity: "door", component: "Transform", field: "rotation",
    ///          times: [0.0, 1.0], rotations: [Euler(order: YXZ, degrees: (0.0, 0.0, 0.0)),
    ///                                          Euler(order: YXZ, degrees: (80.0, 0.0, 0.0))]),
    ///     ],
    /// )
    /// ```
    ///
    /// # Errors
    /// [`ClipFormatError`] with line and column for malformed RON, unknown fields, and keys
    /// that fail [`RotationTrack::new`] or [`FloatTrack::new`] (which name the key), for a marker after the
    /// clip's end, and for a `root_motion` joint without a track.
    pub fn from_ron_str(text: &str, path: &str) -> Result<Self, ClipFormatError> {
        Self::from_ron_str_checked(text, path, None)
    }

    /// [`from_ron_str`](Self::from_ron_str), each property track's component, field and
    /// value type checked against `registry` where given (the asset loader gives the app's):
    /// one that is not registered, has no such field, is not an `f32`, `Vec3`, `Quat` or
    /// `Color`, or whose keys are not as wide as its type, is refused at its line and column.
    ///
    /// # Errors
    /// As [`from_ron_str`](Self::from_ron_str), and those.
    pub fn from_ron_str_checked(
        text: &str,
        path: &str,
        registry: Option<&TypeRegistry>,
    ) -> Result<Self, ClipFormatError> {
        let (clip, root_motion) = Self::read_as_authored(text, path, registry)?;
        Self::played_from(clip, root_motion.as_deref(), text, path)
    }

    /// The clip [`read_as_authored`](Self::read_as_authored) gave, as a player loads it: the
    /// root motion taken out of its `root_motion` joint's track; where that fails, an error at
    /// the joint's name in `text` (read from `path`).
    pub(crate) fn played_from(
        authored: Self,
        root_motion: Option<&str>,
        text: &str,
        path: &str,
    ) -> Result<Self, ClipFormatError> {
        match root_motion {
            Some(joint) => authored
                .with_root_motion_from(joint)
                .map_err(|e| error_at_name(text, path, joint, e.to_string())),
            None => Ok(authored),
        }
    }

    /// [`from_ron_str_checked`](Self::from_ron_str_checked) up to the root motion: the clip
    /// with every track as the file has it (its `root_motion` joint's travel left in), and
    /// that joint's name. What an editor poses and keys, where a player takes the travel out.
    pub(crate) fn read_as_authored(
        text: &str,
        path: &str,
        registry: Option<&TypeRegistry>,
    ) -> Result<(Self, Option<String>), ClipFormatError> {
        let file: ClipFile = parse_ron(text, path)?;
        let mut clip = KeyframeClip::new();
        for (name, track) in file.tracks.0 {
            clip = clip.with_track(name, track);
        }
        for (name, track) in file.curves.0 {
            clip = clip.with_curve(CurveTarget::Curve(name), track);
        }
        for (name, track) in file.morph_weights.0 {
            clip = clip.with_curve(CurveTarget::MorphWeights(name), track);
        }
        for (property, track) in file.properties.0 {
            if let Some(registry) = registry {
                let resolved = resolve_property(registry, &property.component, &property.field)
                    .and_then(|r| {
                        let (need, have) = (r.kind.width(), track.width());
                        (need == have).then_some(r).ok_or_else(|| {
                            format!(
                                "{}.{} takes {need} floats a key ({:?}); its keys have {have}",
                                property.component, property.field, r.kind
                            )
                        })
                    });
                if let Err(why) = resolved {
                    let message = format!("property of {:?}: {why}", property.entity);
                    return Err(error_at_name(text, path, &property.field, message));
                }
            }
            clip = clip.with_curve(CurveTarget::Property(property), track);
        }
        if let Some(Seconds(duration)) = file.duration {
            clip = clip.with_duration(duration);
        }
        for marker in file.markers {
            if marker.time.0 > clip.duration() {
                let message = format!(
                    "marker {:?} at {} s is after the clip's end at {} s",
                    marker.name,
                    marker.time.0,
                    clip.duration()
                );
                return Err(error_at_name(text, path, &marker.name, message));
            }
            let mut with = ClipMarker::new(marker.name, marker.time.0);
            with.payload = marker.payload.map(Arc::new);
            with.on = marker.on;
            with.event = marker.event;
            clip = clip.with_clip_marker(with);
        }
        Ok((clip, file.root_motion))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_and_column_are_one_based() {
        assert_eq!(line_and_column("ab\ncd", 0), (1, 1));
        assert_eq!(line_and_column("ab\ncd", 4), (2, 2));
    }
}
