//! The comparison that matters: the Fox's Walk on N skeletons, played by this plugin and by
//! `bevy_animation` from the same glTF data, in headless apps on the same machine and run,
//! beside the same skeletons left still (the floor under both).
//!
//! - `crowd_systems`: `PostUpdate` alone, timed inside an otherwise normal frame, in apps
//!   without transform propagation: the animation systems and nothing else.
//! - `crowd_frame`: the whole `App::update`, with `TransformPlugin`'s propagation.
//! - `crowd_layer_weights`: this plugin's Fox crowd with a 3-joint additive layer, the whole
//!   `App::update` without propagation, the layer's weight set once or on every skeleton
//!   every frame: what a weight changed per frame costs.
//! - `crowd_layers`: the same crowd playing its walk alone, or a four-layer masked blend
//!   (`crowd::add_masked_layers`), the whole `App::update` without propagation.
//! - `crowd_local_to_model`: the arithmetic of the skeletons' `GlobalTransform`s alone, outside
//!   the ECS: `quat_anim::pose::local_to_model` over N Fox poses (the Walk sampled), each
//!   pose and output in its own buffers, as a skeleton's are.
//! - `crowd_frame_paired`: the whole frame of both engines at 1 000 and 10 000 skeletons,
//!   in alternating blocks: each of criterion's samples plays a block of this plugin's frames
//!   (timed, what criterion reports) and then as many of bevy_animation's (timed on the
//!   side), each block after two untimed frames of its own app so that it starts with its
//!   own data in the caches. Printed after each: the median and spread of the per-pair
//!   ratios and the ratio of the mean frames, ratios that the machine's drift between two
//!   benchmarks (our frame has read 2.4-4.4 ms within an hour here) cannot move.
//!
//! - `crowd_state_machine`: the Fox crowd moving between Survey, Walk and Run, each Fox at
//!   its own random times: by this plugin's state machine, by hand-set layers doing the same
//!   blends, and by bevy_animation's `AnimationTransitions`, the whole `App::update` without
//!   propagation (`tests/crowd.rs` checks the three make the same switches, and the machine
//!   the hand-set layers' poses).
//!
//! - `crowd_layers_paired`: 1 000 Foxes, the whole frame: the walk alone against an additive
//!   layer over 3 joints, a masked override over one leg and the four-layer stack, in
//!   rotating blocks; the per-block ratios printed.
//! - `crowd_transition_paired`: 1 000 Foxes on a state machine, the whole frame: one clip,
//!   every Fox inertializing on every frame, every Fox crossfading, in rotating blocks; the
//!   per-block ratios to the one clip printed.
//!
//! - `crowd_compressed_paired`: 1 000 and 10 000 Foxes, the whole frame: the Walk's raw keys
//!   against the same Walk compressed (`crowd::compressed_clip`, 0.01 cm), in alternating
//!   blocks; the per-block ratios printed (issue 27's goal: 1.1x at most at 1 000).
//!
//! `cargo bench --bench crowd`

use bevy::prelude::App;
use bevy_quat_anim::KeyframeClip;
use bevy_quat_anim::TransitionMode;
use bevy_quat_anim_workspace::crowd::{
    Engine, LayerWeights, Layering, Rig, Switching, add_additive_layer, add_masked_layers,
    compressed_clip, crowd_app, fox_for_test, fox_states_for_test, switching_crowd_app,
    transitioning_crowd_app, update_timing_post_update,
};
use criterion::measurement::WallTime;
use criterion::{
    BenchmarkGroup, BenchmarkId, Criterion, Throughput, criterion_group, criterion_main,
};
use std::time::{Duration, Instant};

/// The crowd sizes, also the plot's x axis. One skeleton shows each engine's fixed cost per
/// frame (its systems' scheduling), which the larger crowds spread over more joints.
const COUNTS: [usize; 6] = [1, 100, 300, 1_000, 3_000, 10_000];

fn crowd(c: &mut Criterion) {
    let Some((rig, clip)) = fox_for_test() else {
        return;
    };
    for propagate in [false, true] {
        let mut group = c.benchmark_group(if propagate {
            "crowd_frame"
        } else {
            "crowd_systems"
        });
        group.sample_size(20);
        for count in COUNTS {
            group.throughput(Throughput::Elements((count * rig.names.len()) as u64));
            for engine in Engine::ALL {
                let (mut app, _) = crowd_app(engine, count, propagate, &rig, &clip);
                // Bind, load and settle before measuring.
                for _ in 0..5 {
                    app.update();
                }
                let id = BenchmarkId::new(engine.id(), count);
                if propagate {
                    group.bench_function(id, |b| b.iter(|| app.update()));
                } else {
                    group.bench_function(id, |b| {
                        b.iter_custom(|iters| {
                            (0..iters)
                                .map(|_| update_timing_post_update(&mut app))
                                .sum::<Duration>()
                        })
                    });
                }
            }
        }
        group.finish();
    }
}

/// A way of playing this plugin's Fox crowd: its benchmark id and what it adds to the app.
type Variant = (&'static str, fn(&mut App, &Rig, &KeyframeClip));

/// Measures this plugin's Fox crowd of 100 and 1 000 skeletons played each way of
/// `variants`, the whole `App::update` without propagation, in one group.
fn crowd_variants(c: &mut Criterion, group: &str, variants: &[Variant]) {
    let Some((rig, clip)) = fox_for_test() else {
        return;
    };
    let mut group = c.benchmark_group(group);
    group.sample_size(20);
    for count in [100, 1_000] {
        group.throughput(Throughput::Elements((count * rig.names.len()) as u64));
        for (id, add) in variants {
            let (mut app, _) = crowd_app(Engine::QuatAnim, count, false, &rig, &clip);
            add(&mut app, &rig, &clip);
            for _ in 0..5 {
                app.update();
            }
            group.bench_function(BenchmarkId::new(*id, count), |b| b.iter(|| app.update()));
        }
    }
    group.finish();
}

fn layer_weights(c: &mut Criterion) {
    crowd_variants(
        c,
        "crowd_layer_weights",
        &[
            (LayerWeights::Constant.id(), |app, _, clip| {
                add_additive_layer(app, clip, 3, LayerWeights::Constant);
            }),
            (LayerWeights::EveryFrame.id(), |app, _, clip| {
                add_additive_layer(app, clip, 3, LayerWeights::EveryFrame);
            }),
        ],
    );
}

fn layers(c: &mut Criterion) {
    crowd_variants(
        c,
        "crowd_layers",
        &[
            ("base_only", |_, _, _| {}),
            ("four_layers", add_masked_layers),
        ],
    );
}

/// The model-space arithmetic of N Fox skeletons, outside the ECS: the floor under what
/// computing their `GlobalTransform`s can cost.
fn local_to_model(c: &mut Criterion) {
    use bevy_quat_anim::quat_anim::pose::{self, Affine3, LocalPose, SamplingContext};
    let Some((rig, clip)) = fox_for_test() else {
        return;
    };
    let set = clip.playback();
    let mut group = c.benchmark_group("crowd_local_to_model");
    group.sample_size(20);
    for count in [1_000usize, 10_000] {
        group.throughput(Throughput::Elements((count * rig.names.len()) as u64));
        // Each skeleton's pose: the rest, its animated joints sampled at its own time.
        let poses: Vec<LocalPose> = (0..count)
            .map(|s| {
                let mut sampled = LocalPose::identity(clip.track_count());
                let mut context = SamplingContext::new(set);
                let t = s as f32 * 0.013 % clip.duration();
                pose::sample(set, t, &mut context, &mut sampled).unwrap();
                let mut pose =
                    LocalPose::from_joints(rig.rest.iter().map(|t| pose::JointTransform {
                        rotation: t.rotation.into(),
                        translation: t.translation.into(),
                        scale: t.scale.into(),
                    }));
                for (i, name) in rig.names.iter().enumerate() {
                    if let Some(track) = clip.tracks().position(|(n, _)| n == name) {
                        pose.rotations_mut()[i] = sampled.rotations()[track];
                    }
                }
                pose
            })
            .collect();
        let mut outputs = vec![vec![Affine3::IDENTITY; rig.names.len()]; count];
        group.bench_function(BenchmarkId::new("local_to_model", count), |b| {
            b.iter(|| {
                for (pose, out) in poses.iter().zip(outputs.iter_mut()) {
                    pose::local_to_model(pose, &rig.parents, &Affine3::IDENTITY, out).unwrap();
                }
            });
        });
    }
    group.finish();
}

/// Frames each app plays untimed before each of its timed blocks in `crowd_frame_paired`, so
/// a block starts with its own app's data in the caches, as in a game that runs one of them.
const BLOCK_WARM_UP: u64 = 2;

/// Plays `frames` frames of `app` after [`BLOCK_WARM_UP`] untimed ones; the time of the
/// `frames`.
fn timed_block(app: &mut App, frames: u64) -> Duration {
    for _ in 0..BLOCK_WARM_UP {
        app.update();
    }
    let start = Instant::now();
    for _ in 0..frames {
        app.update();
    }
    start.elapsed()
}

/// The median and spread of `blocks`' per-pair ratios (second over first) and the ratio of
/// their mean frames, with each side's median block, for a paired group's line.
fn pair_summary(blocks: &[(f64, f64)]) -> String {
    let mut ratios: Vec<f64> = blocks.iter().map(|(a, b)| b / a).collect();
    let (sum_a, sum_b) = blocks
        .iter()
        .fold((0.0, 0.0), |(x, y), (a, b)| (x + a, y + b));
    let mut first_ms: Vec<f64> = blocks.iter().map(|p| p.0).collect();
    let mut second_ms: Vec<f64> = blocks.iter().map(|p| p.1).collect();
    let quantile = |v: &mut Vec<f64>, q: usize| {
        v.sort_by(f64::total_cmp);
        v[v.len() * q / 10]
    };
    format!(
        "{} block pairs, median {:.2}x (10th-90th percentile {:.2}-{:.2}x), mean frames {:.2}x; \
         medians {:.3} ms / {:.3} ms",
        blocks.len(),
        quantile(&mut ratios, 5),
        quantile(&mut ratios, 1),
        quantile(&mut ratios, 9),
        sum_b / sum_a,
        quantile(&mut second_ms, 5),
        quantile(&mut first_ms, 5),
    )
}

/// Criterion's samples of `id`, each a block of `first`'s frames (timed, what criterion
/// reports) and then as many of `second`'s (timed on the side); per block pair, each app's
/// mean frame in milliseconds (none where the benchmark was filtered out).
fn alternating_blocks(
    group: &mut BenchmarkGroup<'_, WallTime>,
    id: BenchmarkId,
    first: &mut App,
    second: &mut App,
) -> Vec<(f64, f64)> {
    let mut blocks = Vec::new();
    group.bench_function(id, |b| {
        b.iter_custom(|iters| {
            let per_frame = |d: Duration| d.as_secs_f64() * 1e3 / iters as f64;
            let a = timed_block(first, iters);
            let b = timed_block(second, iters);
            blocks.push((per_frame(a), per_frame(b)));
            a
        })
    });
    blocks
}

/// `crowd_frame_paired`: see the module's documentation.
fn paired(c: &mut Criterion) {
    let Some((rig, clip)) = fox_for_test() else {
        return;
    };
    let mut group = c.benchmark_group("crowd_frame_paired");
    group.sample_size(20);
    for count in [1_000usize, 10_000] {
        let (mut ours, _) = crowd_app(Engine::QuatAnim, count, true, &rig, &clip);
        let (mut theirs, _) = crowd_app(Engine::BevyAnimation, count, true, &rig, &clip);
        for _ in 0..5 {
            ours.update();
            theirs.update();
        }
        group.throughput(Throughput::Elements((count * rig.names.len()) as u64));
        let id = BenchmarkId::new("quat_anim", count);
        let blocks = alternating_blocks(&mut group, id, &mut ours, &mut theirs);
        if blocks.is_empty() {
            continue; // Filtered out.
        }
        println!(
            "crowd_frame_paired/{count}: bevy_animation / bevy_quat_anim per pair: {}",
            pair_summary(&blocks)
        );
    }
    group.finish();
}

/// `crowd_compressed_paired`: see the module's documentation.
fn compressed_cost(c: &mut Criterion) {
    let Some((rig, clip)) = fox_for_test() else {
        return;
    };
    let compressed = compressed_clip(&rig, &clip).expect("the Walk compresses");
    let mut group = c.benchmark_group("crowd_compressed_paired");
    group.sample_size(20);
    for count in [1_000usize, 10_000] {
        let (mut raw, _) = crowd_app(Engine::QuatAnim, count, true, &rig, &clip);
        let (mut ours, _) = crowd_app(Engine::QuatAnim, count, true, &rig, &compressed);
        for _ in 0..5 {
            raw.update();
            ours.update();
        }
        group.throughput(Throughput::Elements((count * rig.names.len()) as u64));
        let id = BenchmarkId::new("raw_walk", count);
        let blocks = alternating_blocks(&mut group, id, &mut raw, &mut ours);
        if !blocks.is_empty() {
            println!(
                "crowd_compressed_paired/{count}: compressed / raw walk per pair: {}",
                pair_summary(&blocks)
            );
        }
    }
    group.finish();
}

/// `crowd_transition_paired`: 1 000 Foxes on a state machine playing one clip, every Fox in
/// an inertialization on every frame, and every Fox in a crossfade, the whole frame with
/// propagation ([`transitioning_crowd_app`]), each Fox switching every 0.3 s or every 1 s
/// (transitions as long), in rotating blocks as `crowd_frame_paired`'s: each sample plays a
/// block of the one clip (what criterion reports), then one of each transition mode.
/// Printed: each mode's per-block ratio to the one clip (issue 25: the inertialization's
/// goal is 1.15x at most).
fn transition_cost(c: &mut Criterion) {
    let Some((rig, clips)) = fox_states_for_test() else {
        return;
    };
    let mut group = c.benchmark_group("crowd_transition_paired");
    group.sample_size(20);
    let count = 1_000;
    for every in [18u32, 60] {
        let mut one_clip = transitioning_crowd_app((None, every), count, &rig, &clips);
        let modes = [TransitionMode::Inertialize, TransitionMode::Crossfade];
        let mut switching =
            modes.map(|mode| transitioning_crowd_app((Some(mode), every), count, &rig, &clips));
        // Loaded, bound, and every Fox well into its switching.
        for _ in 0..2 * every + 4 {
            one_clip.update();
            for app in &mut switching {
                app.update();
            }
        }
        let mut blocks: [Vec<(f64, f64)>; 2] = [Vec::new(), Vec::new()];
        group.throughput(Throughput::Elements((count * rig.names.len()) as u64));
        let id = format!("one_clip_switching_every_{every}_frames");
        group.bench_function(BenchmarkId::new(id, count), |b| {
            b.iter_custom(|iters| {
                let per_frame = |d: Duration| d.as_secs_f64() * 1e3 / iters as f64;
                let base = timed_block(&mut one_clip, iters);
                for (app, pairs) in switching.iter_mut().zip(&mut blocks) {
                    pairs.push((per_frame(base), per_frame(timed_block(app, iters))));
                }
                base
            })
        });
        for (mode, pairs) in modes.iter().zip(&blocks) {
            if !pairs.is_empty() {
                println!(
                    "crowd_transition_paired/{count}, switching every {every} frames: \
                     {mode:?} / one clip per pair: {}",
                    pair_summary(pairs)
                );
            }
        }
    }
    group.finish();
}

/// `crowd_layers_paired`: 1 000 Foxes playing the walk alone, and with each of the layer
/// stacks of [`Layering`] (an additive layer over 3 joints, a masked override over one leg,
/// the four-layer stack), the whole frame with propagation, in rotating blocks as
/// `crowd_frame_paired`'s: each sample plays a block of the walk alone (what criterion
/// reports), then one of each stack. Printed: each stack's per-block ratio to the walk alone
/// (issue 26's goals: 1.15x, 1.2x) and its cost per node above it.
fn layer_cost(c: &mut Criterion) {
    let Some((rig, clip)) = fox_for_test() else {
        return;
    };
    let mut group = c.benchmark_group("crowd_layers_paired");
    group.sample_size(20);
    let count = 1_000;
    let (mut alone, _) = crowd_app(Engine::QuatAnim, count, true, &rig, &clip);
    let mut layered = Layering::ALL.map(|stack| {
        let (mut app, _) = crowd_app(Engine::QuatAnim, count, true, &rig, &clip);
        stack.add(&mut app, &rig, &clip);
        app
    });
    for _ in 0..5 {
        alone.update();
        for app in &mut layered {
            app.update();
        }
    }
    let mut blocks: [Vec<(f64, f64)>; 3] = Default::default();
    group.throughput(Throughput::Elements((count * rig.names.len()) as u64));
    group.bench_function(BenchmarkId::new("walk_alone", count), |b| {
        b.iter_custom(|iters| {
            let per_frame = |d: Duration| d.as_secs_f64() * 1e3 / iters as f64;
            let base = timed_block(&mut alone, iters);
            for (app, pairs) in layered.iter_mut().zip(&mut blocks) {
                pairs.push((per_frame(base), per_frame(timed_block(app, iters))));
            }
            base
        })
    });
    let nodes = (count * rig.names.len()) as f64;
    for (stack, pairs) in Layering::ALL.iter().zip(&blocks) {
        if pairs.is_empty() {
            continue;
        }
        let mut above: Vec<f64> = pairs.iter().map(|(a, b)| (b - a) * 1e6 / nodes).collect();
        above.sort_by(f64::total_cmp);
        println!(
            "crowd_layers_paired/{count}: {} / walk alone per pair: {}; above it {:.1} ns a node (median)",
            stack.id(),
            pair_summary(pairs),
            above[above.len() / 2],
        );
    }
    group.finish();
}

/// The Fox crowd moving between Survey, Walk and Run at each Fox's own random times (1 to
/// 3 s apart, 0.3 s linear blends), driven by this plugin's state machine, by hand-set layers
/// (the same blends, [`Switching::HandLayers`]) and by bevy_animation's
/// `AnimationTransitions`: the whole `App::update` without propagation.
fn switching(c: &mut Criterion) {
    let Some((rig, clips)) = fox_states_for_test() else {
        return;
    };
    let mut group = c.benchmark_group("crowd_state_machine");
    group.sample_size(20);
    for count in [100, 1_000] {
        group.throughput(Throughput::Elements((count * rig.names.len()) as u64));
        for driver in Switching::ALL {
            let (mut app, _) = switching_crowd_app(driver, count, &rig, &clips);
            for _ in 0..5 {
                app.update();
            }
            group.bench_function(BenchmarkId::new(driver.id(), count), |b| {
                b.iter(|| app.update());
            });
        }
    }
    group.finish();
}

criterion_group!(
    benches,
    crowd,
    layer_weights,
    layers,
    layer_cost,
    local_to_model,
    paired,
    switching,
    transition_cost,
    compressed_cost
);
criterion_main!(benches);
