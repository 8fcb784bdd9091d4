//! quat-anim's operations beside glam's equivalents, on identical inputs in the same run.
//!
//! `cargo bench --bench quat`. Each benchmark maps a batch of 1024 inputs to outputs, so
//! the figures are throughput over realistic data, not the latency of one call on constants.
//! The `*_mapped` groups have the shape of a pose job instead: 4096 inputs mapped into an
//! output slice, with nothing between the calls, so the compiler may unroll and vectorise.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use quat_anim::{Mat3, Quat, Vec3};
use std::hint::black_box;

const BATCH: usize = 1024;

/// The inputs of a `*_mapped` group.
const MAPPED: usize = 4096;

/// A deterministic spread of `BATCH` unit quaternions (no RNG dependency, identical every
/// run).
fn unit_quats(seed: u32) -> Vec<Quat> {
    unit_quats_n(seed, BATCH)
}

/// `count` unit quaternions, as [`unit_quats`].
fn unit_quats_n(seed: u32, count: usize) -> Vec<Quat> {
    let mut state = seed.wrapping_mul(2_654_435_761).wrapping_add(1);
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 17;
        state ^= state << 5;
        (state as f32 / u32::MAX as f32) * 2.0 - 1.0
    };
    (0..count)
        .map(|_| {
            loop {
                if let Some(q) = Quat::new(next(), next(), next(), next()).try_normalize() {
                    break q;
                }
            }
        })
        .collect()
}

fn vectors(seed: u32) -> Vec<Vec3> {
    unit_quats(seed).iter().map(|q| q.vector() * 10.0).collect()
}

fn to_glam(qs: &[Quat]) -> Vec<glam::Quat> {
    qs.iter().map(|&q| q.into()).collect()
}

/// Runs `ours` and `theirs` over the same batch in one group, named `{op}/quat_anim` and
/// `{op}/glam`.
fn compare<A, B, RA, RB>(
    c: &mut Criterion,
    op: &str,
    ours: (&[A], impl Fn(&A) -> RA),
    theirs: (&[B], impl Fn(&B) -> RB),
) {
    let mut group = c.benchmark_group(op);
    group.throughput(Throughput::Elements(BATCH as u64));
    group.bench_function(BenchmarkId::new("quat_anim", BATCH), |b| {
        b.iter(|| {
            for x in black_box(ours.0) {
                black_box(ours.1(x));
            }
        })
    });
    group.bench_function(BenchmarkId::new("glam", BATCH), |b| {
        b.iter(|| {
            for x in black_box(theirs.0) {
                black_box(theirs.1(x));
            }
        })
    });
    group.finish();
}

/// Runs `ours` and `theirs` as pose jobs run: every input of a slice mapped into an output
/// slice, in one group named `{op}/quat_anim` and `{op}/glam`.
fn compare_mapped<A, B, RA: Default + Clone, RB: Default + Clone>(
    c: &mut Criterion,
    op: &str,
    ours: (&[A], impl Fn(&A) -> RA),
    theirs: (&[B], impl Fn(&B) -> RB),
) {
    let mut group = c.benchmark_group(op);
    group.throughput(Throughput::Elements(ours.0.len() as u64));
    let mut out = vec![RA::default(); ours.0.len()];
    group.bench_function(BenchmarkId::new("quat_anim", ours.0.len()), |b| {
        b.iter(|| {
            for (o, x) in out.iter_mut().zip(black_box(ours.0)) {
                *o = ours.1(x);
            }
            black_box(&mut out);
        })
    });
    let mut out = vec![RB::default(); theirs.0.len()];
    group.bench_function(BenchmarkId::new("glam", theirs.0.len()), |b| {
        b.iter(|| {
            for (o, x) in out.iter_mut().zip(black_box(theirs.0)) {
                *o = theirs.1(x);
            }
            black_box(&mut out);
        })
    });
    group.finish();
}

fn benches(c: &mut Criterion) {
    let (p, q) = (unit_quats(1), unit_quats(2));
    let (gp, gq) = (to_glam(&p), to_glam(&q));
    let ts: Vec<f32> = (0..BATCH).map(|i| i as f32 / BATCH as f32).collect();
    let pairs: Vec<(Quat, Quat, f32)> = (0..BATCH).map(|i| (p[i], q[i], ts[i])).collect();
    let gpairs: Vec<(glam::Quat, glam::Quat, f32)> =
        (0..BATCH).map(|i| (gp[i], gq[i], ts[i])).collect();
    let v = vectors(3);
    let qv: Vec<(Quat, Vec3)> = p.iter().copied().zip(v.iter().copied()).collect();
    let gqv: Vec<(glam::Quat, glam::Vec3)> =
        qv.iter().map(|&(q, v)| (q.into(), v.into())).collect();
    let matrices: Vec<Mat3> = p.iter().map(|q| q.to_rotation_matrix()).collect();
    let gmatrices: Vec<glam::Mat3> = matrices.iter().map(|&m| m.into()).collect();

    compare(
        c,
        "mul",
        (&pairs, |&(a, b, _)| a * b),
        (&gpairs, |&(a, b, _)| a * b),
    );
    compare(
        c,
        "rotate_vector",
        (&qv, |&(q, v)| q.rotate_vector(v)),
        (&gqv, |&(q, v)| q * v),
    );
    let (mapped_q, mapped_v) = (unit_quats_n(4, MAPPED), unit_quats_n(5, MAPPED));
    let mapped: Vec<(Quat, Vec3)> = mapped_q
        .iter()
        .zip(&mapped_v)
        .map(|(&q, v)| (q, v.vector() * 10.0))
        .collect();
    let gmapped: Vec<(glam::Quat, glam::Vec3)> =
        mapped.iter().map(|&(q, v)| (q.into(), v.into())).collect();
    compare_mapped(
        c,
        "rotate_vector_mapped",
        (&mapped, |&(q, v)| q.rotate_vector(v)),
        (&gmapped, |&(q, v)| q * v),
    );
    let gmapped_q = to_glam(&mapped_q);
    compare_mapped(
        c,
        "mul_mapped",
        (&mapped_q, |&q| q * q),
        (&gmapped_q, |&q| q * q),
    );
    compare(
        c,
        "nlerp",
        (&pairs, |&(a, b, t)| a.nlerp(b, t)),
        (&gpairs, |&(a, b, t)| a.lerp(b, t)),
    );
    compare(
        c,
        "slerp",
        (&pairs, |&(a, b, t)| a.slerp(b, t)),
        (&gpairs, |&(a, b, t)| a.slerp(b, t)),
    );
    compare(
        c,
        "fast_slerp_vs_glam_slerp",
        (&pairs, |&(a, b, t)| a.fast_slerp(b, t)),
        (&gpairs, |&(a, b, t)| a.slerp(b, t)),
    );
    compare(
        c,
        "to_rotation_matrix",
        (&p, |q: &Quat| q.to_rotation_matrix()),
        (&gp, |q: &glam::Quat| glam::Mat3::from_quat(*q)),
    );
    compare(
        c,
        "from_rotation_matrix",
        (&matrices, Quat::from_rotation_matrix),
        (&gmatrices, |m: &glam::Mat3| glam::Quat::from_mat3(m)),
    );
    compare(
        c,
        "normalize",
        (&p, |q: &Quat| (*q * 1.01).normalize()),
        (&gp, |q: &glam::Quat| (*q * 1.01).normalize()),
    );
}

criterion_group!(quat, benches);
criterion_main!(quat);
