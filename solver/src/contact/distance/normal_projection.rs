//! The squared length of r projected on the normal n = u × v:
//! f(r, u, v) = (r·n)² / ‖n‖², with gradient (9) and Hessian (9×9) in the local
//! order `[r, u, v]`.
//!
//! This is the common core of the point–plane distance (r = p − t0, u = t1 − t0,
//! v = t2 − t0) and the line–line distance (r = eb0 − ea0, u = ea1 − ea0,
//! v = eb1 − eb0); see the IPC Toolkit's `point_plane` and `line_line`.
//! Requires ‖u × v‖ > 0 (a non-degenerate triangle, non-parallel lines).

use crate::contact::cross_product::{cross_product_curvature, cross_product_jacobian};
use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

/// f = (r·n)² / ‖n‖² with n = u × v.
pub(crate) fn normal_projection(r: &Vector3<f64>, u: &Vector3<f64>, v: &Vector3<f64>) -> f64 {
    let n = u.cross(v);
    let s = r.dot(&n);
    s * s / n.norm_squared()
}

/// The derivatives of f in y = (r, n) and the map J_y = ∂y/∂(r, u, v).
struct ProjectionDerivatives {
    gradient_r: Vector3<f64>,
    gradient_n: Vector3<f64>,
    jacobian: SMatrix<f64, 6, 9>,
}

fn first_derivatives(
    r: &Vector3<f64>,
    u: &Vector3<f64>,
    v: &Vector3<f64>,
) -> (ProjectionDerivatives, Vector3<f64>, f64, f64) {
    let n = u.cross(v);
    let (s, c) = (r.dot(&n), n.norm_squared());
    // ∂f/∂r = 2s n/c and ∂f/∂n = 2s r/c − 2s² n/c², with s = r·n, c = n·n.
    let gradient_r = (2.0 * s / c) * n;
    let gradient_n = (2.0 * s / c) * r - (2.0 * s * s / (c * c)) * n;
    let mut jacobian = SMatrix::<f64, 6, 9>::zeros();
    jacobian.fixed_view_mut::<3, 3>(0, 0).copy_from(&Matrix3::identity());
    jacobian.fixed_view_mut::<3, 6>(3, 3).copy_from(&cross_product_jacobian(u, v));
    (ProjectionDerivatives { gradient_r, gradient_n, jacobian }, n, s, c)
}

/// ∇f over `[r, u, v]`.
pub(crate) fn normal_projection_gradient(r: &Vector3<f64>, u: &Vector3<f64>, v: &Vector3<f64>) -> SVector<f64, 9> {
    let (derivatives, ..) = first_derivatives(r, u, v);
    let mut gradient_y = SVector::<f64, 6>::zeros();
    gradient_y.fixed_rows_mut::<3>(0).copy_from(&derivatives.gradient_r);
    gradient_y.fixed_rows_mut::<3>(3).copy_from(&derivatives.gradient_n);
    derivatives.jacobian.transpose() * gradient_y
}

/// ∇²f over `[r, u, v]`: J_yᵀ (∂²f/∂y²) J_y + Σₖ (∂f/∂nₖ) ∇²nₖ.
pub(crate) fn normal_projection_hessian(r: &Vector3<f64>, u: &Vector3<f64>, v: &Vector3<f64>) -> SMatrix<f64, 9, 9> {
    let (derivatives, n, s, c) = first_derivatives(r, u, v);
    let identity = Matrix3::<f64>::identity();
    let n_nt = n * n.transpose();
    let r_nt = r * n.transpose();
    // Second derivatives of f = s²/c in (r, n).
    let h_rr = (2.0 / c) * n_nt;
    let h_rn = (2.0 / c) * (n * r.transpose() + s * identity) - (4.0 * s / (c * c)) * n_nt;
    let h_nn = (2.0 / c) * (r * r.transpose())
        - (4.0 * s / (c * c)) * (r_nt + r_nt.transpose())
        - (2.0 * s * s / (c * c)) * identity
        + (8.0 * s * s / (c * c * c)) * n_nt;
    let mut hessian_y = SMatrix::<f64, 6, 6>::zeros();
    hessian_y.fixed_view_mut::<3, 3>(0, 0).copy_from(&h_rr);
    hessian_y.fixed_view_mut::<3, 3>(0, 3).copy_from(&h_rn);
    hessian_y.fixed_view_mut::<3, 3>(3, 0).copy_from(&h_rn.transpose());
    hessian_y.fixed_view_mut::<3, 3>(3, 3).copy_from(&h_nn);
    let mut hessian = derivatives.jacobian.transpose() * hessian_y * derivatives.jacobian;
    let mut uv_block = hessian.fixed_view_mut::<6, 6>(3, 3);
    uv_block += cross_product_curvature(&derivatives.gradient_n);
    hessian
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::test_support::{assert_close, fd_gradient, fd_hessian, unpack3 as split, Rng};

    #[test]
    fn derivatives_match_finite_differences() {
        let mut rng = Rng::new(3);
        for _ in 0..50 {
            let x = SVector::<f64, 9>::from_fn(|_, _| rng.uniform(-1.0, 1.0));
            let f = |x: &SVector<f64, 9>| {
                let [r, u, v] = split(x);
                normal_projection(&r, &u, &v)
            };
            let g = |x: &SVector<f64, 9>| {
                let [r, u, v] = split(x);
                normal_projection_gradient(&r, &u, &v)
            };
            let [r, u, v] = split(&x);
            assert_close(&g(&x), &fd_gradient(f, &x, 1e-6), 1e-6, "gradient");
            assert_close(&normal_projection_hessian(&r, &u, &v), &fd_hessian(g, &x, 1e-6), 1e-6, "hessian");
        }
    }
}
