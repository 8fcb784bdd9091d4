//! Blend spaces: clips placed at parameter values, and for any value of the parameters, the
//! weight of each clip; and phase sync, so clips of different lengths blended together keep
//! their feet in step.
//!
//! A 1D blend space ([`BlendSpace1D`]) puts clips on a line (idle at 0 m/s, walk at 1.0,
//! run at 2.8) and weighs the two neighbours of a value linearly. A 2D blend space
//! ([`BlendSpace2D`], e.g. speed and direction for strafing) triangulates its points
//! (Delaunay, on axes scaled to their ranges) and weighs the three corners of the triangle
//! holding a value by their barycentric coordinates; a value outside the points' hull takes
//! the nearest point of the hull. Both fill a caller's slice: no allocation per call.
//!
//! Phase sync ([`SyncCycle`]) maps each clip's time to a phase in [0, 1) shared by the
//! clips: by sync markers (marker k of n at phase k/n, linearly between them), or where a
//! clip has none, by normalised time. The blend advances the one phase at the weighted mean
//! of the clips' phase rates ([`blended_phase_rate`]).

mod delaunay;
mod error;
mod one_d;
mod space;
mod sync;
mod two_d;

pub use error::BlendSpaceError;
pub use one_d::BlendSpace1D;
pub use space::Space;
pub use sync::{SyncCycle, SyncError, blended_phase_rate};
pub use two_d::BlendSpace2D;
