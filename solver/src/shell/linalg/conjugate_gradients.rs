//! Preconditioned conjugate gradients (Saad 2003, "Iterative Methods for Sparse
//! Linear Systems", Alg. 9.1) for a symmetric positive definite matrix given
//! by its product. The sparse system uses it to bring the step of a
//! single-precision Cholesky factorization to double-precision accuracy: with
//! the factor of the same matrix as preconditioner, a few iterations suffice.

/// Why conjugate gradients stopped without a solution.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CgFailure {
    /// A direction of non-positive (or non-finite) curvature: the matrix or the
    /// preconditioner is not positive definite to working precision.
    Breakdown,
    /// The iteration limit came before the tolerance.
    NotConverged,
}

/// Solves `A y = rhs` to a relative residual `‖rhs − A y‖ ≤ tolerance·‖rhs‖`
/// within `max_iterations` products with A. `multiply(x, out)` sets
/// `out = A x`; `precondition(r)` replaces `r` by `M⁻¹ r` for a symmetric
/// positive definite `M ≈ A`. Returns the solution and the iterations taken.
pub fn preconditioned_conjugate_gradients(
    mut multiply: impl FnMut(&[f64], &mut [f64]),
    mut precondition: impl FnMut(&mut [f64]),
    rhs: &[f64],
    tolerance: f64,
    max_iterations: usize,
) -> Result<(Vec<f64>, usize), CgFailure> {
    let n = rhs.len();
    let target = tolerance * norm(rhs);
    let mut solution = vec![0.0; n];
    if target == 0.0 {
        return Ok((solution, 0));
    }
    let mut residual = rhs.to_vec();
    let mut preconditioned = residual.clone();
    precondition(&mut preconditioned);
    let mut direction = preconditioned.clone();
    let mut product = vec![0.0; n];
    let mut residual_dot = dot(&residual, &preconditioned);
    for iteration in 1..=max_iterations {
        multiply(&direction, &mut product);
        let curvature = dot(&direction, &product);
        if !(curvature > 0.0 && curvature.is_finite()) {
            return Err(CgFailure::Breakdown);
        }
        let length = residual_dot / curvature;
        for i in 0..n {
            solution[i] += length * direction[i];
            residual[i] -= length * product[i];
        }
        if norm(&residual) <= target {
            return Ok((solution, iteration));
        }
        preconditioned.copy_from_slice(&residual);
        precondition(&mut preconditioned);
        let next_dot = dot(&residual, &preconditioned);
        if !(next_dot > 0.0 && next_dot.is_finite()) {
            return Err(CgFailure::Breakdown);
        }
        let beta = next_dot / residual_dot;
        residual_dot = next_dot;
        for (d, z) in direction.iter_mut().zip(&preconditioned) {
            *d = z + beta * *d;
        }
    }
    Err(CgFailure::NotConverged)
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn norm(a: &[f64]) -> f64 {
    dot(a, a).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};

    /// A symmetric positive definite 12 × 12 matrix with eigenvalues 1 … 10⁴.
    fn spd() -> DMatrix<f64> {
        let q = DMatrix::from_fn(12, 12, |i, j| ((i * 7 + j * 3) % 11) as f64 - 5.0 + if i == j { 20.0 } else { 0.0 })
            .qr()
            .q();
        let eigenvalues = DVector::from_fn(12, |i, _| 10f64.powf(4.0 * i as f64 / 11.0));
        &q * DMatrix::from_diagonal(&eigenvalues) * q.transpose()
    }

    fn multiply_by(a: &DMatrix<f64>) -> impl FnMut(&[f64], &mut [f64]) + '_ {
        move |x, out| out.copy_from_slice((a * DVector::from_column_slice(x)).as_slice())
    }

    #[test]
    fn an_exact_preconditioner_solves_in_one_iteration() {
        let a = spd();
        let inverse = a.clone().cholesky().unwrap();
        let rhs: Vec<f64> = (0..12).map(|i| (i as f64).sin()).collect();
        let (y, iterations) = preconditioned_conjugate_gradients(
            multiply_by(&a),
            |r| r.copy_from_slice(inverse.solve(&DVector::from_column_slice(r)).as_slice()),
            &rhs,
            1e-12,
            5,
        )
        .unwrap();
        assert_eq!(iterations, 1);
        let residual = &a * DVector::from_column_slice(&y) - DVector::from_column_slice(&rhs);
        assert!(residual.norm() <= 1e-12 * DVector::from_column_slice(&rhs).norm());
    }

    #[test]
    fn without_preconditioning_it_meets_the_tolerance_within_the_dimension_or_reports_the_limit() {
        let a = spd();
        let rhs: Vec<f64> = (0..12).map(|i| 1.0 + i as f64).collect();
        let (y, iterations) = preconditioned_conjugate_gradients(multiply_by(&a), |_| {}, &rhs, 1e-9, 40).unwrap();
        let residual = &a * DVector::from_column_slice(&y) - DVector::from_column_slice(&rhs);
        assert!(residual.norm() <= 1e-9 * DVector::from_column_slice(&rhs).norm());
        // Round-off stretches the exact-arithmetic bound of 12 a little at κ = 10⁴.
        assert!(iterations > 3 && iterations <= 20, "{iterations}");
        let too_few = preconditioned_conjugate_gradients(multiply_by(&a), |_| {}, &rhs, 1e-9, 3);
        assert_eq!(too_few, Err(CgFailure::NotConverged));
    }

    #[test]
    fn an_indefinite_matrix_is_a_breakdown() {
        let a = DMatrix::from_diagonal(&DVector::from_vec(vec![1.0, -1.0, 2.0]));
        let result = preconditioned_conjugate_gradients(multiply_by(&a), |_| {}, &[0.0, 1.0, 0.0], 1e-10, 10);
        assert_eq!(result, Err(CgFailure::Breakdown));
        let zero = preconditioned_conjugate_gradients(multiply_by(&a), |_| {}, &[0.0; 3], 1e-10, 10).unwrap();
        assert_eq!(zero, (vec![0.0; 3], 0));
    }
}
