//! The math: quaternions ([`Quat`], [`DQuat`]), vectors and matrices, in `f32` and `f64` from
//! one generic implementation ([`Real`]); rotations, Euler angles, exp and log, and
//! interpolation. Everything here is re-exported at the crate root.

pub(crate) mod euler;
pub(crate) mod exp_log;
pub(crate) mod interpolate;
pub(crate) mod lanes;
pub(crate) mod mat3;
pub(crate) mod quat;
pub(crate) mod real;
pub(crate) mod rotation;
pub(crate) mod vec3;

pub use euler::EulerOrder;
pub use mat3::{DMat3, Mat3, Matrix3};
pub use quat::{DQuat, Quat, Quaternion};
pub use real::Real;
pub use vec3::{DVec3, Vec3, Vector3};
