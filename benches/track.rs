//! Sampling a keyframe track, beside the straightforward glam equivalent a user would write
//! (binary search over the key times, then `glam::Quat::slerp`), on the same keys and times.
//!
//! `cargo bench --bench track`

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use quat_anim::{Interpolation, Quat, RotationTrack, TrackCursor, Vec3};
use std::hint::black_box;

const KEYS: usize = 64;
const SAMPLES: usize = 1024;

/// The glam baseline: keys as glam quaternions, searched and slerped per sample.
struct GlamTrack {
    times: Vec<f32>,
    keys: Vec<glam::Quat>,
}

impl GlamTrack {
    fn sample(&self, t: f32) -> glam::Quat {
        let last = self.times.len() - 1;
        if t <= self.times[0] {
            return self.keys[0];
        }
        if t >= self.times[last] {
            return self.keys[last];
        }
        let i = self.times.partition_point(|&k| k <= t) - 1;
        let u = (t - self.times[i]) / (self.times[i + 1] - self.times[i]);
        self.keys[i].slerp(self.keys[i + 1], u)
    }
}

fn benches(c: &mut Criterion) {
    let times: Vec<f32> = (0..KEYS).map(|i| i as f32 / 30.0).collect();
    let keys: Vec<Quat> = (0..KEYS)
        .map(|i| {
            Quat::from_axis_angle(
                Vec3::new(1.0, (i as f32).sin(), 0.5),
                0.4 * (i as f32 * 0.7).cos(),
            )
        })
        .collect();
    let ours = RotationTrack::new(times.clone(), keys, Interpolation::Slerp).unwrap();
    let glam_track = GlamTrack {
        times,
        keys: ours.keys().iter().map(|&q| q.into()).collect(),
    };
    let duration = ours.duration();
    // Playback order: monotonic times across the whole track.
    let playback: Vec<f32> = (0..SAMPLES)
        .map(|i| i as f32 * duration / SAMPLES as f32)
        .collect();

    let mut group = c.benchmark_group("track_sample_playback");
    group.throughput(Throughput::Elements(SAMPLES as u64));
    group.bench_function(BenchmarkId::new("quat_anim_cursor", KEYS), |b| {
        b.iter(|| {
            let mut cursor = TrackCursor::default();
            for &t in black_box(&playback) {
                black_box(ours.sample_with_cursor(t, &mut cursor));
            }
        })
    });
    group.bench_function(BenchmarkId::new("quat_anim_search", KEYS), |b| {
        b.iter(|| {
            for &t in black_box(&playback) {
                black_box(ours.sample(t));
            }
        })
    });
    group.bench_function(BenchmarkId::new("glam_search_slerp", KEYS), |b| {
        b.iter(|| {
            for &t in black_box(&playback) {
                black_box(glam_track.sample(t));
            }
        })
    });
    group.finish();
}

criterion_group!(track, benches);
criterion_main!(track);
