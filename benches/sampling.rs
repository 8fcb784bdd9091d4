//! Sampling throughput: many tracks in every interpolation mode beside a plain loop of
//! glam's `Quat::slerp` on the same keys, and a sweep of keys per track showing O(1) forward
//! playback (with a cursor) against O(log n) random seeks.
//!
//! `cargo bench --bench sampling`

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use quat_anim::{Interpolation, Quat, RotationTrack, TrackCursor, TrackSet, Vec3};
use std::hint::black_box;

/// A wandering rotation track with `keys` keys 1/30 s apart, varied by `seed`.
fn track(keys: usize, seed: usize, mode: Interpolation) -> RotationTrack {
    let times: Vec<f32> = (0..keys).map(|i| i as f32 / 30.0).collect();
    let s = seed as f32 * 0.37;
    let rotations: Vec<Quat> = (0..keys)
        .map(|i| {
            let t = i as f32 * 0.2 + s;
            Quat::from_axis_angle(
                Vec3::new(t.sin(), 1.0, (0.7 * t).cos()),
                0.6 * (t * 0.9).sin(),
            )
        })
        .collect();
    let values = if mode == Interpolation::CubicSpline {
        rotations
            .iter()
            .flat_map(|&q| [Quat::ZERO, q, Quat::ZERO])
            .collect()
    } else {
        rotations
    };
    RotationTrack::new(times, values, mode).unwrap()
}

fn many_tracks(c: &mut Criterion) {
    const KEYS: usize = 32;
    for count in [1_000usize, 10_000, 100_000] {
        let mut group = c.benchmark_group(format!("sample_{count}_tracks"));
        group.throughput(Throughput::Elements(count as u64));
        group.sample_size(20);
        let t = 0.4321;
        for mode in Interpolation::ALL {
            let tracks: Vec<RotationTrack> = (0..count).map(|i| track(KEYS, i, mode)).collect();
            let mut cursors = vec![TrackCursor::default(); count];
            group.bench_function(BenchmarkId::new("quat_anim", format!("{mode:?}")), |b| {
                b.iter(|| {
                    for (track, cursor) in tracks.iter().zip(cursors.iter_mut()) {
                        black_box(track.sample_with_cursor(black_box(t), cursor));
                    }
                })
            });
            // The same tracks packed into one set (the plugin's runtime form), sampled at once.
            let set = TrackSet::new(tracks.iter().map(|t| (t, None)));
            let mut set_cursors = vec![[TrackCursor::default(); 2]; count];
            let mut rotations = vec![Quat::IDENTITY; count];
            let mut translations = vec![None; count];
            group.bench_function(BenchmarkId::new("track_set", format!("{mode:?}")), |b| {
                b.iter(|| {
                    set.sample(
                        black_box(t),
                        &mut set_cursors,
                        &mut rotations,
                        &mut translations,
                    );
                    black_box(&rotations);
                })
            });
        }
        // glam on the same keys: the pair around t, slerped, per track.
        let tracks: Vec<RotationTrack> = (0..count)
            .map(|i| track(KEYS, i, Interpolation::Slerp))
            .collect();
        let i = tracks[0].times().partition_point(|&k| k <= t) - 1;
        let u = (t - tracks[0].times()[i]) / (tracks[0].times()[i + 1] - tracks[0].times()[i]);
        let pairs: Vec<(glam::Quat, glam::Quat)> = tracks
            .iter()
            .map(|tr| (tr.keys()[i].into(), tr.keys()[i + 1].into()))
            .collect();
        group.bench_function(BenchmarkId::new("glam_slerp_loop", "Slerp"), |b| {
            b.iter(|| {
                for &(a, b2) in &pairs {
                    black_box(a.slerp(b2, black_box(u)));
                }
            })
        });
        group.finish();
    }
}

fn keys_per_track(c: &mut Criterion) {
    const SAMPLES: usize = 4096;
    let mut group = c.benchmark_group("keys_per_track");
    group.throughput(Throughput::Elements(SAMPLES as u64));
    group.sample_size(20);
    for keys in [2usize, 10, 100, 1_000, 10_000] {
        let track = track(keys, 1, Interpolation::Slerp);
        let duration = track.duration();
        let forward: Vec<f32> = (0..SAMPLES)
            .map(|i| duration * i as f32 / SAMPLES as f32)
            .collect();
        // A fixed scramble of the same times: every sample a seek.
        let seeks: Vec<f32> = (0..SAMPLES)
            .map(|i| forward[(i * 2_654_435_761) % SAMPLES])
            .collect();
        group.bench_function(BenchmarkId::new("forward_with_cursor", keys), |b| {
            b.iter(|| {
                let mut cursor = TrackCursor::default();
                for &t in &forward {
                    black_box(track.sample_with_cursor(t, &mut cursor));
                }
            })
        });
        group.bench_function(BenchmarkId::new("random_seek", keys), |b| {
            b.iter(|| {
                for &t in &seeks {
                    black_box(track.sample(t));
                }
            })
        });
    }
    group.finish();
}

criterion_group!(sampling, many_tracks, keys_per_track);
criterion_main!(sampling);
