//! Marker events: a clip's named times, reported as the playhead crosses them, with what
//! they carry; and the event types a marker can be built into.

use bevy::prelude::*;
use std::collections::HashMap;
use std::sync::Arc;

/// Triggered each time a skeleton's clock crosses a marker of the clip it plays (and each
/// time a layer with weight crosses one of its clip's, naming the layer): once per crossing,
/// in order, also across a loop wrap, several times in one long frame, and when playing
/// backward; never while paused or when the time is set by hand (see
/// [`AnimationClock::scrub_to`](crate::AnimationClock::scrub_to)). The drivers' layers (a
/// blend space's clips, a state machine's) play one motion between them over the joints they
/// share: of those, only the heaviest fires, so a step blended from a walk and a run, or
/// crossfaded from one to the other, fires once. It fires on the skeleton's
/// root, or on the entity of the joint the marker names ([`ClipMarker::on`]).
///
/// Observe it on the root (`commands.entity(root).observe(|m: On<MarkerCrossed>| …)`), on a
/// joint, or globally with `app.add_observer`. It is triggered through `Commands` in
/// [`QuatAnimSystems::AdvanceTime`](crate::QuatAnimSystems::AdvanceTime), so the observers
/// run at `PostUpdate`'s next sync point (at the latest when `PostUpdate` ends), in the same
/// frame.
///
/// [`ClipMarker::on`]: crate::ClipMarker::on
#[derive(EntityEvent, Clone, Debug, PartialEq, Reflect)]
pub struct MarkerCrossed {
    /// Where it fires: the root whose clock crossed the marker, or the joint it names.
    pub entity: Entity,
    /// The skeleton's root.
    pub root: Entity,
    /// The marker's name.
    pub marker: String,
    /// The marker's time in the clip.
    pub time: f32,
    /// The layer whose clip has the marker: `None` for the base clip, `Some(i)` for
    /// `PlayClip::layers[i]` (markers of layers fire while the layer has weight).
    pub layer: Option<usize>,
    /// What the marker carries, as written ([`ClipMarker::payload`](crate::ClipMarker)).
    #[reflect(ignore)]
    pub payload: Option<Arc<ron::Value>>,
}

/// An event type a marker can carry, like `bevy_animation`'s `AnimationEvent`: built from
/// the marker's payload when its playhead crosses it and triggered on the entity it fires
/// on. Register it with [`MarkerEventApp::add_marker_event`] under the name markers give in
/// `event:`.
///
/// ```
/// use bevy::prelude::*;
/// use bevy_quat_anim::MarkerEvent;
///
/// #[derive(EntityEvent)]
/// struct Footstep {
///     entity: Entity,
///     foot: String,
/// }
///
/// impl MarkerEvent for Footstep {
///     fn from_marker(entity: Entity, payload: Option<&ron::Value>) -> Result<Self, String> {
///         #[derive(serde::Deserialize)]
///         struct Written {
///             foot: String,
///         }
///         let written: Written = payload
///             .ok_or("no payload")?
///             .clone()
///             .into_rust()
///             .map_err(|e| e.to_string())?;
///         Ok(Self { entity, foot: written.foot })
///     }
/// }
/// ```
pub trait MarkerEvent: EntityEvent + Send + Sync + 'static {
    /// The event of a crossing firing on `entity`, from the marker's payload (`None` where it
    /// has none); an error (warned about once per marker) where the payload does not make
    /// one.
    ///
    /// # Errors
    /// What is wrong with the payload, in words.
    fn from_marker(entity: Entity, payload: Option<&ron::Value>) -> Result<Self, String>;
}

/// Builds one registered event type from a crossing and triggers it.
type Fire = fn(Entity, Option<&ron::Value>, &mut Commands) -> Result<(), String>;

fn fire<E>(
    entity: Entity,
    payload: Option<&ron::Value>,
    commands: &mut Commands,
) -> Result<(), String>
where
    E: MarkerEvent + for<'t> Event<Trigger<'t>: Default>,
{
    commands.trigger(E::from_marker(entity, payload)?);
    Ok(())
}

/// The event types markers can be built into, by the names they were registered under.
#[derive(Resource, Default)]
pub struct MarkerEvents {
    by_name: HashMap<String, Fire>,
}

impl MarkerEvents {
    /// Builds the event registered as `name` for a crossing on `entity` and triggers it;
    /// why not, where it is not registered or its payload makes none.
    pub(crate) fn fire(
        &self,
        name: &str,
        entity: Entity,
        payload: Option<&ron::Value>,
        commands: &mut Commands,
    ) -> Result<(), String> {
        let fire = self
            .by_name
            .get(name)
            .ok_or_else(|| format!("no event type is registered as {name:?}"))?;
        fire(entity, payload, commands)
    }
}

/// Registers the event types markers carry.
pub trait MarkerEventApp {
    /// Lets markers with `event: "<name>"` trigger `E`, built by [`MarkerEvent::from_marker`]
    /// from their payloads. A later registration of the same name replaces the earlier.
    fn add_marker_event<E>(&mut self, name: impl Into<String>) -> &mut Self
    where
        E: MarkerEvent + for<'t> Event<Trigger<'t>: Default>;
}

impl MarkerEventApp for App {
    fn add_marker_event<E>(&mut self, name: impl Into<String>) -> &mut Self
    where
        E: MarkerEvent + for<'t> Event<Trigger<'t>: Default>,
    {
        let mut events = self.world_mut().get_resource_or_init::<MarkerEvents>();
        events.by_name.insert(name.into(), fire::<E>);
        self
    }
}
