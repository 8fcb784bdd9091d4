//! `Matrix3<T>`: the 3x3 rotation matrices that quaternions are compared against.

use super::real::Real;
use super::vec3::Vector3;
use core::ops::{Mul, MulAssign};

/// A 3x3 matrix stored row-major: `rows[i][j]` is row i, column j, the way the thesis writes
/// R(h). Vectors are columns and multiply on the right: `v' = M·v`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[repr(C)]
pub struct Matrix3<T> {
    /// The rows, top to bottom.
    pub rows: [[T; 3]; 3],
}

/// A 3x3 matrix of `f32`.
pub type Mat3 = Matrix3<f32>;
/// A 3x3 matrix of `f64`.
pub type DMat3 = Matrix3<f64>;

impl<T: Real> Matrix3<T> {
    /// The identity matrix I.
    pub const IDENTITY: Self = Self::from_rows([
        [T::ONE, T::ZERO, T::ZERO],
        [T::ZERO, T::ONE, T::ZERO],
        [T::ZERO, T::ZERO, T::ONE],
    ]);
    /// The zero matrix.
    pub const ZERO: Self = Self::from_rows([[T::ZERO; 3]; 3]);

    /// Creates a matrix from its rows.
    #[inline]
    #[must_use]
    pub const fn from_rows(rows: [[T; 3]; 3]) -> Self {
        Self { rows }
    }

    /// Creates a matrix from its columns.
    #[inline]
    #[must_use]
    pub fn from_cols(c0: Vector3<T>, c1: Vector3<T>, c2: Vector3<T>) -> Self {
        Self::from_rows([[c0.x, c1.x, c2.x], [c0.y, c1.y, c2.y], [c0.z, c1.z, c2.z]])
    }

    /// Row `i` (0, 1 or 2; panics otherwise) as a vector.
    #[inline]
    #[must_use]
    pub fn row(&self, i: usize) -> Vector3<T> {
        Vector3::from_array(self.rows[i])
    }

    /// Column `j` (0, 1 or 2; panics otherwise) as a vector.
    #[inline]
    #[must_use]
    pub fn col(&self, j: usize) -> Vector3<T> {
        Vector3::new(self.rows[0][j], self.rows[1][j], self.rows[2][j])
    }

    /// The matrix-vector product `M·v` (v as a column).
    #[inline]
    #[must_use]
    pub fn mul_vec3(&self, v: Vector3<T>) -> Vector3<T> {
        Vector3::new(self.row(0).dot(v), self.row(1).dot(v), self.row(2).dot(v))
    }

    /// The transpose Mᵀ, which for a rotation is its inverse.
    #[inline]
    #[must_use]
    pub fn transpose(&self) -> Self {
        let m = &self.rows;
        Self::from_rows([
            [m[0][0], m[1][0], m[2][0]],
            [m[0][1], m[1][1], m[2][1]],
            [m[0][2], m[1][2], m[2][2]],
        ])
    }

    /// The determinant, as the triple product `r₀ · (r₁ × r₂)`; +1 for a rotation.
    #[inline]
    #[must_use]
    pub fn determinant(&self) -> T {
        self.row(0).dot(self.row(1).cross(self.row(2)))
    }

    /// The inverse M⁻¹, whose columns are (r₁ × r₂, r₂ × r₀, r₀ × r₁) / det M for rows rᵢ;
    /// `None` for a singular matrix (a zero determinant) or non-finite entries.
    #[must_use]
    pub fn try_inverse(&self) -> Option<Self> {
        let det = self.determinant();
        if det == T::ZERO || !det.is_finite() {
            return None;
        }
        let inv = T::ONE / det;
        let (r0, r1, r2) = (self.row(0), self.row(1), self.row(2));
        Some(Self::from_cols(
            r1.cross(r2) * inv,
            r2.cross(r0) * inv,
            r0.cross(r1) * inv,
        ))
    }

    /// How far the matrix has drifted from orthogonal: `max |(M·Mᵀ − I)ᵢⱼ|`, 0 for an exact
    /// rotation.
    #[must_use]
    pub fn orthogonality_error(&self) -> T {
        let mut worst = T::ZERO;
        for i in 0..3 {
            for j in 0..3 {
                let expected = if i == j { T::ONE } else { T::ZERO };
                worst = worst.max((self.row(i).dot(self.row(j)) - expected).abs());
            }
        }
        worst
    }

    /// Re-orthonormalises a drifted rotation by Gram–Schmidt on the rows: row 0 keeps its
    /// direction, row 1 loses its row-0 component, row 2 becomes `r₀ × r₁` (so the result is a
    /// right-handed rotation). The thesis's point stands in the cost: three normalisations, two
    /// projections and a cross product, against one normalisation for a quaternion. Rows that
    /// are zero or parallel give non-finite entries.
    #[must_use]
    pub fn orthonormalize(&self) -> Self {
        let r0 = self.row(0).normalize();
        let r1 = self.row(1);
        let r1 = (r1 - r0 * r0.dot(r1)).normalize();
        let r2 = r0.cross(r1);
        Self::from_rows([r0.to_array(), r1.to_array(), r2.to_array()])
    }

    /// The largest absolute entry difference `max |aᵢⱼ − bᵢⱼ|`.
    #[must_use]
    pub fn max_abs_diff(&self, rhs: &Self) -> T {
        let mut worst = T::ZERO;
        for i in 0..3 {
            worst = worst.max(self.row(i).max_abs_diff(rhs.row(i)));
        }
        worst
    }

    /// Whether every entry is finite.
    #[inline]
    #[must_use]
    pub fn is_finite(&self) -> bool {
        (0..3).all(|i| self.row(i).is_finite())
    }
}

impl<T: Real> Mul for Matrix3<T> {
    type Output = Self;
    /// The matrix product `(AB)ᵢⱼ = Σₖ Aᵢₖ Bₖⱼ`: 27 multiplications, against 16 for a
    /// quaternion product.
    #[inline]
    fn mul(self, rhs: Self) -> Self {
        let c = [rhs.col(0), rhs.col(1), rhs.col(2)];
        let row = |i: usize| {
            let r = self.row(i);
            [r.dot(c[0]), r.dot(c[1]), r.dot(c[2])]
        };
        Self::from_rows([row(0), row(1), row(2)])
    }
}

impl<T: Real> MulAssign for Matrix3<T> {
    #[inline]
    fn mul_assign(&mut self, rhs: Self) {
        *self = *self * rhs;
    }
}

impl<T: Real> Mul<Vector3<T>> for Matrix3<T> {
    type Output = Vector3<T>;
    #[inline]
    fn mul(self, v: Vector3<T>) -> Vector3<T> {
        self.mul_vec3(v)
    }
}

#[cfg(test)]
mod tests {
    use super::super::mat3::Mat3;

    #[test]
    fn product_and_determinant_by_hand() {
        let a = Mat3::from_rows([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0], [7.0, 8.0, 10.0]]);
        let b = Mat3::from_rows([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]);
        assert_eq!(
            (a * b).rows,
            [[-2.0, 1.0, 3.0], [-5.0, 4.0, 6.0], [-8.0, 7.0, 10.0]]
        );
        assert_eq!(a.determinant(), -3.0);
        assert_eq!(b.determinant(), 1.0);
        assert_eq!(a.transpose().rows[0], [1.0, 4.0, 7.0]);
        assert_eq!(
            b.mul_vec3(super::super::vec3::Vec3::X),
            super::super::vec3::Vec3::new(0.0, -1.0, 0.0)
        );
    }

    #[test]
    fn the_inverse_by_hand_and_a_singular_matrix_has_none() {
        // The adjugate of a divided by det a = −3, worked by cofactors.
        let a = Mat3::from_rows([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0], [7.0, 8.0, 10.0]]);
        let expected = Mat3::from_rows([
            [-2.0 / 3.0, -4.0 / 3.0, 1.0],
            [-2.0 / 3.0, 11.0 / 3.0, -2.0],
            [1.0, -2.0, 1.0],
        ]);
        let inverse = a.try_inverse().unwrap();
        assert!(inverse.max_abs_diff(&expected) < 1e-5, "{inverse:?}");
        assert!((a * inverse).max_abs_diff(&Mat3::IDENTITY) < 1e-5);
        let singular = Mat3::from_rows([[1.0, 2.0, 3.0], [2.0, 4.0, 6.0], [0.0, 0.0, 1.0]]);
        assert!(singular.try_inverse().is_none());
    }

    #[test]
    fn orthonormalize_repairs_a_skewed_matrix() {
        let m = Mat3::from_rows([[1.01, 0.02, 0.0], [0.01, 0.98, 0.03], [0.0, -0.02, 1.02]]);
        assert!(m.orthogonality_error() > 1e-2);
        let r = m.orthonormalize();
        assert!(r.orthogonality_error() < 1e-6);
        assert!((r.determinant() - 1.0).abs() < 1e-6);
        assert!(r.max_abs_diff(&m) < 0.05);
    }
}
