//! The state machine asset: a `*.states.ron` file ([`MachineDesc`] as written), its clips and
//! blend spaces loaded beside it, checked as it loads.

use super::super::blend_space::BlendSpace;
use crate::clip::{
    ClipFormatError, KeyframeClip, RonAssetLoadError, error_at_name, parse_ron, read_text,
};
use bevy::asset::{AssetLoader, AssetPath, LoadContext, io::Reader};
use bevy::prelude::*;
use quat_anim::state_machine::MachineDesc;

/// An animation state machine: parameters, states (each playing a clip, a blend space or a
/// machine of its own), transitions ([`quat_anim::state_machine`] has the rules). Load one
/// from a `*.states.ron` file, its clips and blend spaces named by path relative to it, and
/// play it with [`PlayStateMachine`](super::PlayStateMachine):
///
/// ```ron
/// (
///     parameters: [
///         (name: "speed", kind: Float(0.0)),     // m/s, read by the blend space
///         (name: "jump", kind: Trigger),
///     ],
///     entry: "locomotion",
///     states: [
///         (name: "locomotion", motion: BlendSpace(space: "locomotion.blend.ron", parameters: ["speed"])),
///         (name: "jump", motion: Clip("jump.qanim.ron")),
///     ],
///     transitions: [   // in priority order
///         (from: Any, to: "jump", when: [Trigger("jump")], duration: 0.15),
///         (from: State("jump"), to: "locomotion", exit_time: 0.9, duration: 0.3),
///     ],
/// )
/// ```
///
/// A transition's optional fields: `when` (all must hold: `Float("speed", Greater, 0.1)`,
/// `Bool("grounded", true)`, `Trigger("jump")`), `exit_time`, `duration` (seconds, 0),
/// `curve` (`SmoothStep`, `Linear`, `EaseIn`, `EaseOut`) and `interruption` (`NextState`,
/// `None`, `Any`). A state's optional `speed` scales its time.
#[derive(Asset, TypePath, Clone, Debug)]
pub struct AnimationStateMachine {
    /// The machine as written (every reference by name).
    pub desc: MachineDesc,
    /// Its clips, by the names its states use.
    pub clips: Vec<(String, Handle<KeyframeClip>)>,
    /// Its blend spaces, by the names its states use.
    pub spaces: Vec<(String, Handle<BlendSpace>)>,
}

impl AnimationStateMachine {
    /// The clip its states call `name`.
    #[must_use]
    pub fn clip(&self, name: &str) -> Option<&Handle<KeyframeClip>> {
        self.clips.iter().find(|(n, _)| n == name).map(|(_, h)| h)
    }

    /// The blend space its states call `name`.
    #[must_use]
    pub fn space(&self, name: &str) -> Option<&Handle<BlendSpace>> {
        self.spaces.iter().find(|(n, _)| n == name).map(|(_, h)| h)
    }
}

/// Loads [`AnimationStateMachine`]s from `*.states.ron` files: a malformed file, or one that
/// names an unknown state or parameter, reads a parameter as a type it is not, or lacks its
/// entry state, is refused with its path, line and column; a state no transition reaches is
/// a warning. The clips and blend spaces it names load as dependencies.
#[derive(Default, TypePath)]
pub struct StateMachineLoader;

impl AssetLoader for StateMachineLoader {
    type Asset = AnimationStateMachine;
    type Settings = ();
    type Error = RonAssetLoadError;

    async fn load(
        &self,
        reader: &mut dyn Reader,
        _settings: &(),
        load_context: &mut LoadContext<'_>,
    ) -> Result<AnimationStateMachine, Self::Error> {
        let (text, path) = read_text(reader, load_context).await?;
        let desc: MachineDesc = parse_ron(&text, &path)?;
        read_desc(desc, &text, &path, load_context)
    }

    fn extensions(&self) -> &[&str] {
        &["states.ron"]
    }
}

/// The checked machine, its motions loading relative to the file.
fn read_desc(
    desc: MachineDesc,
    text: &str,
    path: &str,
    load_context: &mut LoadContext<'_>,
) -> Result<AnimationStateMachine, RonAssetLoadError> {
    check(&desc, text, path)?;
    let base = load_context.path().clone();
    let (clip_names, space_names) = desc.motions();
    let mut clips = Vec::with_capacity(clip_names.len());
    for name in clip_names {
        let at = base.resolve_embed(&AssetPath::parse(name));
        clips.push((name.to_owned(), load_context.load::<KeyframeClip>(at)));
    }
    let mut spaces = Vec::with_capacity(space_names.len());
    for name in space_names {
        let at = base.resolve_embed(&AssetPath::parse(name));
        spaces.push((name.to_owned(), load_context.load::<BlendSpace>(at)));
    }
    Ok(AnimationStateMachine {
        clips,
        spaces,
        desc,
    })
}

/// `desc` checked (names, types, entry, numbers), its errors at the name they are about;
/// unreachable states warned about.
pub(crate) fn check(desc: &MachineDesc, text: &str, path: &str) -> Result<(), ClipFormatError> {
    let unreachable = desc
        .check()
        .map_err(|e| error_at_name(text, path, e.name(), e.to_string()))?;
    for state in unreachable {
        let name = state.rsplit('/').next().unwrap_or(&state);
        let at = error_at_name(text, path, name, String::new());
        warn!(
            "{}:{}:{}: state {state:?} is not reachable from the entry",
            at.path, at.line, at.column
        );
    }
    Ok(())
}
