//! The crowd benchmark's premise: both engines compute the same poses from the same data,
//! in the apps the benchmark measures and stepped the way it steps them.

use bevy::prelude::*;
use bevy_quat_anim::prelude::*;
use bevy_quat_anim_workspace::crowd::{
    Engine, FOX_METRES_PER_UNIT, LayerWeights, add_additive_layer, add_masked_layers,
    compressed_clip, crowd_app, fox_for_test, update_timing_post_update,
};

/// Steps both engines' apps 50 frames with `step` and compares every animated joint.
fn compare_engines(propagate: bool, step: fn(&mut App)) {
    let Some((rig, clip)) = fox_for_test() else {
        return;
    };
    let (mut ours, ours_nodes) = crowd_app(Engine::QuatAnim, 3, propagate, &rig, &clip);
    let (mut theirs, their_nodes) = crowd_app(Engine::BevyAnimation, 3, propagate, &rig, &clip);
    let (_, still_nodes) = crowd_app(Engine::Still, 1, propagate, &rig, &clip);
    assert_eq!(still_nodes[0].len(), rig.names.len());
    let mut compared = 0;
    let mut moved = 0;
    for frame in 0..50 {
        step(&mut ours);
        step(&mut theirs);
        if frame < 2 {
            continue; // Let both bind and start.
        }
        for (a_nodes, b_nodes) in ours_nodes.iter().zip(&their_nodes) {
            for (i, (&a, &b)) in a_nodes.iter().zip(b_nodes).enumerate() {
                if clip.track(&rig.names[i]).is_none() {
                    continue;
                }
                let qa = ours.world().get::<Transform>(a).unwrap().rotation;
                let qb = theirs.world().get::<Transform>(b).unwrap().rotation;
                let qb = if qa.dot(qb) < 0.0 { -qb } else { qb };
                let diff = Vec4::from(qa - qb).abs().max_element();
                assert!(diff < 1e-5, "frame {frame}, {}: {qa} vs {qb}", rig.names[i]);
                let ta = ours.world().get::<Transform>(a).unwrap().translation;
                let tb = theirs.world().get::<Transform>(b).unwrap().translation;
                assert!(
                    (ta - tb).abs().max_element() < 1e-4,
                    "frame {frame}, {}: {ta} vs {tb}",
                    rig.names[i]
                );
                compared += 1;
                moved += usize::from(qa.angle_between(rig.rest[i].rotation) > 1e-3);
            }
        }
    }
    assert!(compared > 1000, "compared {compared} joints");
    assert!(
        moved > compared / 2,
        "only {moved} of {compared} poses left the rest pose"
    );
}

#[test]
fn the_compressed_crowd_poses_every_node_within_the_budget_of_the_raw_one() {
    let Some((rig, clip)) = fox_for_test() else {
        return;
    };
    let compressed = compressed_clip(&rig, &clip).expect("the Walk compresses");
    let (mut raw, raw_nodes) = crowd_app(Engine::QuatAnim, 2, true, &rig, &clip);
    let (mut ours, our_nodes) = crowd_app(Engine::QuatAnim, 2, true, &rig, &compressed);
    // 0.01 cm at 3 cm from each joint: a node's origin within a few times that in the
    // Fox's centimetres, its turn within a few milliradians.
    let (near, turned) = (4.0 * 0.0001 / FOX_METRES_PER_UNIT, 5e-3);
    let mut moved = 0;
    for frame in 0..90 {
        raw.update();
        ours.update();
        for (a_nodes, b_nodes) in raw_nodes.iter().zip(&our_nodes) {
            for (i, (&a, &b)) in a_nodes.iter().zip(b_nodes).enumerate() {
                let at = |app: &App, e| {
                    app.world()
                        .get::<GlobalTransform>(e)
                        .unwrap()
                        .compute_transform()
                };
                let (ta, tb) = (at(&raw, a), at(&ours, b));
                let (d, q) = (
                    ta.translation.distance(tb.translation),
                    ta.rotation.angle_between(tb.rotation),
                );
                assert!(
                    d < near && q < turned,
                    "frame {frame}, {}: {d}, {q}",
                    rig.names[i]
                );
                let local = raw.world().get::<Transform>(a).unwrap().rotation;
                moved += usize::from(local.angle_between(rig.rest[i].rotation) > 1e-3);
            }
        }
    }
    assert!(moved > 1000, "{moved} nodes off the rest");
}

#[test]
fn both_engines_pose_every_joint_alike_in_the_whole_frame() {
    compare_engines(true, App::update);
}

#[test]
fn both_engines_pose_every_joint_alike_when_post_update_is_timed_alone() {
    compare_engines(false, |app| {
        update_timing_post_update(app);
    });
}

#[test]
fn a_crowd_whose_layer_weights_change_every_frame_never_rebinds() {
    let Some((rig, clip)) = fox_for_test() else {
        return;
    };
    let (mut app, nodes) = crowd_app(Engine::QuatAnim, 4, false, &rig, &clip);
    add_additive_layer(&mut app, &clip, 3, LayerWeights::EveryFrame);
    let layered = rig
        .names
        .iter()
        .position(|n| clip.tracks().next().is_some_and(|(first, _)| first == n))
        .expect("the layer's first joint is in the rig");
    for _ in 0..3 {
        app.update();
    }
    let mut roots = app.world_mut().query::<(Entity, &SkeletonPose)>();
    let bound: Vec<(Entity, u32)> = roots
        .iter(app.world())
        .map(|(e, pose)| (e, pose.bindings()))
        .collect();
    assert_eq!(bound.len(), 4);
    let mut weights = Vec::new();
    let mut rotations = Vec::new();
    for _ in 0..30 {
        app.update();
        weights.push(app.world().get::<PlayClip>(bound[0].0).unwrap().layers[0].weight);
        rotations.push(
            app.world()
                .get::<Transform>(nodes[0][layered])
                .unwrap()
                .rotation,
        );
        for &(root, bindings) in &bound {
            let pose = app.world().get::<SkeletonPose>(root).unwrap();
            assert_eq!(pose.bindings(), bindings, "a weight is not a binding");
        }
    }
    assert!(
        weights.windows(2).all(|w| w[0] != w[1]),
        "the weights change every frame: {weights:?}"
    );
    assert!(
        rotations.windows(2).any(|r| r[0] != r[1]),
        "the joints move"
    );
}

#[test]
fn the_four_layer_crowd_blends_its_layers_into_finite_poses() {
    let Some((rig, clip)) = fox_for_test() else {
        return;
    };
    let (mut plain, plain_nodes) = crowd_app(Engine::QuatAnim, 2, false, &rig, &clip);
    let (mut layered, layered_nodes) = crowd_app(Engine::QuatAnim, 2, false, &rig, &clip);
    add_masked_layers(&mut layered, &rig, &clip);
    for _ in 0..20 {
        plain.update();
        layered.update();
    }
    let rotation = |app: &App, e: Entity| app.world().get::<Transform>(e).unwrap().rotation;
    let mut differ = 0;
    for (a, b) in plain_nodes[0].iter().zip(&layered_nodes[0]) {
        let (p, l) = (rotation(&plain, *a), rotation(&layered, *b));
        assert!(l.is_finite() && l.is_normalized(), "{l}");
        differ += usize::from(p.angle_between(l) > 1e-3);
    }
    assert!(differ >= 3, "the layers move {differ} joints");
}

/// The switching crowds (the state-machine benchmark's): the machine moves each Fox through
/// its states at its own times, blending as its schedule says; the hand-set layers pose
/// every joint as the machine does; bevy_animation's transitions follow the same schedule.
#[test]
fn switching_crowds_make_the_same_switches_and_the_machine_poses_as_the_hand_set_layers() {
    use bevy::animation::transition::AnimationTransitions;
    use bevy_quat_anim_workspace::crowd::{
        FOX_STATES, Switcher, Switching, fox_states_for_test, switching_crowd_app,
    };
    let Some((rig, clips)) = fox_states_for_test() else {
        return;
    };
    let count = 5;
    let (mut machine, machine_roots) =
        switching_crowd_app(Switching::StateMachine, count, &rig, &clips);
    let (mut hand, hand_roots) = switching_crowd_app(Switching::HandLayers, count, &rig, &clips);
    let (mut bevy, bevy_roots) =
        switching_crowd_app(Switching::BevyTransitions, count, &rig, &clips);
    let joints = |app: &App, nodes: &[Entity]| -> Vec<Quat> {
        nodes
            .iter()
            .map(|&e| app.world().get::<Transform>(e).unwrap().rotation)
            .collect()
    };
    let (mut switches, mut blending, mut main_changes) = (0, 0, 0);
    let mut last_main = vec![None; count];
    for frame in 0..8 * 60 {
        machine.update();
        hand.update();
        bevy.update();
        if frame < 3 {
            continue;
        }
        let now = machine.world().resource::<Time>().elapsed_secs();
        for f in 0..count {
            let world = machine.world();
            let switcher = world.get::<Switcher>(machine_roots[f].0).unwrap();
            let play = world.get::<PlayStateMachine>(machine_roots[f].0).unwrap();
            assert_eq!(
                play.state().as_deref(),
                Some(FOX_STATES[switcher.state]),
                "frame {frame}, Fox {f}"
            );
            switches += usize::from(switcher.switched);
            let instance = play.machines()[0].instance().unwrap();
            let mut theirs: Vec<f32> = instance.clips().iter().map(|c| c.weight).collect();
            let mut asked: Vec<f32> = (0..3)
                .map(|s| switcher.weight(s, now))
                .filter(|&w| w > 1e-3)
                .collect();
            // A blend's last frame may round to its end on one side and not the other.
            theirs.retain(|&w| w > 1e-3);
            theirs.sort_by(f32::total_cmp);
            asked.sort_by(f32::total_cmp);
            blending += usize::from(asked.len() == 2);
            assert_eq!(theirs.len(), asked.len(), "frame {frame}, Fox {f}");
            for (a, b) in theirs.iter().zip(&asked) {
                assert!(
                    (a - b).abs() < 1e-4,
                    "frame {frame}, Fox {f}: {theirs:?} {asked:?}"
                );
            }
            let (ours, by_hand) = (
                joints(&machine, &machine_roots[f].1),
                joints(&hand, &hand_roots[f].1),
            );
            assert_eq!(ours.len(), rig.names.len());
            for (j, (a, b)) in ours.iter().zip(&by_hand).enumerate() {
                assert!(
                    a.dot(*b).abs() > 1.0 - 1e-6,
                    "frame {frame}, Fox {f}, joint {j}: {a} by the machine, {b} by hand"
                );
            }
            let main = bevy
                .world()
                .get::<AnimationTransitions>(bevy_roots[f].0)
                .unwrap()
                .get_main_animation();
            let their_switcher = bevy.world().get::<Switcher>(bevy_roots[f].0).unwrap();
            assert_eq!(their_switcher, switcher, "one schedule for both");
            if last_main[f].is_some_and(|m| m != main) {
                main_changes += 1;
            }
            last_main[f] = Some(main);
        }
    }
    assert!(switches >= 2 * count, "{switches} switches");
    assert_eq!(main_changes, switches, "bevy_animation switches with them");
    assert!(blending >= switches * 15, "{blending} frames blending");
}

/// The transition-cost benchmark's crowds do what it says: every Fox in an inertialization
/// (or a crossfade) on every frame, none rebinding after the start, and the one-clip crowd
/// in none.
#[test]
fn in_the_transitioning_crowds_every_fox_is_in_a_transition_on_every_frame() {
    use bevy_quat_anim_workspace::crowd::{fox_states_for_test, transitioning_crowd_app};
    let Some((rig, clips)) = fox_states_for_test() else {
        return;
    };
    let bindings = |app: &mut App| -> Vec<u32> {
        let world = app.world_mut();
        let mut poses = world.query::<&SkeletonPose>();
        poses.iter(world).map(SkeletonPose::bindings).collect()
    };
    for mode in [
        None,
        Some(TransitionMode::Inertialize),
        Some(TransitionMode::Crossfade),
    ] {
        let mut app = transitioning_crowd_app((mode, 18), 20, &rig, &clips);
        for _ in 0..40 {
            app.update();
        }
        let before = bindings(&mut app);
        for _ in 0..40 {
            app.update();
            let world = app.world_mut();
            let mut foxes = world.query::<(&ClipBlend, &PlayStateMachine)>();
            assert_eq!(foxes.iter(world).count(), 20);
            for (blend, machine) in foxes.iter(world) {
                let inertializing = blend.switch_inertialization().is_some();
                let crossfading = machine.transition().is_some();
                assert_eq!(
                    (inertializing, crossfading),
                    (
                        mode == Some(TransitionMode::Inertialize),
                        mode == Some(TransitionMode::Crossfade)
                    ),
                    "{mode:?}"
                );
            }
        }
        assert_eq!(before, bindings(&mut app), "{mode:?}: no rebinding");
    }
}
