//! Binding joints' own [`KeyframeTrack`]s, on skeletons that play no clip: packed into one
//! [`TrackSet`] per skeleton, shared by every skeleton whose joints share the same tracks.

use super::stale::StaleBindings;
use crate::clip::KeyframeTrack;
use crate::play::PlayClip;
use crate::pose::{BoundLayer, BoundSkeleton, PoseBinding, PoseSlot, SkeletonPose, assign_slots};
use crate::schedule::OnMainThread;
use crate::skeleton::{AnimatedJoints, AnimationClock, JointRest};
use bevy::prelude::*;
use quat_anim::TrackSet;
use quat_anim::pose::LocalPose;
use std::collections::HashMap;
use std::sync::{Arc, Weak};

/// Clocks whose joints play their own tracks.
type ClocksWithoutClip = (With<AnimationClock>, Without<PlayClip>);

/// What binding joints' own tracks reads and writes on a clock entity.
type BindingJointTracks = (
    Entity,
    Option<Ref<'static, AnimatedJoints>>,
    &'static mut PoseBinding,
    &'static mut SkeletonPose,
);

/// Binds the joints' own [`KeyframeTrack`]s on skeletons that play no clip, when the tracks
/// or the joints change (or the binding went stale: [`StaleBindings`]), packing them into a [`TrackSet`] (shared with every skeleton whose
/// joints play the same tracks in the same order).
pub(crate) fn bind_joint_tracks(
    _: OnMainThread,
    stale: Res<StaleBindings>,
    mut packed: ResMut<PackedTrackSets>,
    mut clocks: Query<BindingJointTracks, ClocksWithoutClip>,
    mut removed_players: RemovedComponents<PlayClip>,
    tracks: Query<(Option<&KeyframeTrack>, &JointRest, Option<&ChildOf>)>,
    mut slots: Query<&mut PoseSlot>,
) {
    let lost_clip: Vec<Entity> = removed_players.read().collect();
    let mut pruned = false;
    for (clock, joints, mut binding, mut pose) in &mut clocks {
        let joints_changed = joints.as_ref().is_some_and(|j| j.is_changed());
        if !(joints_changed || stale.contains(clock) || lost_clip.contains(&clock)) {
            continue;
        }
        if !pruned {
            packed.prune();
            pruned = true;
        }
        let joints: &[Entity] = joints.as_ref().map_or(&[], |j| j.collection());
        // Joints with a track take the next slot, in order; the others are unbound.
        let mut sources: Vec<KeyframeTrack> = Vec::new();
        let mut rest = Vec::new();
        let mut joint_slots = Vec::with_capacity(joints.len());
        for &joint in joints {
            let with_track = tracks.get(joint).ok().and_then(|(t, r, _)| Some((t?, r)));
            let slot = with_track.map(|(track, joint_rest)| {
                sources.push(track.clone());
                rest.push(joint_rest.joint_transform());
                sources.len() - 1
            });
            joint_slots.push((joint, slot));
        }
        let rest = LocalPose::from_joints(rest);
        let base = BoundLayer::base(packed.get_or_pack(sources));
        let skeleton = BoundSkeleton::new(clock, &joint_slots, rest.len(), |joint| {
            let parent = tracks.get(joint).ok().and_then(|(.., parent)| parent);
            parent.map(ChildOf::parent)
        });
        binding.rebind(&mut pose, rest, base, skeleton);
        binding.mark_channels(&mut pose);
        assign_slots(&mut slots, clock, &pose, joint_slots);
    }
}

/// The track sets packed from joints' own tracks, found again by the identity of the
/// `Arc`'d tracks they were packed from: skeletons whose joints share the same tracks (a
/// crowd built in code) share one set, as skeletons playing one clip do.
#[derive(Resource, Default)]
pub(crate) struct PackedTrackSets(HashMap<Vec<[usize; 3]>, PackedFrom>);

/// A packed set and the tracks it came from, held so that their addresses, the key, cannot
/// be reused by other tracks while the entry lives.
struct PackedFrom {
    _sources: Vec<KeyframeTrack>,
    set: Weak<TrackSet>,
}

impl PackedTrackSets {
    /// The shared set packed from `sources` in order, packing it if no skeleton holds one.
    fn get_or_pack(&mut self, sources: Vec<KeyframeTrack>) -> Arc<TrackSet> {
        let address = |track: &Option<Arc<quat_anim::Vec3Track>>| {
            track.as_ref().map_or(0, |t| Arc::as_ptr(t) as usize)
        };
        let key: Vec<[usize; 3]> = sources
            .iter()
            .map(|t| {
                [
                    Arc::as_ptr(&t.rotation) as usize,
                    address(&t.translation),
                    address(&t.scale),
                ]
            })
            .collect();
        if let Some(set) = self.0.get(&key).and_then(|entry| entry.set.upgrade()) {
            return set;
        }
        let set = Arc::new(TrackSet::new(
            sources.iter().map(KeyframeTrack::joint_tracks),
        ));
        let entry = PackedFrom {
            _sources: sources,
            set: Arc::downgrade(&set),
        };
        self.0.insert(key, entry);
        set
    }

    /// Forgets the sets no skeleton plays any more (and lets their tracks go).
    fn prune(&mut self) {
        self.0.retain(|_, entry| entry.set.strong_count() > 0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use quat_anim::{Interpolation, Quat as Q, RotationTrack, Vec3 as V};

    fn track(degrees: f32) -> KeyframeTrack {
        let end = Q::from_axis_angle(V::Z, degrees.to_radians());
        let rotation =
            RotationTrack::new(vec![0.0, 1.0], vec![Q::IDENTITY, end], Interpolation::Slerp);
        KeyframeTrack::new(rotation.unwrap())
    }

    #[test]
    fn skeletons_sharing_tracks_share_one_packed_set_and_others_do_not() {
        let (arm, leg) = (track(30.0), track(60.0));
        let mut sets = PackedTrackSets::default();
        let a = sets.get_or_pack(vec![arm.clone(), leg.clone()]);
        let b = sets.get_or_pack(vec![arm.clone(), leg.clone()]);
        assert!(
            Arc::ptr_eq(&a, &b),
            "the same Arc'd tracks in the same order"
        );
        // Equal keys in other allocations, or another order, are other sets.
        let copied = sets.get_or_pack(vec![track(30.0), leg.clone()]);
        let swapped = sets.get_or_pack(vec![leg.clone(), arm.clone()]);
        assert!(!Arc::ptr_eq(&a, &copied) && !Arc::ptr_eq(&a, &swapped));
        assert_eq!(sets.0.len(), 3);
        // Once no skeleton holds a set, pruning forgets it.
        drop((copied, swapped));
        sets.prune();
        assert_eq!(sets.0.len(), 1);
        drop((a, b));
        sets.prune();
        assert!(sets.0.is_empty());
    }
}
