//! Validated key times and the search for the segment that holds a time.

use super::error::TrackError;

/// Per-instance playback state for one track: the segment found by the last sample. Passing
/// the same cursor to successive [`sample_with_cursor`](crate::RotationTrack::sample_with_cursor)
/// calls makes monotonic playback (forward or backward) O(1) amortised; a seek falls back to
/// the O(log n) binary search. Four bytes; any value is valid (a stale cursor is only a miss).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct TrackCursor {
    segment: u32,
}

impl TrackCursor {
    /// A cursor at the first segment, the same as `TrackCursor::default()`.
    pub const START: Self = Self { segment: 0 };

    /// The segment index (the key at or before the last sampled time).
    #[inline]
    #[must_use]
    pub fn segment(self) -> usize {
        self.segment as usize
    }
}

/// Where a time falls among the keys.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Segment {
    /// Exactly on, before the first, or after the last key: that key's value.
    Key(usize),
    /// Strictly inside the segment from key `index` to key `index + 1`.
    Between {
        /// The key at the start of the segment.
        index: usize,
        /// Where in the segment, in [0, 1).
        fraction: f32,
        /// The segment's duration, > 0.
        span: f32,
    },
}

/// Key times that are known to be non-empty, finite and strictly increasing.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct KeyTimes(Vec<f32>);

impl KeyTimes {
    /// Checks the times, naming the first at fault.
    pub(crate) fn new(times: Vec<f32>) -> Result<Self, TrackError> {
        if times.is_empty() {
            return Err(TrackError::Empty);
        }
        for (index, &value) in times.iter().enumerate() {
            if !value.is_finite() {
                return Err(TrackError::NonFiniteTime { index, value });
            }
            if index > 0 && value <= times[index - 1] {
                let previous = times[index - 1];
                return Err(TrackError::NonIncreasingTime {
                    index,
                    previous,
                    value,
                });
            }
        }
        Ok(Self(times))
    }

    /// The times, strictly increasing.
    #[inline]
    pub(crate) fn as_slice(&self) -> &[f32] {
        &self.0
    }

    /// The time of the last key.
    #[inline]
    pub(crate) fn last(&self) -> f32 {
        self.0[self.0.len() - 1]
    }

    /// Finds the segment holding `t` by binary search: O(log n).
    #[inline]
    pub(crate) fn locate(&self, t: f32) -> Segment {
        locate(&self.0, t)
    }

    /// Finds the segment holding `t`, trying the cursor's segment and its neighbours first.
    #[inline]
    pub(crate) fn locate_with_cursor(&self, t: f32, cursor: &mut TrackCursor) -> Segment {
        locate_with_cursor(&self.0, t, cursor)
    }
}

/// Describes `t`, known to lie in `[times[index], times[index + 1])`.
#[inline(always)]
fn in_segment(times: &[f32], t: f32, index: usize) -> Segment {
    let start = times[index];
    if t == start {
        return Segment::Key(index);
    }
    let span = times[index + 1] - start;
    Segment::Between {
        index,
        fraction: (t - start) / span,
        span,
    }
}

/// Finds the segment of validated `times` (non-empty, finite, strictly increasing) holding
/// `t` by binary search: O(log n). Shared by single tracks and packed [`TrackSet`]s.
///
/// [`TrackSet`]: super::TrackSet
#[inline]
pub(crate) fn locate(times: &[f32], t: f32) -> Segment {
    if t <= times[0] || t.is_nan() {
        return Segment::Key(0);
    }
    let last = times.len() - 1;
    if t >= times[last] {
        return Segment::Key(last);
    }
    // times[0] < t < times[last]: the count of keys ≤ t is in 1..=last.
    let index = times.partition_point(|&key| key <= t) - 1;
    in_segment(times, t, index)
}

/// [`locate`], trying the cursor's segment and its two neighbours before searching, and
/// moving the cursor there: O(1) when successive times move monotonically.
#[inline(always)]
pub(crate) fn locate_with_cursor(times: &[f32], t: f32, cursor: &mut TrackCursor) -> Segment {
    if t <= times[0] || t.is_nan() {
        cursor.segment = 0;
        return Segment::Key(0);
    }
    let last = times.len() - 1;
    if t >= times[last] {
        cursor.segment = last.saturating_sub(1) as u32;
        return Segment::Key(last);
    }
    // Here times.len() >= 2 and a segment index is in 0..last.
    let hint = (cursor.segment as usize).min(last - 1);
    let index = if times[hint] <= t {
        if t < times[hint + 1] {
            hint
        } else if hint + 2 <= last && t < times[hint + 2] {
            hint + 1
        } else {
            times.partition_point(|&key| key <= t) - 1
        }
    } else if hint >= 1 && times[hint - 1] <= t {
        hint - 1
    } else {
        times.partition_point(|&key| key <= t) - 1
    };
    cursor.segment = index as u32;
    in_segment(times, t, index)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn times() -> KeyTimes {
        KeyTimes::new(vec![0.0, 1.0, 3.0, 4.0]).unwrap()
    }

    #[test]
    fn locate_clamps_and_finds_segments() {
        let k = times();
        assert_eq!(k.locate(-1.0), Segment::Key(0));
        assert_eq!(k.locate(f32::NAN), Segment::Key(0));
        assert_eq!(k.locate(0.0), Segment::Key(0));
        assert_eq!(k.locate(1.0), Segment::Key(1));
        assert_eq!(
            k.locate(2.0),
            Segment::Between {
                index: 1,
                fraction: 0.5,
                span: 2.0
            }
        );
        assert_eq!(k.locate(4.0), Segment::Key(3));
        assert_eq!(k.locate(9.0), Segment::Key(3));
    }

    #[test]
    fn cursor_agrees_with_search_in_any_order() {
        let k = times();
        let mut cursor = TrackCursor::default();
        let probes = [
            0.5, 1.5, 2.5, 3.5, 3.9, 0.1, 2.0, 1.0, -3.0, 5.0, 3.0, 0.0, 2.9,
        ];
        for t in probes.iter().chain(probes.iter().rev()) {
            assert_eq!(
                k.locate_with_cursor(*t, &mut cursor),
                k.locate(*t),
                "t = {t}"
            );
        }
        // A cursor from another, longer track is only a miss.
        let mut stale = TrackCursor { segment: 1000 };
        assert_eq!(k.locate_with_cursor(2.0, &mut stale), k.locate(2.0));
    }

    #[test]
    fn single_key_always_gives_that_key() {
        let k = KeyTimes::new(vec![2.0]).unwrap();
        let mut cursor = TrackCursor::default();
        for t in [-1.0, 2.0, 3.0, f32::NAN] {
            assert_eq!(k.locate(t), Segment::Key(0));
            assert_eq!(k.locate_with_cursor(t, &mut cursor), Segment::Key(0));
        }
    }
}
