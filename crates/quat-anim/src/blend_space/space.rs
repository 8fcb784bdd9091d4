//! A blend space of either kind: what a driver (the plugin's `BlendSpace` asset, a state
//! machine's blend-space state) holds when it does not care which.

use super::error::BlendSpaceError;
use super::one_d::BlendSpace1D;
use super::two_d::BlendSpace2D;

/// Where a blend space puts its clips: on a line (one parameter) or a plane (two).
#[derive(Clone, Debug, PartialEq)]
pub enum Space {
    /// One parameter: the two neighbours of its value share the weight.
    OneD(BlendSpace1D),
    /// Two parameters, triangulated: a triangle's corners share the weight.
    TwoD(BlendSpace2D),
}

impl Space {
    /// How many parameters it reads: 1 or 2.
    #[must_use]
    pub fn dimensions(&self) -> usize {
        match self {
            Self::OneD(_) => 1,
            Self::TwoD(_) => 2,
        }
    }

    /// The number of points.
    #[must_use]
    pub fn len(&self) -> usize {
        match self {
            Self::OneD(s) => s.len(),
            Self::TwoD(s) => s.len(),
        }
    }

    /// Whether it has no points (never, for a space that was made).
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Writes each point's weight for `parameters` into `weights` (a line reads
    /// `parameters[0]`): [`BlendSpace1D::weights`] or [`BlendSpace2D::weights`].
    ///
    /// # Errors
    /// [`BlendSpaceError::Length`] when `weights` has not one entry per point.
    pub fn weights(
        &self,
        parameters: [f32; 2],
        weights: &mut [f32],
    ) -> Result<(), BlendSpaceError> {
        match self {
            Self::OneD(line) => line.weights(parameters[0], weights),
            Self::TwoD(plane) => plane.weights(parameters, weights),
        }
    }
}
