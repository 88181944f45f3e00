//! Point–point squared distance d = ‖p − q‖² (IPC Toolkit `point_point`), with its
//! gradient and Hessian in the vertex order `[p, q]`.

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

/// Squared distance ‖p − q‖² (mm²).
pub fn point_point_distance(p: &Vector3<f64>, q: &Vector3<f64>) -> f64 {
    (p - q).norm_squared()
}

/// ∇d = [2(p − q), −2(p − q)] (mm), order `[p, q]`.
pub fn point_point_distance_gradient(p: &Vector3<f64>, q: &Vector3<f64>) -> SVector<f64, 6> {
    let g = 2.0 * (p - q);
    SVector::<f64, 6>::from_fn(|i, _| if i < 3 { g[i] } else { -g[i - 3] })
}

/// ∇²d = 2 [[I, −I], [−I, I]] (dimensionless, constant), order `[p, q]`.
pub fn point_point_distance_hessian() -> SMatrix<f64, 6, 6> {
    let mut hessian = SMatrix::<f64, 6, 6>::zeros();
    let identity = Matrix3::<f64>::identity() * 2.0;
    hessian.fixed_view_mut::<3, 3>(0, 0).copy_from(&identity);
    hessian.fixed_view_mut::<3, 3>(3, 3).copy_from(&identity);
    hessian.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-identity));
    hessian.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-identity));
    hessian
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::test_support::{assert_close, fd_gradient, fd_hessian, Rng};

    fn split(x: &SVector<f64, 6>) -> (Vector3<f64>, Vector3<f64>) {
        (x.fixed_rows::<3>(0).into_owned(), x.fixed_rows::<3>(3).into_owned())
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let mut rng = Rng::new(1);
        for _ in 0..20 {
            let x = SVector::<f64, 6>::from_fn(|_, _| rng.uniform(-1.0, 1.0));
            let f = |x: &SVector<f64, 6>| {
                let (p, q) = split(x);
                point_point_distance(&p, &q)
            };
            let g = |x: &SVector<f64, 6>| {
                let (p, q) = split(x);
                point_point_distance_gradient(&p, &q)
            };
            assert_close(&g(&x), &fd_gradient(f, &x, 1e-6), 1e-8, "gradient");
            assert_close(&point_point_distance_hessian(), &fd_hessian(g, &x, 1e-6), 1e-8, "hessian");
        }
    }

    #[test]
    fn distance_is_exact() {
        let d = point_point_distance(&Vector3::new(1.0, 2.0, 3.0), &Vector3::new(4.0, 6.0, 3.0));
        assert_eq!(d, 25.0);
    }
}
