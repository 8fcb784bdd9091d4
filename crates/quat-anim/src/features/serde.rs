//! Serde support for tracks (feature `serde`): a track deserialises only if it would pass
//! `new`, so a loaded track is as valid as a built one.

use crate::math::{Quat, Vec3};

use crate::track::{Interpolation, RotationTrack, Vec3Interpolation, Vec3Track};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// A rotation track as written: the arguments of `RotationTrack::new`.
#[derive(Serialize, Deserialize)]
struct RotationTrackData {
    times: Vec<f32>,
    rotations: Vec<Quat>,
    interpolation: Interpolation,
}

/// A translation track as written: the arguments of `Vec3Track::new`.
#[derive(Serialize, Deserialize)]
struct Vec3TrackData {
    times: Vec<f32>,
    values: Vec<Vec3>,
    interpolation: Vec3Interpolation,
}

impl Serialize for RotationTrack {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        RotationTrackData {
            times: self.times().to_vec(),
            rotations: self.to_values(),
            interpolation: self.interpolation(),
        }
        .serialize(serializer)
    }
}

impl<'de> Deserialize<'de> for RotationTrack {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let data = RotationTrackData::deserialize(deserializer)?;
        RotationTrack::new(data.times, data.rotations, data.interpolation)
            .map_err(serde::de::Error::custom)
    }
}

impl Serialize for Vec3Track {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        Vec3TrackData {
            times: self.times().to_vec(),
            values: self.to_values(),
            interpolation: self.interpolation(),
        }
        .serialize(serializer)
    }
}

impl<'de> Deserialize<'de> for Vec3Track {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let data = Vec3TrackData::deserialize(deserializer)?;
        Vec3Track::new(data.times, data.values, data.interpolation)
            .map_err(serde::de::Error::custom)
    }
}

#[cfg(test)]
mod tests {
    use crate::math::{Quat, Vec3};
    use crate::track::{Interpolation, RotationTrack, Vec3Interpolation, Vec3Track};

    #[test]
    fn tracks_round_trip_through_ron_and_bad_ones_are_refused() {
        let track = RotationTrack::new(
            vec![0.0, 0.5, 1.0],
            vec![
                Quat::IDENTITY,
                Quat::from_axis_angle(Vec3::X, 1.0),
                Quat::from_axis_angle(Vec3::Y, 1.0),
            ],
            Interpolation::Squad,
        )
        .unwrap();
        let text = ron::to_string(&track).unwrap();
        let back: RotationTrack = ron::from_str(&text).unwrap();
        assert_eq!(back, track);

        let translation =
            Vec3Track::new(vec![0.0], vec![Vec3::X], Vec3Interpolation::Step).unwrap();
        let back: Vec3Track = ron::from_str(&ron::to_string(&translation).unwrap()).unwrap();
        assert_eq!(back, translation);

        let unsorted = "(times: [1.0, 0.0], rotations: [(w: 1.0, x: 0.0, y: 0.0, z: 0.0), (w: 1.0, x: 0.0, y: 0.0, z: 0.0)], interpolation: Slerp)";
        let err = ron::from_str::<RotationTrack>(unsorted)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("key time 1 is 0, not after key time 0"),
            "{err}"
        );
    }
}
