//! Clips turned into additive offsets from a reference pose.

use super::error::{PoseError, require};
use super::local_pose::LocalPose;
use super::sample::{SamplingContext, sample};
use crate::track::TrackSet;

/// `set` as offsets from `reference` (one joint per track), ready to be layered additively by
/// [`blend`](super::blend): every key of track i becomes rᵢ⁻¹·q (rotation), t − tᵢ
/// (translation) and s ⊘ sᵢ (scale), so the offset sampled at any time is exactly the
/// source's sample relative to the reference, and the offsets layered at weight 1 on a base
/// equal to the reference give back the source. The reference is a clip's
/// [`first_frame`], or any pose (another clip's, sampled). Offline work: it allocates the new
/// set.
///
/// # Errors
/// [`PoseError::TooShort`] when `reference` has fewer joints than `set` has tracks.
pub fn make_additive(set: &TrackSet, reference: &LocalPose) -> Result<TrackSet, PoseError> {
    require(
        "make_additive",
        "the reference pose",
        set.len(),
        reference.len(),
    )?;
    Ok(set.to_additive(
        reference.rotations(),
        reference.translations(),
        reference.scales(),
    ))
}

/// Writes `set`'s first frame into `output`: each track's first key (channels a track lacks
/// keep what `output` holds), the usual reference of an additive clip. Allocates a context,
/// once: offline work.
///
/// # Errors
/// [`PoseError::TooShort`] when `output` has fewer joints than `set` has tracks.
pub fn first_frame(set: &TrackSet, output: &mut LocalPose) -> Result<(), PoseError> {
    // Before every track's first key, each gives that key.
    sample(
        set,
        f32::NEG_INFINITY,
        &mut SamplingContext::new(set),
        output,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{Quat, Vec3};
    use crate::pose::blend::{BlendLayer, blend};
    use crate::track::JointTracks;
    use crate::track::{Interpolation, RotationTrack, Vec3Interpolation, Vec3Track};

    #[test]
    fn a_clip_made_additive_from_its_first_frame_by_hand() {
        // A wave: 20° to 80° about z; its first frame is 20°, so the offsets run 0° to 60°.
        let deg = |d: f32| Quat::from_axis_angle(Vec3::Z, d.to_radians());
        let wave = RotationTrack::new(
            vec![0.5, 1.5],
            vec![deg(20.0), deg(80.0)],
            Interpolation::Slerp,
        )
        .unwrap();
        let reach = Vec3Track::new(
            vec![0.5, 1.5],
            vec![Vec3::new(0.0, 1.0, 0.0), Vec3::new(0.0, 3.0, 0.0)],
            Vec3Interpolation::Linear,
        )
        .unwrap();
        let swell = Vec3Track::new(
            vec![0.5, 1.5],
            vec![Vec3::splat(2.0), Vec3::splat(4.0)],
            Vec3Interpolation::Linear,
        )
        .unwrap();
        let set = TrackSet::new([JointTracks {
            rotation: &wave,
            translation: Some(&reach),
            scale: Some(&swell),
        }]);
        let mut reference = LocalPose::identity(1);
        first_frame(&set, &mut reference).unwrap();
        assert!(reference.rotations()[0].angle_between(deg(20.0)) < 1e-6);
        let additive = make_additive(&set, &reference).unwrap();
        let mut offset = LocalPose::identity(1);
        sample(
            &additive,
            1.0,
            &mut SamplingContext::new(&additive),
            &mut offset,
        )
        .unwrap();
        // Halfway: 50° − 20° = 30°, 2 − 1 = 1 up, 3 / 2 = 1.5 times.
        assert!(offset.rotations()[0].angle_between(deg(30.0)) < 1e-6);
        assert!(offset.translations()[0].max_abs_diff(Vec3::new(0.0, 1.0, 0.0)) < 1e-6);
        assert!(offset.scales()[0].max_abs_diff(Vec3::splat(1.5)) < 1e-6);
        // Layered at weight 1 on the reference, the offsets give back the source.
        let mut source = LocalPose::identity(1);
        sample(&set, 1.0, &mut SamplingContext::new(&set), &mut source).unwrap();
        let mut rebuilt = LocalPose::identity(1);
        let base = [BlendLayer::new(&reference, 1.0)];
        blend(
            &base,
            &[BlendLayer::new(&offset, 1.0)],
            &reference,
            0.1,
            &mut rebuilt,
        )
        .unwrap();
        let (a, b) = (rebuilt.joint(0).unwrap(), source.joint(0).unwrap());
        assert!(a.rotation.angle_between(b.rotation) < 1e-6);
        assert!(a.translation.max_abs_diff(b.translation) < 1e-6);
        assert!(a.scale.max_abs_diff(b.scale) < 1e-6);
    }

    #[test]
    fn a_short_reference_is_refused() {
        let still =
            RotationTrack::new(vec![0.0], vec![Quat::IDENTITY], Interpolation::Slerp).unwrap();
        let set = TrackSet::new([(&still, None), (&still, None)]);
        assert!(make_additive(&set, &LocalPose::identity(1)).is_err());
        assert!(first_frame(&set, &mut LocalPose::identity(1)).is_err());
    }
}
