//! Cut, crossfade and inertialization between the walking actor's clips (issue 25): the
//! inertialization keeps the joints' velocities across the switch (at most a tenth of a
//! cut's change), and its result does not depend on the frame rate.

use bevy_quat_anim::quat_anim::Skeleton;
use bevy_quat_anim::{KeyframeClip, SkeletonDesc};
use bevy_quat_anim_workspace::transitions::{Figures, Mode, Playing, Transition, figures, play};
use bevy_quat_anim_workspace::walking::{ASSETS, IDLE, JUMP, RUN, SKELETON, WALK};

fn load(file: &str) -> KeyframeClip {
    let path = format!("{ASSETS}/{file}");
    KeyframeClip::from_ron_str(&std::fs::read_to_string(&path).unwrap(), &path).unwrap()
}

fn actor() -> Skeleton {
    let path = format!("{ASSETS}/{SKELETON}");
    SkeletonDesc::from_ron_str(&std::fs::read_to_string(&path).unwrap(), &path)
        .unwrap()
        .rest_skeleton()
}

/// The actor's transitions: (name, from, where in it, to), each switch over 0.3 s.
fn cases<'a>(clips: &'a [KeyframeClip; 4]) -> Vec<(&'static str, Playing<'a>, f32, Playing<'a>)> {
    let [idle, walk, run, jump] = clips;
    let looping = |clip| Playing {
        clip,
        looping: true,
    };
    vec![
        ("idle → walk", looping(idle), 0.7, looping(walk)),
        ("walk → run", looping(walk), 0.35, looping(run)),
        ("run → walk", looping(run), 0.2, looping(walk)),
        ("walk → idle", looping(walk), 0.6, looping(idle)),
        (
            "walk → jump",
            looping(walk),
            0.45,
            Playing {
                clip: jump,
                looping: false,
            },
        ),
        (
            "jump → walk",
            Playing {
                clip: jump,
                looping: false,
            },
            0.55,
            looping(walk),
        ),
    ]
}

fn run(
    skeleton: &Skeleton,
    from: Playing,
    start: f32,
    to: Playing,
    mode: Mode,
    fps: f32,
) -> (Vec<Vec<bevy_quat_anim::quat_anim::Vec3>>, usize) {
    play(
        skeleton,
        &Transition {
            from,
            from_start: start,
            before: 0.5,
            to,
            to_start: 0.0,
            mode,
            duration: 0.3,
            after: 0.6,
            fps,
        },
    )
}

#[test]
fn inertialization_keeps_the_velocity_across_the_switch_a_cut_breaks() {
    let skeleton = actor();
    let clips = [IDLE, WALK, RUN, JUMP].map(load);
    let feet = [
        skeleton.index_of("l_foot").unwrap(),
        skeleton.index_of("r_foot").unwrap(),
    ];
    for (name, from, start, to) in cases(&clips) {
        let measured: Vec<(Mode, Figures)> = Mode::ALL
            .into_iter()
            .map(|mode| {
                let (positions, switch) = run(&skeleton, from, start, to, mode, 60.0);
                (mode, figures(&positions, switch, 60.0, 0.3, &feet))
            })
            .collect();
        let of = |mode| measured.iter().find(|(m, _)| *m == mode).unwrap().1;
        let (cut, fade, inertial) = (of(Mode::Cut), of(Mode::Crossfade), of(Mode::Inertialize));
        eprintln!(
            "{name}: velocity jump cut {:.2} m/s, crossfade {:.3} ({:.1} %), inertialize {:.3} ({:.1} %); peak acceleration {:.0} / {:.0} / {:.0} m/s²; stance slide {:.1} / {:.1} / {:.1} cm",
            cut.velocity_jump,
            fade.velocity_jump,
            100.0 * fade.velocity_jump / cut.velocity_jump,
            inertial.velocity_jump,
            100.0 * inertial.velocity_jump / cut.velocity_jump,
            cut.peak_acceleration,
            fade.peak_acceleration,
            inertial.peak_acceleration,
            100.0 * cut.stance_slide,
            100.0 * fade.stance_slide,
            100.0 * inertial.stance_slide,
        );
        assert!(
            cut.velocity_jump > 1.0,
            "{name}: a cut pops ({} m/s)",
            cut.velocity_jump
        );
        assert!(
            inertial.velocity_jump <= 0.1 * cut.velocity_jump,
            "{name}: inertialization changes a velocity by {} m/s, the cut by {}",
            inertial.velocity_jump,
            cut.velocity_jump
        );
    }
}

#[test]
fn inertialization_gives_the_same_motion_at_30_and_60_frames_a_second() {
    let skeleton = actor();
    let clips = [IDLE, WALK, RUN, JUMP].map(load);
    for (name, from, start, to) in cases(&clips) {
        let (slow, slow_switch) = run(&skeleton, from, start, to, Mode::Inertialize, 30.0);
        let (fast, fast_switch) = run(&skeleton, from, start, to, Mode::Inertialize, 60.0);
        let mut worst = 0.0f32;
        for (k, frame) in slow.iter().enumerate().skip(slow_switch) {
            let same = fast_switch + 2 * (k - slow_switch);
            for (a, b) in frame.iter().zip(&fast[same]) {
                worst = worst.max(a.distance(*b));
            }
        }
        eprintln!("{name}: 30 against 60 fps, {:.3} mm at worst", worst * 1e3);
        assert!(worst < 1e-3, "{name}: {worst} m apart");
    }
}

/// The Fox's Survey, Walk and Run (in place: no root motion), switched each way.
#[test]
fn on_the_fox_inertialization_keeps_velocities_across_its_switches_too() {
    use bevy_quat_anim::quat_anim::pose::{JointTransform, LocalPose};
    use bevy_quat_anim_workspace::crowd::fox_states_for_test;
    let Some((rig, [survey, walk, trot])) = fox_states_for_test() else {
        return;
    };
    let skeleton = Skeleton {
        names: rig.names.clone(),
        parents: rig.parents.clone(),
        rest: LocalPose::from_joints(rig.rest.iter().map(|t| JointTransform {
            rotation: t.rotation.into(),
            translation: t.translation.into(),
            scale: t.scale.into(),
        })),
    };
    let looping = |clip| Playing {
        clip,
        looping: true,
    };
    let feet: Vec<usize> = (0..skeleton.names.len())
        .filter(|&j| skeleton.names[j].contains("Foot"))
        .collect();
    for (name, from, to) in [
        ("Survey → Walk", &survey, &walk),
        ("Walk → Run", &walk, &trot),
        ("Run → Walk", &trot, &walk),
        ("Walk → Survey", &walk, &survey),
    ] {
        let measured: Vec<Figures> = Mode::ALL
            .into_iter()
            .map(|mode| {
                let (positions, switch) =
                    run(&skeleton, looping(from), 0.4, looping(to), mode, 60.0);
                figures(&positions, switch, 60.0, 0.3, &feet)
            })
            .collect();
        let [cut, fade, inertial] = [measured[0], measured[1], measured[2]];
        eprintln!(
            "{name}: velocity jump cut {:.2} m/s, crossfade {:.3} ({:.1} %), inertialize {:.3} ({:.1} %); peak acceleration {:.0} / {:.0} / {:.0} m/s²",
            cut.velocity_jump,
            fade.velocity_jump,
            100.0 * fade.velocity_jump / cut.velocity_jump,
            inertial.velocity_jump,
            100.0 * inertial.velocity_jump / cut.velocity_jump,
            cut.peak_acceleration,
            fade.peak_acceleration,
            inertial.peak_acceleration,
        );
        assert!(
            inertial.velocity_jump <= 0.1 * cut.velocity_jump,
            "{name}: {} against the cut's {}",
            inertial.velocity_jump,
            cut.velocity_jump
        );
    }
}

/// CesiumMan's walk to its rest pose and back: the rest is a clip with no tracks.
#[test]
fn on_cesium_man_inertialization_keeps_velocities_to_its_rest_and_back() {
    use bevy_quat_anim::import::gltf::clips_from_gltf;
    use bevy_quat_anim::quat_anim::pose::{JointTransform, LocalPose};
    use bevy_quat_anim_workspace::crowd::fox_with;
    use bevy_quat_anim_workspace::data::CESIUM_MAN;
    let Some(path) = CESIUM_MAN.for_test() else {
        return;
    };
    let (rig, []) = fox_with(&path, []).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    let walk = clips_from_gltf(&bytes).unwrap().remove(0).1;
    let rest = KeyframeClip::new();
    let skeleton = Skeleton {
        names: rig.names.clone(),
        parents: rig.parents.clone(),
        rest: LocalPose::from_joints(rig.rest.iter().map(|t| JointTransform {
            rotation: t.rotation.into(),
            translation: t.translation.into(),
            scale: t.scale.into(),
        })),
    };
    let looping = |clip| Playing {
        clip,
        looping: true,
    };
    for (name, from, to) in [("walk → rest", &walk, &rest), ("rest → walk", &rest, &walk)] {
        let measured: Vec<Figures> = Mode::ALL
            .into_iter()
            .map(|mode| {
                let (positions, switch) =
                    run(&skeleton, looping(from), 0.4, looping(to), mode, 60.0);
                figures(&positions, switch, 60.0, 0.3, &[])
            })
            .collect();
        let [cut, fade, inertial] = [measured[0], measured[1], measured[2]];
        eprintln!(
            "{name}: velocity jump cut {:.3}, crossfade {:.4} ({:.1} %), inertialize {:.4} ({:.1} %); peak acceleration {:.1} / {:.1} / {:.1}",
            cut.velocity_jump,
            fade.velocity_jump,
            100.0 * fade.velocity_jump / cut.velocity_jump,
            inertial.velocity_jump,
            100.0 * inertial.velocity_jump / cut.velocity_jump,
            cut.peak_acceleration,
            fade.peak_acceleration,
            inertial.peak_acceleration,
        );
        assert!(
            inertial.velocity_jump <= 0.1 * cut.velocity_jump,
            "{name}: {} against the cut's {}",
            inertial.velocity_jump,
            cut.velocity_jump
        );
    }
}

/// The CMU take ("Start Walk Stop") cut in two halves: the first half's walk switched into the
/// second half's, the hips carrying the travel in the pose (no root motion).
#[test]
fn on_the_cmu_take_cut_in_halves_inertialization_keeps_velocities_across_the_cut() {
    use bevy_quat_anim::import::bvh::{clip_from_bvh, skeleton_from_bvh};
    use bevy_quat_anim::quat_anim::Interpolation;
    use bevy_quat_anim::quat_anim::bvh::Bvh;
    use bevy_quat_anim_workspace::data::CMU_WALK;
    let Some(text) = CMU_WALK.read_text_for_test() else {
        return;
    };
    let bvh = Bvh::parse(&text).unwrap();
    let scale = 0.01;
    let skeleton = skeleton_from_bvh(&bvh, scale).rest_skeleton();
    let take = clip_from_bvh(&bvh, scale, Interpolation::Slerp).unwrap();
    let half = take.duration() / 2.0;
    let playing = Playing {
        clip: &take,
        looping: false,
    };
    let feet: Vec<usize> = (0..skeleton.names.len())
        .filter(|&j| skeleton.names[j].ends_with("Foot"))
        .collect();
    let measure = |mode, fps| {
        play(
            &skeleton,
            &Transition {
                from: playing,
                from_start: 1.5,
                before: 0.5,
                to: playing,
                to_start: half + 0.5,
                mode,
                duration: 0.3,
                after: 0.6,
                fps,
            },
        )
    };
    let measured: Vec<Figures> = Mode::ALL
        .into_iter()
        .map(|mode| {
            let (positions, switch) = measure(mode, 60.0);
            figures(&positions, switch, 60.0, 0.3, &feet)
        })
        .collect();
    let [cut, fade, inertial] = [measured[0], measured[1], measured[2]];
    eprintln!(
        "CMU halves: velocity jump cut {:.2} m/s, crossfade {:.3} ({:.1} %), inertialize {:.3} ({:.1} %); peak acceleration {:.0} / {:.0} / {:.0} m/s²",
        cut.velocity_jump,
        fade.velocity_jump,
        100.0 * fade.velocity_jump / cut.velocity_jump,
        inertial.velocity_jump,
        100.0 * inertial.velocity_jump / cut.velocity_jump,
        cut.peak_acceleration,
        fade.peak_acceleration,
        inertial.peak_acceleration,
    );
    assert!(inertial.velocity_jump <= 0.1 * cut.velocity_jump);
    // The same at 30 frames a second, within a millimetre.
    let (slow, slow_switch) = measure(Mode::Inertialize, 30.0);
    let (fast, fast_switch) = measure(Mode::Inertialize, 60.0);
    let worst = slow
        .iter()
        .enumerate()
        .skip(slow_switch)
        .flat_map(|(k, frame)| {
            let same = &fast[fast_switch + 2 * (k - slow_switch)];
            frame.iter().zip(same).map(|(a, b)| a.distance(*b))
        })
        .fold(0.0f32, f32::max);
    assert!(worst < 1e-3, "{worst} m apart");
}
