//! Phase sync: a clip's time as the phase it shares with the clips it is blended with.

use thiserror::Error;

/// What is wrong with a clip's sync markers.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum SyncError {
    /// The clip's duration is zero, negative or not finite.
    #[error("a synced clip needs a positive duration, got {0}")]
    Duration(f32),
    /// A marker's time is outside [0, duration] or not finite.
    #[error("sync marker {index} at {time} is outside the clip's [0, {duration}]")]
    MarkerTime {
        /// The marker, in the group's order.
        index: usize,
        /// Its time.
        time: f32,
        /// The clip's duration.
        duration: f32,
    },
    /// The markers do not come round the loop in the group's order (each after the one
    /// before, once round the cycle).
    #[error("sync marker {index} at {time} does not follow the one before round the loop")]
    Order {
        /// The marker out of order, in the group's order.
        index: usize,
        /// Its time.
        time: f32,
    },
}

/// How a looping clip's time maps to the phase it shares with the clips it is synced with.
///
/// With sync markers (the times of the group's markers, e.g. `left_down` and `right_down`,
/// in the group's order), marker k of n is phase k/n, and between two markers the phase
/// runs linearly: a walk of 1.0 s and a run of 0.7 s reach `right_down` together whatever
/// their timings. Without (normalised time), phase = time / duration.
#[derive(Clone, Debug, PartialEq)]
pub struct SyncCycle {
    duration: f32,
    /// The markers' times in the group's order, unwrapped: each above the one before, all
    /// within one duration of the first.
    marks: Vec<f32>,
}

impl SyncCycle {
    /// A clip of `duration` synced by normalised time.
    ///
    /// # Errors
    /// [`SyncError::Duration`] for a duration that is not positive and finite.
    pub fn normalized(duration: f32) -> Result<Self, SyncError> {
        Self::with_markers(duration, &[])
    }

    /// A clip of `duration` synced by markers at `times` (in the group's order, the first
    /// anywhere in the clip); no markers is normalised time.
    ///
    /// # Errors
    /// [`SyncError::Duration`]; [`SyncError::MarkerTime`] for a time outside the clip;
    /// [`SyncError::Order`] where the markers do not follow each other round the loop.
    pub fn with_markers(duration: f32, times: &[f32]) -> Result<Self, SyncError> {
        if !(duration.is_finite() && duration > 0.0) {
            return Err(SyncError::Duration(duration));
        }
        let mut marks = Vec::with_capacity(times.len());
        for (index, &time) in times.iter().enumerate() {
            if !(time.is_finite() && (0.0..=duration).contains(&time)) {
                return Err(SyncError::MarkerTime {
                    index,
                    time,
                    duration,
                });
            }
            let mut t = time;
            if let Some(&previous) = marks.last() {
                while t <= previous {
                    t += duration;
                }
                if t >= marks[0] + duration {
                    return Err(SyncError::Order { index, time });
                }
            }
            marks.push(t);
        }
        Ok(Self { duration, marks })
    }

    /// The clip's duration.
    #[must_use]
    pub fn duration(&self) -> f32 {
        self.duration
    }

    /// Whether the cycle is synced by markers (else by normalised time).
    #[must_use]
    pub fn has_markers(&self) -> bool {
        !self.marks.is_empty()
    }

    /// The segment holding clip time `t` (wrapped into the loop): its index k (from marker k
    /// to marker k + 1), how far into it `t` is, and its length. Measured from the first
    /// marker, so rounding never puts `t` a whole loop away from its segment.
    fn segment_at_time(&self, t: f32) -> (usize, f32, f32) {
        let first = self.marks[0];
        let since = (t - first).rem_euclid(self.duration);
        let k = self.marks.partition_point(|&m| m - first <= since).max(1) - 1;
        let begin = self.marks[k] - first;
        (k, (since - begin).max(0.0), self.segment_length(k))
    }

    /// Segment k's length: from marker k to marker k + 1, the last one round the loop to the
    /// first.
    fn segment_length(&self, k: usize) -> f32 {
        let end = match self.marks.get(k + 1) {
            Some(&next) => next,
            None => self.marks[0] + self.duration,
        };
        end - self.marks[k]
    }

    /// The segment holding `phase` (any phase: wrapped into [0, 1)), and how far into it, as
    /// a fraction of it.
    fn segment_at_phase(&self, phase: f32) -> (usize, f32) {
        let n = self.marks.len();
        let scaled = wrap_unit(phase) * n as f32;
        let k = (scaled.floor() as usize).min(n - 1);
        (k, scaled - k as f32)
    }

    /// The phase in [0, 1) of clip time `t` (any time: wrapped into the loop).
    #[must_use]
    pub fn phase(&self, t: f32) -> f32 {
        if self.marks.is_empty() {
            return wrap_unit(t / self.duration);
        }
        let n = self.marks.len() as f32;
        let (k, into, length) = self.segment_at_time(t);
        wrap_unit((k as f32 + (into / length).min(1.0)) / n)
    }

    /// The clip time in [0, duration) at `phase` (any phase: wrapped into [0, 1)): the
    /// inverse of [`phase`](Self::phase).
    #[must_use]
    pub fn time(&self, phase: f32) -> f32 {
        if self.marks.is_empty() {
            return wrap_unit(phase) * self.duration;
        }
        let (k, into) = self.segment_at_phase(phase);
        (self.marks[k] + into * self.segment_length(k)).rem_euclid(self.duration)
    }

    /// How fast the phase runs per second of clip time at `phase`: 1/duration for
    /// normalised time, 1/(n · the segment's length) by markers.
    #[must_use]
    pub fn phase_rate(&self, phase: f32) -> f32 {
        if self.marks.is_empty() {
            return 1.0 / self.duration;
        }
        let (k, _) = self.segment_at_phase(phase);
        1.0 / (self.marks.len() as f32 * self.segment_length(k))
    }
}

/// `x` wrapped into [0, 1).
fn wrap_unit(x: f32) -> f32 {
    let w = x.rem_euclid(1.0);
    if w >= 1.0 { 0.0 } else { w }
}

/// The phase rate of a blend of synced clips at `phase`: the mean of the clips' rates
/// weighted by their weights (normalised over their sum; weights not above 0 left out), so a
/// walk of 1.0 s and a run of 0.7 s half and half go round once in 1/(0.5/1.0 + 0.5/0.7) =
/// 0.82 s. Zero where no clip has weight. Takes (cycle, weight) pairs, so a caller can leave
/// out clips that are not synced.
#[must_use]
pub fn blended_phase_rate<'a>(
    clips: impl IntoIterator<Item = (&'a SyncCycle, f32)>,
    phase: f32,
) -> f32 {
    let (mut rate, mut total) = (0.0, 0.0);
    for (cycle, w) in clips {
        if w > 0.0 {
            rate += w * cycle.phase_rate(phase);
            total += w;
        }
    }
    if total > 0.0 { rate / total } else { 0.0 }
}
