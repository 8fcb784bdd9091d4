//! A state machine's step allocates nothing: counted by this test binary's own allocator,
//! over a machine with a blend space, a nested machine, triggers, interruptions and exit
//! times.

use quat_anim::blend_space::{BlendSpace1D, SyncCycle};
use quat_anim::state_machine::*;
use std::sync::Arc;

#[path = "common/counting.rs"]
mod counting;

#[global_allocator]
static GLOBAL: counting::Counting = counting::Counting;

struct Library;

impl Motions for Library {
    fn clip(&self, name: &str) -> Option<ClipMotion> {
        let clip = ["idle", "walk", "run", "jump"]
            .iter()
            .position(|n| *n == name)?;
        Some(ClipMotion {
            clip,
            duration: [2.0, 1.0, 0.7, 0.8][clip],
            looping: clip != 3,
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
                .map(|c| SyncCycle::normalized(c.duration).unwrap())
                .collect(),
            clips,
            root_speeds: None,
        })
    }
}

fn go(from: From, to: &str, when: Vec<Condition>, exit_time: Option<f32>) -> TransitionDesc {
    TransitionDesc {
        from,
        to: to.into(),
        when,
        exit_time,
        duration: 0.2,
        curve: Curve::SmoothStep,
        interruption: Interruption::Any,
        mode: None,
    }
}

#[test]
fn a_step_allocates_nothing() {
    let state = |name: &str, motion| StateDesc {
        name: name.into(),
        motion,
        speed: 1.0,
        looping: name != "jump",
    };
    let air = MachineDesc {
        parameters: vec![],
        entry: "jump".into(),
        states: vec![state("jump", MotionDesc::Clip("jump".into()))],
        transition_mode: None,
        transitions: vec![],
    };
    let moving = |on| vec![Condition::Bool("moving".into(), on)];
    let desc = MachineDesc {
        parameters: vec![
            ParameterDesc {
                name: "speed".into(),
                kind: ParameterKind::Float(1.0),
            },
            ParameterDesc {
                name: "moving".into(),
                kind: ParameterKind::Bool(false),
            },
            ParameterDesc {
                name: "jump".into(),
                kind: ParameterKind::Trigger,
            },
        ],
        entry: "idle".into(),
        states: vec![
            state("idle", MotionDesc::Clip("idle".into())),
            state(
                "move",
                MotionDesc::BlendSpace {
                    space: "locomotion".into(),
                    parameters: vec!["speed".into()],
                },
            ),
            state("air", MotionDesc::Machine(Box::new(air))),
        ],
        transition_mode: None,
        transitions: vec![
            go(
                From::Any,
                "air",
                vec![Condition::Trigger("jump".into())],
                None,
            ),
            go(From::State("idle".into()), "move", moving(true), None),
            go(From::State("move".into()), "idle", moving(false), None),
            go(From::State("air".into()), "move", vec![], Some(0.0)),
        ],
    };
    let machine = Arc::new(StateMachine::new(&desc, &Library).unwrap());
    let mut parameters = Parameters::new(&machine);
    let mut actor = StateMachineInstance::new(machine.clone());
    let (jump, moving) = (
        machine.parameter("jump").unwrap(),
        machine.parameter("moving").unwrap(),
    );
    let before = counting::allocations();
    let mut weighed = 0;
    for frame in 0..2000 {
        parameters.set_bool(moving, (frame / 7) % 3 != 0);
        if frame % 50 == 0 {
            parameters.trigger(jump);
        }
        weighed += actor.step(1.0 / 60.0, &parameters).len();
    }
    assert_eq!(counting::allocations() - before, 0);
    assert!(weighed > 2000, "it weighed clips: {weighed}");
}
