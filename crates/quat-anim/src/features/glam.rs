//! `From` conversions between this crate's types and glam's (feature `glam`).
//!
//! glam stores a quaternion `x, y, z, w` and a `Mat3` by columns; these conversions reorder,
//! so a rotation means the same on both sides.

use crate::math::{DMat3, DQuat, DVec3, Mat3, Quat, Vec3};

macro_rules! impl_glam {
    ($quat:ty, $vec3:ty, $mat3:ty, $gquat:ty, $gvec3:ty, $gmat3:ty) => {
        impl From<$gquat> for $quat {
            #[inline]
            fn from(q: $gquat) -> Self {
                Self::new(q.w, q.x, q.y, q.z)
            }
        }
        impl From<$quat> for $gquat {
            #[inline]
            fn from(q: $quat) -> Self {
                <$gquat>::from_xyzw(q.x, q.y, q.z, q.w)
            }
        }
        impl From<$gvec3> for $vec3 {
            #[inline]
            fn from(v: $gvec3) -> Self {
                Self::new(v.x, v.y, v.z)
            }
        }
        impl From<$vec3> for $gvec3 {
            #[inline]
            fn from(v: $vec3) -> Self {
                <$gvec3>::new(v.x, v.y, v.z)
            }
        }
        impl From<$gmat3> for $mat3 {
            #[inline]
            fn from(m: $gmat3) -> Self {
                Self::from_rows(m.transpose().to_cols_array_2d())
            }
        }
        impl From<$mat3> for $gmat3 {
            #[inline]
            fn from(m: $mat3) -> Self {
                <$gmat3>::from_cols_array_2d(&m.rows).transpose()
            }
        }
    };
}

impl_glam!(Quat, Vec3, Mat3, glam::Quat, glam::Vec3, glam::Mat3);
impl_glam!(DQuat, DVec3, DMat3, glam::DQuat, glam::DVec3, glam::DMat3);

impl From<glam::Vec3A> for Vec3 {
    #[inline]
    fn from(v: glam::Vec3A) -> Self {
        Self::new(v.x, v.y, v.z)
    }
}

#[cfg(test)]
mod tests {
    use crate::math::{Mat3, Quat, Vec3};

    #[test]
    fn conversions_keep_the_meaning() {
        let q = Quat::from_axis_angle(Vec3::new(1.0, 2.0, 3.0), 0.7);
        let g: glam::Quat = q.into();
        assert_eq!((g.w, g.x, g.y, g.z), (q.w, q.x, q.y, q.z));
        let v = Vec3::new(0.3, -1.0, 2.0);
        let rotated: Vec3 = (g * glam::Vec3::from(v)).into();
        assert!(rotated.max_abs_diff(q.rotate_vector(v)) < 1e-6);
        let m = q.to_rotation_matrix();
        let gm: glam::Mat3 = m.into();
        assert!(Mat3::from(glam::Mat3::from_quat(g)).max_abs_diff(&m) < 1e-6);
        assert_eq!(gm.col(0).x, m.rows[0][0]);
        assert_eq!(gm.col(0).y, m.rows[1][0]);
        assert_eq!(Quat::from(g), q);
    }

    #[test]
    fn tracks_take_glam_keys_as_they_are() {
        use crate::track::{Interpolation, RotationTrack, Vec3Interpolation, Vec3Track};
        let quarter = glam::Quat::from_rotation_z(core::f32::consts::FRAC_PI_2);
        let track = RotationTrack::new(
            vec![0.0, 1.0],
            [glam::Quat::IDENTITY, quarter],
            Interpolation::Slerp,
        )
        .unwrap();
        assert!(track.sample(1.0).angle_between(quarter.into()) < 1e-6);
        let moved = Vec3Track::new(
            vec![0.0, 1.0],
            vec![glam::Vec3::ZERO, glam::Vec3::X],
            Vec3Interpolation::Linear,
        )
        .unwrap();
        assert_eq!(moved.sample(0.5), Vec3::new(0.5, 0.0, 0.0));
    }
}
