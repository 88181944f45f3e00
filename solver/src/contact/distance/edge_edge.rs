//! Edge–edge (segment–segment) squared distance with its closest-feature type (IPC
//! Toolkit `edge_edge`): the type is chosen once by [`edge_edge_distance_type`] and
//! passed to the value, gradient and Hessian, all in the vertex order
//! `[ea0, ea1, eb0, eb1]`.

use super::line_line::{line_line_distance, line_line_distance_gradient, line_line_distance_hessian};
use super::point_edge::{point_edge_distance, point_edge_distance_type, PointEdgeDistanceType};
use super::point_line::{point_line_distance, point_line_distance_gradient, point_line_distance_hessian};
use super::point_point::{point_point_distance, point_point_distance_gradient, point_point_distance_hessian};
use crate::contact::vertex_jacobian::{scatter_gradient, scatter_hessian};
use nalgebra::{SMatrix, SVector, Vector3};

/// Which features of edges a = (ea0, ea1) and b = (eb0, eb1) are closest.
#[allow(non_camel_case_types)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum EdgeEdgeDistanceType {
    /// Endpoints ea0 and eb0 (point–point).
    EA0_EB0,
    /// Endpoints ea0 and eb1 (point–point).
    EA0_EB1,
    /// Endpoints ea1 and eb0 (point–point).
    EA1_EB0,
    /// Endpoints ea1 and eb1 (point–point).
    EA1_EB1,
    /// Interior of a and endpoint eb0 (point–line).
    EA_EB0,
    /// Interior of a and endpoint eb1 (point–line).
    EA_EB1,
    /// Endpoint ea0 and interior of b (point–line).
    EA0_EB,
    /// Endpoint ea1 and interior of b (point–line).
    EA1_EB,
    /// Both interiors (line–line).
    EA_EB,
}

/// Relative threshold on ‖(ea1 − ea0) × (eb1 − eb0)‖² below which edges count as
/// parallel; their closest points are then found among the endpoint cases only.
const PARALLEL_TOLERANCE: f64 = 1e-20;

/// Closest features of segments a = (ea0, ea1) and b = (eb0, eb1).
///
/// Minimizes ‖ea0 + s·u − eb0 − t·v‖² over (s, t) ∈ [0, 1]² with u = ea1 − ea0,
/// v = eb1 − eb0 (the normal equations of Sunday's segment–segment algorithm). If
/// the unconstrained minimizer is strictly inside the square, the interiors are
/// closest (EA_EB). Otherwise — and always for (nearly) parallel or zero-length
/// edges, where the normal equations are singular — the minimum lies on the
/// square's boundary, i.e. at an endpoint of one edge against the other segment,
/// and the nearest of those four point–segment cases is chosen.
pub fn edge_edge_distance_type(
    ea0: &Vector3<f64>,
    ea1: &Vector3<f64>,
    eb0: &Vector3<f64>,
    eb1: &Vector3<f64>,
) -> EdgeEdgeDistanceType {
    let (u, v, w) = (ea1 - ea0, eb1 - eb0, ea0 - eb0);
    let n = u.cross(&v);
    // Normal equations a s − b t = −d, b s − c t = −e (a = u·u, b = u·v, c = v·v,
    // d = u·w, e = v·w) give s = (b e − c d)/D, t = (a e − b d)/D, D = a c − b².
    // By Lagrange's identity D = ‖n‖², b e − c d = n·(v × w), a e − b d = n·(u × w):
    // cross products avoid the cancellation of a c − b² for nearly parallel edges.
    let denominator = n.norm_squared();
    if denominator > PARALLEL_TOLERANCE * u.norm_squared() * v.norm_squared() {
        let (s_numerator, t_numerator) = (n.dot(&v.cross(&w)), n.dot(&u.cross(&w)));
        if s_numerator > 0.0 && s_numerator < denominator && t_numerator > 0.0 && t_numerator < denominator {
            return EdgeEdgeDistanceType::EA_EB;
        }
    }
    nearest_endpoint_type(ea0, ea1, eb0, eb1)
}

/// The nearest of the four endpoint-against-segment cases.
fn nearest_endpoint_type(
    ea0: &Vector3<f64>,
    ea1: &Vector3<f64>,
    eb0: &Vector3<f64>,
    eb1: &Vector3<f64>,
) -> EdgeEdgeDistanceType {
    use EdgeEdgeDistanceType as T;
    // (point, segment start, segment end, types for [start, end, interior]).
    let cases = [
        (ea0, eb0, eb1, [T::EA0_EB0, T::EA0_EB1, T::EA0_EB]),
        (ea1, eb0, eb1, [T::EA1_EB0, T::EA1_EB1, T::EA1_EB]),
        (eb0, ea0, ea1, [T::EA0_EB0, T::EA1_EB0, T::EA_EB0]),
        (eb1, ea0, ea1, [T::EA0_EB1, T::EA1_EB1, T::EA_EB1]),
    ];
    let mut best = (f64::INFINITY, T::EA0_EB0);
    for (point, start, end, [at_start, at_end, interior]) in cases {
        let edge_type = point_edge_distance_type(point, start, end);
        let distance = point_edge_distance(point, start, end, edge_type);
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

/// Squared distance (mm²) between segments (ea0, ea1) and (eb0, eb1) for the given type.
pub fn edge_edge_distance(
    ea0: &Vector3<f64>,
    ea1: &Vector3<f64>,
    eb0: &Vector3<f64>,
    eb1: &Vector3<f64>,
    ty: EdgeEdgeDistanceType,
) -> f64 {
    use EdgeEdgeDistanceType as T;
    match ty {
        T::EA0_EB0 => point_point_distance(ea0, eb0),
        T::EA0_EB1 => point_point_distance(ea0, eb1),
        T::EA1_EB0 => point_point_distance(ea1, eb0),
        T::EA1_EB1 => point_point_distance(ea1, eb1),
        T::EA_EB0 => point_line_distance(eb0, ea0, ea1),
        T::EA_EB1 => point_line_distance(eb1, ea0, ea1),
        T::EA0_EB => point_line_distance(ea0, eb0, eb1),
        T::EA1_EB => point_line_distance(ea1, eb0, eb1),
        T::EA_EB => line_line_distance(ea0, ea1, eb0, eb1),
    }
}

/// Gradient (mm) of [`edge_edge_distance`] for the given type, order `[ea0, ea1, eb0, eb1]`.
pub fn edge_edge_distance_gradient(
    ea0: &Vector3<f64>,
    ea1: &Vector3<f64>,
    eb0: &Vector3<f64>,
    eb1: &Vector3<f64>,
    ty: EdgeEdgeDistanceType,
) -> SVector<f64, 12> {
    use EdgeEdgeDistanceType as T;
    match ty {
        T::EA0_EB0 => scatter_gradient(&point_point_distance_gradient(ea0, eb0), [0, 2]),
        T::EA0_EB1 => scatter_gradient(&point_point_distance_gradient(ea0, eb1), [0, 3]),
        T::EA1_EB0 => scatter_gradient(&point_point_distance_gradient(ea1, eb0), [1, 2]),
        T::EA1_EB1 => scatter_gradient(&point_point_distance_gradient(ea1, eb1), [1, 3]),
        T::EA_EB0 => scatter_gradient(&point_line_distance_gradient(eb0, ea0, ea1), [2, 0, 1]),
        T::EA_EB1 => scatter_gradient(&point_line_distance_gradient(eb1, ea0, ea1), [3, 0, 1]),
        T::EA0_EB => scatter_gradient(&point_line_distance_gradient(ea0, eb0, eb1), [0, 2, 3]),
        T::EA1_EB => scatter_gradient(&point_line_distance_gradient(ea1, eb0, eb1), [1, 2, 3]),
        T::EA_EB => line_line_distance_gradient(ea0, ea1, eb0, eb1),
    }
}

/// Hessian (dimensionless) of [`edge_edge_distance`] for the given type, order
/// `[ea0, ea1, eb0, eb1]`.
pub fn edge_edge_distance_hessian(
    ea0: &Vector3<f64>,
    ea1: &Vector3<f64>,
    eb0: &Vector3<f64>,
    eb1: &Vector3<f64>,
    ty: EdgeEdgeDistanceType,
) -> SMatrix<f64, 12, 12> {
    use EdgeEdgeDistanceType as T;
    match ty {
        T::EA0_EB0 => scatter_hessian(&point_point_distance_hessian(), [0, 2]),
        T::EA0_EB1 => scatter_hessian(&point_point_distance_hessian(), [0, 3]),
        T::EA1_EB0 => scatter_hessian(&point_point_distance_hessian(), [1, 2]),
        T::EA1_EB1 => scatter_hessian(&point_point_distance_hessian(), [1, 3]),
        T::EA_EB0 => scatter_hessian(&point_line_distance_hessian(eb0, ea0, ea1), [2, 0, 1]),
        T::EA_EB1 => scatter_hessian(&point_line_distance_hessian(eb1, ea0, ea1), [3, 0, 1]),
        T::EA0_EB => scatter_hessian(&point_line_distance_hessian(ea0, eb0, eb1), [0, 2, 3]),
        T::EA1_EB => scatter_hessian(&point_line_distance_hessian(ea1, eb0, eb1), [1, 2, 3]),
        T::EA_EB => line_line_distance_hessian(ea0, ea1, eb0, eb1),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::test_support::{assert_close, fd_gradient, fd_hessian, pack, unpack, Rng};
    use EdgeEdgeDistanceType as T;

    const ALL_TYPES: [T; 9] =
        [T::EA0_EB0, T::EA0_EB1, T::EA1_EB0, T::EA1_EB1, T::EA_EB0, T::EA_EB1, T::EA0_EB, T::EA1_EB, T::EA_EB];

    /// Random configurations `[ea0, ea1, eb0, eb1]`, `count` of each distance type.
    fn configurations_by_type(seed: u64, count: usize) -> Vec<(T, [Vector3<f64>; 4])> {
        let mut rng = Rng::new(seed);
        let mut found = Vec::new();
        let mut per_type = [0usize; 9];
        while per_type.iter().any(|&n| n < count) {
            let [ea0, ea1, _, _] = rng.points(-1.0, 1.0);
            let (eb0, eb1) = (rng.vector(-2.0, 2.0), rng.vector(-2.0, 2.0));
            let ty = edge_edge_distance_type(&ea0, &ea1, &eb0, &eb1);
            let slot = ALL_TYPES.iter().position(|&t| t == ty).unwrap();
            if per_type[slot] < count {
                per_type[slot] += 1;
                found.push((ty, [ea0, ea1, eb0, eb1]));
            }
        }
        found
    }

    /// Minimum distance between grids of the two segments, with the grids' covering radius.
    fn sampled_distance(x: &[Vector3<f64>; 4], resolution: usize) -> (f64, f64) {
        let [ea0, ea1, eb0, eb1] = x;
        let mut best = f64::INFINITY;
        for i in 0..=resolution {
            let a = ea0.lerp(ea1, i as f64 / resolution as f64);
            for j in 0..=resolution {
                best = best.min((a - eb0.lerp(eb1, j as f64 / resolution as f64)).norm());
            }
        }
        let spacing = ((ea1 - ea0).norm() + (eb1 - eb0).norm()) / resolution as f64;
        (best, spacing)
    }

    fn assert_matches_sampling(x: &[Vector3<f64>; 4]) {
        let [ea0, ea1, eb0, eb1] = x;
        let ty = edge_edge_distance_type(ea0, ea1, eb0, eb1);
        let d = edge_edge_distance(ea0, ea1, eb0, eb1, ty);
        let (sampled, spacing) = sampled_distance(x, 400);
        assert!(d <= sampled * sampled + 1e-12, "{ty:?}: {d} exceeds sampled {sampled}²");
        assert!(sampled - d.sqrt() <= spacing, "{ty:?}: {} far below sampled {sampled}", d.sqrt());
    }

    #[test]
    fn typed_distance_equals_sampled_minimum() {
        for (_, x) in configurations_by_type(21, 10) {
            assert_matches_sampling(&x);
        }
    }

    #[test]
    fn nearly_parallel_and_degenerate_edges_match_sampling() {
        let mut rng = Rng::new(22);
        for case in 0..60 {
            let [ea0, ea1, offset, _] = rng.points(-1.0, 1.0);
            let direction = ea1 - ea0;
            // Parallel, nearly parallel (angle ~1e-9 and ~1e-5) and zero-length b.
            let tilt = [0.0, 1e-9, 1e-5][case % 3] * rng.vector(-1.0, 1.0);
            let (start, length) = (rng.uniform(-1.5, 1.5), rng.uniform(0.2, 1.5));
            let eb0 = ea0 + offset * 0.3 + start * direction;
            let eb1 = if case % 10 == 9 { eb0 } else { eb0 + length * (direction + tilt) };
            assert_matches_sampling(&[ea0, ea1, eb0, eb1]);
        }
    }

    #[test]
    fn every_type_has_matching_derivatives() {
        for (ty, x) in configurations_by_type(23, 8) {
            let f = |q: &SVector<f64, 12>| {
                let [a0, a1, b0, b1] = unpack(q);
                edge_edge_distance(&a0, &a1, &b0, &b1, ty)
            };
            let g = |q: &SVector<f64, 12>| {
                let [a0, a1, b0, b1] = unpack(q);
                edge_edge_distance_gradient(&a0, &a1, &b0, &b1, ty)
            };
            let q = pack(&x);
            let [a0, a1, b0, b1] = x;
            assert_close(&g(&q), &fd_gradient(f, &q, 1e-6), 1e-6, &format!("{ty:?} gradient"));
            let hessian = edge_edge_distance_hessian(&a0, &a1, &b0, &b1, ty);
            assert_close(&hessian, &fd_hessian(g, &q, 1e-6), 1e-6, &format!("{ty:?} hessian"));
        }
    }

    #[test]
    fn crossing_edges_are_interior_interior() {
        let (ea0, ea1) = (Vector3::new(-1.0, 0.0, 0.5), Vector3::new(1.0, 0.0, 0.5));
        let (eb0, eb1) = (Vector3::new(0.0, -1.0, 0.0), Vector3::new(0.0, 1.0, 0.0));
        let ty = edge_edge_distance_type(&ea0, &ea1, &eb0, &eb1);
        assert_eq!(ty, T::EA_EB);
        assert!((edge_edge_distance(&ea0, &ea1, &eb0, &eb1, ty) - 0.25).abs() < 1e-15);
    }
}
