//! Clocks start when what they play has loaded: a skeleton whose clip, layers' clips, blend
//! space or state machines (and their clips) are still loading holds its time, its layers' clocks, its drivers
//! and its root where they are. So a run starts the same frame after its assets arrive,
//! however long they take, and the same command prints the same frames.

use crate::clip::KeyframeClip;
use crate::play::{
    AnimationStateMachine, BlendSpace, ClipBlend, PlayBlendSpace, PlayClip, PlayStateMachine,
};
use crate::schedule::OnMainThread;
use bevy::prelude::*;

/// What holding a skeleton until its assets load reads on its root.
type Held = (
    &'static PlayClip,
    &'static mut ClipBlend,
    Option<&'static PlayBlendSpace>,
    Option<&'static PlayStateMachine>,
);

/// The assets a held skeleton may wait for.
#[derive(bevy::ecs::system::SystemParam)]
pub(crate) struct Played<'w> {
    server: Option<Res<'w, AssetServer>>,
    clips: Res<'w, Assets<KeyframeClip>>,
    spaces: Res<'w, Assets<BlendSpace>>,
    machines: Res<'w, Assets<AnimationStateMachine>>,
}

impl Played<'_> {
    /// Whether `id` is on its way (not here, and loading).
    fn loading<A: Asset>(&self, id: impl Into<AssetId<A>>, here: bool) -> bool {
        !here
            && self
                .server
                .as_ref()
                .is_some_and(|s| s.load_state(id.into()).is_loading())
    }

    /// Whether a clip of `id` is on its way.
    fn clip_loading(&self, id: AssetId<KeyframeClip>) -> bool {
        self.loading(id, self.clips.contains(id))
    }

    /// Whether the blend space `handle`, or one of its clips, is on its way.
    fn space_loading(&self, handle: &Handle<BlendSpace>) -> bool {
        match self.spaces.get(handle) {
            Some(space) => space.clips.iter().any(|h| self.clip_loading(h.id())),
            None => self.loading(handle.id(), false),
        }
    }

    /// Whether one of `play`'s machines, or a clip or blend space one plays, is on its way.
    fn machines_loading(&self, play: &PlayStateMachine) -> bool {
        play.machines()
            .iter()
            .any(|m| match self.machines.get(&m.machine) {
                Some(machine) => {
                    machine.clips.iter().any(|(_, h)| self.clip_loading(h.id()))
                        || machine.spaces.iter().any(|(_, h)| self.space_loading(h))
                }
                None => self.loading(m.machine.id(), false),
            })
    }
}

/// Starts each held skeleton once nothing it plays is still loading, in a frame in which
/// time passes: an app's first frame has none, and a skeleton whose assets were there by
/// then would otherwise start a frame behind one whose assets took longer. A clip that
/// failed to load does not hold it (Bevy reports the failure; the skeleton plays what did
/// load), and a skeleton once started is never held again.
pub(crate) fn start_when_loaded(
    _: OnMainThread,
    time: Res<Time>,
    played: Played,
    mut roots: Query<Held>,
) {
    if time.delta_secs() == 0.0 {
        return;
    }
    for (play, mut blend, locomotion, machines) in &mut roots {
        if !blend.waiting_for_assets() {
            continue;
        }
        let clip_loading = std::iter::once(&play.clip)
            .chain(blend.layers(play).map(|l| &l.clip))
            .any(|h| played.clip_loading(h.id()));
        let space_loading = locomotion.is_some_and(|p| played.space_loading(&p.space));
        let machine_loading = machines.is_some_and(|m| played.machines_loading(m));
        if !(clip_loading || space_loading || machine_loading) {
            blend.start();
        }
    }
}
