//! Point–line squared distance (IPC Toolkit `point_line`): the squared distance from
//! p to the infinite line through e0 and e1, with gradient and Hessian in the vertex
//! order `[p, e0, e1]`.
//!
//! With r = p − e0 and e = e1 − e0, d = ‖r × e‖² / ‖e‖² = ‖r‖² − (r·e)²/‖e‖².
//! Derivatives are taken in (r, e) and pulled back through the constant Jacobian.
//! The edge must have non-zero length (the distance-type selection guarantees it).

use crate::contact::vertex_jacobian::{pull_back_gradient, pull_back_hessian};
use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

/// (r, e) = (p − e0, e1 − e0) from (p, e0, e1).
const DIFFERENCES: [[f64; 3]; 2] = [[1.0, -1.0, 0.0], [0.0, -1.0, 1.0]];

/// Squared distance from p to the line through e0, e1 (mm²).
pub fn point_line_distance(p: &Vector3<f64>, e0: &Vector3<f64>, e1: &Vector3<f64>) -> f64 {
    let e = e1 - e0;
    (p - e0).cross(&e).norm_squared() / e.norm_squared()
}

/// Gradient of [`point_line_distance`] (mm), order `[p, e0, e1]`.
pub fn point_line_distance_gradient(p: &Vector3<f64>, e0: &Vector3<f64>, e1: &Vector3<f64>) -> SVector<f64, 9> {
    let (r, e) = (p - e0, e1 - e0);
    let (a, c) = (r.dot(&e), e.norm_squared());
    // ∂d/∂r = 2r − 2a e/c, ∂d/∂e = −2a r/c + 2a² e/c², with a = r·e, c = e·e.
    let g_r = 2.0 * r - (2.0 * a / c) * e;
    let g_e = (-2.0 * a / c) * r + (2.0 * a * a / (c * c)) * e;
    let mut local = SVector::<f64, 6>::zeros();
    local.fixed_rows_mut::<3>(0).copy_from(&g_r);
    local.fixed_rows_mut::<3>(3).copy_from(&g_e);
    pull_back_gradient(&DIFFERENCES, &local)
}

/// Hessian of [`point_line_distance`] (dimensionless), order `[p, e0, e1]`.
pub fn point_line_distance_hessian(p: &Vector3<f64>, e0: &Vector3<f64>, e1: &Vector3<f64>) -> SMatrix<f64, 9, 9> {
    let (r, e) = (p - e0, e1 - e0);
    let (a, c) = (r.dot(&e), e.norm_squared());
    let identity = Matrix3::<f64>::identity();
    let e_et = e * e.transpose();
    // Second derivatives of d = r·r − a²/c in (r, e).
    let h_rr = 2.0 * identity - (2.0 / c) * e_et;
    let h_re = (-2.0 / c) * (e * r.transpose() + a * identity) + (4.0 * a / (c * c)) * e_et;
    let h_ee = (-2.0 / c) * (r * r.transpose())
        + (4.0 * a / (c * c)) * (r * e.transpose() + e * r.transpose())
        + (2.0 * a * a / (c * c)) * identity
        - (8.0 * a * a / (c * c * c)) * e_et;
    let mut local = SMatrix::<f64, 6, 6>::zeros();
    local.fixed_view_mut::<3, 3>(0, 0).copy_from(&h_rr);
    local.fixed_view_mut::<3, 3>(0, 3).copy_from(&h_re);
    local.fixed_view_mut::<3, 3>(3, 0).copy_from(&h_re.transpose());
    local.fixed_view_mut::<3, 3>(3, 3).copy_from(&h_ee);
    pull_back_hessian(&DIFFERENCES, &local)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::test_support::{assert_close, fd_gradient, fd_hessian, unpack3 as split, Rng};

    #[test]
    fn derivatives_match_finite_differences() {
        let mut rng = Rng::new(2);
        for _ in 0..50 {
            let x = SVector::<f64, 9>::from_fn(|_, _| rng.uniform(-1.0, 1.0));
            let f = |x: &SVector<f64, 9>| {
                let [p, e0, e1] = split(x);
                point_line_distance(&p, &e0, &e1)
            };
            let g = |x: &SVector<f64, 9>| {
                let [p, e0, e1] = split(x);
                point_line_distance_gradient(&p, &e0, &e1)
            };
            let [p, e0, e1] = split(&x);
            assert_close(&g(&x), &fd_gradient(f, &x, 1e-6), 1e-6, "gradient");
            assert_close(&point_line_distance_hessian(&p, &e0, &e1), &fd_hessian(g, &x, 1e-6), 1e-6, "hessian");
        }
    }

    #[test]
    fn distance_to_axis_is_exact() {
        let d = point_line_distance(
            &Vector3::new(7.0, 3.0, 4.0),
            &Vector3::new(0.0, 0.0, 0.0),
            &Vector3::new(2.0, 0.0, 0.0),
        );
        assert!((d - 25.0).abs() < 1e-12);
    }
}
