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
//!
//! `cargo bench --bench crowd`

use bevy_quat_anim_workspace::crowd::{
    Engine, LayerWeights, add_additive_layer, add_masked_layers, crowd_app, fox,
    update_timing_post_update,
};
use bevy_quat_anim_workspace::data::FOX;
use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use std::time::Duration;

/// The crowd sizes, also the plot's x axis. One skeleton shows each engine's fixed cost per
/// frame (its systems' scheduling), which the larger crowds spread over more joints.
const COUNTS: [usize; 6] = [1, 100, 300, 1_000, 3_000, 10_000];

fn crowd(c: &mut Criterion) {
    let Some(path) = FOX.for_test() else {
        return;
    };
    let (rig, clip) = fox(&path).unwrap_or_else(|e| panic!("{e}"));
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

fn layer_weights(c: &mut Criterion) {
    let Some(path) = FOX.for_test() else {
        return;
    };
    let (rig, clip) = fox(&path).unwrap_or_else(|e| panic!("{e}"));
    let mut group = c.benchmark_group("crowd_layer_weights");
    group.sample_size(20);
    for count in [100, 1_000] {
        group.throughput(Throughput::Elements((count * rig.names.len()) as u64));
        for weights in [LayerWeights::Constant, LayerWeights::EveryFrame] {
            let (mut app, _) = crowd_app(Engine::QuatAnim, count, false, &rig, &clip);
            add_additive_layer(&mut app, &clip, 3, weights);
            for _ in 0..5 {
                app.update();
            }
            let id = BenchmarkId::new(weights.id(), count);
            group.bench_function(id, |b| b.iter(|| app.update()));
        }
    }
    group.finish();
}

fn layers(c: &mut Criterion) {
    let Some(path) = FOX.for_test() else {
        return;
    };
    let (rig, clip) = fox(&path).unwrap_or_else(|e| panic!("{e}"));
    let mut group = c.benchmark_group("crowd_layers");
    group.sample_size(20);
    for count in [100, 1_000] {
        group.throughput(Throughput::Elements((count * rig.names.len()) as u64));
        for layered in [false, true] {
            let (mut app, _) = crowd_app(Engine::QuatAnim, count, false, &rig, &clip);
            if layered {
                add_masked_layers(&mut app, &rig, &clip);
            }
            for _ in 0..5 {
                app.update();
            }
            let id = BenchmarkId::new(if layered { "four_layers" } else { "base_only" }, count);
            group.bench_function(id, |b| b.iter(|| app.update()));
        }
    }
    group.finish();
}

criterion_group!(benches, crowd, layer_weights, layers);
criterion_main!(benches);
