//! What rotation and translation tracks share: glTF's cubic-spline layout and Hermite basis.

use core::ops::{Add, Mul};

/// Splits glTF's `CUBICSPLINE` output layout `[in₀, v₀, out₀, in₁, v₁, out₁, …]` into the
/// values and the `[in, out]` tangent pairs. `values.len()` must be a multiple of 3.
pub(crate) fn split_cubic_layout<V: Copy>(values: &[V]) -> (Vec<V>, Vec<[V; 2]>) {
    values
        .chunks_exact(3)
        .map(|key| (key[1], [key[0], key[2]]))
        .unzip()
}

/// Joins values and `[in, out]` tangents back into glTF's `CUBICSPLINE` layout.
pub(crate) fn join_cubic_layout<V: Copy>(values: &[V], tangents: &[[V; 2]]) -> Vec<V> {
    values
        .iter()
        .zip(tangents)
        .flat_map(|(&v, &[tin, tout])| [tin, v, tout])
        .collect()
}

/// The cubic Hermite segment of glTF's `CUBICSPLINE`, with tangents per second and `span` the
/// segment's duration:
///
/// p(u) = (2u³ − 3u² + 1)v₀ + (u³ − 2u² + u)·span·b₀ + (−2u³ + 3u²)v₁ + (u³ − u²)·span·a₁,
///
/// where b₀ is key 0's out-tangent and a₁ key 1's in-tangent.
#[inline]
pub(crate) fn hermite<V>(v0: V, out0: V, v1: V, in1: V, u: f32, span: f32) -> V
where
    V: Copy + Add<Output = V> + Mul<f32, Output = V>,
{
    let u2 = u * u;
    let u3 = u2 * u;
    v0 * (2.0 * u3 - 3.0 * u2 + 1.0)
        + out0 * ((u3 - 2.0 * u2 + u) * span)
        + v1 * (-2.0 * u3 + 3.0 * u2)
        + in1 * ((u3 - u2) * span)
}

/// Finite-difference tangents (per second) for building a cubic spline from plain keys:
/// the Catmull–Rom-style centred difference at interior keys, one-sided at the ends. Used when
/// a track switches to `CubicSpline` without authored tangents.
pub(crate) fn finite_difference_tangents<V>(times: &[f32], values: &[V]) -> Vec<[V; 2]>
where
    V: Copy + Add<Output = V> + Mul<f32, Output = V>,
{
    let n = values.len();
    (0..n)
        .map(|i| {
            let (lo, hi) = (i.saturating_sub(1), (i + 1).min(n - 1));
            let slope = if hi == lo {
                values[i] * 0.0
            } else {
                (values[hi] + values[lo] * -1.0) * (1.0 / (times[hi] - times[lo]))
            };
            [slope, slope]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hermite_hits_ends_and_matches_a_cubic() {
        // p(x) = x³ on [1, 2]: p(1) = 1, p(2) = 8, p'(1) = 3, p'(2) = 12.
        let p = |u: f32| hermite(1.0f32, 3.0, 8.0, 12.0, u, 1.0);
        assert_eq!(p(0.0), 1.0);
        assert_eq!(p(1.0), 8.0);
        assert!((p(0.5) - 1.5f32.powi(3)).abs() < 1e-6);
        // On [0, 2] with span 2: p(x) = x², v = 0 → 4, tangents 0 and 4 per second.
        assert!((hermite(0.0f32, 0.0, 4.0, 4.0, 0.5, 2.0) - 1.0).abs() < 1e-6);
    }

    #[test]
    fn cubic_layout_round_trips() {
        let raw = [1, 2, 3, 4, 5, 6];
        let (values, tangents) = split_cubic_layout(&raw);
        assert_eq!(values, [2, 5]);
        assert_eq!(tangents, [[1, 3], [4, 6]]);
        assert_eq!(join_cubic_layout(&values, &tangents), raw);
    }
}
