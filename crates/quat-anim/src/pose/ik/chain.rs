//! What the chain jobs share: their report, and the checks and clamps of their inputs.

/// Lengths below this (in the skeleton's units) count as zero: a bone that short, or a target
/// that close to the chain's root, has no direction of its own.
pub(super) const TINY: f32 = 1e-6;

/// What [`two_bone_ik`](super::two_bone_ik) (or [`aim_ik`](super::aim_ik)) found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct IkReport {
    /// Whether the target was within the chain's reach (|a − b| ≤ d ≤ a + b for bone
    /// lengths a, b and target distance d); an unreachable target leaves the chain as
    /// close as it gets (straight, or folded, pointing at it).
    pub reachable: bool,
    /// Whether the pose was changed: false for zero-length bones, a non-finite target or
    /// pole, or a zero weight, which leave the pose as it was.
    pub solved: bool,
}

/// A weight clamped to [0, 1], a NaN weight being no weight.
pub(super) fn unit_weight(weight: f32) -> f32 {
    if weight.is_nan() {
        0.0
    } else {
        weight.clamp(0.0, 1.0)
    }
}

/// Whether `joint` descends from `ancestor` through `parents`.
pub(super) fn descends(parents: &[Option<usize>], joint: usize, ancestor: usize) -> bool {
    let mut at = joint;
    // Parents come before children (`local_to_model`'s contract), so the walk ends.
    while let Some(parent) = parents.get(at).copied().flatten() {
        if parent == ancestor {
            return true;
        }
        if parent >= at {
            return false;
        }
        at = parent;
    }
    false
}
