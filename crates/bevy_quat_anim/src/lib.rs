//! A Bevy plugin that animates hierarchical skeletons from quaternion keyframes.
//!
//! The math and the keyframe tracks live in [`quat_anim`], re-exported here; the plugin's
//! components and systems are built on it.
#![warn(missing_docs)]

pub use quat_anim;

/// The workspace README's code, compiled and run as doc-tests so the snippets stay true.
#[cfg(doctest)]
#[doc = include_str!("../../../README.md")]
struct ReadmeDoctests;
