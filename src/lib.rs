//! The workspace's root package: the examples, cross-crate tests and benchmarks of
//! `quat-anim` and `bevy_quat_anim`, and the scene code the examples share (so the headless
//! runs the tests check are the examples' own). Not published.

pub mod body;
pub mod cli;
pub mod compression;
pub mod crowd;
pub mod data;
pub mod editing;
pub mod gait;
pub mod mocap;
pub mod orbit_camera;
pub mod props;
pub mod screenshot;
pub mod script;
pub mod stage;
pub mod terrain;
pub mod transitions;
pub mod walking;

/// The README's code, compiled as doc-tests (with the examples' rendering features) so the
/// snippets a newcomer pastes stay true.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
