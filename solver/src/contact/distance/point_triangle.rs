//! Point–triangle squared distance with its closest-feature type (IPC Toolkit
//! `point_triangle`): the type is chosen once by [`point_triangle_distance_type`]
//! and passed to the value, gradient and Hessian, all in the vertex order
//! `[p, t0, t1, t2]`.
//!
//! Edges are numbered E0 = (t0, t1), E1 = (t1, t2), E2 = (t2, t0).

use super::point_edge::{point_edge_distance, point_edge_distance_type, PointEdgeDistanceType};
use super::point_line::{point_line_distance, point_line_distance_gradient, point_line_distance_hessian};
use super::point_plane::{point_plane_distance, point_plane_distance_gradient, point_plane_distance_hessian};
use super::point_point::{point_point_distance, point_point_distance_gradient, point_point_distance_hessian};
use crate::contact::vertex_jacobian::{scatter_gradient, scatter_hessian};
use nalgebra::{SMatrix, SVector, Vector3};

/// Which feature of the triangle is closest to the point.
#[allow(non_camel_case_types)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PointTriangleDistanceType {
    /// Vertex t0 (point–point).
    P_T0,
    /// Vertex t1 (point–point).
    P_T1,
    /// Vertex t2 (point–point).
    P_T2,
    /// Edge (t0, t1) (point–line).
    P_E0,
    /// Edge (t1, t2) (point–line).
    P_E1,
    /// Edge (t2, t0) (point–line).
    P_E2,
    /// The face interior (point–plane).
    P_T,
}

/// Relative threshold on ‖(t1 − t0) × (t2 − t0)‖² below which a triangle is treated
/// as degenerate (a segment or a point) and its nearest edge is used instead.
const DEGENERATE_TRIANGLE_TOLERANCE: f64 = 1e-20;

/// Closest feature of triangle (t0, t1, t2) to p, by the Voronoi regions of the
/// vertices, edges and face (Ericson, "Real-Time Collision Detection", §5.1.5).
/// A degenerate (zero-area) triangle yields the type of its nearest edge.
pub fn point_triangle_distance_type(
    p: &Vector3<f64>,
    t0: &Vector3<f64>,
    t1: &Vector3<f64>,
    t2: &Vector3<f64>,
) -> PointTriangleDistanceType {
    use PointTriangleDistanceType as T;
    let (ab, ac) = (t1 - t0, t2 - t0);
    if ab.cross(&ac).norm_squared() <= DEGENERATE_TRIANGLE_TOLERANCE * ab.norm_squared() * ac.norm_squared() {
        return nearest_edge_type(p, t0, t1, t2);
    }
    let (ap, bp, cp) = (p - t0, p - t1, p - t2);
    let (d1, d2) = (ab.dot(&ap), ac.dot(&ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return T::P_T0;
    }
    let (d3, d4) = (ab.dot(&bp), ac.dot(&bp));
    if d3 >= 0.0 && d4 <= d3 {
        return T::P_T1;
    }
    let (d5, d6) = (ab.dot(&cp), ac.dot(&cp));
    if d6 >= 0.0 && d5 <= d6 {
        return T::P_T2;
    }
    // The signed areas va, vb, vc are the (unnormalized) barycentric coordinates of
    // p's projection; a non-positive one puts p in the region of the opposite edge.
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return T::P_E0;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return T::P_E2;
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0 {
        return T::P_E1;
    }
    T::P_T
}

/// The type of the nearest of the three edges, for degenerate triangles.
fn nearest_edge_type(
    p: &Vector3<f64>,
    t0: &Vector3<f64>,
    t1: &Vector3<f64>,
    t2: &Vector3<f64>,
) -> PointTriangleDistanceType {
    use PointTriangleDistanceType as T;
    // Each edge (start, end) with the triangle types of its start, end and interior.
    let edges = [
        (t0, t1, [T::P_T0, T::P_T1, T::P_E0]),
        (t1, t2, [T::P_T1, T::P_T2, T::P_E1]),
        (t2, t0, [T::P_T2, T::P_T0, T::P_E2]),
    ];
    let mut best = (f64::INFINITY, T::P_T0);
    for (start, end, [at_start, at_end, interior]) in edges {
        let edge_type = point_edge_distance_type(p, start, end);
        let distance = point_edge_distance(p, start, end, edge_type);
        if distance < best.0 {
            let ty = match edge_type {
                PointEdgeDistanceType::P_E0 => at_start,
                PointEdgeDistanceType::P_E1 => at_end,
                PointEdgeDistanceType::P_E => interior,
            };
            best = (distance, ty);
        }
    }
    best.1
}

/// Squared distance (mm²) from p to triangle (t0, t1, t2) for the given type.
pub fn point_triangle_distance(
    p: &Vector3<f64>,
    t0: &Vector3<f64>,
    t1: &Vector3<f64>,
    t2: &Vector3<f64>,
    ty: PointTriangleDistanceType,
) -> f64 {
    use PointTriangleDistanceType as T;
    match ty {
        T::P_T0 => point_point_distance(p, t0),
        T::P_T1 => point_point_distance(p, t1),
        T::P_T2 => point_point_distance(p, t2),
        T::P_E0 => point_line_distance(p, t0, t1),
        T::P_E1 => point_line_distance(p, t1, t2),
        T::P_E2 => point_line_distance(p, t2, t0),
        T::P_T => point_plane_distance(p, t0, t1, t2),
    }
}

/// Gradient (mm) of [`point_triangle_distance`] for the given type, order `[p, t0, t1, t2]`.
pub fn point_triangle_distance_gradient(
    p: &Vector3<f64>,
    t0: &Vector3<f64>,
    t1: &Vector3<f64>,
    t2: &Vector3<f64>,
    ty: PointTriangleDistanceType,
) -> SVector<f64, 12> {
    use PointTriangleDistanceType as T;
    match ty {
        T::P_T0 => scatter_gradient(&point_point_distance_gradient(p, t0), [0, 1]),
        T::P_T1 => scatter_gradient(&point_point_distance_gradient(p, t1), [0, 2]),
        T::P_T2 => scatter_gradient(&point_point_distance_gradient(p, t2), [0, 3]),
        T::P_E0 => scatter_gradient(&point_line_distance_gradient(p, t0, t1), [0, 1, 2]),
        T::P_E1 => scatter_gradient(&point_line_distance_gradient(p, t1, t2), [0, 2, 3]),
        T::P_E2 => scatter_gradient(&point_line_distance_gradient(p, t2, t0), [0, 3, 1]),
        T::P_T => point_plane_distance_gradient(p, t0, t1, t2),
    }
}

/// Hessian (dimensionless) of [`point_triangle_distance`] for the given type, order
/// `[p, t0, t1, t2]`.
pub fn point_triangle_distance_hessian(
    p: &Vector3<f64>,
    t0: &Vector3<f64>,
    t1: &Vector3<f64>,
    t2: &Vector3<f64>,
    ty: PointTriangleDistanceType,
) -> SMatrix<f64, 12, 12> {
    use PointTriangleDistanceType as T;
    match ty {
        T::P_T0 => scatter_hessian(&point_point_distance_hessian(), [0, 1]),
        T::P_T1 => scatter_hessian(&point_point_distance_hessian(), [0, 2]),
        T::P_T2 => scatter_hessian(&point_point_distance_hessian(), [0, 3]),
        T::P_E0 => scatter_hessian(&point_line_distance_hessian(p, t0, t1), [0, 1, 2]),
        T::P_E1 => scatter_hessian(&point_line_distance_hessian(p, t1, t2), [0, 2, 3]),
        T::P_E2 => scatter_hessian(&point_line_distance_hessian(p, t2, t0), [0, 3, 1]),
        T::P_T => point_plane_distance_hessian(p, t0, t1, t2),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::test_support::{assert_close, fd_gradient, fd_hessian, pack, unpack, Rng};
    use PointTriangleDistanceType as T;

    const ALL_TYPES: [T; 7] = [T::P_T0, T::P_T1, T::P_T2, T::P_E0, T::P_E1, T::P_E2, T::P_T];

    /// Random configurations `[p, t0, t1, t2]`, `count` of each distance type.
    fn configurations_by_type(seed: u64, count: usize) -> Vec<(T, [Vector3<f64>; 4])> {
        let mut rng = Rng::new(seed);
        let mut found = Vec::new();
        let mut per_type = [0usize; 7];
        while per_type.iter().any(|&n| n < count) {
            let [_, t0, t1, t2] = rng.points(-1.0, 1.0);
            let p = rng.vector(-2.0, 2.0);
            let ty = point_triangle_distance_type(&p, &t0, &t1, &t2);
            let slot = ALL_TYPES.iter().position(|&t| t == ty).unwrap();
            if per_type[slot] < count {
                per_type[slot] += 1;
                found.push((ty, [p, t0, t1, t2]));
            }
        }
        found
    }

    /// Minimum distance from p to a barycentric grid of the triangle, with the
    /// grid's covering radius.
    fn sampled_distance(x: &[Vector3<f64>; 4], resolution: usize) -> (f64, f64) {
        let [p, t0, t1, t2] = x;
        let mut best = f64::INFINITY;
        for i in 0..=resolution {
            for j in 0..=resolution - i {
                let (a, b) = (i as f64 / resolution as f64, j as f64 / resolution as f64);
                let q = t0 + a * (t1 - t0) + b * (t2 - t0);
                best = best.min((p - q).norm());
            }
        }
        let spacing = ((t1 - t0).norm() + (t2 - t0).norm()) / resolution as f64;
        (best, spacing)
    }

    #[test]
    fn typed_distance_equals_sampled_minimum() {
        for (ty, x) in configurations_by_type(11, 15) {
            let [p, t0, t1, t2] = x;
            let d = point_triangle_distance(&p, &t0, &t1, &t2, ty);
            let (sampled, spacing) = sampled_distance(&x, 200);
            assert!(d <= sampled * sampled + 1e-12, "{ty:?}: {d} exceeds sampled {sampled}²");
            assert!(sampled - d.sqrt() <= spacing, "{ty:?}: {} far below sampled {sampled}", d.sqrt());
        }
    }

    #[test]
    fn every_type_has_matching_derivatives() {
        for (ty, x) in configurations_by_type(12, 10) {
            let f = |q: &SVector<f64, 12>| {
                let [p, t0, t1, t2] = unpack(q);
                point_triangle_distance(&p, &t0, &t1, &t2, ty)
            };
            let g = |q: &SVector<f64, 12>| {
                let [p, t0, t1, t2] = unpack(q);
                point_triangle_distance_gradient(&p, &t0, &t1, &t2, ty)
            };
            let q = pack(&x);
            let [p, t0, t1, t2] = x;
            assert_close(&g(&q), &fd_gradient(f, &q, 1e-6), 1e-6, &format!("{ty:?} gradient"));
            let hessian = point_triangle_distance_hessian(&p, &t0, &t1, &t2, ty);
            assert_close(&hessian, &fd_hessian(g, &q, 1e-6), 1e-6, &format!("{ty:?} hessian"));
        }
    }

    #[test]
    fn degenerate_triangles_use_their_nearest_edge() {
        let (t0, t1, t2) = (Vector3::new(0.0, 0.0, 0.0), Vector3::new(2.0, 0.0, 0.0), Vector3::new(1.0, 0.0, 0.0));
        let p = Vector3::new(1.5, 1.0, 0.0);
        let ty = point_triangle_distance_type(&p, &t0, &t1, &t2);
        let d = point_triangle_distance(&p, &t0, &t1, &t2, ty);
        assert!(d.is_finite() && (d - 1.0).abs() < 1e-12, "{ty:?} gives {d}");
        let point_triangle = point_triangle_distance_type(&p, &t0, &t0, &t0);
        assert_eq!(point_triangle_distance(&p, &t0, &t0, &t0, point_triangle), p.norm_squared());
        // A zero-length edge must not be used as a line.
        let (q, far) = (Vector3::new(0.5, 1.0, 0.0), Vector3::new(1.0, 0.0, 0.0));
        for (a, b, c) in [(t0, t0, far), (t0, far, t0), (far, t0, t0)] {
            let ty = point_triangle_distance_type(&q, &a, &b, &c);
            let d = point_triangle_distance(&q, &a, &b, &c, ty);
            assert!((d - 1.0).abs() < 1e-12, "{ty:?} gives {d}");
        }
    }
}
