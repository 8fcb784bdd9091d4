//! The walking actor's headless run: a walk, not a slide.

use bevy::prelude::*;
use bevy_quat_anim::prelude::*;
use bevy_quat_anim_workspace::gait::{self, FOOT_FLAT, HEEL_OFF, PERIOD, STRIDE, TOE_OFF};
use bevy_quat_anim_workspace::walking::{
    ASSETS, Actor, FrameRecord, IDLE, SKELETON, WALK, headless_app, run_headless,
};

const FPS: usize = 60;

fn records() -> Vec<FrameRecord> {
    // Two and a half cycles.
    run_headless(FPS * 5 / 2).expect("the headless walk runs")
}

/// The phase of a leg's cycle (0 = heel strike) at clock time `t`.
fn phase(t: f32, offset: f64) -> f64 {
    let c = t as f64 / PERIOD + offset;
    c - c.floor()
}

/// The largest distance any point strays from where it was at the start of each run of
/// consecutive frames for which `select` gives it.
fn worst_slide(records: &[FrameRecord], select: impl Fn(&FrameRecord) -> Option<Vec3>) -> f32 {
    let mut worst = 0.0f32;
    let mut anchor: Option<Vec3> = None;
    for r in records {
        match (select(r), anchor) {
            (Some(p), None) => anchor = Some(p),
            (Some(p), Some(a)) => worst = worst.max(p.distance(a)),
            (None, _) => anchor = None,
        }
    }
    worst
}

#[test]
fn planted_feet_do_not_slide() {
    let records = records();
    for (side, offset) in [("left", 0.0), ("right", 0.5)] {
        let foot = |r: &FrameRecord| {
            if side == "left" {
                (r.left_foot, r.left_heel_toe)
            } else {
                (r.right_foot, r.right_heel_toe)
            }
        };
        let window = |r: &FrameRecord, from: f64, to: f64| {
            let p = phase(r.time, offset);
            // A frame's margin inside the window, so the phase boundaries are not sampled twice.
            p > from + 1e-3 && p < to - 1e-3
        };
        let flat = worst_slide(&records, |r| {
            window(r, FOOT_FLAT, HEEL_OFF).then(|| foot(r).0)
        });
        let heel = worst_slide(&records, |r| {
            window(r, 0.0, FOOT_FLAT).then(|| foot(r).1[0])
        });
        let toe = worst_slide(&records, |r| {
            window(r, HEEL_OFF, TOE_OFF).then(|| foot(r).1[1])
        });
        println!(
            "{side}: ankle slide while flat {flat:.4} m, heel while rocking on it {heel:.4} m, toe {toe:.4} m"
        );
        assert!(
            flat < 0.02,
            "{side} ankle slides {flat} m while the foot is flat"
        );
        assert!(heel < 0.02, "{side} heel slides {heel} m at heel strike");
        assert!(
            toe < 0.02,
            "{side} toe slides {toe} m while rolling over it"
        );
        // The stance windows were sampled at all.
        assert!(
            records
                .iter()
                .filter(|r| window(r, FOOT_FLAT, HEEL_OFF))
                .count()
                > 30
        );
    }
}

#[test]
fn the_root_advances_one_stride_per_cycle_and_the_loop_is_seamless() {
    let records = records();
    for k in 0..records.len() - FPS {
        let (a, b) = (&records[k], &records[k + FPS]);
        let advance = b.root.x - a.root.x;
        assert!(
            (advance - STRIDE as f32).abs() < 1e-3,
            "frame {k}: advanced {advance} m in one cycle"
        );
        assert!(
            (b.time - a.time).abs() < 1e-4,
            "frame {k}: the clock is periodic"
        );
        // The pose one period later is the same, relative to the root.
        for (pa, pb) in [(a.left_foot, b.left_foot), (a.right_foot, b.right_foot)] {
            assert!(
                ((pb - b.root) - (pa - a.root)).length() < 1e-4,
                "frame {k}: pose differs after one period"
            );
        }
    }
    // The loop closes in the data: every track ends where it starts.
    let text = std::fs::read_to_string(format!("{ASSETS}/{WALK}")).unwrap();
    let clip = KeyframeClip::from_ron_str(&text, WALK).unwrap();
    assert_eq!(clip.duration(), PERIOD as f32);
    for (name, track) in clip.tracks() {
        let (first, last) = (
            track.rotation.sample(0.0),
            track.rotation.sample(clip.duration()),
        );
        assert!(first.angle_between(last) < 1e-6, "{name} does not loop");
    }
}

#[test]
fn feet_stay_above_the_ground() {
    let records = records();
    let lowest = records
        .iter()
        .flat_map(|r| {
            [
                r.left_foot,
                r.right_foot,
                r.left_heel_toe[0],
                r.left_heel_toe[1],
                r.right_heel_toe[0],
                r.right_heel_toe[1],
            ]
        })
        .map(|p| p.y)
        .fold(f32::INFINITY, f32::min);
    println!("lowest foot point: {lowest:.4} m");
    assert!(lowest > -0.01, "a foot goes {lowest} m into the ground");
    assert!(
        lowest < 0.01,
        "the feet should touch the ground, lowest is {lowest} m"
    );
}

#[test]
fn the_headless_line_format_is_as_documented() {
    let records = run_headless(2).unwrap();
    let line = records[0].to_string();
    assert!(line.starts_with("t=0.0"), "{line}");
    for field in [" root=(", " left_foot=(", " right_foot=("] {
        assert!(line.contains(field), "{line}");
    }
    assert_eq!(line.matches(", ").count(), 6, "{line}");
}

#[test]
fn the_clip_files_are_what_the_gait_model_writes() {
    let path = format!("{ASSETS}/{SKELETON}");
    let skeleton =
        SkeletonDesc::from_ron_str(&std::fs::read_to_string(&path).unwrap(), &path).unwrap();
    assert!(skeleton.joints.len() >= 15);
    let (walk, miss) = gait::walk_clip(&skeleton);
    assert!(miss < 1e-4, "IK misses by {miss} m");
    assert_eq!(
        std::fs::read_to_string(format!("{ASSETS}/{WALK}")).unwrap(),
        walk,
        "run `cargo run --example author_clips`"
    );
    assert_eq!(
        std::fs::read_to_string(format!("{ASSETS}/{IDLE}")).unwrap(),
        gait::idle_clip(&skeleton)
    );
}

#[test]
fn the_wave_layer_raises_the_right_hand_over_the_head_and_leaves_the_legs_walking() {
    let mut app = headless_app();
    let joint = |app: &mut App, name: &str| {
        let world = app.world_mut();
        let mut joints = world.query::<(Entity, &Joint, &PoseSlot)>();
        joints
            .iter(world)
            .find(|(_, j, slot)| j.name == name && slot.is_bound())
            .map(|(e, ..)| e)
    };
    for _ in 0..2000 {
        app.update();
        if joint(&mut app, "l_foot").is_some() {
            break;
        }
    }
    let [hand, head, foot] = ["r_hand", "head", "r_foot"].map(|n| joint(&mut app, n).unwrap());
    let height =
        |app: &App, e: Entity| app.world().get::<GlobalTransform>(e).unwrap().translation();
    let mut actors = app.world_mut().query_filtered::<Entity, With<Actor>>();
    let actor = actors.single(app.world()).unwrap();
    app.update();
    assert!(
        height(&app, hand).y < height(&app, head).y,
        "at weight 0 the hand hangs"
    );
    let still_foot = height(&app, foot);
    // The same frame again with the wave at full weight: only the arm moves.
    app.world_mut()
        .get_mut::<AnimationClock>(actor)
        .unwrap()
        .paused = true;
    app.world_mut().get_mut::<PlayClip>(actor).unwrap().layers[0].weight = 1.0;
    app.update();
    app.update();
    assert!(
        height(&app, hand).y > height(&app, head).y + 0.2,
        "the hand waves above the head: {} vs {}",
        height(&app, hand),
        height(&app, head)
    );
    assert!(
        height(&app, foot).distance(still_foot) < 1e-5,
        "the legs walk on"
    );
}
