//! Implicit Euler time stepping as a sequence of incremental-potential
//! minimizations (Martin et al. 2011; paper §3.4): each step minimizes
//! [`ShellObjective`] with inertia around `x̂ = x_n + h v_n`, then `v_{n+1} = (x_{n+1} − x_n)/h`.
//!
//! Newton starts each step from x̂ or from `x_n`, whichever has the lower
//! objective: where the sheet runs into a limit, x̂ carries strain points far
//! past it and the penalty's `k d̂³` dwarfs every other term. A step that
//! Newton at the material's k does not finish within a short budget (the
//! sheet being stopped by its limits) continues with the statics' penalty
//! continuation from where it got to ([`penalty_stages`]); `docs/shell-convergence.md`
//! shows what that does on the cantilever example.

use crate::shell::energy::loads::Loads;
use crate::shell::energy::model::ShellModel;
use crate::shell::energy::objective::{Inertia, ShellObjective};
use crate::shell::linalg::sparse_system::SparseSystem;
use crate::shell::solve::newton::{minimize_sparse, SparseNewtonReport, SparseNewtonSettings};
use crate::shell::solve::statics::{penalty_stages, PenaltyDecades};
use crate::shell::ShellError;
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

/// Newton iterations a step gets at the material's penalty stiffness before
/// it continues through the softer stages.
const FULL_PENALTY_BUDGET: usize = 20;

/// Decades of penalty continuation a step that needs it goes through.
const STEP_CONTINUATION_DECADES: i32 = 3;

/// Runs `steps` implicit Euler steps of length `time_step` (s) from rest at
/// `x`, calling `on_step(step, positions)` after every step. `max_iterations`
/// of `settings` bounds each Newton solve (each continuation stage); `model`
/// is left at its material's penalty stiffness.
pub fn simulate_dynamics(
    model: &mut ShellModel,
    loads: &Loads,
    x: &mut [Vector3<f64>],
    time_step: f64,
    steps: usize,
    settings: &SparseNewtonSettings,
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
        let inertia = Inertia { time_step, predicted };
        let objective = ShellObjective::new(model, loads, Some(&inertia));
        if objective.value(&inertia.predicted) < objective.value(&previous) {
            x.copy_from_slice(&inertia.predicted);
        }
        let budget =
            SparseNewtonSettings { max_iterations: settings.max_iterations.min(FULL_PENALTY_BUDGET), ..*settings };
        let attempt = minimize_sparse(&objective, x, &mut system, &budget)?;
        let newton = if attempt.converged() {
            attempt
        } else {
            let decades = PenaltyDecades { first: STEP_CONTINUATION_DECADES, last: 0 };
            let stages = penalty_stages(model, loads, Some(&inertia), x, &mut system, settings, decades)?;
            SparseNewtonReport { iterations: attempt.iterations + stages.iterations, ..stages }
        };
        report.iterations += newton.iterations;
        report.converged_steps += usize::from(newton.converged());
        report.energy = newton.energy;
        for ((v, p), q) in velocity.iter_mut().zip(x.iter()).zip(&previous) {
            *v = (p - q) / time_step;
        }
        on_step(step, x);
    }
    Ok(report)
}

#[cfg(test)]
mod tests {
    use crate::mesh_io::parse_obj;
    use crate::shell::scenario::input::prepare_scenario;
    use crate::shell::scenario::{run_scenario, Scenario};

    #[test]
    fn the_cantilever_example_converges_every_step_and_ends_at_its_bending_limit() {
        // A 6 × 3 cm sheet clamped along one short side, released under
        // gravity onto an asymmetric bending boundary (the shipped example).
        // Started from x̂ alone, 38 of its 40 steps ran out of iterations.
        let scenario: Scenario =
            serde_json::from_str(include_str!("../../../../examples/scenarios/cantilever_gravity_dynamic.json"))
                .unwrap();
        let stretch = parse_obj(include_str!("../../../../examples/scenarios/materials/synthetic/stretch.obj"));
        let bend = parse_obj(include_str!("../../../../examples/scenarios/materials/synthetic/bend_asymmetric.obj"));
        let prepared = prepare_scenario(scenario, None, &stretch.unwrap(), &bend.unwrap()).unwrap();
        let mut lowest = Vec::new();
        let outcome = run_scenario(&prepared, |_, positions| {
            lowest.push(positions.iter().map(|p| p.z).fold(f64::INFINITY, f64::min));
        })
        .unwrap();
        let report = outcome.report;
        assert!(report.converged, "{report:?}");
        assert_eq!(lowest.len(), 40);
        assert!(lowest[39] < -5e-3, "the free end fell {} m", lowest[39]);
        // Held by the bending limit: curvature points end just outside it.
        assert!(
            report.max_bend_violation > 0.0 && report.max_bend_violation < 1e-4,
            "largest normalized bending violation {}",
            report.max_bend_violation
        );
    }
}
