//! Point–plane squared distance (IPC Toolkit `point_plane`): the squared distance
//! from p to the plane through t0, t1, t2, with gradient and Hessian in the vertex
//! order `[p, t0, t1, t2]`.
//!
//! d = ((p − t0)·n)² / ‖n‖² with n = (t1 − t0) × (t2 − t0); the triangle must be
//! non-degenerate (the distance-type selection guarantees it).

use super::normal_projection::{normal_projection, normal_projection_gradient, normal_projection_hessian};
use crate::contact::vertex_jacobian::{pull_back_gradient, pull_back_hessian};
use nalgebra::{SMatrix, SVector, Vector3};

/// (r, u, v) = (p − t0, t1 − t0, t2 − t0) from (p, t0, t1, t2).
const DIFFERENCES: [[f64; 4]; 3] = [[1.0, -1.0, 0.0, 0.0], [0.0, -1.0, 1.0, 0.0], [0.0, -1.0, 0.0, 1.0]];

/// Squared distance from p to the plane of (t0, t1, t2) (mm²).
pub fn point_plane_distance(p: &Vector3<f64>, t0: &Vector3<f64>, t1: &Vector3<f64>, t2: &Vector3<f64>) -> f64 {
    normal_projection(&(p - t0), &(t1 - t0), &(t2 - t0))
}

/// Gradient of [`point_plane_distance`] (mm), order `[p, t0, t1, t2]`.
pub fn point_plane_distance_gradient(
    p: &Vector3<f64>,
    t0: &Vector3<f64>,
    t1: &Vector3<f64>,
    t2: &Vector3<f64>,
) -> SVector<f64, 12> {
    pull_back_gradient(&DIFFERENCES, &normal_projection_gradient(&(p - t0), &(t1 - t0), &(t2 - t0)))
}

/// Hessian of [`point_plane_distance`] (dimensionless), order `[p, t0, t1, t2]`.
pub fn point_plane_distance_hessian(
    p: &Vector3<f64>,
    t0: &Vector3<f64>,
    t1: &Vector3<f64>,
    t2: &Vector3<f64>,
) -> SMatrix<f64, 12, 12> {
    pull_back_hessian(&DIFFERENCES, &normal_projection_hessian(&(p - t0), &(t1 - t0), &(t2 - t0)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::test_support::{assert_close, fd_gradient, fd_hessian, pack, unpack, Rng};

    #[test]
    fn derivatives_match_finite_differences() {
        let mut rng = Rng::new(4);
        for _ in 0..50 {
            let x = pack(&rng.points(-1.0, 1.0));
            let f = |x: &SVector<f64, 12>| {
                let [p, t0, t1, t2] = unpack(x);
                point_plane_distance(&p, &t0, &t1, &t2)
            };
            let g = |x: &SVector<f64, 12>| {
                let [p, t0, t1, t2] = unpack(x);
                point_plane_distance_gradient(&p, &t0, &t1, &t2)
            };
            let [p, t0, t1, t2] = unpack(&x);
            assert_close(&g(&x), &fd_gradient(f, &x, 1e-6), 1e-6, "gradient");
            assert_close(&point_plane_distance_hessian(&p, &t0, &t1, &t2), &fd_hessian(g, &x, 1e-6), 1e-6, "hessian");
        }
    }

    #[test]
    fn distance_to_tilted_plane_is_exact() {
        // Plane x + y + z = 1 through the unit points; the origin is 1/√3 away.
        let d = point_plane_distance(&Vector3::zeros(), &Vector3::x(), &Vector3::y(), &Vector3::z());
        assert!((d - 1.0 / 3.0).abs() < 1e-15);
    }
}
