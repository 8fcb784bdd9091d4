//! A joint's translation over time.

use super::error::TrackError;
use super::hermite::{hermite, join_cubic_layout, split_cubic_layout};
use super::interpolation::Vec3Interpolation;
use super::key_times::TrackCursor;
use super::key_times::{KeyTimes, Segment};
use crate::math::Vec3;

/// Translation (or any 3-vector) keys at strictly increasing times. Built only through
/// [`new`](Self::new), which validates; immutable afterwards.
#[derive(Clone, Debug, PartialEq)]
pub struct Vec3Track {
    times: KeyTimes,
    values: Vec<Vec3>,
    /// Per key `[in, out]` tangents (per second) for `CubicSpline`, empty otherwise.
    tangents: Vec<[Vec3; 2]>,
    interpolation: Vec3Interpolation,
}

impl Vec3Track {
    /// Validates and builds a track. `values` holds one vector per time, or for
    /// [`Vec3Interpolation::CubicSpline`] three per time: `[in-tangent, value, out-tangent]`,
    /// as anything that converts into [`Vec3`] (with the `glam` feature, glam's and so Bevy's
    /// vectors too).
    ///
    /// # Errors
    /// [`TrackError`] for no keys, a length that does not fit the times, a non-finite or
    /// non-increasing time, or a non-finite value, naming the index and value.
    pub fn new<V: Into<Vec3>>(
        times: Vec<f32>,
        values: impl IntoIterator<Item = V>,
        interpolation: Vec3Interpolation,
    ) -> Result<Self, TrackError> {
        let values: Vec<Vec3> = values.into_iter().map(Into::into).collect();
        let per_key = if interpolation == Vec3Interpolation::CubicSpline {
            3
        } else {
            1
        };
        let expected = times.len() * per_key;
        if times.is_empty() {
            return Err(TrackError::Empty);
        }
        if values.len() != expected {
            let (times, values) = (times.len(), values.len());
            return Err(TrackError::LengthMismatch {
                times,
                values,
                expected,
            });
        }
        let times = KeyTimes::new(times)?;
        if let Some((index, v)) = values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(TrackError::NonFiniteTranslation {
                index,
                value: v.to_array(),
            });
        }
        let (values, tangents) = if interpolation == Vec3Interpolation::CubicSpline {
            split_cubic_layout(&values)
        } else {
            (values, Vec::new())
        };
        Ok(Self {
            times,
            values,
            tangents,
            interpolation,
        })
    }

    /// The value at time `t`: the first key's before it (or for NaN), the last key's after the
    /// last key, otherwise interpolated. O(log n).
    #[inline]
    #[must_use]
    pub fn sample(&self, t: f32) -> Vec3 {
        self.evaluate(self.times.locate(t))
    }

    /// [`sample`](Self::sample), searching from `cursor` first: O(1) amortised in playback.
    #[inline]
    #[must_use]
    pub fn sample_with_cursor(&self, t: f32, cursor: &mut TrackCursor) -> Vec3 {
        self.evaluate(self.times.locate_with_cursor(t, cursor))
    }

    #[inline]
    fn evaluate(&self, segment: Segment) -> Vec3 {
        evaluate_vec3(&self.values, &self.tangents, self.interpolation, segment)
    }

    /// Per key `[in, out]` tangents for `CubicSpline`; empty otherwise.
    #[inline]
    pub(super) fn tangents(&self) -> &[[Vec3; 2]] {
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

    /// The key values, one per time (for `CubicSpline` without tangents).
    #[inline]
    #[must_use]
    pub fn values(&self) -> &[Vec3] {
        &self.values
    }

    /// The number of keys, at least 1.
    #[inline]
    #[must_use]
    pub fn len(&self) -> usize {
        self.values.len()
    }

    /// Always `false`: a track has at least one key.
    #[inline]
    #[must_use]
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The interpolation mode.
    #[inline]
    #[must_use]
    pub fn interpolation(&self) -> Vec3Interpolation {
        self.interpolation
    }

    /// The values in the layout [`new`](Self::new) takes (with tangents for `CubicSpline`).
    #[must_use]
    pub fn to_values(&self) -> Vec<Vec3> {
        match self.interpolation {
            Vec3Interpolation::CubicSpline => join_cubic_layout(&self.values, &self.tangents),
            _ => self.values.clone(),
        }
    }
}

/// The value of a located `segment` of `values` in a mode: shared by [`Vec3Track`] and the
/// packed [`TrackSet`](super::TrackSet). `tangents` holds per key `[in, out]` for
/// `CubicSpline`.
#[inline]
pub(super) fn evaluate_vec3(
    values: &[Vec3],
    tangents: &[[Vec3; 2]],
    interpolation: Vec3Interpolation,
    segment: Segment,
) -> Vec3 {
    let (i, u, span) = match segment {
        Segment::Key(i) => return values[i],
        Segment::Between {
            index,
            fraction,
            span,
        } => (index, fraction, span),
    };
    let (v0, v1) = (values[i], values[i + 1]);
    match interpolation {
        Vec3Interpolation::Step => v0,
        Vec3Interpolation::Linear => v0.lerp(v1, u),
        Vec3Interpolation::CubicSpline => {
            hermite(v0, tangents[i][1], v1, tangents[i + 1][0], u, span)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_step_and_cubic_by_hand() {
        let v = |x: f32| Vec3::new(x, 0.0, 0.0);
        let linear = Vec3Track::new(
            vec![0.0, 2.0],
            vec![v(0.0), v(4.0)],
            Vec3Interpolation::Linear,
        )
        .unwrap();
        assert_eq!(linear.sample(0.5), v(1.0));
        assert_eq!(linear.sample(-1.0), v(0.0));
        assert_eq!(linear.sample(3.0), v(4.0));
        let step = Vec3Track::new(
            vec![0.0, 2.0],
            vec![v(0.0), v(4.0)],
            Vec3Interpolation::Step,
        )
        .unwrap();
        assert_eq!(step.sample(1.9), v(0.0));
        // x(t) = t² on [0, 2]: tangents 0 and 4 per second.
        let cubic = Vec3Track::new(
            vec![0.0, 2.0],
            vec![v(0.0), v(0.0), v(0.0), v(4.0), v(4.0), v(4.0)],
            Vec3Interpolation::CubicSpline,
        )
        .unwrap();
        assert!(cubic.sample(1.0).max_abs_diff(v(1.0)) < 1e-6);
        assert!(cubic.sample(1.5).max_abs_diff(v(2.25)) < 1e-6);
        assert_eq!(cubic.to_values().len(), 6);
    }

    #[test]
    fn bad_translations_are_named() {
        let bad = Vec3::new(0.0, f32::NAN, 0.0);
        let err = Vec3Track::new(
            vec![0.0, 1.0],
            vec![Vec3::ZERO, bad],
            Vec3Interpolation::Linear,
        )
        .unwrap_err();
        assert!(matches!(
            err,
            TrackError::NonFiniteTranslation { index: 1, .. }
        ));
        assert_eq!(
            Vec3Track::new(vec![], Vec::<Vec3>::new(), Vec3Interpolation::Step),
            Err(TrackError::Empty)
        );
    }
}
