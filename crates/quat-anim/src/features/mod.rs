//! Optional integrations, each behind the crate feature of the same name.

#[cfg(feature = "glam")]
mod glam;
#[cfg(feature = "serde")]
mod serde;
