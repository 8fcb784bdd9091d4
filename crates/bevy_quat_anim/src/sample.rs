//! The per-joint work of a frame: sample the tracks at the clock's time, then write the pose.

use crate::{
    AnimatedBy, AnimationClock, ClipBlend, KeyframeTrack, LayerTracks, SampledPose, TrackCursors,
};
use bevy::prelude::*;
use quat_anim::{Quat as Rotation, TrackCursor, Vec3 as Translation};

/// One layer's sample of a joint's tracks.
fn sample_track(
    track: &KeyframeTrack,
    t: f32,
    rotation_cursor: &mut TrackCursor,
    translation_cursor: &mut TrackCursor,
) -> (Rotation, Option<Translation>) {
    let rotation = track.rotation.sample_with_cursor(t, rotation_cursor);
    let translation = track
        .translation
        .as_ref()
        .map(|tr| tr.sample_with_cursor(t, translation_cursor));
    (rotation, translation)
}

/// Samples every driven joint's tracks at its clock's time, blending the crossfade and the
/// additive layer, into its [`SampledPose`]. Joints are independent, so this runs in parallel.
pub(crate) fn sample_joints(
    clocks: Query<(&AnimationClock, Option<&ClipBlend>)>,
    mut joints: Query<(
        &AnimatedBy,
        &KeyframeTrack,
        Option<&LayerTracks>,
        &mut TrackCursors,
        &mut SampledPose,
    )>,
) {
    joints
        .par_iter_mut()
        .for_each(|(driven_by, track, layers, mut cursors, mut pose)| {
            let Ok((clock, blend)) = clocks.get(driven_by.0) else {
                pose.active = false;
                return;
            };
            let cursors = &mut *cursors;
            let (mut rotation, mut translation) = sample_track(
                track,
                clock.time,
                &mut cursors.rotation,
                &mut cursors.translation,
            );
            if let (Some(blend), Some(layers)) = (blend, layers) {
                if let (Some(weight), Some(time), Some(fading)) = (
                    blend.crossfade_weight(),
                    blend.fading_time(),
                    layers.fading.as_ref(),
                ) {
                    let (old_rotation, old_translation) = sample_track(
                        fading,
                        time,
                        &mut cursors.fading_rotation,
                        &mut cursors.fading_translation,
                    );
                    rotation = old_rotation.slerp(rotation, weight);
                    if let (Some(old), Some(new)) = (old_translation, translation) {
                        translation = Some(old.lerp(new, weight));
                    }
                }
                if let Some(additive) = layers.additive.as_ref() {
                    let weight = blend.additive_weight();
                    let (offset, offset_translation) = sample_track(
                        additive,
                        blend.additive_time(),
                        &mut cursors.additive_rotation,
                        &mut cursors.additive_translation,
                    );
                    rotation *= Rotation::IDENTITY.slerp(offset, weight);
                    if let (Some(base), Some(offset)) = (translation, offset_translation) {
                        translation = Some(base + offset * weight);
                    }
                }
            }
            *pose = SampledPose {
                rotation: rotation.into(),
                translation: translation.map(Into::into),
                active: true,
            };
        });
}

/// Copies each active [`SampledPose`] into the joint's `Transform`.
pub(crate) fn write_transforms(mut joints: Query<(&SampledPose, &mut Transform)>) {
    joints.par_iter_mut().for_each(|(pose, mut transform)| {
        if !pose.active {
            return;
        }
        transform.rotation = pose.rotation;
        if let Some(translation) = pose.translation {
            transform.translation = translation;
        }
    });
}
