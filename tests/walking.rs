//! The walking actor's headless run: a walk, not a slide.

use bevy::prelude::*;
use bevy_quat_anim::prelude::*;
use bevy_quat_anim_workspace::gait::{self, FOOT_FLAT, HEEL_OFF, PERIOD, STRIDE, TOE_OFF};
use bevy_quat_anim_workspace::walking::{
    ASSETS, Actor, FrameRecord, Ground, IDLE, JUMP, LOCOMOTION, Plan, RUN, SKELETON, WALK,
    WaveClip, headless_app, machine_runs, run_headless, run_headless_from, run_headless_scripted,
    run_headless_steered, wave,
};

const FPS: usize = 60;

fn records() -> Vec<FrameRecord> {
    // Two and a half cycles.
    run_headless(FPS * 5 / 2, Ground::Flat).expect("the headless walk runs")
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
    let records = run_headless(2, Ground::Flat).unwrap();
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
    for (file, (text, miss)) in [
        (WALK, gait::walk_clip(&skeleton)),
        (RUN, gait::run_clip(&skeleton)),
        (JUMP, gait::jump_clip(&skeleton)),
    ] {
        assert!(miss < 1e-4, "{file}: IK misses by {miss} m");
        assert_eq!(
            std::fs::read_to_string(format!("{ASSETS}/{file}")).unwrap(),
            text,
            "run `cargo run --example author_clips`"
        );
    }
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
        let world = app.world_mut();
        let mut machines = world.query::<&PlayStateMachine>();
        let moving = machines.iter(world).any(machine_runs);
        if moving && joint(&mut app, "l_foot").is_some() {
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
    // The wave: the layer masked to the arm (the locomotion's layers are under it).
    let mut play = app.world_mut().get_mut::<PlayClip>(actor).unwrap();
    let wave = play.layers.iter_mut().find(|l| l.mask.is_some()).unwrap();
    wave.weight = 1.0;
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

/// The stances of a foot: runs of at least 5 frames in which its ankle is within 1 cm of its
/// lowest height (above the ground under it).
fn stances(heights: &[f32]) -> Vec<std::ops::Range<usize>> {
    bevy_quat_anim::quat_anim::retarget::stances(heights, 0.01, 5)
}

/// Per foot (left, right): the ankle's height above the ground under it, each frame.
fn clearances(records: &[FrameRecord]) -> [Vec<f32>; 2] {
    let ground = |r: &FrameRecord, i: usize| r.ground.map_or(0.0, |g| g[i]);
    [
        records
            .iter()
            .map(|r| r.left_foot.y - ground(r, 0))
            .collect(),
        records
            .iter()
            .map(|r| r.right_foot.y - ground(r, 1))
            .collect(),
    ]
}

/// The worst stance slide (horizontal), the highest and the lowest stance clearance per foot.
fn stance_figures(records: &[FrameRecord]) -> [(f32, f32, f32); 2] {
    let feet = clearances(records);
    [0, 1].map(|side| {
        let at = |i: usize| {
            let r = &records[i];
            if side == 0 { r.left_foot } else { r.right_foot }
        };
        let mut slide = 0.0f32;
        let (mut high, mut low) = (f32::NEG_INFINITY, f32::INFINITY);
        for stance in stances(&feet[side]) {
            let first = at(stance.start);
            for i in stance.clone() {
                let d = at(i) - first;
                slide = slide.max(Vec3::new(d.x, 0.0, d.z).length());
                high = high.max(feet[side][i]);
                low = low.min(feet[side][i]);
            }
        }
        (slide, high, low)
    })
}

#[test]
fn on_the_terrain_placed_feet_stand_as_on_flat_ground_and_unplaced_ones_do_not() {
    let frames = 600; // ten seconds: ten metres, over the slope and every step
    let flat = run_headless(frames, Ground::Flat).unwrap();
    let placed = run_headless(
        frames,
        Ground::Terrain {
            foot_placement: true,
        },
    )
    .unwrap();
    let unplaced = run_headless(
        frames,
        Ground::Terrain {
            foot_placement: false,
        },
    )
    .unwrap();
    assert!(placed.last().unwrap().root.x > 9.0, "walked across");
    let [flat_l, flat_r] = stance_figures(&flat);
    let [placed_l, placed_r] = stance_figures(&placed);
    for (flat, placed, side) in [(flat_l, placed_l, "left"), (flat_r, placed_r, "right")] {
        eprintln!(
            "{side}: flat slide {:.4} clearance {:.4}..{:.4}; placed slide {:.4} clearance {:.4}..{:.4}",
            flat.0, flat.2, flat.1, placed.0, placed.2, placed.1
        );
        assert!(
            placed.0 < 0.02,
            "{side} foot slides {} m in a stance",
            placed.0
        );
        assert!(
            (placed.1 - flat.1).abs() < 0.01 && (placed.2 - flat.2).abs() < 0.01,
            "{side}: stance clearance {placed:?} vs flat {flat:?}"
        );
    }
    // Nothing below the surface: no ankle lower than on flat ground.
    let lowest = |records: &[FrameRecord]| {
        clearances(records)
            .iter()
            .flatten()
            .copied()
            .fold(f32::INFINITY, f32::min)
    };
    assert!(
        lowest(&placed) > lowest(&flat) - 0.01,
        "{} vs {}",
        lowest(&placed),
        lowest(&flat)
    );
    // Without foot placement the same walk, in the same stances, floats over lower ground and
    // sinks into higher ground: its ankles' clearance against the placed ones'.
    let (on, off) = (clearances(&placed), clearances(&unplaced));
    let (mut float, mut sink) = (0.0f32, 0.0f32);
    for side in 0..2 {
        for stance in stances(&on[side]) {
            for i in stance {
                float = float.max(off[side][i] - on[side][i]);
                sink = sink.min(off[side][i] - on[side][i]);
            }
        }
    }
    eprintln!(
        "in stance, foot placement off: floating up to {float:.3} m, sinking up to {:.3} m",
        -sink
    );
    assert!(
        float > 0.05 && sink < -0.05,
        "without placement: float {float}, sink {sink}"
    );
}

/// A steered headless run's figures: the root's mean speed (its path's length over the
/// time), the worst stance slide of either foot, and the number of stances measured.
fn steered(frames: usize, plan: Plan) -> (f32, f32, usize) {
    let records = run_headless_steered(frames, Ground::Flat, plan).expect("the run runs");
    let path: f32 = records
        .windows(2)
        .map(|w| (w[1].root - w[0].root).length())
        .sum();
    let mean = path / ((records.len() - 1) as f32 / FPS as f32);
    let feet = clearances(&records);
    let count = stances(&feet[0]).len() + stances(&feet[1]).len();
    let [left, right] = stance_figures(&records);
    (mean, left.0.max(right.0), count)
}

#[test]
fn steered_at_any_speed_the_root_keeps_the_pace_and_planted_feet_stay() {
    let mut report = Vec::new();
    for speed in [0.5f32, 1.0, 1.5, 2.0, 2.5, 3.0] {
        let plan = Plan {
            speed: (speed, speed),
            turn_degrees: 0.0,
            ..Plan::default()
        };
        let (mean, slide, count) = steered(240, plan);
        report.push(format!(
            "{speed} m/s: mean {mean:.3} m/s, worst stance slide {:.2} cm over {count} stances",
            slide * 100.0
        ));
        assert!(
            (mean - speed).abs() < 0.05 * speed,
            "{speed}: mean speed {mean}"
        );
        assert!(slide < 0.02, "{speed}: a planted foot slides {slide} m");
        assert!(count >= 4, "{speed}: {count} stances");
    }
    // A ramp from 0.3 to 3 m/s over 10 s: the mean is the ramp's.
    let ramp = Plan {
        speed: (0.3, 3.0),
        turn_degrees: 0.0,
        ..Plan::default()
    };
    let (mean, slide, count) = steered(600, ramp);
    report.push(format!(
        "ramp 0.3 -> 3 m/s: mean {mean:.3} m/s, worst slide {:.2} cm over {count} stances",
        slide * 100.0
    ));
    assert!((mean - 1.65).abs() < 0.05 * 1.65, "ramp: mean speed {mean}");
    assert!(slide < 0.02, "ramp: a planted foot slides {slide} m");
    // Walking at 1 m/s, turning left at 45°/s.
    let turning = Plan {
        speed: (1.0, 1.0),
        turn_degrees: 45.0,
        ..Plan::default()
    };
    let (mean, slide, count) = steered(480, turning);
    report.push(format!(
        "1 m/s turning 45°/s: mean {mean:.3} m/s, worst slide {:.2} cm over {count} stances",
        slide * 100.0
    ));
    assert!((mean - 1.0).abs() < 0.05, "turning: mean speed {mean}");
    assert!(slide < 0.02, "turning: a planted foot slides {slide} m");
    println!("{}", report.join("\n"));
}

#[test]
fn turning_turns_the_actor_at_the_rate_asked() {
    let plan = Plan {
        speed: (1.0, 1.0),
        turn_degrees: 45.0,
        ..Plan::default()
    };
    let records = run_headless_steered(241, Ground::Flat, plan).expect("the run runs");
    // Heading from the root's path over a second at the start and at the end, their
    // middles 3 s apart: 135° turned (left: +X towards −Z).
    let heading = |a: &FrameRecord, b: &FrameRecord| {
        let d = b.root - a.root;
        (-d.z).atan2(d.x)
    };
    let start = heading(&records[0], &records[60]);
    let end = heading(&records[180], &records[240]);
    let turned = (end - start).rem_euclid(std::f32::consts::TAU).to_degrees();
    assert!((turned - 135.0).abs() < 2.0, "turned {turned}°");
}

/// The same command prints the same bytes: the clocks start when the clips have loaded,
/// however long that takes, so two runs (each loading its assets afresh, on their own
/// threads) print the same lines from the first.
#[test]
fn headless_runs_are_deterministic() {
    let plan = Plan {
        speed: (1.0, 1.0),
        turn_degrees: 45.0,
        ..Plan::default()
    };
    let lines = || -> Vec<String> {
        run_headless_steered(90, Ground::Flat, plan)
            .expect("the headless walk runs")
            .iter()
            .map(ToString::to_string)
            .collect()
    };
    let first = lines();
    for _ in 0..2 {
        assert_eq!(lines(), first, "a second run printed other lines");
    }
    // Each run starts at the same frame of the locomotion: one step in.
    assert!(first[0].starts_with("t=0.0333 "), "{}", first[0]);
}

/// A blend space naming a clip file that does not exist stops the run with an error naming
/// that file and the line of the blend space that names it.
#[test]
fn a_missing_clip_is_named_with_the_line_that_names_it() {
    let dir = std::env::temp_dir().join(format!("walking-missing-clip-{}", std::process::id()));
    let clips = dir.join("clips");
    let skeletons = dir.join("skeletons");
    std::fs::create_dir_all(&clips).unwrap();
    std::fs::create_dir_all(&skeletons).unwrap();
    let assets = std::path::Path::new(ASSETS);
    for file in [WALK, IDLE, RUN, SKELETON] {
        std::fs::copy(assets.join(file), dir.join(file)).unwrap();
    }
    let space = std::fs::read_to_string(assets.join(LOCOMOTION)).unwrap();
    assert!(space.contains("\"walk.qanim.ron\""), "{space}");
    std::fs::write(
        dir.join(LOCOMOTION),
        space.replace("\"walk.qanim.ron\"", "\"wlak.qanim.ron\""),
    )
    .unwrap();
    let line = space
        .lines()
        .position(|l| l.contains("\"walk.qanim.ron\""))
        .unwrap()
        + 1;
    let error = run_headless_from(dir.to_str().unwrap(), 10, Ground::Flat, Plan::default())
        .expect_err("a missing clip stops the run");
    let expected = format!("clips/locomotion.blend.ron:{line}:");
    assert!(error.starts_with(&expected), "{error}");
    assert!(
        error.contains("wlak.qanim.ron") && !error.contains('\n'),
        "{error}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_actors_state_machine_walks_it_off_when_the_speed_rises_and_stands_it_when_it_falls() {
    use bevy::time::TimeUpdateStrategy;
    let mut app = App::new();
    app.add_plugins((
        MinimalPlugins,
        AssetPlugin {
            file_path: ASSETS.to_owned(),
            ..default()
        },
        TransformPlugin,
        QuatAnimPlugin,
    ))
    .insert_resource(TimeUpdateStrategy::ManualDuration(
        std::time::Duration::from_secs_f64(1.0 / 60.0),
    ));
    let server = app.world().resource::<AssetServer>().clone();
    let skeleton: Handle<SkeletonDesc> = server.load(SKELETON);
    let idle: Handle<KeyframeClip> = server.load(IDLE);
    let machine: Handle<AnimationStateMachine> = server.load("states/actor.states.ron");
    for _ in 0..2000 {
        app.update();
        let loaded = |id: bevy::asset::UntypedAssetId| {
            server.recursive_dependency_load_state(id).is_loaded()
        };
        if [
            skeleton.id().untyped(),
            idle.id().untyped(),
            machine.id().untyped(),
        ]
        .into_iter()
        .all(loaded)
        {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(1));
    }
    let desc = app
        .world()
        .resource::<Assets<SkeletonDesc>>()
        .get(&skeleton)
        .unwrap()
        .clone();
    let root = app
        .world_mut()
        .spawn((
            PlayClip::new(idle),
            PlayStateMachine::new(machine),
            Transform::default(),
        ))
        .id();
    desc.spawn(&mut app.world_mut().commands(), root);
    app.world_mut().flush();
    let state = |app: &App| app.world().get::<PlayStateMachine>(root).unwrap().state();
    let at = |app: &App| app.world().get::<Transform>(root).unwrap().translation;
    for _ in 0..30 {
        app.update();
    }
    assert_eq!(state(&app).as_deref(), Some("idle"));
    let start = at(&app);
    app.world_mut()
        .get_mut::<PlayStateMachine>(root)
        .unwrap()
        .set_float("speed", 1.0);
    for _ in 0..120 {
        app.update();
    }
    assert_eq!(state(&app).as_deref(), Some("locomotion"));
    // Two seconds at 1 m/s, the first 0.3 s blending out of the idle.
    let walked = at(&app).distance(start);
    assert!((1.6..2.05).contains(&walked), "{walked}");
    app.world_mut()
        .get_mut::<PlayStateMachine>(root)
        .unwrap()
        .set_float("speed", 0.0);
    for _ in 0..60 {
        app.update();
    }
    assert_eq!(state(&app).as_deref(), Some("idle"));
}

#[test]
fn a_script_steers_the_actor_and_sets_its_machine_the_same_bytes_every_run() {
    use bevy_quat_anim_workspace::script::Script;
    let script = Script::parse("0:speed=1;2:speed=2.5;4:speed=0").unwrap();
    let run = || run_headless_scripted(6 * FPS, Ground::Flat, Plan::default(), &script).unwrap();
    let records = run();
    let speed_over = |from: usize, to: usize| {
        (records[to].root - records[from].root).length() / ((to - from) as f32 / FPS as f32)
    };
    // A second into each stretch, the root keeps each speed asked.
    assert!((speed_over(FPS / 2, 2 * FPS - 1) - 1.0).abs() < 0.05);
    assert!((speed_over(3 * FPS, 4 * FPS - 1) - 2.5).abs() < 0.1);
    assert!(speed_over(5 * FPS, 6 * FPS - 1) < 1e-3, "standing");
    assert_eq!(records[FPS].state.as_deref(), Some("locomotion"));
    assert_eq!(records.last().unwrap().state.as_deref(), Some("idle"));
    let lines = |r: &[FrameRecord]| r.iter().map(ToString::to_string).collect::<Vec<_>>();
    assert_eq!(
        lines(&records),
        lines(&run()),
        "the same script, the same lines"
    );
    assert!(lines(&records)[0].ends_with(" state=locomotion"));
    // A cue the machine has no parameter for stops the run, named.
    let wrong = Script::parse("0.5:fly").unwrap();
    let error = run_headless_scripted(FPS, Ground::Flat, Plan::default(), &wrong).unwrap_err();
    assert!(
        error.contains("0.5:fly") && error.contains("no such parameter"),
        "{error}"
    );
}

#[test]
fn the_wave_one_shot_raises_the_hand_once_over_the_walk_and_lets_it_down() {
    let mut app = headless_app();
    let joint = |app: &mut App, name: &str| {
        let world = app.world_mut();
        let mut joints = world.query::<(Entity, &Joint)>();
        joints
            .iter(world)
            .find(|(_, j)| j.name == name)
            .map(|(e, _)| e)
    };
    for _ in 0..2000 {
        app.update();
        let world = app.world_mut();
        let mut machines = world.query::<&PlayStateMachine>();
        if machines.iter(world).any(machine_runs) && joint(&mut app, "r_hand").is_some() {
            break;
        }
    }
    let [hand, head] = ["r_hand", "head"].map(|n| joint(&mut app, n).unwrap());
    let above = |app: &App| {
        let y = |e: Entity| {
            app.world()
                .get::<GlobalTransform>(e)
                .unwrap()
                .translation()
                .y
        };
        y(hand) > y(head)
    };
    for _ in 0..10 {
        app.update();
    }
    assert!(!above(&app), "the hand hangs while walking");
    let mut actors = app
        .world_mut()
        .query_filtered::<(&mut PlayStateMachine, &WaveClip), With<Actor>>();
    let (mut machine, clip) = actors.single_mut(app.world_mut()).unwrap();
    let clip = clip.clone();
    wave(&mut machine, &clip);
    let mut raised = 0;
    for _ in 0..90 {
        app.update();
        raised += usize::from(above(&app));
    }
    // Up for most of its second (blended in over 0.25 s, out over 0.3 s), then down again.
    assert!((25..60).contains(&raised), "{raised} frames above the head");
    assert!(!above(&app), "the hand is down again");
}

#[test]
fn the_jsonl_form_holds_every_joint_and_the_state() {
    let records = run_headless(3, Ground::Flat).unwrap();
    let line = records[0].jsonl("");
    assert!(line.starts_with("{\"t\":"), "{line}");
    assert!(line.contains("\"state\":\"locomotion\""), "{line}");
    let root = records[0].root;
    assert!(line.contains(&format!(
        "\"root\":[{:.4},{:.4},{:.4}]",
        root.x, root.y, root.z
    )));
    assert_eq!(records[0].joints.len(), 19);
    for (name, at) in &records[0].joints {
        let expect = format!("\"{name}\":[{:.4},{:.4},{:.4}]", at.x, at.y, at.z);
        assert!(line.contains(&expect), "{expect} in {line}");
    }
    assert!(line.ends_with("]}}") && !line.contains('\n'));
    let parsed: serde_json::Value = serde_json::from_str(&line).expect("valid JSON");
    assert_eq!(parsed["joints"].as_object().map(|j| j.len()), Some(19));
    // A name that needs escaping stays one JSON string; no state falls back to the label.
    let mut odd = records[0].clone();
    odd.state = None;
    odd.joints = vec![("a\"b\\c".into(), Vec3::ZERO)];
    assert!(odd.jsonl("take").contains("\"state\":\"take\""));
    assert!(
        odd.jsonl("take")
            .contains(r#""a\"b\\c":[0.0000,0.0000,0.0000]"#)
    );
    let parsed: serde_json::Value = serde_json::from_str(&odd.jsonl("take")).unwrap();
    assert!(parsed["joints"].get("a\"b\\c").is_some());
}

/// Each joint's speed (m/s) from the frame before `i` to frame `i`, in the skeleton's order.
fn joint_speeds(records: &[FrameRecord], i: usize) -> Vec<f32> {
    records[i]
        .joints
        .iter()
        .zip(&records[i - 1].joints)
        .map(|((_, now), (_, before))| now.distance(*before) * FPS as f32)
        .collect()
}

#[test]
fn a_jump_from_the_walk_leaves_the_ground_lands_planted_and_walks_on_without_a_snap() {
    use bevy_quat_anim_workspace::script::Script;
    let trigger = 2.0;
    let script = Script::parse("0:speed=1;2:jump").unwrap();
    let run = || run_headless_scripted(5 * FPS, Ground::Flat, Plan::default(), &script).unwrap();
    let records = run();
    let jumping = |r: &FrameRecord| r.state.as_deref() == Some("jump");
    let first = records.iter().position(jumping).expect("the jump starts");
    let last = records.iter().rposition(jumping).unwrap();
    assert!(
        (records[first].elapsed - trigger - 1.0 / FPS as f32).abs() < 1e-4,
        "on the trigger's frame"
    );
    // The ankles' stance height: where a flat foot of the walk before the jump holds them.
    let stance = records[..first]
        .iter()
        .flat_map(|r| [r.left_foot.y, r.right_foot.y])
        .fold(f32::INFINITY, f32::min);
    let (peak, at) = records[first..=last]
        .iter()
        .map(|r| (r.left_foot.y.min(r.right_foot.y) - stance, r.elapsed))
        .fold(
            (f32::NEG_INFINITY, 0.0),
            |a, b| if b.0 > a.0 { b } else { a },
        );
    assert!(
        peak > 0.10,
        "both ankles {peak} m above their stance at best"
    );
    // Lands: both ankles back at their stance height after the peak, still in the jump.
    let landed = records[first..=last]
        .iter()
        .filter(|r| r.elapsed > at)
        .any(|r| (r.left_foot.y - stance).abs() < 0.005 && (r.right_foot.y - stance).abs() < 0.005);
    assert!(landed, "the feet come down");
    let back = records[last + 1..]
        .iter()
        .find(|r| r.state.as_deref() == Some("locomotion"))
        .expect("back to the walk");
    assert!(
        back.elapsed - trigger <= 1.5,
        "back in locomotion {} s after the trigger",
        back.elapsed - trigger
    );
    // The stances: before take-off (the toes, which stay down through the push) and after
    // touch-down (the heels), on the frames the jump plays alone, a frame or two clear of
    // the moments (the state's clock starts on the frame after the trigger's).
    let into = |r: &FrameRecord| r.elapsed - trigger;
    let alone = |r: &&FrameRecord| jumping(r) && r.transition.is_none();
    let before: Vec<FrameRecord> = records[first..=last]
        .iter()
        .filter(alone)
        .filter(|r| into(r) < gait::JUMP.take_off as f32 - 0.03)
        .cloned()
        .collect();
    let after: Vec<FrameRecord> = records[first..=last]
        .iter()
        .filter(alone)
        .filter(|r| into(r) > gait::JUMP.land as f32 + 0.03)
        .cloned()
        .collect();
    assert!(
        before.len() >= 10 && after.len() >= 10,
        "{} {}",
        before.len(),
        after.len()
    );
    for (name, stance, point) in [
        ("before take-off", &before, 1),
        ("after landing", &after, 0),
    ] {
        for (foot, pick) in [
            (
                "left",
                (|r: &FrameRecord| r.left_heel_toe) as fn(&FrameRecord) -> [Vec3; 2],
            ),
            ("right", |r: &FrameRecord| r.right_heel_toe),
        ] {
            let slide = worst_slide(stance, |r| Some(pick(r)[point]));
            assert!(slide < 0.02, "{foot} foot {name} slides {slide} m");
        }
    }
    // No snap: on every frame of a transition, no joint moves faster than 1.25 times the
    // fastest it moves in the clips the transitions join (the walk and the jump, each
    // playing alone).
    let frames = 1..records.len();
    let mut fastest = vec![0.0f32; records[0].joints.len()];
    for i in frames.clone().filter(|&i| {
        records[i].transition.is_none() && records[i - 1].transition.is_none() && i > FPS / 2
    }) {
        for (most, speed) in fastest.iter_mut().zip(joint_speeds(&records, i)) {
            *most = most.max(speed);
        }
    }
    let blending: Vec<usize> = frames
        .filter(|&i| records[i].transition.is_some())
        .collect();
    assert!(blending.len() > 20, "into and out of the jump blend");
    for i in blending {
        for ((name, _), (speed, most)) in records[i]
            .joints
            .iter()
            .zip(joint_speeds(&records, i).into_iter().zip(&fastest))
        {
            assert!(
                speed <= 1.25 * most,
                "{name} at {:.3} s: {speed} m/s, the clips' fastest {most} m/s",
                records[i].elapsed
            );
        }
    }
    let lines = |r: &[FrameRecord]| r.iter().map(ToString::to_string).collect::<Vec<_>>();
    assert_eq!(
        lines(&records),
        lines(&run()),
        "the same script, the same bytes"
    );
    assert!(lines(&records)[first].ends_with(" state=jump"));
}

#[test]
fn a_script_plays_in_the_window_as_headless_steering_and_cueing_the_machine() {
    use bevy_quat_anim_workspace::script::Script;
    use bevy_quat_anim_workspace::walking::{ScriptPlugin, Steering};
    let mut app = headless_app();
    let script = Script::parse("0:speed=2;0.5:jump;0.6:fly").unwrap();
    app.add_plugins(ScriptPlugin(script));
    let actor = |app: &mut App| {
        let world = app.world_mut();
        let mut actors = world.query_filtered::<(&Steering, &PlayStateMachine), With<Actor>>();
        actors
            .iter(world)
            .next()
            .map(|(s, m)| (s.speed, m.state(), machine_runs(m)))
    };
    let mut started = None;
    for frame in 0..2000 {
        app.update();
        if let Some((_, _, true)) = actor(&mut app) {
            started = Some(frame);
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(1));
    }
    assert!(started.is_some(), "the actor's machine starts");
    app.update();
    let (speed, state, _) = actor(&mut app).unwrap();
    assert_eq!(speed, 2.0, "the speed cue steers at once");
    assert_eq!(state.as_deref(), Some("locomotion"));
    // Half a second on the jump is cued; the cue the machine lacks is skipped, not fatal.
    for _ in 0..40 {
        app.update();
    }
    assert_eq!(actor(&mut app).unwrap().1.as_deref(), Some("jump"));
}

/// The actor's machine through its transitions by `mode` (`--transition`): standing, off
/// again, a jump from the walk, one from the run; every joint's world position a frame.
fn through_transitions(mode: TransitionMode) -> Vec<FrameRecord> {
    use bevy_quat_anim_workspace::script::Script;
    let script =
        Script::parse("0:speed=1;1.5:speed=0;3:speed=1;4.5:jump;7:speed=2.5;8.5:jump").unwrap();
    let plan = Plan {
        transition: Some(mode),
        ..Plan::default()
    };
    run_headless_scripted(10 * FPS, Ground::Flat, plan, &script).unwrap()
}

/// Every transition of the actor's state machine through the plugin, root motion, foot IK
/// and all (README "Transitions that keep momentum"): by inertialization a joint's world
/// velocity changes across the switch by at most a tenth of a cut's change, and its peak
/// acceleration stays below the cut's. The stance slides are printed for the table: they
/// are not a goal (the target's root motion runs from the switch, and carries a planted
/// foot of the source with it until the offsets have decayed).
#[test]
fn through_the_plugin_every_inertialized_transition_keeps_the_joints_velocities() {
    use bevy_quat_anim_workspace::transitions::{figures, figures_line};
    let runs = [
        TransitionMode::Cut,
        TransitionMode::Crossfade,
        TransitionMode::Inertialize,
    ]
    .map(|mode| (mode, through_transitions(mode)));
    use bevy_quat_anim::quat_anim::Vec3 as QaVec3;
    let positions = |records: &[FrameRecord]| -> Vec<Vec<QaVec3>> {
        records
            .iter()
            .map(|r| {
                r.joints
                    .iter()
                    .map(|(_, at)| QaVec3::new(at.x, at.y, at.z))
                    .collect()
            })
            .collect()
    };
    let names = &runs[0].1[0].joints;
    let feet: Vec<usize> = ["l_foot", "r_foot"]
        .map(|foot| names.iter().position(|(n, _)| n == foot).unwrap())
        .to_vec();
    // The switches: the frames the state changes on, alike in every mode.
    let states = |records: &[FrameRecord]| -> Vec<Option<String>> {
        records.iter().map(|r| r.state.clone()).collect()
    };
    for (_, records) in &runs[1..] {
        assert_eq!(states(records), states(&runs[0].1), "the same switches");
    }
    let records = &runs[0].1;
    let switches: Vec<(usize, String)> = (1..records.len())
        .filter(|&f| records[f].state != records[f - 1].state)
        .map(|f| {
            let name = |r: &FrameRecord| r.state.clone().unwrap_or_default();
            (
                f,
                format!("{} → {}", name(&records[f - 1]), name(&records[f])),
            )
        })
        .collect();
    assert_eq!(switches.len(), 6, "{switches:?}");
    // The root moves by the target's root motion from the switch, its path unbroken: no
    // frame's step longer than the crossfade's longest.
    let longest_step = |records: &[FrameRecord]| {
        records
            .windows(2)
            .map(|w| w[1].root.distance(w[0].root))
            .fold(0.0f32, f32::max)
    };
    let (fade_step, inertial_step) = (longest_step(&runs[1].1), longest_step(&runs[2].1));
    assert!(
        inertial_step <= fade_step * 1.01,
        "the root's longest step {inertial_step} m against the crossfade's {fade_step} m"
    );
    let all: Vec<_> = runs
        .iter()
        .map(|(mode, records)| (*mode, positions(records)))
        .collect();
    for (switch, name) in &switches {
        let [cut, fade, inertial] =
            [0, 1, 2].map(|i| figures(&all[i].1, *switch, FPS as f32, 0.3, &feet));
        println!("{}", figures_line(name, &[cut, fade, inertial]));
        assert!(
            inertial.velocity_jump <= 0.1 * cut.velocity_jump,
            "{name}: {} against the cut's {}",
            inertial.velocity_jump,
            cut.velocity_jump
        );
        assert!(inertial.peak_acceleration < cut.peak_acceleration, "{name}");
    }
}

#[test]
fn each_strike_is_a_footstep_on_its_foot_with_the_ground_under_it() {
    use bevy_quat_anim_workspace::props::{Footstep, FootstepPlugin};
    use bevy_quat_anim_workspace::terrain;
    use bevy_quat_anim_workspace::walking::{Ground, GroundPlugin, Steering};
    #[derive(Resource, Default)]
    struct Heard(Vec<(String, Vec3, f32, String)>);
    let mut app = headless_app();
    app.add_plugins((
        FootstepPlugin,
        GroundPlugin(Ground::Terrain {
            foot_placement: true,
        }),
    ));
    app.init_resource::<Heard>();
    app.add_observer(
        |step: On<Footstep>, joints: Query<&Joint>, mut heard: ResMut<Heard>| {
            let joint = joints
                .get(step.entity)
                .map_or(String::new(), |j| j.name.clone());
            heard
                .0
                .push((step.foot.clone(), step.at, step.ground, joint));
        },
    );
    // From a slow walk to a run: the locomotion blends the walk and the run (synced by these
    // markers) and its machine crossfades; each strike is still heard once.
    for frame in 0..600 {
        let speed = 0.6 + 2.4 * frame as f32 / 600.0;
        let world = app.world_mut();
        let mut actors = world.query::<&mut Steering>();
        for mut steering in actors.iter_mut(world) {
            steering.speed = speed;
        }
        app.update();
    }
    let heard = &app.world().resource::<Heard>().0;
    assert!(
        heard.len() >= 12,
        "{} steps in 10 s of walking",
        heard.len()
    );
    for pair in heard.windows(2) {
        assert_ne!(pair[0].0, pair[1].0, "the feet take turns: {heard:?}");
    }
    for (foot, at, ground, joint) in heard {
        // Fired on the foot the payload names, the ground the terrain's under it.
        assert_eq!(*joint, format!("{}_foot", &foot[..1]));
        assert!((ground - terrain::height(at.xz())).abs() < 1e-6);
        // The foot is coming down on it: its ankle a few centimetres above.
        let above = at.y - ground;
        assert!(
            (0.0..0.2).contains(&above),
            "{foot} {above} m above the ground at {at}"
        );
    }
    // The walk crosses the terrain's rise: not every step is on the floor.
    assert!(heard.iter().any(|h| h.2 > 0.05), "{heard:?}");
}
