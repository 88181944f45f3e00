//! Orthogonality potential of an affine body (Lan et al. 2022, eq. 5):
//! `E = κ·V·‖AᵀA − I‖²_F`, which keeps the linear part `A` a rotation.

use nalgebra::{Matrix3, SMatrix, SVector};

/// Energy, gradient and Hessian of the orthogonality potential with respect to the
/// 9 entries of `A` ordered as columns `[a1, a2, a3]` (the last 9 body dofs).
///
/// `stiffness_volume` is `κ·V` (N/mm² · mm³ = N·mm).
pub fn orthogonality_potential(a: &Matrix3<f64>, stiffness_volume: f64) -> (f64, SVector<f64, 9>, SMatrix<f64, 9, 9>) {
    let cols = [a.column(0).into_owned(), a.column(1).into_owned(), a.column(2).into_owned()];
    // G_ij = a_i·a_j − δ_ij, the deviation of AᵀA from the identity.
    let mut g = Matrix3::zeros();
    for i in 0..3 {
        for j in 0..3 {
            g[(i, j)] = cols[i].dot(&cols[j]) - if i == j { 1.0 } else { 0.0 };
        }
    }
    let energy = stiffness_volume * g.norm_squared();
    // ∂E/∂a_k = 4κV Σ_j G_kj a_j
    let mut gradient = SVector::<f64, 9>::zeros();
    for k in 0..3 {
        let mut gk = nalgebra::Vector3::zeros();
        for j in 0..3 {
            gk += g[(k, j)] * cols[j];
        }
        gradient.fixed_rows_mut::<3>(3 * k).copy_from(&(4.0 * stiffness_volume * gk));
    }
    // ∂²E/∂a_k∂a_l = 4κV [δ_kl Σ_j a_j a_jᵀ + a_l a_kᵀ + G_kl I]
    let sum_outer = a * a.transpose();
    let mut hessian = SMatrix::<f64, 9, 9>::zeros();
    for k in 0..3 {
        for l in 0..3 {
            let mut block = cols[l] * cols[k].transpose() + g[(k, l)] * Matrix3::identity();
            if k == l {
                block += sum_outer;
            }
            hessian.fixed_view_mut::<3, 3>(3 * k, 3 * l).copy_from(&(4.0 * stiffness_volume * block));
        }
    }
    (energy, gradient, hessian)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn from_vec(v: &SVector<f64, 9>) -> Matrix3<f64> {
        Matrix3::from_column_slice(v.as_slice())
    }

    #[test]
    fn vanishes_on_rotations() {
        let r = nalgebra::Rotation3::from_axis_angle(&nalgebra::Vector3::y_axis(), 0.7).into_inner();
        let (e, g, _) = orthogonality_potential(&r, 3.0);
        assert!(e.abs() < 1e-24 && g.norm() < 1e-12);
    }

    #[test]
    fn gradient_and_hessian_match_finite_differences() {
        let a0 = Matrix3::new(1.1, 0.2, -0.1, 0.05, 0.9, 0.3, -0.2, 0.1, 1.05);
        let kv = 2.5;
        let x0 = SVector::<f64, 9>::from_column_slice(a0.as_slice());
        let (_, g, h) = orthogonality_potential(&a0, kv);
        let step = 1e-6;
        for i in 0..9 {
            let mut xp = x0;
            let mut xm = x0;
            xp[i] += step;
            xm[i] -= step;
            let (ep, gp, _) = orthogonality_potential(&from_vec(&xp), kv);
            let (em, gm, _) = orthogonality_potential(&from_vec(&xm), kv);
            let fd = (ep - em) / (2.0 * step);
            assert!((fd - g[i]).abs() < 1e-6 * (1.0 + g[i].abs()), "grad {i}: {fd} vs {}", g[i]);
            let fd_col = (gp - gm) / (2.0 * step);
            for j in 0..9 {
                assert!((fd_col[j] - h[(j, i)]).abs() < 1e-5 * (1.0 + h[(j, i)].abs()), "hess {j},{i}");
            }
        }
    }
}
