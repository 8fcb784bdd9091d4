//! The thesis's argument for quaternions, measured: compose the same small rotation a million
//! times as a 3x3 matrix and as a quaternion, in `f32`, and see how far each drifts from being
//! a rotation, with and without repair, and what the repair costs.
//!
//! `cargo run --release --example drift`

use quat_anim::{DQuat, DVec3, Mat3, Quat, Vec3};
use std::hint::black_box;
use std::time::Instant;

const STEPS: usize = 1_000_000;

/// The small rotation composed at each step: 0.001 rad about a skew axis.
fn step_rotation() -> Quat {
    Quat::from_axis_angle(Vec3::new(1.0, 2.0, 3.0), 1e-3)
}

/// The rotation all the composing should reach, computed once in f64: 1000 rad about the axis.
fn exact_result() -> DQuat {
    DQuat::from_axis_angle(DVec3::new(1.0, 2.0, 3.0), 1e-3 * STEPS as f64)
}

struct Drift {
    /// How far from a rotation: the matrix's max |R·Rᵀ − I|, or the quaternion's ||q| − 1|.
    non_rotation: f32,
    /// The angle between what was reached and the exact rotation, in radians.
    angle_error: f64,
}

fn matrix_drift(repair: bool) -> Drift {
    let r = step_rotation().to_rotation_matrix();
    let mut m = Mat3::IDENTITY;
    for _ in 0..STEPS {
        m *= r;
        if repair {
            m = m.orthonormalize();
        }
    }
    let reached = Quat::from_rotation_matrix(&m).as_dquat();
    Drift {
        non_rotation: m.orthogonality_error(),
        angle_error: reached.angle_between(exact_result()),
    }
}

fn quaternion_drift(repair: bool) -> Drift {
    let r = step_rotation();
    let mut q = Quat::IDENTITY;
    for _ in 0..STEPS {
        q *= r;
        if repair {
            q = q.normalize();
        }
    }
    let non_rotation = (q.norm() - 1.0).abs();
    let reached = q.normalize().as_dquat();
    Drift {
        non_rotation,
        angle_error: reached.angle_between(exact_result()),
    }
}

/// Median nanoseconds per call of `f` over `rounds` rounds of `calls` calls.
fn nanoseconds_per_call<R>(mut f: impl FnMut() -> R, calls: usize, rounds: usize) -> f64 {
    let mut samples: Vec<f64> = (0..rounds)
        .map(|_| {
            let start = Instant::now();
            for _ in 0..calls {
                black_box(f());
            }
            start.elapsed().as_secs_f64() * 1e9 / calls as f64
        })
        .collect();
    samples.sort_by(f64::total_cmp);
    samples[rounds / 2]
}

fn main() {
    println!("Composing 0.001 rad about (1, 2, 3) {STEPS} times in f32 (1000 rad in all).\n");
    println!(
        "{:<36}{:<26}angle error (rad)",
        "", "distance from a rotation"
    );
    let rows = [
        (
            "3x3 matrix, never repaired",
            matrix_drift(false),
            "max |R·Rᵀ − I|",
        ),
        (
            "3x3 matrix, Gram–Schmidt each step",
            matrix_drift(true),
            "max |R·Rᵀ − I|",
        ),
        (
            "quaternion, never repaired",
            quaternion_drift(false),
            "||q| − 1|",
        ),
        (
            "quaternion, normalised each step",
            quaternion_drift(true),
            "||q| − 1|",
        ),
    ];
    for (name, drift, measure) in &rows {
        let distance = format!("{:.3e} ({measure})", drift.non_rotation);
        println!("{name:<36}{distance:<26}{:.3e}", drift.angle_error);
    }

    // What each operation costs here, on a drifted input so nothing is trivially exact.
    let drifted_m = {
        let mut m = step_rotation().to_rotation_matrix();
        m.rows[0][0] *= 1.001;
        m.rows[1][2] += 1e-3;
        m
    };
    let drifted_q = step_rotation() * 1.001;
    let (r_m, r_q) = (step_rotation().to_rotation_matrix(), step_rotation());
    let calls = 1_000_000;
    let compose_m = nanoseconds_per_call(|| black_box(drifted_m) * black_box(r_m), calls, 9);
    let compose_q = nanoseconds_per_call(|| black_box(drifted_q) * black_box(r_q), calls, 9);
    let repair_m = nanoseconds_per_call(|| black_box(drifted_m).orthonormalize(), calls, 9);
    let repair_q = nanoseconds_per_call(|| black_box(drifted_q).normalize(), calls, 9);
    println!("\nCost per operation on this machine (median of 9 rounds of {calls} calls):");
    println!(
        "  compose: matrix {compose_m:.2} ns, quaternion {compose_q:.2} ns ({:.1}x)",
        compose_m / compose_q
    );
    println!(
        "  repair:  matrix {repair_m:.2} ns, quaternion {repair_q:.2} ns ({:.1}x)",
        repair_m / repair_q
    );
    println!("  storage: matrix 9 floats, quaternion 4 floats");
}
