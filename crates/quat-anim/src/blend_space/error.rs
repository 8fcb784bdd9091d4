//! What is wrong with a blend space's points or a caller's slices.

use thiserror::Error;

/// What is wrong with a blend space's points.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum BlendSpaceError {
    /// A blend space needs at least one point.
    #[error("a blend space needs at least one point")]
    Empty,
    /// A point's coordinate is NaN or infinite.
    #[error("point {index} is not finite: {value:?}")]
    NotFinite {
        /// The point's index, in the order given.
        index: usize,
        /// Its coordinates.
        value: [f32; 2],
    },
    /// Two points sit at the same place, so their weights would be undefined.
    #[error("points {first} and {second} are at the same place {value:?}")]
    Duplicate {
        /// The earlier point.
        first: usize,
        /// The later one.
        second: usize,
        /// Where both are.
        value: [f32; 2],
    },
    /// A slice of weights (or of results) whose length is not the number of points.
    #[error("{what}: expected {expected} entries, got {got}")]
    Length {
        /// Which slice.
        what: &'static str,
        /// The number of points.
        expected: usize,
        /// The slice's length.
        got: usize,
    },
}

/// A slice's length against the points': what both blend spaces check before filling it.
pub(super) fn check_len(
    what: &'static str,
    expected: usize,
    got: usize,
) -> Result<(), BlendSpaceError> {
    if expected == got {
        Ok(())
    } else {
        Err(BlendSpaceError::Length {
            what,
            expected,
            got,
        })
    }
}
