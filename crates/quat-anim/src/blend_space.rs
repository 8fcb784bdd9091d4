//! Blend spaces: clips placed at parameter values, and for any value of the parameters, the
//! weight of each clip; and phase sync, so clips of different lengths blended together keep
//! their feet in step.
//!
//! A 1D blend space ([`BlendSpace1D`]) puts clips on a line (idle at 0 m/s, walk at 1.0,
//! run at 2.8) and weighs the two neighbours of a value linearly. A 2D blend space
//! ([`BlendSpace2D`], e.g. speed and direction for strafing) triangulates its points
//! (Delaunay, on axes scaled to their ranges) and weighs the three corners of the triangle
//! holding a value by their barycentric coordinates; a value outside the points' hull takes
//! the nearest point of the hull. Both fill a caller's slice: no allocation per call.
//!
//! Phase sync ([`SyncCycle`]) maps each clip's time to a phase in [0, 1) shared by the
//! clips: by sync markers (marker k of n at phase k/n, linearly between them), or where a
//! clip has none, by normalised time. The blend advances the one phase at the weighted mean
//! of the clips' phase rates ([`blended_phase_rate`]).

use thiserror::Error;

/// What is wrong with a blend space's points.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum BlendSpaceError {
    /// A blend space needs at least one point.
    #[error("a blend space needs at least one point")]
    Empty,
    /// A point's coordinate is NaN or infinite.
    #[error("point {index} is not finite: {value:?}")]
    NotFinite {
        /// The point's index, in the order given.
        index: usize,
        /// Its coordinates.
        value: [f32; 2],
    },
    /// Two points sit at the same place, so their weights would be undefined.
    #[error("points {first} and {second} are at the same place {value:?}")]
    Duplicate {
        /// The earlier point.
        first: usize,
        /// The later one.
        second: usize,
        /// Where both are.
        value: [f32; 2],
    },
    /// A slice of weights (or of results) whose length is not the number of points.
    #[error("{what}: expected {expected} entries, got {got}")]
    Length {
        /// Which slice.
        what: &'static str,
        /// The number of points.
        expected: usize,
        /// The slice's length.
        got: usize,
    },
}

/// Clips on a line: for a value x, the two points around it share the weight linearly,
/// (b − x)/(b − a) and (x − a)/(b − a); below the first point or above the last, that point
/// has it all. Points keep the order they were given in (the order of the clips).
#[derive(Clone, Debug, PartialEq)]
pub struct BlendSpace1D {
    positions: Vec<f32>,
    /// Indices of `positions` in increasing order.
    order: Vec<usize>,
}

impl BlendSpace1D {
    /// A blend space with a clip at each of `positions` (any order, each finite, no two
    /// equal).
    ///
    /// # Errors
    /// [`BlendSpaceError::Empty`], [`BlendSpaceError::NotFinite`] or
    /// [`BlendSpaceError::Duplicate`], naming the point.
    pub fn new(positions: Vec<f32>) -> Result<Self, BlendSpaceError> {
        if positions.is_empty() {
            return Err(BlendSpaceError::Empty);
        }
        if let Some(index) = positions.iter().position(|p| !p.is_finite()) {
            return Err(BlendSpaceError::NotFinite {
                index,
                value: [positions[index], 0.0],
            });
        }
        let mut order: Vec<usize> = (0..positions.len()).collect();
        order.sort_by(|&a, &b| positions[a].total_cmp(&positions[b]));
        for pair in order.windows(2) {
            if positions[pair[0]] == positions[pair[1]] {
                let (first, second) = (pair[0].min(pair[1]), pair[0].max(pair[1]));
                return Err(BlendSpaceError::Duplicate {
                    first,
                    second,
                    value: [positions[first], 0.0],
                });
            }
        }
        Ok(Self { positions, order })
    }

    /// The points, in the order given.
    #[must_use]
    pub fn positions(&self) -> &[f32] {
        &self.positions
    }

    /// The number of points.
    #[must_use]
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    /// Whether there are no points (never: [`new`](Self::new) refuses that).
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    /// Writes each point's weight at `x` into `weights` (one per point, in the order given):
    /// at most two are non-zero, and they sum to 1. A NaN `x` reads as the first point in
    /// increasing order.
    ///
    /// # Errors
    /// [`BlendSpaceError::Length`] when `weights` does not have one entry per point.
    pub fn weights(&self, x: f32, weights: &mut [f32]) -> Result<(), BlendSpaceError> {
        check_len("weights", self.len(), weights.len())?;
        weights.fill(0.0);
        let at = |i: usize| self.positions[self.order[i]];
        let last = self.order.len() - 1;
        if x.is_nan() || x <= at(0) {
            weights[self.order[0]] = 1.0;
            return Ok(());
        }
        if x >= at(last) {
            weights[self.order[last]] = 1.0;
            return Ok(());
        }
        // The segment [a, b) holding x: the first point above x, and the one before it.
        let upper = self.order.partition_point(|&i| self.positions[i] <= x);
        let (a, b) = (at(upper - 1), at(upper));
        let t = (x - a) / (b - a);
        weights[self.order[upper - 1]] = 1.0 - t;
        weights[self.order[upper]] = t;
        Ok(())
    }
}

fn check_len(what: &'static str, expected: usize, got: usize) -> Result<(), BlendSpaceError> {
    if expected == got {
        Ok(())
    } else {
        Err(BlendSpaceError::Length {
            what,
            expected,
            got,
        })
    }
}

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

/// Twice the signed area of the triangle (a, b, c): positive when counter-clockwise.
fn cross(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
}

/// Whether `p` lies strictly inside the circle through the counter-clockwise triangle
/// (a, b, c).
fn in_circumcircle(a: [f64; 2], b: [f64; 2], c: [f64; 2], p: [f64; 2]) -> bool {
    let (ax, ay) = (a[0] - p[0], a[1] - p[1]);
    let (bx, by) = (b[0] - p[0], b[1] - p[1]);
    let (cx, cy) = (c[0] - p[0], c[1] - p[1]);
    let det = (ax * ax + ay * ay) * (bx * cy - cx * by) - (bx * bx + by * by) * (ax * cy - cx * ay)
        + (cx * cx + cy * cy) * (ax * by - bx * ay);
    det > 1e-12
}

/// Bowyer–Watson: the Delaunay triangles of `points` (counter-clockwise, indices into
/// `points`); none when the points are all on one line. Blend spaces have a handful of
/// points, made once, so the simple O(n²) form is the right one.
fn delaunay(points: &[[f64; 2]]) -> Vec<[usize; 3]> {
    let n = points.len();
    if n < 3 {
        return Vec::new();
    }
    // A triangle far around every point (the points are scaled into [0, 1]²).
    let mut all: Vec<[f64; 2]> = points.to_vec();
    all.extend([[-100.0, -100.0], [100.0, -100.0], [0.0, 100.0]]);
    let mut triangles: Vec<[usize; 3]> = vec![[n, n + 1, n + 2]];
    for (i, &p) in points.iter().enumerate() {
        let (bad, good): (Vec<[usize; 3]>, Vec<[usize; 3]>) = triangles
            .into_iter()
            .partition(|t| in_circumcircle(all[t[0]], all[t[1]], all[t[2]], p));
        triangles = good;
        // The hole's edges: those of exactly one bad triangle.
        let mut edges: Vec<[usize; 2]> = Vec::new();
        for t in &bad {
            for e in [[t[0], t[1]], [t[1], t[2]], [t[2], t[0]]] {
                let shared = bad
                    .iter()
                    .filter(|u| u.contains(&e[0]) && u.contains(&e[1]))
                    .count();
                if shared == 1 {
                    edges.push(e);
                }
            }
        }
        for [a, b] in edges {
            // Each hole edge is counter-clockwise in its old triangle, so (a, b, i) is too.
            if cross(all[a], all[b], p) > 1e-12 {
                triangles.push([a, b, i]);
            }
        }
    }
    triangles.retain(|t| t.iter().all(|&v| v < n));
    fill_pockets(points, &mut triangles);
    triangles
}

/// Fills the pockets the super-triangle leaves: a Delaunay triangle through three nearly
/// collinear hull points has a circle wide enough to hold a super-triangle corner, so it
/// is never made. Each reflex corner of the triangulation's boundary (a right turn on its
/// counter-clockwise walk) is an ear between the hull and the triangles: filled, preferring
/// ears whose circle holds no other point (the Delaunay ones), until the boundary is convex.
fn fill_pockets(points: &[[f64; 2]], triangles: &mut Vec<[usize; 3]>) {
    loop {
        // The boundary, counter-clockwise: each edge of one triangle, in its direction.
        let edges = hull_edges(triangles);
        let next = |from: usize| edges.iter().find(|e| e[0] == from).map(|e| e[1]);
        let mut ears: Vec<[usize; 3]> = Vec::new();
        for &[a, b] in &edges {
            if let Some(c) = next(b)
                && c != a
                && cross(points[a], points[b], points[c]) < -1e-12
            {
                ears.push([a, c, b]);
            }
        }
        let delaunay_ear = ears.iter().copied().find(|&[a, c, b]| {
            (0..points.len())
                .filter(|i| ![a, b, c].contains(i))
                .all(|i| !in_circumcircle(points[a], points[c], points[b], points[i]))
        });
        match delaunay_ear.or_else(|| ears.first().copied()) {
            Some(ear) => triangles.push(ear),
            None => return,
        }
    }
}

/// The edges of exactly one triangle: the hull.
fn hull_edges(triangles: &[[usize; 3]]) -> Vec<[usize; 2]> {
    let mut edges = Vec::new();
    for t in triangles {
        for [a, b] in [[t[0], t[1]], [t[1], t[2]], [t[2], t[0]]] {
            let shared = triangles
                .iter()
                .filter(|u| u.contains(&a) && u.contains(&b))
                .count();
            if shared == 1 {
                edges.push([a, b]);
            }
        }
    }
    edges
}

/// Points on one line: the segments between neighbours along it.
fn line_segments(points: &[[f64; 2]]) -> Vec<[usize; 2]> {
    // The line's direction: from the first point to the one farthest from it.
    let far = (0..points.len())
        .max_by(|&a, &b| {
            let d = |i: usize| {
                (points[i][0] - points[0][0]).powi(2) + (points[i][1] - points[0][1]).powi(2)
            };
            d(a).total_cmp(&d(b))
        })
        .unwrap_or(0);
    let dir = [points[far][0] - points[0][0], points[far][1] - points[0][1]];
    let along =
        |i: usize| (points[i][0] - points[0][0]) * dir[0] + (points[i][1] - points[0][1]) * dir[1];
    let mut order: Vec<usize> = (0..points.len()).collect();
    order.sort_by(|&a, &b| along(a).total_cmp(&along(b)));
    order.windows(2).map(|w| [w[0], w[1]]).collect()
}

/// What is wrong with a clip's sync markers.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum SyncError {
    /// The clip's duration is zero, negative or not finite.
    #[error("a synced clip needs a positive duration, got {0}")]
    Duration(f32),
    /// A marker's time is outside [0, duration] or not finite.
    #[error("sync marker {index} at {time} is outside the clip's [0, {duration}]")]
    MarkerTime {
        /// The marker, in the group's order.
        index: usize,
        /// Its time.
        time: f32,
        /// The clip's duration.
        duration: f32,
    },
    /// The markers do not come round the loop in the group's order (each after the one
    /// before, once round the cycle).
    #[error("sync marker {index} at {time} does not follow the one before round the loop")]
    Order {
        /// The marker out of order, in the group's order.
        index: usize,
        /// Its time.
        time: f32,
    },
}

/// How a looping clip's time maps to the phase it shares with the clips it is synced with.
///
/// With sync markers (the times of the group's markers, e.g. `left_down` and `right_down`,
/// in the group's order), marker k of n is phase k/n, and between two markers the phase
/// runs linearly: a walk of 1.0 s and a run of 0.7 s reach `right_down` together whatever
/// their timings. Without (normalised time), phase = time / duration.
#[derive(Clone, Debug, PartialEq)]
pub struct SyncCycle {
    duration: f32,
    /// The markers' times in the group's order, unwrapped: each above the one before, all
    /// within one duration of the first.
    marks: Vec<f32>,
}

impl SyncCycle {
    /// A clip of `duration` synced by normalised time.
    ///
    /// # Errors
    /// [`SyncError::Duration`] for a duration that is not positive and finite.
    pub fn normalized(duration: f32) -> Result<Self, SyncError> {
        Self::with_markers(duration, &[])
    }

    /// A clip of `duration` synced by markers at `times` (in the group's order, the first
    /// anywhere in the clip); no markers is normalised time.
    ///
    /// # Errors
    /// [`SyncError::Duration`]; [`SyncError::MarkerTime`] for a time outside the clip;
    /// [`SyncError::Order`] where the markers do not follow each other round the loop.
    pub fn with_markers(duration: f32, times: &[f32]) -> Result<Self, SyncError> {
        if !(duration.is_finite() && duration > 0.0) {
            return Err(SyncError::Duration(duration));
        }
        let mut marks = Vec::with_capacity(times.len());
        for (index, &time) in times.iter().enumerate() {
            if !(time.is_finite() && (0.0..=duration).contains(&time)) {
                return Err(SyncError::MarkerTime {
                    index,
                    time,
                    duration,
                });
            }
            let mut t = time;
            if let Some(&previous) = marks.last() {
                while t <= previous {
                    t += duration;
                }
                if t >= marks[0] + duration {
                    return Err(SyncError::Order { index, time });
                }
            }
            marks.push(t);
        }
        Ok(Self { duration, marks })
    }

    /// The clip's duration.
    #[must_use]
    pub fn duration(&self) -> f32 {
        self.duration
    }

    /// Whether the cycle is synced by markers (else by normalised time).
    #[must_use]
    pub fn has_markers(&self) -> bool {
        !self.marks.is_empty()
    }

    /// The segment holding clip time `t` (wrapped into the loop): its index k (from marker k
    /// to marker k + 1), how far into it `t` is, and its length. Measured from the first
    /// marker, so rounding never puts `t` a whole loop away from its segment.
    fn segment_at_time(&self, t: f32) -> (usize, f32, f32) {
        let first = self.marks[0];
        let since = (t - first).rem_euclid(self.duration);
        let k = self.marks.partition_point(|&m| m - first <= since).max(1) - 1;
        let begin = self.marks[k] - first;
        (k, (since - begin).max(0.0), self.segment_length(k))
    }

    /// Segment k's length: from marker k to marker k + 1, the last one round the loop to the
    /// first.
    fn segment_length(&self, k: usize) -> f32 {
        let end = match self.marks.get(k + 1) {
            Some(&next) => next,
            None => self.marks[0] + self.duration,
        };
        end - self.marks[k]
    }

    /// The segment holding `phase` (any phase: wrapped into [0, 1)), and how far into it, as
    /// a fraction of it.
    fn segment_at_phase(&self, phase: f32) -> (usize, f32) {
        let n = self.marks.len();
        let scaled = wrap_unit(phase) * n as f32;
        let k = (scaled.floor() as usize).min(n - 1);
        (k, scaled - k as f32)
    }

    /// The phase in [0, 1) of clip time `t` (any time: wrapped into the loop).
    #[must_use]
    pub fn phase(&self, t: f32) -> f32 {
        if self.marks.is_empty() {
            return wrap_unit(t / self.duration);
        }
        let n = self.marks.len() as f32;
        let (k, into, length) = self.segment_at_time(t);
        wrap_unit((k as f32 + (into / length).min(1.0)) / n)
    }

    /// The clip time in [0, duration) at `phase` (any phase: wrapped into [0, 1)): the
    /// inverse of [`phase`](Self::phase).
    #[must_use]
    pub fn time(&self, phase: f32) -> f32 {
        if self.marks.is_empty() {
            return wrap_unit(phase) * self.duration;
        }
        let (k, into) = self.segment_at_phase(phase);
        (self.marks[k] + into * self.segment_length(k)).rem_euclid(self.duration)
    }

    /// How fast the phase runs per second of clip time at `phase`: 1/duration for
    /// normalised time, 1/(n · the segment's length) by markers.
    #[must_use]
    pub fn phase_rate(&self, phase: f32) -> f32 {
        if self.marks.is_empty() {
            return 1.0 / self.duration;
        }
        let (k, _) = self.segment_at_phase(phase);
        1.0 / (self.marks.len() as f32 * self.segment_length(k))
    }
}

/// `x` wrapped into [0, 1).
fn wrap_unit(x: f32) -> f32 {
    let w = x.rem_euclid(1.0);
    if w >= 1.0 { 0.0 } else { w }
}

/// The phase rate of a blend of synced clips at `phase`: the mean of the clips' rates
/// weighted by their weights (normalised over their sum; weights not above 0 left out), so a
/// walk of 1.0 s and a run of 0.7 s half and half go round once in 1/(0.5/1.0 + 0.5/0.7) =
/// 0.82 s. Zero where no clip has weight. Takes (cycle, weight) pairs, so a caller can leave
/// out clips that are not synced.
#[must_use]
pub fn blended_phase_rate<'a>(
    clips: impl IntoIterator<Item = (&'a SyncCycle, f32)>,
    phase: f32,
) -> f32 {
    let (mut rate, mut total) = (0.0, 0.0);
    for (cycle, w) in clips {
        if w > 0.0 {
            rate += w * cycle.phase_rate(phase);
            total += w;
        }
    }
    if total > 0.0 { rate / total } else { 0.0 }
}
