//! The jobs' joint-by-joint forms: the reference their four-lane kernels are tested against
//! (bit for bit on x86-64, where the kernels keep the reference's operations in its order),
//! and the plainest statement of each formula. Same contracts, same errors, same results;
//! only slower. The four-lane kernels already run lane by lane on targets without SSE, so
//! these are not needed as a fallback: use them to check, to read, or to measure against.

use super::{Affine3, BlendLayer, Kernel, LocalPose, PoseError};

/// [`blend`](super::blend), one joint at a time.
///
/// # Errors
/// As [`blend`](super::blend)'s.
pub fn blend(
    layers: &[BlendLayer<'_>],
    additive: &[BlendLayer<'_>],
    rest: &LocalPose,
    threshold: f32,
    output: &mut LocalPose,
) -> Result<(), PoseError> {
    super::blend::blend_by(Kernel::Scalar, layers, additive, rest, threshold, output)
}

/// [`blend_onto`](super::blend_onto), one listed joint at a time.
///
/// # Errors
/// As [`blend_onto`](super::blend_onto)'s.
pub fn blend_onto(
    under: &[f32],
    layers: &[BlendLayer<'_>],
    additive: &[BlendLayer<'_>],
    rest: &LocalPose,
    threshold: f32,
    joints: &[u32],
    output: &mut LocalPose,
) -> Result<(), PoseError> {
    let inputs = (layers, additive, rest, threshold);
    super::blend::blend_onto_by(Kernel::Scalar, under, inputs, joints, output)
}

/// [`local_to_model`](super::local_to_model), one joint at a time.
///
/// # Errors
/// As [`local_to_model`](super::local_to_model)'s.
pub fn local_to_model(
    pose: &LocalPose,
    parents: &[Option<usize>],
    root: &Affine3,
    output: &mut [Affine3],
) -> Result<(), PoseError> {
    super::local_to_model::local_to_model_by(Kernel::Scalar, pose, parents, root, output)
}
