//! Inverse kinematics on the plugin's skeletons: two-bone chains ([`TwoBoneIkChains`]) and a
//! look-at ([`LookAt`]) on a skeleton's root, solved every frame in
//! [`QuatAnimSystems::Ik`], after sampling and before the pose is
//! written to the joints' `Transform`s, with [`quat_anim::pose::two_bone_ik`] and
//! [`quat_anim::pose::aim_ik`]. Targets and poles are in world space.

mod chains;
mod feet;
mod path;

use crate::curves::ClipCurves;
use crate::pose::{BoundSkeleton, EditsPose, PoseBinding, SkeletonPose};
use crate::schedule::{OnMainThread, QuatAnimSystems};
use crate::skeleton::{Joint, joints_by_name};
use bevy::prelude::*;
use path::IkScratch;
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
#[require(EditsPose, IkSlots)]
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
#[require(EditsPose, IkSlots)]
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
    /// The user curve ([`ClipCurves`]) that weighs this foot's placement,
    /// 0 to 1: how much of the ground's rise and slope the foot takes (0 leaves the leg as
    /// animated, 1 places it fully), so a clip can hand a foot back to the animation while it
    /// swings. `None`: always 1. A curve no bound clip has counts as 1, warned about once.
    pub weight_curve: Option<String>,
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
#[require(EditsPose, IkSlots)]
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

/// What the solver reads of a joint: its name (chains are found by name when the skeleton
/// binds) and its `Transform` (what poses a joint, or a channel, nothing animates).
type JointView = (&'static Joint, &'static Transform);

/// What the solver reads and writes on a skeleton's root: its pose and binding, the chains'
/// slots, its placement (its `Transform` and parent) and what to solve.
type Solving = (
    Entity,
    &'static mut SkeletonPose,
    &'static PoseBinding,
    &'static mut IkSlots,
    &'static Transform,
    Option<&'static ChildOf>,
    Option<Ref<'static, TwoBoneIkChains>>,
    Option<Ref<'static, LookAt>>,
    Option<Ref<'static, FootPlacement>>,
    Option<&'static ClipCurves>,
);

/// The skeletons with something to solve (a crowd without IK costs the system nothing).
type WithIk = Or<(With<TwoBoneIkChains>, With<LookAt>, With<FootPlacement>)>;

/// Solves every skeleton's feet, chains and look-at on its sampled pose, in place.
pub(crate) fn solve_ik(
    _: OnMainThread,
    mut skeletons: Query<Solving, WithIk>,
    joints: Query<JointView>,
    globals: Query<&'static GlobalTransform>,
    mut scratch: Local<IkScratch>,
) {
    let scratch = &mut *scratch;
    for (root, mut pose, binding, mut slots, root_local, root_parent, chains, look, feet, curves) in
        &mut skeletons
    {
        if pose.bindings() == 0 {
            continue; // Nothing bound yet (its clip is loading): no joints to find.
        }
        let asked = IkNames {
            feet: feet.as_deref(),
            chains: chains.as_deref().map_or(&[], |c| c.0.as_slice()),
            look: look.as_deref(),
        };
        let edited = [feet.map(|f| f.is_changed()), chains.map(|c| c.is_changed())]
            .into_iter()
            .chain([look.map(|l| l.is_changed())])
            .any(|changed| changed == Some(true));
        slots.find(pose.bindings(), edited, &asked, &binding.skeleton, &joints);
        // The root's world transform now (its `GlobalTransform` is last frame's: the root may
        // have moved since, by root motion).
        let parent_world = root_parent
            .and_then(|p| globals.get(p.parent()).ok())
            .copied()
            .unwrap_or_default();
        let skeleton = OnSkeleton {
            root,
            root_world: parent_world * *root_local,
            bound: &binding.skeleton,
            joints: &joints,
            globals: &globals,
        };
        let mut found = slots.slots.as_slice();
        if let Some(feet) = asked.feet {
            let (legs, rest) = found.split_at(3 * feet.legs.len() + 1);
            found = rest;
            if feet.enabled {
                feet::place_feet(scratch, &skeleton, (feet, curves), legs, &mut pose);
            }
        }
        for chain in asked.chains {
            let (ends, rest) = found.split_at(3);
            found = rest;
            chains::solve_chain(scratch, &skeleton, chain, ends, &mut pose);
        }
        if let Some(look) = asked.look {
            chains::look_at(scratch, &skeleton, look, found, &mut pose);
        }
    }
}

/// What a skeleton's IK components ask for, by name.
struct IkNames<'a> {
    feet: Option<&'a FootPlacement>,
    chains: &'a [TwoBoneChain],
    look: Option<&'a LookAt>,
}

impl IkNames<'_> {
    /// Every joint named, in the order the solves read their slots: each leg's hip, knee and
    /// ankle then the pelvis, each chain's start, mid and end, the look-at's joints.
    fn names(&self) -> impl Iterator<Item = &str> {
        let feet = self.feet.into_iter().flat_map(|f| {
            f.legs
                .iter()
                .flat_map(|l| [&l.hip, &l.knee, &l.ankle])
                .chain([&f.pelvis])
        });
        let chains = self.chains.iter().flat_map(|c| [&c.start, &c.mid, &c.end]);
        let look = self
            .look
            .into_iter()
            .flat_map(|l| l.joints.iter().map(|j| &j.name));
        feet.chain(chains).chain(look).map(String::as_str)
    }
}

/// The slots of the joints a skeleton's IK names (required by the IK components): found
/// when the skeleton binds, or when the names asked for change, so no solve looks a name up
/// per frame.
#[derive(Component, Clone, Debug, Default)]
pub(crate) struct IkSlots {
    /// The binding they were found in ([`SkeletonPose::bindings`]).
    found_in: u32,
    /// The names they were found for, in [`IkNames::names`]' order.
    names: Vec<String>,
    /// Each name's slot (`None`: the skeleton has no joint of that name).
    slots: Vec<Option<usize>>,
}

impl IkSlots {
    /// Finds the slots of `asked`'s joints again where the skeleton bound since, or the
    /// components were `edited` and name other joints now.
    fn find(
        &mut self,
        bindings: u32,
        edited: bool,
        asked: &IkNames,
        skeleton: &BoundSkeleton,
        joints: &Query<JointView>,
    ) {
        // A component removed changes the names without changing a component.
        let resized = self.slots.len() != asked.names().count();
        let renamed =
            (edited || resized) && !asked.names().eq(self.names.iter().map(String::as_str));
        if self.found_in == bindings && !renamed {
            return;
        }
        let by_name = joints_by_name(skeleton.joints().iter().enumerate().filter_map(
            |(slot, &joint)| joints.get(joint).ok().map(|(j, _)| (j.name.as_str(), slot)),
        ));
        self.found_in = bindings;
        self.names = asked.names().map(str::to_owned).collect();
        self.slots = asked.names().map(|n| by_name.get(n).copied()).collect();
    }
}

/// One skeleton as its solves read it: its root, the root's world transform now, its table
/// of joints and parents, and the joints' and targets' transforms.
struct OnSkeleton<'a, 'w, 's> {
    root: Entity,
    root_world: GlobalTransform,
    bound: &'a BoundSkeleton,
    joints: &'a Query<'w, 's, JointView>,
    globals: &'a Query<'w, 's, &'static GlobalTransform>,
}

impl OnSkeleton<'_, '_, '_> {
    /// Where `target` is in world space (`None` for an entity that is gone).
    fn target(&self, target: IkTarget) -> Option<Vec3> {
        match target {
            IkTarget::Point(p) => Some(p),
            IkTarget::Entity(e) => self.globals.get(e).ok().map(GlobalTransform::translation),
        }
    }
}
