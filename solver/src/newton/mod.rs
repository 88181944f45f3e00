//! Newton's method with CCD-filtered backtracking line search, for energies whose
//! Hessians are assembled from PSD-projected pieces (IPC-style minimization).
//!
//! Stopping rule: the Newton step, scaled per dof into millimetres by
//! [`Objective::dof_scales`], is below `step_tolerance` in the ∞-norm (Li et al. 2020,
//! §4.4 use the same criterion in length units), or the Newton decrement `−g·d` (twice the
//! energy the quadratic model still expects to gain) is below `decrement_tolerance`: in the
//! slack regime bodies can creep along nearly neutral contacts for thousands of tiny steps
//! that change nothing measurable. An objective that can measure its equilibrium residual
//! ([`Objective::force_residual`], e.g. net force and torque per body against the loads it
//! carries) replaces both rules by `residual ≤ force_tolerance`, so its `Converged` is a
//! measured equilibrium. Every accepted step
//! stays within the largest step the objective certifies as intersection-free
//! ([`Objective::max_step`]) and decreases the energy. Trial points may be retracted
//! onto a manifold the energy prefers (Riemannian-style Newton: for affine bodies, back
//! to rigid motions), which lets one step rotate a body by a large angle.
//!
//! Why a second Newton solver beside the shell's (`shell::solve::newton`, run by
//! [`crate::shell::solve_static`]): that one is sparse, for a contact-free sheet of up to
//! hundreds of thousands of unknowns; this one is dense, for a few bodies in contact, whose
//! steps need CCD and retraction.

mod damped_solve;
mod line_search;

pub use damped_solve::solve_damped;
use line_search::{line_search, Accepted};
use nalgebra::{DMatrix, DVector};
use std::time::Instant;

/// An energy to minimize over a dof vector `q`.
pub trait Objective {
    /// Number of dofs.
    fn dofs(&self) -> usize;
    /// Energy at `q` (may be `+∞` for inadmissible states).
    fn energy(&mut self, q: &DVector<f64>) -> f64;
    /// Energy, gradient and a PSD Hessian approximation at `q`.
    fn energy_gradient_hessian(&mut self, q: &DVector<f64>) -> (f64, DVector<f64>, DMatrix<f64>);
    /// Largest `α ∈ (0, 1]` such that the straight path `q + t·dq`, `t ∈ [0, α]`, is certified
    /// admissible (intersection-free), including the safety margin.
    fn max_step(&mut self, q: &DVector<f64>, dq: &DVector<f64>) -> f64;
    /// Length scale of each dof (mm per unit change), for the stopping rule.
    fn dof_scales(&self) -> DVector<f64>;
    /// A retraction onto the constraint manifold the energy prefers (e.g. projecting affine
    /// bodies back to rigid), applied to each trial point of the line search when the
    /// objective certifies the path to it (`max_step`). `None`: no retraction.
    fn retract(&mut self, _q: &DVector<f64>) -> Option<DVector<f64>> {
        None
    }
    /// Dimensionless equilibrium residual at `q` with (clamp-zeroed) `gradient`: how far
    /// the state is from balancing its loads, 1 meaning an imbalance as large as the loads
    /// themselves. `None`: the objective has no force-residual stopping rule and the
    /// step/decrement rule applies.
    fn force_residual(&self, _q: &DVector<f64>, _gradient: &DVector<f64>) -> Option<f64> {
        None
    }
    /// The equilibrium residual at `q` as the stopping rule measures it: [`Objective::force_residual`]
    /// of the gradient there with the fixed dofs' entries zeroed.
    fn residual_at(&mut self, q: &DVector<f64>) -> Option<f64> {
        let (_, mut gradient, _) = self.energy_gradient_hessian(q);
        for (g, fixed) in gradient.iter_mut().zip(self.fixed()) {
            if fixed {
                *g = 0.0;
            }
        }
        self.force_residual(q, &gradient)
    }
    /// Whether the state `q` (an iterate) is beyond repair, so the solve should stop
    /// ([`Termination::Abandoned`]) instead of running out its iterations.
    fn abandoned(&self, _q: &DVector<f64>) -> bool {
        false
    }
    /// Dofs held fixed (clamps).
    fn fixed(&self) -> Vec<bool> {
        vec![false; self.dofs()]
    }
    /// The Hessian at `q` without the PSD projection of [`Objective::energy_gradient_hessian`]
    /// (terms that cannot be unprojected keep theirs), to tell a minimum from a saddle, which
    /// the projected Hessian cannot. `None`: the objective cannot give it.
    fn unprojected_hessian(&mut self, _q: &DVector<f64>) -> Option<DMatrix<f64>> {
        None
    }
}

/// Newton settings.
#[derive(Clone, Debug)]
pub struct NewtonSettings {
    /// Iteration cap; reaching it ends the solve with [`Termination::MaxIterations`].
    pub max_iterations: usize,
    /// Stop when the scaled Newton step is below this (mm).
    pub step_tolerance: f64,
    /// Stop when the Newton decrement −g·d is below this (N·mm).
    pub decrement_tolerance: f64,
    /// Armijo sufficient-decrease constant.
    pub armijo: f64,
    /// Smallest line-search step before the solve is declared stalled.
    pub min_step: f64,
    /// For objectives with a force residual ([`Objective::force_residual`]): stop when it is
    /// at most this (dimensionless); the step and decrement rules then do not apply, so a
    /// converged state is a measured equilibrium, not merely a stalled creep.
    pub force_tolerance: f64,
}

impl Default for NewtonSettings {
    fn default() -> Self {
        Self {
            max_iterations: 1000,
            step_tolerance: 1e-4,
            decrement_tolerance: 1e-8,
            armijo: 1e-6,
            min_step: 1e-12,
            force_tolerance: 1e-2,
        }
    }
}

/// How a minimization ended. The shell's sparse solver (`SparseNewtonTermination`) uses the
/// same names for the same exits.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Termination {
    /// A stopping tolerance of [`NewtonSettings`] was met.
    Converged,
    /// The iteration cap ([`NewtonSettings::max_iterations`]) was reached first.
    MaxIterations,
    /// The line search found no decrease along the Newton direction, or only slivers of
    /// steps, with damping already dominating every curvature.
    Stalled,
    /// The objective judged an iterate beyond repair ([`Objective::abandoned`]).
    Abandoned,
}

impl Termination {
    /// Whether the minimization counts as converged: only [`Termination::Converged`].
    pub fn converged(&self) -> bool {
        *self == Self::Converged
    }
}

/// What a minimization did.
#[derive(Clone, Debug, serde::Serialize)]
pub struct NewtonReport {
    /// How the minimization ended.
    pub termination: Termination,
    /// Newton iterations run.
    pub iterations: usize,
    /// Final energy (N·mm).
    pub energy: f64,
    /// Energy after each accepted iteration (non-increasing), starting with the initial energy.
    pub energy_history: Vec<f64>,
    /// Final scaled step norm (mm).
    pub last_step: f64,
    /// Final equilibrium residual ([`Objective::force_residual`]), NaN without one.
    pub residual: f64,
    /// Wall-clock seconds of the minimization.
    pub seconds: f64,
    /// What each accepted or rejected iteration did, in order (for diagnosis).
    #[serde(skip)]
    pub trace: Vec<IterationRecord>,
}

/// One Newton iteration, for diagnosing slow convergence.
#[derive(Clone, Debug, PartialEq)]
pub struct IterationRecord {
    /// Energy at the start of the iteration (N·mm).
    pub energy: f64,
    /// Newton decrement `−g·d` (N·mm).
    pub decrement: f64,
    /// Scaled step ∞-norm (mm).
    pub step: f64,
    /// Dof with the largest scaled step.
    pub largest_dof: usize,
    /// Levenberg–Marquardt damping used for the step (N/mm).
    pub damping: f64,
    /// Fraction of the step CCD certifies (`max_step`, ≤ 1).
    pub ccd_fraction: f64,
    /// Accepted line-search fraction of the step (0: none accepted).
    pub alpha: f64,
    /// Whether the accepted point is the retracted (rigid) one.
    pub retracted: bool,
    /// Equilibrium residual ([`Objective::force_residual`]) at the start, NaN without one.
    pub residual: f64,
}

/// Minimizes `objective` from `q` (modified in place).
pub fn minimize(objective: &mut dyn Objective, q: &mut DVector<f64>, settings: &NewtonSettings) -> NewtonReport {
    let start = Instant::now();
    let n = objective.dofs();
    let fixed = objective.fixed();
    let scales = objective.dof_scales();
    // Levenberg–Marquardt damping μ (N/mm) in the metric of the dof scales: the step solves
    // (H + μ·diag(s²)) d = −g. It grows when CCD or the line search cuts a step short (a
    // nearly free body would otherwise take a huge step that blocks all others) and shrinks
    // after full steps, so the end game is plain Newton.
    let metric: DVector<f64> = scales.map(|s| s * s);
    let mut damping = 0.0_f64;
    let mut history = Vec::new();
    let mut trace = Vec::new();
    let mut last_step = f64::INFINITY;
    let mut last_residual = f64::NAN;
    let mut termination = Termination::MaxIterations;
    let mut iterations = 0;
    while iterations < settings.max_iterations {
        let (energy, mut gradient, mut hessian) = objective.energy_gradient_hessian(q);
        if history.is_empty() {
            history.push(energy);
        }
        hold_fixed(&fixed, &mut gradient, &mut hessian);
        let residual = objective.force_residual(q, &gradient).unwrap_or(f64::NAN);
        let step = solve_damped(&hessian, &gradient, &metric, damping);
        last_step = step.iter().zip(scales.iter()).map(|(d, s)| (d * s).abs()).fold(0.0, f64::max);
        let descent = gradient.dot(&step);
        last_residual = residual;
        if converged(settings, residual, last_step, descent) {
            termination = Termination::Converged;
            break;
        }
        if objective.abandoned(q) {
            termination = Termination::Abandoned;
            break;
        }
        iterations += 1;
        let largest_dof =
            (0..n).max_by(|&a, &b| (step[a] * scales[a]).abs().total_cmp(&(step[b] * scales[b]).abs())).unwrap_or(0);
        let ccd_fraction = objective.max_step(q, &step).min(1.0);
        let accepted = line_search(objective, q, energy, &step, descent, ccd_fraction, settings);
        trace.push(IterationRecord {
            energy,
            decrement: -descent,
            step: last_step,
            largest_dof,
            damping,
            ccd_fraction,
            alpha: accepted.as_ref().map_or(0.0, |a| a.alpha),
            retracted: accepted.as_ref().is_some_and(|a| a.retracted),
            residual,
        });
        match accepted {
            Some(Accepted { q: next, energy: next_energy, alpha, .. }) => {
                *q = next;
                history.push(next_energy);
                damping = damping_after(damping, alpha);
                // Accepted, but only as a sliver of a step that damping already dominates:
                // the solve creeps and will not get anywhere.
                if damping > STALL_DAMPING {
                    termination = Termination::Stalled;
                    break;
                }
            }
            None => {
                // No decrease along the direction at all: damp harder, unless damping
                // already dominates every curvature.
                if damping > STALL_DAMPING {
                    termination = Termination::Stalled;
                    break;
                }
                damping = (damping * 100.0).max(MIN_DAMPING);
            }
        }
    }
    NewtonReport {
        termination,
        iterations,
        energy: *history.last().unwrap_or(&f64::NAN),
        energy_history: history,
        last_step,
        residual: last_residual,
        seconds: start.elapsed().as_secs_f64(),
        trace,
    }
}

/// The stopping rule (module docs): the equilibrium residual within `force_tolerance` for an
/// objective that measures one (`residual` not NaN), else the scaled step (mm) or the Newton
/// decrement `−descent` below its tolerance.
fn converged(settings: &NewtonSettings, residual: f64, step: f64, descent: f64) -> bool {
    if residual.is_nan() {
        step < settings.step_tolerance || -descent < settings.decrement_tolerance
    } else {
        residual <= settings.force_tolerance
    }
}

/// Takes the `fixed` dofs out of the system: no gradient, and an identity row and column
/// of the Hessian, so their step is zero.
fn hold_fixed(fixed: &[bool], gradient: &mut DVector<f64>, hessian: &mut DMatrix<f64>) {
    for i in (0..fixed.len()).filter(|&i| fixed[i]) {
        gradient[i] = 0.0;
        hessian.row_mut(i).fill(0.0);
        hessian.column_mut(i).fill(0.0);
        hessian[(i, i)] = 1.0;
    }
}

/// The damping after a step accepted at fraction `alpha`: a tenth after a full step, ten
/// times (at least [`MIN_DAMPING`]) after one cut below a tenth, and zero once below
/// [`MIN_DAMPING`].
fn damping_after(damping: f64, alpha: f64) -> f64 {
    let damping = if alpha > 0.99 {
        damping * 0.1
    } else if alpha < 0.1 {
        (damping * 10.0).max(MIN_DAMPING)
    } else {
        damping
    };
    if damping < MIN_DAMPING {
        0.0
    } else {
        damping
    }
}

/// Smallest nonzero damping (N/mm).
const MIN_DAMPING: f64 = 1e-6;

/// Damping (N/mm) beyond which every curvature is negligible beside it and the solve is
/// declared stalled: its steps are the gradient over 1e12, no longer Newton steps.
const STALL_DAMPING: f64 = 1e12;

#[cfg(test)]
mod tests {
    use super::*;

    /// A convex quartic bowl with a wall at x₀ = 1 enforced through `max_step`.
    struct Bowl;

    impl Objective for Bowl {
        fn dofs(&self) -> usize {
            2
        }
        fn energy(&mut self, q: &DVector<f64>) -> f64 {
            if q[0] >= 1.0 {
                return f64::INFINITY;
            }
            (q[0] - 3.0).powi(2) + (q[1] + 1.0).powi(4) - 1e-3 * (1.0 - q[0]).ln()
        }
        fn energy_gradient_hessian(&mut self, q: &DVector<f64>) -> (f64, DVector<f64>, DMatrix<f64>) {
            let gap = 1.0 - q[0];
            let g = DVector::from_vec(vec![2.0 * (q[0] - 3.0) + 1e-3 / gap, 4.0 * (q[1] + 1.0).powi(3)]);
            let h =
                DMatrix::from_diagonal(&DVector::from_vec(vec![2.0 + 1e-3 / (gap * gap), 12.0 * (q[1] + 1.0).powi(2)]));
            (self.energy(q), g, h)
        }
        fn max_step(&mut self, q: &DVector<f64>, dq: &DVector<f64>) -> f64 {
            if dq[0] > 0.0 {
                (0.9 * (1.0 - q[0]) / dq[0]).min(1.0)
            } else {
                1.0
            }
        }
        fn dof_scales(&self) -> DVector<f64> {
            DVector::from_element(2, 1.0)
        }
    }

    #[test]
    fn converges_to_the_barrier_limited_minimum_with_decreasing_energy() {
        let mut q = DVector::from_vec(vec![0.0, 0.0]);
        let report = minimize(&mut Bowl, &mut q, &NewtonSettings::default());
        assert_eq!(report.termination, Termination::Converged);
        // Stationarity in x: 2(x − 3) + 1e-3/(1 − x) = 0 → x = 1 − ε with ε ≈ 2.5e-4.
        let x = q[0];
        assert!((2.0 * (x - 3.0) + 1e-3 / (1.0 - x)).abs() < 1e-6, "x = {x}");
        assert!(x < 1.0 && (q[1] + 1.0).abs() < 1e-2);
        assert!(report.energy_history.windows(2).all(|w| w[1] <= w[0]));
    }

    /// The bowl, judged beyond repair once x₀ passes ½ (on the way to its minimum near 1).
    struct GivesUpPastHalf;

    impl Objective for GivesUpPastHalf {
        fn dofs(&self) -> usize {
            Bowl.dofs()
        }
        fn energy(&mut self, q: &DVector<f64>) -> f64 {
            Bowl.energy(q)
        }
        fn energy_gradient_hessian(&mut self, q: &DVector<f64>) -> (f64, DVector<f64>, DMatrix<f64>) {
            Bowl.energy_gradient_hessian(q)
        }
        fn max_step(&mut self, q: &DVector<f64>, dq: &DVector<f64>) -> f64 {
            Bowl.max_step(q, dq)
        }
        fn dof_scales(&self) -> DVector<f64> {
            Bowl.dof_scales()
        }
        fn abandoned(&self, q: &DVector<f64>) -> bool {
            q[0] > 0.5
        }
    }

    #[test]
    fn an_iterate_judged_beyond_repair_ends_the_solve_there() {
        let mut q = DVector::from_vec(vec![0.0, 0.0]);
        let report = minimize(&mut GivesUpPastHalf, &mut q, &NewtonSettings::default());
        assert_eq!(report.termination, Termination::Abandoned);
        // Stopped at the first iterate past ½, far from the minimum at 1 − 2.5e-4.
        assert!(q[0] > 0.5 && q[0] < 0.99, "x = {}", q[0]);
        let mut full = DVector::from_vec(vec![0.0, 0.0]);
        let converged = minimize(&mut Bowl, &mut full, &NewtonSettings::default());
        assert!(report.iterations < converged.iterations, "{} vs {}", report.iterations, converged.iterations);
    }
}
