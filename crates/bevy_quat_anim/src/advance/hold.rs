//! Clocks start when what they play has loaded: a skeleton whose clip, layers' clips or blend
//! space (and its clips) are still loading holds its time, its layers' clocks, its drivers
//! and its root where they are. So a run starts the same frame after its assets arrive,
//! however long they take, and the same command prints the same frames.

use crate::clip::KeyframeClip;
use crate::play::{BlendSpace, ClipBlend, PlayBlendSpace, PlayClip};
use crate::schedule::OnMainThread;
use bevy::prelude::*;

/// What holding a skeleton until its assets load reads on its root.
type Held = (
    &'static PlayClip,
    &'static mut ClipBlend,
    Option<&'static PlayBlendSpace>,
);

/// Starts each held skeleton once nothing it plays is still loading, in a frame in which
/// time passes: an app's first frame has none, and a skeleton whose assets were there by
/// then would otherwise start a frame behind one whose assets took longer. A clip that
/// failed to load does not hold it (Bevy reports the failure; the skeleton plays what did
/// load), and a skeleton once started is never held again.
pub(crate) fn start_when_loaded(
    _: OnMainThread,
    time: Res<Time>,
    server: Option<Res<AssetServer>>,
    clips: Res<Assets<KeyframeClip>>,
    spaces: Res<Assets<BlendSpace>>,
    mut roots: Query<Held>,
) {
    if time.delta_secs() == 0.0 {
        return;
    }
    for (play, mut blend, locomotion) in &mut roots {
        if !blend.waiting_for_assets() {
            continue;
        }
        let loading = |id: AssetId<KeyframeClip>| {
            !clips.contains(id)
                && server
                    .as_ref()
                    .is_some_and(|s| s.load_state(id).is_loading())
        };
        let clip_loading = std::iter::once(&play.clip)
            .chain(blend.layers(play).map(|l| &l.clip))
            .any(|h| loading(h.id()));
        let space_loading = locomotion.is_some_and(|p| match spaces.get(&p.space) {
            Some(space) => space.clips.iter().any(|h| loading(h.id())),
            None => server
                .as_ref()
                .is_some_and(|s| s.load_state(&p.space).is_loading()),
        });
        if !(clip_loading || space_loading) {
            blend.start();
        }
    }
}
