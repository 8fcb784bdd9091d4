//! Playing a compressed clip allocates nothing: its own sample, `pose::sample` and
//! `pose::sample_tracks`, forward and at random, counted by a counting allocator (alone in
//! this binary, so no other test's allocations count).

use quat_anim::compress::{CompressionSettings, compress};
use quat_anim::pose::{LocalPose, SamplingContext, sample, sample_tracks};
use quat_anim::{
    Interpolation, JointTracks, Quat, RotationTrack, Skeleton, TrackCursor, Vec3,
    Vec3Interpolation, Vec3Track,
};

#[path = "common/counting.rs"]
mod counting;

#[global_allocator]
static GLOBAL: counting::Counting = counting::Counting;

#[test]
fn sampling_a_compressed_clip_allocates_nothing() {
    let skeleton = Skeleton::from_offsets([
        ("hip", None, Vec3::ZERO),
        ("knee", Some(0), Vec3::new(0.0, -0.4, 0.0)),
        ("ankle", Some(1), Vec3::new(0.0, -0.4, 0.0)),
    ]);
    let times: Vec<f32> = (0..200).map(|i| i as f32 / 60.0).collect();
    let swing = |k: f32| {
        times
            .iter()
            .map(move |t| Quat::from_axis_angle(Vec3::X, k * (t * 4.0).sin()))
    };
    let hip = RotationTrack::new(times.clone(), swing(0.4), Interpolation::Slerp).unwrap();
    let knee = RotationTrack::new(times.clone(), swing(0.9), Interpolation::Nlerp).unwrap();
    let lift = times
        .iter()
        .map(|t| Vec3::new(0.0, 0.9 + 0.02 * t.sin(), t * 1.2));
    let lift = Vec3Track::new(times.clone(), lift, Vec3Interpolation::Linear).unwrap();
    let tracks = [
        Some(JointTracks::from((&hip, Some(&lift)))),
        Some(JointTracks::from((&knee, None))),
        Some(JointTracks::from((&knee, None))),
    ];
    let (clip, _) = compress(&skeleton, &tracks, &CompressionSettings::default()).unwrap();
    let mut pose = LocalPose::identity(3);
    let mut context = SamplingContext::new(&clip);
    let mut cursor = TrackCursor::default();
    let listed = [(2, 0), (0, 2)];
    let before = counting::allocations();
    for i in 0..3000 {
        let forward = i as f32 / 240.0 % clip.duration();
        let random = (i as f32 * 0.618_034 * clip.duration()) % clip.duration();
        clip.sample(forward, &mut cursor, &mut pose).unwrap();
        sample(&clip, random, &mut context, &mut pose).unwrap();
        sample_tracks(&clip, forward, &listed, &mut context, &mut pose).unwrap();
    }
    assert_eq!(counting::allocations() - before, 0);
    assert!(pose.rotations().iter().all(|q| q.is_unit(1e-4)));
}
