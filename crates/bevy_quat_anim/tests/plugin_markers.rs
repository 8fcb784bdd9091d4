//! Markers with what they carry: a RON payload handed to `MarkerCrossed`, fired on the joint
//! a marker names (or the root), and a registered event type built from the payload and
//! triggered there; an unknown joint or event type is warned about and the app runs on.

mod common;

use bevy::prelude::*;
use bevy_quat_anim::prelude::*;
use bevy_quat_anim::{MarkerEvent, MarkerEventApp, ron};
use common::*;
use std::sync::{Arc, Mutex};

/// A footstep as game code wants it: which foot, on the entity it fired on.
#[derive(EntityEvent, Clone, Debug, PartialEq)]
struct Footstep {
    entity: Entity,
    foot: String,
    loud: bool,
}

impl MarkerEvent for Footstep {
    fn from_marker(entity: Entity, payload: Option<&ron::Value>) -> Result<Self, String> {
        #[derive(serde::Deserialize)]
        struct Written {
            foot: String,
            loud: bool,
        }
        let written: Written = payload
            .ok_or("no payload")?
            .clone()
            .into_rust()
            .map_err(|e| e.to_string())?;
        Ok(Self {
            entity,
            foot: written.foot,
            loud: written.loud,
        })
    }
}

const CLIP: &str = r#"(
    duration: 1.0,
    markers: [
        (name: "left_down", time: 0.25, payload: (foot: "left", loud: true), on: "left_foot",
         event: "Footstep"),
        (name: "cue", time: 0.5, payload: [1, 2, 3]),
        (name: "nowhere", time: 0.6, on: "tail", event: "Unregistered"),
        (name: "bad_step", time: 0.75, payload: 7, event: "Footstep"),
    ],
    tracks: {
        "left_foot": (times: [0.0], rotations: [Quat(1.0, 0.0, 0.0, 0.0)]),
    },
)"#;

#[test]
fn markers_carry_payloads_to_their_joints_and_build_registered_events() {
    let clip = KeyframeClip::from_ron_str(CLIP, "step.qanim.ron").unwrap();
    let mut app = app();
    app.add_marker_event::<Footstep>("Footstep");
    let (root, _) = spawn_playing(&mut app, clip);
    let foot = app
        .world_mut()
        .spawn((Joint::new("left_foot"), ChildOf(root)))
        .id();
    let crossed: Arc<Mutex<Vec<MarkerCrossed>>> = Arc::default();
    let steps: Arc<Mutex<Vec<Footstep>>> = Arc::default();
    let (c, s) = (crossed.clone(), steps.clone());
    app.add_observer(move |m: On<MarkerCrossed>| c.lock().unwrap().push(m.event().clone()));
    app.world_mut()
        .entity_mut(foot)
        .observe(move |f: On<Footstep>| s.lock().unwrap().push(f.event().clone()));
    // One second at 60 fps crosses each marker once.
    step(&mut app, 60);
    let crossed = crossed.lock().unwrap();
    let names: Vec<&str> = crossed.iter().map(|m| m.marker.as_str()).collect();
    assert_eq!(names, ["left_down", "cue", "nowhere", "bad_step"]);
    // On the joint it names, carrying its payload; the root named too.
    assert_eq!((crossed[0].entity, crossed[0].root), (foot, root));
    let cue = crossed[1].payload.as_deref().expect("a payload");
    assert_eq!(cue.clone().into_rust::<Vec<u32>>().unwrap(), [1, 2, 3]);
    assert_eq!(crossed[1].entity, root, "no joint named: the root");
    // A joint the skeleton lacks: on the root; an unregistered event: the marker alone.
    assert_eq!(crossed[2].entity, root);
    // The registered event, built from the payload, on the joint's entity; the payload that
    // makes none (a number) triggers no event, only its marker.
    let steps = steps.lock().unwrap();
    assert_eq!(
        *steps,
        [Footstep {
            entity: foot,
            foot: "left".into(),
            loud: true
        }]
    );
}

#[test]
fn a_marker_after_the_clips_end_is_refused_where_it_is_written() {
    let late = CLIP.replace("time: 0.75", "time: 1.5");
    let error = KeyframeClip::from_ron_str(&late, "step.qanim.ron").unwrap_err();
    assert_eq!((error.line, error.column), (8, 16), "{error}");
    assert!(error.message.contains("bad_step"), "{error}");
}
