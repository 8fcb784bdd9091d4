//! Floats over time, a fixed number per key: a user curve (one), a node's morph-target
//! weights (one per target), any animated field.

use super::error::TrackError;
use super::hermite::hermite;
use super::interpolation::Vec3Interpolation;
use super::key_times::{KeyTimes, Segment, TrackCursor};

/// `width` floats per key at strictly increasing times, interpolated as a
/// [`Vec3Track`](super::Vec3Track) is, component by component: held, lerped, or glTF's
/// `CUBICSPLINE` Hermite curve. Built only through [`new`](Self::new), which validates;
/// immutable afterwards.
#[derive(Clone, Debug, PartialEq)]
pub struct FloatTrack {
    times: KeyTimes,
    width: usize,
    /// `width` values per key, key after key.
    values: Vec<f32>,
    /// For `CubicSpline`, per key `width` in-tangents then `width` out-tangents (per
    /// second); empty otherwise.
    tangents: Vec<f32>,
    interpolation: Vec3Interpolation,
}

impl FloatTrack {
    /// Validates and builds a track of `width` floats a key. `values` holds `width` per time,
    /// key after key, or for [`Vec3Interpolation::CubicSpline`] `3 × width` per time in glTF's
    /// layout: the key's `width` in-tangents, its `width` values, its `width` out-tangents
    /// (tangents per second).
    ///
    /// # Errors
    /// [`TrackError`] for no keys, a width of 0, a length that does not fit the times, a
    /// non-finite or non-increasing time, or a non-finite value, naming the index and value.
    pub fn new(
        times: Vec<f32>,
        width: usize,
        values: Vec<f32>,
        interpolation: Vec3Interpolation,
    ) -> Result<Self, TrackError> {
        if times.is_empty() {
            return Err(TrackError::Empty);
        }
        if width == 0 {
            return Err(TrackError::NoComponents);
        }
        let cubic = interpolation == Vec3Interpolation::CubicSpline;
        let expected = times.len() * width * if cubic { 3 } else { 1 };
        if values.len() != expected {
            return Err(TrackError::LengthMismatch {
                times: times.len(),
                values: values.len(),
                expected,
            });
        }
        let times = KeyTimes::new(times)?;
        if let Some((index, &value)) = values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(TrackError::NonFiniteValue { index, value });
        }
        let (values, tangents) = if cubic {
            let mut plain = Vec::with_capacity(values.len() / 3);
            let mut tangents = Vec::with_capacity(values.len() / 3 * 2);
            for key in values.chunks_exact(3 * width) {
                let (incoming, rest) = key.split_at(width);
                let (value, outgoing) = rest.split_at(width);
                plain.extend_from_slice(value);
                tangents.extend_from_slice(incoming);
                tangents.extend_from_slice(outgoing);
            }
            (plain, tangents)
        } else {
            (values, Vec::new())
        };
        Ok(Self {
            times,
            width,
            values,
            tangents,
            interpolation,
        })
    }

    /// A track of one float a key: a user curve.
    ///
    /// # Errors
    /// As [`new`](Self::new).
    pub fn scalar(
        times: Vec<f32>,
        values: Vec<f32>,
        interpolation: Vec3Interpolation,
    ) -> Result<Self, TrackError> {
        Self::new(times, 1, values, interpolation)
    }

    /// Writes the `width` values at time `t` into `out[..width]`: the first key's before it
    /// (or for NaN), the last key's after the last key, otherwise interpolated. O(1)
    /// amortised in playback from `cursor`. No allocation.
    ///
    /// Contract: `out` holds at least [`width`](Self::width) floats; a shorter one gets as
    /// many as fit.
    #[inline]
    pub fn sample_into(&self, t: f32, cursor: &mut TrackCursor, out: &mut [f32]) {
        let w = self.width;
        let n = w.min(out.len());
        let out = &mut out[..n];
        let (i, u, span) = match self.times.locate_with_cursor(t, cursor) {
            Segment::Key(i) => {
                out.copy_from_slice(&self.values[i * w..i * w + out.len()]);
                return;
            }
            Segment::Between {
                index,
                fraction,
                span,
            } => (index, fraction, span),
        };
        let (a, b) = (&self.values[i * w..], &self.values[(i + 1) * w..]);
        match self.interpolation {
            Vec3Interpolation::Step => out.copy_from_slice(&a[..out.len()]),
            Vec3Interpolation::Linear => {
                for (k, o) in out.iter_mut().enumerate() {
                    *o = a[k] + (b[k] - a[k]) * u;
                }
            }
            Vec3Interpolation::CubicSpline => {
                // Key i's out-tangents and key i + 1's in-tangents.
                let outgoing = &self.tangents[(2 * i + 1) * w..];
                let incoming = &self.tangents[(2 * i + 2) * w..];
                for (k, o) in out.iter_mut().enumerate() {
                    *o = hermite(a[k], outgoing[k], b[k], incoming[k], u, span);
                }
            }
        }
    }

    /// [`sample_into`](Self::sample_into) of a one-float track, or of a wider track's first
    /// value.
    #[must_use]
    pub fn sample_first(&self, t: f32) -> f32 {
        let mut out = [0.0];
        self.sample_into(t, &mut TrackCursor::default(), &mut out);
        out[0]
    }

    /// How many floats each key holds, at least 1.
    #[inline]
    #[must_use]
    pub fn width(&self) -> usize {
        self.width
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

    /// The key values, [`width`](Self::width) per key (for `CubicSpline` without tangents).
    #[inline]
    #[must_use]
    pub fn values(&self) -> &[f32] {
        &self.values
    }

    /// The interpolation mode.
    #[inline]
    #[must_use]
    pub fn interpolation(&self) -> Vec3Interpolation {
        self.interpolation
    }

    /// The values in the layout [`new`](Self::new) takes (with tangents for `CubicSpline`).
    #[must_use]
    pub fn to_values(&self) -> Vec<f32> {
        if self.interpolation != Vec3Interpolation::CubicSpline {
            return self.values.clone();
        }
        let w = self.width;
        let mut out = Vec::with_capacity(self.values.len() * 3);
        for (key, value) in self.values.chunks_exact(w).enumerate() {
            let tangents = &self.tangents[2 * key * w..2 * (key + 1) * w];
            out.extend_from_slice(&tangents[..w]);
            out.extend_from_slice(value);
            out.extend_from_slice(&tangents[w..]);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(track: &FloatTrack, t: f32) -> Vec<f32> {
        let mut out = vec![f32::NAN; track.width()];
        track.sample_into(t, &mut TrackCursor::default(), &mut out);
        out
    }

    #[test]
    fn step_linear_and_cubic_by_hand_two_floats_a_key() {
        let times = vec![0.0, 2.0];
        let linear = FloatTrack::new(
            times.clone(),
            2,
            vec![0.0, 1.0, 4.0, 0.0],
            Vec3Interpolation::Linear,
        )
        .unwrap();
        assert_eq!(at(&linear, 0.5), [1.0, 0.75]);
        assert_eq!(at(&linear, -1.0), [0.0, 1.0]);
        assert_eq!(at(&linear, 9.0), [4.0, 0.0]);
        let step = FloatTrack::new(
            times.clone(),
            2,
            vec![0.0, 1.0, 4.0, 0.0],
            Vec3Interpolation::Step,
        )
        .unwrap();
        assert_eq!(at(&step, 1.999), [0.0, 1.0]);
        assert_eq!(at(&step, 2.0), [4.0, 0.0]);
        // Per key: in-tangents (2), values (2), out-tangents (2). Halfway (u = ½) over a
        // 2 s span the Hermite basis is ½, ⅛·span, ½, −⅛·span: 0.5·0 + 0.25·1 + 0.5·4 −
        // 0.25·3 = 1.5 for the first float; the second has no tangents: 0.5·1 + 0.5·0.
        let cubic = FloatTrack::new(
            times,
            2,
            vec![9.0, 9.0, 0.0, 1.0, 1.0, 0.0, 3.0, 0.0, 4.0, 0.0, 9.0, 9.0],
            Vec3Interpolation::CubicSpline,
        )
        .unwrap();
        assert_eq!(at(&cubic, 1.0), [1.5, 0.5]);
        assert_eq!(cubic.values(), [0.0, 1.0, 4.0, 0.0]);
        assert_eq!(
            cubic.to_values(),
            [9.0, 9.0, 0.0, 1.0, 1.0, 0.0, 3.0, 0.0, 4.0, 0.0, 9.0, 9.0]
        );
    }

    #[test]
    fn bad_keys_are_refused_naming_what() {
        let linear = Vec3Interpolation::Linear;
        assert_eq!(
            FloatTrack::new(vec![], 1, vec![], linear),
            Err(TrackError::Empty)
        );
        assert_eq!(
            FloatTrack::new(vec![0.0], 0, vec![], linear),
            Err(TrackError::NoComponents)
        );
        assert_eq!(
            FloatTrack::new(vec![0.0, 1.0], 2, vec![0.0; 3], linear),
            Err(TrackError::LengthMismatch {
                times: 2,
                values: 3,
                expected: 4
            })
        );
        assert!(matches!(
            FloatTrack::scalar(vec![0.0, 1.0], vec![0.0, f32::NAN], linear),
            Err(TrackError::NonFiniteValue { index: 1, value }) if value.is_nan()
        ));
        assert!(matches!(
            FloatTrack::scalar(vec![1.0, 0.0], vec![0.0, 1.0], linear),
            Err(TrackError::NonIncreasingTime { index: 1, .. })
        ));
    }
}
