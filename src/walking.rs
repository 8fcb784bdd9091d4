//! The walking digital actor: its scene, and the windowed, headless and screenshot runs that
//! `examples/walking.rs` exposes.

use crate::gait;
use crate::script::{Cue, CueValue, Script};
use bevy::prelude::*;
use bevy::time::TimeUpdateStrategy;
use bevy_quat_anim::clip::load_error_message;
use bevy_quat_anim::ik::FootPlacement;
use bevy_quat_anim::prelude::*;
use bevy_quat_anim::{AnimatedJoints, BlendSpace};
use std::fmt;
use std::time::Duration;

/// The project's asset folder.
pub const ASSETS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/assets");
/// The actor's skeleton, under [`ASSETS`].
pub const SKELETON: &str = "skeletons/humanoid.skeleton.ron";
/// The walk cycle, under [`ASSETS`].
pub const WALK: &str = "clips/walk.qanim.ron";
/// The idle clip, under [`ASSETS`].
pub const IDLE: &str = "clips/idle.qanim.ron";
/// The run, under [`ASSETS`].
pub const RUN: &str = "clips/run.qanim.ron";
/// The jump, under [`ASSETS`].
pub const JUMP: &str = "clips/jump.qanim.ron";
/// The locomotion blend space (idle, walk, run by speed), under [`ASSETS`].
pub const LOCOMOTION: &str = "clips/locomotion.blend.ron";
/// The actor's state machine (standing, and moving by the locomotion), under [`ASSETS`].
pub const STATES: &str = "states/actor.states.ron";

/// Marks the actor's root: it carries the clock, the [`PlayClip`] and the
/// [`PlayStateMachine`] of [`STATES`], and root motion moves it.
#[derive(Component)]
pub struct Actor;

/// What the player (or a headless run) asks of the actor: a speed along its heading and a
/// turn rate. [`SteeringPlugin`] feeds the speed to the state machine's `speed` (its
/// locomotion's root motion then moves the actor at it) and turns the actor about its
/// planted foot.
#[derive(Component, Clone, Copy, Debug, PartialEq)]
pub struct Steering {
    /// Metres per second, 0 (idle) to the run's 3.
    pub speed: f32,
    /// Radians per second about +Y, counter-clockwise from above (left).
    pub turn: f32,
}

impl Default for Steering {
    fn default() -> Self {
        Self {
            speed: 1.0,
            turn: 0.0,
        }
    }
}

/// The actor's assets, loaded at startup.
#[derive(Resource, Clone)]
pub struct ActorAssets {
    /// The skeleton.
    pub skeleton: Handle<SkeletonDesc>,
    /// The walk cycle.
    pub walk: Handle<KeyframeClip>,
    /// Standing at ease.
    pub idle: Handle<KeyframeClip>,
    /// The run.
    pub run: Handle<KeyframeClip>,
    /// Idle, walk and run by speed.
    pub locomotion: Handle<BlendSpace>,
    /// What the actor does, by its parameters.
    pub states: Handle<AnimationStateMachine>,
}

/// Spawns the actor once its skeleton has loaded; with `render`, a body of capsules, spheres
/// and boxes on its bones.
pub struct ActorPlugin {
    /// Give the bones meshes (needs Bevy's rendering plugins).
    pub render: bool,
}

impl Plugin for ActorPlugin {
    fn build(&self, app: &mut App) {
        app.init_resource::<Transitions>()
            .add_systems(Startup, load_assets)
            .add_systems(Update, set_transitions);
        if self.render {
            app.add_systems(Update, spawn_actor::<true>);
        } else {
            app.add_systems(Update, spawn_actor::<false>);
        }
    }
}

/// How every transition of the actor's machine, and each of its waves, goes (`None`: as
/// the machine's asset names them): `--transition`, the window's and the headless run's.
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Transitions(pub Option<TransitionMode>);

/// Gives a newly spawned actor's machine the [`Transitions`] mode (the panel may change it
/// from there).
fn set_transitions(
    transitions: Res<Transitions>,
    mut actors: Query<&mut PlayStateMachine, (With<Actor>, Added<PlayStateMachine>)>,
) {
    for mut machine in &mut actors {
        machine.set_transition_mode(transitions.0);
    }
}

fn load_assets(mut commands: Commands, server: Res<AssetServer>) {
    commands.insert_resource(ActorAssets {
        skeleton: server.load(SKELETON),
        walk: server.load(WALK),
        idle: server.load(IDLE),
        run: server.load(RUN),
        locomotion: server.load(LOCOMOTION),
        states: server.load(STATES),
    });
}

/// A wave of the right hand, authored here in degrees: the upper arm raised 150° out to the
/// side, the forearm swinging between −45° and 5° twice a second. Played as a layer over
/// the walk, masked to the right arm.
///
/// # Errors
/// None in practice: the keys are finite and their times increase; a [`TrackError`] would
/// say otherwise.
///
/// [`TrackError`]: bevy_quat_anim::quat_anim::TrackError
pub fn wave_clip() -> Result<KeyframeClip, bevy_quat_anim::quat_anim::TrackError> {
    use bevy_quat_anim::quat_anim::{Interpolation, Quat as Q, RotationTrack, Vec3 as V};
    let about_x = |degrees: f32| Q::from_axis_angle(V::X, degrees.to_radians());
    let raised = RotationTrack::new(vec![0.0], [about_x(-150.0)], Interpolation::Slerp)?;
    let swing = [-45.0, 5.0, -45.0, 5.0, -45.0].map(about_x);
    let forearm = RotationTrack::new(vec![0.0, 0.25, 0.5, 0.75, 1.0], swing, Interpolation::Squad)?;
    Ok(KeyframeClip::new()
        .with_track("r_upper_arm", KeyframeTrack::new(raised))
        .with_track("r_forearm", KeyframeTrack::new(forearm))
        .with_duration(1.0))
}

/// The actor's wave clip ([`wave_clip`]), on its root: what [`wave`] plays once.
#[derive(Component, Clone, Debug)]
pub struct WaveClip(pub Handle<KeyframeClip>);

/// The joints a wave covers: the right arm.
fn right_arm() -> LayerMask {
    LayerMask::new().with_below("r_upper_arm", 1.0)
}

/// Waves once over whatever the actor does (E in the window, `wave` in a `--script`): the
/// wave clip as a one-shot on the right arm, blended in over 0.25 s and out over 0.3 s,
/// interrupting a wave still playing.
pub fn wave(machine: &mut PlayStateMachine, clip: &WaveClip) {
    machine.play_once(
        OneShot::new("right arm", clip.0.clone())
            .with_mask(right_arm())
            .with_blends(0.25, 0.3),
    );
}

/// Jumps (Space in the window, `jump` in a `--script`): the actor's machine's `jump` trigger,
/// which takes it from standing or moving into the jump state; a trigger pulled mid-jump
/// waits for the landing. Whether the machine has the trigger.
pub fn jump(machine: &mut PlayStateMachine) -> bool {
    machine.trigger("jump")
}

/// The right-hand wave as the actor plays it: an override layer over the right arm, on its
/// own looping clock, at `weight`.
#[must_use]
pub fn wave_layer(clip: Handle<KeyframeClip>, weight: f32) -> ClipLayer {
    ClipLayer::new(clip)
        .with_name("wave")
        .with_weight(weight)
        .with_mask(right_arm())
        .with_clock(AnimationClock::default())
}

/// The materials and meshes of the body, created once.
struct Body {
    skin: Handle<StandardMaterial>,
    cloth: Handle<StandardMaterial>,
    joint: Handle<StandardMaterial>,
}

// The body, part by part: most of its length is the parts' sizes and materials (data).
fn spawn_actor<const RENDER: bool>(
    mut commands: Commands,
    assets: Option<Res<ActorAssets>>,
    skeletons: Res<Assets<SkeletonDesc>>,
    actors: Query<(), With<Actor>>,
    mut meshes: Option<ResMut<Assets<Mesh>>>,
    mut materials: Option<ResMut<Assets<StandardMaterial>>>,
    mut clips: ResMut<Assets<KeyframeClip>>,
) {
    let Some(assets) = assets else { return };
    if !actors.is_empty() {
        return;
    }
    let Some(desc) = skeletons.get(&assets.skeleton) else {
        return;
    };
    // The locomotion plays over the idle; the wave starts at weight 0 (the panel's slider
    // brings it in) and stays over the locomotion.
    let mut play = PlayClip::new(assets.idle.clone());
    let mut wave_handle = None;
    if let Ok(wave) = wave_clip() {
        let handle = clips.add(wave);
        play = play.with_layer(wave_layer(handle.clone(), 0.0));
        wave_handle = Some(WaveClip(handle));
    }
    let steering = Steering::default();
    let mut machine = PlayStateMachine::new(assets.states.clone());
    machine.set_float("speed", steering.speed);
    let root = commands
        .spawn((
            Actor,
            Name::new("actor"),
            play,
            machine,
            steering,
            Transform::default(),
        ))
        .id();
    if let Some(wave) = wave_handle {
        commands.entity(root).insert(wave);
    }
    if !RENDER {
        desc.spawn(&mut commands, root);
        return;
    }
    let (Some(meshes), Some(materials)) = (meshes.as_deref_mut(), materials.as_deref_mut()) else {
        return;
    };
    commands.entity(root).insert(Visibility::default());
    let body = Body {
        skin: materials.add(StandardMaterial {
            base_color: Color::srgb(0.85, 0.66, 0.52),
            perceptual_roughness: 0.7,
            ..default()
        }),
        cloth: materials.add(StandardMaterial {
            base_color: Color::srgb(0.18, 0.32, 0.55),
            perceptual_roughness: 0.9,
            ..default()
        }),
        joint: materials.add(StandardMaterial {
            base_color: Color::srgb(0.12, 0.12, 0.14),
            ..default()
        }),
    };
    let desc = desc.clone();
    desc.spawn_with(&mut commands, root, |joint, entity| {
        entity.insert(Visibility::default());
        let children = crate::body::bones(&desc, joint);
        let name = joint.name.as_str();
        let material =
            if name.contains("arm") || name.contains("hand") || name == "head" || name == "neck" {
                body.skin.clone()
            } else {
                body.cloth.clone()
            };
        let mut parts: Vec<(Handle<Mesh>, Handle<StandardMaterial>, Transform)> = Vec::new();
        match name {
            "head" => parts.push((
                meshes.add(Sphere::new(0.11)),
                body.skin.clone(),
                Transform::from_xyz(0.01, 0.1, 0.0),
            )),
            "pelvis" => parts.push((
                meshes.add(Cuboid::new(0.2, 0.16, 0.3)),
                body.cloth.clone(),
                Transform::from_xyz(0.0, -0.02, 0.0),
            )),
            "chest" => parts.push((
                meshes.add(Cuboid::new(0.22, 0.3, 0.34)),
                body.cloth.clone(),
                Transform::from_xyz(0.0, 0.1, 0.0),
            )),
            "l_hand" | "r_hand" => parts.push((
                meshes.add(Sphere::new(0.045)),
                body.skin.clone(),
                Transform::from_xyz(0.0, -0.05, 0.0),
            )),
            "l_foot" | "r_foot" => {
                let (heel, toe) = (gait::HEEL, gait::TOE);
                let length = (toe[0] - heel[0]) as f32;
                let centre = Vec3::new(((toe[0] + heel[0]) / 2.0) as f32, -0.035, 0.0);
                parts.push((
                    meshes.add(Cuboid::new(length, 0.07, 0.1)),
                    body.joint.clone(),
                    Transform::from_translation(centre),
                ));
            }
            _ => {}
        }
        // A capsule along each bone to a child (not from the pelvis or chest, whose boxes cover it).
        if !matches!(name, "pelvis" | "chest") {
            for offset in &children {
                let radius = match name {
                    "spine" => 0.1,
                    _ if name.contains("thigh") => 0.075,
                    _ if name.contains("shin") => 0.055,
                    _ => 0.045,
                };
                if let Some((capsule, at)) = crate::body::bone_capsule(meshes, *offset, radius) {
                    parts.push((capsule, material.clone(), at));
                }
            }
        }
        parts.push((
            meshes.add(Sphere::new(0.03)),
            body.joint.clone(),
            Transform::default(),
        ));
        entity.with_children(|children| {
            for (mesh, material, transform) in parts {
                children.spawn((Mesh3d(mesh), MeshMaterial3d(material), transform));
            }
        });
    });
}

/// What steering reads and moves on an actor.
type Steered = (
    Ref<'static, Steering>,
    &'static mut PlayStateMachine,
    &'static mut Transform,
    &'static AnimatedJoints,
);

/// Feeds each actor's [`Steering`] to its state machine and turns it: the machine's `speed`
/// parameter (read by its locomotion blend space) is the steering's speed, and the turn is made about the planted foot (the lower
/// ankle, where last frame left it), so that foot stays where it is while the body swings
/// round it, at any speed. Turning about the root instead sweeps the planted foot round an
/// arc: at 1 m/s and 45°/s its worst stance slide measured 5.45 cm that way, 1.32 cm here.
fn steer(
    time: Res<Time>,
    mut actors: Query<Steered, With<Actor>>,
    feet: Query<(&Joint, &GlobalTransform)>,
) {
    let dt = time.delta_secs();
    for (steering, mut machine, mut root, joints) in &mut actors {
        // Only when the steering changes, so a panel's slider on the parameter works too.
        if steering.is_changed() {
            machine.set_float("speed", steering.speed);
        }
        let turn = steering.turn * dt;
        if turn == 0.0 || !turn.is_finite() {
            continue;
        }
        let pivot = joints
            .iter()
            .filter_map(|j| feet.get(j).ok())
            .filter(|(j, _)| j.name == "l_foot" || j.name == "r_foot")
            .map(|(_, g)| g.translation())
            .min_by(|a, b| a.y.total_cmp(&b.y))
            .unwrap_or(root.translation);
        let spin = Quat::from_rotation_y(turn);
        let from_pivot = root.translation - pivot;
        root.translation = pivot + spin * from_pivot;
        root.rotation = (spin * root.rotation).normalize();
    }
}

/// Steers the actors (see [`Steering`]); in `Update`, before the plugin's systems.
pub struct SteeringPlugin;

impl Plugin for SteeringPlugin {
    fn build(&self, app: &mut App) {
        app.add_systems(Update, steer);
    }
}

/// How the headless run steers: a speed (constant, or ramped linearly over the run) and a
/// turn rate; and how the actor's transitions go.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plan {
    /// The speed at the first and at the last frame, m/s (equal for a constant speed).
    pub speed: (f32, f32),
    /// Degrees per second, left positive.
    pub turn_degrees: f32,
    /// Every transition of the actor's machine, and its waves, by this mode (`None`: as
    /// the machine's asset names them): `--transition`.
    pub transition: Option<TransitionMode>,
}

impl Default for Plan {
    /// The walk at 1 m/s, straight on.
    fn default() -> Self {
        Self {
            speed: (1.0, 1.0),
            turn_degrees: 0.0,
            transition: None,
        }
    }
}

impl Plan {
    /// The steering at frame `frame` of `frames`.
    #[must_use]
    pub fn at(&self, frame: usize, frames: usize) -> Steering {
        let s = if frames > 1 {
            frame as f32 / (frames - 1) as f32
        } else {
            0.0
        };
        Steering {
            speed: self.speed.0 + (self.speed.1 - self.speed.0) * s,
            turn: self.turn_degrees.to_radians(),
        }
    }
}

/// What a script cue sets on the actor's [`Steering`]: `speed` (m/s) or `turn` (degrees per
/// second, kept in radians). Every other cue goes to its machine ([`cue_machine`]).
#[derive(Clone, Copy, Debug, PartialEq)]
enum SteeringCue {
    Speed(f32),
    Turn(f32),
}

impl SteeringCue {
    fn of(cue: &Cue) -> Option<Self> {
        match (cue.name.as_str(), cue.value) {
            ("speed", Some(CueValue::Float(v))) => Some(Self::Speed(v)),
            ("turn", Some(CueValue::Float(v))) => Some(Self::Turn(v.to_radians())),
            _ => None,
        }
    }

    fn set(self, steering: &mut Steering) {
        match self {
            Self::Speed(v) => steering.speed = v,
            Self::Turn(v) => steering.turn = v,
        }
    }
}

/// Sets `cue` on the actor's state machine (a bare `wave` waves: [`wave`]).
///
/// # Errors
/// Where its machine has no parameter of that name and type.
fn cue_machine(world: &mut World, cue: &Cue) -> Result<(), String> {
    let mut machines =
        world.query_filtered::<(&mut PlayStateMachine, Option<&WaveClip>), With<Actor>>();
    let (mut machine, clip) = machines
        .single_mut(world)
        .map_err(|e| format!("no actor: {e}"))?;
    if let (("wave", None), Some(clip)) = ((cue.name.as_str(), cue.value), clip) {
        wave(&mut machine, clip);
        return Ok(());
    }
    let taken = match cue.value {
        Some(CueValue::Float(v)) => machine.set_float(&cue.name, v),
        Some(CueValue::Bool(v)) => machine.set_bool(&cue.name, v),
        None => machine.trigger(&cue.name),
    };
    taken
        .then_some(())
        .ok_or_else(|| format!("script cue {cue}: the actor's state machine has no such parameter"))
}

/// A `--script` played in the window (and a screenshot run): its cues at their times,
/// counted from the frame the actor's machine starts. `speed` and `turn` set the actor's
/// [`Steering`], the rest go to its machine as in a headless run ([`cue_machine`]); a cue the
/// machine lacks is logged and skipped, the app runs on.
pub struct ScriptPlugin(pub Script);

/// The window's script and how far it has played.
#[derive(Resource)]
struct WindowScript {
    cues: Script,
    next: usize,
    started: Option<f32>,
}

impl Plugin for ScriptPlugin {
    fn build(&self, app: &mut App) {
        app.insert_resource(WindowScript {
            cues: self.0.clone(),
            next: 0,
            started: None,
        })
        // An exclusive system: only while cues are left (never for an empty script).
        .add_systems(
            Update,
            play_script
                .before(steer)
                .run_if(|script: Res<WindowScript>| script.next < script.cues.0.len()),
        );
    }
}

fn play_script(world: &mut World) {
    let now = world.resource::<Time>().elapsed_secs();
    let mut machines = world.query_filtered::<&PlayStateMachine, With<Actor>>();
    let runs = machines.iter(world).any(machine_runs);
    let mut script = world.resource_mut::<WindowScript>();
    if !runs {
        return;
    }
    let started = *script.started.get_or_insert(now);
    let mut due = Vec::new();
    while let Some(cue) = script
        .cues
        .0
        .get(script.next)
        .filter(|c| c.at <= now - started + 1e-6)
    {
        due.push(cue.clone());
        script.next += 1;
    }
    for cue in due {
        let mut actors = world.query_filtered::<&mut Steering, With<Actor>>();
        let mut steered = false;
        if let Some(steer) = SteeringCue::of(&cue) {
            for mut steering in actors.iter_mut(world) {
                steer.set(&mut steering);
                steered = true;
            }
        }
        if !steered && let Err(why) = cue_machine(world, &cue) {
            warn!("{why}");
        }
    }
}

/// The actor's joints' names and world positions, in its skeleton's order.
fn every_joint(world: &mut World) -> Vec<(String, Vec3)> {
    let mut actors = world.query_filtered::<&AnimatedJoints, With<Actor>>();
    let Ok(joints) = actors.single(world) else {
        return Vec::new();
    };
    let entities: Vec<Entity> = joints.iter().collect();
    let mut positions = world.query::<(&Joint, &GlobalTransform)>();
    entities
        .into_iter()
        .filter_map(|e| positions.get(world, e).ok())
        .map(|(j, g)| (j.name.clone(), g.translation()))
        .collect()
}

/// Whether a state machine has started (its motions loaded and its layers made).
#[must_use]
pub fn machine_runs(machine: &PlayStateMachine) -> bool {
    machine.machines().iter().all(|m| m.instance().is_some())
}

/// Seconds into the walk's cycle by the actor's machine: its current state's normalised
/// time (the locomotion's phase) within its loop, times the walk's period.
fn cycle_time(machine: &PlayStateMachine) -> f32 {
    let norm = machine
        .machines()
        .first()
        .and_then(MachineLayer::instance)
        .map_or(0.0, |i| i.normalized_time());
    norm.rem_euclid(1.0) * gait::PERIOD as f32
}

/// One frame of the headless run.
#[derive(Clone, Debug, PartialEq)]
pub struct FrameRecord {
    /// The actor's state (its machine's state path), where a machine plays it.
    pub state: Option<String>,
    /// How far the machine's transition under way is (0 to 1), on a frame that blends one
    /// state into another.
    pub transition: Option<f32>,
    /// Seconds into the walk's cycle: the locomotion's phase times the walk's period (the
    /// walk clip's time whenever the walk plays; standing, the idle's loops times it).
    pub time: f32,
    /// Seconds since the run started.
    pub elapsed: f32,
    /// The actor root's position (root motion).
    pub root: Vec3,
    /// The left ankle's world position.
    pub left_foot: Vec3,
    /// The right ankle's world position.
    pub right_foot: Vec3,
    /// The left foot's heel and toe contact points, world.
    pub left_heel_toe: [Vec3; 2],
    /// The right foot's heel and toe contact points, world.
    pub right_heel_toe: [Vec3; 2],
    /// On the terrain ([`crate::terrain`]): the ground's height under the left and right
    /// ankles.
    pub ground: Option<[f32; 2]>,
    /// Every joint's world position, in the skeleton's order (for `--jsonl`).
    pub joints: Vec<(String, Vec3)>,
}

impl FrameRecord {
    /// The `--jsonl` form, one JSON object: `{"t":…,"state":"…","root":[x,y,z],
    /// "joints":{"<name>":[x,y,z],…}}`, metres, 4 decimals, joints in the skeleton's order;
    /// `state` is the record's, else `label` (mocap: the take's name).
    #[must_use]
    pub fn jsonl(&self, label: &str) -> String {
        let v = |v: Vec3| format!("[{:.4},{:.4},{:.4}]", v.x, v.y, v.z);
        let joints: Vec<String> = self
            .joints
            .iter()
            .map(|(name, at)| format!("{}:{}", json_string(name), v(*at)))
            .collect();
        format!(
            "{{\"t\":{:.4},\"state\":{},\"root\":{},\"joints\":{{{}}}}}",
            self.time,
            json_string(self.state.as_deref().unwrap_or(label)),
            v(self.root),
            joints.join(",")
        )
    }
}

/// `text` as a JSON string, quoted and escaped.
fn json_string(text: &str) -> String {
    let mut out = String::with_capacity(text.len() + 2);
    out.push('"');
    for c in text.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if (c as u32) < 0x20 => out.push_str(&format!("\\u{:04x}", c as u32)),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// The documented line format of `--headless`:
/// `t=<clock time> root=(x, y, z) left_foot=(x, y, z) right_foot=(x, y, z)`, metres, 4 decimals;
/// with `--terrain`, then ` left_ground=<h> right_ground=<h>` (the ground under each ankle);
/// then, where a state machine plays the actor, ` state=<name>`.
impl fmt::Display for FrameRecord {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let v = |v: Vec3| format!("({:.4}, {:.4}, {:.4})", v.x, v.y, v.z);
        write!(
            f,
            "t={:.4} root={} left_foot={} right_foot={}",
            self.time,
            v(self.root),
            v(self.left_foot),
            v(self.right_foot)
        )?;
        if let Some([left, right]) = self.ground {
            write!(f, " left_ground={left:.4} right_ground={right:.4}")?;
        }
        match &self.state {
            Some(state) => write!(f, " state={state}"),
            None => Ok(()),
        }
    }
}

/// The headless app: the same scene and clips, no rendering, a fixed 1/60 s step.
pub fn headless_app() -> App {
    headless_app_from(ASSETS)
}

/// [`headless_app`] reading the actor's files from the folder `assets` (laid out as
/// [`ASSETS`]).
pub fn headless_app_from(assets: &str) -> App {
    let mut app = App::new();
    app.add_plugins((
        MinimalPlugins,
        AssetPlugin {
            file_path: assets.to_owned(),
            ..default()
        },
        TransformPlugin,
        QuatAnimPlugin,
        ActorPlugin { render: false },
        SteeringPlugin,
    ));
    app.insert_resource(TimeUpdateStrategy::ManualDuration(Duration::from_secs_f64(
        1.0 / 60.0,
    )));
    app
}

/// What the headless actor walks on.
#[derive(Resource, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ground {
    /// The flat floor.
    Flat,
    /// [`crate::terrain`]'s ground, the root kept on it, the feet placed on it or (to
    /// compare) left where the animation puts them.
    Terrain {
        /// Whether [`bevy_quat_anim::ik::FootPlacement`] acts.
        foot_placement: bool,
    },
}

/// The actor's root and whether its feet are placed yet.
type Walker = (Entity, &'static mut Transform, Has<FootPlacement>);

/// Keeps the actor's root on the terrain under it and its feet placed (or not) on it; in
/// `Update`, before the plugin's systems in `PostUpdate`.
fn walk_on_terrain(
    mut commands: Commands,
    ground: Res<Ground>,
    mut actors: Query<Walker, With<Actor>>,
) {
    let Ground::Terrain { foot_placement } = *ground else {
        return;
    };
    for (actor, mut transform, placed) in &mut actors {
        if !placed {
            let placement = FootPlacement {
                enabled: foot_placement,
                ..crate::terrain::foot_placement()
            };
            commands.entity(actor).insert(placement);
        }
        transform.translation.y = crate::terrain::height(transform.translation.xz());
    }
}

/// Puts the actor on `Ground`: its root kept on the terrain under it, its feet placed (or
/// not) on it. The windowed and headless walks both use it.
pub struct GroundPlugin(pub Ground);

impl Plugin for GroundPlugin {
    fn build(&self, app: &mut App) {
        app.insert_resource(self.0)
            .add_systems(Update, walk_on_terrain);
    }
}

/// Why the actor cannot play, once something it needs failed to load: the file and what is
/// wrong with it (for a clip a blend space names, the blend space's file and line), or
/// `None` while everything loads or has loaded.
#[must_use]
pub fn load_failure(world: &World) -> Option<String> {
    let server = world.resource::<AssetServer>();
    let assets = world.get_resource::<ActorAssets>()?;
    let failed = |id: bevy::asset::UntypedAssetId| match server.load_state(id) {
        bevy::asset::LoadState::Failed(why) => Some(load_error_message(&why)),
        _ => None,
    };
    let own = [
        assets.skeleton.id().untyped(),
        assets.walk.id().untyped(),
        assets.idle.id().untyped(),
        assets.run.id().untyped(),
        assets.locomotion.id().untyped(),
    ];
    own.into_iter().find_map(failed).or_else(|| {
        let space = world
            .resource::<Assets<BlendSpace>>()
            .get(&assets.locomotion)?;
        let failures = space.failed_clips(server);
        (!failures.is_empty()).then(|| {
            let lines: Vec<String> = failures.iter().map(ToString::to_string).collect();
            lines.join("\n")
        })
    })
}

/// Runs the headless scene on `ground` until the walk plays, then records `frames` frames
/// of the walk at 1 m/s, straight on.
///
/// # Errors
/// When the assets do not load (a message naming what is missing).
pub fn run_headless(frames: usize, ground: Ground) -> Result<Vec<FrameRecord>, String> {
    run_headless_steered(frames, ground, Plan::default())
}

/// [`run_headless`], steered by `plan` (the `--speed`, `--speed-ramp` and `--turn` runs).
///
/// # Errors
/// When the assets do not load (a message naming what is missing).
pub fn run_headless_steered(
    frames: usize,
    ground: Ground,
    plan: Plan,
) -> Result<Vec<FrameRecord>, String> {
    run_headless_from(ASSETS, frames, ground, plan)
}

/// [`run_headless_steered`] with `script`'s cues applied as their times come (`--script`):
/// `speed` and `turn` (degrees per second) override the plan's steering from then on, any
/// other name is set on the actor's state machine.
///
/// # Errors
/// When the assets do not load, or a cue names nothing the actor's machine has.
pub fn run_headless_scripted(
    frames: usize,
    ground: Ground,
    plan: Plan,
    script: &Script,
) -> Result<Vec<FrameRecord>, String> {
    run_headless_with(ASSETS, frames, (ground, plan), script)
}

/// [`run_headless_steered`] with the actor's files read from the folder `assets`.
///
/// # Errors
/// When the assets do not load: the file and what is wrong with it.
pub fn run_headless_from(
    assets: &str,
    frames: usize,
    ground: Ground,
    plan: Plan,
) -> Result<Vec<FrameRecord>, String> {
    run_headless_with(assets, frames, (ground, plan), &Script::default())
}

/// The headless run itself: [`run_headless_from`] with `script`'s cues.
// Waiting for the assets, then the frame loop: the two halves share the app and the plan.
fn run_headless_with(
    assets: &str,
    frames: usize,
    (ground, plan): (Ground, Plan),
    script: &Script,
) -> Result<Vec<FrameRecord>, String> {
    let mut app = headless_app_from(assets);
    app.add_plugins(GroundPlugin(ground))
        .insert_resource(Transitions(plan.transition));
    let terrain = ground != Ground::Flat;
    let mut waited = 0;
    loop {
        app.update();
        let bound = {
            let world = app.world_mut();
            let mut feet = world.query::<(&Joint, &PoseSlot)>();
            let mut machines = world.query::<&PlayStateMachine>();
            feet.iter(world)
                .any(|(j, slot)| j.name == "l_foot" && slot.is_bound())
                && machines.iter(world).any(machine_runs)
        };
        if bound {
            break;
        }
        if let Some(failure) = load_failure(app.world()) {
            return Err(failure);
        }
        waited += 1;
        if waited > 2000 {
            return Err(format!(
                "the actor's assets did not load from {assets} in {waited} frames"
            ));
        }
        std::thread::sleep(Duration::from_millis(1));
    }
    let mut records = Vec::with_capacity(frames);
    let mut cues = script.0.iter().peekable();
    let (mut speed, mut turn) = (None, None);
    for frame in 0..frames {
        let now = frame as f32 / 60.0;
        while let Some(cue) = cues.next_if(|c| c.at <= now + 1e-6) {
            match SteeringCue::of(cue) {
                Some(SteeringCue::Speed(v)) => speed = Some(v),
                Some(SteeringCue::Turn(v)) => turn = Some(v),
                None => cue_machine(app.world_mut(), cue)?,
            }
        }
        {
            let world = app.world_mut();
            let mut actors = world.query_filtered::<&mut Steering, With<Actor>>();
            for mut steering in actors.iter_mut(world) {
                let planned = plan.at(frame, frames);
                *steering = Steering {
                    speed: speed.unwrap_or(planned.speed),
                    turn: turn.unwrap_or(planned.turn),
                };
            }
        }
        app.update();
        let world = app.world_mut();
        let mut roots = world.query_filtered::<(&Transform, &PlayStateMachine), With<Actor>>();
        let (root, time, state, transition) = roots
            .iter(world)
            .next()
            .map(|(t, m)| {
                let transition = m.transition().map(|(p, _, _)| p.progress);
                (t.translation, cycle_time(m), m.state(), transition)
            })
            .ok_or("no actor")?;
        let every = every_joint(world);
        let mut joints = world.query::<(&Joint, &GlobalTransform)>();
        let mut foot = |name: &str| -> Result<(Vec3, [Vec3; 2]), String> {
            let g = joints
                .iter(world)
                .find(|(j, _)| j.name == name)
                .map(|(_, g)| *g)
                .ok_or(format!("no joint {name}"))?;
            let point =
                |p: [f64; 3]| g.transform_point(Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32));
            Ok((g.translation(), [point(gait::HEEL), point(gait::TOE)]))
        };
        let (left_foot, left_heel_toe) = foot("l_foot")?;
        let (right_foot, right_heel_toe) = foot("r_foot")?;
        records.push(FrameRecord {
            state,
            transition,
            time,
            elapsed: (frame + 1) as f32 / 60.0,
            root,
            left_foot,
            right_foot,
            left_heel_toe,
            right_heel_toe,
            ground: terrain
                .then(|| [left_foot, right_foot].map(|foot| crate::terrain::height(foot.xz()))),
            joints: every,
        });
    }
    Ok(records)
}
