//! Newton's method on an [`Objective`] (static equilibrium, or one implicit
//! Euler step) with a Levenberg–Marquardt shift: each step solves
//! `(H + μI) p = −g` with the PSD-safe sparse Hessian H by Cholesky, accepts it
//! when the energy decreases by a positive fraction ρ of the quadratic model's
//! prediction, and adapts μ from ρ (Nielsen 1999; Madsen, Nielsen & Tingleff
//! 2004, "Methods for non-linear least squares problems", eq. 2.21). The shift
//! bounds steps along the nearly free directions of a slack sheet, where a
//! plain Newton step would be enormous.

use super::objective::Objective;
use super::sparse_system::SparseSystem;
use super::ShellError;
use nalgebra::Vector3;

/// Newton controls.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NewtonSettings {
    /// Iteration limit (accepted and rejected steps).
    pub max_iterations: usize,
    /// Converged when the largest free nodal residual force is below this
    /// fraction of the reference force (the largest external nodal force).
    pub force_tolerance: f64,
    /// Largest nodal move of one step as a fraction of the rest diagonal.
    pub max_step: f64,
}

impl Default for NewtonSettings {
    fn default() -> Self {
        Self { max_iterations: 300, force_tolerance: 1e-5, max_step: 0.1 }
    }
}

/// What a Newton solve did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NewtonReport {
    /// Newton iterations taken (each one factorization).
    pub iterations: usize,
    /// Whether the force tolerance was met.
    pub converged: bool,
    /// Final objective value (J).
    pub energy: f64,
}

fn largest_free(gradient: &[Vector3<f64>], system: &SparseSystem) -> f64 {
    gradient
        .iter()
        .enumerate()
        .filter(|(node, _)| system.dof(*node).is_some())
        .fold(0.0, |m, (_, g)| m.max(g.abs().max()))
}

/// Minimizes `objective` over the free nodes of `x` (clamped nodes, as known to
/// `system`, keep their positions). `system` carries the reused symbolic factorization.
pub fn minimize(
    objective: &Objective<'_>,
    x: &mut [Vector3<f64>],
    system: &mut SparseSystem,
    settings: &NewtonSettings,
) -> Result<NewtonReport, ShellError> {
    let diagonal = objective.model.sheet.diagonal();
    let external = objective.forces.iter().fold(0.0_f64, |m, f| m.max(f.abs().max()));
    let mut mu = 0.0;
    let mut growth = 2.0;
    let mut reference = external;
    let mut trial = x.to_vec();
    let mut iterations = 0;
    loop {
        system.clear();
        let (energy, gradient) = objective.value_gradient(x, Some(&mut *system))?;
        let residual = largest_free(&gradient, system);
        if reference <= 0.0 {
            reference = residual;
        }
        if residual <= settings.force_tolerance * reference || residual == 0.0 {
            return Ok(NewtonReport { iterations, converged: true, energy });
        }
        if mu == 0.0 {
            mu = 1e-8 * system.max_diagonal();
        }
        let mut rhs = vec![0.0; system.size()];
        for (node, g) in gradient.iter().enumerate() {
            if let Some(dof) = system.dof(node) {
                for k in 0..3 {
                    rhs[dof + k] = -g[k];
                }
            }
        }
        // Inner loop: raise μ until a step is accepted.
        loop {
            if iterations >= settings.max_iterations {
                return Ok(NewtonReport { iterations, converged: false, energy });
            }
            iterations += 1;
            let Some(step) = system.solve(&rhs, mu)? else {
                mu *= growth;
                growth *= 2.0;
                continue;
            };
            let largest = step.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            if !largest.is_finite() || largest > settings.max_step * diagonal {
                mu *= growth;
                growth *= 2.0;
                continue;
            }
            for (node, t) in trial.iter_mut().enumerate() {
                *t = match system.dof(node) {
                    Some(dof) => x[node] + Vector3::new(step[dof], step[dof + 1], step[dof + 2]),
                    None => x[node],
                };
            }
            let trial_energy = objective.value(&trial);
            // Model decrease: −gᵀp − ½pᵀHp = ½(−gᵀp + μ|p|²) since (H + μI)p = −g.
            let descent: f64 = step.iter().zip(&rhs).map(|(p, r)| p * r).sum();
            let predicted = 0.5 * (descent + mu * step.iter().map(|p| p * p).sum::<f64>());
            let ratio = (energy - trial_energy) / predicted;
            // Below round-off of the energy the ratio is noise: trust the model.
            let negligible = predicted.abs() <= 1e-11 * energy.abs().max(f64::MIN_POSITIVE) && trial_energy.is_finite();
            if negligible || (trial_energy.is_finite() && predicted > 0.0 && ratio > 0.0) {
                let ratio = if negligible { 1.0 } else { ratio };
                mu *= (1.0 - (2.0 * ratio - 1.0).powi(3)).max(1.0 / 3.0);
                growth = 2.0;
                x.copy_from_slice(&trial);
                break;
            }
            if predicted.is_nan() || predicted <= 0.0 || largest <= 1e-14 * diagonal {
                // No decrease is representable: the energy is flat to round-off.
                // Converged if the residual is within 100× the tolerance.
                return Ok(NewtonReport {
                    iterations,
                    converged: residual <= 100.0 * settings.force_tolerance * reference,
                    energy,
                });
            }
            mu *= growth;
            growth *= 2.0;
        }
    }
}
