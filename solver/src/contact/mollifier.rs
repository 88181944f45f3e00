//! The edge–edge mollifier of Li et al. 2020, §4.3 (eq. 11 and the text after it):
//! it smoothly switches off the barrier of nearly parallel edges, whose distance
//! type changes non-smoothly.
//!
//! x = ‖(ea1 − ea0) × (eb1 − eb0)‖², m(x) = (2 − x/ε)(x/ε) for x < ε, else 1, with
//! ε = 10⁻³ ‖ēa‖² ‖ēb‖² from the rest lengths of the two edges (mm⁴).
//! Vertex derivatives are in the order `[ea0, ea1, eb0, eb1]`.

use crate::contact::cross_product::{cross_product_curvature, cross_product_jacobian};
use crate::contact::vertex_jacobian::{pull_back_gradient, pull_back_hessian};
use nalgebra::{SMatrix, SVector, Vector3};

/// (u, v) = (ea1 − ea0, eb1 − eb0) from (ea0, ea1, eb0, eb1).
const EDGE_VECTORS: [[f64; 4]; 2] = [[-1.0, 1.0, 0.0, 0.0], [0.0, 0.0, -1.0, 1.0]];

/// ε = 10⁻³ ‖ēa1 − ēa0‖² ‖ēb1 − ēb0‖² (mm⁴) from the rest positions of the edges
/// (Li et al. 2020, §4.3).
pub fn edge_edge_mollifier_threshold(
    ea0_rest: &Vector3<f64>,
    ea1_rest: &Vector3<f64>,
    eb0_rest: &Vector3<f64>,
    eb1_rest: &Vector3<f64>,
) -> f64 {
    1e-3 * (ea1_rest - ea0_rest).norm_squared() * (eb1_rest - eb0_rest).norm_squared()
}

/// x = ‖(ea1 − ea0) × (eb1 − eb0)‖² (mm⁴), the argument of the mollifier.
pub fn edge_edge_cross_squared_norm(
    ea0: &Vector3<f64>,
    ea1: &Vector3<f64>,
    eb0: &Vector3<f64>,
    eb1: &Vector3<f64>,
) -> f64 {
    (ea1 - ea0).cross(&(eb1 - eb0)).norm_squared()
}

/// m(x) = (2 − x/ε)(x/ε) for x < ε, else 1 (dimensionless).
pub fn mollifier(x: f64, eps: f64) -> f64 {
    if x < eps {
        let ratio = x / eps;
        (2.0 - ratio) * ratio
    } else {
        1.0
    }
}

/// m′(x) = 2/ε − 2x/ε² for x < ε, else 0.
pub fn mollifier_first_derivative(x: f64, eps: f64) -> f64 {
    if x < eps {
        2.0 / eps - 2.0 * x / (eps * eps)
    } else {
        0.0
    }
}

/// m″(x) = −2/ε² for x < ε, else 0.
pub fn mollifier_second_derivative(x: f64, eps: f64) -> f64 {
    if x < eps {
        -2.0 / (eps * eps)
    } else {
        0.0
    }
}

/// m(x(ea0, ea1, eb0, eb1)) with threshold `eps` (from [`edge_edge_mollifier_threshold`]).
pub fn edge_edge_mollifier(
    ea0: &Vector3<f64>,
    ea1: &Vector3<f64>,
    eb0: &Vector3<f64>,
    eb1: &Vector3<f64>,
    eps: f64,
) -> f64 {
    mollifier(edge_edge_cross_squared_norm(ea0, ea1, eb0, eb1), eps)
}

/// m, ∇m and ∇²m over `[ea0, ea1, eb0, eb1]` when the mollifier is active (x < ε),
/// else `None` (m = 1 with vanishing derivatives).
///
/// With n = u × v, x = ‖n‖² has ∂x/∂n = 2n and ∂²x/∂n² = 2I, pulled back through
/// n(u, v); then ∇m = m′∇x and ∇²m = m″∇x∇xᵀ + m′∇²x.
pub(crate) fn edge_edge_mollifier_derivatives(
    ea0: &Vector3<f64>,
    ea1: &Vector3<f64>,
    eb0: &Vector3<f64>,
    eb1: &Vector3<f64>,
    eps: f64,
) -> Option<(f64, SVector<f64, 12>, SMatrix<f64, 12, 12>)> {
    let (u, v) = (ea1 - ea0, eb1 - eb0);
    let n = u.cross(&v);
    let x = n.norm_squared();
    if x >= eps {
        return None;
    }
    let jacobian = cross_product_jacobian(&u, &v);
    let x_gradient: SVector<f64, 6> = jacobian.transpose() * (2.0 * n);
    let x_hessian = 2.0 * jacobian.transpose() * jacobian + cross_product_curvature(&(2.0 * n));
    let (first, second) = (mollifier_first_derivative(x, eps), mollifier_second_derivative(x, eps));
    let local_gradient = first * x_gradient;
    let local_hessian = second * x_gradient * x_gradient.transpose() + first * x_hessian;
    Some((
        mollifier(x, eps),
        pull_back_gradient(&EDGE_VECTORS, &local_gradient),
        pull_back_hessian(&EDGE_VECTORS, &local_hessian),
    ))
}

/// ∇m over `[ea0, ea1, eb0, eb1]` (mm⁻¹); zero when x ≥ ε.
pub fn edge_edge_mollifier_gradient(
    ea0: &Vector3<f64>,
    ea1: &Vector3<f64>,
    eb0: &Vector3<f64>,
    eb1: &Vector3<f64>,
    eps: f64,
) -> SVector<f64, 12> {
    edge_edge_mollifier_derivatives(ea0, ea1, eb0, eb1, eps).map_or(SVector::zeros(), |(_, gradient, _)| gradient)
}

/// ∇²m over `[ea0, ea1, eb0, eb1]` (mm⁻²); zero when x ≥ ε.
pub fn edge_edge_mollifier_hessian(
    ea0: &Vector3<f64>,
    ea1: &Vector3<f64>,
    eb0: &Vector3<f64>,
    eb1: &Vector3<f64>,
    eps: f64,
) -> SMatrix<f64, 12, 12> {
    edge_edge_mollifier_derivatives(ea0, ea1, eb0, eb1, eps).map_or(SMatrix::zeros(), |(_, _, hessian)| hessian)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::test_support::{assert_close, fd_gradient, fd_hessian, pack, unpack, Rng};

    #[test]
    fn scalar_mollifier_is_c1_at_the_threshold_and_matches_finite_differences() {
        let eps = 0.3;
        assert_eq!(mollifier(0.0, eps), 0.0);
        assert!((mollifier(eps * (1.0 - 1e-12), eps) - 1.0).abs() < 1e-11);
        assert!(mollifier_first_derivative(eps * (1.0 - 1e-12), eps).abs() < 1e-10);
        assert_eq!(mollifier(2.0 * eps, eps), 1.0);
        for i in 1..30 {
            let (x, h) = (eps * i as f64 / 31.0, 1e-7);
            let first = (mollifier(x + h, eps) - mollifier(x - h, eps)) / (2.0 * h);
            let second = (mollifier_first_derivative(x + h, eps) - mollifier_first_derivative(x - h, eps)) / (2.0 * h);
            assert!((first - mollifier_first_derivative(x, eps)).abs() < 1e-6);
            assert!((second - mollifier_second_derivative(x, eps)).abs() < 1e-4);
        }
    }

    #[test]
    fn vertex_derivatives_match_finite_differences_when_active() {
        let mut rng = Rng::new(31);
        for _ in 0..30 {
            let [ea0, ea1, eb0, _] = rng.points(-1.0, 1.0);
            // Nearly parallel edges: the mollifier is active.
            let eb1 = eb0 + (ea1 - ea0) * rng.uniform(0.5, 1.5) + (ea1 - ea0).norm() * rng.vector(-0.01, 0.01);
            let x = [ea0, ea1, eb0, eb1];
            let eps = edge_edge_mollifier_threshold(&ea0, &ea1, &eb0, &eb1);
            assert!(edge_edge_cross_squared_norm(&ea0, &ea1, &eb0, &eb1) < eps, "test case must be active");
            let f = |q: &SVector<f64, 12>| {
                let [a0, a1, b0, b1] = unpack(q);
                edge_edge_mollifier(&a0, &a1, &b0, &b1, eps)
            };
            let g = |q: &SVector<f64, 12>| {
                let [a0, a1, b0, b1] = unpack(q);
                edge_edge_mollifier_gradient(&a0, &a1, &b0, &b1, eps)
            };
            let q = pack(&x);
            let hessian = edge_edge_mollifier_hessian(&ea0, &ea1, &eb0, &eb1, eps);
            assert_close(&g(&q), &fd_gradient(f, &q, 1e-7), 1e-6, "gradient");
            assert_close(&hessian, &fd_hessian(g, &q, 1e-7), 1e-5, "hessian");
        }
    }

    #[test]
    fn inactive_for_crossing_edges() {
        let (ea0, ea1) = (Vector3::new(0.0, 0.0, 0.0), Vector3::new(1.0, 0.0, 0.0));
        let (eb0, eb1) = (Vector3::new(0.0, 0.0, 1.0), Vector3::new(0.0, 1.0, 1.0));
        let eps = edge_edge_mollifier_threshold(&ea0, &ea1, &eb0, &eb1);
        assert_eq!(eps, 1e-3);
        assert_eq!(edge_edge_mollifier(&ea0, &ea1, &eb0, &eb1, eps), 1.0);
        assert_eq!(edge_edge_mollifier_gradient(&ea0, &ea1, &eb0, &eb1, eps).norm(), 0.0);
        assert_eq!(edge_edge_mollifier_hessian(&ea0, &ea1, &eb0, &eb1, eps).norm(), 0.0);
    }
}
