//! Why a track could not be built.

/// What is wrong with the keys given to [`RotationTrack::new`](crate::RotationTrack::new) or
/// [`Vec3Track::new`](crate::Vec3Track::new): the first fault found, with its index into the
/// slice that was passed in and the offending value.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TrackError {
    /// No keys at all.
    #[error("a track needs at least one key; none were given")]
    Empty,
    /// The number of values does not fit the number of times (for `CubicSpline`, three values
    /// per key: in-tangent, value, out-tangent).
    #[error("{values} values for {times} key times; expected {expected}")]
    LengthMismatch {
        /// How many key times were given.
        times: usize,
        /// How many values were given.
        values: usize,
        /// How many values those times need.
        expected: usize,
    },
    /// A key time that is NaN or infinite.
    #[error("key time {index} is {value}, not a finite number")]
    NonFiniteTime {
        /// The index into `times`.
        index: usize,
        /// The value found there.
        value: f32,
    },
    /// A key time not strictly after the one before it (unsorted or duplicated).
    #[error("key time {index} is {value}, not after key time {} ({previous}): times must strictly increase", .index - 1)]
    NonIncreasingTime {
        /// The index into `times`.
        index: usize,
        /// The time before it.
        previous: f32,
        /// The value found there.
        value: f32,
    },
    /// A rotation (or rotation tangent) with a NaN or infinite component.
    #[error("rotation value {index} is {value:?} ([w, x, y, z]), which is not finite")]
    NonFiniteRotation {
        /// The index into the rotations given.
        index: usize,
        /// The value found there, `[w, x, y, z]`.
        value: [f32; 4],
    },
    /// A rotation key that is the zero quaternion, which is no rotation and cannot be
    /// normalised.
    #[error("rotation value {index} is the zero quaternion, which is no rotation")]
    ZeroRotation {
        /// The index into the rotations given.
        index: usize,
    },
    /// A float track's key with no floats ([`FloatTrack::new`](crate::FloatTrack::new)'s
    /// width 0).
    #[error("a float track needs at least one float a key; its width is 0")]
    NoComponents,
    /// A float track's value (or tangent) that is NaN or infinite.
    #[error("value {index} is {value}, not a finite number")]
    NonFiniteValue {
        /// The index into the values given.
        index: usize,
        /// The value found there.
        value: f32,
    },
    /// A translation (or translation tangent) with a NaN or infinite component.
    #[error("translation value {index} is {value:?}, which is not finite")]
    NonFiniteTranslation {
        /// The index into the values given.
        index: usize,
        /// The value found there, `[x, y, z]`.
        value: [f32; 3],
    },
}
