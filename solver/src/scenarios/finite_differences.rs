//! Central-difference checks of the scenario energies' derivatives (tests only).

use nalgebra::{DMatrix, DVector};

/// An energy at `q`, its gradient and Hessian added into the buffers when given.
pub(crate) type Energy<'a> = dyn Fn(&DVector<f64>, Option<(&mut DVector<f64>, &mut DMatrix<f64>)>) -> f64 + 'a;

/// The gradient of `energy` at `q`.
fn gradient(energy: &Energy, q: &DVector<f64>) -> DVector<f64> {
    let n = q.len();
    let (mut g, mut h) = (DVector::zeros(n), DMatrix::zeros(n, n));
    energy(q, Some((&mut g, &mut h)));
    g
}

/// Asserts that the gradient and Hessian `energy` adds at `q` match central differences of its
/// value and of its gradient (step 1e-6; relative tolerances 1e-5 and 1e-4 above a unit floor),
/// and that it gives the same value with and without derivatives; `what` names the failure.
/// Returns the gradient, for the caller to check the point is not stationary.
pub(crate) fn assert_derivatives_match(energy: &Energy, q: &DVector<f64>, what: &str) -> DVector<f64> {
    let n = q.len();
    let (mut g, mut h) = (DVector::zeros(n), DMatrix::zeros(n, n));
    let value = energy(q, Some((&mut g, &mut h)));
    assert!((value - energy(q, None)).abs() <= 1e-9 * (1.0 + value.abs()), "{what}: the energy paths differ");
    let step = 1e-6;
    for i in 0..n {
        let (mut plus, mut minus) = (q.clone(), q.clone());
        plus[i] += step;
        minus[i] -= step;
        let fd = (energy(&plus, None) - energy(&minus, None)) / (2.0 * step);
        assert!((fd - g[i]).abs() <= 1e-5 * (1.0 + g[i].abs()), "{what}: gradient {i}: {fd} vs {}", g[i]);
        let column = (gradient(energy, &plus) - gradient(energy, &minus)) / (2.0 * step);
        for j in 0..n {
            assert!(
                (column[j] - h[(j, i)]).abs() <= 1e-4 * (1.0 + h[(j, i)].abs()),
                "{what}: hessian {j},{i}: {} vs {}",
                column[j],
                h[(j, i)]
            );
        }
    }
    g
}
