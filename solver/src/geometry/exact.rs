//! Exact intersection predicates for segments and triangles (closed sets: touching
//! counts), built on Shewchuk's adaptive-precision orientation predicates
//! (`robust` crate): every decision is an exact sign, with no epsilon.
//!
//! Triangles must be non-degenerate (their corners not collinear); the mesh
//! checks of `mesh_element` guarantee this for element shapes.

use nalgebra::Vector3;
use robust::{orient2d, orient3d, Coord, Coord3D};
use std::cmp::Ordering;

type V = Vector3<f64>;

fn c3(p: &V) -> Coord3D<f64> {
    Coord3D { x: p.x, y: p.y, z: p.z }
}

/// Exact sign of the orientation of `d` relative to the plane through `a, b, c`
/// (Shewchuk's orient3d: +1 on one side, −1 on the other, 0 exactly in the plane).
fn orient(a: &V, b: &V, c: &V, d: &V) -> i8 {
    sign(orient3d(c3(a), c3(b), c3(c), c3(d)))
}

fn sign(x: f64) -> i8 {
    match x.partial_cmp(&0.0) {
        Some(Ordering::Greater) => 1,
        Some(Ordering::Less) => -1,
        _ => 0,
    }
}

/// A point of a plane projected onto a coordinate plane (two coordinates kept).
type P2 = [f64; 2];

/// Drops the coordinate along which the triangle's normal is largest, so the
/// projection of its (coplanar) points is one-to-one; dropping coordinates is
/// exact, so exact 2-D signs on the projection are exact signs in the plane.
fn projection_axes(a: &V, b: &V, c: &V) -> (usize, usize) {
    let n = (b - a).cross(&(c - a)).abs();
    if n.x >= n.y && n.x >= n.z {
        (1, 2)
    } else if n.y >= n.z {
        (0, 2)
    } else {
        (0, 1)
    }
}

fn project(p: &V, axes: (usize, usize)) -> P2 {
    [p[axes.0], p[axes.1]]
}

fn orient_2d(a: &P2, b: &P2, c: &P2) -> i8 {
    sign(orient2d(Coord { x: a[0], y: a[1] }, Coord { x: b[0], y: b[1] }, Coord { x: c[0], y: c[1] }))
}

/// `p` lies on segment `ab`, given that the three are collinear (bounding-box test, exact).
fn within_collinear(a: &P2, b: &P2, p: &P2) -> bool {
    (0..2).all(|k| a[k].min(b[k]) <= p[k] && p[k] <= a[k].max(b[k]))
}

/// Closed 2-D segments `p0p1` and `q0q1` meet.
fn segments_meet_2d(p0: &P2, p1: &P2, q0: &P2, q1: &P2) -> bool {
    let d1 = orient_2d(q0, q1, p0);
    let d2 = orient_2d(q0, q1, p1);
    let d3 = orient_2d(p0, p1, q0);
    let d4 = orient_2d(p0, p1, q1);
    if d1 * d2 < 0 && d3 * d4 < 0 {
        return true;
    }
    (d1 == 0 && within_collinear(q0, q1, p0))
        || (d2 == 0 && within_collinear(q0, q1, p1))
        || (d3 == 0 && within_collinear(p0, p1, q0))
        || (d4 == 0 && within_collinear(p0, p1, q1))
}

/// `p` lies in the closed, non-degenerate 2-D triangle `abc`.
fn in_triangle_2d(p: &P2, a: &P2, b: &P2, c: &P2) -> bool {
    let s = [orient_2d(a, b, p), orient_2d(b, c, p), orient_2d(c, a, p)];
    s.iter().all(|&x| x >= 0) || s.iter().all(|&x| x <= 0)
}

/// Closed segment and closed triangle in one plane meet.
fn coplanar_segment_meets_triangle(p: &V, q: &V, a: &V, b: &V, c: &V) -> bool {
    let axes = projection_axes(a, b, c);
    let [p, q, a, b, c] = [p, q, a, b, c].map(|x| project(x, axes));
    in_triangle_2d(&p, &a, &b, &c)
        || in_triangle_2d(&q, &a, &b, &c)
        || segments_meet_2d(&p, &q, &a, &b)
        || segments_meet_2d(&p, &q, &b, &c)
        || segments_meet_2d(&p, &q, &c, &a)
}

/// True if the closed segment `pq` and the closed triangle `abc` share a point.
///
/// The segment reaches the triangle's plane iff its endpoints are not strictly on
/// one side; it then pierces the triangle iff the line `pq` passes all three
/// oriented edges on the same side (Plücker-coordinate test, as signs of
/// orient3d(p, q, edge)). A segment in the plane is decided in 2-D.
pub fn segment_intersects_triangle(p: &V, q: &V, a: &V, b: &V, c: &V) -> bool {
    let sp = orient(a, b, c, p);
    let sq = orient(a, b, c, q);
    if sp * sq > 0 {
        return false;
    }
    if sp == 0 && sq == 0 {
        return coplanar_segment_meets_triangle(p, q, a, b, c);
    }
    let s = [orient(p, q, a, b), orient(p, q, b, c), orient(p, q, c, a)];
    s.iter().all(|&x| x >= 0) || s.iter().all(|&x| x <= 0)
}

/// True if two closed triangles share a point (touching counts), decided exactly.
///
/// Disjoint if all corners of one lie strictly on one side of the other's plane;
/// coplanar triangles are decided in 2-D (an edge crossing or one corner inside
/// the other); otherwise they meet iff an edge of one meets the other triangle
/// (the intersection segment on the planes' common line ends on an edge).
pub fn triangles_intersect(t: [&V; 3], u: [&V; 3]) -> bool {
    let st = t.map(|p| orient(u[0], u[1], u[2], p));
    if st.iter().all(|&s| s > 0) || st.iter().all(|&s| s < 0) {
        return false;
    }
    let su = u.map(|p| orient(t[0], t[1], t[2], p));
    if su.iter().all(|&s| s > 0) || su.iter().all(|&s| s < 0) {
        return false;
    }
    if st.iter().all(|&s| s == 0) {
        let axes = projection_axes(u[0], u[1], u[2]);
        let t2 = t.map(|p| project(p, axes));
        let u2 = u.map(|p| project(p, axes));
        let edges_cross =
            (0..3).any(|i| (0..3).any(|j| segments_meet_2d(&t2[i], &t2[(i + 1) % 3], &u2[j], &u2[(j + 1) % 3])));
        return edges_cross
            || in_triangle_2d(&t2[0], &u2[0], &u2[1], &u2[2])
            || in_triangle_2d(&u2[0], &t2[0], &t2[1], &t2[2]);
    }
    (0..3).any(|i| segment_intersects_triangle(t[i], t[(i + 1) % 3], u[0], u[1], u[2]))
        || (0..3).any(|i| segment_intersects_triangle(u[i], u[(i + 1) % 3], t[0], t[1], t[2]))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64, z: f64) -> V {
        V::new(x, y, z)
    }

    fn tri(a: V, b: V, c: V) -> [V; 3] {
        [a, b, c]
    }

    fn meet(t: &[V; 3], u: &[V; 3]) -> bool {
        let r = triangles_intersect([&t[0], &t[1], &t[2]], [&u[0], &u[1], &u[2]]);
        assert_eq!(r, triangles_intersect([&u[0], &u[1], &u[2]], [&t[0], &t[1], &t[2]]), "symmetry");
        r
    }

    fn base() -> [V; 3] {
        tri(v(0., 0., 0.), v(1., 0., 0.), v(0., 1., 0.))
    }

    #[test]
    fn crossing_triangles_intersect() {
        let u = tri(v(0.2, 0.2, -1.), v(0.2, 0.2, 1.), v(2., 2., 0.5));
        assert!(meet(&base(), &u));
    }

    #[test]
    fn disjoint_triangles_do_not() {
        // Above the plane.
        assert!(!meet(&base(), &tri(v(0., 0., 0.1), v(1., 0., 0.1), v(0., 1., 0.2))));
        // Straddling the plane but beside the triangle.
        assert!(!meet(&base(), &tri(v(0.6, 0.6, -1.), v(0.6, 0.6, 1.), v(2., 2., 0.))));
    }

    #[test]
    fn touching_triangles_intersect() {
        // A corner exactly on the face interior.
        assert!(meet(&base(), &tri(v(0.25, 0.25, 0.), v(0.25, 0.25, 1.), v(1., 1., 1.))));
        // Sharing one edge, folded.
        assert!(meet(&base(), &tri(v(0., 0., 0.), v(1., 0., 0.), v(0., 0., 1.))));
        // A corner exactly on the hypotenuse (0.5, 0.5, 0).
        assert!(meet(&base(), &tri(v(0.5, 0.5, 0.), v(1., 1., 1.), v(1., 1., -1.))));
        // Just off that point, by the smallest representable step: no contact.
        let x = 0.5 + f64::EPSILON;
        assert!(!meet(&base(), &tri(v(x, 0.5, 0.), v(1., 1., 1.), v(1., 1., -1.))));
    }

    #[test]
    fn coplanar_cases() {
        // Overlapping.
        assert!(meet(&base(), &tri(v(0.2, 0.2, 0.), v(2., 0.2, 0.), v(0.2, 2., 0.))));
        // One inside the other.
        assert!(meet(&base(), &tri(v(0.1, 0.1, 0.), v(0.3, 0.1, 0.), v(0.1, 0.3, 0.))));
        assert!(meet(&tri(v(0.1, 0.1, 0.), v(0.3, 0.1, 0.), v(0.1, 0.3, 0.)), &base()));
        // Sharing a corner only.
        assert!(meet(&base(), &tri(v(1., 0., 0.), v(2., 0., 0.), v(2., 1., 0.))));
        // Disjoint in the plane.
        assert!(!meet(&base(), &tri(v(0.6, 0.6, 0.), v(2., 0.6, 0.), v(0.6, 2., 0.))));
    }

    #[test]
    fn segment_triangle_cases() {
        let [a, b, c] = base();
        assert!(segment_intersects_triangle(&v(0.2, 0.2, -1.), &v(0.2, 0.2, 1.), &a, &b, &c));
        assert!(!segment_intersects_triangle(&v(0.2, 0.2, 0.5), &v(0.2, 0.2, 1.), &a, &b, &c));
        // Endpoint touching the face.
        assert!(segment_intersects_triangle(&v(0.2, 0.2, 0.), &v(0.2, 0.2, 1.), &a, &b, &c));
        // Through the corner.
        assert!(segment_intersects_triangle(&v(0., 0., -1.), &v(0., 0., 1.), &a, &b, &c));
        // In the plane, crossing an edge from outside.
        assert!(segment_intersects_triangle(&v(-1., 0.5, 0.), &v(0.2, 0.5, 0.), &a, &b, &c));
        assert!(!segment_intersects_triangle(&v(-1., 0.5, 0.), &v(-0.2, 0.5, 0.), &a, &b, &c));
    }
}
