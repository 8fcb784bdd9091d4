//! Markers fire exactly once per crossing: a headless app stepped with random frame lengths,
//! speeds (backward too) and seeks, on a looping, a ping-ponging and a one-shot clock, with a
//! layer over it on a looping clock of its own, its `MarkerCrossed` events (the base's and
//! the layer's) counted frame by frame against an independent sweep of each playhead,
//! sampled finely and folded by hand. Seeking by setting the time fires nothing;
//! `scrub_to` fires what the direct way passes.

#[path = "../crates/bevy_quat_anim/tests/common/mod.rs"]
mod common;

use bevy::prelude::*;
use bevy::time::TimeUpdateStrategy;
use bevy_quat_anim::prelude::*;
use common::*;
use proptest::prelude::*;
use std::time::Duration;

/// The clip's length.
const DURATION: f32 = 1.0;

/// What happens before a frame: the frame itself (its length in milliseconds), a new speed,
/// the time set by hand, or a scrub to a time.
#[derive(Clone, Debug)]
enum Step {
    Frame(u64),
    Speed(f32),
    Seek(f32),
    Scrub(f32),
}

/// Per marker, the crossings seen this frame: the base clip's, the layer's.
#[derive(Resource, Default)]
struct Seen(Vec<usize>, Vec<usize>);

/// Where a point `x` of the unwrapped timeline is in the clip, and which leg of it (a loop's
/// period, a ping-pong's way there or back): a fold written out here, not the clock's.
fn fold(repeat: Repeat, x: f64) -> (f64, i64) {
    let d = f64::from(DURATION);
    match repeat {
        Repeat::Once => (x.clamp(0.0, d), 0),
        Repeat::Loop => (x.rem_euclid(d), (x / d).floor() as i64),
        Repeat::PingPong => {
            let leg = (x / d).floor() as i64;
            let within = x - leg as f64 * d;
            (
                if leg.rem_euclid(2) == 0 {
                    within
                } else {
                    d - within
                },
                leg,
            )
        }
    }
}

/// How often the playhead passes `marker` moving from `from` to `to` on the unwrapped
/// timeline: the way sampled every millisecond of clip time at most, and a crossing counted
/// where two neighbouring samples on one leg lie either side of the marker (its end
/// included, its start not). A loop's wrap passes the marker if it lies past where the
/// playhead left the period or before where it entered the next.
fn sweep_crossings(repeat: Repeat, from: f64, to: f64, marker: f64) -> usize {
    let steps = ((to - from).abs() / 1e-3).ceil().max(1.0) as usize;
    let mut count = 0;
    let mut at = fold(repeat, from);
    for j in 1..=steps {
        let x = from + (to - from) * j as f64 / steps as f64;
        let next = fold(repeat, x);
        let (a, b) = (at.0, next.0);
        if at.1 == next.1 {
            let rising = b > a;
            if (rising && a < marker && marker <= b) || (!rising && b <= marker && marker < a) {
                count += 1;
            }
        } else if repeat == Repeat::Loop {
            let forward = next.1 > at.1;
            if (forward && (marker > a || marker <= b)) || (!forward && (marker < a || marker >= b))
            {
                count += 1;
            }
        }
        at = next;
    }
    count
}

fn step_strategy() -> impl Strategy<Value = Step> {
    prop_oneof![
        6 => (1u64..400).prop_map(Step::Frame),
        1 => (-3.0f32..3.0).prop_map(Step::Speed),
        1 => (0.0f32..DURATION).prop_map(Step::Seek),
        1 => (0.0f32..DURATION).prop_map(Step::Scrub),
    ]
}

fn repeat_strategy() -> impl Strategy<Value = Repeat> {
    prop_oneof![
        Just(Repeat::Loop),
        Just(Repeat::PingPong),
        Just(Repeat::Once)
    ]
}

/// Plays a clip with `markers` on a clock repeating by `repeat` through `steps`, and checks
/// every frame's crossings against [`sweep_crossings`] of the clock's own way (its phase
/// before and after: the unwrapped timeline it keeps).
fn play(repeat: Repeat, markers: &[f32], steps: &[Step]) -> Result<(), TestCaseError> {
    let mut app = app();
    let mut clip = KeyframeClip::new().with_duration(DURATION);
    for (i, &m) in markers.iter().enumerate() {
        clip = clip.with_marker(format!("m{i}"), m);
    }
    let names: Vec<String> = clip.markers().iter().map(|m| m.name.clone()).collect();
    let clips = app
        .world_mut()
        .resource_mut::<Assets<KeyframeClip>>()
        .add(clip);
    // The same clip as a layer on its own clock, which moves by the skeleton's steps.
    let layer = ClipLayer::new(clips.clone()).with_clock(AnimationClock::default());
    let play = PlayClip::new(clips).with_layer(layer);
    let root = app.world_mut().spawn(play).id();
    app.world_mut()
        .get_mut::<AnimationClock>(root)
        .unwrap()
        .repeat = repeat;
    app.insert_resource(Seen(vec![0; names.len()], vec![0; names.len()]));
    app.add_observer(move |m: On<MarkerCrossed>, mut seen: ResMut<Seen>| {
        let index = names.iter().position(|n| *n == m.marker).unwrap();
        match m.layer {
            None => seen.0[index] += 1,
            Some(_) => seen.1[index] += 1,
        }
    });
    // Until the clip is bound and its time runs; then from 0, counting.
    step(&mut app, 2);
    app.world_mut()
        .get_mut::<AnimationClock>(root)
        .unwrap()
        .time = 0.0;
    let layer_clock = |app: &mut App| -> AnimationClock {
        let play = app.world().get::<PlayClip>(root).unwrap();
        play.layers[0].clock.clone().unwrap()
    };
    if let Some(clock) = app.world_mut().get_mut::<PlayClip>(root).unwrap().layers[0]
        .clock
        .as_mut()
    {
        clock.time = 0.0;
    }
    let mut layer_phase = 0.0f32;
    let sorted: Vec<f32> = {
        let mut m = markers.to_vec();
        m.sort_by(f32::total_cmp);
        m
    };
    // The oracle's playhead on the unwrapped timeline, as the clock keeps it: where a seek
    // left it, moved by each frame's step.
    let mut phase = 0.0f32;
    // A scrub since the last frame: from where the first began to where the last ended.
    let mut scrubbed: Option<(f32, f32)> = None;
    for (n, s) in steps.iter().enumerate() {
        match *s {
            Step::Speed(speed) => {
                app.world_mut()
                    .get_mut::<AnimationClock>(root)
                    .unwrap()
                    .speed = speed;
            }
            Step::Seek(time) => {
                app.world_mut()
                    .get_mut::<AnimationClock>(root)
                    .unwrap()
                    .time = time;
                phase = time;
            }
            Step::Scrub(time) => {
                let mut clock = app.world_mut().get_mut::<AnimationClock>(root).unwrap();
                let from = scrubbed.map_or(clock.time, |(from, _)| from);
                clock.scrub_to(time);
                scrubbed = Some((from, time));
                phase = time;
            }
            Step::Frame(ms) => {
                let dt = Duration::from_millis(ms);
                app.insert_resource(TimeUpdateStrategy::ManualDuration(dt));
                let mut seen = app.world_mut().resource_mut::<Seen>();
                seen.0.fill(0);
                seen.1.fill(0);
                app.update();
                let clock = app.world().get::<AnimationClock>(root).unwrap();
                let delta = dt.as_secs_f32() * clock.speed;
                let to = match repeat {
                    Repeat::Once => (phase + delta).clamp(0.0, DURATION),
                    _ => phase + delta,
                };
                // The scrub's markers (the direct way, the clip's timeline unrepeated), then
                // the frame's.
                let scrub = scrubbed.take().filter(|(from, to)| from != to);
                let want: Vec<usize> = sorted
                    .iter()
                    .map(|&m| {
                        let m = f64::from(m);
                        let by_scrub = scrub.map_or(0, |(from, to)| {
                            sweep_crossings(Repeat::Once, f64::from(from), f64::from(to), m)
                        });
                        by_scrub + sweep_crossings(repeat, f64::from(phase), f64::from(to), m)
                    })
                    .collect();
                // The layer's clock loops on its own, by the skeleton's step.
                let layer_to = layer_phase + delta;
                let layer_want: Vec<usize> = sorted
                    .iter()
                    .map(|&m| {
                        let (from, to) = (f64::from(layer_phase), f64::from(layer_to));
                        sweep_crossings(Repeat::Loop, from, to, f64::from(m))
                    })
                    .collect();
                let seen = &app.world().resource::<Seen>();
                prop_assert_eq!(&seen.1, &layer_want, "the layer, step {}", n);
                let seen = &seen.0;
                prop_assert_eq!(
                    seen,
                    &want,
                    "step {} ({:?}): {:?} from {} to {} at speed {}",
                    n,
                    s,
                    repeat,
                    phase,
                    to,
                    clock.speed
                );
                layer_phase = layer_clock(&mut app).time;
                let clock = app.world().get::<AnimationClock>(root).unwrap();
                // The clock's own fold of where it went, kept as it keeps it.
                phase = match repeat {
                    Repeat::Once => to,
                    Repeat::Loop => clock.time,
                    Repeat::PingPong => fold_phase(to),
                };
                if repeat == Repeat::Loop {
                    prop_assert!(
                        (f64::from(clock.time) - fold(repeat, f64::from(to)).0).abs() < 1e-4
                    );
                }
            }
        }
    }
    Ok(())
}

/// A ping-pong's phase kept within its period of two durations.
fn fold_phase(to: f32) -> f32 {
    let period = 2.0 * DURATION;
    let wrapped = to.rem_euclid(period);
    if wrapped >= period { 0.0 } else { wrapped }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn every_crossing_fires_once_whatever_the_frames_speeds_and_seeks(
        repeat in repeat_strategy(),
        markers in prop::collection::vec(0.05f32..0.95, 1..4),
        steps in prop::collection::vec(step_strategy(), 1..80),
    ) {
        play(repeat, &markers, &steps)?;
    }
}

#[test]
fn a_scrub_fires_what_it_passes() {
    // Forward over the marker, back over it, then nowhere near it.
    let steps = [
        Step::Scrub(0.7),
        Step::Frame(1),
        Step::Scrub(0.2),
        Step::Frame(1),
        Step::Scrub(0.4),
        Step::Frame(1),
    ];
    play(Repeat::Loop, &[0.5], &steps).unwrap();
}

#[test]
fn a_seek_by_setting_the_time_fires_nothing() {
    let steps: Vec<Step> = [0.9, 0.1, 0.6, 0.3]
        .into_iter()
        .flat_map(|t| [Step::Seek(t), Step::Frame(1)])
        .collect();
    // Each seek jumps over the marker at 0.5; the 1 ms frames after them cross nothing.
    play(Repeat::Loop, &[0.5], &steps).unwrap();
}
