//! The times a compressed clip is sampled at: every key time of its source (so each source
//! key is a sample), evenly spaced ones stored as a start and a step.

use crate::track::{Segment, TrackCursor, locate_with_cursor};

/// Sample times, strictly increasing, at least one.
#[derive(Clone, Debug, PartialEq)]
pub(super) enum SampleTimes {
    /// `count` times `start + i · step`.
    Even {
        /// The first time.
        start: f32,
        /// The spacing, > 0 (any value for one time).
        step: f32,
        /// How many.
        count: u32,
    },
    /// Any strictly increasing times.
    Listed(Vec<f32>),
}

/// How far a time may sit from the even grid and still count as on it, in units of the
/// float spacing at its size: a few roundings, as a take's `frame × frame_time` and the
/// grid's `start + step · i` differ. More would move a key, and a stepped channel's jump
/// with it.
const EVEN_ULPS: f32 = 8.0;

impl SampleTimes {
    /// `times` (strictly increasing, at least one), as an even grid where each lies within
    /// [`EVEN_ULPS`] roundings of one, or (`exact`: where a channel steps, whose jump must
    /// stay on its key) is one.
    pub(super) fn new(times: Vec<f32>, exact: bool) -> Self {
        let count = times.len();
        let (first, last) = (times[0], times[count - 1]);
        if count == 1 {
            return Self::Even {
                start: first,
                step: 1.0,
                count: 1,
            };
        }
        let step = (last - first) / (count - 1) as f32;
        let even = step > 0.0
            && times.iter().enumerate().all(|(i, &t)| {
                let even = first + step * i as f32;
                let tolerance = if exact { 0.0 } else { EVEN_ULPS };
                (t - even).abs() <= tolerance * f32::EPSILON * t.abs().max(step)
            });
        match u32::try_from(count) {
            Ok(count) if even => Self::Even {
                start: first,
                step,
                count,
            },
            _ => Self::Listed(times),
        }
    }

    /// How many times.
    #[inline]
    pub(super) fn len(&self) -> usize {
        match self {
            Self::Even { count, .. } => *count as usize,
            Self::Listed(times) => times.len(),
        }
    }

    /// Time `i` (below [`len`](Self::len)).
    #[inline(always)]
    pub(super) fn time(&self, i: usize) -> f32 {
        match self {
            Self::Even { start, step, .. } => start + step * i as f32,
            Self::Listed(times) => times[i],
        }
    }

    /// The last time.
    pub(super) fn last(&self) -> f32 {
        self.time(self.len() - 1)
    }

    /// Where `t` falls: on (or before the first, after the last, or NaN: clamped to) a
    /// sample, or between two, as key times' search says; even times by one division,
    /// listed ones from the cursor.
    #[inline(always)]
    pub(super) fn locate(&self, t: f32, cursor: &mut TrackCursor) -> Segment {
        match self {
            Self::Listed(times) => locate_with_cursor(times, t, cursor),
            Self::Even { start, step, count } => {
                let last = *count as usize - 1;
                if t <= *start || t.is_nan() || last == 0 {
                    return Segment::Key(0);
                }
                if t >= self.time(last) {
                    return Segment::Key(last);
                }
                // The division's rounding can land one off; the times themselves decide.
                let mut index = (((t - start) / step) as usize).min(last - 1);
                while index > 0 && self.time(index) > t {
                    index -= 1;
                }
                while index + 1 < last && self.time(index + 1) <= t {
                    index += 1;
                }
                let at = self.time(index);
                if t == at {
                    return Segment::Key(index);
                }
                let span = self.time(index + 1) - at;
                Segment::Between {
                    index,
                    fraction: (t - at) / span,
                    span,
                }
            }
        }
    }

    /// Bytes of a file's times: a kind, then a start, a step and a count, or a count and a
    /// time each.
    pub(super) fn byte_size(&self) -> usize {
        match self {
            Self::Even { .. } => 1 + 12,
            Self::Listed(times) => 1 + 4 + 4 * times.len(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn even_times_are_a_start_and_a_step_and_locate_as_listed_ones_do() {
        let times: Vec<f32> = (0..40).map(|i| i as f32 * 0.008_333_3).collect();
        let even = SampleTimes::new(times.clone(), false);
        assert!(matches!(even, SampleTimes::Even { count: 40, .. }));
        let listed = SampleTimes::Listed(times.clone());
        let (mut a, mut b) = (TrackCursor::START, TrackCursor::START);
        for t in [-1.0, 0.0, 0.004, 0.1, 0.05, 0.3249, 0.325, 1.0, f32::NAN] {
            let (x, y) = (even.locate(t, &mut a), listed.locate(t, &mut b));
            match (x, y) {
                (Segment::Key(i), Segment::Key(j)) => assert!(i == j, "{t}: {i} {j}"),
                (
                    Segment::Between {
                        index: i,
                        fraction: f,
                        ..
                    },
                    Segment::Between {
                        index: j,
                        fraction: g,
                        ..
                    },
                ) => assert!(i == j && (f - g).abs() < 1e-3, "{t}: {i} {f} {j} {g}"),
                _ => panic!("{t}: {x:?} against {y:?}"),
            }
        }
        // An uneven gap keeps the times listed.
        let uneven = SampleTimes::new(vec![0.0, 0.1, 0.2, 0.4], false);
        assert_eq!(uneven.byte_size(), 21);
        assert_eq!(even.byte_size(), 13);
    }
}
