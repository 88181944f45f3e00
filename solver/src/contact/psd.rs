//! Projection of a symmetric matrix to the nearest (Frobenius norm) positive
//! semi-definite matrix by clamping negative eigenvalues to zero (Higham 1988; the
//! per-contact Hessian projection of Li et al. 2020, §4.4).

use super::vertex_jacobian::scatter_hessian;
use nalgebra::allocator::Allocator;
use nalgebra::{DefaultAllocator, DimDiff, DimSub, OMatrix, SMatrix, SymmetricEigen, U1};

/// Iteration cap of the symmetric eigen-solver; it converges in a few sweeps for
/// finite input.
const MAX_EIGEN_ITERATIONS: usize = 1000;

/// The nearest PSD matrix to the symmetric matrix `m` (only its lower triangle is
/// read): V max(Λ, 0) Vᵀ. A matrix that is already PSD is returned unchanged,
/// bit for bit. Non-finite input has no nearest PSD matrix and is returned as is.
/// Works on stack-allocated `SMatrix<f64, N, N>` without heap allocation.
pub fn project_to_psd<D>(m: &OMatrix<f64, D, D>) -> OMatrix<f64, D, D>
where
    D: DimSub<U1>,
    DefaultAllocator: Allocator<D, D> + Allocator<D> + Allocator<DimDiff<D, U1>>,
{
    if !m.iter().all(|value| value.is_finite()) {
        return m.clone();
    }
    let Some(mut eigen) = SymmetricEigen::try_new(m.clone(), f64::EPSILON, MAX_EIGEN_ITERATIONS) else {
        return m.clone();
    };
    if eigen.eigenvalues.iter().all(|&lambda| lambda >= 0.0) {
        return m.clone();
    }
    eigen.eigenvalues.apply(|lambda| *lambda = lambda.max(0.0));
    eigen.recompose()
}

/// [`project_to_psd`] of a pair Hessian over four vertices (12×12), solving only
/// the eigenproblem of the vertices it involves: rows and columns that are exactly
/// zero stay zero in the nearest PSD matrix, so a point–point (6×6) or
/// point–line (9×9) Hessian needs a smaller decomposition. Same result as
/// `project_to_psd(h)` up to rounding.
pub fn project_pair_hessian_to_psd(h: &SMatrix<f64, 12, 12>) -> SMatrix<f64, 12, 12> {
    let mut involved = [0usize; 4];
    let mut count = 0;
    for vertex in 0..4 {
        if h.fixed_rows::<3>(3 * vertex).iter().any(|&value| value != 0.0) {
            involved[count] = vertex;
            count += 1;
        }
    }
    match count {
        0 => *h,
        1 => {
            let vertices = [involved[0]];
            scatter_hessian(&project_to_psd(&gather::<3, 1>(h, vertices)), vertices)
        }
        2 => {
            let vertices = [involved[0], involved[1]];
            scatter_hessian(&project_to_psd(&gather::<6, 2>(h, vertices)), vertices)
        }
        3 => {
            let vertices = [involved[0], involved[1], involved[2]];
            scatter_hessian(&project_to_psd(&gather::<9, 3>(h, vertices)), vertices)
        }
        _ => project_to_psd(h),
    }
}

/// The principal submatrix of `h` over the given vertices (3 rows each).
fn gather<const N: usize, const K: usize>(h: &SMatrix<f64, 12, 12>, vertices: [usize; K]) -> SMatrix<f64, N, N> {
    const { assert!(N == 3 * K) };
    let index = |local: usize| 3 * vertices[local / 3] + local % 3;
    SMatrix::<f64, N, N>::from_fn(|row, column| h[(index(row), index(column))])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::test_support::Rng;
    use nalgebra::SMatrix;

    fn random_matrix(rng: &mut Rng) -> SMatrix<f64, 12, 12> {
        SMatrix::<f64, 12, 12>::from_fn(|_, _| rng.uniform(-1.0, 1.0))
    }

    #[test]
    fn psd_input_is_returned_unchanged() {
        let mut rng = Rng::new(41);
        for _ in 0..20 {
            let a = random_matrix(&mut rng);
            let m = a.transpose() * a;
            assert_eq!(project_to_psd(&m), m);
        }
    }

    #[test]
    fn projection_is_psd_and_removes_exactly_the_negative_spectrum() {
        let mut rng = Rng::new(42);
        for _ in 0..20 {
            let a = random_matrix(&mut rng);
            let m = a + a.transpose();
            let projected = project_to_psd(&m);
            assert!((projected - projected.transpose()).norm() < 1e-12, "not symmetric");
            let spectrum = projected.symmetric_eigenvalues();
            assert!(spectrum.min() > -1e-10 * m.norm(), "eigenvalue {} is negative", spectrum.min());
            // Nearest in Frobenius norm: ‖M − P‖² = Σ of squared negative eigenvalues of M.
            let negative: f64 = m.symmetric_eigenvalues().iter().filter(|&&l| l < 0.0).map(|l| l * l).sum();
            assert!(((m - projected).norm_squared() - negative).abs() < 1e-9 * negative.max(1.0));
        }
    }

    #[test]
    fn pair_projection_on_involved_vertices_equals_full_projection() {
        let mut rng = Rng::new(43);
        for slots in [vec![0, 2], vec![3, 0, 1], vec![1], vec![0, 1, 2, 3]] {
            let a = random_matrix(&mut rng);
            let mut h = a + a.transpose();
            for vertex in (0..4).filter(|v| !slots.contains(v)) {
                h.fixed_rows_mut::<3>(3 * vertex).fill(0.0);
                h.fixed_columns_mut::<3>(3 * vertex).fill(0.0);
            }
            let (fast, full) = (project_pair_hessian_to_psd(&h), project_to_psd(&h));
            assert!((fast - full).norm() < 1e-10 * h.norm(), "vertices {slots:?}");
            assert!(fast.symmetric_eigenvalues().min() > -1e-10 * h.norm());
        }
        assert_eq!(project_pair_hessian_to_psd(&SMatrix::zeros()), SMatrix::<f64, 12, 12>::zeros());
    }

    #[test]
    fn works_for_other_sizes() {
        let m = SMatrix::<f64, 2, 2>::new(1.0, 2.0, 2.0, 1.0); // eigenvalues 3 and −1
        let expected = SMatrix::<f64, 2, 2>::new(1.5, 1.5, 1.5, 1.5);
        assert!((project_to_psd(&m) - expected).norm() < 1e-12);
    }
}
