//! A motion-matching query: the nearest searchable frame of a feature database by brute
//! force and through the database's bounding boxes (the same answer, tested in quat-anim),
//! at several sizes. The features stand in for Holden's 27 (two feet's positions and
//! velocities, the hips' velocity, three future ground positions and facings): a smooth
//! random walk per dimension, as frames of motion are, a tenth of the frames unsearchable,
//! queries taken from frames and moved a little, as a character's current pose is near one
//! of the database's.
//!
//! `cargo bench --bench motion_matching`

use bevy_quat_anim::quat_anim::motion_matching::{FeatureDatabase, FeatureGroup};
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use std::hint::black_box;

/// Holden's groups: feet positions (6), feet velocities (6), hips velocity (3), trajectory
/// positions (6), trajectory directions (6).
const GROUPS: [FeatureGroup; 5] = [
    FeatureGroup {
        dims: 6,
        weight: 0.75,
    },
    FeatureGroup {
        dims: 6,
        weight: 1.0,
    },
    FeatureGroup {
        dims: 3,
        weight: 1.0,
    },
    FeatureGroup {
        dims: 6,
        weight: 1.0,
    },
    FeatureGroup {
        dims: 6,
        weight: 1.5,
    },
];
const DIMS: usize = 27;

/// A deterministic generator (xorshift), uniform in [−1, 1).
struct Noise(u64);

impl Noise {
    fn next(&mut self) -> f32 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 40) as f32 / (1u64 << 24) as f32 * 2.0 - 1.0
    }
}

/// `frames` frames of a random walk with a pull back to the origin (so it wanders over a
/// bounded range, as poses do), every tenth second's worth unsearchable.
fn database(frames: usize) -> FeatureDatabase {
    let mut noise = Noise(0x9e37_79b9_7f4a_7c15);
    let mut at = [0.0f32; DIMS];
    let mut raw = Vec::with_capacity(frames * DIMS);
    for _ in 0..frames {
        for a in &mut at {
            *a = *a * 0.995 + noise.next() * 0.05;
        }
        raw.extend_from_slice(&at);
    }
    let searchable: Vec<bool> = (0..frames).map(|f| f % 600 < 540).collect();
    FeatureDatabase::new(&raw, &GROUPS, &searchable).expect("finite features")
}

fn queries(database: &FeatureDatabase, count: usize) -> Vec<[f32; DIMS]> {
    let mut noise = Noise(0x2545_f491_4f6c_dd1d);
    (0..count)
        .map(|i| {
            let frame = database.frame(i * 7919 % database.len());
            std::array::from_fn(|d| frame[d] + noise.next() * 0.1)
        })
        .collect()
}

fn motion_matching(c: &mut Criterion) {
    let mut group = c.benchmark_group("motion_matching_query");
    for frames in [3_000, 30_000, 100_000] {
        let database = database(frames);
        let asked = queries(&database, 64);
        let mut next = 0;
        group.bench_with_input(
            BenchmarkId::new("brute_force", frames),
            &database,
            |b, db| {
                b.iter(|| {
                    next = (next + 1) % asked.len();
                    black_box(db.search_brute(black_box(&asked[next])))
                });
            },
        );
        group.bench_with_input(BenchmarkId::new("boxes", frames), &database, |b, db| {
            b.iter(|| {
                next = (next + 1) % asked.len();
                black_box(db.search(black_box(&asked[next])))
            });
        });
    }
    group.finish();
}

criterion_group!(benches, motion_matching);
criterion_main!(benches);
