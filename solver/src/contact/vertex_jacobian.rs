//! Mapping derivatives taken with respect to a few local variables (vertex
//! differences, or a subset of a pair's vertices) to the pair's four vertices.

use nalgebra::{SMatrix, SVector};

/// The Jacobian of variables that are linear combinations of vertices:
/// variable `i` = Σⱼ `coefficients[i][j]` · vertex `j`, each a 3-vector, so the
/// result is `coefficients ⊗ I₃` (R = 3·BR rows, C = 3·BC columns).
pub(crate) fn block_jacobian<const R: usize, const C: usize, const BR: usize, const BC: usize>(
    coefficients: &[[f64; BC]; BR],
) -> SMatrix<f64, R, C> {
    const { assert!(R == 3 * BR && C == 3 * BC) };
    SMatrix::<f64, R, C>::from_fn(|row, column| {
        if row % 3 == column % 3 {
            coefficients[row / 3][column / 3]
        } else {
            0.0
        }
    })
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
            hessian
                .fixed_view_mut::<3, 3>(3 * row, 3 * column)
                .copy_from(&local.fixed_view::<3, 3>(3 * a, 3 * b));
        }
    }
    hessian
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn block_jacobian_applies_coefficients_per_coordinate() {
        let jacobian: SMatrix<f64, 6, 9> = block_jacobian(&[[1.0, -1.0, 0.0], [0.0, -1.0, 1.0]]);
        let x = SVector::<f64, 9>::from_fn(|i, _| (i * i) as f64);
        let y = jacobian * x;
        for c in 0..3 {
            assert_eq!(y[c], x[c] - x[3 + c]);
            assert_eq!(y[3 + c], x[6 + c] - x[3 + c]);
        }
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
