//! Retargeting cost per frame: the CMU walk onto the walking actor, live (the rotation
//! transfer alone, and with foot locking) beside the offline alternative, sampling the clip
//! retargeted once (the plugin's sample job on its packed tracks); and the one-off cost of
//! retargeting the whole take.
//!
//! `cargo bench --bench retarget` (reads `mocap/cmu_131_01.bvh`; skips without it)

use bevy_quat_anim::quat_anim::pose::{self, SamplingContext};
use bevy_quat_anim::quat_anim::retarget::{FootLock, LiveFeet};
use bevy_quat_anim::retarget::{frame_times, source_poses};
use bevy_quat_anim_workspace::data::CMU_WALK;
use bevy_quat_anim_workspace::mocap::{Target, load_take, retargeted_clip};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

fn retarget(c: &mut Criterion) {
    let Some(text) = CMU_WALK.read_text_for_test() else {
        return;
    };
    let (take, _) = load_take(&text).unwrap();
    let target = Target::actor();
    let retarget = target.retarget(&take).unwrap();
    let times = frame_times(take.clip.duration(), take.frame_time);
    let sources = source_poses(&take.clip, &retarget, &times);
    let lock = FootLock::default();
    let clip = retargeted_clip(&take, &retarget, Some(&lock)).unwrap();

    let mut group = c.benchmark_group("retarget_frame");
    let mut scratch = retarget.scratch();
    let mut out = retarget.target_rest().clone();
    let mut frame = 0;
    group.bench_function("live transfer", |b| {
        b.iter(|| {
            frame = (frame + 1) % sources.len();
            retarget
                .transfer(black_box(&sources[frame]), &mut scratch, &mut out)
                .unwrap();
        });
    });
    let mut feet = LiveFeet::default();
    group.bench_function("live transfer + foot locking", |b| {
        b.iter(|| {
            frame = (frame + 1) % sources.len();
            retarget
                .live(
                    black_box(&sources[frame]),
                    take.frame_time,
                    &lock,
                    &mut feet,
                    &mut scratch,
                    &mut out,
                )
                .unwrap();
        });
    });
    let set = clip.playback();
    let mut context = SamplingContext::new(set);
    let mut sampled = pose::LocalPose::identity(clip.track_count());
    group.bench_function("offline: sample the retargeted clip", |b| {
        b.iter(|| {
            frame = (frame + 1) % times.len();
            pose::sample(set, black_box(times[frame]), &mut context, &mut sampled).unwrap();
        });
    });
    group.finish();

    let mut group = c.benchmark_group("retarget_take");
    group.sample_size(10);
    group.bench_function("the whole take, feet locked", |b| {
        b.iter(|| retargeted_clip(&take, &retarget, Some(&lock)).unwrap());
    });
    group.finish();
}

criterion_group!(benches, retarget);
criterion_main!(benches);
