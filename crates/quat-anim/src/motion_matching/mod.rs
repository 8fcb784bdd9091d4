//! Motion matching (issue 30, in progress): a database of frames' features searched for the
//! frame nearest what the character needs, instead of transitions planned by hand (Clavet,
//! GDC 2016; Holden et al., "Learned Motion Matching", SIGGRAPH 2020).
//!
//! So far: the search ([`FeatureDatabase`]): features normalised per group by their spread
//! and weighted, frames a search must not return, and a search through bounding boxes over
//! runs of frames that returns exactly what brute force returns. Still to come: the
//! features taken from clips (feet, hips, future trajectory from root motion) and the
//! trajectory spring.

mod search;

pub use search::{DatabaseError, FeatureDatabase, FeatureGroup, LARGE_BOX, SMALL_BOX};
