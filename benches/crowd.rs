//! The comparison that matters: the Fox's Walk on N skeletons, played by this plugin and by
//! `bevy_animation` from the same glTF data, in headless apps on the same machine and run.
//! "systems" apps have no transform propagation (the animation systems and Bevy's minimal
//! frame only); "frame" apps add `TransformPlugin`, so the whole frame is measured.
//!
//! `cargo bench --bench crowd`

use bevy_quat_anim_workspace::crowd::{Engine, crowd_app, fox};
use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};

fn crowd(c: &mut Criterion) {
    let (rig, clip) = fox().expect("assets/models/Fox.glb");
    for propagate in [false, true] {
        let mut group = c.benchmark_group(if propagate {
            "crowd_frame"
        } else {
            "crowd_systems"
        });
        group.sample_size(20);
        for count in [100usize, 1_000, 10_000] {
            group.throughput(Throughput::Elements((count * rig.names.len()) as u64));
            for (engine, label) in [
                (Engine::QuatAnim, "quat_anim"),
                (Engine::BevyAnimation, "bevy_animation"),
            ] {
                let (mut app, _) = crowd_app(engine, count, propagate, &rig, &clip);
                // Bind, load and settle before measuring.
                for _ in 0..5 {
                    app.update();
                }
                group.bench_function(BenchmarkId::new(label, count), |b| b.iter(|| app.update()));
            }
        }
        group.finish();
    }
}

criterion_group!(benches, crowd);
criterion_main!(benches);
