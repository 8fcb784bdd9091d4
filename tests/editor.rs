//! The keyframe editor run by scripts, as `walking --edit CLIP --edit-script FILE --save OUT`
//! runs it: the saved files are what the tests read.

use bevy_quat_anim::KeyframeClip;
use bevy_quat_anim::debug::editor::{EditCommand, EditSession, run_script};
use bevy_quat_anim::quat_anim::pose::Affine3;
use bevy_quat_anim::quat_anim::{Quat, Vec3};
use bevy_quat_anim_workspace::editing::{actor_rig, open_for_script, run_edit_script};
use bevy_quat_anim_workspace::walking::{ASSETS, IDLE, WALK};
use std::path::{Path, PathBuf};

fn walk_path() -> PathBuf {
    Path::new(ASSETS).join(WALK)
}

fn walk_text() -> String {
    std::fs::read_to_string(walk_path()).expect("the walk clip is in the repository")
}

/// A fresh scratch folder for one test.
fn scratch(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("quat_anim_editor_{}_{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The walk edited by `script` through the command line's own function; the saved text.
fn edited(test: &str, script: &str) -> String {
    let dir = scratch(test);
    let (commands, out) = (dir.join("script.txt"), dir.join("out.qanim.ron"));
    std::fs::write(&commands, script).unwrap();
    run_edit_script(&walk_path(), &commands, Some(&out)).expect("the script runs");
    std::fs::read_to_string(out).unwrap()
}

/// The lines of `after` that differ from `before`'s, with line counts equal.
fn changed_lines(before: &str, after: &str) -> Vec<usize> {
    let (a, b): (Vec<&str>, Vec<&str>) = (before.lines().collect(), after.lines().collect());
    assert_eq!(a.len(), b.len(), "the edit added or removed lines");
    (0..a.len()).filter(|&i| a[i] != b[i]).collect()
}

/// The model-space transforms of `clip` (as authored) at `time` on the actor.
fn models_at(text: &str, time: f32) -> Vec<Affine3> {
    let rig = actor_rig().unwrap();
    let session = EditSession::open(text, "clip", rig.clone(), None).unwrap();
    let pose = session.pose_at(time);
    let mut models = Vec::new();
    rig.models(&pose, &mut models);
    models
}

#[test]
fn every_clip_saves_byte_for_byte_unedited() {
    let dir = scratch("round_trip");
    for entry in std::fs::read_dir(Path::new(ASSETS).join("clips")).unwrap() {
        let path = entry.unwrap().path();
        if !path.to_string_lossy().ends_with(".qanim.ron") {
            continue;
        }
        let out = dir.join("out.qanim.ron");
        std::fs::write(dir.join("save.txt"), "save\n").unwrap();
        run_edit_script(&path, &dir.join("save.txt"), Some(&out)).unwrap();
        assert_eq!(
            std::fs::read(&out).unwrap(),
            std::fs::read(&path).unwrap(),
            "{} changed on a save with no edit",
            path.display()
        );
    }
}

#[test]
fn an_edit_changes_only_the_line_it_touched() {
    let before = walk_text();
    // 0.25 s is a key of every track: the arm's key there is rewritten, in its Euler order.
    let after = edited(
        "one_line",
        "time 0.25\nselect l_upper_arm\nrotate x 20\nset-key\n",
    );
    let lines = changed_lines(&before, &after);
    assert_eq!(lines.len(), 1, "{lines:?}");
    let line = after.lines().nth(lines[0]).unwrap();
    assert!(
        line.trim_start()
            .starts_with("Euler(order: ZYX, degrees: ("),
        "{line}"
    );
    // ZYX is qz·qy·qx: a turn about the joint's own x adds to the last angle.
    let old = before.lines().nth(lines[0]).unwrap();
    let last = |l: &str| -> f32 {
        let inner = l.rsplit_once('(').unwrap().1;
        inner
            .split(')')
            .next()
            .unwrap()
            .split(',')
            .nth(2)
            .unwrap()
            .trim()
            .parse()
            .unwrap()
    };
    assert!(
        (last(line) - last(old) - 20.0).abs() < 2e-3,
        "{old} -> {line}"
    );

    // Between keys, the key is inserted: its time in the times line, one new line.
    let inserted = edited(
        "inserted",
        "time 0.1\nselect l_upper_arm\nrotate x 20\nset-key\n",
    );
    let (a, b): (Vec<&str>, Vec<&str>) = (before.lines().collect(), inserted.lines().collect());
    assert_eq!(b.len(), a.len() + 1);
    let differing = a.iter().zip(&b).filter(|(x, y)| x != y).count();
    assert!(differing >= 1);
    assert!(
        inserted.contains("0.09375, 0.10000, 0.12500"),
        "the time goes in order"
    );
}

#[test]
fn undo_goes_back_to_the_original_bytes_and_redo_forward_again() {
    let script = "\
time 0.25
select l_upper_arm
rotate x 30
set-key
select r_forearm
set-rotation euler ZYX 10 0 -40
set-key
time 0.1
select head
set-rotation axis-angle 0 1 0 25
set-key
move-key l_upper_arm 0.25 0.27
delete-key all 0.5
set-interpolation spine Squad
mirror
set-key all
duration 1.2
add-marker wave 0.3
move-marker wave 0.35
rename-marker wave hello
root-motion none
";
    let mut session = open_for_script(&walk_path(), None).unwrap();
    run_script(&mut session, script).unwrap();
    let edited = session.document().text().to_owned();
    assert_ne!(edited, walk_text());
    assert!(session.is_dirty());
    let (undo_steps, _) = session.history_len();
    // Each of the 16 commands that change the pose or the clip is one step.
    assert_eq!(undo_steps, 16);
    for _ in 0..undo_steps {
        session.apply(&EditCommand::Undo).unwrap();
    }
    assert_eq!(
        session.document().text(),
        walk_text(),
        "undone to the bytes"
    );
    assert!(
        !session.is_dirty(),
        "back to the saved state, nothing unsaved"
    );
    assert!(
        session.apply(&EditCommand::Undo).is_err(),
        "nothing more to undo"
    );
    for _ in 0..undo_steps {
        session.apply(&EditCommand::Redo).unwrap();
    }
    assert_eq!(session.document().text(), edited);
}

#[test]
fn a_hundred_and_more_undo_steps() {
    let mut session = open_for_script(&walk_path(), None).unwrap();
    let mut script = String::from("time 0.25\nselect l_forearm\n");
    for _ in 0..120 {
        script.push_str("rotate z 1\nset-key\n");
    }
    run_script(&mut session, &script).unwrap();
    assert_eq!(session.history_len().0, 240);
    for _ in 0..240 {
        session.apply(&EditCommand::Undo).unwrap();
    }
    assert_eq!(session.document().text(), walk_text());
}

#[test]
fn a_mirrored_pose_is_the_other_side_reflected() {
    let saved = edited("mirror", "time 0.2\nmirror\nset-key all\n");
    let rig = actor_rig().unwrap();
    let (before, after) = (models_at(&walk_text(), 0.2), models_at(&saved, 0.2));
    let mirror = rig.mirror();
    let mut moved = 0.0f32;
    for j in 0..rig.len() {
        let c = mirror.counterpart(j);
        let expected = mirror.reflect_vector(before[c].translation);
        let got = after[j].translation;
        // Keys are written to 0.001° and 0.1 mm.
        assert!(
            (got - expected).length() < 1e-3,
            "{}: {got:?}, the reflection of {}'s {expected:?}",
            rig.name(j),
            rig.name(c)
        );
        moved = moved.max((got - before[j].translation).length());
    }
    assert!(moved > 0.05, "the mirror changed the pose ({moved} m)");
    // The walk's second step is its first mirrored: 0.2 s mirrored is 0.7 s, less the half
    // stride the body travels forward (+x) in between.
    let later = models_at(&walk_text(), 0.7);
    let root = |m: &[Affine3]| m[0].translation;
    let travel = root(&later) - root(&after);
    for j in 0..rig.len() {
        let offset = later[j].translation - after[j].translation - travel;
        assert!(offset.length() < 0.01, "{}: {offset:?}", rig.name(j));
    }
}

#[test]
fn a_pinned_foot_stays_within_a_millimetre_while_the_hips_move() {
    let saved = edited(
        "pin",
        "time 0.25\npin left\nselect pelvis\ntranslate 0 -0.06 0.03\nrotate y 12 world\nrotate z -8\nset-key\n",
    );
    let rig = actor_rig().unwrap();
    let foot = rig.index_of("l_foot").unwrap();
    let other = rig.index_of("r_foot").unwrap();
    let (before, after) = (models_at(&walk_text(), 0.25), models_at(&saved, 0.25));
    let drift = (after[foot].translation - before[foot].translation).length();
    assert!(drift < 1e-3, "the pinned ankle moved {drift} m");
    let turn = after[foot]
        .rotation()
        .angle_between(before[foot].rotation());
    assert!(turn < 1e-3, "the pinned foot turned {turn} rad");
    let hips = (after[0].translation - before[0].translation).length();
    assert!(hips > 0.06, "the hips moved {hips} m");
    let free = (after[other].translation - before[other].translation).length();
    assert!(
        free > 0.03,
        "the unpinned foot went with the hips ({free} m)"
    );
    // Keyed: the legs' joints have their new keys in the file.
    assert_ne!(
        changed_lines(&walk_text(), &saved).len(),
        1,
        "more than the pelvis was keyed"
    );
}

#[test]
fn bad_input_is_refused_with_a_message_and_the_edits_stay() {
    let mut session = open_for_script(&walk_path(), None).unwrap();
    run_script(
        &mut session,
        "time 0.25\nselect l_forearm\nrotate z 10\nset-key\n",
    )
    .unwrap();
    let text = session.document().text().to_owned();
    let error = session
        .save_to(Path::new("/nonexistent/folder/walk.qanim.ron"))
        .unwrap_err()
        .to_string();
    assert!(
        error.contains("/nonexistent/folder/walk.qanim.ron"),
        "{error}"
    );
    assert!(session.is_dirty(), "still unsaved");
    assert_eq!(session.document().text(), text, "the edits stay");
    let dir = scratch("bad");
    session.save_to(&dir.join("ok.qanim.ron")).unwrap();
    assert!(!session.is_dirty());
    assert!(
        std::fs::read_dir(&dir).unwrap().count() == 1,
        "no temporary file left"
    );

    for (script, says) in [
        ("select nobody\n", "no joint \"nobody\""),
        ("rotate x 10\n", "no joint is selected"),
        (
            "time 0.25\nselect spine\ntranslate 0 1 0\n",
            "does not translate",
        ),
        ("move-key spine 0.25 2.5\n", "outside the clip"),
        ("set-interpolation spine Wobbly\n", "not an interpolation"),
        ("duration -1\n", "invalid"),
        (
            "select head\nset-rotation quat 0 0 0 0\n",
            "is not a rotation",
        ),
        ("time x\n", "is not a number"),
    ] {
        let mut session = open_for_script(&walk_path(), None).unwrap();
        let error = run_script(&mut session, script).unwrap_err();
        assert!(error.contains(says), "{script:?}: {error}");
        assert!(error.starts_with("line "), "{error}");
        assert_eq!(
            session.document().text(),
            walk_text(),
            "{script:?} changed the clip"
        );
    }
}

#[test]
fn the_edited_clip_plays() {
    let saved = edited(
        "plays",
        "time 0.25\nselect r_upper_arm\nrotate x -60\nset-key all\n",
    );
    let clip = KeyframeClip::from_ron_str(&saved, "saved").unwrap();
    let arm = clip.track("r_upper_arm").unwrap();
    let original = KeyframeClip::from_ron_str(&walk_text(), "walk").unwrap();
    let was = original.track("r_upper_arm").unwrap().rotation.sample(0.25);
    let now = arm.rotation.sample(0.25);
    let expected = was * Quat::from_axis_angle(Vec3::X, -60f32.to_radians());
    assert!(now.angle_between(expected) < 1e-4);
    assert_eq!(clip.duration(), original.duration());
}

#[test]
fn the_readme_wave_raises_the_right_hand_over_the_head() {
    let dir = scratch("wave");
    let idle = Path::new(ASSETS).join(IDLE);
    let out = dir.join("wave.qanim.ron");
    let script = Path::new(ASSETS).join("edits/wave.edit");
    run_edit_script(&idle, &script, Some(&out)).expect("the README's script runs");
    let (before, after) = (
        std::fs::read_to_string(&idle).unwrap(),
        std::fs::read_to_string(&out).unwrap(),
    );
    let rig = actor_rig().unwrap();
    let [hand, head, other] = ["r_hand", "head", "l_hand"].map(|n| rig.index_of(n).unwrap());
    for time in [1.0, 1.5, 2.0] {
        let was = models_at(&before, time);
        let now = models_at(&after, time);
        assert!(
            was[hand].translation.y < was[head].translation.y,
            "at rest, {time} s"
        );
        assert!(
            now[hand].translation.y > now[head].translation.y,
            "the hand is over the head at {time} s"
        );
        let still = (now[other].translation - was[other].translation).length();
        assert!(still < 1e-4, "the left hand stays ({still} m at {time} s)");
    }
    // Outside the wave the arm hangs as the idle had it.
    let (was, now) = (models_at(&before, 0.5), models_at(&after, 0.5));
    assert!((now[hand].translation - was[hand].translation).length() < 1e-4);
    assert!(after.contains("            interpolation: Squad,\n"));
}
