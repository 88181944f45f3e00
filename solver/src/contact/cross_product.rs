//! Derivatives through a cross product n = u × v, shared by the point–plane and
//! line–line distances and the edge–edge mollifier.
//!
//! For f(n(u, v)) the chain rule gives ∇f = Jᵀ ∂f/∂n and
//! ∇²f = Jᵀ (∂²f/∂n²) J + Σₖ (∂f/∂nₖ) ∇²nₖ, with J = ∂n/∂(u, v).

use nalgebra::{Matrix3, SMatrix, Vector3};

/// J = ∂n/∂(u, v) = [−[v]×, [u]×] (3×6), since u × v = −[v]× u = [u]× v.
pub(crate) fn cross_product_jacobian(u: &Vector3<f64>, v: &Vector3<f64>) -> SMatrix<f64, 3, 6> {
    let mut jacobian = SMatrix::<f64, 3, 6>::zeros();
    jacobian.fixed_view_mut::<3, 3>(0, 0).copy_from(&(-v.cross_matrix()));
    jacobian.fixed_view_mut::<3, 3>(0, 3).copy_from(&u.cross_matrix());
    jacobian
}

/// Σₖ gₖ ∇²nₖ over (u, v): nₖ = εₖᵢⱼ uᵢ vⱼ is bilinear, so only the mixed blocks are
/// non-zero: ∂²(g·n)/∂u∂v = −[g]× and its transpose [g]×.
pub(crate) fn cross_product_curvature(g: &Vector3<f64>) -> SMatrix<f64, 6, 6> {
    let skew: Matrix3<f64> = g.cross_matrix();
    let mut curvature = SMatrix::<f64, 6, 6>::zeros();
    curvature.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-skew));
    curvature.fixed_view_mut::<3, 3>(3, 0).copy_from(&skew);
    curvature
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::test_support::{assert_close, fd_gradient, fd_hessian, Rng};
    use nalgebra::SVector;

    fn split(x: &SVector<f64, 6>) -> (Vector3<f64>, Vector3<f64>) {
        (x.fixed_rows::<3>(0).into_owned(), x.fixed_rows::<3>(3).into_owned())
    }

    #[test]
    fn jacobian_and_curvature_match_finite_differences() {
        let mut rng = Rng::new(7);
        for _ in 0..20 {
            let g = rng.vector(-1.0, 1.0);
            let x = SVector::<f64, 6>::from_fn(|_, _| rng.uniform(-1.0, 1.0));
            // f = g · (u × v): gradient Jᵀg, Hessian Σₖ gₖ ∇²nₖ.
            let f = |x: &SVector<f64, 6>| {
                let (u, v) = split(x);
                g.dot(&u.cross(&v))
            };
            let gradient = |x: &SVector<f64, 6>| {
                let (u, v) = split(x);
                cross_product_jacobian(&u, &v).transpose() * g
            };
            assert_close(&gradient(&x), &fd_gradient(f, &x, 1e-6), 1e-8, "gradient");
            assert_close(&cross_product_curvature(&g), &fd_hessian(gradient, &x, 1e-6), 1e-8, "curvature");
        }
    }
}
