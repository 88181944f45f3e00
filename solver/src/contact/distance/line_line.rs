//! Line–line squared distance (IPC Toolkit `line_line`): the squared distance
//! between the infinite lines through (ea0, ea1) and (eb0, eb1), with gradient and
//! Hessian in the vertex order `[ea0, ea1, eb0, eb1]`.
//!
//! d = ((eb0 − ea0)·n)² / ‖n‖² with n = (ea1 − ea0) × (eb1 − eb0); the lines must
//! not be parallel (the distance-type selection guarantees it).

use super::normal_projection::{normal_projection, normal_projection_gradient, normal_projection_hessian};
use crate::contact::vertex_jacobian::{pull_back_gradient, pull_back_hessian};
use nalgebra::{SMatrix, SVector, Vector3};

/// (r, u, v) = (eb0 − ea0, ea1 − ea0, eb1 − eb0) from (ea0, ea1, eb0, eb1).
const DIFFERENCES: [[f64; 4]; 3] = [[-1.0, 0.0, 1.0, 0.0], [-1.0, 1.0, 0.0, 0.0], [0.0, 0.0, -1.0, 1.0]];

/// Squared distance between the lines through (ea0, ea1) and (eb0, eb1) (mm²).
pub fn line_line_distance(ea0: &Vector3<f64>, ea1: &Vector3<f64>, eb0: &Vector3<f64>, eb1: &Vector3<f64>) -> f64 {
    normal_projection(&(eb0 - ea0), &(ea1 - ea0), &(eb1 - eb0))
}

/// Gradient of [`line_line_distance`] (mm), order `[ea0, ea1, eb0, eb1]`.
pub fn line_line_distance_gradient(
    ea0: &Vector3<f64>,
    ea1: &Vector3<f64>,
    eb0: &Vector3<f64>,
    eb1: &Vector3<f64>,
) -> SVector<f64, 12> {
    pull_back_gradient(&DIFFERENCES, &normal_projection_gradient(&(eb0 - ea0), &(ea1 - ea0), &(eb1 - eb0)))
}

/// Hessian of [`line_line_distance`] (dimensionless), order `[ea0, ea1, eb0, eb1]`.
pub fn line_line_distance_hessian(
    ea0: &Vector3<f64>,
    ea1: &Vector3<f64>,
    eb0: &Vector3<f64>,
    eb1: &Vector3<f64>,
) -> SMatrix<f64, 12, 12> {
    pull_back_hessian(&DIFFERENCES, &normal_projection_hessian(&(eb0 - ea0), &(ea1 - ea0), &(eb1 - eb0)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::test_support::{assert_close, fd_gradient, fd_hessian, pack, unpack, Rng};

    #[test]
    fn derivatives_match_finite_differences() {
        let mut rng = Rng::new(5);
        for _ in 0..50 {
            let x = pack(&rng.points(-1.0, 1.0));
            let f = |x: &SVector<f64, 12>| {
                let [a0, a1, b0, b1] = unpack(x);
                line_line_distance(&a0, &a1, &b0, &b1)
            };
            let g = |x: &SVector<f64, 12>| {
                let [a0, a1, b0, b1] = unpack(x);
                line_line_distance_gradient(&a0, &a1, &b0, &b1)
            };
            let [a0, a1, b0, b1] = unpack(&x);
            assert_close(&g(&x), &fd_gradient(f, &x, 1e-6), 1e-6, "gradient");
            assert_close(&line_line_distance_hessian(&a0, &a1, &b0, &b1), &fd_hessian(g, &x, 1e-6), 1e-6, "hessian");
        }
    }

    #[test]
    fn distance_between_skew_axes_is_exact() {
        let d = line_line_distance(
            &Vector3::new(-1.0, 0.0, 0.0),
            &Vector3::new(3.0, 0.0, 0.0),
            &Vector3::new(5.0, 2.0, 2.0),
            &Vector3::new(5.0, 7.0, 2.0),
        );
        assert!((d - 4.0).abs() < 1e-12);
    }
}
