//! Inverse kinematics on the plugin's skeletons: two-bone chains ([`TwoBoneIkChains`]) and a
//! look-at ([`LookAt`]) on a skeleton's root, solved every frame in
//! [`QuatAnimSystems::Ik`], after sampling and before the pose is
//! written to the joints' `Transform`s, with [`quat_anim::pose::two_bone_ik`] and
//! [`quat_anim::pose::aim_ik`]. Targets and poles are in world space.

use crate::pose::{EditsPose, PoseSlot, SkeletonPose};
use crate::schedule::{OnMainThread, QuatAnimSystems};
use crate::skeleton::{AnimatedJoints, Joint, joint_transform};
use bevy::prelude::*;
use quat_anim::pose::{self, Affine3, AimJoint, JointTransform, LocalPose};
use std::collections::{HashMap, HashSet};
use std::sync::Arc;

/// Adds the IK solve to its step.
pub(crate) fn build(app: &mut App) {
    app.add_systems(PostUpdate, solve_ik.in_set(QuatAnimSystems::Ik));
}

/// Where a chain reaches or looks: a fixed point in world space, or an entity's position.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum IkTarget {
    /// A point in world space.
    Point(Vec3),
    /// The position of this entity's `GlobalTransform` (as of the last propagation).
    Entity(Entity),
}

/// A two-bone chain of a skeleton (hip, knee, ankle), named by its joints.
#[derive(Clone, Debug, PartialEq)]
pub struct TwoBoneChain {
    /// The first joint.
    pub start: String,
    /// The joint between the bones, a descendant of `start`.
    pub mid: String,
    /// The tip, a descendant of `mid`.
    pub end: String,
    /// Where the tip should be.
    pub target: IkTarget,
    /// The world direction the middle joint bends towards (a knee's forward).
    pub pole: Vec3,
    /// How much of the correction to apply, 0 to 1.
    pub weight: f32,
    /// Where softening starts, as a fraction of the chain's length (1: none); see
    /// [`quat_anim::pose::TwoBoneIk::soften`].
    pub soften: f32,
}

impl TwoBoneChain {
    /// The chain `start` → `mid` → `end` reaching for `target`, bending towards `pole`, at
    /// full weight, softened from 97 % of its length.
    pub fn new(
        start: impl Into<String>,
        mid: impl Into<String>,
        end: impl Into<String>,
        target: IkTarget,
        pole: Vec3,
    ) -> Self {
        Self {
            start: start.into(),
            mid: mid.into(),
            end: end.into(),
            target,
            pole,
            weight: 1.0,
            soften: 0.97,
        }
    }
}

/// The two-bone chains solved on the skeleton whose root (the entity with its
/// `AnimationClock`) holds this. Chains whose joints are missing or not bound to the
/// skeleton's pose are skipped (a warning names them once).
#[derive(Component, Clone, Debug, Default, PartialEq)]
#[require(EditsPose, IkJoints)]
pub struct TwoBoneIkChains(pub Vec<TwoBoneChain>);

/// One joint of a [`LookAt`].
#[derive(Clone, Debug, PartialEq)]
pub struct LookAtJoint {
    /// The joint's name.
    pub name: String,
    /// Its local axis that should point at the target.
    pub forward: Vec3,
    /// Its local axis kept near the look-at's `up`.
    pub up: Vec3,
    /// Its share of the turn, 0 to 1.
    pub weight: f32,
}

/// A look-at over a chain of the skeleton whose root holds this: base (spine) first, tip
/// (head) last, each a descendant of the one before; see [`quat_anim::pose::aim_ik`].
#[derive(Component, Clone, Debug, PartialEq)]
#[require(EditsPose, IkJoints)]
pub struct LookAt {
    /// The chain.
    pub joints: Vec<LookAtJoint>,
    /// What to look at.
    pub target: IkTarget,
    /// The world direction the joints' `up` axes stay near.
    pub up: Vec3,
    /// The most a joint turns from its animated pose, radians.
    pub limit: f32,
    /// How much of the look-at to apply, 0 to 1 (scales every joint's weight).
    pub weight: f32,
}

/// The ground's height at a world point (x, z): what [`FootPlacement`] stands feet on.
#[derive(Clone)]
pub struct GroundHeight(Arc<dyn Fn(Vec2) -> f32 + Send + Sync>);

impl GroundHeight {
    /// The ground `height(xz)` gives.
    pub fn new(height: impl Fn(Vec2) -> f32 + Send + Sync + 'static) -> Self {
        Self(Arc::new(height))
    }

    /// The height at `xz`.
    #[must_use]
    pub fn at(&self, xz: Vec2) -> f32 {
        (self.0)(xz)
    }

    /// The ground's unit normal at `xz`, by central differences 1 cm apart:
    /// normalise(−∂h/∂x, 1, −∂h/∂z).
    #[must_use]
    pub fn normal(&self, xz: Vec2) -> Vec3 {
        const STEP: f32 = 0.01;
        let dx = (self.at(xz + Vec2::X * STEP) - self.at(xz - Vec2::X * STEP)) / (2.0 * STEP);
        let dz = (self.at(xz + Vec2::Y * STEP) - self.at(xz - Vec2::Y * STEP)) / (2.0 * STEP);
        Vec3::new(-dx, 1.0, -dz).try_normalize().unwrap_or(Vec3::Y)
    }
}

impl std::fmt::Debug for GroundHeight {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("GroundHeight(..)")
    }
}

/// A leg for [`FootPlacement`], named by its joints.
#[derive(Clone, Debug, PartialEq)]
pub struct Leg {
    /// The hip (the chain's first joint).
    pub hip: String,
    /// The knee.
    pub knee: String,
    /// The ankle, whose height foot placement keeps above the ground.
    pub ankle: String,
}

/// Stands a skeleton's feet on uneven ground. The animation was made on flat ground at the
/// height of the skeleton's root; each frame, for each leg, the ground under the animated
/// ankle is looked up and the ankle moved up or down by the ground's height there above the
/// root's, keeping the animated clearance (a swinging foot stays lifted, a planted foot
/// stays planted), by two-bone IK in the animated knee's own plane (so on flat ground the
/// pose is the animation's, exactly). Where a foot's ground is below the root, the pelvis is
/// lowered by the lowest such drop so that foot can reach. The ankle is tilted by the turn
/// from up to the ground's normal under it (times `ankle_roll`).
#[derive(Component, Clone, Debug)]
#[require(EditsPose, IkJoints)]
pub struct FootPlacement {
    /// The ground.
    pub ground: GroundHeight,
    /// The legs.
    pub legs: Vec<Leg>,
    /// The joint lowered when a foot's ground is lower than the root: it needs an animated
    /// translation (a hip or pelvis track).
    pub pelvis: String,
    /// How much of the ground's slope the ankles take, 0 to 1.
    pub ankle_roll: f32,
    /// Whether it acts (a switch to compare with the animation alone).
    pub enabled: bool,
}

/// The buffers the solver reuses frame after frame: a chain's joints from the skeleton's
/// root down to its tip, their local transforms, parents and world transforms.
#[derive(Default)]
pub(crate) struct IkScratch {
    path: Vec<Entity>,
    found: Vec<Entity>,
    ankles: Vec<(Vec3, f32)>,
    pose: LocalPose,
    parents: Vec<Option<usize>>,
    models: Vec<Affine3>,
    aim: Vec<AimJoint>,
    /// The warnings given: each names its skeleton and chain, so each is given once per
    /// skeleton and chain (`warn_once!` would give it once for the whole app).
    warned: HashSet<String>,
}

impl IkScratch {
    /// Warns `message` unless it was given before.
    fn warn(&mut self, message: String) {
        if !self.warned.contains(&message) {
            warn!("{message}");
            self.warned.insert(message);
        }
    }
}

/// What the solver reads of a joint: its name, slot, local transform and parent.
type JointView = (
    &'static Joint,
    &'static PoseSlot,
    &'static Transform,
    Option<&'static ChildOf>,
);

/// What the solver reads and writes on a skeleton's root: its pose, joints, placement (its
/// `Transform` and parent) and what to solve.
type Solving = (
    Entity,
    &'static mut SkeletonPose,
    Ref<'static, AnimatedJoints>,
    &'static mut IkJoints,
    &'static Transform,
    Option<&'static ChildOf>,
    Option<&'static TwoBoneIkChains>,
    Option<&'static LookAt>,
    Option<&'static FootPlacement>,
);

/// The skeletons with something to solve (a crowd without IK costs the system nothing).
type WithIk = Or<(With<TwoBoneIkChains>, With<LookAt>, With<FootPlacement>)>;

/// Solves every skeleton's feet, chains and look-at on its sampled pose, in place.
pub(crate) fn solve_ik(
    _: OnMainThread,
    mut skeletons: Query<Solving, WithIk>,
    joints: Query<JointView>,
    globals: Query<&'static GlobalTransform>,
    renamed: Query<(), Changed<Joint>>,
    mut scratch: Local<IkScratch>,
) {
    let scratch = &mut *scratch;
    for (root, mut pose, animated, mut by_name, root_local, root_parent, chains, look, feet) in
        &mut skeletons
    {
        // Made again when the skeleton's joints change: one joined, left, or was renamed.
        if by_name.is_added()
            || animated.is_changed()
            || animated.iter().any(|joint| renamed.contains(joint))
        {
            by_name.rebuild(&animated, &joints);
        }
        // The root's world transform now (its `GlobalTransform` is last frame's: the root may
        // have moved since, by root motion).
        let parent_world = root_parent
            .and_then(|p| globals.get(p.parent()).ok())
            .copied()
            .unwrap_or_default();
        let skeleton = OnSkeleton {
            root,
            root_world: parent_world * *root_local,
            by_name: &by_name,
            joints: &joints,
            globals: &globals,
        };
        if let Some(feet) = feet.filter(|f| f.enabled) {
            place_feet(scratch, &skeleton, feet, &mut pose);
        }
        for chain in chains.map_or(&[][..], |c| c.0.as_slice()) {
            solve_chain(scratch, &skeleton, chain, &mut pose);
        }
        if let Some(look) = look {
            look_at(scratch, &skeleton, look, &mut pose);
        }
    }
}

/// A skeleton's joints by name, for its IK (required by the IK components): made again when
/// its joints change (one joins, leaves or is renamed), so no solve scans the joints' names
/// per frame. Where two joints share a name, the first in the skeleton's order.
#[derive(Component, Clone, Debug, Default)]
pub(crate) struct IkJoints {
    joints: HashMap<String, Entity>,
}

impl IkJoints {
    /// Finds `animated`'s joints' names again.
    fn rebuild(&mut self, animated: &AnimatedJoints, joints: &Query<JointView>) {
        self.joints.clear();
        for entity in animated.iter() {
            if let Ok((joint, ..)) = joints.get(entity) {
                self.joints.entry(joint.name.clone()).or_insert(entity);
            }
        }
    }
}

/// One skeleton as its solves read it: its root, the root's world transform now, its joints.
struct OnSkeleton<'a, 'w, 's> {
    root: Entity,
    root_world: GlobalTransform,
    by_name: &'a IkJoints,
    joints: &'a Query<'w, 's, JointView>,
    globals: &'a Query<'w, 's, &'static GlobalTransform>,
}

impl OnSkeleton<'_, '_, '_> {
    /// The skeleton's joint called `name`.
    fn find(&self, name: &str) -> Option<Entity> {
        self.by_name.joints.get(name).copied()
    }

    /// Where `target` is in world space (`None` for an entity that is gone).
    fn target(&self, target: IkTarget) -> Option<Vec3> {
        match target {
            IkTarget::Point(p) => Some(p),
            IkTarget::Entity(e) => self.globals.get(e).ok().map(GlobalTransform::translation),
        }
    }
}

/// One [`TwoBoneChain`] solved on the skeleton's pose; a chain that cannot be is skipped,
/// with a warning once.
fn solve_chain(
    scratch: &mut IkScratch,
    skeleton: &OnSkeleton,
    chain: &TwoBoneChain,
    pose: &mut Mut<SkeletonPose>,
) {
    let root = skeleton.root;
    let names = [chain.start.as_str(), chain.mid.as_str(), chain.end.as_str()];
    let ([Some(start), Some(mid), Some(end)], Some(target)) = (
        names.map(|n| skeleton.find(n)),
        skeleton.target(chain.target),
    ) else {
        scratch.warn(format!(
            "IK chain {names:?} on {root}: a joint or the target is missing; skipped"
        ));
        return;
    };
    let solved = solve_two_bone(
        scratch,
        (root, &skeleton.root_world, &**pose, skeleton.joints),
        [start, mid, end],
        target,
        Some(chain.pole),
        (chain.weight, chain.soften),
    );
    match solved {
        Ok(Some(([start, mid, _], _))) => store(scratch, [start, mid], root, pose, skeleton.joints),
        Ok(None) => {}
        Err(why) => scratch.warn(format!("IK chain {names:?} on {root}: {why}; skipped")),
    }
}

/// The [`LookAt`] solved on the skeleton's pose; a missing joint skips it, with a warning
/// once.
fn look_at(
    scratch: &mut IkScratch,
    skeleton: &OnSkeleton,
    look: &LookAt,
    pose: &mut Mut<SkeletonPose>,
) {
    let root = skeleton.root;
    let Some(target) = skeleton.target(look.target) else {
        return;
    };
    scratch.found.clear();
    for link in &look.joints {
        match skeleton.find(&link.name) {
            Some(entity) => scratch.found.push(entity),
            None => break,
        }
    }
    let Some(&tip) = scratch
        .found
        .last()
        .filter(|_| scratch.found.len() == look.joints.len())
    else {
        scratch.warn(format!("LookAt on {root}: a joint is missing; skipped"));
        return;
    };
    if !load_path(
        scratch,
        root,
        &skeleton.root_world,
        tip,
        pose,
        skeleton.joints,
    ) {
        return;
    }
    scratch.aim.clear();
    for (link, entity) in look.joints.iter().zip(&scratch.found) {
        let Some(joint) = scratch.path.iter().position(|p| p == entity) else {
            break;
        };
        scratch.aim.push(AimJoint {
            joint,
            forward: link.forward.into(),
            up: link.up.into(),
            weight: link.weight * look.weight.clamp(0.0, 1.0),
        });
    }
    let job = pose::AimIk {
        chain: &scratch.aim,
        target: target.into(),
        up: look.up.into(),
        limit: look.limit,
    };
    if pose::aim_ik(&job, &scratch.parents, &scratch.models, &mut scratch.pose)
        .is_ok_and(|r| r.solved)
    {
        let solved = scratch.aim.iter().map(|a| a.joint);
        store(scratch, solved, root, pose, skeleton.joints);
    }
}

/// [`FootPlacement`] on one skeleton: see there. Each ankle's animated position and the
/// ground's rise under it, the pelvis lowered so the lowest foot reaches, then each leg
/// solved to stand its ankle on the ground, tilted to the slope.
fn place_feet(
    scratch: &mut IkScratch,
    skeleton: &OnSkeleton,
    feet: &FootPlacement,
    pose: &mut SkeletonPose,
) {
    if !measure_ankles(scratch, skeleton, feet, pose) {
        return;
    }
    lower_pelvis(scratch, skeleton, feet, pose);
    for (i, leg) in feet.legs.iter().enumerate() {
        place_leg(scratch, skeleton, feet, (i, leg), pose);
    }
}

/// Where the animation puts each ankle, and how far the ground under it is above the floor
/// (the root's height), into the scratch. False (warned once) where an ankle is missing.
fn measure_ankles(
    scratch: &mut IkScratch,
    skeleton: &OnSkeleton,
    feet: &FootPlacement,
    pose: &SkeletonPose,
) -> bool {
    let (root, root_world) = (skeleton.root, &skeleton.root_world);
    let floor = root_world.translation().y;
    scratch.ankles.clear();
    for leg in &feet.legs {
        let found = skeleton.find(&leg.ankle);
        if !found.is_some_and(|a| load_path(scratch, root, root_world, a, pose, skeleton.joints)) {
            scratch.warn(format!(
                "FootPlacement on {root}: no ankle {:?} below the root; skipped",
                leg.ankle
            ));
            return false;
        }
        let at = Vec3::from(scratch.models[scratch.path.len() - 1].translation);
        let rise = feet.ground.at(at.xz()) - floor;
        scratch
            .ankles
            .push((at, if rise.is_finite() { rise } else { 0.0 }));
    }
    true
}

/// Lowers the pelvis by the lowest foot's drop below the floor, so that foot reaches.
fn lower_pelvis(
    scratch: &mut IkScratch,
    skeleton: &OnSkeleton,
    feet: &FootPlacement,
    pose: &mut SkeletonPose,
) {
    let (root, root_world, joints) = (skeleton.root, &skeleton.root_world, skeleton.joints);
    let drop = scratch
        .ankles
        .iter()
        .map(|&(_, rise)| rise)
        .fold(0.0f32, f32::min);
    if drop >= 0.0 {
        return;
    }
    let lowered = skeleton
        .find(&feet.pelvis)
        .filter(|&p| load_path(scratch, root, root_world, p, pose, joints))
        .and_then(|p| joints.get(p).ok())
        .filter(|(_, slot, ..)| slot.is_bound() && slot.skeleton() == root)
        .and_then(|(_, slot, ..)| Some((slot.index(), pose.translation(slot.index())?)));
    let Some((slot, translation)) = lowered else {
        scratch.warn(format!(
            "FootPlacement on {root}: the pelvis {:?} has no animated translation; not lowered",
            feet.pelvis
        ));
        return;
    };
    let n = scratch.path.len();
    let parent = if n >= 2 {
        scratch.models[n - 2]
    } else {
        affine_of(root_world)
    };
    // The world drop in the parent's frame: its rotation and (uniform) scale undone.
    let down = Vec3::new(0.0, drop, 0.0);
    let rotation: Quat = parent.rotation().into();
    let scale = Vec3::from(parent.linear.col(1)).length().max(1e-6);
    pose.set_translation(slot, translation + rotation.inverse() * down / scale);
}

/// Solves leg `i` so its ankle stands on the ground under where the animation put it,
/// in the animated knee's own plane (no pole, so flat ground changes nothing), the ankle
/// keeping its animated world rotation tilted to the ground's slope.
fn place_leg(
    scratch: &mut IkScratch,
    skeleton: &OnSkeleton,
    feet: &FootPlacement,
    (i, leg): (usize, &Leg),
    pose: &mut SkeletonPose,
) {
    let (root, root_world, joints) = (skeleton.root, &skeleton.root_world, skeleton.joints);
    let (animated, rise) = scratch.ankles[i];
    let [Some(hip), Some(knee), Some(ankle)] =
        [&leg.hip, &leg.knee, &leg.ankle].map(|n| skeleton.find(n))
    else {
        scratch.warn(format!(
            "FootPlacement on {root}: leg {leg:?} has a missing joint; skipped"
        ));
        return;
    };
    let solved = solve_two_bone(
        scratch,
        (root, root_world, pose, joints),
        [hip, knee, ankle],
        animated + Vec3::Y * rise,
        None,
        (1.0, 1.0),
    );
    let Ok(Some(([start, mid, end], was))) = solved else {
        return;
    };
    let root_affine = affine_of(root_world);
    let placed = pose::local_to_model(
        &scratch.pose,
        &scratch.parents,
        &root_affine,
        &mut scratch.models,
    );
    debug_assert!(
        placed.is_ok(),
        "the scratch is sized by the chain: {placed:?}"
    );
    let normal = feet.ground.normal(animated.xz());
    let tilt = Quat::from_rotation_arc(Vec3::Y, normal);
    let tilt = Quat::IDENTITY.slerp(tilt, feet.ankle_roll.clamp(0.0, 1.0));
    let parent: Quat = scratch.models[end - 1].rotation().into();
    let wanted = tilt * Quat::from(was);
    scratch.pose.rotations_mut()[end] = (parent.inverse() * wanted).normalize().into();
    store(scratch, [start, mid, end], root, pose, joints);
}

/// The skeleton a solve works on: its root entity, the root's world transform now, its
/// pose and its joints.
type Skeleton<'a, 'w, 's> = (
    Entity,
    &'a GlobalTransform,
    &'a SkeletonPose,
    &'a Query<'w, 's, JointView>,
);

/// Why a chain could not be solved on a skeleton.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
enum ChainError {
    /// The chain's tip is not one of the skeleton's joints.
    #[error("the tip is not below the skeleton's root")]
    TipNotBelowRoot,
    /// Its joints are not each below the one before, down from the root.
    #[error("not a chain below the skeleton's root")]
    NotAChain,
}

/// Loads the path from the root to `ends[2]` and solves `ends` (start, mid, tip) towards
/// `target` into the scratch pose, bending towards `pole` or, without one, in the chain's
/// own current plane; `(weight, soften)` as [`pose::TwoBoneIk`]'s. Returns the three joints'
/// indices in the path and the tip's world rotation before the solve when the pose changed
/// (not yet stored), `Ok(None)` when the job left it as it was, and why it could not run
/// otherwise.
fn solve_two_bone(
    scratch: &mut IkScratch,
    (root, root_world, pose, joints): Skeleton<'_, '_, '_>,
    ends: [Entity; 3],
    target: Vec3,
    pole: Option<Vec3>,
    (weight, soften): (f32, f32),
) -> Result<Option<([usize; 3], quat_anim::Quat)>, ChainError> {
    if !load_path(scratch, root, root_world, ends[2], pose, joints) {
        return Err(ChainError::TipNotBelowRoot);
    }
    let index = |e: Entity| scratch.path.iter().position(|&p| p == e);
    let (Some(start), Some(mid)) = (index(ends[0]), index(ends[1])) else {
        return Err(ChainError::NotAChain);
    };
    let end = scratch.path.len() - 1;
    let position = |i: usize| Vec3::from(scratch.models[i].translation);
    let pole = pole.unwrap_or_else(|| {
        let (s, m, e) = (position(start), position(mid), position(end));
        let line = (e - s).normalize_or_zero();
        (m - s) - line * line.dot(m - s)
    });
    let was_tip = scratch.models[end].rotation();
    let job = pose::TwoBoneIk {
        start,
        mid,
        end,
        target: target.into(),
        pole: pole.into(),
        weight,
        soften,
    };
    let solved = pose::two_bone_ik(&job, &scratch.parents, &scratch.models, &mut scratch.pose)
        .is_ok_and(|r| r.solved);
    Ok(solved.then_some(([start, mid, end], was_tip)))
}

/// A Bevy world transform as the pose jobs' affine.
fn affine_of(world: &GlobalTransform) -> Affine3 {
    let world = world.affine();
    Affine3 {
        linear: quat_anim::Mat3::from_cols(
            world.matrix3.x_axis.into(),
            world.matrix3.y_axis.into(),
            world.matrix3.z_axis.into(),
        ),
        translation: world.translation.into(),
    }
}

/// Fills the scratch with the path from `root`'s child down to `tip`: each joint's local
/// transform (its slot of `pose` where it is bound to `root`, else its `Transform`), parents
/// in order, world transforms. False when `tip` is not below `root`.
fn load_path(
    scratch: &mut IkScratch,
    root: Entity,
    root_world: &GlobalTransform,
    tip: Entity,
    pose: &SkeletonPose,
    joints: &Query<JointView>,
) -> bool {
    scratch.path.clear();
    let mut at = tip;
    while at != root {
        scratch.path.push(at);
        match joints.get(at).ok().and_then(|(.., parent)| parent) {
            Some(parent) if scratch.path.len() < 256 => at = parent.parent(),
            _ => return false,
        }
    }
    scratch.path.reverse();
    let local = |e: Entity| -> JointTransform {
        let Ok((_, slot, transform, _)) = joints.get(e) else {
            return JointTransform::IDENTITY;
        };
        let bound = (slot.is_bound() && slot.skeleton() == root).then_some(slot.index());
        let rotation = bound
            .and_then(|i| pose.rotation(i))
            .unwrap_or(transform.rotation);
        let translation = bound
            .and_then(|i| pose.translation(i))
            .unwrap_or(transform.translation);
        let scale = bound.and_then(|i| pose.scale(i)).unwrap_or(transform.scale);
        joint_transform(&Transform {
            rotation,
            translation,
            scale,
        })
    };
    let n = scratch.path.len();
    scratch.pose.resize(n);
    for (i, &e) in scratch.path.iter().enumerate() {
        scratch.pose.set_joint(i, local(e));
    }
    scratch.parents.clear();
    scratch.parents.extend((0..n).map(|i| i.checked_sub(1)));
    scratch.models.resize(n, Affine3::IDENTITY);
    let root_affine = affine_of(root_world);
    pose::local_to_model(
        &scratch.pose,
        &scratch.parents,
        &root_affine,
        &mut scratch.models,
    )
    .is_ok()
}

/// Writes the solved rotations of the path's joints `solved` into their slots of `pose`.
fn store(
    scratch: &IkScratch,
    solved: impl IntoIterator<Item = usize>,
    root: Entity,
    pose: &mut SkeletonPose,
    joints: &Query<JointView>,
) {
    for i in solved {
        if let Ok((_, slot, ..)) = joints.get(scratch.path[i])
            && slot.is_bound()
            && slot.skeleton() == root
        {
            pose.set_rotation(slot.index(), scratch.pose.rotations()[i].into());
        }
    }
}
