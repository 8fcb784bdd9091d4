//! A 2D blend space: clips on a plane, triangulated.

use super::delaunay::{cross, delaunay, hull_edges, line_segments};
use super::error::{BlendSpaceError, check_len};

/// Clips on a plane (e.g. speed and direction): the points are triangulated once (Delaunay,
/// after scaling each axis to its points' range, so metres per second and degrees weigh
/// alike); a value inside a triangle weighs its corners by their barycentric coordinates, so
/// the weights reproduce the value (Σ wᵢ pᵢ = p), are never negative and sum to 1. A value
/// outside the points' hull takes the nearest point on the hull, weighted along its edge.
/// Points all on one line weigh as a 1D blend space along it.
#[derive(Clone, Debug, PartialEq)]
pub struct BlendSpace2D {
    points: Vec<[f32; 2]>,
    /// The axes' origins and scales: a point p is triangulated at (p − origin) / scale.
    origin: [f64; 2],
    scale: [f64; 2],
    /// The triangles, corners as indices into `points`, counter-clockwise.
    triangles: Vec<[usize; 3]>,
    /// The hull's edges (those of one triangle only), or, for points on one line, the
    /// segments between neighbours along it.
    boundary: Vec<[usize; 2]>,
}

impl BlendSpace2D {
    /// A blend space with a clip at each of `points` (each finite, no two equal).
    ///
    /// # Errors
    /// [`BlendSpaceError::Empty`], [`BlendSpaceError::NotFinite`] or
    /// [`BlendSpaceError::Duplicate`], naming the point.
    pub fn new(points: Vec<[f32; 2]>) -> Result<Self, BlendSpaceError> {
        if points.is_empty() {
            return Err(BlendSpaceError::Empty);
        }
        if let Some(index) = points
            .iter()
            .position(|p| !(p[0].is_finite() && p[1].is_finite()))
        {
            return Err(BlendSpaceError::NotFinite {
                index,
                value: points[index],
            });
        }
        for second in 1..points.len() {
            if let Some(first) = points[..second].iter().position(|p| *p == points[second]) {
                return Err(BlendSpaceError::Duplicate {
                    first,
                    second,
                    value: points[second],
                });
            }
        }
        let axis = |k: usize| {
            let lo = points
                .iter()
                .map(|p| f64::from(p[k]))
                .fold(f64::INFINITY, f64::min);
            let hi = points
                .iter()
                .map(|p| f64::from(p[k]))
                .fold(f64::NEG_INFINITY, f64::max);
            (lo, if hi > lo { hi - lo } else { 1.0 })
        };
        let ((ox, sx), (oy, sy)) = (axis(0), axis(1));
        let mut space = Self {
            points,
            origin: [ox, oy],
            scale: [sx, sy],
            triangles: Vec::new(),
            boundary: Vec::new(),
        };
        let scaled: Vec<[f64; 2]> = space.points.iter().map(|&p| space.scaled(p)).collect();
        space.triangles = delaunay(&scaled);
        space.boundary = if space.triangles.is_empty() {
            line_segments(&scaled)
        } else {
            hull_edges(&space.triangles)
        };
        Ok(space)
    }

    /// The points, in the order given.
    #[must_use]
    pub fn points(&self) -> &[[f32; 2]] {
        &self.points
    }

    /// The triangulation: each triangle's corners, as indices of [`points`](Self::points).
    #[must_use]
    pub fn triangles(&self) -> &[[usize; 3]] {
        &self.triangles
    }

    /// The number of points.
    #[must_use]
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Whether there are no points (never: [`new`](Self::new) refuses that).
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    fn scaled(&self, p: [f32; 2]) -> [f64; 2] {
        [
            (f64::from(p[0]) - self.origin[0]) / self.scale[0],
            (f64::from(p[1]) - self.origin[1]) / self.scale[1],
        ]
    }

    /// Writes each point's weight at `value` into `weights` (one per point, in the order
    /// given): at most three are non-zero, none negative, and they sum to 1. A NaN
    /// coordinate reads as the first point.
    ///
    /// # Errors
    /// [`BlendSpaceError::Length`] when `weights` does not have one entry per point.
    pub fn weights(&self, value: [f32; 2], weights: &mut [f32]) -> Result<(), BlendSpaceError> {
        check_len("weights", self.len(), weights.len())?;
        weights.fill(0.0);
        if self.len() == 1 || value.iter().any(|v| v.is_nan()) {
            weights[0] = 1.0;
            return Ok(());
        }
        let p = self.scaled(value);
        let corner = |i: usize| self.scaled(self.points[i]);
        for &[a, b, c] in &self.triangles {
            let (pa, pb, pc) = (corner(a), corner(b), corner(c));
            let area = cross(pa, pb, pc);
            let (wa, wb, wc) = (
                cross(p, pb, pc) / area,
                cross(pa, p, pc) / area,
                cross(pa, pb, p) / area,
            );
            // Inside, allowing for rounding on a shared edge.
            let eps = -1e-9;
            if wa >= eps && wb >= eps && wc >= eps {
                let (wa, wb, wc) = (wa.max(0.0), wb.max(0.0), wc.max(0.0));
                let sum = wa + wb + wc;
                weights[a] = (wa / sum) as f32;
                weights[b] = (wb / sum) as f32;
                weights[c] = (wc / sum) as f32;
                return Ok(());
            }
        }
        // Outside the hull: the nearest point on its boundary.
        let mut best = (f64::INFINITY, 0, 0, 0.0);
        for &[a, b] in &self.boundary {
            let (pa, pb) = (corner(a), corner(b));
            let d = [pb[0] - pa[0], pb[1] - pa[1]];
            let length2 = d[0] * d[0] + d[1] * d[1];
            let t = (((p[0] - pa[0]) * d[0] + (p[1] - pa[1]) * d[1]) / length2).clamp(0.0, 1.0);
            let q = [pa[0] + t * d[0], pa[1] + t * d[1]];
            let distance2 = (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2);
            if distance2 < best.0 {
                best = (distance2, a, b, t);
            }
        }
        let (_, a, b, t) = best;
        weights[a] += (1.0 - t) as f32;
        weights[b] += t as f32;
        Ok(())
    }
}
