//! The clock on a skeleton's root: where in its animation the skeleton is.

use bevy::prelude::*;

/// What a clock does at the end of its duration.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Reflect)]
#[reflect(Default, Debug, PartialEq)]
pub enum Repeat {
    /// Play to the end (or, backward, to the start) and stop there.
    Once,
    /// Wrap around: after the end comes the start.
    #[default]
    Loop,
    /// Play to the end, then backward to the start, and so on.
    PingPong,
}

/// The clock of a skeleton: put it on the root entity, and every [`Joint`](crate::Joint)
/// below it (down to the next entity with its own clock) is posed at `time`.
///
/// `time` is the playhead in seconds, in `[0, duration]`; it may be set directly to jump
/// (no markers fire: a game that restarts a clip, loads a save or syncs two characters does
/// not want the footsteps in between), or moved by [`scrub_to`](Self::scrub_to), which fires
/// the markers on the way (an editor's timeline, a cutscene skipping ahead that still wants
/// its cues). The duration is `duration` when set, otherwise the clip's
/// (see [`PlayClip`](crate::PlayClip)) or the longest of the driven joints' tracks; a zero
/// duration holds the time at 0.
#[derive(Component, Clone, Debug, PartialEq, Reflect)]
#[reflect(Component, Default, Debug, Clone)]
// A skeleton's root is where its transforms hang from, and what root motion moves. (Its pose
// and binding are required by the pose step, `pose::build`, which this file does not know.)
#[require(Transform)]
pub struct AnimationClock {
    /// The playhead, seconds from the start of the animation.
    pub time: f32,
    /// How fast time advances: 1 is real time, 0.5 half speed, negative plays backward.
    pub speed: f32,
    /// What happens at the ends.
    pub repeat: Repeat,
    /// While `true`, time stands still (and no markers fire).
    pub paused: bool,
    /// The duration played, overriding the one derived from the clip or tracks.
    pub duration: Option<f32>,
    /// The duration derived from the clip or tracks, kept up to date by the plugin.
    derived_duration: f32,
    /// Where on the unwrapped timeline the playhead is: for `PingPong`, in `[0, 2·duration)`,
    /// so the direction of travel is known.
    phase: f32,
    /// `time` as the plugin last wrote it: a different value means the user scrubbed.
    last_time: f32,
    /// The stretch of unwrapped timeline the last advance swept, for markers.
    last_sweep: Option<Sweep>,
    /// A move by [`scrub_to`](Self::scrub_to) since the last advance (in clip time), and the
    /// one the last advance reported.
    scrub: Option<Sweep>,
    last_scrub: Option<Sweep>,
    /// Whether a `Once` clock has reached its end.
    finished: bool,
}

impl Default for AnimationClock {
    fn default() -> Self {
        Self {
            time: 0.0,
            speed: 1.0,
            repeat: Repeat::Loop,
            paused: false,
            duration: None,
            derived_duration: 0.0,
            phase: 0.0,
            last_time: 0.0,
            last_sweep: None,
            scrub: None,
            last_scrub: None,
            finished: false,
        }
    }
}

/// A stretch of a clock's unwrapped timeline swept in one advance, in the direction of travel:
/// `from` is excluded, `to` included. For `Loop` the timeline repeats every duration, for
/// `PingPong` every two durations (forward then mirrored), for `Once` it does not repeat.
#[derive(Clone, Copy, Debug, PartialEq, Reflect)]
pub struct Sweep {
    /// Where the sweep started (excluded).
    pub from: f32,
    /// Where it ended (included).
    pub to: f32,
}

/// The most marker crossings reported for one clock in one frame: a guard against absurd
/// speeds, far above what any real frame produces.
pub const MAX_CROSSINGS_PER_FRAME: usize = 4096;

impl AnimationClock {
    /// A clock at time 0, real-time speed, looping.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// The same clock with another speed.
    #[must_use]
    pub fn with_speed(mut self, speed: f32) -> Self {
        self.speed = speed;
        self
    }

    /// The same clock with another repeat mode.
    #[must_use]
    pub fn with_repeat(mut self, repeat: Repeat) -> Self {
        self.repeat = repeat;
        self
    }

    /// The same clock starting at `time`.
    #[must_use]
    pub fn with_time(mut self, time: f32) -> Self {
        self.time = time;
        self.phase = time;
        self.last_time = time;
        self
    }

    /// The same clock with an explicit duration.
    #[must_use]
    pub fn with_duration(mut self, duration: f32) -> Self {
        self.duration = Some(duration);
        self
    }

    /// The duration played: the explicit one if set, else the one derived from the clip or
    /// the driven joints' tracks. Never negative or NaN (those read as 0).
    #[must_use]
    pub fn duration(&self) -> f32 {
        let d = self.duration.unwrap_or(self.derived_duration);
        if d.is_finite() && d > 0.0 { d } else { 0.0 }
    }

    /// Whether a `Once` clock has reached the end it was travelling to.
    #[must_use]
    pub fn is_finished(&self) -> bool {
        self.finished
    }

    /// The stretch of timeline the last advance swept, or `None` when it did not move
    /// (paused, zero duration, zero speed, or the time was set by hand).
    #[must_use]
    pub fn last_sweep(&self) -> Option<Sweep> {
        self.last_sweep
    }

    /// Whether the playhead moves towards the end: false when playing backward, and on a
    /// ping-pong's way back.
    #[must_use]
    pub fn time_is_rising(&self) -> bool {
        let forward_phase = match self.repeat {
            Repeat::PingPong => self.phase <= self.duration(),
            Repeat::Once | Repeat::Loop => true,
        };
        forward_phase == (self.speed >= 0.0)
    }

    /// Sets the duration derived from the clip or tracks (the plugin calls this).
    pub(crate) fn set_derived_duration(&mut self, duration: f32) {
        self.derived_duration = duration;
    }

    /// Moves the playhead to `time` (clamped to `[0, duration]`) the direct way, firing the
    /// markers it passes: the next advance reports them, before its own, then plays on
    /// from there, forward. Setting `time` instead jumps without firing any.
    pub fn scrub_to(&mut self, time: f32) {
        if !time.is_finite() {
            return;
        }
        let to = time.clamp(0.0, self.duration());
        let from = self.scrub.map_or(self.time, |s| s.from);
        self.scrub = (to != from).then_some(Sweep { from, to });
        self.time = to;
    }

    /// The move [`scrub_to`](Self::scrub_to) asked for that the last advance reported, in
    /// clip time.
    #[must_use]
    pub fn last_scrub(&self) -> Option<Sweep> {
        self.last_scrub
    }

    /// Advances the playhead by `dt` seconds of real time, times `speed`, honouring `repeat`.
    ///
    /// Any finite input gives a time in `[0, duration]`; a non-finite `dt` or speed leaves the
    /// clock where it is.
    pub fn advance(&mut self, dt: f32) {
        self.last_sweep = None;
        self.last_scrub = self.scrub.take();
        let duration = self.duration();
        if self.time != self.last_time || !self.phase.is_finite() {
            // Scrubbed by hand (or a fresh clock): continue from there, forward.
            self.time = if self.time.is_finite() {
                self.time.clamp(0.0, duration)
            } else {
                0.0
            };
            self.phase = self.time;
            self.finished = false;
        }
        let delta = dt * self.speed;
        if self.paused || duration == 0.0 || delta == 0.0 || !delta.is_finite() {
            if duration == 0.0 {
                self.time = 0.0;
                self.phase = 0.0;
            }
            self.last_time = self.time;
            return;
        }
        let from = self.phase;
        let (to, time) = match self.repeat {
            Repeat::Once => {
                let to = (from + delta).clamp(0.0, duration);
                self.finished = to == if delta > 0.0 { duration } else { 0.0 };
                (to, to)
            }
            Repeat::Loop => {
                let to = from + delta;
                (to, wrap(to, duration))
            }
            Repeat::PingPong => {
                let to = from + delta;
                let phase = wrap(to, 2.0 * duration);
                (
                    to,
                    if phase <= duration {
                        phase
                    } else {
                        2.0 * duration - phase
                    },
                )
            }
        };
        if to != from {
            self.last_sweep = Some(Sweep { from, to });
        }
        self.phase = match self.repeat {
            Repeat::Once => to,
            Repeat::Loop => time,
            Repeat::PingPong => wrap(to, 2.0 * duration),
        };
        self.time = time.clamp(0.0, duration);
        self.last_time = self.time;
    }

    /// The clip-time positions of `marker_times` (each in `[0, duration]`) that the last
    /// advance crossed, in the order it crossed them, as `(index into marker_times, time)`.
    /// Each crossing counts once: a sweep includes where it ends and excludes where it began,
    /// so consecutive frames never report a marker twice; a loop wrap or a long frame that
    /// passes a marker several times reports it that many times (at most
    /// [`MAX_CROSSINGS_PER_FRAME`]). A [`scrub_to`](Self::scrub_to) since the advance before
    /// reports the markers it passed first.
    #[must_use]
    pub fn crossed_markers(&self, marker_times: &[f32]) -> Vec<(usize, f32)> {
        let mut crossed = Vec::new();
        if let Some(scrub) = self.last_scrub {
            // The direct way in clip time: the clip's timeline without its repeats.
            crossed = crossings(scrub, None, false, self.duration(), marker_times);
        }
        if let Some(sweep) = self.last_sweep {
            let period = match self.repeat {
                Repeat::Once => None,
                Repeat::Loop => Some(self.duration()),
                Repeat::PingPong => Some(2.0 * self.duration()),
            };
            let ping_pong = self.repeat == Repeat::PingPong;
            crossed.extend(crossings(
                sweep,
                period,
                ping_pong,
                self.duration(),
                marker_times,
            ));
        }
        crossed.truncate(MAX_CROSSINGS_PER_FRAME);
        crossed
    }
}

/// The markers (`marker_times`, each in `[0, duration]`) a sweep of the unwrapped timeline
/// crosses, in the order it crosses them, as `(index into marker_times, time)`: the timeline
/// repeating every `period` (none: it does not repeat), with a ping-pong's way back.
// One algorithm: a sweep against each marker's positions on the unwrapped timeline, then
// the crossings in travel order; its phases are commented in place.
fn crossings(
    sweep: Sweep,
    period: Option<f32>,
    ping_pong: bool,
    duration: f32,
    marker_times: &[f32],
) -> Vec<(usize, f32)> {
    // Each marker's positions on the unwrapped timeline within one period; on the way
    // back of a ping-pong a marker is met again at 2d − m, unless that is the same point.
    // An iterator, so a frame that crosses nothing allocates nothing.
    let positions = marker_times.iter().copied().enumerate().flat_map(|(i, m)| {
        let back = (ping_pong && m > 0.0 && m < duration).then_some((i, 2.0 * duration - m));
        std::iter::once((i, m)).chain(back)
    });
    let forward = sweep.to > sweep.from;
    let (lo, hi) = if forward {
        (sweep.from, sweep.to)
    } else {
        (sweep.to, sweep.from)
    };
    let inside = |p: f32| {
        if forward {
            p > lo && p <= hi
        } else {
            p >= lo && p < hi
        }
    };
    let mut crossings: Vec<(f32, usize)> = Vec::new();
    for (index, position) in positions {
        if !position.is_finite() {
            continue;
        }
        match period {
            None => {
                if inside(position) {
                    crossings.push((position, index));
                }
            }
            Some(period) if period > 0.0 => {
                // Every position + k·period inside the sweep.
                let first_k = ((lo - position) / period).floor() as i64;
                let mut k = first_k;
                loop {
                    let p = position + k as f32 * period;
                    if p > hi || crossings.len() >= MAX_CROSSINGS_PER_FRAME {
                        break;
                    }
                    if inside(p) {
                        crossings.push((p, index));
                    }
                    k += 1;
                }
            }
            Some(_) => {}
        }
    }
    crossings.sort_by(|a, b| {
        if forward {
            a.0.total_cmp(&b.0)
        } else {
            b.0.total_cmp(&a.0)
        }
    });
    crossings.truncate(MAX_CROSSINGS_PER_FRAME);
    crossings
        .into_iter()
        .map(|(_, index)| (index, marker_times[index]))
        .collect()
}

/// `t` wrapped into `[0, period)`.
fn wrap(t: f32, period: f32) -> f32 {
    let wrapped = t.rem_euclid(period);
    // rem_euclid can round up to exactly `period` for tiny negative t.
    if wrapped >= period { 0.0 } else { wrapped }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn clock(repeat: Repeat, duration: f32) -> AnimationClock {
        AnimationClock::new()
            .with_repeat(repeat)
            .with_duration(duration)
    }

    #[test]
    fn loop_wraps_and_ping_pong_reflects() {
        let mut c = clock(Repeat::Loop, 1.0);
        c.advance(0.75);
        c.advance(0.5);
        assert!((c.time - 0.25).abs() < 1e-6);
        let mut p = clock(Repeat::PingPong, 1.0);
        p.advance(0.75);
        p.advance(0.5);
        assert!((p.time - 0.75).abs() < 1e-6, "{}", p.time);
        p.advance(1.0);
        assert!((p.time - 0.25).abs() < 1e-6, "{}", p.time);
    }

    #[test]
    fn once_stops_at_either_end() {
        let mut c = clock(Repeat::Once, 2.0);
        c.advance(1.5);
        assert!(!c.is_finished());
        c.advance(1.0);
        assert_eq!(c.time, 2.0);
        assert!(c.is_finished());
        let mut back = clock(Repeat::Once, 2.0).with_speed(-1.0).with_time(0.5);
        back.advance(3.0);
        assert_eq!(back.time, 0.0);
        assert!(back.is_finished());
    }

    #[test]
    fn zero_duration_paused_and_non_finite_are_harmless() {
        let mut c = clock(Repeat::Loop, 0.0);
        c.advance(1.0);
        assert_eq!(c.time, 0.0);
        assert_eq!(c.last_sweep(), None);
        let mut nan = clock(Repeat::Loop, 1.0).with_speed(f32::NAN);
        nan.advance(0.1);
        assert_eq!(nan.time, 0.0);
        let mut paused = clock(Repeat::Loop, 1.0);
        paused.paused = true;
        paused.advance(0.3);
        assert_eq!(paused.time, 0.0);
        assert_eq!(paused.crossed_markers(&[0.1]), vec![]);
    }

    #[test]
    fn markers_cross_once_each_way_and_across_wraps() {
        let markers = [0.0, 0.25, 0.5];
        let mut c = clock(Repeat::Loop, 1.0);
        c.advance(0.25);
        assert_eq!(c.crossed_markers(&markers), vec![(1, 0.25)]);
        c.advance(0.25);
        assert_eq!(c.crossed_markers(&markers), vec![(2, 0.5)]);
        c.advance(0.6); // 0.5 → 1.1: wraps over 0.0
        assert_eq!(c.crossed_markers(&markers), vec![(0, 0.0)]);
        c.advance(2.0); // 0.1 → 2.1: two of each
        let crossed: Vec<usize> = c.crossed_markers(&markers).iter().map(|m| m.0).collect();
        assert_eq!(crossed, vec![1, 2, 0, 1, 2, 0]);
        let mut back = clock(Repeat::Loop, 1.0).with_speed(-1.0).with_time(0.6);
        back.advance(0.4); // 0.6 → 0.2, backward
        assert_eq!(back.crossed_markers(&markers), vec![(2, 0.5), (1, 0.25)]);
    }

    #[test]
    fn ping_pong_meets_markers_on_the_way_back() {
        let mut c = clock(Repeat::PingPong, 1.0);
        c.advance(1.5); // 0 → 1 → 0.5 on the way back: 0.75 is met twice
        assert_eq!(
            c.crossed_markers(&[0.25, 0.75]),
            vec![(0, 0.25), (1, 0.75), (1, 0.75)]
        );
        c.advance(0.5); // back from 0.5 to 0
        assert_eq!(c.crossed_markers(&[0.25, 0.75]), vec![(0, 0.25)]);
    }

    #[test]
    fn scrubbing_resyncs_without_markers() {
        let mut c = clock(Repeat::Loop, 1.0);
        c.advance(0.1);
        c.time = 0.9;
        c.advance(0.05);
        assert!((c.time - 0.95).abs() < 1e-6);
        assert_eq!(c.crossed_markers(&[0.5]), vec![]);
    }
}
