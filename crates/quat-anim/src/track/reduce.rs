//! Keyframe reduction: drop the keys the curve does not need.

use super::key_times::KeyTimes;
use super::rotation_track::RotationTrack;
use super::vec3_track::Vec3Track;
use crate::math::Vec3;

/// Which keys to keep so that a curve through the kept keys stays within tolerance of every
/// original key: Ramer–Douglas–Peucker over the key sequence (keep the worst key of a span if
/// it is out of tolerance, then split there), with `error(first, last, k)` measuring how far
/// key `k` is from the curve through keys `first` and `last` alone. Always keeps both ends.
fn douglas_peucker(
    len: usize,
    tolerance: f32,
    error: impl Fn(usize, usize, usize) -> f32,
) -> Vec<bool> {
    let mut keep = vec![false; len];
    if len == 0 {
        return keep;
    }
    keep[0] = true;
    keep[len - 1] = true;
    let mut spans = vec![(0, len - 1)];
    while let Some((first, last)) = spans.pop() {
        if last <= first + 1 {
            continue;
        }
        let (worst, worst_error) = (first + 1..last)
            .map(|k| (k, error(first, last, k)))
            .fold((first, 0.0f32), |a, b| if b.1 > a.1 { b } else { a });
        if worst_error > tolerance {
            keep[worst] = true;
            spans.push((first, worst));
            spans.push((worst, last));
        }
    }
    keep
}

/// Keeps the marked keys, then checks the rebuilt curve against every original key (the
/// pairwise test above cannot see what squad and cubic tangents do between kept keys) and
/// keeps the worst offender until the whole curve is within tolerance.
fn refine<T>(
    keep: &mut [bool],
    tolerance: f32,
    build: impl Fn(&[bool]) -> T,
    error_at: impl Fn(&T, usize) -> f32,
) -> T {
    loop {
        let track = build(keep);
        let worst = (0..keep.len())
            .filter(|&k| !keep[k])
            .map(|k| (k, error_at(&track, k)))
            .fold(None, |best: Option<(usize, f32)>, (k, e)| match best {
                Some((_, b)) if b >= e => best,
                _ => Some((k, e)),
            });
        match worst {
            Some((k, e)) if e > tolerance => keep[k] = true,
            _ => return track,
        }
    }
}

fn kept<T: Copy>(values: &[T], keep: &[bool]) -> Vec<T> {
    values
        .iter()
        .zip(keep)
        .filter(|(_, k)| **k)
        .map(|(v, _)| *v)
        .collect()
}

impl RotationTrack {
    /// The same curve with fewer keys: every original key's rotation is reproduced by the
    /// reduced track, at the key's time, to within `tolerance` radians (angle between the
    /// rotations). For `CubicSpline` tracks the authored tangents are dropped and rebuilt by
    /// finite differences, and the check is made on that curve. A negative or NaN tolerance
    /// keeps every key.
    #[must_use]
    pub fn reduce(&self, tolerance: f32) -> Self {
        let n = self.len();
        if n <= 2 || tolerance.is_nan() || tolerance < 0.0 {
            return self.clone();
        }
        let times = self.times();
        let keys = self.keys();
        let step = self.interpolation() == super::interpolation::Interpolation::Step;
        let mut keep = douglas_peucker(n, tolerance, |first, last, k| {
            let u = (times[k] - times[first]) / (times[last] - times[first]);
            let between = if step {
                keys[first]
            } else {
                keys[first].slerp(keys[last], u)
            };
            between.angle_between(keys[k])
        });
        let mode = self.interpolation();
        refine(
            &mut keep,
            tolerance,
            |keep| {
                let times = KeyTimes::new(kept(times, keep))
                    .expect("a subset of increasing times increases");
                Self::from_valid_keys(times, kept(keys, keep), mode)
            },
            |track, k| track.sample(times[k]).angle_between(keys[k]),
        )
    }
}

impl Vec3Track {
    /// The same curve with fewer keys: every original key's value is reproduced by the
    /// reduced track, at the key's time, to within `tolerance` (distance). `CubicSpline`
    /// tracks are reduced as linear ones. A negative or NaN tolerance keeps every key.
    #[must_use]
    pub fn reduce(&self, tolerance: f32) -> Self {
        let n = self.len();
        if n <= 2 || tolerance.is_nan() || tolerance < 0.0 {
            return self.clone();
        }
        let times = self.times();
        let values = self.values();
        let step = self.interpolation() == super::interpolation::Vec3Interpolation::Step;
        let mode = if step {
            super::interpolation::Vec3Interpolation::Step
        } else {
            super::interpolation::Vec3Interpolation::Linear
        };
        let mut keep = douglas_peucker(n, tolerance, |first, last, k| {
            let u = (times[k] - times[first]) / (times[last] - times[first]);
            let between: Vec3 = if step {
                values[first]
            } else {
                values[first].lerp(values[last], u)
            };
            between.distance(values[k])
        });
        refine(
            &mut keep,
            tolerance,
            |keep| {
                Self::new(kept(times, keep), kept(values, keep), mode)
                    .expect("a subset of valid keys is valid")
            },
            |track, k| track.sample(times[k]).distance(values[k]),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Quat;
    use crate::track::{Interpolation, Vec3Interpolation};

    #[test]
    fn a_straight_arc_reduces_to_its_ends_and_a_corner_survives() {
        let times: Vec<f32> = (0..11).map(|i| i as f32 * 0.1).collect();
        let arc: Vec<Quat> = (0..11)
            .map(|i| Quat::from_axis_angle(Vec3::Z, i as f32 * 0.1))
            .collect();
        let track = RotationTrack::new(times.clone(), arc, Interpolation::Slerp).unwrap();
        let reduced = track.reduce(1e-4);
        assert_eq!(reduced.times(), &[0.0, 1.0]);
        // A turn back halfway needs its middle key.
        let corner: Vec<Quat> = (0..11)
            .map(|i| Quat::from_axis_angle(Vec3::Z, (5 - (i - 5i32).abs()) as f32 * 0.1))
            .collect();
        let track = RotationTrack::new(times.clone(), corner, Interpolation::Slerp).unwrap();
        assert_eq!(track.reduce(1e-4).times(), &[0.0, 0.5, 1.0]);
        let line: Vec<Vec3> = times.iter().map(|&t| Vec3::new(t, 2.0 * t, 0.0)).collect();
        let track = Vec3Track::new(times, line, Vec3Interpolation::Linear).unwrap();
        assert_eq!(track.reduce(1e-5).len(), 2);
    }
}
