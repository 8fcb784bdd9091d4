//! The blending job: weighted, masked layers into one pose, with additive layers on top.

use super::Kernel;
use super::error::{PoseError, require, require_below};
use super::local_pose::LocalPose;
use crate::math::lanes::{
    Block, F32x4, Mask4, Quat4, Vec4x3, blocks_of, dot4, hamilton4, slerp4, with_block,
};
use crate::math::{Quat, Vec3};

/// One layer of a [`blend`]: a pose, its weight and an optional mask of per-joint weights
/// (the joint's weight is `weight` × `joint_weights[j]`). Weights that are negative or NaN
/// count as 0.
#[derive(Clone, Copy, Debug)]
pub struct BlendLayer<'a> {
    /// The layer's pose: for an override layer, local transforms; for an additive layer,
    /// offsets from a reference (see [`make_additive`](super::make_additive)).
    pub pose: &'a LocalPose,
    /// The layer's weight.
    pub weight: f32,
    /// Per-joint weights (a mask), or `None` for 1 at every joint.
    pub joint_weights: Option<&'a [f32]>,
}

impl<'a> BlendLayer<'a> {
    /// A layer over every joint with weight `weight`.
    #[inline]
    #[must_use]
    pub fn new(pose: &'a LocalPose, weight: f32) -> Self {
        Self {
            pose,
            weight,
            joint_weights: None,
        }
    }

    /// The same layer, masked by per-joint weights.
    #[inline]
    #[must_use]
    pub fn masked(self, joint_weights: &'a [f32]) -> Self {
        Self {
            joint_weights: Some(joint_weights),
            ..self
        }
    }

    /// The layer's weight at `joint`: never negative, never NaN.
    #[inline(always)]
    fn weight_at(&self, joint: usize) -> f32 {
        let w = self.weight * self.joint_weights.map_or(1.0, |mask| mask[joint]);
        if w > 0.0 { w } else { 0.0 }
    }

    /// [`weight_at`](Self::weight_at) at four joints.
    #[inline(always)]
    fn weights_at(&self, at: impl Block) -> F32x4 {
        let w = F32x4::splat(self.weight);
        // Without a mask the weight alone (`weight_at`'s × 1 changes no value it keeps).
        let w = match self.joint_weights {
            Some(mask) => w * at.floats(mask),
            None => w,
        };
        w.positive_or_zero()
    }

    /// Checks that the layer covers `joints` joints.
    fn require(
        &self,
        job: &'static str,
        what: &'static str,
        joints: usize,
    ) -> Result<(), PoseError> {
        require(job, what, joints, self.pose.len())?;
        match self.joint_weights {
            Some(mask) => require(job, "a layer's joint weights", joints, mask.len()),
            None => Ok(()),
        }
    }
}

/// The size contract [`blend`] and [`blend_onto`] share: the rest pose and every layer (and
/// its mask) cover `joints` joints.
fn require_inputs(
    job: &'static str,
    joints: usize,
    rest: &LocalPose,
    (layers, additive): (&[BlendLayer<'_>], &[BlendLayer<'_>]),
) -> Result<(), PoseError> {
    require(job, "the rest pose", joints, rest.len())?;
    for layer in layers {
        layer.require(job, "a layer's pose", joints)?;
    }
    for layer in additive {
        layer.require(job, "an additive layer's pose", joints)?;
    }
    Ok(())
}

/// Blends `layers` into `output`, then applies `additive` on top.
///
/// At each joint j, with wₗ the layer's weight there and W = Σ wₗ, the override layers give
///
/// - rotation: normalise(Σ wₗ qₗ), each qₗ first put in the hemisphere of the sum so far
///   (q and −q are the same rotation; summing opposite signs would cancel them);
/// - translation and scale: Σ wₗ vₗ / Σ wₗ;
///
/// and when W is below `threshold`, the rest pose joins the sum with weight `threshold` − W,
/// so a joint no layer covers is at rest, and a joint whose layers fade out slides to rest
/// continuously instead of popping (ozz-animation's rule). With `threshold` 0 a joint every
/// layer leaves at weight 0 is at rest.
///
/// Each additive layer then multiplies in its offset at its weight w:
/// q ← q · offset^w (the offset folded to w ≥ 0 first, the shorter way round),
/// t ← t + w · offset, s ← s ⊙ (1 + w (offset − 1)).
///
/// Contract: `rest` and every layer's pose (and mask) hold at least `output.len()` joints; the
/// job blends `output.len()` joints. No allocation.
///
/// # Errors
/// [`PoseError::TooShort`] naming the input that is too small; nothing is written.
pub fn blend(
    layers: &[BlendLayer<'_>],
    additive: &[BlendLayer<'_>],
    rest: &LocalPose,
    threshold: f32,
    output: &mut LocalPose,
) -> Result<(), PoseError> {
    blend_by(Kernel::Lanes, layers, additive, rest, threshold, output)
}

/// [`blend`] by the chosen kernel: four joints at a time, or joint by joint (the reference).
pub(crate) fn blend_by(
    kernel: Kernel,
    layers: &[BlendLayer<'_>],
    additive: &[BlendLayer<'_>],
    rest: &LocalPose,
    threshold: f32,
    output: &mut LocalPose,
) -> Result<(), PoseError> {
    let joints = output.len();
    require_inputs("blend", joints, rest, (layers, additive))?;
    let inputs = (layers, additive, rest, threshold);
    blend_at(kernel, 0..joints, None, inputs, output);
    Ok(())
}

/// [`blend`] at the listed `joints` only, with `output`'s own pose there as the first override
/// layer, at weight `under[j]` at joint j: a skeleton's base sampled straight into the
/// output, and only the joints its other layers cover blended. At each listed joint the
/// result is exactly [`blend`]'s with that pose first among `layers`; the other joints are
/// left as they are.
///
/// Contract: as [`blend`]'s, with `under` holding at least `output.len()` weights and every
/// listed joint below `output.len()` and listed once (four listed joints are read together,
/// so a joint listed twice does not see its first result). No allocation.
///
/// # Errors
/// [`PoseError::TooShort`] naming the input that is too small (for a listed joint past the
/// output, the output); nothing is written.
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
    blend_onto_by(Kernel::Lanes, under, inputs, joints, output)
}

/// [`blend_onto`] by the chosen kernel: four listed joints at a time, or one by one.
pub(crate) fn blend_onto_by(
    kernel: Kernel,
    under: &[f32],
    (layers, additive, rest, threshold): (&[BlendLayer<'_>], &[BlendLayer<'_>], &LocalPose, f32),
    joints: &[u32],
    output: &mut LocalPose,
) -> Result<(), PoseError> {
    const JOB: &str = "blend onto";
    let n = output.len();
    require_inputs(JOB, n, rest, (layers, additive))?;
    require(JOB, "the weights under", n, under.len())?;
    let listed = joints.iter().copied();
    require_below(JOB, "the output pose (for the joints listed)", listed, n)?;
    let listed = joints.iter().map(|&j| j as usize);
    blend_at(
        kernel,
        listed,
        Some(under),
        (layers, additive, rest, threshold),
        output,
    );
    Ok(())
}

/// The blend at `joints` (each below `output.len()`, each once), by the chosen kernel, with
/// `output`'s own joints first at the weights `under` where given: what [`blend`] (every
/// joint, nothing under) and [`blend_onto`] share once their inputs are checked. Inlined into
/// each, as each was written before it served both.
#[inline(always)]
fn blend_at(
    kernel: Kernel,
    joints: impl Iterator<Item = usize>,
    under: Option<&[f32]>,
    (layers, additive, rest, threshold): (&[BlendLayer<'_>], &[BlendLayer<'_>], &LocalPose, f32),
    output: &mut LocalPose,
) {
    let threshold = if threshold > 0.0 { threshold } else { 0.0 };
    let (rotations, translations, scales) = output.columns_mut();
    match kernel {
        Kernel::Lanes => {
            for block in blocks_of(joints) {
                let columns = (&mut *rotations, &mut *translations, &mut *scales);
                let inputs = ((layers, additive), rest, threshold);
                with_block!(block, b => blend_block(b, under, inputs, columns));
            }
        }
        Kernel::Scalar => {
            for j in joints {
                let columns = (&mut *rotations, &mut *translations, &mut *scales);
                let under = under.map(|under| under[j]);
                blend_joint(j, under, (layers, additive), rest, threshold, columns);
            }
        }
    }
}

/// Four joints of [`blend`] (or [`blend_onto`], with `under`) at once, in structure-of-arrays
/// form, as ozz-animation's blending job: each step of [`blend_joint`] one four-lane operation,
/// in its order, its branches turned into selects, so the same bits on x86-64. A layer with
/// no weight at any of the four joints is not read at all.
#[inline(always)]
fn blend_block<B: Block>(
    at: B,
    under: Option<&[f32]>,
    ((layers, additive), rest, threshold): (
        (&[BlendLayer<'_>], &[BlendLayer<'_>]),
        &LocalPose,
        f32,
    ),
    (rotations, translations, scales): (&mut [Quat], &mut [Vec3], &mut [Vec3]),
) {
    let zero = F32x4::splat(0.0);
    let gather = |pose: &LocalPose| {
        (
            at.quats(pose.rotations()),
            at.vecs(pose.translations()),
            at.vecs(pose.scales()),
        )
    };
    let mut sum = WeightedSum4::default();
    if let Some(under) = under {
        let own = (at.quats(rotations), at.vecs(translations), at.vecs(scales));
        sum.add(own, at.floats(under));
    }
    for layer in layers {
        let w = layer.weights_at(at);
        if w.gt(zero).any() {
            sum.add(gather(layer.pose), w);
        }
    }
    let short = sum.total.lt(F32x4::splat(threshold));
    if short.any() {
        let w = short.select(F32x4::splat(threshold) - sum.total, zero);
        sum.add(gather(rest), w);
    }
    let norm_squared = dot4(sum.rotation, sum.rotation);
    let normal = norm_squared.within(F32x4::splat(f32::MIN_POSITIVE), F32x4::splat(f32::MAX));
    let weighed = normal.and(sum.total.gt(zero));
    let inverse = F32x4::splat(1.0) / norm_squared.sqrt();
    let mut rotation: Quat4 = sum.rotation.map(|c| c * inverse);
    let mut translation: Vec4x3 = sum.translation.map(|c| c / sum.total);
    let mut scale: Vec4x3 = sum.scale.map(|c| c / sum.total);
    if !weighed.all() {
        // No weight at all (threshold 0, every layer at 0): the rest pose.
        let (r, t, s) = gather(rest);
        rotation = select_each(weighed, rotation, r);
        translation = select_each(weighed, translation, t);
        scale = select_each(weighed, scale, s);
    }
    for layer in additive {
        let w = layer.weights_at(at);
        let adds = w.gt(zero);
        if !adds.any() {
            continue;
        }
        let (offset, moved, scaled) = gather(layer.pose);
        let folds = offset[0].lt(zero);
        let offset = offset.map(|c| c.negate_where(folds));
        let one = F32x4::splat(1.0);
        // offset^w as `blend_joint` takes it: itself at 1, by slerp from the identity below,
        // by powf above (rare: out of line).
        let identity = [one, zero, zero, zero];
        let partial = slerp4(identity, offset, w);
        let mut turned = select_each(w.ne(one), partial, offset);
        let beyond = w.gt(one);
        if beyond.any() {
            turned = powers_beyond_one(offset, w, beyond, turned);
        }
        let product = hamilton4(rotation, turned);
        let inverse = one / dot4(product, product).sqrt();
        let turned = product.map(|c| c * inverse);
        let shifted = core::array::from_fn(|k| translation[k] + moved[k] * w);
        let grown = core::array::from_fn(|k| scale[k] * (one + (scaled[k] - one) * w));
        if adds.all() {
            (rotation, translation, scale) = (turned, shifted, grown);
        } else {
            rotation = select_each(adds, turned, rotation);
            translation = select_each(adds, shifted, translation);
            scale = select_each(adds, grown, scale);
        }
    }
    at.put_quats(rotation, rotations);
    at.put_vecs(translation, translations);
    at.put_vecs(scale, scales);
}

/// The lanes where `beyond` holds replaced by offset^w by powf, as [`blend_joint`] takes an
/// additive layer's offset past weight 1: out of line, so the common path keeps its registers.
#[cold]
#[inline(never)]
fn powers_beyond_one(offset: Quat4, w: F32x4, beyond: Mask4, turned: Quat4) -> Quat4 {
    let (offset, w) = (offset.map(F32x4::to_array), w.to_array());
    let mut columns = turned.map(F32x4::to_array);
    for (lane, beyond) in beyond.lanes().into_iter().enumerate() {
        if beyond {
            let q = Quat::new(
                offset[0][lane],
                offset[1][lane],
                offset[2][lane],
                offset[3][lane],
            );
            for (column, c) in columns.iter_mut().zip(q.powf(w[lane]).to_array()) {
                column[lane] = c;
            }
        }
    }
    columns.map(F32x4::from_array)
}

/// Each column `if mask { yes } else { no }`, lane by lane.
#[inline(always)]
fn select_each<const N: usize>(mask: Mask4, yes: [F32x4; N], no: [F32x4; N]) -> [F32x4; N] {
    core::array::from_fn(|c| mask.select(yes[c], no[c]))
}

/// [`WeightedSum`] for four joints, as columns.
#[derive(Clone, Copy)]
struct WeightedSum4 {
    rotation: Quat4,
    translation: Vec4x3,
    scale: Vec4x3,
    total: F32x4,
}

impl Default for WeightedSum4 {
    fn default() -> Self {
        let zero = F32x4::splat(0.0);
        Self {
            rotation: [zero; 4],
            translation: [zero; 3],
            scale: [zero; 3],
            total: zero,
        }
    }
}

impl WeightedSum4 {
    /// [`WeightedSum::add_parts`] lane by lane: a lane whose weight is 0 or less is left as
    /// it was (a NaN weight adds, as there).
    #[inline(always)]
    fn add(&mut self, (rotation, translation, scale): (Quat4, Vec4x3, Vec4x3), w: F32x4) {
        let zero = F32x4::splat(0.0);
        let signed = dot4(self.rotation, rotation).ge(zero).select(w, -w);
        let summed = Self {
            rotation: core::array::from_fn(|c| self.rotation[c] + signed * rotation[c]),
            translation: core::array::from_fn(|k| self.translation[k] + translation[k] * w),
            scale: core::array::from_fn(|k| self.scale[k] + scale[k] * w),
            total: self.total + w,
        };
        let skips = zero.ge(w);
        // Most layers weigh all four joints: then nothing is left out.
        *self = if skips.any() {
            Self {
                rotation: select_each(skips, self.rotation, summed.rotation),
                translation: select_each(skips, self.translation, summed.translation),
                scale: select_each(skips, self.scale, summed.scale),
                total: skips.select(self.total, summed.total),
            }
        } else {
            summed
        };
    }
}

/// One joint of [`blend`] (the reference form of [`blend_block`]): the override layers'
/// normalised sum (after `under`, the output's own joint at that weight, where given), the
/// rest where they leave too little, then the additive layers.
#[inline(always)]
fn blend_joint(
    j: usize,
    under: Option<f32>,
    (layers, additive): (&[BlendLayer<'_>], &[BlendLayer<'_>]),
    rest: &LocalPose,
    threshold: f32,
    (rotations, translations, scales): (&mut [Quat], &mut [Vec3], &mut [Vec3]),
) {
    let mut sum = WeightedSum::default();
    if let Some(w) = under {
        sum.add_parts((rotations[j], translations[j], scales[j]), w);
    }
    for layer in layers {
        sum.add(layer.pose, j, layer.weight_at(j));
    }
    if sum.total < threshold {
        sum.add(rest, j, threshold - sum.total);
    }
    let normalised = Quat::from_array(sum.rotation).try_normalize();
    match normalised.filter(|_| sum.total > 0.0) {
        Some(q) => {
            rotations[j] = q;
            translations[j] = sum.translation / sum.total;
            scales[j] = sum.scale / sum.total;
        }
        // No weight at all (threshold 0, every layer at 0): the rest pose.
        None => {
            rotations[j] = rest.rotations()[j];
            translations[j] = rest.translations()[j];
            scales[j] = rest.scales()[j];
        }
    }
    for layer in additive {
        let w = layer.weight_at(j);
        if w > 0.0 {
            let offset = layer.pose.rotations()[j];
            let offset = if offset.w < 0.0 { -offset } else { offset };
            // offset^w: for w below 1 by slerp from the identity (the same rotation, by
            // slerp's polynomials instead of powf's logarithm and exponential, a fifth of the
            // cost); past 1, beyond slerp's range, by powf.
            let turned = if w == 1.0 {
                offset
            } else if w < 1.0 {
                Quat::IDENTITY.slerp(offset, w)
            } else {
                offset.powf(w)
            };
            rotations[j] = (rotations[j] * turned).normalize();
            translations[j] += layer.pose.translations()[j] * w;
            let s = layer.pose.scales()[j];
            scales[j] = mul_elements(scales[j], Vec3::ONE + (s - Vec3::ONE) * w);
        }
    }
}

/// One joint's weighted sums over the layers so far.
#[derive(Default)]
struct WeightedSum {
    rotation: [f32; 4],
    translation: Vec3,
    scale: Vec3,
    total: f32,
}

impl WeightedSum {
    /// Adds joint `j` of `pose` at weight `w` (nothing for w = 0), its rotation first put in
    /// the hemisphere of the sum so far.
    #[inline(always)]
    fn add(&mut self, pose: &LocalPose, j: usize, w: f32) {
        if w <= 0.0 {
            return;
        }
        let joint = (
            pose.rotations()[j],
            pose.translations()[j],
            pose.scales()[j],
        );
        self.add_parts(joint, w);
    }

    /// Adds a joint's rotation, translation and scale at weight `w` (nothing for w = 0),
    /// the rotation first put in the hemisphere of the sum so far.
    #[inline(always)]
    fn add_parts(&mut self, (rotation, translation, scale): (Quat, Vec3, Vec3), w: f32) {
        if w <= 0.0 {
            return;
        }
        let q = rotation.to_array();
        let dot: f32 = self.rotation.iter().zip(&q).map(|(a, b)| a * b).sum();
        let w_signed = if dot >= 0.0 { w } else { -w };
        for (sum, c) in self.rotation.iter_mut().zip(q) {
            *sum += w_signed * c;
        }
        self.translation += translation * w;
        self.scale += scale * w;
        self.total += w;
    }
}

/// The component-wise product.
#[inline(always)]
fn mul_elements(a: Vec3, b: Vec3) -> Vec3 {
    Vec3::new(a.x * b.x, a.y * b.y, a.z * b.z)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pose::local_pose::JointTransform;

    fn joint(degrees: f32, axis: Vec3, translation: Vec3, scale: f32) -> JointTransform {
        JointTransform {
            rotation: Quat::from_axis_angle(axis, degrees.to_radians()),
            translation,
            scale: Vec3::splat(scale),
        }
    }

    #[test]
    fn two_layers_by_hand() {
        // 0° and 90° about z, weights 1 and 3: normalise(q₀ + 3q₁). With q₁ = (c, 0, 0, c),
        // c = cos 45°: (1 + 3c, 0, 0, 3c), whose angle is 2·atan(3c / (1 + 3c)).
        let a = LocalPose::from_joints([joint(0.0, Vec3::Z, Vec3::ZERO, 1.0)]);
        let b = LocalPose::from_joints([joint(90.0, Vec3::Z, Vec3::new(4.0, 0.0, 0.0), 3.0)]);
        let rest = LocalPose::identity(1);
        let mut out = LocalPose::identity(1);
        blend(
            &[BlendLayer::new(&a, 1.0), BlendLayer::new(&b, 3.0)],
            &[],
            &rest,
            0.1,
            &mut out,
        )
        .unwrap();
        let c = core::f32::consts::FRAC_1_SQRT_2;
        let angle = 2.0 * (3.0 * c / (1.0 + 3.0 * c)).atan();
        assert!(out.rotations()[0].angle_between(Quat::from_axis_angle(Vec3::Z, angle)) < 1e-6);
        assert!(out.translations()[0].max_abs_diff(Vec3::new(3.0, 0.0, 0.0)) < 1e-6);
        assert!(out.scales()[0].max_abs_diff(Vec3::splat(2.5)) < 1e-6);
    }

    #[test]
    fn opposite_signs_of_one_rotation_do_not_cancel() {
        let q = Quat::from_axis_angle(Vec3::Y, 1.0);
        let mut a = LocalPose::identity(1);
        let mut b = LocalPose::identity(1);
        a.rotations_mut()[0] = q;
        b.rotations_mut()[0] = -q;
        let mut out = LocalPose::identity(1);
        let layers = [BlendLayer::new(&a, 1.0), BlendLayer::new(&b, 1.0)];
        blend(&layers, &[], &LocalPose::identity(1), 0.0, &mut out).unwrap();
        assert!(out.rotations()[0].angle_between(q) < 1e-6);
    }

    #[test]
    fn masks_uncovered_joints_and_the_threshold_fall_back_to_rest() {
        let moved = joint(40.0, Vec3::X, Vec3::new(0.0, 1.0, 0.0), 2.0);
        let rest_joint = joint(-10.0, Vec3::Y, Vec3::new(0.0, -0.5, 0.0), 1.0);
        let pose = LocalPose::from_joints([moved; 3]);
        let rest = LocalPose::from_joints([rest_joint; 3]);
        let mask = [1.0, 0.0, 0.05];
        let mut out = LocalPose::identity(3);
        blend(
            &[BlendLayer::new(&pose, 1.0).masked(&mask)],
            &[],
            &rest,
            0.1,
            &mut out,
        )
        .unwrap();
        // Joint 0: the layer alone; joint 1: masked out, the rest; joint 2: weight 0.05 below
        // the threshold 0.1, so the rest joins with 0.05: half and half.
        assert_eq!(out.joint(0).unwrap().translation, moved.translation);
        assert!(out.rotations()[0].angle_between(moved.rotation) < 1e-6);
        assert_eq!(out.joint(1), Some(rest_joint));
        let half = moved.rotation.nlerp(rest_joint.rotation, 0.5);
        assert!(out.rotations()[2].angle_between(half) < 1e-6);
        assert!(out.translations()[2].max_abs_diff(Vec3::new(0.0, 0.25, 0.0)) < 1e-6);
        // No layers and threshold 0: the rest everywhere. NaN and negative weights count as 0.
        let nan = [
            BlendLayer::new(&pose, f32::NAN),
            BlendLayer::new(&pose, -2.0),
        ];
        blend(&nan, &[], &rest, 0.0, &mut out).unwrap();
        assert_eq!(out, rest);
    }

    #[test]
    fn an_additive_layer_multiplies_its_offset_in_at_its_weight() {
        let base = LocalPose::from_joints([joint(30.0, Vec3::Z, Vec3::new(1.0, 0.0, 0.0), 2.0)]);
        // The offset: 60° about x, +2 in y, scale 3; at weight 0.5: 30° about x, +1, scale 2.
        let offset = LocalPose::from_joints([joint(60.0, Vec3::X, Vec3::new(0.0, 2.0, 0.0), 3.0)]);
        let rest = LocalPose::identity(1);
        let mut out = LocalPose::identity(1);
        let layers = [BlendLayer::new(&base, 1.0)];
        blend(
            &layers,
            &[BlendLayer::new(&offset, 0.5)],
            &rest,
            0.1,
            &mut out,
        )
        .unwrap();
        let expected = Quat::from_axis_angle(Vec3::Z, 30f32.to_radians())
            * Quat::from_axis_angle(Vec3::X, 30f32.to_radians());
        assert!(out.rotations()[0].angle_between(expected) < 1e-6);
        assert!(out.translations()[0].max_abs_diff(Vec3::new(1.0, 1.0, 0.0)) < 1e-6);
        assert!(out.scales()[0].max_abs_diff(Vec3::splat(4.0)) < 1e-6);
        // The offset's other sign is the same rotation and gives the same result.
        let mut negated = offset.clone();
        negated.rotations_mut()[0] = -negated.rotations()[0];
        let mut again = LocalPose::identity(1);
        blend(
            &layers,
            &[BlendLayer::new(&negated, 0.5)],
            &rest,
            0.1,
            &mut again,
        )
        .unwrap();
        assert!(again.rotations()[0].angle_between(expected) < 1e-6);
    }

    #[test]
    fn short_inputs_are_refused_and_nothing_is_written() {
        let short = LocalPose::identity(1);
        let full = LocalPose::from_joints([joint(20.0, Vec3::X, Vec3::ZERO, 1.0); 2]);
        let mut out = LocalPose::from_joints([joint(5.0, Vec3::Y, Vec3::ONE, 1.0); 2]);
        let before = out.clone();
        let rest = LocalPose::identity(2);
        for (layers, additive, rest) in [
            (vec![BlendLayer::new(&short, 1.0)], vec![], &rest),
            (
                vec![BlendLayer::new(&full, 1.0)],
                vec![BlendLayer::new(&short, 1.0)],
                &rest,
            ),
            (
                vec![BlendLayer::new(&full, 1.0).masked(&[1.0])],
                vec![],
                &rest,
            ),
            (vec![BlendLayer::new(&full, 1.0)], vec![], &short),
        ] {
            assert!(blend(&layers, &additive, rest, 0.1, &mut out).is_err());
            assert_eq!(out, before);
        }
    }
}
