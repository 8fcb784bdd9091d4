//! Decompressing a pose: the CMU walk (31 joints, 120 Hz) compressed at the default budget
//! (0.01 cm at virtual vertices 3 cm out), one pose per iteration, played forward, backward
//! and at random times, beside the same take as a raw `TrackSet` sampled by `pose::sample`.
//! Issue 27's goal: a 31-joint pose in at most 1 µs, and the three orders within 10 % of
//! each other. Also through `pose::sample` with a sampling context (the plugin's path),
//! forward at 60 and at 240 fps.
//!
//! `cargo bench --bench compress` (needs `../shared/data`; says so and times nothing
//! without it)

use bevy_quat_anim_workspace::data::CMU_WALK;
use bevy_quat_anim_workspace::mocap::CMU_SCALE;
use criterion::{Criterion, criterion_group, criterion_main};
use quat_anim::bvh::Bvh;
use quat_anim::compress::{CompressionSettings, compress};
use quat_anim::pose::{self, SamplingContext};
use quat_anim::{Interpolation, JointTracks, TrackCursor, TrackSet};
use std::hint::black_box;

/// Times to play: `count` of them stepping `step` through `duration`, wrapping.
fn stepping(duration: f32, step: f32, count: usize) -> Vec<f32> {
    (0..count).map(|i| (i as f32 * step) % duration).collect()
}

fn decompress(c: &mut Criterion) {
    let Some(text) = CMU_WALK.read_text_for_test() else {
        eprintln!("compress bench skipped: no ../shared/data");
        return;
    };
    let bvh = Bvh::parse(&text).expect("the CMU walk parses");
    let skeleton = bvh.rest_skeleton();
    let source = bvh.tracks(Interpolation::Slerp).expect("frames");
    let tracks: Vec<Option<JointTracks<'_>>> = source
        .iter()
        .map(|(r, t)| Some(JointTracks::from((r, t.as_ref()))))
        .collect();
    let (clip, report) = compress(
        &skeleton,
        &tracks,
        &CompressionSettings::in_units(CMU_SCALE),
    )
    .expect("compresses");
    eprintln!("the CMU walk: {report:?}, {:.2}:1", report.ratio());
    let set = TrackSet::new(source.iter().map(|(r, t)| (r, t.as_ref())));

    let duration = clip.duration();
    let forward = stepping(duration, 1.0 / 60.0, 4096);
    let backward: Vec<f32> = forward.iter().map(|t| duration - t).collect();
    let random = stepping(duration, duration * 0.618_034 + 0.0137, 4096);
    let mut group = c.benchmark_group("decompress_a_31_joint_pose");
    let mut pose = skeleton.rest.clone();
    for (name, times, fresh) in [
        ("compressed_forward", &forward, false),
        ("compressed_backward", &backward, false),
        ("compressed_random", &random, true),
    ] {
        let mut cursor = TrackCursor::default();
        let mut i = 0;
        group.bench_function(name, |b| {
            b.iter(|| {
                i = (i + 1) % times.len();
                if fresh {
                    cursor = TrackCursor::default();
                }
                clip.sample(black_box(times[i]), &mut cursor, &mut pose)
                    .expect("sized");
                black_box(&pose);
            })
        });
    }
    // As the plugin samples it: through `pose::sample`, whose context keeps each channel's
    // two decoded keys. At 60 fps this 120 Hz take never meets the same two keys twice; at
    // 240 fps (the Fox's 25 Hz keys at 60 fps are alike) every other frame does.
    let slow = stepping(duration, 1.0 / 240.0, 4096);
    for (name, times) in [("context_forward", &forward), ("context_240_fps", &slow)] {
        let mut context = SamplingContext::new(&clip);
        let mut i = 0;
        group.bench_function(name, |b| {
            b.iter(|| {
                i = (i + 1) % times.len();
                pose::sample(&clip, black_box(times[i]), &mut context, &mut pose).expect("sized");
                black_box(&pose);
            })
        });
    }
    for (name, times) in [("raw_forward", &forward), ("raw_random", &random)] {
        let mut context = SamplingContext::new(&set);
        let mut i = 0;
        group.bench_function(name, |b| {
            b.iter(|| {
                i = (i + 1) % times.len();
                if name == "raw_random" {
                    context = SamplingContext::new(&set);
                }
                pose::sample(&set, black_box(times[i]), &mut context, &mut pose).expect("sized");
                black_box(&pose);
            })
        });
    }
    group.finish();
}

criterion_group!(benches, decompress);
criterion_main!(benches);
