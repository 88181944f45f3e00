//! A bending probe that cannot reach equilibrium toward its far target still yields a
//! boundary point it can defend: the target is bisected between the start, which the probe
//! leaves from in equilibrium, and the failed far target, each trial a stiff hold.
//!
//! A held trial that ends in equilibrium short of its hold is a contact-limited state: a
//! boundary point in its own right, returned as it is. One that reaches its hold is a
//! verified feasible state and moves the bracket's lower end up; one that fails moves the
//! upper end down. After [`BISECTION_STEPS`] halvings the highest verified state is the
//! point, with the bracket `[verified, not reached]`. The point is a feasible state, so the
//! boundary lies at or beyond it and a boundary built on it is conservative; a trial that
//! failed proves only that the solver did not reach it, not that it is infeasible.

use super::plan::{Probe, ProbeKind};
use super::run::{check_bend_equilibrium, ProbeSettings};
use crate::material::Material;
use crate::scenarios::paraboloid_patch::{run_bend_probe, BendProbe, BendResult};
use crate::scenarios::Target;

/// Halvings of the bracket: it ends at 1/32 of the far target's distance from the start.
pub const BISECTION_STEPS: usize = 5;

/// A bending solve and, when it came from a bisection, the bracket of the extremized
/// curvature (1/mm) it was found in: `[verified, not reached]`.
pub struct BendOutcome {
    pub result: BendResult,
    pub bracket: Option<[f64; 2]>,
}

/// `Err` naming why a bending solve's end state is not a trustworthy boundary point.
fn trust(probe: &Probe, result: &BendResult) -> Result<(), String> {
    let stats = &result.stats;
    check_bend_equilibrium(&probe.key(), result.residual, stats.newton_iterations, result.axis_clearance)?;
    if stats.intersecting_pairs > 0 {
        return Err(format!(
            "probe {} ended with {} interpenetrating body pairs",
            probe.key(),
            stats.intersecting_pairs
        ));
    }
    if !stats.converged {
        return Err(format!("probe {} did not converge in {} Newton iterations", probe.key(), stats.newton_iterations));
    }
    Ok(())
}

/// The value of the curvature `probe` extremizes (κp for a uniaxial probe, κo for a level).
fn extremized(probe: &Probe, result: &BendResult) -> f64 {
    match probe.kind {
        ProbeKind::Uniaxial { .. } | ProbeKind::Periodic { .. } => result.kappa_p,
        ProbeKind::Level { .. } => result.kappa_o,
    }
}

/// `bend` with the extremized curvature's target replaced by `target`.
fn with_target(probe: &Probe, bend: &BendProbe, target: Target) -> BendProbe {
    let mut nearer = *bend;
    match probe.kind {
        ProbeKind::Uniaxial { .. } | ProbeKind::Periodic { .. } => nearer.principal = target,
        ProbeKind::Level { .. } => nearer.orthogonal = target,
    }
    nearer
}

/// Runs the bending probe `probe` toward its far target and, if its end state cannot be
/// trusted, bisects the target (module docs). `Err` when no trial ends in a trustworthy state.
pub fn solve_bend(material: &Material, probe: &Probe, settings: &ProbeSettings) -> Result<BendOutcome, String> {
    let bend = settings.bend_probe(material, probe);
    let newton = settings.bend_newton();
    let result = run_bend_probe(material, &bend, settings.contact.clone(), &newton);
    let failure = match trust(probe, &result) {
        Ok(()) => return Ok(BendOutcome { result, bracket: None }),
        Err(failure) => failure,
    };
    let far_target = match probe.kind {
        ProbeKind::Uniaxial { .. } | ProbeKind::Periodic { .. } => bend.principal,
        ProbeKind::Level { .. } => bend.orthogonal,
    };
    let Target::Toward { value: far, .. } = far_target else { return Err(failure) };
    let reach = far.abs();
    let (mut feasible, mut failed) = (0.0, far);
    let mut best = None;
    for _ in 0..BISECTION_STEPS {
        let middle = 0.5 * (feasible + failed);
        let held = with_target(probe, &bend, Target::Toward { value: middle, weight: settings.bend_hold_weight });
        let trial = run_bend_probe(material, &held, settings.contact.clone(), &newton);
        if trust(probe, &trial).is_err() {
            failed = middle;
            continue;
        }
        if (extremized(probe, &trial) - middle).abs() > 0.01 * reach {
            // Contact stopped it short of the hold: a boundary point found without bisection.
            return Ok(BendOutcome { result: trial, bracket: None });
        }
        feasible = middle;
        best = Some(trial);
    }
    match best {
        Some(result) => Ok(BendOutcome { result, bracket: Some([feasible, failed]) }),
        None => Err(format!("{failure}; no held target between the start and it ended in a trustworthy state")),
    }
}
