//! A bending probe that cannot reach equilibrium toward its far target still yields a
//! boundary point it can defend: the target is bisected, each trial a stiff hold, between the
//! start, which the probe leaves from in equilibrium, and the value the failed solve got to
//! (the far target if it got nowhere on the way there).
//!
//! A held trial that ends in equilibrium short of its hold is a contact-limited state: a
//! boundary point in its own right, returned as it is. One that reaches its hold is a
//! verified feasible state and moves the bracket's lower end up; one that fails moves the
//! upper end down. Each trial continues from the highest verified state so far, so only the
//! first runs the path from rest. After [`BISECTION_STEPS`] halvings the highest verified
//! state is the point, with the bracket `[verified, not reached]`. The point is a feasible
//! state, so the boundary lies at or beyond it and a boundary built on it is conservative; a
//! trial that failed proves only that the solver did not reach it, not that it is infeasible.

use super::plan::{Probe, ProbeKind};
use super::run::{check_bend_equilibrium, check_solve, ProbeSettings};
use crate::material::Material;
use crate::scenarios::bend_patch::{continue_bend_probe, run_bend_probe, BendProbe, BendResult};
use crate::scenarios::Target;

/// Halvings of the bracket: it ends at 1/32 of the far target's distance from the start.
pub const BISECTION_STEPS: usize = 5;

/// A bending solve and, when it came from a bisection, the bracket of the extremized
/// curvature (1/mm) it was found in: `[verified, not reached]`.
pub struct BendOutcome {
    pub result: BendResult,
    pub bracket: Option<[f64; 2]>,
    /// Newton iterations of every solve the probe ran (the far target and each trial).
    pub newton_iterations: usize,
    /// Seconds of every solve the probe ran.
    pub seconds: f64,
}

/// `Err` naming why a bending solve's end state is not a trustworthy boundary point.
fn trust(probe: &Probe, result: &BendResult) -> Result<(), String> {
    let stats = &result.stats;
    check_bend_equilibrium(&probe.key(), result.residual, stats.newton_iterations, result.axis_clearance)?;
    check_solve(&probe.key(), stats)
}

/// The value of the curvature `probe` extremizes (κp for a uniaxial probe, κo for a level).
fn extremized(probe: &Probe, result: &BendResult) -> f64 {
    match probe.kind {
        ProbeKind::Uniaxial { .. } | ProbeKind::Periodic { .. } => result.kappa_p,
        ProbeKind::Level { .. } => result.kappa_o,
    }
}

/// The target of the curvature `probe` extremizes in `bend`.
fn target_of(probe: &Probe, bend: &BendProbe) -> Target {
    match probe.kind {
        ProbeKind::Uniaxial { .. } | ProbeKind::Periodic { .. } => bend.principal,
        ProbeKind::Level { .. } => bend.orthogonal,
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
/// trusted, bisects the target (module docs), each trial continuing from the highest verified
/// state so far (from rest while there is none). `Err` when no trial ends in a trustworthy
/// state.
pub fn solve_bend(material: &Material, probe: &Probe, settings: &ProbeSettings) -> Result<BendOutcome, String> {
    let bend = settings.bend_probe(material, probe);
    let newton = settings.bend_newton();
    let result = run_bend_probe(material, &bend, settings.contact.clone(), &newton);
    let (mut newton_iterations, mut seconds) = (result.stats.newton_iterations, result.stats.seconds);
    let failure = match trust(probe, &result) {
        Ok(()) => return Ok(BendOutcome { result, bracket: None, newton_iterations, seconds }),
        Err(failure) => failure,
    };
    let Target::Toward { value: far, .. } = target_of(probe, &bend) else { return Err(failure) };
    let reach = far.abs();
    // The failed solve got as far as `reached` without a trustworthy state: the bracket's
    // upper end, when it lies on the way to the far target.
    let reached = extremized(probe, &result);
    let upper =
        if reached * far > 0.0 && reached.abs() < reach && reached.abs() > 0.01 * reach { reached } else { far };
    let (mut verified, mut not_reached) = (0.0, upper);
    let mut best: Option<BendResult> = None;
    for _ in 0..BISECTION_STEPS {
        let middle = 0.5 * (verified + not_reached);
        let held = with_target(probe, &bend, Target::Toward { value: middle, weight: settings.bend_hold_weight });
        let trial = match &best {
            Some(state) => continue_bend_probe(material, &held, settings.contact.clone(), &newton, &state.dofs),
            None => run_bend_probe(material, &held, settings.contact.clone(), &newton),
        };
        newton_iterations += trial.stats.newton_iterations;
        seconds += trial.stats.seconds;
        if trust(probe, &trial).is_err() {
            not_reached = middle;
            continue;
        }
        if (extremized(probe, &trial) - middle).abs() > 0.01 * reach {
            // Contact stopped it short of the hold: a boundary point found without bisection.
            return Ok(BendOutcome { result: trial, bracket: None, newton_iterations, seconds });
        }
        verified = middle;
        best = Some(trial);
    }
    match best {
        Some(result) => Ok(BendOutcome { result, bracket: Some([verified, not_reached]), newton_iterations, seconds }),
        None => Err(format!("{failure}; no held target between the start and it ended in a trustworthy state")),
    }
}
