//! Moving one pose across: each mapped joint's rotation away from rest, the hips scaled.

use super::pair::{Retarget, RetargetScratch};
use crate::math::Quat;
use crate::pose::{Affine3, LocalPose, PoseError, local_to_model, require};

impl Retarget {
    /// Transfers one source pose onto the target: every mapped joint's model rotation is
    /// Qₜ = Dₛ·A·Qₜ₀ with Dₛ = Qₛ·Qₛ₀⁻¹ (the source joint's rotation away from its rest, in
    /// model space), written as the local rotation P⁻¹·Qₜ under its parent's model rotation
    /// P; unmapped joints get their rest; the hips are placed at s·(the source hips' model
    /// position), s = [`scale`](Self::scale), so strides and hip height follow the legs.
    ///
    /// Contract: `source` holds the source's joints, `target` the target's, and `scratch` is
    /// this retarget's ([`scratch`](Self::scratch)). No allocation. Scale in either skeleton
    /// is carried on joints' rest, not retargeted.
    ///
    /// # Errors
    /// [`PoseError::TooShort`] for a pose or scratch of the wrong size; nothing is written.
    pub fn transfer(
        &self,
        source: &LocalPose,
        scratch: &mut RetargetScratch,
        target: &mut LocalPose,
    ) -> Result<(), PoseError> {
        const JOB: &str = "Retarget::transfer";
        let joints = self.target_parents.len();
        require(JOB, "the target pose", joints, target.len())?;
        require(
            JOB,
            "the source pose",
            self.source_parents.len(),
            source.len(),
        )?;
        require(JOB, "the scratch", joints, scratch.target_rotations.len())?;
        local_to_model(
            source,
            &self.source_parents,
            &Affine3::IDENTITY,
            &mut scratch.source_model,
        )?;
        let (rotations, translations, scales) = target.columns_mut();
        rotations[..joints].copy_from_slice(self.target_rest.rotations());
        translations[..joints].copy_from_slice(self.target_rest.translations());
        scales[..joints].copy_from_slice(self.target_rest.scales());
        let model = &mut scratch.target_rotations;
        for j in 0..joints {
            let parent = self.target_parents[j].map_or(Quat::IDENTITY, |p| model[p]);
            model[j] = match self.drives[j] {
                Some(drive) => {
                    let turned =
                        scratch.source_model[drive.source].rotation() * drive.source_rest_inverse;
                    let q = (turned * drive.aligned_rest).normalize();
                    rotations[j] = (parent.inverse() * q).normalize();
                    q
                }
                None => parent * rotations[j],
            };
        }
        let source_standing = self.source_hang + self.source_ankle;
        let mut hips = scratch.source_model[self.source_hips].translation * self.scale;
        hips.y += self.target_standing - self.scale * source_standing;
        translations[self.target_hips] = self.hips_parent_inverse.transform_point(hips);
        Ok(())
    }
}
