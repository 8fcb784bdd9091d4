//! The pose jobs' four-lane kernels against their joint-by-joint references
//! (`quat_anim::pose::scalar`), on a Fox-sized skeleton (24 joints) in a crowd of 64 (small
//! enough for the caches, so the arithmetic is what is timed, not the memory), each
//! character with its own poses, as a crowd's are: sampling (slerps, nlerps, and slerps with
//! lerped translations, four tracks at a time against each track sampled alone), blending (two override layers; a masked override
//! over one leg; an additive layer at weight 0.5), blending onto a base at a few joints, and
//! local-to-model. Each group times the two forms in the same run: compare their medians
//! (`python3 benches/ratios.py` prints each kernel's ratio to its scalar reference).
//!
//! `cargo bench --bench kernels`

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use quat_anim::pose::{self, Affine3, BlendLayer, LocalPose, SamplingContext, scalar};
use quat_anim::{
    Interpolation, Quat, RotationTrack, TrackCursor, TrackSet, Vec3, Vec3Interpolation, Vec3Track,
};
use std::hint::black_box;

const JOINTS: usize = 24;
const KEYS: usize = 32;
const CHARACTERS: usize = 64;

/// A wandering pose, varied by `seed`.
fn pose(seed: f32) -> LocalPose {
    let mut pose = LocalPose::identity(JOINTS);
    for j in 0..JOINTS {
        let t = j as f32 * 0.37 + seed;
        pose.rotations_mut()[j] = Quat::from_axis_angle(
            Vec3::new(t.sin(), 1.0, (0.7 * t).cos()).normalize(),
            t.sin(),
        );
        pose.translations_mut()[j] = Vec3::new(0.0, 0.1 * (j as f32 + 1.0), 0.02 * t.cos());
        pose.scales_mut()[j] = Vec3::splat(1.0 + 0.01 * t.sin());
    }
    pose
}

/// A Fox-like hierarchy: a spine from the root and three limbs off it.
fn parents() -> Vec<Option<usize>> {
    (0..JOINTS)
        .map(|j| match j {
            0 => None,
            1..=6 => Some(j - 1),
            7 | 13 | 19 => Some(3),
            _ => Some(j - 1),
        })
        .collect()
}

/// The 1 000 characters' inputs: per character two override poses, an additive offset pose
/// and an output.
struct Crowd {
    a: Vec<LocalPose>,
    b: Vec<LocalPose>,
    offset: Vec<LocalPose>,
    out: Vec<LocalPose>,
    model: Vec<Vec<Affine3>>,
    rest: LocalPose,
    leg: Vec<f32>,
    leg_joints: Vec<u32>,
}

fn crowd() -> Crowd {
    let per = |seed: f32| {
        (0..CHARACTERS)
            .map(|c| pose(seed + c as f32 * 0.01))
            .collect()
    };
    let leg: Vec<f32> = (0..JOINTS)
        .map(|j| if (13..19).contains(&j) { 1.0 } else { 0.0 })
        .collect();
    Crowd {
        a: per(0.0),
        b: per(1.3),
        offset: per(2.1),
        out: per(0.5),
        model: vec![vec![Affine3::IDENTITY; JOINTS]; CHARACTERS],
        rest: LocalPose::identity(JOINTS),
        leg,
        leg_joints: (13..19).collect(),
    }
}

type Blend = fn(&[BlendLayer<'_>], &[BlendLayer<'_>], &LocalPose, f32, &mut LocalPose);

fn blends(c: &mut Criterion) {
    let mut crowd = crowd();
    let kernels: [(&str, Blend); 2] = [
        ("lanes", |l, a, r, t, o| pose::blend(l, a, r, t, o).unwrap()),
        ("scalar", |l, a, r, t, o| {
            scalar::blend(l, a, r, t, o).unwrap()
        }),
    ];
    let mut group = c.benchmark_group("kernel_blend");
    group.throughput(Throughput::Elements((CHARACTERS * JOINTS) as u64));
    for case in ["two_overrides", "masked_leg_override", "additive_half"] {
        for (kernel, blend) in kernels {
            group.bench_function(BenchmarkId::new(kernel, case), |bench| {
                bench.iter(|| {
                    let Crowd {
                        a,
                        b,
                        offset,
                        out,
                        rest,
                        leg,
                        ..
                    } = &mut crowd;
                    for c in 0..CHARACTERS {
                        let (a, b, offset) = (&a[c], &b[c], &offset[c]);
                        match case {
                            "two_overrides" => {
                                let layers = [BlendLayer::new(a, 0.6), BlendLayer::new(b, 0.4)];
                                blend(&layers, &[], rest, 0.1, &mut out[c]);
                            }
                            "masked_leg_override" => {
                                let masked = BlendLayer::new(b, 0.8).masked(leg);
                                let layers = [BlendLayer::new(a, 1.0), masked];
                                blend(&layers, &[], rest, 0.1, &mut out[c]);
                            }
                            _ => {
                                let additive = [BlendLayer::new(offset, 0.5)];
                                let layers = [BlendLayer::new(a, 1.0)];
                                blend(&layers, &additive, rest, 0.1, &mut out[c]);
                            }
                        }
                    }
                    black_box(&crowd.out);
                });
            });
        }
    }
    group.finish();

    let mut group = c.benchmark_group("kernel_blend_onto_one_leg");
    group.throughput(Throughput::Elements((CHARACTERS * 6) as u64));
    let under = vec![0.2f32; JOINTS];
    type Onto = fn(&[f32], &[BlendLayer<'_>], &LocalPose, &[u32], &mut LocalPose);
    let kernels: [(&str, Onto); 2] = [
        ("lanes", |u, l, r, j, o| {
            pose::blend_onto(u, l, &[], r, 0.1, j, o).unwrap()
        }),
        ("scalar", |u, l, r, j, o| {
            scalar::blend_onto(u, l, &[], r, 0.1, j, o).unwrap()
        }),
    ];
    for (kernel, onto) in kernels {
        group.bench_function(BenchmarkId::new(kernel, "fox"), |bench| {
            bench.iter(|| {
                let Crowd {
                    b,
                    out,
                    rest,
                    leg,
                    leg_joints,
                    ..
                } = &mut crowd;
                for c in 0..CHARACTERS {
                    let layers = [BlendLayer::new(&b[c], 0.8).masked(leg)];
                    onto(&under, &layers, rest, leg_joints, &mut out[c]);
                }
                black_box(&crowd.out);
            });
        });
    }
    group.finish();
}

fn local_to_model(c: &mut Criterion) {
    let mut crowd = crowd();
    let parents = parents();
    type Job = fn(&LocalPose, &[Option<usize>], &mut [Affine3]);
    let kernels: [(&str, Job); 2] = [
        ("lanes", |p, parents, o| {
            pose::local_to_model(p, parents, &Affine3::IDENTITY, o).unwrap()
        }),
        ("scalar", |p, parents, o| {
            scalar::local_to_model(p, parents, &Affine3::IDENTITY, o).unwrap()
        }),
    ];
    let mut group = c.benchmark_group("kernel_local_to_model");
    group.throughput(Throughput::Elements((CHARACTERS * JOINTS) as u64));
    for (kernel, job) in kernels {
        group.bench_function(BenchmarkId::new(kernel, "fox"), |bench| {
            bench.iter(|| {
                for (pose, model) in crowd.a.iter().zip(&mut crowd.model) {
                    job(pose, &parents, model);
                }
                black_box(&crowd.model);
            });
        });
    }
    group.finish();
}

/// Sampling a clip's tracks, every one keyed at the same times (as a glTF animation's or a
/// BVH take's are): four tracks per operation (the sampling job), against each track sampled
/// alone by its own slerp, nlerp or lerp. Rotations by slerp, by nlerp, and by slerp with a
/// translation by lerp on every joint.
fn sampling(c: &mut Criterion) {
    sample_case(c, "kernel_sample_slerp", Interpolation::Slerp, false);
    sample_case(c, "kernel_sample_nlerp", Interpolation::Nlerp, false);
    sample_case(
        c,
        "kernel_sample_slerp_and_lerp",
        Interpolation::Slerp,
        true,
    );
}

/// One of [`sampling`]'s groups: `mode` rotations, and translations by lerp where
/// `translated`.
fn sample_case(c: &mut Criterion, group: &str, mode: Interpolation, translated: bool) {
    let times: Vec<f32> = (0..KEYS).map(|i| i as f32 / 30.0).collect();
    let poses: Vec<LocalPose> = (0..KEYS).map(|i| pose(i as f32 * 0.2)).collect();
    let tracks: Vec<(RotationTrack, Option<Vec3Track>)> = (0..JOINTS)
        .map(|j| {
            let keys: Vec<Quat> = poses.iter().map(|p| p.rotations()[j]).collect();
            let rotation = RotationTrack::new(times.clone(), keys, mode).unwrap();
            let moves = poses.iter().map(|p| p.translations()[j]);
            let translation = translated
                .then(|| Vec3Track::new(times.clone(), moves, Vec3Interpolation::Linear).unwrap());
            (rotation, translation)
        })
        .collect();
    let set = TrackSet::new(tracks.iter().map(|(r, t)| (r, t.as_ref())));
    let mut contexts = vec![SamplingContext::new(&set); CHARACTERS];
    let mut cursors = vec![[[TrackCursor::START; 2]; JOINTS]; CHARACTERS];
    let mut out: Vec<LocalPose> = (0..CHARACTERS)
        .map(|_| LocalPose::identity(JOINTS))
        .collect();
    let mut group = c.benchmark_group(group);
    group.throughput(Throughput::Elements((CHARACTERS * JOINTS) as u64));
    let mut t = 0.0f32;
    group.bench_function(BenchmarkId::new("lanes", "fox"), |bench| {
        bench.iter(|| {
            t = (t + 0.016) % 1.0;
            for (c, (context, pose)) in contexts.iter_mut().zip(&mut out).enumerate() {
                let at = (t + c as f32 * 0.001) % 1.0;
                pose::sample(&set, at, context, pose).unwrap();
            }
            black_box(&out);
        });
    });
    group.bench_function(BenchmarkId::new("scalar", "fox"), |bench| {
        bench.iter(|| {
            t = (t + 0.016) % 1.0;
            for (c, (cursors, pose)) in cursors.iter_mut().zip(&mut out).enumerate() {
                let at = (t + c as f32 * 0.001) % 1.0;
                let (rotations, translations, _) = pose.columns_mut();
                for (j, ((rotation, translation), cursor)) in
                    tracks.iter().zip(cursors.iter_mut()).enumerate()
                {
                    rotations[j] = rotation.sample_with_cursor(at, &mut cursor[0]);
                    if let Some(track) = translation {
                        translations[j] = track.sample_with_cursor(at, &mut cursor[1]);
                    }
                }
            }
            black_box(&out);
        });
    });
    group.finish();
}

criterion_group!(benches, sampling, blends, local_to_model);
criterion_main!(benches);
