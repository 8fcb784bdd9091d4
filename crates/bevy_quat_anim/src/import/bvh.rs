//! Motion capture into the plugin: a [`Bvh`] take as a [`SkeletonDesc`] and a [`KeyframeClip`].

use crate::clip::{KeyframeClip, KeyframeTrack};
use crate::skeleton::{JointDesc, SkeletonDesc};
use quat_anim::bvh::Bvh;
use quat_anim::{Interpolation, TrackError, Vec3Interpolation, Vec3Track};

/// The name given to the joint standing for `joint`'s End Site.
#[must_use]
pub fn end_site_name(joint: &str) -> String {
    format!("{joint}_end")
}

/// The take's skeleton, offsets times `scale` (CMU units to metres: 0.056444). Each End Site
/// becomes a joint of its own, named by [`end_site_name`], so bones can be drawn to it.
#[must_use]
pub fn skeleton_from_bvh(bvh: &Bvh, scale: f32) -> SkeletonDesc {
    let joints = &bvh.skeleton.joints;
    let mut out = Vec::with_capacity(joints.len() * 2);
    for joint in joints {
        let o = joint.offset * scale;
        out.push(JointDesc {
            name: joint.name.clone(),
            parent: joint.parent.map(|p| joints[p].name.clone()),
            offset: (o.x, o.y, o.z),
        });
        if let Some(site) = joint.end_site {
            let s = site * scale;
            out.push(JointDesc {
                name: end_site_name(&joint.name),
                parent: Some(joint.name.clone()),
                offset: (s.x, s.y, s.z),
            });
        }
    }
    SkeletonDesc { joints: out }
}

/// The take as a clip: one rotation key per frame for every joint, and a translation track
/// (times `scale`) for the root (its offset plus its position channels) and for every other
/// joint with position channels (those channels, in place of its offset):
/// [`Bvh::tracks`].
///
/// # Errors
/// [`TrackError`] when the take has no frames or a zero frame time.
pub fn clip_from_bvh(
    bvh: &Bvh,
    scale: f32,
    interpolation: Interpolation,
) -> Result<KeyframeClip, TrackError> {
    let mut clip = KeyframeClip::new();
    let tracks = bvh.tracks(interpolation)?;
    for (joint, (rotation, translation)) in bvh.skeleton.joints.iter().zip(tracks) {
        let mut track = KeyframeTrack::new(rotation);
        if let Some(translation) = translation {
            let values = translation.values().iter().map(|&v| v * scale);
            let times = translation.times().to_vec();
            track =
                track.with_translation(Vec3Track::new(times, values, Vec3Interpolation::Linear)?);
        }
        clip = clip.with_track(joint.name.clone(), track);
    }
    Ok(clip)
}
