//! Convex hull of distinct points in 3-D (incremental, with conflict lists as in
//! quickhull, Barber et al. 1996), decided by exact orientation predicates
//! (Shewchuk's `orient3d` from the `robust` crate), so the result is an exactly
//! convex, closed, outward-oriented triangulation of the given points.

use nalgebra::Vector3;
use robust::{orient3d, Coord3D};
use std::collections::HashMap;

/// Why no hull could be built.
#[derive(Debug, PartialEq)]
pub(super) enum HullError {
    /// Fewer than four points, or all points on one plane (or line).
    Flat,
}

fn coord(p: &Vector3<f64>) -> Coord3D<f64> {
    Coord3D { x: p.x, y: p.y, z: p.z }
}

/// Exact orientation of `d` against the triangle (a, b, c): positive when `d` lies on
/// the side the counter-clockwise normal points away from (inside an outward face),
/// negative when `d` is outside, zero when coplanar.
pub(super) fn orientation(a: &Vector3<f64>, b: &Vector3<f64>, c: &Vector3<f64>, d: &Vector3<f64>) -> f64 {
    orient3d(coord(a), coord(b), coord(c), coord(d))
}

struct Face {
    corners: [usize; 3],
    alive: bool,
    /// Points strictly outside this face that no other face has claimed.
    outside: Vec<usize>,
}

struct Builder<'a> {
    points: &'a [Vector3<f64>],
    faces: Vec<Face>,
    /// Directed edge (a, b) → the face that has it counter-clockwise.
    edges: HashMap<(usize, usize), usize>,
}

impl<'a> Builder<'a> {
    fn add_face(&mut self, corners: [usize; 3]) -> usize {
        let id = self.faces.len();
        for k in 0..3 {
            self.edges.insert((corners[k], corners[(k + 1) % 3]), id);
        }
        self.faces.push(Face { corners, alive: true, outside: Vec::new() });
        id
    }

    fn remove_face(&mut self, id: usize) -> Vec<usize> {
        let corners = self.faces[id].corners;
        for k in 0..3 {
            self.edges.remove(&(corners[k], corners[(k + 1) % 3]));
        }
        self.faces[id].alive = false;
        std::mem::take(&mut self.faces[id].outside)
    }

    /// Signed height of `point` above the face plane (positive outside), up to the
    /// face's constant normal length; the sign is exact.
    fn height(&self, face: usize, point: usize) -> f64 {
        let [a, b, c] = self.faces[face].corners.map(|i| &self.points[i]);
        -orientation(a, b, c, &self.points[point])
    }

    /// Gives `point` to the new face it lies farthest outside of; false if it is
    /// outside none of them (so it is inside or on the hull).
    fn assign(&mut self, point: usize, candidates: &[usize]) -> bool {
        let best = candidates
            .iter()
            .map(|&f| (f, self.height(f, point) / self.normal_length(f)))
            .filter(|&(_, h)| h > 0.0)
            .max_by(|x, y| x.1.total_cmp(&y.1));
        match best {
            Some((face, _)) => {
                self.faces[face].outside.push(point);
                true
            }
            None => false,
        }
    }

    fn normal_length(&self, face: usize) -> f64 {
        let [a, b, c] = self.faces[face].corners.map(|i| self.points[i]);
        (b - a).cross(&(c - a)).norm()
    }

    /// The outside point of `face` farthest from its plane, if it has any.
    fn farthest_outside(&self, face: usize) -> Option<usize> {
        let face_ref = &self.faces[face];
        if !face_ref.alive {
            return None;
        }
        face_ref.outside.iter().copied().max_by(|&p, &q| self.height(face, p).total_cmp(&self.height(face, q)))
    }

    /// Adds `apex`, a point outside `face`: removes every face that sees it and
    /// cones the horizon to it (the beneath–beyond step).
    fn expand(&mut self, face: usize, apex: usize) -> Vec<usize> {
        let mut visible = vec![face];
        let mut seen = std::collections::HashSet::from([face]);
        let mut horizon = Vec::new();
        let mut next = 0;
        while next < visible.len() {
            let current = visible[next];
            next += 1;
            let corners = self.faces[current].corners;
            for k in 0..3 {
                let (a, b) = (corners[k], corners[(k + 1) % 3]);
                // A closed hull always has the twin edge; if it were missing the
                // edge stays open and the mesh check downstream reports it.
                let Some(&neighbour) = self.edges.get(&(b, a)) else {
                    horizon.push((a, b));
                    continue;
                };
                if seen.contains(&neighbour) {
                    continue;
                }
                if self.height(neighbour, apex) > 0.0 {
                    seen.insert(neighbour);
                    visible.push(neighbour);
                } else {
                    horizon.push((a, b));
                }
            }
        }
        let mut orphans = Vec::new();
        for &id in &visible {
            orphans.extend(self.remove_face(id));
        }
        let created: Vec<usize> = horizon.iter().map(|&(a, b)| self.add_face([a, b, apex])).collect();
        for point in orphans {
            if point != apex {
                self.assign(point, &created);
            }
        }
        created
    }
}

fn farthest_from<F: Fn(&Vector3<f64>) -> f64>(points: &[Vector3<f64>], measure: F) -> (usize, f64) {
    points.iter().enumerate().map(|(i, p)| (i, measure(p))).max_by(|x, y| x.1.total_cmp(&y.1)).unwrap_or((0, 0.0))
}

/// The first tetrahedron: two far-apart points, the point farthest from their line
/// and the point farthest from their plane, ordered so that `orientation > 0`.
fn initial_tetrahedron(points: &[Vector3<f64>]) -> Result<[usize; 4], HullError> {
    if points.len() < 4 {
        return Err(HullError::Flat);
    }
    let (i0, _) = farthest_from(points, |p| -p.x);
    let (i1, d1) = farthest_from(points, |p| (p - points[i0]).norm());
    let axis = points[i1] - points[i0];
    let (i2, d2) = farthest_from(points, |p| axis.cross(&(p - points[i0])).norm());
    let (i3, d3) = farthest_from(points, |p| orientation(&points[i0], &points[i1], &points[i2], p).abs());
    if d1 == 0.0 || d2 == 0.0 || d3 == 0.0 {
        return Err(HullError::Flat);
    }
    if orientation(&points[i0], &points[i1], &points[i2], &points[i3]) > 0.0 {
        Ok([i0, i1, i2, i3])
    } else {
        Ok([i0, i2, i1, i3])
    }
}

/// Outward, counter-clockwise triangles of the convex hull of `points` (indices into
/// `points`, which must be distinct). Points strictly inside the hull, or lying on it
/// without being needed as a corner, appear in no triangle.
pub(super) fn convex_hull(points: &[Vector3<f64>]) -> Result<Vec<[usize; 3]>, HullError> {
    let [a, b, c, d] = initial_tetrahedron(points)?;
    let mut builder = Builder { points, faces: Vec::new(), edges: HashMap::new() };
    // With orientation(a, b, c, d) > 0 these four faces all face away from the
    // fourth corner (each is an even permutation of (a, b, c, d)).
    let first: Vec<usize> =
        [[a, b, c], [a, d, b], [b, d, c], [c, d, a]].into_iter().map(|f| builder.add_face(f)).collect();
    for point in 0..points.len() {
        if ![a, b, c, d].contains(&point) {
            builder.assign(point, &first);
        }
    }
    let mut pending = first;
    while let Some(face) = pending.pop() {
        if let Some(apex) = builder.farthest_outside(face) {
            pending.extend(builder.expand(face, apex));
        }
    }
    Ok(builder.faces.iter().filter(|f| f.alive).map(|f| f.corners).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn is_closed_and_convex(points: &[Vector3<f64>], triangles: &[[usize; 3]]) -> bool {
        let mut edges = HashMap::new();
        for t in triangles {
            for k in 0..3 {
                *edges.entry((t[k], t[(k + 1) % 3])).or_insert(0) += 1;
            }
        }
        let closed = edges.iter().all(|(&(a, b), &n)| n == 1 && edges.get(&(b, a)) == Some(&1));
        let convex = triangles.iter().all(|t| {
            let [a, b, c] = t.map(|i| &points[i]);
            points.iter().all(|p| orientation(a, b, c, p) >= 0.0)
        });
        closed && convex
    }

    #[test]
    fn cube_corners_and_centre() {
        let mut points: Vec<Vector3<f64>> =
            (0..8).map(|i| Vector3::new((i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64)).collect();
        points.push(Vector3::new(0.5, 0.5, 0.5));
        let triangles = convex_hull(&points).unwrap();
        assert_eq!(triangles.len(), 12);
        assert!(triangles.iter().all(|t| !t.contains(&8)));
        assert!(is_closed_and_convex(&points, &triangles));
    }

    #[test]
    fn random_points_give_a_closed_convex_hull() {
        // A fixed linear congruential sequence: reproducible pseudo-random points.
        let mut state = 12345u64;
        let mut next = || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let points: Vec<Vector3<f64>> = (0..500).map(|_| Vector3::new(next(), next(), next())).collect();
        let triangles = convex_hull(&points).unwrap();
        assert!(is_closed_and_convex(&points, &triangles));
    }

    #[test]
    fn flat_sets_are_refused() {
        let square = [
            Vector3::new(0.0, 0.0, 0.0),
            Vector3::new(1.0, 0.0, 0.0),
            Vector3::new(1.0, 1.0, 0.0),
            Vector3::new(0.0, 1.0, 0.0),
        ];
        assert_eq!(convex_hull(&square), Err(HullError::Flat));
        assert_eq!(convex_hull(&square[..3]), Err(HullError::Flat));
    }
}
