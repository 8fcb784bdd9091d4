//! The state machine's rules, tested without an engine: weights, triggers, exit times,
//! interruptions, errors.

use super::*;
use crate::blend_space::{BlendSpace1D, SyncCycle};
use proptest::prelude::*;
use std::sync::Arc;

/// Clips idle (2 s, looping), walk (1 s), run (0.7 s), wave (1 s, once), jump (0.8 s, once);
/// a blend space "locomotion" of idle, walk, run at speeds 0, 1, 2.8.
struct Library;

impl Motions for Library {
    fn clip(&self, name: &str) -> Option<ClipMotion> {
        let (clip, duration, looping) = match name {
            "idle" => (0, 2.0, true),
            "walk" => (1, 1.0, true),
            "run" => (2, 0.7, true),
            "wave" => (3, 1.0, false),
            "jump" => (4, 0.8, false),
            _ => return None,
        };
        Some(ClipMotion {
            clip,
            duration,
            looping,
        })
    }

    fn blend_space(&self, name: &str, _: usize) -> Option<BlendSpaceMotion> {
        (name == "locomotion").then(|| {
            let clips: Vec<ClipMotion> = ["idle", "walk", "run"]
                .iter()
                .map(|n| self.clip(n).unwrap())
                .collect();
            BlendSpaceMotion {
                space: Space::OneD(BlendSpace1D::new(vec![0.0, 1.0, 2.8]).unwrap()),
                cycles: clips
                    .iter()
                    .map(|c| SyncCycle::normalized(c.duration).unwrap())
                    .collect(),
                clips,
                root_speeds: None,
            }
        })
    }
}

/// A state playing `motion`, looping unless it is one of the one-shots (jump, wave).
fn state(name: &str, motion: MotionDesc) -> StateDesc {
    StateDesc {
        name: name.into(),
        looping: !matches!(&motion, MotionDesc::Clip(c) if c == "jump" || c == "wave"),
        motion,
        speed: 1.0,
    }
}

fn transition(from: From, to: &str, when: Vec<Condition>, duration: f32) -> TransitionDesc {
    TransitionDesc {
        from,
        to: to.into(),
        when,
        exit_time: None,
        duration,
        curve: Curve::Linear,
        interruption: Interruption::Any,
        mode: None,
    }
}

fn parameter(name: &str, kind: ParameterKind) -> ParameterDesc {
    ParameterDesc {
        name: name.into(),
        kind,
    }
}

/// An actor: idle ⇄ locomotion by `moving`, a jump from any state by trigger, back to
/// locomotion at its end; a wave from idle by trigger, back at 0.9.
fn actor_desc() -> MachineDesc {
    let from = |s: &str| From::State(s.into());
    let mut back = transition(from("jump"), "locomotion", vec![], 0.2);
    back.exit_time = Some(0.9);
    let mut waved = transition(from("wave"), "idle", vec![], 0.25);
    waved.exit_time = Some(0.9);
    MachineDesc {
        parameters: vec![
            parameter("speed", ParameterKind::Float(0.0)),
            parameter("moving", ParameterKind::Bool(false)),
            parameter("jump", ParameterKind::Trigger),
            parameter("wave", ParameterKind::Trigger),
        ],
        entry: "idle".into(),
        states: vec![
            state("idle", MotionDesc::Clip("idle".into())),
            state(
                "locomotion",
                MotionDesc::BlendSpace {
                    space: "locomotion".into(),
                    parameters: vec!["speed".into()],
                },
            ),
            state("jump", MotionDesc::Clip("jump".into())),
            state("wave", MotionDesc::Clip("wave".into())),
        ],
        transition_mode: None,
        transitions: vec![
            transition(
                From::Any,
                "jump",
                vec![Condition::Trigger("jump".into())],
                0.1,
            ),
            transition(
                from("idle"),
                "locomotion",
                vec![Condition::Bool("moving".into(), true)],
                0.3,
            ),
            transition(
                from("locomotion"),
                "idle",
                vec![Condition::Bool("moving".into(), false)],
                0.3,
            ),
            back,
            transition(
                from("idle"),
                "wave",
                vec![Condition::Trigger("wave".into())],
                0.25,
            ),
            waved,
        ],
    }
}

fn actor() -> (Arc<StateMachine>, Parameters, StateMachineInstance) {
    let machine = Arc::new(StateMachine::new(&actor_desc(), &Library).unwrap());
    let parameters = Parameters::new(&machine);
    let instance = StateMachineInstance::new(machine.clone());
    (machine, parameters, instance)
}

fn total(clips: &[WeightedClip]) -> f32 {
    clips.iter().map(|c| c.weight).sum()
}

/// Each (machine, state)'s total weight in a step.
fn state_weights(clips: &[WeightedClip], states: usize) -> Vec<f32> {
    let mut out = vec![0.0; states];
    for c in clips.iter().filter(|c| c.machine == 0) {
        out[c.state] += c.weight;
    }
    out
}

fn started(instance: &StateMachineInstance) -> Vec<(usize, usize)> {
    instance
        .events()
        .iter()
        .filter_map(|e| match e {
            MachineEvent::TransitionStarted { from, to, .. } => Some((*from, *to)),
            _ => None,
        })
        .collect()
}

#[test]
fn a_transition_blends_linearly_and_the_states_events_fire_in_order() {
    let (machine, mut p, mut actor) = actor();
    let moving = machine.parameter("moving").unwrap();
    let speed = machine.parameter("speed").unwrap();
    p.set_float(speed, 1.0);
    actor.step(0.1, &p);
    assert_eq!(actor.state(), 0);
    p.set_bool(moving, true);
    actor.step(0.1, &p);
    assert_eq!(started(&actor), vec![(0, 1)]);
    assert!(actor.events().contains(&MachineEvent::StateEntered {
        machine: 0,
        state: 1
    }));
    let mut seen = Vec::new();
    for _ in 0..4 {
        let clips = actor.step(0.1, &p);
        seen.push(state_weights(clips, 4)[1]);
    }
    // 0.1, 0.2, 0.3 of 0.3 s: a third, two thirds, all.
    for (got, want) in seen.iter().zip([1.0 / 3.0, 2.0 / 3.0, 1.0, 1.0]) {
        assert!((got - want).abs() < 1e-5, "{seen:?}");
    }
    // The blend ended on the third step: idle exited then.
    let progress = actor.transition();
    assert!(progress.is_none(), "{progress:?}");
}

#[test]
fn a_trigger_is_consumed_exactly_once_and_waits_until_a_transition_can_take_it() {
    let (machine, mut p, mut actor) = actor();
    let wave = machine.parameter("wave").unwrap();
    let moving = machine.parameter("moving").unwrap();
    // Walking: no transition from locomotion takes "wave", so it waits.
    p.set_bool(moving, true);
    for _ in 0..30 {
        actor.step(1.0 / 60.0, &p);
    }
    assert_eq!(actor.state(), 1);
    p.trigger(wave);
    p.trigger(wave); // twice before a step: still one request
    for _ in 0..30 {
        actor.step(1.0 / 60.0, &p);
        assert!(started(&actor).is_empty());
    }
    // Back to idle: the waiting trigger starts the wave, once.
    p.set_bool(moving, false);
    let mut waves = 0;
    for _ in 0..300 {
        actor.step(1.0 / 60.0, &p);
        waves += started(&actor).iter().filter(|&&(_, to)| to == 3).count();
    }
    assert_eq!(waves, 1);
    assert_eq!(actor.state(), 0, "waved, and back to idle");
}

#[test]
fn re_entering_the_current_state_by_trigger_blends_from_its_old_self() {
    let (machine, mut p, mut actor) = actor();
    let jump = machine.parameter("jump").unwrap();
    p.trigger(jump);
    for _ in 0..20 {
        actor.step(1.0 / 60.0, &p);
    }
    assert_eq!(actor.state(), 2);
    let before = actor.state_time();
    p.trigger(jump); // jump again mid-jump: any state → jump, the current one
    let clips = actor.step(1.0 / 60.0, &p).to_vec();
    assert_eq!(started(&actor), vec![(2, 2)]);
    assert!(actor.state_time() < before, "the jump starts again");
    // The old jump has all the weight for now; a step on, both play.
    assert_eq!(clips.iter().filter(|c| c.clip == 4).count(), 1);
    let clips = actor.step(1.0 / 60.0, &p).to_vec();
    let jumps: Vec<&WeightedClip> = clips.iter().filter(|c| c.clip == 4).collect();
    assert_eq!(jumps.len(), 2);
    // The current (new) one first, just started; the old one further on.
    assert!(
        jumps[1].time > jumps[0].time && jumps[0].time < 0.1,
        "{jumps:?}"
    );
    assert!((total(&clips) - 1.0).abs() < 1e-5);
}

/// idle (2 s, looping) → wave at 0.25 of a loop, once "ready": set at 2.3 s, past the first
/// loop's 0.25 (0.5 s) and the second's start, so the crossing is at 2.5 s. Steps of `dts`
/// (cycled): the wave must start on the step that crosses 2.5 s, that far into its blend.
fn exit_across_a_wrap(dts: &[f32]) -> Result<(), TestCaseError> {
    let mut desc = actor_desc();
    desc.parameters
        .push(parameter("ready", ParameterKind::Bool(false)));
    let mut t = transition(
        From::State("idle".into()),
        "wave",
        vec![Condition::Bool("ready".into(), true)],
        0.5,
    );
    t.exit_time = Some(0.25);
    desc.transitions.insert(0, t);
    let machine = Arc::new(StateMachine::new(&desc, &Library).unwrap());
    let ready = machine.parameter("ready").unwrap();
    let mut p = Parameters::new(&machine);
    let mut actor = StateMachineInstance::new(machine.clone());
    let mut clock = 0.0f64;
    for &dt in dts.iter().cycle() {
        prop_assert!(clock < 4.0, "the wave never started");
        if clock >= 2.3 {
            p.set_bool(ready, true);
        }
        actor.step(dt, &p);
        let before = clock;
        clock += f64::from(dt);
        if started(&actor) == vec![(0, 3)] {
            prop_assert!(
                before < 2.5 + 1e-4 && clock >= 2.5 - 1e-4,
                "fired in ({before}, {clock}]"
            );
            // Started where the crossing was, not at the step's end: 2.5 s plus the rest
            // of the step, of 0.5 s.
            let progress = actor.transition().unwrap().progress;
            let want = ((clock - 2.5) / 0.5) as f32;
            prop_assert!((progress - want).abs() < 1e-3, "{progress} against {want}");
            return Ok(());
        }
    }
    unreachable!("a cycle of steps never ends")
}

#[test]
fn an_exit_time_on_a_looping_state_fires_each_loop_exactly_across_wraps() {
    for dt in [1.0 / 60.0, 1.0 / 30.0, 0.07, 0.3] {
        exit_across_a_wrap(&[dt]).unwrap();
    }
}

#[test]
fn an_exit_time_on_a_one_shot_fires_once_reached() {
    let (machine, mut p, mut actor) = actor();
    let jump = machine.parameter("jump").unwrap();
    p.trigger(jump);
    let mut elapsed = 0.0;
    let mut back = None;
    for step in 0..200 {
        actor.step(0.01, &p);
        if step > 0 {
            elapsed += 0.01;
        }
        if started(&actor).contains(&(2, 1)) {
            back = Some(elapsed);
            break;
        }
    }
    // The jump started on the first step (0.8 s), back to locomotion at 0.9 of it.
    let back = back.expect("back to locomotion");
    assert!((back - 0.72f32).abs() < 0.011, "{back}");
}

/// A machine nested in the locomotion: walk, to run above 2 m/s in `duration` seconds.
fn walk_run(duration: f32) -> MachineDesc {
    MachineDesc {
        parameters: vec![],
        entry: "walk".into(),
        states: vec![
            state("walk", MotionDesc::Clip("walk".into())),
            state("run", MotionDesc::Clip("run".into())),
        ],
        transition_mode: None,
        transitions: vec![transition(
            From::State("walk".into()),
            "run",
            vec![Condition::Float("speed".into(), Compare::Greater, 2.0)],
            duration,
        )],
    }
}

#[test]
fn a_nested_machine_plays_under_its_state_with_its_weight() {
    let mut desc = actor_desc();
    desc.states[1].motion = MotionDesc::Machine(Box::new(walk_run(0.0)));
    let machine = Arc::new(StateMachine::new(&desc, &Library).unwrap());
    let mut p = Parameters::new(&machine);
    let mut actor = StateMachineInstance::new(machine.clone());
    p.set_bool(machine.parameter("moving").unwrap(), true);
    p.set_float(machine.parameter("speed").unwrap(), 3.0);
    actor.step(0.1, &p);
    let clips = actor.step(0.1, &p).to_vec();
    // A third into idle → locomotion; inside it, walk → run at once.
    let run: f32 = clips.iter().filter(|c| c.clip == 2).map(|c| c.weight).sum();
    assert!((run - 1.0 / 3.0).abs() < 1e-5, "{clips:?}");
    assert!((total(&clips) - 1.0).abs() < 1e-5);
    let path: Vec<&str> = actor
        .state_path()
        .map(|(m, s)| machine.state_name(m, s).unwrap())
        .collect();
    assert_eq!(path, ["locomotion", "run"]);
}

/// The mode and duration each transition started in the last step reported.
fn started_modes(instance: &StateMachineInstance) -> Vec<(TransitionMode, f32)> {
    instance
        .events()
        .iter()
        .filter_map(|e| match *e {
            MachineEvent::TransitionStarted { mode, duration, .. } => Some((mode, duration)),
            _ => None,
        })
        .collect()
}

#[test]
fn an_inertialized_or_cut_transition_switches_the_weights_at_once_and_reports_its_decay() {
    for mode in [TransitionMode::Inertialize, TransitionMode::Cut] {
        let mut desc = actor_desc();
        desc.transitions[1].mode = Some(mode); // idle → locomotion, 0.3 s
        let machine = Arc::new(StateMachine::new(&desc, &Library).unwrap());
        let mut p = Parameters::new(&machine);
        let mut actor = StateMachineInstance::new(machine.clone());
        p.set_float(machine.parameter("speed").unwrap(), 1.0);
        actor.step(0.1, &p);
        p.set_bool(machine.parameter("moving").unwrap(), true);
        let clips = actor.step(0.1, &p).to_vec();
        // Locomotion alone on the switch step: no share left to idle, no blend under way.
        assert_eq!(state_weights(&clips, 4), [0.0, 1.0, 0.0, 0.0], "{mode:?}");
        assert!(actor.transition().is_none(), "{mode:?}");
        assert_eq!(started_modes(&actor), [(mode, 0.3)]);
        // Back to idle by the default: a crossfade, a third of the way after 0.1 s.
        p.set_bool(machine.parameter("moving").unwrap(), false);
        actor.step(0.0, &p);
        assert_eq!(started_modes(&actor), [(TransitionMode::Crossfade, 0.3)]);
        let clips = actor.step(0.1, &p).to_vec();
        let idle = state_weights(&clips, 4)[0];
        assert!((idle - 1.0 / 3.0).abs() < 1e-5, "{mode:?}: {clips:?}");
    }
}

#[test]
fn the_machines_mode_is_the_default_of_its_transitions_and_of_those_nested_in_it() {
    let mut desc = actor_desc();
    desc.transition_mode = Some(TransitionMode::Inertialize);
    desc.transitions[2].mode = Some(TransitionMode::Crossfade); // locomotion → idle
    desc.states[1].motion = MotionDesc::Machine(Box::new(walk_run(0.2)));
    let machine = Arc::new(StateMachine::new(&desc, &Library).unwrap());
    let mut p = Parameters::new(&machine);
    let mut actor = StateMachineInstance::new(machine.clone());
    p.set_bool(machine.parameter("moving").unwrap(), true);
    actor.step(0.1, &p);
    assert_eq!(started_modes(&actor), [(TransitionMode::Inertialize, 0.3)]);
    p.set_float(machine.parameter("speed").unwrap(), 3.0);
    let clips = actor.step(0.1, &p).to_vec();
    // The nested walk → run inherits the root's inertialization: run alone at once.
    assert_eq!(started_modes(&actor), [(TransitionMode::Inertialize, 0.2)]);
    let run: f32 = clips.iter().filter(|c| c.clip == 2).map(|c| c.weight).sum();
    assert!((run - 1.0).abs() < 1e-6, "{clips:?}");
    p.set_bool(machine.parameter("moving").unwrap(), false);
    actor.step(0.1, &p);
    assert_eq!(started_modes(&actor), [(TransitionMode::Crossfade, 0.3)]);
    // The instance's own setting overrides them all.
    actor.set_transition_mode(Some(TransitionMode::Cut));
    assert_eq!(actor.transition_mode(), Some(TransitionMode::Cut));
    p.set_bool(machine.parameter("moving").unwrap(), true);
    actor.step(0.3, &p);
    // Into locomotion, and inside it (entered at its walk) on to the run.
    assert_eq!(
        started_modes(&actor),
        [(TransitionMode::Cut, 0.3), (TransitionMode::Cut, 0.2)]
    );
    assert!(actor.transition().is_none());
}

#[test]
fn bad_descriptions_are_errors_that_name_what_and_where() {
    let check = |edit: &dyn Fn(&mut MachineDesc), name: &str, says: &str| {
        let mut desc = actor_desc();
        edit(&mut desc);
        let error = StateMachine::new(&desc, &Library).unwrap_err();
        assert_eq!(error.name(), name, "{error}");
        assert!(error.to_string().contains(says), "{error}");
    };
    check(
        &|d| d.entry = "sit".into(),
        "sit",
        "entry: no state called \"sit\"",
    );
    check(
        &|d| d.transitions[1].to = "swim".into(),
        "swim",
        "transition 1: no state called",
    );
    check(
        &|d| d.transitions[1].when = vec![Condition::Float("moving".into(), Compare::Less, 1.0)],
        "moving",
        "parameter \"moving\" is a bool, the condition needs a float",
    );
    check(
        &|d| d.transitions[0].when = vec![Condition::Trigger("hop".into())],
        "hop",
        "no parameter called",
    );
    check(
        &|d| d.states[0].motion = MotionDesc::Clip("sit".into()),
        "sit",
        "state \"idle\": no clip called",
    );
    check(
        &|d| d.states[1].name = "idle".into(),
        "idle",
        "two states are called",
    );
    check(
        &|d| d.transitions[1].when.clear(),
        "locomotion",
        "needs a condition or an exit time",
    );
    check(
        &|d| d.transitions[1].duration = -1.0,
        "locomotion",
        "duration -1",
    );
    check(&|d| d.states.clear(), "idle", "a machine needs a state");
}

#[test]
fn unreachable_states_are_listed_by_path() {
    let mut desc = actor_desc();
    desc.states
        .push(state("sit", MotionDesc::Clip("idle".into())));
    let machine = StateMachine::new(&desc, &Library).unwrap();
    assert_eq!(machine.unreachable(), ["sit"]);
    assert!(
        StateMachine::new(&actor_desc(), &Library)
            .unwrap()
            .unreachable()
            .is_empty()
    );
}

/// A game's input on one step: a dt, and what it changes first.
#[derive(Clone, Debug)]
enum Input {
    Speed(f32),
    Moving(bool),
    Jump,
    Wave,
    Nothing,
}

fn input() -> impl Strategy<Value = (f32, Input)> {
    let change = prop_oneof![
        (0.0f32..3.0).prop_map(Input::Speed),
        any::<bool>().prop_map(Input::Moving),
        Just(Input::Jump),
        Just(Input::Wave),
        Just(Input::Nothing),
        Just(Input::Nothing),
        Just(Input::Nothing),
    ];
    (0.001f32..0.1, change)
}

fn apply(machine: &StateMachine, p: &mut Parameters, input: &Input) {
    let id = |n: &str| machine.parameter(n).unwrap();
    match *input {
        Input::Speed(s) => {
            p.set_float(id("speed"), s);
        }
        Input::Moving(m) => {
            p.set_bool(id("moving"), m);
        }
        Input::Jump => {
            p.trigger(id("jump"));
        }
        Input::Wave => {
            p.trigger(id("wave"));
        }
        Input::Nothing => {}
    }
}

proptest! {
    #[test]
    fn weights_always_sum_to_one_and_no_state_snaps_or_freezes(
        inputs in proptest::collection::vec(input(), 1..300)
    ) {
        let (machine, mut p, mut actor) = actor();
        let mut last: Option<Vec<f32>> = None;
        for (dt, change) in &inputs {
            apply(&machine, &mut p, change);
            let time_before = actor.state_time();
            let state_before = actor.state();
            let clips = actor.step(*dt, &p).to_vec();
            prop_assert!((total(&clips) - 1.0).abs() < 1e-4, "{clips:?}");
            prop_assert!(clips.iter().all(|c| c.weight > 0.0 && c.time.is_finite()));
            // The current state's time runs on (a state kept advances by dt).
            if started(&actor).is_empty() && actor.state() == state_before {
                prop_assert!((actor.state_time() - time_before - dt).abs() < 1e-4);
            }
            // Each state's weight moves by at most what two blends (the fastest, 0.1 s
            // linear, and one started by an exit time inside the step) allow in dt, plus
            // what letting a faded run go hands on: no jump that dt does not scale.
            let now = state_weights(&clips, 4);
            if let Some(last) = &last {
                for (a, b) in last.iter().zip(&now) {
                    prop_assert!((a - b).abs() <= 2.0 * dt / 0.1 + 2e-3, "{last:?} → {now:?} in {dt}");
                }
            }
            last = Some(now);
        }
    }

    #[test]
    fn exit_times_fire_on_the_crossing_step_whatever_the_steps(
        dts in proptest::collection::vec(0.001f32..0.2, 1..40)
    ) {
        exit_across_a_wrap(&dts)?;
    }

    #[test]
    fn curves_invert(w in 0.0f32..=1.0) {
        for curve in [Curve::Linear, Curve::SmoothStep, Curve::EaseIn, Curve::EaseOut] {
            prop_assert!((curve.weight(curve.progress_at(w)) - w).abs() < 1e-5);
        }
    }

    #[test]
    fn quick_back_and_forth_changes_never_freeze_or_snap(
        period in 1usize..12, dt in 0.005f32..0.05, steps in 50usize..400
    ) {
        // bevy #13910/#14548: idle ⇄ locomotion toggled every `period` steps, each
        // toggle interrupting the blend before.
        let (machine, mut p, mut actor) = actor();
        p.set_float(machine.parameter("speed").unwrap(), 1.5);
        let moving = machine.parameter("moving").unwrap();
        let mut last = state_weights(actor.step(dt, &p), 4);
        for i in 0..steps {
            p.set_bool(moving, (i / period) % 2 == 0);
            let time_before = actor.state_time();
            let clips = actor.step(dt, &p).to_vec();
            prop_assert!((total(&clips) - 1.0).abs() < 1e-4);
            if started(&actor).is_empty() {
                prop_assert!(actor.state_time() > time_before, "frozen at step {i}");
            }
            let now = state_weights(&clips, 4);
            for (a, b) in last.iter().zip(&now) {
                // 0.3 s linear blends: dt / 0.3 a step at most, and a little for a faded
                // run let go.
                prop_assert!((a - b).abs() <= dt / 0.3 + 2e-3, "step {i}: {last:?} → {now:?}");
            }
            last = now;
        }
    }
}
