//! Mapping derivatives taken with respect to a few local variables (vertex
//! differences, or a subset of a pair's vertices) to the pair's four vertices.

use nalgebra::{SMatrix, SVector};

/// Pulls a gradient over variables yᵢ = Σⱼ cᵢⱼ xⱼ (3-vectors: vertex differences)
/// back to the vertices: ∂f/∂xⱼ = Σᵢ cᵢⱼ ∂f/∂yᵢ. Skips zero coefficients, so it is
/// cheaper than multiplying by the dense Jacobian c ⊗ I₃.
pub(crate) fn pull_back_gradient<const NY: usize, const NX: usize, const BY: usize, const BX: usize>(
    coefficients: &[[f64; BX]; BY],
    local: &SVector<f64, NY>,
) -> SVector<f64, NX> {
    const { assert!(NY == 3 * BY && NX == 3 * BX) };
    let mut gradient = SVector::<f64, NX>::zeros();
    for (i, row) in coefficients.iter().enumerate() {
        for (j, &c) in row.iter().enumerate() {
            if c != 0.0 {
                let mut block = gradient.fixed_rows_mut::<3>(3 * j);
                block += c * local.fixed_rows::<3>(3 * i);
            }
        }
    }
    gradient
}

/// Pulls a Hessian over the same variables back to the vertices:
/// ∂²f/∂xⱼ∂xₖ = Σᵢ Σₗ cᵢⱼ cₗₖ ∂²f/∂yᵢ∂yₗ (the product Jᵀ H J, skipping zeros).
pub(crate) fn pull_back_hessian<const NY: usize, const NX: usize, const BY: usize, const BX: usize>(
    coefficients: &[[f64; BX]; BY],
    local: &SMatrix<f64, NY, NY>,
) -> SMatrix<f64, NX, NX> {
    const { assert!(NY == 3 * BY && NX == 3 * BX) };
    let mut hessian = SMatrix::<f64, NX, NX>::zeros();
    for (i, row_i) in coefficients.iter().enumerate() {
        for (l, row_l) in coefficients.iter().enumerate() {
            let local_block = local.fixed_view::<3, 3>(3 * i, 3 * l);
            for (j, &c_ij) in row_i.iter().enumerate().filter(|(_, c)| **c != 0.0) {
                for (k, &c_lk) in row_l.iter().enumerate().filter(|(_, c)| **c != 0.0) {
                    let mut block = hessian.fixed_view_mut::<3, 3>(3 * j, 3 * k);
                    block += (c_ij * c_lk) * local_block;
                }
            }
        }
    }
    hessian
}

/// Places the gradient over K of the pair's vertices (local order) into the
/// 12-vector over all four: local vertex `k` is pair vertex `slots[k]`.
pub(crate) fn scatter_gradient<const N: usize, const K: usize>(
    local: &SVector<f64, N>,
    slots: [usize; K],
) -> SVector<f64, 12> {
    const { assert!(N == 3 * K) };
    let mut gradient = SVector::<f64, 12>::zeros();
    for (k, &slot) in slots.iter().enumerate() {
        gradient.fixed_rows_mut::<3>(3 * slot).copy_from(&local.fixed_rows::<3>(3 * k));
    }
    gradient
}

/// Places a Hessian over K of the pair's vertices into the 12×12 matrix over all
/// four, with the same slot convention as [`scatter_gradient`].
pub(crate) fn scatter_hessian<const N: usize, const K: usize>(
    local: &SMatrix<f64, N, N>,
    slots: [usize; K],
) -> SMatrix<f64, 12, 12> {
    const { assert!(N == 3 * K) };
    let mut hessian = SMatrix::<f64, 12, 12>::zeros();
    for (a, &row) in slots.iter().enumerate() {
        for (b, &column) in slots.iter().enumerate() {
            hessian.fixed_view_mut::<3, 3>(3 * row, 3 * column).copy_from(&local.fixed_view::<3, 3>(3 * a, 3 * b));
        }
    }
    hessian
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The dense Jacobian c ⊗ I₃, as a reference for the pull-backs.
    fn dense_jacobian<const NY: usize, const NX: usize>(coefficients: &[[f64; 4]; 3]) -> SMatrix<f64, NY, NX> {
        SMatrix::<f64, NY, NX>::from_fn(|r, c| if r % 3 == c % 3 { coefficients[r / 3][c / 3] } else { 0.0 })
    }

    #[test]
    fn pull_backs_equal_dense_jacobian_products() {
        let coefficients = [[-1.0, 0.0, 1.0, 0.0], [-1.0, 1.0, 0.0, 0.0], [0.0, 0.0, -2.0, 1.0]];
        let jacobian: SMatrix<f64, 9, 12> = dense_jacobian(&coefficients);
        let local_gradient = SVector::<f64, 9>::from_fn(|i, _| (i as f64).sin());
        let local_hessian = SMatrix::<f64, 9, 9>::from_fn(|i, j| ((i * 9 + j) as f64).cos());
        let gradient: SVector<f64, 12> = pull_back_gradient(&coefficients, &local_gradient);
        let hessian: SMatrix<f64, 12, 12> = pull_back_hessian(&coefficients, &local_hessian);
        assert!((gradient - jacobian.transpose() * local_gradient).norm() < 1e-14);
        assert!((hessian - jacobian.transpose() * local_hessian * jacobian).norm() < 1e-13);
    }

    #[test]
    fn scatter_places_blocks_at_slots() {
        let local = SVector::<f64, 6>::from_fn(|i, _| i as f64 + 1.0);
        let gradient = scatter_gradient(&local, [3, 1]);
        assert_eq!(gradient.fixed_rows::<3>(9), local.fixed_rows::<3>(0));
        assert_eq!(gradient.fixed_rows::<3>(3), local.fixed_rows::<3>(3));
        assert_eq!(gradient.fixed_rows::<3>(0).norm() + gradient.fixed_rows::<3>(6).norm(), 0.0);
        let local_hessian = SMatrix::<f64, 6, 6>::from_fn(|i, j| (10 * i + j) as f64);
        let hessian = scatter_hessian(&local_hessian, [3, 1]);
        assert_eq!(hessian[(9, 4)], local_hessian[(0, 4)]);
        assert_eq!(hessian[(5, 11)], local_hessian[(5, 2)]);
        assert_eq!(hessian.sum(), local_hessian.sum());
    }
}
