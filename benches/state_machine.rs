//! A state machine's evaluation per character per frame, without sampling: the actor's
//! shape of machine (idle, a speed-matched locomotion blend space of three clips, a jump
//! from any state, a wave from idle, exit times back), stepped at 60 fps while the speed
//! changes and triggers come. Beside it, the same steps of a bare 1D blend space's weights
//! (the least a locomotion driver does per frame), for scale.
//!
//! `cargo bench --bench state_machine`

use bevy_quat_anim::quat_anim::blend_space::{BlendSpace1D, SyncCycle};
use bevy_quat_anim::quat_anim::state_machine::*;
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::sync::Arc;

/// The actor's clips: idle 2 s, walk 1 s at 1 m/s, run 0.7 s at 2.8 m/s, jump 1.1 s, wave
/// 1.5 s.
struct Actor;

const CLIPS: [(&str, f32); 5] = [
    ("idle", 2.0),
    ("walk", 1.0),
    ("run", 0.7),
    ("jump", 1.1),
    ("wave", 1.5),
];

impl Motions for Actor {
    fn clip(&self, name: &str) -> Option<ClipMotion> {
        let clip = CLIPS.iter().position(|(n, _)| *n == name)?;
        Some(ClipMotion {
            clip,
            duration: CLIPS[clip].1,
            looping: true,
        })
    }

    fn blend_space(&self, _: &str, _: usize) -> Option<BlendSpaceMotion> {
        let clips: Vec<ClipMotion> = ["idle", "walk", "run"]
            .iter()
            .map(|n| self.clip(n).unwrap())
            .collect();
        Some(BlendSpaceMotion {
            space: Space::OneD(BlendSpace1D::new(vec![0.0, 1.0, 2.8]).unwrap()),
            cycles: clips
                .iter()
                .map(|c| SyncCycle::with_markers(c.duration, &[0.0, c.duration / 2.0]).unwrap())
                .collect(),
            clips,
            root_speeds: Some(vec![0.0, 1.0, 2.8]),
        })
    }
}

fn actor_machine() -> StateMachine {
    let state = |name: &str, motion, looping| StateDesc {
        name: name.into(),
        motion,
        speed: 1.0,
        looping,
    };
    let go = |from: From, to: &str, when: Vec<Condition>, exit_time: Option<f32>| TransitionDesc {
        from,
        to: to.into(),
        when,
        exit_time,
        duration: 0.25,
        curve: Curve::SmoothStep,
        interruption: Interruption::NextState,
        mode: None,
    };
    let at = |s: &str| From::State(s.into());
    let speed = |c, v| vec![Condition::Float("speed".into(), c, v)];
    let desc = MachineDesc {
        parameters: vec![
            ParameterDesc {
                name: "speed".into(),
                kind: ParameterKind::Float(0.0),
            },
            ParameterDesc {
                name: "jump".into(),
                kind: ParameterKind::Trigger,
            },
            ParameterDesc {
                name: "wave".into(),
                kind: ParameterKind::Trigger,
            },
        ],
        entry: "idle".into(),
        states: vec![
            state("idle", MotionDesc::Clip("idle".into()), true),
            state(
                "locomotion",
                MotionDesc::BlendSpace {
                    space: "locomotion".into(),
                    parameters: vec!["speed".into()],
                },
                true,
            ),
            state("jump", MotionDesc::Clip("jump".into()), false),
            state("wave", MotionDesc::Clip("wave".into()), false),
        ],
        transition_mode: None,
        transitions: vec![
            go(
                From::Any,
                "jump",
                vec![Condition::Trigger("jump".into())],
                None,
            ),
            go(at("idle"), "locomotion", speed(Compare::Greater, 0.1), None),
            go(at("locomotion"), "idle", speed(Compare::AtMost, 0.1), None),
            go(at("jump"), "locomotion", vec![], Some(0.85)),
            go(
                at("idle"),
                "wave",
                vec![Condition::Trigger("wave".into())],
                None,
            ),
            go(at("wave"), "idle", vec![], Some(0.9)),
        ],
    };
    StateMachine::new(&desc, &Actor).unwrap()
}

fn state_machine(c: &mut Criterion) {
    let machine = Arc::new(actor_machine());
    let (speed, jump, wave) = (
        machine.parameter("speed").unwrap(),
        machine.parameter("jump").unwrap(),
        machine.parameter("wave").unwrap(),
    );
    let mut group = c.benchmark_group("state_machine_frame");
    let mut parameters = Parameters::new(&machine);
    let mut actor = StateMachineInstance::new(machine.clone());
    let mut frame = 0u32;
    group.bench_function("the actor's machine, one character", |b| {
        b.iter(|| {
            frame = frame.wrapping_add(1);
            // A speed ramp up and down every 10 s, a jump every 3 s, a wave every 7 s.
            let t = (frame % 600) as f32 / 600.0;
            parameters.set_float(speed, 2.5 * (1.0 - (2.0 * t - 1.0).abs()));
            if frame.is_multiple_of(180) {
                parameters.trigger(jump);
            }
            if frame.is_multiple_of(420) {
                parameters.trigger(wave);
            }
            black_box(actor.step(black_box(1.0 / 60.0), &parameters).len())
        });
    });
    let space = BlendSpace1D::new(vec![0.0, 1.0, 2.8]).unwrap();
    let mut weights = [0.0f32; 3];
    group.bench_function("a bare 1D blend space's weights, for scale", |b| {
        b.iter(|| {
            frame = frame.wrapping_add(1);
            let t = (frame % 600) as f32 / 600.0;
            space
                .weights(black_box(2.5 * (1.0 - (2.0 * t - 1.0).abs())), &mut weights)
                .unwrap();
            black_box(weights[1])
        });
    });
    group.finish();
}

criterion_group!(benches, state_machine);
criterion_main!(benches);
