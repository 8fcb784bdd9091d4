//! Crowds of Foxes, for measuring this plugin against `bevy_animation` on identical work: the
//! Fox's skeleton and Walk clip from the same glTF bytes, spawned N times in a headless app
//! and played by one engine or the other.

use bevy::animation::{AnimatedBy as BevyAnimatedBy, AnimationTargetId, animated_field};
use bevy::prelude::*;
use bevy::time::TimeUpdateStrategy;
use bevy_quat_anim::import::gltf::{clips_from_gltf, node_name};
use bevy_quat_anim::prelude::*;
use bevy_quat_anim::weights_from_shares;
use std::path::Path;
use std::time::Duration;

/// A skeleton as the crowd spawns it: nodes in parent-before-child order.
#[derive(Clone, Debug)]
pub struct Rig {
    /// Node names.
    pub names: Vec<String>,
    /// Parent indices.
    pub parents: Vec<Option<usize>>,
    /// Rest transforms.
    pub rest: Vec<Transform>,
}

impl Rig {
    /// The rig as quat-anim's jobs take it: the same names, parents and rest transforms.
    #[must_use]
    pub fn skeleton(&self) -> bevy_quat_anim::quat_anim::Skeleton {
        use bevy_quat_anim::quat_anim::pose::{JointTransform, LocalPose};
        bevy_quat_anim::quat_anim::Skeleton {
            names: self.names.clone(),
            parents: self.parents.clone(),
            rest: LocalPose::from_joints(self.rest.iter().map(|t| JointTransform {
                rotation: t.rotation.into(),
                translation: t.translation.into(),
                scale: t.scale.into(),
            })),
        }
    }
}

/// The Fox's node hierarchy (scene 0) and its Walk clip, from the file at `path` (found with
/// [`crate::data::FOX`]).
///
/// # Errors
/// When the file cannot be read or has no Walk animation.
pub fn fox(path: &Path) -> Result<(Rig, KeyframeClip), String> {
    let (rig, [walk]) = fox_with(path, ["Walk"])?;
    Ok((rig, walk))
}

/// The Fox's node hierarchy (scene 0) and its animations named `names`, in that order.
///
/// # Errors
/// When the file cannot be read or lacks one of them (named).
pub fn fox_with<const N: usize>(
    path: &Path,
    names: [&str; N],
) -> Result<(Rig, [KeyframeClip; N]), String> {
    let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let file = gltf::Gltf::from_slice(&bytes).map_err(|e| e.to_string())?;
    let scene = file
        .document
        .default_scene()
        .or_else(|| file.document.scenes().next())
        .ok_or("no scene")?;
    let mut rig = Rig {
        names: Vec::new(),
        parents: Vec::new(),
        rest: Vec::new(),
    };
    let mut stack: Vec<(gltf::Node, Option<usize>)> = scene.nodes().map(|n| (n, None)).collect();
    while let Some((node, parent)) = stack.pop() {
        let (t, [x, y, z, w], s) = node.transform().decomposed();
        rig.names.push(node_name(&node));
        rig.parents.push(parent);
        rig.rest.push(Transform {
            translation: Vec3::from(t),
            rotation: Quat::from_xyzw(x, y, z, w),
            scale: Vec3::from(s),
        });
        let index = rig.names.len() - 1;
        stack.extend(node.children().map(|c| (c, Some(index))));
    }
    let mut clips = clips_from_gltf(&bytes).map_err(|e| e.to_string())?;
    let mut picked = Vec::with_capacity(N);
    for name in names {
        let at = clips
            .iter()
            .position(|(n, _)| n == name)
            .ok_or_else(|| format!("{}: no {name} animation", path.display()))?;
        picked.push(clips.swap_remove(at).1);
    }
    let picked: [KeyframeClip; N] = picked
        .try_into()
        .map_err(|_| "the clips picked are as many as named".to_owned())?;
    Ok((rig, picked))
}

/// The Fox's rig and Walk for a test or benchmark, from [`crate::data::FOX`]: `None` (and
/// a line saying the test skipped) where the file is absent.
///
/// # Panics
/// When the file is there but does not import.
#[must_use]
pub fn fox_for_test() -> Option<(Rig, KeyframeClip)> {
    let path = crate::data::FOX.for_test()?;
    Some(fox(&path).unwrap_or_else(|e| panic!("{e}")))
}

/// Which engine plays the crowd.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Engine {
    /// This plugin: a `PlayClip` per skeleton, `Joint`s bound by name.
    QuatAnim,
    /// `bevy_animation`: an `AnimationPlayer` and graph per skeleton, `AnimationTargetId`s.
    BevyAnimation,
    /// Neither: the same skeletons, never animated. The floor both engines stand on, so the
    /// animation's own cost is what lies above it.
    Still,
}

impl Engine {
    /// Every engine, in the order the benchmark runs them.
    pub const ALL: [Self; 3] = [Self::QuatAnim, Self::BevyAnimation, Self::Still];

    /// The engine's name in benchmark ids (criterion's folder names), which the plot reads.
    #[must_use]
    pub const fn id(self) -> &'static str {
        match self {
            Self::QuatAnim => "quat_anim",
            Self::BevyAnimation => "bevy_animation",
            Self::Still => "still",
        }
    }
}

/// The Fox's units: its glTF's nodes are in centimetres (it stands about 1 m tall at 100).
pub const FOX_METRES_PER_UNIT: f32 = 0.01;

/// `clip` compressed for `rig` at the default budget (0.01 cm, in the Fox's
/// [`FOX_METRES_PER_UNIT`]): what the compressed crowd plays.
///
/// # Errors
/// What compressing refused.
pub fn compressed_clip(rig: &Rig, clip: &KeyframeClip) -> Result<KeyframeClip, String> {
    use bevy_quat_anim::quat_anim::compress::CompressionSettings;
    let settings = CompressionSettings::in_units(FOX_METRES_PER_UNIT);
    clip.compress(&rig.skeleton(), &settings)
        .map(|(compressed, _)| compressed)
        .map_err(|e| e.to_string())
}

/// The same clip as a `bevy_animation` clip: a curve per track, targets named by the path of
/// node names from the root, as Bevy's glTF loader names them.
#[must_use]
pub fn bevy_clip(rig: &Rig, clip: &KeyframeClip) -> AnimationClip {
    let mut out = AnimationClip::default();
    for (i, name) in rig.names.iter().enumerate() {
        let Some(track) = clip.track(name) else {
            continue;
        };
        let target = target_id(rig, i);
        let times = track.rotation.times().iter().copied();
        let keys = track.rotation.keys().iter().map(|&q| Quat::from(q));
        if let Ok(curve) = UnevenSampleAutoCurve::new(times.zip(keys)) {
            out.add_curve_to_target(
                target,
                AnimatableCurve::new(animated_field!(Transform::rotation), curve),
            );
        }
        if let Some(tr) = &track.translation {
            let values = tr.values().iter().map(|&v| Vec3::from(v));
            if let Ok(curve) = UnevenSampleAutoCurve::new(tr.times().iter().copied().zip(values)) {
                out.add_curve_to_target(
                    target,
                    AnimatableCurve::new(animated_field!(Transform::translation), curve),
                );
            }
        }
    }
    out
}

fn target_id(rig: &Rig, mut i: usize) -> AnimationTargetId {
    let mut path = vec![Name::new(rig.names[i].clone())];
    while let Some(p) = rig.parents[i] {
        path.push(Name::new(rig.names[p].clone()));
        i = p;
    }
    path.reverse();
    AnimationTargetId::from_names(path.iter())
}

/// Runs one frame as `App::update` does, timing only `PostUpdate`, where both engines' (and
/// no other) systems run in a crowd app without propagation: the animation systems alone,
/// executor hand-offs included, without the rest of Bevy's frame.
pub fn update_timing_post_update(app: &mut App) -> std::time::Duration {
    use bevy::app::{First, Last, PostUpdate, PreUpdate, Update};
    use bevy::ecs::schedule::ScheduleLabel;
    let world = app.world_mut();
    // A schedule no plugin added a system to does not exist: nothing to run, so the error
    // of running it is dropped.
    for schedule in [First.intern(), PreUpdate.intern(), Update.intern()] {
        let _ = world.try_run_schedule(schedule);
    }
    let start = std::time::Instant::now();
    let _ = world.try_run_schedule(PostUpdate);
    let elapsed = start.elapsed();
    let _ = world.try_run_schedule(Last);
    world.clear_trackers();
    elapsed
}

/// A headless app playing `count` Foxes with `engine` at a fixed 1/60 s step; with
/// `propagate`, Bevy's transform propagation runs too (the whole frame), without it only the
/// animation systems do. Returns the app and, per skeleton, its node entities in rig order.
// One app per engine, the three arms side by side so the benchmark's setups stay alike.
pub fn crowd_app(
    engine: Engine,
    count: usize,
    propagate: bool,
    rig: &Rig,
    clip: &KeyframeClip,
) -> (App, Vec<Vec<Entity>>) {
    let mut app = App::new();
    app.add_plugins((MinimalPlugins, AssetPlugin::default()));
    if propagate {
        app.add_plugins(TransformPlugin);
    }
    match engine {
        Engine::QuatAnim => {
            app.add_plugins(QuatAnimPlugin);
        }
        Engine::BevyAnimation => {
            app.add_plugins(bevy::animation::AnimationPlugin);
        }
        Engine::Still => {}
    }
    app.insert_resource(TimeUpdateStrategy::ManualDuration(Duration::from_secs_f64(
        1.0 / 60.0,
    )));
    let world = app.world_mut();
    // Each engine's clip asset, in the asset store its plugin made.
    let (ours, graph, index) = match engine {
        Engine::BevyAnimation => {
            let clip = world
                .resource_mut::<Assets<AnimationClip>>()
                .add(bevy_clip(rig, clip));
            let (graph, index) = AnimationGraph::from_clip(clip);
            (
                None,
                Some(world.resource_mut::<Assets<AnimationGraph>>().add(graph)),
                Some(index),
            )
        }
        Engine::QuatAnim => (
            Some(
                world
                    .resource_mut::<Assets<KeyframeClip>>()
                    .add(clip.clone()),
            ),
            None,
            None,
        ),
        Engine::Still => (None, None, None),
    };
    let side = (count as f32).sqrt().ceil() as usize;
    let mut skeletons = Vec::with_capacity(count);
    for s in 0..count {
        let at = Transform::from_xyz((s % side) as f32 * 2.0, 0.0, (s / side) as f32 * 2.0);
        let root = match engine {
            Engine::QuatAnim => world
                .spawn((at, PlayClip::new(ours.clone().unwrap_or_default())))
                .id(),
            Engine::BevyAnimation => {
                let mut player = AnimationPlayer::default();
                player.play(index.unwrap_or_default()).repeat();
                world
                    .spawn((
                        at,
                        player,
                        AnimationGraphHandle(graph.clone().unwrap_or_default()),
                    ))
                    .id()
            }
            Engine::Still => world.spawn(at).id(),
        };
        let mut nodes: Vec<Entity> = Vec::with_capacity(rig.names.len());
        for (i, name) in rig.names.iter().enumerate() {
            let parent = rig.parents[i].map_or(root, |p| nodes[p]);
            let mut e = world.spawn((rig.rest[i], ChildOf(parent), Name::new(name.clone())));
            match engine {
                Engine::QuatAnim => {
                    e.insert(Joint::new(name.clone()));
                }
                Engine::BevyAnimation => {
                    e.insert((target_id(rig, i), BevyAnimatedBy(root)));
                }
                Engine::Still => {}
            }
            nodes.push(e.id());
        }
        skeletons.push(nodes);
    }
    (app, skeletons)
}

/// How a crowd's additive layer is weighted (see [`add_additive_layer`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LayerWeights {
    /// Set once.
    Constant,
    /// Set on every skeleton every frame, as a game sets aim or lean weights.
    EveryFrame,
}

impl LayerWeights {
    /// The name in benchmark ids.
    #[must_use]
    pub const fn id(self) -> &'static str {
        match self {
            Self::Constant => "constant",
            Self::EveryFrame => "every_frame",
        }
    }
}

/// Adds to every skeleton of a [`crowd_app`] of [`Engine::QuatAnim`] an additive layer over
/// `joints` of `clip`'s tracks (its own keys, as offsets), at weight 0.5, and with
/// [`LayerWeights::EveryFrame`] a system in `Update` that sets every skeleton's layer weights
/// each frame (with [`LayerWeights::Constant`], one that only reads them).
pub fn add_additive_layer(
    app: &mut App,
    clip: &KeyframeClip,
    joints: usize,
    weights: LayerWeights,
) {
    let layer = clip
        .tracks()
        .take(joints)
        .fold(KeyframeClip::new(), |layer, (name, track)| {
            layer.with_track(name, track.clone())
        });
    let world = app.world_mut();
    let layer = world.resource_mut::<Assets<KeyframeClip>>().add(layer);
    let mut players = world.query::<&mut PlayClip>();
    for mut play in players.iter_mut(world) {
        let walk = play.clip.clone();
        *play = PlayClip::new(walk).with_additive(layer.clone(), 0.5);
    }
    // Both variants run a system over every skeleton's layers, so the difference is the
    // change itself, not the cost of a game's system existing.
    match weights {
        LayerWeights::EveryFrame => {
            app.add_systems(
                Update,
                |time: Res<Time>, mut players: Query<&mut PlayClip>| {
                    let weight = 0.5 + 0.4 * (time.elapsed_secs() * 3.0).sin();
                    for mut play in &mut players {
                        for layer in &mut play.layers {
                            layer.weight = weight;
                        }
                    }
                },
            );
        }
        LayerWeights::Constant => {
            app.add_systems(Update, |players: Query<&PlayClip>| {
                let total: f32 = players
                    .iter()
                    .flat_map(|p| &p.layers)
                    .map(|l| l.weight)
                    .sum();
                std::hint::black_box(total);
            });
        }
    }
}

/// Gives every skeleton of a [`crowd_app`] of [`Engine::QuatAnim`] three layers over its
/// walk, for a four-layer masked blend: the walk again on its own clock half a cycle ahead,
/// at weight 0.5, masked to the third node and below; the walk a quarter cycle ahead at 0.7,
/// masked to the middle node and below; and the additive layer of [`add_additive_layer`] at
/// 0.5. Every layer is sampled and blended every frame.
pub fn add_masked_layers(app: &mut App, rig: &Rig, clip: &KeyframeClip) {
    let world = app.world_mut();
    let offsets = clip
        .tracks()
        .take(3)
        .fold(KeyframeClip::new(), |layer, (name, track)| {
            layer.with_track(name, track.clone())
        });
    let additive = world.resource_mut::<Assets<KeyframeClip>>().add(offsets);
    let ahead = |fraction: f32| AnimationClock::default().with_time(fraction * clip.duration());
    let (upper, middle) = (rig.names[2].clone(), rig.names[rig.names.len() / 2].clone());
    let mut players = world.query::<&mut PlayClip>();
    for mut play in players.iter_mut(world) {
        let walk = play.clip.clone();
        *play = PlayClip::new(walk.clone())
            .with_layer(
                ClipLayer::new(walk.clone())
                    .with_weight(0.5)
                    .with_clock(ahead(0.5))
                    .with_mask(LayerMask::new().with_below(upper.clone(), 1.0)),
            )
            .with_layer(
                ClipLayer::new(walk)
                    .with_weight(0.7)
                    .with_clock(ahead(0.25))
                    .with_mask(LayerMask::new().with_below(middle.clone(), 1.0)),
            )
            .with_additive(additive.clone(), 0.5);
    }
}

/// The layer stacks issue 26's goals price, each over the Fox crowd's walk
/// ([`Layering::add`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Layering {
    /// An additive layer over 3 joints ([`add_additive_layer`]).
    Additive,
    /// The walk a quarter cycle ahead at full weight, masked to one leg ([`add_leg_layer`]).
    Leg,
    /// The four-layer masked stack ([`add_masked_layers`]).
    Four,
}

impl Layering {
    /// Every stack, in the order the benchmark reports them.
    pub const ALL: [Self; 3] = [Self::Additive, Self::Leg, Self::Four];

    /// The name in benchmark ids and on `crowd_profile`'s command line.
    #[must_use]
    pub const fn id(self) -> &'static str {
        match self {
            Self::Additive => "additive_over_3_joints",
            Self::Leg => "masked_override_over_a_leg",
            Self::Four => "four_layers",
        }
    }

    /// Gives every skeleton of a [`crowd_app`] of [`Engine::QuatAnim`] this stack.
    pub fn add(self, app: &mut App, rig: &Rig, clip: &KeyframeClip) {
        match self {
            Self::Additive => add_additive_layer(app, clip, 3, LayerWeights::Constant),
            Self::Leg => add_leg_layer(app, rig, clip),
            Self::Four => add_masked_layers(app, rig, clip),
        }
    }
}

/// Gives every skeleton of a [`crowd_app`] of [`Engine::QuatAnim`] one override layer over
/// its walk: the walk again on its own clock a quarter cycle ahead, at full weight, masked
/// to the left leg (its first joint and below: 4 of the Fox's joints).
pub fn add_leg_layer(app: &mut App, rig: &Rig, clip: &KeyframeClip) {
    let leg = rig
        .names
        .iter()
        .find(|n| n.contains("LeftLeg01"))
        .or(rig.names.last())
        .cloned()
        .unwrap_or_default();
    let ahead = AnimationClock::default().with_time(0.25 * clip.duration());
    let world = app.world_mut();
    let mut players = world.query::<&mut PlayClip>();
    for mut play in players.iter_mut(world) {
        let walk = play.clip.clone();
        *play = PlayClip::new(walk.clone()).with_layer(
            ClipLayer::new(walk)
                .with_clock(ahead.clone())
                .with_mask(LayerMask::new().with_below(leg.clone(), 1.0)),
        );
    }
}

/// The Fox's animations a switching crowd moves between, in order: each Fox goes from one
/// to the next (and from the last to the first) at its own random times.
pub const FOX_STATES: [&str; 3] = ["Survey", "Walk", "Run"];

/// How long each switch blends, seconds: linear, as bevy_animation's transitions are.
pub const SWITCH_SECONDS: f32 = 0.3;

/// The Fox's rig and its [`FOX_STATES`] clips for a test or benchmark, from
/// [`crate::data::FOX`]: `None` where the file is absent.
///
/// # Panics
/// When the file is there but does not import.
#[must_use]
pub fn fox_states_for_test() -> Option<(Rig, [KeyframeClip; 3])> {
    let path = crate::data::FOX.for_test()?;
    Some(fox_with(&path, FOX_STATES).unwrap_or_else(|e| panic!("{e}")))
}

/// Who moves a switching crowd's Foxes between their states ([`switching_crowd_app`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Switching {
    /// A [`PlayStateMachine`] per Fox of Survey → Walk → Run → Survey, each transition on
    /// the trigger `next`: the game pulls the trigger, the machine does the rest.
    StateMachine,
    /// The same clips as a [`PlayClip`]'s three layers on their own clocks, whose weights a
    /// game's system sets every frame for the same blends (and whose clocks it restarts as
    /// they come in): what a game without a machine writes, and the layers a machine makes.
    HandLayers,
    /// bevy_animation: an `AnimationPlayer`, a graph of the three clips and Bevy's
    /// `AnimationTransitions`, `play` called on each switch.
    BevyTransitions,
}

impl Switching {
    /// Every driver, in the order the benchmark runs them.
    pub const ALL: [Self; 3] = [Self::StateMachine, Self::HandLayers, Self::BevyTransitions];

    /// The name in benchmark ids.
    #[must_use]
    pub const fn id(self) -> &'static str {
        match self {
            Self::StateMachine => "state_machine",
            Self::HandLayers => "hand_layers",
            Self::BevyTransitions => "bevy_transitions",
        }
    }
}

/// A Fox's schedule of switches: its state (an index into [`FOX_STATES`]), the one it left,
/// when it switched last and when it switches next, drawn from its own random sequence.
#[derive(Component, Clone, Debug, PartialEq)]
pub struct Switcher {
    /// The state it is in (or blending into).
    pub state: usize,
    /// The state it left last.
    pub from: usize,
    /// Seconds since the app started at its last switch (before the first, far enough back
    /// that its first state plays whole).
    pub since: f32,
    /// When it switches next.
    pub next_at: f32,
    /// Whether it switched this frame.
    pub switched: bool,
    /// Its random sequence (xorshift64).
    seed: u64,
}

impl Switcher {
    /// Fox `index`'s schedule: in Survey, its first switch 1 to 3 s in.
    #[must_use]
    pub fn new(index: usize) -> Self {
        let mut switcher = Self {
            state: 0,
            from: 0,
            since: -SWITCH_SECONDS,
            next_at: 0.0,
            switched: false,
            seed: 0x9E37_79B9_7F4A_7C15 ^ (index as u64 + 1).wrapping_mul(0xBF58_476D_1CE4_E5B9),
        };
        switcher.next_at = switcher.interval();
        switcher
    }

    /// The next wait, 1 to 3 s.
    fn interval(&mut self) -> f32 {
        self.seed ^= self.seed << 13;
        self.seed ^= self.seed >> 7;
        self.seed ^= self.seed << 17;
        1.0 + 2.0 * (self.seed >> 40) as f32 / (1u64 << 24) as f32
    }

    /// The weight of `state` at `now`: the linear blend from the state left to the one
    /// entered, over [`SWITCH_SECONDS`].
    #[must_use]
    pub fn weight(&self, state: usize, now: f32) -> f32 {
        let entered = ((now - self.since) / SWITCH_SECONDS).clamp(0.0, 1.0);
        match (state == self.state, state == self.from) {
            (true, _) => entered,
            (false, true) => 1.0 - entered,
            (false, false) => 0.0,
        }
    }
}

/// Moves each Fox's schedule on: the Foxes whose time has come switch to their next state.
fn switch_schedules(time: Res<Time>, mut switchers: Query<&mut Switcher>) {
    let now = time.elapsed_secs();
    for mut s in &mut switchers {
        s.switched = now >= s.next_at;
        if s.switched {
            s.from = s.state;
            s.state = (s.state + 1) % FOX_STATES.len();
            s.since = now;
            let wait = s.interval();
            s.next_at += wait;
        }
    }
}

/// [`Switching::StateMachine`]: pulls each switching Fox's trigger.
fn trigger_machines(mut foxes: Query<(&Switcher, &mut PlayStateMachine)>) {
    for (s, mut machine) in &mut foxes {
        if s.switched {
            machine.trigger("next");
        }
    }
}

/// [`Switching::HandLayers`]: each Fox's layer weights for its blend, set every frame from
/// its states' shares ([`weights_from_shares`]: the base under the layers holds none), and a
/// layer's clock restarted as it comes in (its weight rising from 0, the frame after the
/// switch: a machine's entered state starts at 0 on the switch's frame).
fn weigh_layers(time: Res<Time>, mut foxes: Query<(&Switcher, &mut PlayClip)>) {
    let now = time.elapsed_secs();
    for (s, mut play) in &mut foxes {
        let shares = (0..play.layers.len()).map(|state| s.weight(state, now));
        let weights = weights_from_shares(0.0, shares);
        for (layer, weight) in play.layers.iter_mut().zip(weights) {
            if layer.weight == 0.0 && weight > 0.0 {
                layer.clock = Some(AnimationClock::default());
            }
            layer.weight = weight;
        }
    }
}

/// [`Switching::BevyTransitions`]: `AnimationTransitions::play` on each switch.
fn play_transitions(
    nodes: Res<FoxNodes>,
    mut foxes: Query<(&Switcher, &mut AnimationPlayer, &mut AnimationTransitions)>,
) {
    for (s, mut player, mut transitions) in &mut foxes {
        if s.switched {
            transitions
                .play(
                    &mut player,
                    nodes.0[s.state],
                    Duration::from_secs_f32(SWITCH_SECONDS),
                )
                .repeat();
        }
    }
}

/// The graph nodes of [`FOX_STATES`] in a bevy_animation switching crowd.
#[derive(Resource)]
struct FoxNodes(Vec<AnimationNodeIndex>);

/// A machine of [`FOX_STATES`], Survey first, each to the next on the trigger `next`,
/// blending linearly over [`SWITCH_SECONDS`].
#[must_use]
pub fn switching_machine() -> bevy_quat_anim::quat_anim::state_machine::MachineDesc {
    switching_machine_over(SWITCH_SECONDS)
}

/// [`switching_machine`], its transitions over `seconds`.
#[must_use]
pub fn switching_machine_over(
    seconds: f32,
) -> bevy_quat_anim::quat_anim::state_machine::MachineDesc {
    use bevy_quat_anim::quat_anim::state_machine::{
        Condition, Curve, From, Interruption, MachineDesc, MotionDesc, ParameterDesc,
        ParameterKind, StateDesc, TransitionDesc,
    };
    let n = FOX_STATES.len();
    MachineDesc {
        parameters: vec![ParameterDesc {
            name: "next".into(),
            kind: ParameterKind::Trigger,
        }],
        entry: FOX_STATES[0].into(),
        states: FOX_STATES
            .iter()
            .map(|name| StateDesc {
                name: (*name).into(),
                motion: MotionDesc::Clip((*name).into()),
                speed: 1.0,
                looping: true,
            })
            .collect(),
        transition_mode: None,
        transitions: (0..n)
            .map(|i| TransitionDesc {
                from: From::State(FOX_STATES[i].into()),
                to: FOX_STATES[(i + 1) % n].into(),
                when: vec![Condition::Trigger("next".into())],
                exit_time: None,
                duration: seconds,
                curve: Curve::Linear,
                interruption: Interruption::NextState,
                mode: None,
            })
            .collect(),
    }
}

/// A Fox of a [`transitioning_crowd_app`]: every how many frames it switches, and on which
/// of them.
#[derive(Component, Clone, Copy, Debug)]
struct SwitchPhase {
    every: u32,
    on: u32,
}

/// Pulls each transitioning Fox's trigger on its phase's frames.
fn switch_on_phase(mut frame: Local<u32>, mut foxes: Query<(&SwitchPhase, &mut PlayStateMachine)>) {
    *frame = frame.wrapping_add(1);
    for (phase, mut machine) in &mut foxes {
        if *frame % phase.every == phase.on {
            machine.trigger("next");
        }
    }
}

/// The [`FOX_STATES`] clips added to a crowd's world, and the [`switching_machine_over`]
/// `seconds` that plays them.
fn fox_machine(
    world: &mut World,
    clips: &[KeyframeClip; 3],
    seconds: f32,
) -> (Vec<Handle<KeyframeClip>>, Handle<AnimationStateMachine>) {
    let handles: Vec<Handle<KeyframeClip>> = {
        let mut assets = world.resource_mut::<Assets<KeyframeClip>>();
        clips.iter().map(|c| assets.add(c.clone())).collect()
    };
    let machine = AnimationStateMachine {
        desc: switching_machine_over(seconds),
        clips: FOX_STATES
            .iter()
            .zip(&handles)
            .map(|(n, h)| ((*n).to_owned(), h.clone()))
            .collect(),
        spaces: vec![],
    };
    let machine = world
        .resource_mut::<Assets<AnimationStateMachine>>()
        .add(machine);
    (handles, machine)
}

/// The whole frame (propagation on, at a fixed 1/60 s step) of `count` Foxes, each on a
/// [`switching_machine_over`] the seconds of `every` frames: with `mode`, each switches to
/// its next state every `every` frames by that mode, the Foxes' phases spread over them, so
/// every Fox is in a transition on every frame and one in `every` starts one; with `None`,
/// each plays Survey, one clip through the same machine. What issue 25's cost compares: a
/// frame of inertializing against one of a single clip and one of crossfades.
pub fn transitioning_crowd_app(
    (mode, every): (Option<TransitionMode>, u32),
    count: usize,
    rig: &Rig,
    clips: &[KeyframeClip; 3],
) -> App {
    let every = every.max(1);
    let (mut app, skeletons) = crowd_app(Engine::QuatAnim, count, true, rig, &clips[0]);
    let world = app.world_mut();
    let (handles, machine) = fox_machine(world, clips, every as f32 / 60.0);
    for (i, nodes) in skeletons.iter().enumerate() {
        let Some(root) = nodes
            .first()
            .and_then(|n| world.get::<ChildOf>(*n))
            .map(ChildOf::parent)
        else {
            continue;
        };
        let mut play = PlayStateMachine::new(machine.clone());
        play.set_transition_mode(mode);
        let mut fox = world.entity_mut(root);
        fox.insert((PlayClip::new(handles[0].clone()), play));
        if mode.is_some() {
            fox.insert(SwitchPhase {
                every,
                on: i as u32 % every,
            });
        }
    }
    app.add_systems(Update, switch_on_phase);
    app
}

/// A headless app of `count` Foxes that move between [`FOX_STATES`] at their own random
/// times ([`Switcher`]), driven as `switching` says, at a fixed 1/60 s step and without
/// transform propagation (the animation's work alone). Returns the app and, per Fox, its
/// root and its node entities in rig order.
pub fn switching_crowd_app(
    switching: Switching,
    count: usize,
    rig: &Rig,
    clips: &[KeyframeClip; 3],
) -> (App, Vec<(Entity, Vec<Entity>)>) {
    let engine = match switching {
        Switching::BevyTransitions => Engine::BevyAnimation,
        Switching::StateMachine | Switching::HandLayers => Engine::QuatAnim,
    };
    let (mut app, skeletons) = crowd_app(engine, count, false, rig, &clips[0]);
    let roots: Vec<Entity> = skeletons
        .iter()
        .filter_map(|nodes| {
            let world = app.world();
            world.get::<ChildOf>(*nodes.first()?).map(ChildOf::parent)
        })
        .collect();
    let world = app.world_mut();
    match switching {
        Switching::StateMachine | Switching::HandLayers => {
            let (handles, machine) = fox_machine(world, clips, SWITCH_SECONDS);
            let machine = (switching == Switching::StateMachine).then_some(machine);
            for (i, &root) in roots.iter().enumerate() {
                let mut play = PlayClip::new(handles[0].clone());
                if machine.is_none() {
                    for clip in &handles {
                        play = play.with_layer(
                            ClipLayer::new(clip.clone())
                                .with_weight(0.0)
                                .with_clock(AnimationClock::default()),
                        );
                    }
                }
                let mut fox = world.entity_mut(root);
                fox.insert((play, Switcher::new(i)));
                if let Some(machine) = &machine {
                    fox.insert(PlayStateMachine::new(machine.clone()));
                }
            }
            if switching == Switching::StateMachine {
                app.add_systems(Update, (switch_schedules, trigger_machines).chain());
            } else {
                app.add_systems(Update, (switch_schedules, weigh_layers).chain());
            }
        }
        Switching::BevyTransitions => {
            let handles: Vec<Handle<AnimationClip>> = {
                let mut assets = world.resource_mut::<Assets<AnimationClip>>();
                clips
                    .iter()
                    .map(|c| assets.add(bevy_clip(rig, c)))
                    .collect()
            };
            let (graph, nodes) = AnimationGraph::from_clips(handles);
            let graph = world.resource_mut::<Assets<AnimationGraph>>().add(graph);
            for (i, &root) in roots.iter().enumerate() {
                let mut player = AnimationPlayer::default();
                let mut transitions = AnimationTransitions::new();
                transitions
                    .play(&mut player, nodes[0], Duration::ZERO)
                    .repeat();
                world.entity_mut(root).insert((
                    player,
                    transitions,
                    AnimationGraphHandle(graph.clone()),
                    Switcher::new(i),
                ));
            }
            world.insert_resource(FoxNodes(nodes));
            app.add_systems(Update, (switch_schedules, play_transitions).chain());
        }
    }
    (app, roots.into_iter().zip(skeletons).collect())
}
