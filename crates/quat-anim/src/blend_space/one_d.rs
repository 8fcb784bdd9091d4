//! A 1D blend space: clips on a line.

use super::error::{BlendSpaceError, check_len};

/// Clips on a line: for a value x, the two points around it share the weight linearly,
/// (b − x)/(b − a) and (x − a)/(b − a); below the first point or above the last, that point
/// has it all. Points keep the order they were given in (the order of the clips).
#[derive(Clone, Debug, PartialEq)]
pub struct BlendSpace1D {
    positions: Vec<f32>,
    /// Indices of `positions` in increasing order.
    order: Vec<usize>,
}

impl BlendSpace1D {
    /// A blend space with a clip at each of `positions` (any order, each finite, no two
    /// equal).
    ///
    /// # Errors
    /// [`BlendSpaceError::Empty`], [`BlendSpaceError::NotFinite`] or
    /// [`BlendSpaceError::Duplicate`], naming the point.
    pub fn new(positions: Vec<f32>) -> Result<Self, BlendSpaceError> {
        if positions.is_empty() {
            return Err(BlendSpaceError::Empty);
        }
        if let Some(index) = positions.iter().position(|p| !p.is_finite()) {
            return Err(BlendSpaceError::NotFinite {
                index,
                value: [positions[index], 0.0],
            });
        }
        let mut order: Vec<usize> = (0..positions.len()).collect();
        order.sort_by(|&a, &b| positions[a].total_cmp(&positions[b]));
        for pair in order.windows(2) {
            if positions[pair[0]] == positions[pair[1]] {
                let (first, second) = (pair[0].min(pair[1]), pair[0].max(pair[1]));
                return Err(BlendSpaceError::Duplicate {
                    first,
                    second,
                    value: [positions[first], 0.0],
                });
            }
        }
        Ok(Self { positions, order })
    }

    /// The points, in the order given.
    #[must_use]
    pub fn positions(&self) -> &[f32] {
        &self.positions
    }

    /// The number of points.
    #[must_use]
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    /// Whether there are no points (never: [`new`](Self::new) refuses that).
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    /// Writes each point's weight at `x` into `weights` (one per point, in the order given):
    /// at most two are non-zero, and they sum to 1. A NaN `x` reads as the first point in
    /// increasing order.
    ///
    /// # Errors
    /// [`BlendSpaceError::Length`] when `weights` does not have one entry per point.
    pub fn weights(&self, x: f32, weights: &mut [f32]) -> Result<(), BlendSpaceError> {
        check_len("weights", self.len(), weights.len())?;
        weights.fill(0.0);
        let at = |i: usize| self.positions[self.order[i]];
        let last = self.order.len() - 1;
        if x.is_nan() || x <= at(0) {
            weights[self.order[0]] = 1.0;
            return Ok(());
        }
        if x >= at(last) {
            weights[self.order[last]] = 1.0;
            return Ok(());
        }
        // The segment [a, b) holding x: the first point above x, and the one before it.
        let upper = self.order.partition_point(|&i| self.positions[i] <= x);
        let (a, b) = (at(upper - 1), at(upper));
        let t = (x - a) / (b - a);
        weights[self.order[upper - 1]] = 1.0 - t;
        weights[self.order[upper]] = t;
        Ok(())
    }
}
