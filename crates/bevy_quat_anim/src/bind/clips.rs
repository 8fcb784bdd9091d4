//! Binding [`PlayClip`]s: each clip's tracks to the skeleton's joints by name, into the slots
//! of its pose, when something that decides the binding changes.

use super::stale::StaleBindings;
use crate::clip::{Changes, KeyframeClip, changed_assets};
use crate::curves::Rebound;
use crate::play::{BlendMode, ClipBlend, Fade, LayerMask, PlayClip, TransitionMode};
use crate::pose::{
    BindingKey, BoundLayer, BoundSkeleton, MAX_LAYERS, PoseBinding, PoseSlot, SkeletonPose,
    assign_slots,
};
use crate::schedule::OnMainThread;
use crate::skeleton::{AnimatedJoints, AnimationClock, Joint, JointRest, joints_by_name};
use bevy::prelude::*;
use quat_anim::compress::{Channel, ChannelForm, name_hash};
use quat_anim::pose::{JointTransform, LocalPose};
use std::borrow::Cow;
use std::collections::{BTreeMap, BTreeSet, HashMap};

/// What binding reads and writes on a skeleton's root.
type RootBinding = (
    Entity,
    &'static mut PlayClip,
    &'static mut ClipBlend,
    &'static mut AnimationClock,
    Option<Ref<'static, AnimatedJoints>>,
    &'static mut PoseBinding,
    &'static mut SkeletonPose,
);

/// What binding reads of the joints.
type JointInfo = (&'static Joint, &'static JointRest, Option<&'static ChildOf>);

/// Binds clips to joints by name where anything that decides the binding changed (or the
/// binding went stale: [`StaleBindings`], which this empties): starts a requested crossfade,
/// lays out the pose's slots, binds the base, the clip fading out and the layers into them,
/// and reports what did not match.
pub(crate) fn bind_clips(
    _: OnMainThread,
    // The bindings gone stale, and the skeletons bound this frame (for their float tracks).
    (mut stale, mut rebound): (ResMut<StaleBindings>, ResMut<Rebound>),
    mut events: MessageReader<AssetEvent<KeyframeClip>>,
    clips: Res<Assets<KeyframeClip>>,
    mut roots: Query<RootBinding>,
    joints: Query<JointInfo>,
    mut pose_slots: Query<&mut PoseSlot>,
) {
    let changed: BTreeSet<AssetId<KeyframeClip>> =
        changed_assets(&mut events, Changes::Arrived).collect();
    for (root, mut play, mut blend, mut clock, animated, mut binding, mut pose) in &mut roots {
        let stale = stale.contains(root);
        if !(stale || needs_binding(&play, &blend, &binding, animated.as_ref(), &changed)) {
            continue;
        }
        let Some(clip) = clips.get(&play.clip) else {
            continue; // Not loaded yet (or failed): bound when it arrives.
        };
        // An inertialization this switch interrupts: its offsets go on, by joint, into the
        // next one's start, so the next starts from the output.
        let interrupted = blend
            .inertialization()
            .filter(|(elapsed, duration)| elapsed < duration)
            .map(|(elapsed, _)| elapsed * clock.speed.abs());
        if let Some(pending) = play.bypass_change_detection().pending_crossfade.take() {
            start_crossfade(pending, &mut blend, &mut clock, &clips);
        }
        let carried = interrupted.and_then(|since| binding.take_inertia(since));
        let joint_entities: &[Entity] = animated.as_ref().map_or(&[], |a| a.collection());
        let fading = blend.fade.as_ref().and_then(|f| clips.get(&f.from));
        let layer_clips: Vec<Option<&KeyframeClip>> =
            blend.layers(&play).map(|l| clips.get(&l.clip)).collect();
        let layout = SlotLayout::new(root, clip, fading, &layer_clips, joint_entities, &joints);
        // A layer's track lands in the slot of the joint of its name, where there is one.
        let layer = |over: &KeyframeClip, mode: BlendMode, mask: Option<&LayerMask>| {
            layout.bind(over, mode, mask, &joints)
        };
        binding.rebind(
            &mut pose,
            layout.rest.clone(),
            layer(clip, BlendMode::Override, None),
            layout.skeleton.clone(),
        );
        binding.fading = fading.map(|f| layer(f, BlendMode::Override, None));
        if let Some(carried) = carried {
            binding.carry_inertia(carried);
        }
        binding.layers = blend
            .layers(&play)
            .zip(&layer_clips)
            .map(|(l, c)| c.map(|c| layer(c, l.mode, l.mask.as_ref())))
            .collect();
        binding.mark_channels(&mut pose);
        assign_slots(&mut pose_slots, root, &pose, layout.slots.iter().copied());
        binding.key = binding_key(&play, &blend);
        rebound.0.push(root);
        report(
            root,
            &play,
            &mut blend,
            clip,
            &layout,
            !joint_entities.is_empty(),
        );
    }
    stale.0.clear();
}

/// Whether a skeleton must bind again: a `PlayClip` that plays other clips (or masks other
/// joints, or asks for a crossfade), its joints changed, or one of its clips arrived or
/// changed. Weights, speeds and times are read every frame and never decide a binding.
fn needs_binding(
    play: &Mut<PlayClip>,
    blend: &ClipBlend,
    binding: &PoseBinding,
    animated: Option<&Ref<AnimatedJoints>>,
    changed: &BTreeSet<AssetId<KeyframeClip>>,
) -> bool {
    let joints_changed = animated.is_some_and(|a| a.is_changed());
    // Most frames no asset changed: nothing to look up.
    let clip_changed = !changed.is_empty()
        && bound_clips(play, blend).any(|id| id.is_some_and(|id| changed.contains(&id)));
    let play_changed = play.is_changed()
        && (play.pending_crossfade.is_some() || !same_binding(&binding.key, play, blend));
    // A driver added or removed its layers.
    let driven_changed = blend.driven_revision != binding.key.driven_revision;
    play_changed || driven_changed || joints_changed || clip_changed
}

/// Starts the crossfade [`PlayClip::crossfade_to`] asked for: the clip played so far fades
/// out from where it is, the new one starts at 0. A zero duration, or a clip that is gone,
/// switches at once.
fn start_crossfade(
    (from, duration, mode): (Handle<KeyframeClip>, f32, TransitionMode),
    blend: &mut ClipBlend,
    clock: &mut AnimationClock,
    clips: &Assets<KeyframeClip>,
) {
    let blends = duration > 0.0 && mode != TransitionMode::Cut;
    blend.fade = (blends && clips.contains(&from)).then(|| Fade {
        from,
        from_time: clock.time,
        elapsed: 0.0,
        duration,
        mode,
    });
    clock.time = 0.0;
}

/// Where each joint lands in a skeleton's pose: the base clip's tracks first, in order, then
/// the joints only a layer (or the clip fading out) animates. Found once per binding.
struct SlotLayout<'a> {
    /// Each animated joint's slot, by name.
    slot_of: BTreeMap<Cow<'a, str>, usize>,
    /// The skeleton's joints, by name.
    by_name: HashMap<&'a str, Entity>,
    /// The skeleton's joints' names, by their hashes: what a compressed clip's tracks name.
    by_hash: HashMap<u32, &'a str>,
    /// Each slot's joint and parent.
    skeleton: BoundSkeleton,
    /// Each slot's rest.
    rest: LocalPose,
    /// Each joint and its slot (`None`: nothing animates it).
    slots: Vec<(Entity, Option<usize>)>,
    /// The joints the base clip animates, in the skeleton's order.
    bound_joints: Vec<&'a str>,
    /// The joints it does not.
    unmatched_joints: Vec<&'a str>,
}

impl<'a> SlotLayout<'a> {
    /// Lays out the slots of `joint_entities` for `clip`, the clip `fading` out and the
    /// layers' clips.
    fn new(
        root: Entity,
        clip: &'a KeyframeClip,
        fading: Option<&'a KeyframeClip>,
        layer_clips: &[Option<&'a KeyframeClip>],
        joint_entities: &[Entity],
        joints: &'a Query<JointInfo>,
    ) -> Self {
        let by_name = joints_by_name(
            joint_entities
                .iter()
                .filter_map(|&e| joints.get(e).ok().map(|(j, ..)| (j.name.as_str(), e))),
        );
        let by_hash: HashMap<u32, &str> = by_name.keys().map(|&n| (name_hash(n), n)).collect();
        let base_tracks = clip.track_count();
        let mut slot_of: BTreeMap<Cow<'a, str>, usize> = track_names(clip, &by_hash)
            .enumerate()
            .map(|(slot, (name, _))| (name, slot))
            .collect();
        for over in fading.iter().chain(layer_clips.iter().flatten()) {
            for (name, _) in track_names(over, &by_hash) {
                if by_name.contains_key(&*name) && !slot_of.contains_key(&name) {
                    slot_of.insert(name, slot_of.len());
                }
            }
        }
        let mut rest = vec![JointTransform::IDENTITY; slot_of.len()];
        let (mut bound_joints, mut unmatched_joints) = (Vec::new(), Vec::new());
        let mut slots = Vec::with_capacity(joint_entities.len());
        for &entity in joint_entities {
            let Ok((joint, joint_rest, _)) = joints.get(entity) else {
                continue;
            };
            let name = joint.name.as_str();
            let slot = slot_of.get(name).copied();
            if let Some(slot) = slot {
                rest[slot] = joint_rest.joint_transform();
            }
            // The base clip's tracks come first: a slot past them is a layer's joint.
            match slot {
                Some(slot) if slot < base_tracks => bound_joints.push(name),
                _ => unmatched_joints.push(name),
            }
            slots.push((entity, slot));
        }
        let skeleton = BoundSkeleton::new(root, &slots, slot_of.len(), |joint| {
            joints
                .get(joint)
                .ok()
                .and_then(|(.., parent)| parent)
                .map(ChildOf::parent)
        });
        Self {
            slot_of,
            by_name,
            by_hash,
            skeleton,
            rest: LocalPose::from_joints(rest),
            slots,
            bound_joints,
            unmatched_joints,
        }
    }

    /// `over` bound into these slots as a layer of `mode`, weighed by `mask`.
    fn bind(
        &self,
        over: &KeyframeClip,
        mode: BlendMode,
        mask: Option<&LayerMask>,
        joints: &Query<JointInfo>,
    ) -> BoundLayer {
        let slots = track_names(over, &self.by_hash)
            .map(|(name, _)| self.slot_of.get(&name).and_then(|&i| u32::try_from(i).ok()))
            .collect();
        let entries = mask.map(|mask| mask_entries(mask, &self.slot_of, &self.skeleton, joints));
        BoundLayer::new(
            over.playback().clone(),
            slots,
            mode == BlendMode::Additive,
            entries,
        )
    }
}

/// Reports what the binding left out, once per skeleton and clip (a skeleton still being
/// spawned, a glTF scene on its way, has nothing to compare yet), and keeps the lists a
/// panel shows.
fn report(
    root: Entity,
    play: &PlayClip,
    blend: &mut ClipBlend,
    clip: &KeyframeClip,
    layout: &SlotLayout,
    spawned: bool,
) {
    let layers = blend.layer_count(play);
    if layers + 2 > MAX_LAYERS {
        warn!(
            "skeleton {root}: {layers} layers, of which the first {} play",
            MAX_LAYERS - 2
        );
    }
    let missing: Vec<String> = track_names(clip, &layout.by_hash)
        .filter(|(n, channels)| *channels && !layout.by_name.contains_key(&**n))
        .map(|(n, _)| n.into_owned())
        .collect();
    let id = play.clip.id();
    if spawned && !blend.warned.contains(&id) {
        blend.warned.push(id);
        if !missing.is_empty() {
            warn!("skeleton {root}: the clip animates joints it does not have: {missing:?}");
        }
        if !layout.unmatched_joints.is_empty() {
            let unmatched = &layout.unmatched_joints;
            warn!("skeleton {root}: the clip has no track for joints {unmatched:?}");
        }
    }
    blend.unmatched_tracks = missing;
    blend.unanimated_joints = layout
        .unmatched_joints
        .iter()
        .map(|&n| n.to_owned())
        .collect();
    blend.bound_joints = layout.bound_joints.iter().map(|&n| n.to_owned()).collect();
}

/// Per slot, the entry of `mask` that weighs it: the entry naming its joint, else the entry
/// marked `below` of its nearest ancestor joint (up the skeleton's table, not the hierarchy).
fn mask_entries(
    mask: &LayerMask,
    slot_of: &BTreeMap<Cow<str>, usize>,
    skeleton: &BoundSkeleton,
    joints: &Query<JointInfo>,
) -> Vec<Option<u16>> {
    let entry_of = |name: &str, below_only: bool| {
        mask.entries
            .iter()
            .position(|e| e.joint == name && (e.below || !below_only))
            .and_then(|i| u16::try_from(i).ok())
    };
    let name_of = |slot: usize| {
        joints
            .get(skeleton.joints()[slot])
            .ok()
            .map(|(joint, ..)| joint.name.as_str())
    };
    let mut entries = vec![None; slot_of.len()];
    for (name, &slot) in slot_of {
        if skeleton.joints()[slot] == Entity::PLACEHOLDER {
            continue; // A track of a joint the skeleton lacks.
        }
        entries[slot] = entry_of(name, false).or_else(|| {
            skeleton
                .ancestry(slot)
                .skip(1)
                .find_map(|above| entry_of(name_of(above)?, true))
        });
    }
    entries
}

/// Each track's joint name, in `clip`'s track order, and whether the track has any channel:
/// a clip's own names, or for a compressed clip (which keeps their hashes) the name of the
/// skeleton's joint of that hash. Where none has it, or the track has no channel (compressed
/// clips keep a track for every joint of the skeleton they were made for), the name is `#`
/// and the hash in hex, which matches no joint.
fn track_names<'a>(
    clip: &'a KeyframeClip,
    by_hash: &HashMap<u32, &'a str>,
) -> Box<dyn Iterator<Item = (Cow<'a, str>, bool)> + 'a> {
    let Some(compressed) = clip.compressed() else {
        return Box::new(clip.tracks().map(|(name, _)| (Cow::Borrowed(name), true)));
    };
    let names: Vec<_> = compressed
        .track_name_hashes()
        .iter()
        .enumerate()
        .map(|(track, hash)| {
            let channels = Channel::ALL
                .iter()
                .any(|&c| compressed.form(track, c) != ChannelForm::Absent);
            let name = by_hash
                .get(hash)
                .filter(|_| channels)
                .map_or_else(|| Cow::Owned(format!("#{hash:08x}")), |&n| Cow::Borrowed(n));
            (name, channels)
        })
        .collect();
    Box::new(names.into_iter())
}

/// The clips a skeleton's binding is made of: its clip, the one fading out, each layer's.
fn bound_clips<'a>(
    play: &'a PlayClip,
    blend: &'a ClipBlend,
) -> impl Iterator<Item = Option<AssetId<KeyframeClip>>> + 'a {
    [
        Some(play.clip.id()),
        blend.fade.as_ref().map(|f| f.from.id()),
    ]
    .into_iter()
    .chain(blend.layers(play).map(|l| Some(l.clip.id())))
}

/// What decides the binding of `play`: its clips and its layers' mask joints.
fn binding_key(play: &PlayClip, blend: &ClipBlend) -> BindingKey {
    BindingKey {
        clips: bound_clips(play, blend).collect(),
        driven_revision: blend.driven_revision,
        masks: blend
            .layers(play)
            .map(|l| {
                l.mask
                    .as_ref()
                    .map(|m| m.shape().map(|(j, b)| (j.to_owned(), b)).collect())
            })
            .collect(),
    }
}

/// Whether `play` would bind as `key` was bound, compared without allocating (this runs
/// whenever a `PlayClip` changes, which may be every frame).
fn same_binding(key: &BindingKey, play: &PlayClip, blend: &ClipBlend) -> bool {
    let layers = blend.layer_count(play);
    key.clips.len() == layers + 2
        && key.clips.iter().copied().eq(bound_clips(play, blend))
        && key.masks.len() == layers
        && key
            .masks
            .iter()
            .zip(blend.layers(play))
            .all(|(bound, layer)| match (bound, &layer.mask) {
                (None, None) => true,
                (Some(bound), Some(mask)) => {
                    bound.len() == mask.entries.len()
                        && bound
                            .iter()
                            .zip(mask.shape())
                            .all(|((j, b), (k, c))| j == k && *b == c)
                }
                _ => false,
            })
}
