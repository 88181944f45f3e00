//! Leaving a saddle. Newton factors PSD-projected Hessians, which have no negative curvature,
//! so a state where the gradient vanishes ends the solve whether it is a minimum or a saddle.
//! A bending stop must be a minimum: at a saddle the energy still decreases along some
//! direction, and the patch has not been stopped by contact. The unprojected Hessian tells the
//! two apart; along its most negative direction a short certified step lowers the energy, and
//! the solve goes on from there.

use crate::newton::Objective;
use nalgebra::{DMatrix, DVector};

/// Lowest eigenvalue (N·mm, of the Hessian in the dof-scale metric: energy per squared mm of
/// scaled step) below which a stationary state counts as a saddle. The uniaxial stops of the
/// built-in materials have their lowest at −4e-7 to 0.13 in this metric; the saddle of the
/// ring lattice's fixture at 90° −14.
const SADDLE_CURVATURE: f64 = -1e-3;

/// Longest scaled step (mm) along the escape direction; it is halved until CCD certifies it
/// and it lowers the energy.
const ESCAPE_STEP: f64 = 0.05;

/// Halvings of the escape step before giving up on a direction.
const ESCAPE_HALVINGS: usize = 10;

/// A state of lower energy than `q`, reached by a certified straight step from it along the
/// most negative curvature of `objective`'s unprojected Hessian over its free dofs, when that
/// curvature is below [`SADDLE_CURVATURE`]; `None` at a minimum (or when the objective has no
/// unprojected Hessian, or no step along either sign lowers the energy).
pub(super) fn escape(objective: &mut dyn Objective, q: &DVector<f64>) -> Option<DVector<f64>> {
    let hessian = objective.unprojected_hessian(q)?;
    let fixed = objective.fixed();
    let scales = objective.dof_scales();
    let free: Vec<usize> = (0..q.len()).filter(|&i| !fixed[i]).collect();
    // In the scaled dofs x = q / s the Hessian is S·H·S, with eigenvalues in one unit.
    let scaled = DMatrix::from_fn(free.len(), free.len(), |i, j| {
        hessian[(free[i], free[j])] * scales[free[i]] * scales[free[j]]
    });
    let eigen = scaled.symmetric_eigen();
    let (lowest, curvature) = eigen.eigenvalues.iter().copied().enumerate().min_by(|a, b| a.1.total_cmp(&b.1))?;
    if curvature >= SADDLE_CURVATURE {
        return None;
    }
    let eigenvector = eigen.eigenvectors.column(lowest);
    let mut direction = DVector::zeros(q.len());
    for (row, &dof) in free.iter().enumerate() {
        direction[dof] = eigenvector[row] * scales[dof];
    }
    // The largest scaled component of the direction.
    let largest = eigenvector.amax();
    let energy = objective.energy(q);
    let mut best: Option<(f64, DVector<f64>)> = None;
    for sign in [1.0, -1.0] {
        let mut length = sign * ESCAPE_STEP / largest;
        for _ in 0..ESCAPE_HALVINGS {
            let step = &direction * length;
            if objective.max_step(q, &step) >= 1.0 {
                let trial = q + &step;
                let trial_energy = objective.energy(&trial);
                if trial_energy < energy {
                    if best.as_ref().is_none_or(|(lower, _)| trial_energy < *lower) {
                        best = Some((trial_energy, trial));
                    }
                    break;
                }
            }
            length *= 0.5;
        }
    }
    best.map(|(_, state)| state)
}
