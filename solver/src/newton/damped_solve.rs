//! The damped Newton system `(H + μ·diag(m)) d = −g`, by a dense Cholesky factorization.
//!
//! faer's blocked factorization: on a bending patch of 25 bodies (352 dofs) it takes about a
//! third of the time of nalgebra's column-by-column one (`dim bench native` times both). It
//! runs on the calling thread (`Par::Seq`): a characterization already keeps every core busy
//! with one probe each.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::{cholesky_in_place, cholesky_in_place_scratch};
use faer::linalg::triangular_solve::{solve_lower_triangular_in_place, solve_upper_triangular_in_place};
use faer::{Mat, Par};
use nalgebra::{DMatrix, DVector};

/// Solves `(H + μ·diag(m)) d = −g` for the damping μ, adding a growing shift to the diagonal
/// until the Cholesky factorization succeeds. H is PSD by construction but may be singular
/// (free rigid motions in the slack regime).
pub fn solve_damped(
    hessian: &DMatrix<f64>,
    gradient: &DVector<f64>,
    metric: &DVector<f64>,
    damping: f64,
) -> DVector<f64> {
    let n = gradient.len();
    let scale = (0..n).map(|i| hessian[(i, i)].abs()).fold(0.0, f64::max).max(1.0);
    // A singular H needs some shift to factor; 1e-12 of its largest pivot changes no
    // well-determined direction.
    let mut extra = 1e-12 * scale;
    let mut scratch = MemBuffer::new(cholesky_in_place_scratch::<f64>(n, Par::Seq, Default::default()));
    loop {
        let shift = |i: usize| damping * metric[i] + extra;
        let mut factor = Mat::from_fn(n, n, |i, j| if i == j { hessian[(i, j)] + shift(i) } else { hessian[(i, j)] });
        let stack = MemStack::new(&mut scratch);
        if cholesky_in_place(factor.as_mut(), Default::default(), Par::Seq, stack, Default::default()).is_ok() {
            // L Lᵀ d = −g: forward, then backward substitution (only L's lower triangle is read).
            let mut step = Mat::from_fn(n, 1, |i, _| -gradient[i]);
            solve_lower_triangular_in_place(factor.as_ref(), step.as_mut(), Par::Seq);
            solve_upper_triangular_in_place(factor.as_ref().transpose(), step.as_mut(), Par::Seq);
            return DVector::from_fn(n, |i, _| step[(i, 0)]);
        }
        extra *= 100.0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_damped_system_and_shifts_a_singular_one() {
        // A random SPD matrix: the step solves the damped system to rounding.
        let n = 40;
        let a = DMatrix::from_fn(n, n, |i, j| ((i * 7 + j * 13) % 11) as f64 - 5.0);
        let hessian = &a * a.transpose() + DMatrix::identity(n, n);
        let gradient = DVector::from_fn(n, |i, _| (i as f64 * 0.37).sin());
        let metric = DVector::from_fn(n, |i, _| 1.0 + i as f64);
        let damping = 0.3;
        let step = solve_damped(&hessian, &gradient, &metric, damping);
        let damped = &hessian + DMatrix::from_diagonal(&(damping * &metric));
        assert!((damped * &step + &gradient).norm() < 1e-9 * gradient.norm());
        // A singular PSD matrix (rank 1) still gives a finite step that descends.
        let v = DVector::from_fn(n, |i, _| i as f64);
        let singular = &v * v.transpose();
        let step = solve_damped(&singular, &gradient, &metric, 0.0);
        assert!(step.iter().all(|x| x.is_finite()));
        assert!(gradient.dot(&step) < 0.0);
    }
}
