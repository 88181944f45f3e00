//! Implicit Euler time stepping as a sequence of incremental-potential
//! minimizations (Martin et al. 2011; paper §3.4): each step minimizes
//! [`Objective`] with inertia around `x̂ = x_n + h v_n`, then `v_{n+1} = (x_{n+1} − x_n)/h`.

use super::loads::Loads;
use super::model::ShellModel;
use super::newton::{minimize, NewtonSettings};
use super::objective::{Inertia, Objective};
use super::sparse_system::SparseSystem;
use super::ShellError;
use nalgebra::Vector3;

/// Summary of a dynamic run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DynamicsReport {
    /// Total Newton iterations over all steps.
    pub iterations: usize,
    /// Steps whose Newton solve met its tolerance.
    pub converged_steps: usize,
    /// Objective value of the last step (J).
    pub energy: f64,
}

/// Runs `steps` implicit Euler steps of length `time_step` (s) from rest at
/// `x`, calling `on_step(step, positions)` after every step.
pub fn simulate_dynamics(
    model: &ShellModel,
    loads: &Loads,
    x: &mut [Vector3<f64>],
    time_step: f64,
    steps: usize,
    settings: &NewtonSettings,
    mut on_step: impl FnMut(usize, &[Vector3<f64>]),
) -> Result<DynamicsReport, ShellError> {
    if !(time_step.is_finite() && time_step > 0.0) {
        return Err(ShellError::Input(format!("time_step must be positive, got {time_step}")));
    }
    let mut system = SparseSystem::new(&model.sheet.nodes, &loads.clamped, &model.coupled_node_sets())?;
    let mut velocity = vec![Vector3::zeros(); x.len()];
    let mut report = DynamicsReport { iterations: 0, converged_steps: 0, energy: 0.0 };
    for step in 0..steps {
        let previous = x.to_vec();
        let predicted: Vec<_> = previous
            .iter()
            .zip(&velocity)
            .zip(&loads.clamped)
            .map(|((p, v), clamped)| if *clamped { *p } else { p + v * time_step })
            .collect();
        x.copy_from_slice(&predicted);
        let inertia = Inertia { time_step, predicted };
        let objective = Objective::new(model, loads, Some(&inertia));
        let newton = minimize(&objective, x, &mut system, settings)?;
        report.iterations += newton.iterations;
        report.converged_steps += usize::from(newton.converged);
        report.energy = newton.energy;
        for ((v, p), q) in velocity.iter_mut().zip(x.iter()).zip(&previous) {
            *v = (p - q) / time_step;
        }
        on_step(step, x);
    }
    Ok(report)
}
