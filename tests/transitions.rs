//! Cut, crossfade and inertialization on real motion (issue 25): the walking actor's clips,
//! the Fox's, CesiumMan's walk and rest, the CMU take cut in halves. The inertialization
//! keeps the joints' velocities across the switch (at most a tenth of a cut's change), and
//! its result does not depend on the frame rate.

use bevy_quat_anim::quat_anim::state_machine::TransitionMode;
use bevy_quat_anim::quat_anim::{Skeleton, Vec3};
use bevy_quat_anim::{KeyframeClip, SkeletonDesc};
use bevy_quat_anim_workspace::transitions::{
    Figures, MODES, Playing, Transition, figures, figures_line, play,
};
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
    let looping = Playing::looping;
    vec![
        ("idle → walk", looping(idle), 0.7, looping(walk)),
        ("walk → run", looping(walk), 0.35, looping(run)),
        ("run → walk", looping(run), 0.2, looping(walk)),
        ("walk → idle", looping(walk), 0.6, looping(idle)),
        ("walk → jump", looping(walk), 0.45, Playing::once(jump)),
        ("jump → walk", Playing::once(jump), 0.55, looping(walk)),
    ]
}

/// One run of a transition over 0.3 s: its joints' world positions a frame, and the switch
/// frame.
type Run = (Vec<Vec<Vec3>>, usize);

/// `from` played from `start` for half a second, then `to` from `to_start` by `mode`.
fn run(
    skeleton: &Skeleton,
    (from, start): (Playing, f32),
    (to, to_start): (Playing, f32),
    mode: TransitionMode,
    fps: f32,
) -> Run {
    play(
        skeleton,
        &Transition {
            from,
            from_start: start,
            before: 0.5,
            to,
            to_start,
            mode,
            duration: 0.3,
            after: 0.6,
            fps,
        },
    )
}

/// The figures of a cut, a crossfade and an inertialization of the transition `measure`
/// plays (by mode, at 60 fps), printed under `name`; asserts the inertialization changes no
/// joint's velocity across the switch by more than a tenth of what the cut does.
fn compare(
    name: &str,
    measure: impl Fn(TransitionMode, f32) -> Run,
    feet: &[usize],
) -> [Figures; 3] {
    let [cut, fade, inertial] = MODES.map(|mode| {
        let (positions, switch) = measure(mode, 60.0);
        figures(&positions, switch, 60.0, 0.3, feet)
    });
    let all = [cut, fade, inertial];
    eprintln!("{}", figures_line(name, &all));
    assert!(
        inertial.velocity_jump <= 0.1 * cut.velocity_jump,
        "{name}: inertialization changes a velocity by {}, the cut by {}",
        inertial.velocity_jump,
        cut.velocity_jump
    );
    all
}

/// [`compare`] of looping `from`, 0.4 s in, switched to looping `to` from its start.
fn compare_loops(
    name: &str,
    skeleton: &Skeleton,
    (from, to): (&KeyframeClip, &KeyframeClip),
    feet: &[usize],
) -> [Figures; 3] {
    let (from, to) = (Playing::looping(from), Playing::looping(to));
    compare(
        name,
        |mode, fps| run(skeleton, (from, 0.4), (to, 0.0), mode, fps),
        feet,
    )
}

/// How far apart (m) any joint is between the inertialization `measure` plays at 30 and at
/// 60 frames a second, at the times both show.
fn frame_rate_gap(measure: impl Fn(TransitionMode, f32) -> Run) -> f32 {
    let (slow, slow_switch) = measure(TransitionMode::Inertialize, 30.0);
    let (fast, fast_switch) = measure(TransitionMode::Inertialize, 60.0);
    slow.iter()
        .enumerate()
        .skip(slow_switch)
        .flat_map(|(k, frame)| {
            let same = &fast[fast_switch + 2 * (k - slow_switch)];
            frame.iter().zip(same).map(|(a, b)| a.distance(*b))
        })
        .fold(0.0, f32::max)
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
        let measure = |mode, fps| run(&skeleton, (from, start), (to, 0.0), mode, fps);
        let [cut, ..] = compare(name, measure, &feet);
        assert!(
            cut.velocity_jump > 1.0,
            "{name}: a cut pops ({} m/s)",
            cut.velocity_jump
        );
    }
}

#[test]
fn inertialization_gives_the_same_motion_at_30_and_60_frames_a_second() {
    let skeleton = actor();
    let clips = [IDLE, WALK, RUN, JUMP].map(load);
    for (name, from, start, to) in cases(&clips) {
        let worst = frame_rate_gap(|mode, fps| run(&skeleton, (from, start), (to, 0.0), mode, fps));
        eprintln!("{name}: 30 against 60 fps, {:.3} mm at worst", worst * 1e3);
        assert!(worst < 1e-3, "{name}: {worst} m apart");
    }
}

/// The Fox's Survey, Walk and Run (in place: no root motion), switched each way.
#[test]
fn on_the_fox_inertialization_keeps_velocities_across_its_switches_too() {
    use bevy_quat_anim_workspace::crowd::fox_states_for_test;
    let Some((rig, [survey, walk, trot])) = fox_states_for_test() else {
        return;
    };
    let skeleton = rig.skeleton();
    let feet: Vec<usize> = (0..skeleton.names.len())
        .filter(|&j| skeleton.names[j].contains("Foot"))
        .collect();
    for (name, from, to) in [
        ("Survey → Walk", &survey, &walk),
        ("Walk → Run", &walk, &trot),
        ("Run → Walk", &trot, &walk),
        ("Walk → Survey", &walk, &survey),
    ] {
        compare_loops(name, &skeleton, (from, to), &feet);
    }
}

/// CesiumMan's walk to its rest pose and back: the rest is a clip with no tracks.
#[test]
fn on_cesium_man_inertialization_keeps_velocities_to_its_rest_and_back() {
    use bevy_quat_anim::import::gltf::clips_from_gltf;
    use bevy_quat_anim_workspace::crowd::fox_with;
    use bevy_quat_anim_workspace::data::CESIUM_MAN;
    let Some(path) = CESIUM_MAN.for_test() else {
        return;
    };
    let (rig, []) = fox_with(&path, []).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    let walk = clips_from_gltf(&bytes).unwrap().remove(0).1;
    let rest = KeyframeClip::new();
    let skeleton = rig.skeleton();
    for (name, from, to) in [("walk → rest", &walk, &rest), ("rest → walk", &rest, &walk)] {
        compare_loops(name, &skeleton, (from, to), &[]);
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
    let once = Playing::once(&take);
    let feet: Vec<usize> = (0..skeleton.names.len())
        .filter(|&j| skeleton.names[j].ends_with("Foot"))
        .collect();
    let measure = |mode, fps| run(&skeleton, (once, 1.5), (once, half + 0.5), mode, fps);
    compare("CMU halves", measure, &feet);
    let worst = frame_rate_gap(measure);
    assert!(worst < 1e-3, "{worst} m apart at 30 and 60 fps");
}
