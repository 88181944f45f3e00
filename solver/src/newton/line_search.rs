//! The line search of [`super::minimize`]: backtracking by halves along the Newton step,
//! never beyond the fraction of it the objective certifies intersection-free.

use super::{NewtonSettings, Objective};
use nalgebra::DVector;

/// A point the line search accepted.
pub(super) struct Accepted {
    /// The new state.
    pub q: DVector<f64>,
    /// Its energy (N·mm).
    pub energy: f64,
    /// The fraction of the Newton step it was reached with.
    pub alpha: f64,
    /// Whether it is the retracted point of its trial.
    pub retracted: bool,
}

/// Searches along `step` from `q` (whose energy is `energy`, `descent = g·d < 0`) for a point
/// meeting the Armijo condition `E ≤ energy + armijo·α·descent`, halving the fraction α from
/// `ccd_fraction`, the largest the objective certifies ([`Objective::max_step`]): every trial
/// then lies on the certified, intersection-free path, and only a retraction needs its own
/// certificate. `None` once α falls to `settings.min_step` without such a decrease.
pub(super) fn line_search(
    objective: &mut dyn Objective,
    q: &DVector<f64>,
    energy: f64,
    step: &DVector<f64>,
    descent: f64,
    ccd_fraction: f64,
    settings: &NewtonSettings,
) -> Option<Accepted> {
    let mut alpha = ccd_fraction;
    while alpha > settings.min_step {
        let mut trial = q + alpha * step;
        let mut trial_energy = objective.energy(&trial);
        let mut retracted = false;
        // Keep the retracted point only where it is certified and lower: far from a
        // minimum it allows large rotations, near one the plain Newton iterate is better.
        if let Some(retraction) = objective.retract(&trial) {
            if objective.max_step(&trial, &(&retraction - &trial)) >= 1.0 {
                let retraction_energy = objective.energy(&retraction);
                if retraction_energy < trial_energy {
                    (trial, trial_energy) = (retraction, retraction_energy);
                    retracted = true;
                }
            }
        }
        if trial_energy <= energy + settings.armijo * alpha * descent {
            return Some(Accepted { q: trial, energy: trial_energy, alpha, retracted });
        }
        alpha *= 0.5;
    }
    None
}
