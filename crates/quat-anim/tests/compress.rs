//! Compressed clips against their sources: hand-made clips of every interpolation and form,
//! random clips (property test), bad input, and the motion-capture takes of
//! `../shared/data` (skipped, saying so, where that folder is absent).

use proptest::prelude::*;
use quat_anim::bvh::Bvh;
use quat_anim::compress::{
    Channel, ChannelForm, CompressError, CompressedClip, CompressionReport, CompressionSettings,
    compress,
};
use quat_anim::pose::{Affine3, LocalPose, local_to_model};
use quat_anim::{
    Interpolation, JointTracks, Quat, RotationTrack, Skeleton, TrackCursor, Vec3,
    Vec3Interpolation, Vec3Track,
};

/// The data folder, where it is.
fn data_dir() -> Option<std::path::PathBuf> {
    let dir = std::env::var_os("QUAT_ANIM_DATA")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| {
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data")
        });
    dir.is_dir().then_some(dir)
}

/// A BVH take's skeleton and tracks (rotations by slerp, translations where it has them).
fn bvh_clip(bvh: &Bvh) -> (Skeleton, Vec<(RotationTrack, Option<Vec3Track>)>) {
    let tracks = bvh.tracks(Interpolation::Slerp).expect("frames");
    (bvh.rest_skeleton(), tracks)
}

/// Each joint's tracks as `compress` takes them.
fn entries(tracks: &[(RotationTrack, Option<Vec3Track>)]) -> Vec<Option<JointTracks<'_>>> {
    tracks
        .iter()
        .map(|(r, t)| Some(JointTracks::from((r, t.as_ref()))))
        .collect()
}

#[test]
fn the_motion_capture_takes_compress_within_the_budget() {
    let Some(dir) = data_dir() else {
        eprintln!("skipped: no ../shared/data");
        return;
    };
    let takes = [
        ("mocap/cmu_131_01.bvh", 0.056444),
        ("mocap/locomotion/131_02.bvh", 0.056444),
        ("mocap/locomotion/131_03.bvh", 0.056444),
        ("mocap/mixamo_freebvh.bvh", 0.01),
        ("mocap/locomotion/JL_mm_run.txt", 0.01),
    ];
    for (file, unit) in takes {
        let text = std::fs::read_to_string(dir.join(file)).expect("readable");
        let bvh = Bvh::parse(&text).expect("parses");
        let (skeleton, source) = bvh_clip(&bvh);
        let tracks = entries(&source);
        let started = std::time::Instant::now();
        let (clip, report) =
            compress(&skeleton, &tracks, &CompressionSettings::in_units(unit)).expect("compresses");
        let took = started.elapsed();
        print_report(file, &report, took);
        assert!(report.worst_error <= 0.0001, "{file}: {report:?}");
        assert!(report.p99_error <= 0.0001, "{file}: {report:?}");
        assert_eq!(clip.len(), skeleton.len());
        // Between the measured times too, by this file's own measure.
        let worst = worst_at(
            &skeleton,
            &tracks,
            &clip,
            &spread(clip.duration(), 997),
            unit,
        );
        assert!(worst <= 0.0001, "{file}: {worst} m between samples");
    }
}

fn print_report(what: &str, r: &CompressionReport, took: std::time::Duration) {
    eprintln!(
        "{what}: raw {} B, compressed {} B, {:.2}:1, worst {:.5} cm, p99 {:.5} cm, forms {:?}, {:.2} s",
        r.raw_bytes,
        r.compressed_bytes,
        r.ratio(),
        r.worst_error * 100.0,
        r.p99_error * 100.0,
        r.forms,
        took.as_secs_f32()
    );
}

/// The source's pose at `t`: the rest, with each track's channels sampled on their own.
fn source_pose(skeleton: &Skeleton, tracks: &[Option<JointTracks<'_>>], t: f32) -> LocalPose {
    let mut pose = skeleton.rest.clone();
    for (joint, entry) in tracks.iter().enumerate() {
        let Some(entry) = entry else { continue };
        pose.rotations_mut()[joint] = entry.rotation.sample(t);
        if let Some(translation) = entry.translation {
            pose.translations_mut()[joint] = translation.sample(t);
        }
        if let Some(scale) = entry.scale {
            pose.scales_mut()[joint] = scale.sample(t);
        }
    }
    pose
}

/// Each joint's three virtual vertices, 3 cm (in `unit`s of a metre) along its model axes.
fn virtual_vertices(skeleton: &Skeleton, pose: &LocalPose, unit: f32) -> Vec<Vec3> {
    let mut model = vec![Affine3::IDENTITY; pose.len()];
    local_to_model(pose, &skeleton.parents, &Affine3::IDENTITY, &mut model).expect("parents");
    let d = 0.03 / unit;
    model
        .iter()
        .flat_map(|m| [Vec3::X, Vec3::Y, Vec3::Z].map(|axis| m.transform_point(axis * d)))
        .collect()
}

/// The worst virtual-vertex distance, in metres, between the source and the compressed clip
/// at `times`, played forward with one cursor.
fn worst_at(
    skeleton: &Skeleton,
    tracks: &[Option<JointTracks<'_>>],
    clip: &CompressedClip,
    times: &[f32],
    unit: f32,
) -> f32 {
    let mut cursor = TrackCursor::START;
    let mut worst = 0.0f32;
    for &t in times {
        let source = virtual_vertices(skeleton, &source_pose(skeleton, tracks, t), unit);
        let mut pose = skeleton.rest.clone();
        clip.sample(t, &mut cursor, &mut pose).expect("sized");
        let decoded = virtual_vertices(skeleton, &pose, unit);
        for (a, b) in source.iter().zip(&decoded) {
            worst = worst.max((*a - *b).length() * unit);
        }
    }
    worst
}

/// `count` times spread unevenly over `[0, duration]` (none on a round fraction), and both
/// ends.
fn spread(duration: f32, count: usize) -> Vec<f32> {
    let mut times: Vec<f32> = (0..count)
        .map(|i| duration * ((i as f32 * 0.618_034).fract()))
        .collect();
    times.sort_by(f32::total_cmp);
    times.extend([0.0, duration]);
    times
}

/// A chain of `n` joints 0.4 m apart along −Y (a leg), in metres.
fn chain(n: usize) -> Skeleton {
    let names: Vec<String> = (0..n).map(|i| format!("j{i}")).collect();
    Skeleton::from_offsets((0..n).map(|i| {
        let offset = if i == 0 {
            Vec3::ZERO
        } else {
            Vec3::new(0.0, -0.4, 0.0)
        };
        (names[i].as_str(), i.checked_sub(1), offset)
    }))
}

/// `n` key times from 0 with uneven gaps (a tenth to a fifth of a second).
fn uneven_times(n: usize) -> Vec<f32> {
    let mut t = 0.0;
    (0..n)
        .map(|i| {
            let at = t;
            t += 0.1 + 0.1 * ((i as f32 * 0.7548).fract());
            at
        })
        .collect()
}

/// A swing of `amplitude` radians about a tilted axis at key `i`.
fn swing(i: usize, amplitude: f32) -> Quat {
    let axis = Vec3::new(1.0, 0.3 * (i as f32).sin(), 0.2).normalize();
    Quat::from_axis_angle(axis, amplitude * (i as f32 * 0.9).sin())
}

#[test]
fn every_interpolation_and_channel_plays_back_within_the_budget() {
    let skeleton = chain(3);
    let times = uneven_times(9);
    for mode in Interpolation::ALL {
        for vector in [
            Vec3Interpolation::Step,
            Vec3Interpolation::Linear,
            Vec3Interpolation::CubicSpline,
        ] {
            let per_key = |cubic: bool| if cubic { 3 } else { 1 };
            let rotation_keys: Vec<Quat> = (0..times.len()
                * per_key(mode == Interpolation::CubicSpline))
                .map(|i| swing(i, 0.8))
                .collect();
            let rotation = RotationTrack::new(times.clone(), rotation_keys, mode).expect("valid");
            let cubic = vector == Vec3Interpolation::CubicSpline;
            let lifts: Vec<Vec3> = (0..times.len() * per_key(cubic))
                .map(|i| Vec3::new(0.05 * (i as f32).cos(), -0.4 + 0.03 * (i as f32).sin(), 0.0))
                .collect();
            let translation = Vec3Track::new(times.clone(), lifts, vector).expect("valid");
            let grows: Vec<Vec3> = (0..times.len() * per_key(cubic))
                .map(|i| Vec3::splat(1.0 + 0.1 * (i as f32 * 1.3).sin()))
                .collect();
            let scale = Vec3Track::new(times.clone(), grows, vector).expect("valid");
            let still = RotationTrack::new(vec![0.0], vec![Quat::IDENTITY], Interpolation::Slerp)
                .expect("valid");
            let tracks = [
                Some(JointTracks {
                    rotation: &still,
                    translation: None,
                    scale: None,
                }),
                Some(JointTracks {
                    rotation: &rotation,
                    translation: Some(&translation),
                    scale: Some(&scale),
                }),
                Some(JointTracks::from((&rotation, None))),
            ];
            let (clip, report) =
                compress(&skeleton, &tracks, &CompressionSettings::default()).expect("compresses");
            let what = format!("{mode:?} and {vector:?}");
            assert!(report.worst_error <= 0.0001, "{what}: {report:?}");
            let worst = worst_at(
                &skeleton,
                &tracks,
                &clip,
                &spread(clip.duration() + 0.2, 600),
                1.0,
            );
            assert!(worst <= 0.0001, "{what}: {worst} m at some time");
            assert_eq!(
                clip.form(1, Channel::Scale),
                ChannelForm::Animated,
                "{what}"
            );
        }
    }
}

#[test]
fn still_channels_are_stored_once_or_not_at_all() {
    let skeleton = chain(4);
    let times = uneven_times(12);
    let moving = RotationTrack::new(
        times.clone(),
        (0..times.len()).map(|i| swing(i, 0.6)),
        Interpolation::Slerp,
    )
    .expect("valid");
    // At rest the whole time (so dropped), and held away from the rest (so one value).
    let at_rest = RotationTrack::new(
        times.clone(),
        vec![Quat::IDENTITY; times.len()],
        Interpolation::Slerp,
    )
    .expect("valid");
    // About the bone (the chain runs along −Y), so the joints below move rigidly with it
    // and their errors, and so their keys, are the same as with it at rest.
    let held = Quat::from_axis_angle(Vec3::Y, 0.5);
    let held_track =
        RotationTrack::new(times.clone(), vec![held; times.len()], Interpolation::Slerp)
            .expect("valid");
    let offset = Vec3::new(0.0, -0.4, 0.0);
    let resting_translation = Vec3Track::new(
        times.clone(),
        vec![offset; times.len()],
        Vec3Interpolation::Linear,
    )
    .expect("valid");
    let tracks = [
        Some(JointTracks::from((&moving, None))),
        Some(JointTracks::from((&at_rest, Some(&resting_translation)))),
        Some(JointTracks::from((&held_track, None))),
        Some(JointTracks::from((&moving, None))),
    ];
    let (clip, report) =
        compress(&skeleton, &tracks, &CompressionSettings::default()).expect("compresses");
    assert_eq!(clip.form(1, Channel::Rotation), ChannelForm::Default);
    assert_eq!(clip.form(1, Channel::Translation), ChannelForm::Default);
    assert_eq!(clip.form(2, Channel::Rotation), ChannelForm::Constant);
    assert_eq!(clip.form(0, Channel::Rotation), ChannelForm::Animated);
    assert_eq!(clip.form(1, Channel::Scale), ChannelForm::Absent);
    assert_eq!(report.forms, [12 - 5, 2, 1, 2]);
    // The still channels cost a constant's 21 bytes between them: the clip of the two
    // moving joints alone is that much smaller.
    let moving_only = [tracks[0], None, None, tracks[3]];
    let (alone, _) =
        compress(&skeleton, &moving_only, &CompressionSettings::default()).expect("compresses");
    assert_eq!(clip.byte_size(), alone.byte_size() + 21);
    // A default channel is left as the output holds it; a constant one is written.
    let mut pose = LocalPose::identity(4);
    let marker = Quat::from_axis_angle(Vec3::Y, 1.0);
    pose.rotations_mut()[1] = marker;
    clip.sample(0.37, &mut TrackCursor::default(), &mut pose)
        .expect("sized");
    assert_eq!(pose.rotations()[1], marker);
    assert!(pose.rotations()[2].angle_between(held) < 1e-6);
}

#[test]
fn joints_without_tracks_and_a_short_output() {
    let skeleton = chain(4);
    let times = uneven_times(10);
    let moving = RotationTrack::new(
        times.clone(),
        (0..10).map(|i| swing(i, 0.7)),
        Interpolation::Nlerp,
    )
    .expect("valid");
    // Joint 1 has no tracks, joint 3 lies past the slice.
    let tracks = [
        Some(JointTracks::from((&moving, None))),
        None,
        Some(JointTracks::from((&moving, None))),
    ];
    let (clip, _) =
        compress(&skeleton, &tracks, &CompressionSettings::default()).expect("compresses");
    assert_eq!(clip.len(), 3);
    let marker = Quat::from_axis_angle(Vec3::Y, 1.0);
    let mut pose = LocalPose::identity(4);
    pose.rotations_mut()[1] = marker;
    pose.rotations_mut()[3] = marker;
    clip.sample(0.5, &mut TrackCursor::default(), &mut pose)
        .expect("sized");
    assert_eq!((pose.rotations()[1], pose.rotations()[3]), (marker, marker));
    assert!(pose.rotations()[0].angle_between(moving.sample(0.5)) < 1e-3);
    let mut short = LocalPose::identity(2);
    let refused = clip.sample(0.5, &mut TrackCursor::default(), &mut short);
    assert!(refused.is_err(), "{refused:?}");
    assert_eq!(short, LocalPose::identity(2), "nothing written");
}

#[test]
fn a_long_clip_plays_the_same_forward_backward_and_at_random() {
    // 20 000 samples at 120 Hz (close to three minutes) on a two-joint chain.
    let skeleton = chain(2);
    let times: Vec<f32> = (0..20_000).map(|i| i as f32 / 120.0).collect();
    let keys = times
        .iter()
        .map(|t| swing(0, 1.0) * Quat::from_axis_angle(Vec3::X, (t * 2.1).sin()));
    let rotation = RotationTrack::new(times.clone(), keys, Interpolation::Slerp).expect("valid");
    let lifts = times
        .iter()
        .map(|t| Vec3::new(0.0, 0.9 + 0.05 * (t * 4.0).sin(), 0.0));
    let translation =
        Vec3Track::new(times.clone(), lifts, Vec3Interpolation::Linear).expect("valid");
    let tracks = [
        Some(JointTracks::from((&rotation, Some(&translation)))),
        Some(JointTracks::from((&rotation, None))),
    ];
    let (clip, report) =
        compress(&skeleton, &tracks, &CompressionSettings::default()).expect("compresses");
    assert!(
        report.worst_error <= 0.0001 && report.ratio() > 4.0,
        "{report:?}"
    );
    let at = spread(clip.duration(), 3000);
    let play = |order: &mut dyn Iterator<Item = f32>, fresh: bool| -> Vec<LocalPose> {
        let mut cursor = TrackCursor::START;
        order
            .map(|t| {
                if fresh {
                    cursor = TrackCursor::START;
                }
                let mut pose = skeleton.rest.clone();
                clip.sample(t, &mut cursor, &mut pose).expect("sized");
                pose
            })
            .collect()
    };
    let forward = play(&mut at.iter().copied(), false);
    let mut backward = play(&mut at.iter().rev().copied(), false);
    backward.reverse();
    let random = play(&mut at.iter().copied(), true);
    assert_eq!(forward, backward);
    assert_eq!(forward, random);
}

#[test]
fn bad_input_is_refused_naming_what_is_wrong() {
    let skeleton = chain(2);
    let rotation = RotationTrack::new(
        vec![0.0, 1.0],
        vec![Quat::IDENTITY, swing(1, 0.5)],
        Interpolation::Slerp,
    )
    .expect("valid");
    let tracks = [Some(JointTracks::from((&rotation, None)))];
    let refused = |settings: CompressionSettings| {
        compress(&skeleton, &tracks, &settings)
            .map(|_| ())
            .unwrap_err()
    };
    assert_eq!(
        refused(CompressionSettings::default().with_error(f32::NAN))
            .to_string()
            .split(" must")
            .next(),
        Some("compression setting error")
    );
    assert!(matches!(
        refused(CompressionSettings {
            vertex_distance: -1.0,
            ..Default::default()
        }),
        CompressError::Setting {
            what: "vertex_distance",
            ..
        }
    ));
    assert!(matches!(
        refused(CompressionSettings::in_units(0.0)),
        CompressError::Setting {
            what: "metres_per_unit",
            ..
        }
    ));
    let settings = CompressionSettings::default();
    let three = [tracks[0], None, None];
    assert_eq!(
        compress(&skeleton, &three, &settings).unwrap_err(),
        CompressError::TooManyTracks {
            tracks: 3,
            joints: 2
        }
    );
    let mut backwards = skeleton.clone();
    backwards.parents[0] = Some(1);
    let error = compress(&backwards, &tracks, &settings).unwrap_err();
    assert!(error.to_string().contains("joint 0's parent 1"), "{error}");
    let mut broken = skeleton.clone();
    broken.rest.translations_mut()[1] = Vec3::new(f32::NAN, 0.0, 0.0);
    assert_eq!(
        compress(&broken, &tracks, &settings).unwrap_err(),
        CompressError::NonFiniteRest {
            joint: 1,
            channel: "translation"
        }
    );
    let far = Vec3Track::new(
        vec![0.0, 1.0],
        vec![Vec3::ZERO, Vec3::splat(3e12)],
        Vec3Interpolation::Linear,
    )
    .expect("finite");
    let far_tracks = [Some(JointTracks::from((&rotation, Some(&far))))];
    let error = compress(&skeleton, &far_tracks, &settings).unwrap_err();
    assert!(
        matches!(
            error,
            CompressError::OutOfRange {
                track: 0,
                channel: "translation",
                ..
            }
        ),
        "{error}"
    );
}

/// A random clip: a skeleton of 1 to 7 joints (each parent before its child, bones up to
/// half a metre), each joint with a rotation track of its own times, interpolation and
/// motion, some with translations.
#[derive(Debug, Clone)]
struct RandomClip {
    parents: Vec<Option<usize>>,
    offsets: Vec<Vec3>,
    tracks: Vec<RandomTrack>,
}

/// A random joint's keys: times, rotations, their interpolation, translations if any.
type RandomTrack = (Vec<f32>, Vec<Quat>, Interpolation, Option<Vec<Vec3>>);

fn random_clip() -> impl Strategy<Value = RandomClip> {
    (1usize..8)
        .prop_flat_map(|n| {
            let parents = (0..n)
                .map(|i| {
                    if i == 0 {
                        Just(None).boxed()
                    } else {
                        (0..i).prop_map(Some).boxed()
                    }
                })
                .collect::<Vec<_>>();
            let offsets = prop::collection::vec(prop::array::uniform3(-0.5f32..0.5), n);
            let track = (
                2usize..40,
                0.02f32..0.3,
                prop::sample::select(vec![
                    Interpolation::Slerp,
                    Interpolation::Nlerp,
                    Interpolation::Step,
                ]),
                0.0f32..2.0,
                prop::array::uniform3(-1.0f32..1.0),
                any::<bool>(),
            );
            (parents, offsets, prop::collection::vec(track, n))
        })
        .prop_map(|(parents, offsets, specs)| {
            let tracks = specs
                .into_iter()
                .map(|(keys, gap, mode, speed, axis, translated)| {
                    let times: Vec<f32> = (0..keys).map(|k| k as f32 * gap).collect();
                    let axis = Vec3::from_array(axis).try_normalize().unwrap_or(Vec3::X);
                    let rotations = times
                        .iter()
                        .map(|t| Quat::from_axis_angle(axis, speed * (t * 3.0).sin() + 0.3))
                        .collect();
                    let translations = translated.then(|| {
                        times
                            .iter()
                            .map(|t| Vec3::new(0.1 * t.sin(), 0.2, 0.05 * t))
                            .collect()
                    });
                    (times, rotations, mode, translations)
                })
                .collect();
            RandomClip {
                parents,
                offsets: offsets.into_iter().map(Vec3::from_array).collect(),
                tracks,
            }
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    /// Any clip decodes within the budget at any time, not only where the encoder measured.
    #[test]
    fn a_compressed_clip_stays_within_the_budget_at_random_times(
        clip in random_clip(),
        times in prop::collection::vec(-0.5f32..13.0, 50),
    ) {
        let names: Vec<String> = (0..clip.parents.len()).map(|i| format!("j{i}")).collect();
        let skeleton = Skeleton::from_offsets(
            (0..clip.parents.len()).map(|i| (names[i].as_str(), clip.parents[i], clip.offsets[i])),
        );
        let source: Vec<(RotationTrack, Option<Vec3Track>)> = clip
            .tracks
            .iter()
            .map(|(t, q, mode, v)| {
                let rotation = RotationTrack::new(t.clone(), q.clone(), *mode).expect("valid");
                let translation = v.as_ref().map(|v| {
                    Vec3Track::new(t.clone(), v.clone(), Vec3Interpolation::Linear).expect("valid")
                });
                (rotation, translation)
            })
            .collect();
        let tracks = entries(&source);
        let (compressed, report) = compress(&skeleton, &tracks, &CompressionSettings::default())
            .expect("compresses");
        prop_assert!(report.worst_error <= 0.0001, "{:?}", report);
        let worst = worst_at(&skeleton, &tracks, &compressed, &times, 1.0);
        prop_assert!(worst <= 0.0001, "{} m", worst);
    }
}

/// CRC-32 (IEEE, reflected) bit by bit: an oracle independent of the crate's table.
fn crc32_by_bits(bytes: &[u8]) -> u32 {
    let mut c = !0u32;
    for &b in bytes {
        c ^= u32::from(b);
        for _ in 0..8 {
            c = if c & 1 != 0 {
                (c >> 1) ^ 0xedb8_8320
            } else {
                c >> 1
            };
        }
    }
    !c
}

/// A small clip of every form, for the file tests.
fn small_clip() -> CompressedClip {
    small_clip_swinging(0.6)
}

/// [`small_clip`] with its joints swinging `amplitude` radians.
fn small_clip_swinging(amplitude: f32) -> CompressedClip {
    let skeleton = chain(3);
    let times = uneven_times(40);
    let moving = RotationTrack::new(
        times.clone(),
        (0..times.len()).map(|i| swing(i, amplitude)),
        Interpolation::Slerp,
    )
    .expect("valid");
    let held = RotationTrack::new(
        vec![0.0],
        vec![Quat::from_axis_angle(Vec3::Z, 0.4)],
        Interpolation::Step,
    )
    .expect("valid");
    let lifts: Vec<Vec3> = (0..times.len())
        .map(|i| Vec3::new(0.0, -0.4 + 0.02 * (i as f32).sin(), 0.0))
        .collect();
    let lift = Vec3Track::new(times.clone(), lifts, Vec3Interpolation::Linear).expect("valid");
    let tracks = [
        Some(JointTracks::from((&moving, None))),
        Some(JointTracks::from((&held, None))),
        Some(JointTracks::from((&moving, Some(&lift)))),
    ];
    compress(&skeleton, &tracks, &CompressionSettings::default())
        .expect("compresses")
        .0
}

#[test]
fn a_clip_file_reads_back_as_the_clip_and_is_as_long_as_its_byte_size() {
    assert_eq!(quat_anim::compress::crc32(b"123456789"), 0xcbf4_3926);
    assert_eq!(
        quat_anim::compress::crc32(b"123456789"),
        crc32_by_bits(b"123456789")
    );
    // A translation past a half float's range keeps its clip range as `f32`s.
    let far = {
        let times = uneven_times(20);
        let rotation = RotationTrack::new(
            times.clone(),
            (0..20).map(|i| swing(i, 0.3)),
            Interpolation::Slerp,
        )
        .expect("valid");
        let lifts: Vec<Vec3> = (0..20)
            .map(|i| Vec3::new(1e5 + 0.3 * i as f32, 0.0, 0.0))
            .collect();
        let lift = Vec3Track::new(times, lifts, Vec3Interpolation::Linear).expect("valid");
        let tracks = [Some(JointTracks::from((&rotation, Some(&lift))))];
        compress(&chain(1), &tracks, &CompressionSettings::default())
            .expect("compresses")
            .0
    };
    let mut clips = vec![small_clip(), far];
    if let Some(dir) = data_dir() {
        let text = std::fs::read_to_string(dir.join("mocap/mixamo_freebvh.bvh")).expect("readable");
        let bvh = Bvh::parse(&text).expect("parses");
        let (skeleton, source) = bvh_clip(&bvh);
        let tracks = entries(&source);
        clips.push(
            compress(&skeleton, &tracks, &CompressionSettings::in_units(0.01))
                .expect("compresses")
                .0,
        );
    }
    for clip in clips {
        let bytes = clip.to_bytes();
        assert_eq!(bytes.len(), clip.byte_size());
        assert_eq!(&bytes[..8], b"QANIMBIN");
        let back = CompressedClip::from_bytes(&bytes).expect("reads back");
        assert_eq!(back, clip);
        assert_eq!(back.track_name_hashes().len(), back.len());
    }
}

/// `bytes` with its checksum made to match again.
fn resealed(mut bytes: Vec<u8>) -> Vec<u8> {
    let end = bytes.len() - 4;
    let sum = crc32_by_bits(&bytes[..end]);
    bytes[end..].copy_from_slice(&sum.to_le_bytes());
    bytes
}

/// [`small_clip`]'s annotations for the file tests: a longer duration, two markers (one
/// name not ASCII) and root motion.
fn small_clip_annotations(duration: f32) -> quat_anim::compress::ClipAnnotations {
    quat_anim::compress::ClipAnnotations {
        duration: duration + 0.25,
        markers: vec![("left_foot_down".into(), 0.1), ("右足".into(), 0.6)],
        root_motion: Some((
            "hips".into(),
            quat_anim::root_motion::RootMotion {
                start: Vec3::new(0.1, 0.0, -0.2),
                velocity: Vec3::new(1.3, 0.0, 0.05),
                turn_rate: -0.4,
            },
        )),
    }
}

#[test]
fn a_clip_file_keeps_the_duration_markers_and_root_motion_and_reads_version_one() {
    use quat_anim::compress::ClipAnnotations;
    let plain = small_clip();
    assert_eq!(plain.annotations(), &ClipAnnotations::new(plain.duration()));
    let annotations = small_clip_annotations(plain.duration());
    let clip = plain
        .clone()
        .with_annotations(annotations.clone())
        .expect("fits a file");
    let bytes = clip.to_bytes();
    assert_eq!(bytes.len(), clip.byte_size());
    let back = CompressedClip::from_bytes(&bytes).expect("reads back");
    assert_eq!(back.annotations(), &annotations);
    // Version 1 had no annotations: the same clip, lasting to its last sample.
    let plain_bytes = plain.to_bytes();
    let mut v1 = plain_bytes[..plain_bytes.len() - 4 - 9].to_vec();
    v1[8..10].copy_from_slice(&1u16.to_le_bytes());
    v1.extend_from_slice(&[0; 4]);
    assert_eq!(CompressedClip::from_bytes(&resealed(v1)), Ok(plain.clone()));
    // What a file cannot hold is refused before it is written, naming it.
    let unsorted = ClipAnnotations {
        markers: vec![("b".into(), 0.5), ("a".into(), 0.2)],
        ..ClipAnnotations::new(1.0)
    };
    let refused = plain
        .clone()
        .with_annotations(unsorted)
        .unwrap_err()
        .to_string();
    assert!(refused.contains("marker 1 (a)"), "{refused}");
    let endless = ClipAnnotations::new(f32::NAN);
    let refused = plain
        .clone()
        .with_annotations(endless)
        .unwrap_err()
        .to_string();
    assert!(refused.contains("duration"), "{refused}");
    // A marker's name that is not UTF-8, the checksum made to match: refused where it is.
    let name_at = bytes.len() - 4 - (1 + 2 + 4 + 28) - (4 + 2 + "右足".len()) + 2;
    let mut forged = bytes.clone();
    forged[name_at] = 0xff;
    let what = CompressedClip::from_bytes(&resealed(forged))
        .unwrap_err()
        .to_string();
    assert!(
        what.contains(&format!("at byte {name_at}")) && what.contains("not UTF-8"),
        "{what}"
    );
}

#[test]
fn a_damaged_clip_file_is_refused_saying_what_is_wrong() {
    let bytes = small_clip().to_bytes();
    let refused = |b: &[u8]| CompressedClip::from_bytes(b).unwrap_err().to_string();
    assert!(
        refused(b"QANIM").contains("not a compressed clip"),
        "{}",
        refused(b"QANIM")
    );
    assert!(refused(b"PK\x03\x04 a zip").contains("not a compressed clip"));
    let mut later = bytes.clone();
    later[8] = 9;
    assert!(refused(&later).contains("version 9"), "{}", refused(&later));
    let mut flipped = bytes.clone();
    flipped[40] ^= 0x10;
    assert!(
        refused(&flipped).contains("checksum"),
        "{}",
        refused(&flipped)
    );
    assert!(refused(&bytes[..bytes.len() - 1]).contains("checksum"));
    assert!(
        refused(&bytes[..11]).contains("ends before its checksum"),
        "{}",
        refused(&bytes[..11])
    );
    // A field broken with the checksum made to match: the structure is checked too.
    let mut forged = bytes.clone();
    let tracks_at = 20; // magic 8, version 2, flags 2, joints 4, source samples 4
    forged[tracks_at..tracks_at + 4].copy_from_slice(&999u32.to_le_bytes());
    let end = forged.len() - 4;
    let sum = crc32_by_bits(&forged[..end]);
    forged[end..].copy_from_slice(&sum.to_le_bytes());
    let what = refused(&forged);
    assert!(what.contains("at byte") && what.contains("999"), "{what}");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    /// Random damage to a clip file, with its checksum left or made to match, is refused
    /// or loads; nothing panics, loading or sampling what loaded.
    #[test]
    fn a_damaged_clip_file_never_panics(
        edits in prop::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..6),
        cut in any::<prop::sample::Index>(),
        truncate in any::<bool>(),
        fix_checksum in any::<bool>(),
        annotated in any::<bool>(),
        in_the_tail in any::<bool>(),
        times in prop::collection::vec(-1.0f32..10.0, 8),
    ) {
        let plain = small_clip();
        let clip = if annotated {
            let annotations = small_clip_annotations(plain.duration());
            plain.with_annotations(annotations).expect("fits a file")
        } else {
            plain
        };
        let mut bytes = clip.to_bytes();
        // Half the edits land in the last 64 bytes: the annotations and the checksum.
        let tail = bytes.len().min(64);
        for (at, value) in edits {
            let i = if in_the_tail {
                bytes.len() - tail + at.index(tail)
            } else {
                at.index(bytes.len())
            };
            bytes[i] = value;
        }
        if truncate {
            bytes.truncate(cut.index(bytes.len()));
        }
        if fix_checksum && bytes.len() >= 4 {
            let end = bytes.len() - 4;
            let sum = crc32_by_bits(&bytes[..end]);
            bytes[end..].copy_from_slice(&sum.to_le_bytes());
        }
        if let Ok(clip) = CompressedClip::from_bytes(&bytes) {
            let mut pose = LocalPose::identity(clip.len());
            let mut cursor = TrackCursor::default();
            let mut context = quat_anim::pose::SamplingContext::new(&clip);
            for t in times {
                prop_assert!(clip.sample(t, &mut cursor, &mut pose).is_ok());
                prop_assert!(quat_anim::pose::sample(&clip, t, &mut context, &mut pose).is_ok());
            }
        }
    }
}

#[test]
fn a_decompressed_take_written_as_bvh_reads_back_within_the_budget() {
    let Some(dir) = data_dir() else {
        eprintln!("skipped: no ../shared/data");
        return;
    };
    let text = std::fs::read_to_string(dir.join("mocap/cmu_131_01.bvh")).expect("readable");
    let bvh = Bvh::parse(&text).expect("parses");
    let (skeleton, source) = bvh_clip(&bvh);
    let tracks = entries(&source);
    let unit = 0.056444;
    let (clip, _) =
        compress(&skeleton, &tracks, &CompressionSettings::in_units(unit)).expect("compresses");
    // Decoded at the take's own frames, written as BVH text, read back.
    let mut cursor = TrackCursor::default();
    let poses: Vec<LocalPose> = bvh
        .times()
        .iter()
        .map(|&t| {
            let mut pose = skeleton.rest.clone();
            clip.sample(t, &mut cursor, &mut pose).expect("sized");
            pose
        })
        .collect();
    let written = Bvh::parse(&bvh.with_poses(&poses).to_bvh_string()).expect("reads back");
    assert_eq!(written.frame_count(), bvh.frame_count());
    // Every joint and end site where the source has it, to within the budget's reach: no
    // virtual vertex 3 cm out moves more than 0.01 cm, so no origin moves more than twice.
    let mut worst = 0.0f32;
    for f in 0..bvh.frame_count() {
        let (a, b) = (bvh.positions(f), written.positions(f));
        for (p, q) in a.joints.iter().zip(&b.joints) {
            worst = worst.max((*p - *q).length() * unit);
        }
    }
    assert!(worst <= 0.0002, "{worst} m");
}

#[test]
fn a_context_keeps_decoded_keys_only_for_the_clip_and_keys_they_are() {
    use quat_anim::pose::{SamplingContext, sample};
    let (clip, other) = (small_clip(), small_clip_swinging(-0.9));
    assert_eq!(clip.len(), other.len());
    let rest = chain(3).rest;
    let mut context = SamplingContext::new(&clip);
    let d = clip.duration();
    // Many frames between each two keys (where kept keys are read again), forward and
    // backward past both ends, then at random.
    let forward = (0..400).map(|i| i as f32 * (d + 0.2) / 400.0 - 0.1);
    let backward = (0..400).map(|i| d + 0.1 - i as f32 * (d + 0.2) / 400.0);
    let random = (0..200).map(|i| (i as f32 * 0.618_034 * d) % d);
    let times: Vec<f32> = forward.chain(backward).chain(random).collect();
    let check = |played: &CompressedClip, t: f32, context: &mut SamplingContext, what: &str| {
        let (mut by_context, mut decoded) = (rest.clone(), rest.clone());
        sample(played, t, context, &mut by_context).expect("sized");
        played
            .sample(t, &mut TrackCursor::default(), &mut decoded)
            .expect("sized");
        assert_eq!(by_context, decoded, "{what} at {t}");
    };
    for &t in &times {
        check(&clip, t, &mut context, "the clip");
    }
    // One context for both clips, the same times: each its own keys.
    for &t in &times {
        check(&clip, t, &mut context, "the clip, alternating");
        check(&other, t, &mut context, "the other clip, alternating");
    }
    // The two clips differ, so keys kept from one would have shown in the other.
    let (mut a, mut b) = (rest.clone(), rest.clone());
    clip.sample(0.3 * d, &mut TrackCursor::default(), &mut a)
        .expect("sized");
    other
        .sample(0.3 * d, &mut TrackCursor::default(), &mut b)
        .expect("sized");
    assert_ne!(a, b);
}

#[test]
fn the_sampling_job_plays_a_compressed_clip_as_it_plays_its_own() {
    use quat_anim::pose::{SamplingContext, sample, sample_tracks};
    let clip = std::sync::Arc::new(small_clip());
    assert_eq!(
        (clip.track_of("j0"), clip.track_of("j2")),
        (Some(0), Some(2))
    );
    assert_eq!(clip.track_of("j3"), None);
    // FNV-1a's published value for "a".
    assert_eq!(quat_anim::compress::name_hash("a"), 0xe40c_292c);
    let rest = chain(3).rest;
    let mut context = SamplingContext::new(&clip);
    for t in spread(clip.duration() + 0.3, 50) {
        // pose::sample gives what the clip's own sample gives, bit for bit.
        let (mut by_job, mut by_clip) = (rest.clone(), rest.clone());
        sample(&clip, t, &mut context, &mut by_job).expect("sized");
        clip.sample(t, &mut TrackCursor::default(), &mut by_clip)
            .expect("sized");
        assert_eq!(by_job, by_clip, "at {t}");
        // Listed tracks land in the entries they name; the others are not touched.
        let mut listed = LocalPose::identity(5);
        let marker = listed.clone();
        sample_tracks(&clip, t, &[(2, 4), (0, 1)], &mut context, &mut listed).expect("sized");
        assert_eq!(listed.rotations()[4], by_clip.rotations()[2], "at {t}");
        assert_eq!(
            listed.translations()[4],
            by_clip.translations()[2],
            "at {t}"
        );
        assert_eq!(listed.rotations()[1], by_clip.rotations()[0], "at {t}");
        for untouched in [0, 2, 3] {
            assert_eq!(listed.joint(untouched), marker.joint(untouched), "at {t}");
        }
        // A list in track order, one track listed twice: both its entries get it.
        let mut twice = LocalPose::identity(5);
        let in_order = [(0, 1), (2, 3), (2, 4)];
        sample_tracks(&clip, t, &in_order, &mut context, &mut twice).expect("sized");
        for (track, entry) in in_order {
            let (track, entry) = (track as usize, entry as usize);
            assert_eq!(twice.joint(entry), by_clip.joint(track), "at {t}");
        }
        for untouched in [0, 2] {
            assert_eq!(twice.joint(untouched), marker.joint(untouched), "at {t}");
        }
    }
    let mut short = LocalPose::identity(2);
    assert!(sample(&clip, 0.0, &mut context, &mut short).is_err());
    assert!(sample_tracks(&clip, 0.0, &[(3, 0)], &mut context, &mut rest.clone()).is_err());
}
