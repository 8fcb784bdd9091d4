//! Triangulating a 2D blend space's points: Bowyer–Watson Delaunay, its pockets filled, the
//! hull, and the segments of points all on one line.

/// Twice the signed area of the triangle (a, b, c): positive when counter-clockwise.
pub(super) fn cross(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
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
pub(super) fn delaunay(points: &[[f64; 2]]) -> Vec<[usize; 3]> {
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
pub(super) fn hull_edges(triangles: &[[usize; 3]]) -> Vec<[usize; 2]> {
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
pub(super) fn line_segments(points: &[[f64; 2]]) -> Vec<[usize; 2]> {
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
