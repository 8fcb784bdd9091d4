//! Unit quaternions as rotations: axis-angle, rotating vectors, rotation matrices.

use super::mat3::Matrix3;
use super::quat::Quaternion;
use super::real::Real;
use super::vec3::Vector3;

impl<T: Real> Quaternion<T> {
    /// The rotation by `angle` radians about `axis`, right-handed:
    /// θ about the unit axis v̂ is h = (cos θ/2, v̂ sin θ/2).
    ///
    /// The axis is normalised first, so it need not be unit; a zero (or non-finite) axis gives
    /// [`IDENTITY`](Self::IDENTITY).
    #[inline]
    #[must_use]
    pub fn from_axis_angle(axis: Vector3<T>, angle: T) -> Self {
        match axis.try_normalize() {
            Some(axis) => {
                let (s, c) = (angle * T::HALF).sin_cos();
                Self::from_scalar_vector(c, axis * s)
            }
            None => Self::IDENTITY,
        }
    }

    /// The unit axis and the angle, in [0, π], of the rotation of this unit quaternion: the
    /// inverse of [`from_axis_angle`](Self::from_axis_angle) with θ = 2·atan2(|v|, w) after
    /// choosing the sign with w ≥ 0. The identity (or any h with v = 0) gives the x axis and 0.
    #[inline]
    #[must_use]
    pub fn to_axis_angle(self) -> (Vector3<T>, T) {
        let h = if self.w < T::ZERO { -self } else { self };
        let v = h.vector();
        let s = v.length();
        if s > T::ZERO {
            (v * (T::ONE / s), T::TWO * s.atan2(h.w))
        } else {
            (Vector3::X, T::ZERO)
        }
    }

    /// The rotation by |v| radians about v/|v|: the scaled-axis (rotation vector) form. The
    /// zero vector gives [`IDENTITY`](Self::IDENTITY); small vectors stay accurate (no 0/0).
    #[inline]
    #[must_use]
    pub fn from_scaled_axis(v: Vector3<T>) -> Self {
        Self::exp(Self::from_scalar_vector(T::ZERO, v * T::HALF))
    }

    /// The rotation vector axis·angle of this unit quaternion, angle in [0, π].
    #[inline]
    #[must_use]
    pub fn to_scaled_axis(self) -> Vector3<T> {
        let (axis, angle) = self.to_axis_angle();
        axis * angle
    }

    /// Rotates `v` by this unit quaternion: v' = h v h̄, evaluated in the fast form
    /// t = 2 (u × v), v' = v + w t + u × t (u the vector part), 15 multiplications instead of
    /// the 32 of two Hamilton products.
    #[inline]
    #[must_use]
    pub fn rotate_vector(self, v: Vector3<T>) -> Vector3<T> {
        let u = self.vector();
        let t = u.cross(v) * T::TWO;
        v + t * self.w + u.cross(t)
    }

    /// The rotation matrix R(h) of a unit quaternion h = (w, x, y, z), as the thesis writes it:
    ///
    /// ```text
    ///        ⎡ 1 − 2(y² + z²)   2(xy − wz)       2(xz + wy)     ⎤
    /// R(h) = ⎢ 2(xy + wz)       1 − 2(x² + z²)   2(yz − wx)     ⎥
    ///        ⎣ 2(xz − wy)       2(yz + wx)       1 − 2(x² + y²) ⎦
    /// ```
    ///
    /// so that R(h)·v = h v h̄. A non-unit h gives a matrix that is not orthogonal.
    #[inline]
    #[must_use]
    pub fn to_rotation_matrix(self) -> Matrix3<T> {
        let Self { w, x, y, z } = self;
        let (x2, y2, z2) = (x + x, y + y, z + z);
        let (xx, yy, zz) = (x * x2, y * y2, z * z2);
        let (xy, xz, yz) = (x * y2, x * z2, y * z2);
        let (wx, wy, wz) = (w * x2, w * y2, w * z2);
        let one = T::ONE;
        Matrix3::from_rows([
            [one - (yy + zz), xy - wz, xz + wy],
            [xy + wz, one - (xx + zz), yz - wx],
            [xz - wy, yz + wx, one - (xx + yy)],
        ])
    }

    /// R(h) as a column-major 4x4 matrix, the layout OpenGL's `glLoadMatrix`/`glMultMatrix`
    /// and wgpu uniform buffers expect: element (row i, column j) is at index `4j + i`, with
    /// zero translation and a last row of (0, 0, 0, 1).
    #[inline]
    #[must_use]
    pub fn to_gl_matrix(self) -> [T; 16] {
        let m = self.to_rotation_matrix().rows;
        let (o, l) = (T::ZERO, T::ONE);
        [
            m[0][0], m[1][0], m[2][0], o, //
            m[0][1], m[1][1], m[2][1], o, //
            m[0][2], m[1][2], m[2][2], o, //
            o, o, o, l,
        ]
    }

    /// The unit quaternion of a rotation matrix, by Shepperd's method: it branches on the
    /// largest of trace, m₀₀, m₁₁, m₂₂, so that the component computed from the diagonal is
    /// the largest (|·| ≥ ½) and nothing divides by a small number. For that branch it forms
    /// u = 4c·q, c being the large component (e.g. u = (1 + tr, m₂₁ − m₁₂, m₀₂ − m₂₀, m₁₀ − m₀₁)
    /// = 4w·q when the trace is largest), and returns u/|u| with the sign that makes w ≥ 0:
    /// one square root and one division, and a unit result even for a drifted matrix.
    ///
    /// For a matrix that is not a rotation (drifted, scaled) it returns that normalised
    /// estimate; the zero matrix gives [`IDENTITY`](Self::IDENTITY); non-finite entries give
    /// non-finite output.
    #[inline]
    #[must_use]
    pub fn from_rotation_matrix(m: &Matrix3<T>) -> Self {
        let r = &m.rows;
        let (m00, m11, m22) = (r[0][0], r[1][1], r[2][2]);
        let trace = m00 + m11 + m22;
        let one = T::ONE;
        // The largest of the four by a tournament: two comparisons that compile to selects,
        // then a two-level branch, rather than a chain of up to six comparisons.
        let (w_wins, w_or_x_max) = if m00 > trace {
            (false, m00)
        } else {
            (true, trace)
        };
        let (y_wins, y_or_z_max) = if m22 > m11 { (false, m22) } else { (true, m11) };
        let u = if y_or_z_max > w_or_x_max {
            if y_wins {
                Self::new(
                    r[0][2] - r[2][0],
                    r[0][1] + r[1][0],
                    one - m00 + m11 - m22,
                    r[1][2] + r[2][1],
                )
            } else {
                Self::new(
                    r[1][0] - r[0][1],
                    r[0][2] + r[2][0],
                    r[1][2] + r[2][1],
                    one - m00 - m11 + m22,
                )
            }
        } else if w_wins {
            Self::new(
                one + trace,
                r[2][1] - r[1][2],
                r[0][2] - r[2][0],
                r[1][0] - r[0][1],
            )
        } else {
            Self::new(
                r[2][1] - r[1][2],
                one + m00 - m11 - m22,
                r[0][1] + r[1][0],
                r[0][2] + r[2][0],
            )
        };
        let scale = one / u.norm();
        u * if u.w < T::ZERO { -scale } else { scale }
    }

    /// The shortest rotation taking direction `from` to direction `to` (neither need be unit).
    ///
    /// Computed as normalise(|f̂ + t̂|²/2, f̂ × t̂), which equals normalise(1 + f̂·t̂, f̂ × t̂) but
    /// keeps its precision near 180°, where 1 + f̂·t̂ cancels (measured: `from` lands within
    /// 10⁻⁵ of `to` in f32 for directions 10⁻⁷ rad from opposite). At exactly 180° the axis is any
    /// perpendicular to `from`; at 0° the result is the identity; a zero vector gives the
    /// identity.
    #[must_use]
    pub fn from_rotation_arc(from: Vector3<T>, to: Vector3<T>) -> Self {
        let (Some(f), Some(t)) = (from.try_normalize(), to.try_normalize()) else {
            return Self::IDENTITY;
        };
        let half_sum_squared = (f + t).length_squared() * T::HALF;
        // Near 180° the cross product is tiny and its rounding error is not perpendicular to
        // `from`; removing the parallel part keeps the half turn a half turn about a true
        // perpendicular.
        let axis = f.cross(t);
        let axis = axis - f * f.dot(axis);
        // Within a few ulps of opposite the cross product is all rounding: any perpendicular
        // is then as right as the data can say, and the half turn about it lands within
        // those ulps of `to`.
        let noise = T::EPSILON * T::from_f64(8.0);
        if half_sum_squared < T::ONE && axis.length_squared() <= noise * noise {
            return Self::from_scalar_vector(T::ZERO, f.any_orthonormal());
        }
        Self::from_scalar_vector(half_sum_squared, axis).normalize()
    }

    /// The angle in [0, π] of the rotation that takes `self` to `rhs` (both unit), i.e. of
    /// self⁻¹·rhs. Computed as 4·atan2(|p − q|, |p + q|) after folding the sign, which stays
    /// accurate for nearly equal rotations where 2·acos(|p·q|) loses half its digits.
    #[inline]
    #[must_use]
    pub fn angle_between(self, rhs: Self) -> T {
        let q = if self.dot(rhs) < T::ZERO { -rhs } else { rhs };
        T::TWO * T::TWO * (self - q).norm().atan2((self + q).norm())
    }

    /// Whether |h| is within `eps` of 1, i.e. whether h is a rotation to that tolerance.
    #[inline]
    #[must_use]
    pub fn is_unit(self, eps: T) -> bool {
        (self.norm() - T::ONE).abs() <= eps
    }
}

#[cfg(test)]
mod tests {
    use super::super::mat3::Mat3;
    use super::super::quat::Quat;
    use super::super::vec3::Vec3;
    use core::f32::consts::{FRAC_PI_2, PI};

    #[test]
    fn ninety_degrees_about_z_takes_x_to_y() {
        let q = Quat::from_axis_angle(Vec3::Z, FRAC_PI_2);
        let h = core::f32::consts::FRAC_1_SQRT_2;
        assert!(q.max_abs_diff(Quat::new(h, 0.0, 0.0, h)) < 1e-7);
        assert!(q.rotate_vector(Vec3::X).max_abs_diff(Vec3::Y) < 1e-6);
        assert!(q.rotate_vector(Vec3::Y).max_abs_diff(-Vec3::X) < 1e-6);
        assert!(q.rotate_vector(Vec3::Z).max_abs_diff(Vec3::Z) < 1e-6);
        let m = q.to_rotation_matrix();
        let expected = Mat3::from_rows([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]);
        assert!(m.max_abs_diff(&expected) < 1e-6);
    }

    #[test]
    fn thesis_matrix_entries_for_a_known_quaternion() {
        // h = (1/2)(1 + i + j + k): 120° about (1, 1, 1)/√3, which permutes the axes
        // x → y → z → x. Every entry of R(h) by hand: 1 − 2(¼ + ¼) = 0 on the diagonal,
        // 2(¼ − ¼) = 0 and 2(¼ + ¼) = 1 off it.
        let h = Quat::new(0.5, 0.5, 0.5, 0.5);
        let m = h.to_rotation_matrix();
        assert_eq!(m.rows, [[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
        assert_eq!(h.rotate_vector(Vec3::X), Vec3::Y);
        let (axis, angle) = h.to_axis_angle();
        assert!(axis.max_abs_diff(Vec3::ONE.normalize()) < 1e-6);
        assert!((angle - 2.0 * PI / 3.0).abs() < 1e-6);
        let gl = h.to_gl_matrix();
        assert_eq!(&gl[0..4], &[0.0, 1.0, 0.0, 0.0]); // column 0
        assert_eq!(gl[15], 1.0);
    }

    #[test]
    fn edge_cases_are_total() {
        assert_eq!(Quat::from_axis_angle(Vec3::ZERO, 1.0), Quat::IDENTITY);
        assert_eq!(Quat::IDENTITY.to_axis_angle(), (Vec3::X, 0.0));
        assert_eq!(Quat::from_scaled_axis(Vec3::ZERO), Quat::IDENTITY);
        assert_eq!(Quat::from_rotation_matrix(&Mat3::ZERO), Quat::IDENTITY);
        assert!(!Quat::from_rotation_matrix(&Mat3::from_rows([[f32::NAN; 3]; 3])).is_finite());
        assert_eq!(Quat::from_rotation_arc(Vec3::ZERO, Vec3::X), Quat::IDENTITY);
        let half_turn = Quat::from_rotation_arc(Vec3::X, -Vec3::X);
        assert!(half_turn.rotate_vector(Vec3::X).max_abs_diff(-Vec3::X) < 1e-6);
        assert!(half_turn.is_unit(1e-6));
        assert_eq!(
            Quat::from_rotation_arc(Vec3::Y, Vec3::Y * 3.0),
            Quat::IDENTITY
        );
        // A full turn is the rotation −1, whose axis-angle is the identity's.
        let full = Quat::from_axis_angle(Vec3::Y, 2.0 * PI);
        assert!(full.to_axis_angle().1.abs() < 1e-6);
    }
}
