//! A transition's cost per character, without the ECS: a Fox-sized skeleton (24 joints, 32
//! keys a track) playing one clip, crossfading (both clips sampled and blended) and
//! inertializing (one clip sampled, the decaying offsets added), 1 000 characters each with
//! its own sampling contexts and poses, as a crowd's are. The crowd frame the issue asks for
//! needs the plugin's mode (issue 25, item 2); this is the arithmetic under it.
//!
//! `cargo bench --bench inertialize`

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use quat_anim::pose::{self, BlendLayer, Inertialization, LocalPose, SamplingContext};
use quat_anim::{Interpolation, Quat, RotationTrack, TrackSet, Vec3, Vec3Interpolation, Vec3Track};
use std::hint::black_box;

const JOINTS: usize = 24;
const KEYS: usize = 32;
const CHARACTERS: usize = 1_000;

/// A clip's tracks: wandering rotations, and a bobbing translation on the first joint.
fn clip(seed: f32) -> (Vec<RotationTrack>, Vec3Track) {
    let times: Vec<f32> = (0..KEYS).map(|i| i as f32 / 30.0).collect();
    let rotations = (0..JOINTS)
        .map(|j| {
            let keys: Vec<Quat> = (0..KEYS)
                .map(|i| {
                    let t = i as f32 * 0.2 + j as f32 * 0.37 + seed;
                    Quat::from_axis_angle(Vec3::new(t.sin(), 1.0, (0.7 * t).cos()), 0.6 * t.sin())
                })
                .collect();
            RotationTrack::new(times.clone(), keys, Interpolation::Slerp).unwrap()
        })
        .collect();
    let bob: Vec<Vec3> = (0..KEYS)
        .map(|i| Vec3::new(0.0, 1.0 + 0.02 * (i as f32 * 0.4 + seed).sin(), 0.0))
        .collect();
    (
        rotations,
        Vec3Track::new(times, bob, Vec3Interpolation::Linear).unwrap(),
    )
}

fn set(clip: &(Vec<RotationTrack>, Vec3Track)) -> TrackSet {
    TrackSet::new(
        clip.0
            .iter()
            .enumerate()
            .map(|(j, r)| (r, (j == 0).then_some(&clip.1))),
    )
}

/// One character's buffers.
struct Character {
    from: SamplingContext,
    to: SamplingContext,
    a: LocalPose,
    b: LocalPose,
    out: LocalPose,
    inertia: Inertialization,
}

fn transitions(c: &mut Criterion) {
    let (walk, run) = (clip(0.0), clip(1.3));
    let (walk, run) = (set(&walk), set(&run));
    let rest = LocalPose::identity(JOINTS);
    let mut crowd: Vec<Character> = (0..CHARACTERS)
        .map(|_| {
            let mut ch = Character {
                from: SamplingContext::new(&walk),
                to: SamplingContext::new(&run),
                a: LocalPose::identity(JOINTS),
                b: LocalPose::identity(JOINTS),
                out: LocalPose::identity(JOINTS),
                inertia: Inertialization::new(JOINTS),
            };
            // Started at a switch from the walk at 0.5 s to the run at 0: poses a step apart.
            let step = 1.0 / 240.0;
            let mut before = LocalPose::identity(JOINTS);
            let mut target_before = LocalPose::identity(JOINTS);
            pose::sample(&walk, 0.5, &mut ch.from, &mut ch.a).unwrap();
            pose::sample(&walk, 0.5 - step, &mut ch.from, &mut before).unwrap();
            pose::sample(&run, step, &mut ch.to, &mut ch.b).unwrap();
            pose::sample(&run, 0.0, &mut ch.to, &mut target_before).unwrap();
            ch.inertia
                .start((&ch.a, &before), (&ch.b, &target_before), step, 0.3)
                .unwrap();
            ch
        })
        .collect();
    let mut group = c.benchmark_group("transition_per_frame");
    group.throughput(Throughput::Elements(CHARACTERS as u64));
    group.sample_size(30);
    let mut t = 0.0f32;
    let mut tick = || {
        t = (t + 1.0 / 60.0) % 0.28;
        t
    };
    group.bench_function("one clip", |b| {
        b.iter(|| {
            let t = tick();
            for ch in &mut crowd {
                pose::sample(&run, t, &mut ch.to, &mut ch.out).unwrap();
            }
            black_box(crowd[0].out.rotations()[3])
        });
    });
    group.bench_function("crossfade", |b| {
        b.iter(|| {
            let t = tick();
            let w = t / 0.3;
            for ch in &mut crowd {
                pose::sample(&walk, 0.5 + t, &mut ch.from, &mut ch.a).unwrap();
                pose::sample(&run, t, &mut ch.to, &mut ch.b).unwrap();
                let layers = [BlendLayer::new(&ch.a, 1.0 - w), BlendLayer::new(&ch.b, w)];
                pose::blend(&layers, &[], &rest, 0.1, &mut ch.out).unwrap();
            }
            black_box(crowd[0].out.rotations()[3])
        });
    });
    group.bench_function("inertialize", |b| {
        b.iter(|| {
            let t = tick();
            for ch in &mut crowd {
                pose::sample(&run, t, &mut ch.to, &mut ch.b).unwrap();
                ch.inertia.apply(t, &ch.b, &mut ch.out).unwrap();
            }
            black_box(crowd[0].out.rotations()[3])
        });
    });
    group.finish();
}

criterion_group!(benches, transitions);
criterion_main!(benches);
