//! A joint's rotation over time.

use super::error::TrackError;
use super::hermite::{finite_difference_tangents, hermite, join_cubic_layout, split_cubic_layout};
use super::interpolation::Interpolation;
use super::key_times::TrackCursor;
use super::key_times::{KeyTimes, Segment};
use crate::math::Quat;
use crate::math::interpolate::squad_controls;

/// Rotation keys at strictly increasing times, sampled with one [`Interpolation`] mode.
///
/// Built only through [`new`](Self::new), which validates: keys are unit, and (except for
/// `CubicSpline`, whose curve would change) consecutive keys have a non-negative dot product,
/// so every segment takes the short arc. Immutable afterwards, so one track can be shared by
/// every skeleton that plays it.
#[derive(Clone, Debug, PartialEq)]
pub struct RotationTrack {
    times: KeyTimes,
    keys: Vec<Quat>,
    /// Per key, `[incoming, outgoing]`: squad control points for `Squad`, glTF in/out tangents
    /// (per second) for `CubicSpline`, empty otherwise.
    tangents: Vec<[Quat; 2]>,
    interpolation: Interpolation,
}

impl RotationTrack {
    /// Validates and builds a track.
    ///
    /// `rotations` holds one quaternion per time, or for [`Interpolation::CubicSpline`] three
    /// per time in glTF's layout `[in-tangent, value, out-tangent]`: anything that converts
    /// into [`Quat`] (with the `glam` feature, glam's and so Bevy's quaternions too). Keys are
    /// normalised and, except for `CubicSpline`, sign-flipped so consecutive keys take the
    /// short arc. Tangents must be finite but may be zero.
    ///
    /// # Errors
    /// [`TrackError`] for no keys, a length that does not fit the times, a non-finite or
    /// non-increasing time, a non-finite value or a zero quaternion, naming the index and value.
    pub fn new<Q: Into<Quat>>(
        times: Vec<f32>,
        rotations: impl IntoIterator<Item = Q>,
        interpolation: Interpolation,
    ) -> Result<Self, TrackError> {
        let rotations: Vec<Quat> = rotations.into_iter().map(Into::into).collect();
        let per_key = if interpolation == Interpolation::CubicSpline {
            3
        } else {
            1
        };
        let expected = times.len() * per_key;
        if times.is_empty() {
            return Err(TrackError::Empty);
        }
        if rotations.len() != expected {
            let (times, values) = (times.len(), rotations.len());
            return Err(TrackError::LengthMismatch {
                times,
                values,
                expected,
            });
        }
        let times = KeyTimes::new(times)?;
        for (index, q) in rotations.iter().enumerate() {
            if !q.is_finite() {
                return Err(TrackError::NonFiniteRotation {
                    index,
                    value: q.to_array(),
                });
            }
        }
        let normalize =
            |(index, q): (usize, Quat)| q.try_normalize().ok_or(TrackError::ZeroRotation { index });
        if interpolation == Interpolation::CubicSpline {
            let (values, tangents) = split_cubic_layout(&rotations);
            let keys = values
                .into_iter()
                .enumerate()
                .map(|(key, q)| normalize((3 * key + 1, q)))
                .collect::<Result<Vec<_>, _>>()?;
            return Ok(Self {
                times,
                keys,
                tangents,
                interpolation,
            });
        }
        let mut keys = rotations
            .into_iter()
            .enumerate()
            .map(normalize)
            .collect::<Result<Vec<_>, _>>()?;
        fold_to_short_arc(&mut keys);
        Ok(Self::from_valid_keys(times, keys, interpolation))
    }

    /// Builds the derived data of a mode from unit, short-arc keys.
    pub(super) fn from_valid_keys(
        times: KeyTimes,
        keys: Vec<Quat>,
        interpolation: Interpolation,
    ) -> Self {
        let tangents = match interpolation {
            Interpolation::Squad => squad_tangents(times.as_slice(), &keys),
            Interpolation::CubicSpline => finite_difference_tangents(times.as_slice(), &keys),
            _ => Vec::new(),
        };
        Self {
            times,
            keys,
            tangents,
            interpolation,
        }
    }

    /// The same keys sampled with another mode. Switching to `CubicSpline` from a mode without
    /// tangents derives them by finite differences (a Catmull–Rom-like curve); switching away
    /// from `CubicSpline` drops the authored tangents and re-folds signs for the short arc.
    #[must_use]
    pub fn with_interpolation(&self, interpolation: Interpolation) -> Self {
        if interpolation == self.interpolation {
            return self.clone();
        }
        let mut keys = self.keys.clone();
        if interpolation != Interpolation::CubicSpline {
            fold_to_short_arc(&mut keys);
        }
        Self::from_valid_keys(self.times.clone(), keys, interpolation)
    }

    /// The rotation at time `t`: the first key's before it (or for NaN), the last key's after
    /// the last key, otherwise interpolated. O(log n) by binary search; for playback prefer
    /// [`sample_with_cursor`](Self::sample_with_cursor).
    #[inline]
    #[must_use]
    pub fn sample(&self, t: f32) -> Quat {
        self.evaluate(self.times.locate(t))
    }

    /// [`sample`](Self::sample), searching from `cursor` first and leaving it at the segment
    /// found: O(1) amortised when successive times move monotonically, as in playback.
    #[inline]
    #[must_use]
    pub fn sample_with_cursor(&self, t: f32, cursor: &mut TrackCursor) -> Quat {
        self.evaluate(self.times.locate_with_cursor(t, cursor))
    }

    #[inline]
    fn evaluate(&self, segment: Segment) -> Quat {
        evaluate_rotation(&self.keys, &self.tangents, self.interpolation, segment)
    }

    /// Per key `[incoming, outgoing]` control points (Squad) or tangents (CubicSpline); empty
    /// for the other modes.
    #[inline]
    pub(super) fn tangents(&self) -> &[[Quat; 2]] {
        &self.tangents
    }

    /// The time of the last key: how long the track takes when played from time 0.
    #[inline]
    #[must_use]
    pub fn duration(&self) -> f32 {
        self.times.last()
    }

    /// The key times, strictly increasing.
    #[inline]
    #[must_use]
    pub fn times(&self) -> &[f32] {
        self.times.as_slice()
    }

    /// The key rotations, unit, one per time (for `CubicSpline` the values without tangents).
    #[inline]
    #[must_use]
    pub fn keys(&self) -> &[Quat] {
        &self.keys
    }

    /// The number of keys, at least 1.
    #[inline]
    #[must_use]
    pub fn len(&self) -> usize {
        self.keys.len()
    }

    /// Always `false`: a track has at least one key. (Here for the `len`/`is_empty` pair.)
    #[inline]
    #[must_use]
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The interpolation mode.
    #[inline]
    #[must_use]
    pub fn interpolation(&self) -> Interpolation {
        self.interpolation
    }

    /// The rotations in the layout [`new`](Self::new) takes: with `CubicSpline`,
    /// `[in, value, out]` per key; otherwise the keys. `new(times().to_vec(), to_values(),
    /// interpolation())` rebuilds an equal track.
    #[must_use]
    pub fn to_values(&self) -> Vec<Quat> {
        match self.interpolation {
            Interpolation::CubicSpline => join_cubic_layout(&self.keys, &self.tangents),
            _ => self.keys.clone(),
        }
    }
}

/// The rotation of a located `segment` of `keys` in a mode: the one formula behind
/// [`RotationTrack`] and the packed [`TrackSet`](super::TrackSet), so the two agree exactly.
/// `tangents` holds per key `[incoming, outgoing]` for `Squad` and `CubicSpline`.
#[inline]
pub(super) fn evaluate_rotation(
    keys: &[Quat],
    tangents: &[[Quat; 2]],
    interpolation: Interpolation,
    segment: Segment,
) -> Quat {
    let (i, u, span) = match segment {
        Segment::Key(i) => return keys[i],
        Segment::Between {
            index,
            fraction,
            span,
        } => (index, fraction, span),
    };
    let (q0, q1) = (keys[i], keys[i + 1]);
    match interpolation {
        Interpolation::Step => q0,
        Interpolation::Nlerp => q0.nlerp(q1, u),
        Interpolation::Slerp => q0.slerp(q1, u),
        Interpolation::FastSlerp => q0.fast_slerp(q1, u),
        Interpolation::Squad => {
            let (outgoing, incoming) = (tangents[i][1], tangents[i + 1][0]);
            q0.squad(q1, outgoing, incoming, u)
        }
        Interpolation::CubicSpline => {
            let (out0, in1) = (tangents[i][1], tangents[i + 1][0]);
            hermite(q0, out0, q1, in1, u, span)
                .try_normalize()
                .unwrap_or(if u < 0.5 { q0 } else { q1 })
        }
    }
}

/// Negates keys where needed so that each has a non-negative dot product with the one before:
/// every segment then takes the short arc (q and −q are the same rotation).
fn fold_to_short_arc(keys: &mut [Quat]) {
    for i in 1..keys.len() {
        if keys[i - 1].dot(keys[i]) < 0.0 {
            keys[i] = -keys[i];
        }
    }
}

/// Squad's `[incoming, outgoing]` control points for every key (see `squad_controls`). An end
/// key is its own missing neighbour, mirrored in time, which is Shoemake's end condition
/// (`squad_tangent(q₀, q₀, q₁)`).
fn squad_tangents(times: &[f32], keys: &[Quat]) -> Vec<[Quat; 2]> {
    let n = keys.len();
    if n < 2 {
        return keys.iter().map(|&k| [k, k]).collect();
    }
    (0..n)
        .map(|i| {
            let (prev, next) = (i.saturating_sub(1), (i + 1).min(n - 1));
            let h_next = times[next] - times[i];
            let h_prev = times[i] - times[prev];
            let (h_prev, h_next) = match (i == 0, i == n - 1) {
                (true, _) => (h_next, h_next),
                (_, true) => (h_prev, h_prev),
                _ => (h_prev, h_next),
            };
            let (incoming, outgoing) =
                squad_controls(keys[prev], keys[i], keys[next], h_prev, h_next);
            [incoming, outgoing]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Vec3;

    fn about_z(deg: f32) -> Quat {
        Quat::from_axis_angle(Vec3::Z, deg.to_radians())
    }

    #[test]
    fn every_error_names_what_and_where() {
        use Interpolation::*;
        let q = Quat::IDENTITY;
        assert_eq!(
            RotationTrack::new(vec![], Vec::<Quat>::new(), Slerp),
            Err(TrackError::Empty)
        );
        assert_eq!(
            RotationTrack::new(vec![0.0, 1.0], vec![q], Slerp),
            Err(TrackError::LengthMismatch {
                times: 2,
                values: 1,
                expected: 2
            })
        );
        assert_eq!(
            RotationTrack::new(vec![0.0, 1.0], vec![q, q], CubicSpline),
            Err(TrackError::LengthMismatch {
                times: 2,
                values: 2,
                expected: 6
            })
        );
        let err = RotationTrack::new(vec![0.0, f32::NAN], vec![q, q], Slerp).unwrap_err();
        assert!(matches!(err, TrackError::NonFiniteTime { index: 1, value } if value.is_nan()));
        assert_eq!(err.to_string(), "key time 1 is NaN, not a finite number");
        let err = RotationTrack::new(vec![0.0, 2.0, 1.0], vec![q, q, q], Slerp).unwrap_err();
        assert_eq!(
            err,
            TrackError::NonIncreasingTime {
                index: 2,
                previous: 2.0,
                value: 1.0
            }
        );
        assert_eq!(
            err.to_string(),
            "key time 2 is 1, not after key time 1 (2): times must strictly increase"
        );
        let dup = RotationTrack::new(vec![1.0, 1.0], vec![q, q], Slerp).unwrap_err();
        assert!(matches!(
            dup,
            TrackError::NonIncreasingTime { index: 1, .. }
        ));
        let nan = Quat::new(1.0, f32::INFINITY, 0.0, 0.0);
        assert_eq!(
            RotationTrack::new(vec![0.0, 1.0], vec![q, nan], Slerp),
            Err(TrackError::NonFiniteRotation {
                index: 1,
                value: [1.0, f32::INFINITY, 0.0, 0.0]
            })
        );
        assert_eq!(
            RotationTrack::new(vec![0.0, 1.0], vec![q, Quat::ZERO], Nlerp),
            Err(TrackError::ZeroRotation { index: 1 })
        );
        // In the cubic layout the index is into the flat [in, value, out] list.
        let z = Quat::ZERO;
        assert_eq!(
            RotationTrack::new(vec![0.0, 1.0], vec![z, q, z, z, z, z], CubicSpline),
            Err(TrackError::ZeroRotation { index: 4 })
        );
    }

    #[test]
    fn keys_are_normalised_and_folded_to_the_short_arc() {
        let track = RotationTrack::new(
            vec![0.0, 1.0],
            vec![about_z(0.0) * 2.0, -about_z(90.0)],
            Interpolation::Slerp,
        )
        .unwrap();
        assert_eq!(track.keys()[0], Quat::IDENTITY);
        assert!(track.keys()[1].max_abs_diff(about_z(90.0)) < 1e-7);
        assert!(track.sample(0.5).max_abs_diff(about_z(45.0)) < 1e-6);
    }

    #[test]
    fn sampling_clamps_and_steps() {
        let keys = vec![about_z(0.0), about_z(90.0), about_z(180.0)];
        let track =
            RotationTrack::new(vec![1.0, 2.0, 4.0], keys.clone(), Interpolation::Step).unwrap();
        assert_eq!(track.sample(0.0), keys[0]);
        assert_eq!(track.sample(1.5), keys[0]);
        assert_eq!(track.sample(2.0), track.keys()[1]);
        assert_eq!(track.sample(3.99), track.keys()[1]);
        assert_eq!(track.sample(100.0), track.keys()[2]);
        assert_eq!(track.sample(f32::NAN), keys[0]);
        assert_eq!(track.duration(), 4.0);
        assert_eq!(track.times(), &[1.0, 2.0, 4.0]);
    }
}
