//! The line search of [`super::newton::minimize_sparse`]: the full Newton step first,
//! corrected where the limit penalties' model mispredicts its end, then backtracking by
//! safeguarded quadratic interpolation, a cut step refined by geometric bisection.

use crate::shell::energy::objective::ShellObjective;
use crate::shell::limits::queries::LimitQueries;
use crate::shell::linalg::sparse_system::SparseSystem;
use crate::shell::solve::limit_correction::corrected_step;
use crate::shell::ShellError;
use nalgebra::Vector3;

/// Armijo sufficient-decrease constant c₁ (Nocedal & Wright eq. 3.4).
const ARMIJO: f64 = 1e-4;

/// Backtracking steps before the line search gives up (α then ≈ 10⁻¹⁸ or less).
const MAX_BACKTRACKS: usize = 60;

/// Geometric bisections of a cut step's bracket (a line-search energy each).
const CUT_STEP_REFINEMENTS: usize = 2;

/// `target = x + alpha·step` on the free nodes, `x` on the clamped ones.
fn place(target: &mut [Vector3<f64>], x: &[Vector3<f64>], step: &[f64], alpha: f64, system: &SparseSystem) {
    for (node, t) in target.iter_mut().enumerate() {
        *t = match system.dof(node) {
            Some(dof) => x[node] + Vector3::new(step[dof], step[dof + 1], step[dof + 2]) * alpha,
            None => x[node],
        };
    }
}

/// The largest magnitude of a step's coordinates.
fn largest(step: &[f64]) -> f64 {
    step.iter().fold(0.0_f64, |m, v| m.max(v.abs()))
}

/// `−gᵀp` along the step `p`, with `rhs = −g` on the free coordinates.
fn descent_along(p: &[f64], rhs: &[f64]) -> f64 {
    p.iter().zip(rhs).map(|(p, r)| p * r).sum::<f64>()
}

/// One step to search along.
pub(super) struct SearchDirection {
    /// The step over the free coordinates.
    step: Vec<f64>,
    /// Its largest coordinate.
    largest: f64,
    /// −gᵀp, the energy's decrease rate along it.
    descent: f64,
    /// The energy at the full step, when already evaluated.
    full_step_energy: Option<f64>,
}

/// The backtracking line search of one solve and its buffers, reused across iterations.
pub(super) struct LineSearch {
    /// The largest nodal move of a step (m).
    max_move: f64,
    /// The sheet's rest diagonal (m): steps moving no node by more than 10⁻¹⁴ of it
    /// change nothing representable.
    diagonal: f64,
    trial: Vec<Vector3<f64>>,
    candidate: Vec<Vector3<f64>>,
    /// The limit queries of the last accepted trial (the current x): they spare the
    /// next gradient its queries.
    pub(super) accepted: LimitQueries,
    /// Those of the trial being tested.
    tested: LimitQueries,
    spare: LimitQueries,
}

impl LineSearch {
    /// A line search from the positions `x` on a sheet of rest diagonal `diagonal` (m),
    /// moving no node by more than `max_move` (m) in one step.
    pub(super) fn new(x: &[Vector3<f64>], max_move: f64, diagonal: f64) -> Self {
        Self {
            max_move,
            diagonal,
            trial: x.to_vec(),
            candidate: x.to_vec(),
            accepted: LimitQueries::default(),
            tested: LimitQueries::default(),
            spare: LimitQueries::default(),
        }
    }

    /// The direction to search along from `x`: the Newton `step` of the matrix `system`
    /// last factored, with `rhs = −g`. Where the full step moves no node by more than the
    /// largest move, it is the search's first trial, evaluated here; where the limit
    /// penalties' model misses the force at its end by more than `threshold` (N) on some
    /// triangles, the step corrected for them ([`corrected_step`]) replaces it if it still
    /// descends: a penalty flat inside its limit lets a full step carry a strain point far
    /// across it. An error if the direction is not finite.
    pub(super) fn direction(
        &mut self,
        objective: &ShellObjective<'_>,
        x: &[Vector3<f64>],
        system: &mut SparseSystem,
        step: Vec<f64>,
        rhs: &[f64],
        threshold: f64,
    ) -> Result<SearchDirection, ShellError> {
        let mut step = step;
        let mut largest_move = largest(&step);
        let mut full_step_energy = None;
        if self.max_move >= largest_move {
            place(&mut self.trial, x, &step, 1.0, system);
            let at_full_step = objective.value_recording(&self.trial, &mut self.tested);
            // −gᵀp is positive for the Newton step, since H + μI is positive definite;
            // a correction is kept only if it stays so.
            let corrected = corrected_step(objective.model, x, system, &step, &self.accepted, &self.tested, threshold)
                .filter(|p| descent_along(p, rhs) > 0.0);
            match corrected {
                Some(corrected) => {
                    step = corrected;
                    largest_move = largest(&step);
                }
                None => full_step_energy = Some(at_full_step),
            }
        }
        let descent = descent_along(&step, rhs);
        if !largest_move.is_finite() || !descent.is_finite() {
            return Err(ShellError::Numerical("the Newton step is not finite".into()));
        }
        Ok(SearchDirection { step, largest: largest_move, descent, full_step_energy })
    }

    /// Moves `x` (energy `energy`) along `direction` to a point of sufficient decrease
    /// (Armijo), starting from the step length that keeps every move within the largest
    /// move. A cut step is refined by geometric bisection between the accepted and
    /// the last rejected length: two more energies, where raising μ and refactoring would
    /// cost a factorization. Returns the backtracks taken, or `None` when no decrease is
    /// representable (`x` then unchanged).
    pub(super) fn run(
        &mut self,
        objective: &ShellObjective<'_>,
        x: &mut [Vector3<f64>],
        system: &SparseSystem,
        direction: &SearchDirection,
        energy: f64,
    ) -> Option<usize> {
        let SearchDirection { ref step, largest, descent, mut full_step_energy } = *direction;
        let mut alpha = (self.max_move / largest).min(1.0);
        let mut backtracks = 0;
        // The last step length rejected (the bracket's upper end once one is cut).
        let mut rejected = alpha;
        loop {
            let trial_energy = match full_step_energy.take() {
                Some(known) => known,
                None => {
                    place(&mut self.trial, x, step, alpha, system);
                    objective.value_recording(&self.trial, &mut self.tested)
                }
            };
            // Below round-off of the energy the decrease is noise: trust the model.
            let negligible = alpha * descent <= 1e-11 * energy.abs().max(f64::MIN_POSITIVE) && trial_energy.is_finite();
            if negligible || energy - trial_energy >= ARMIJO * alpha * descent {
                if backtracks > 0 {
                    // A cut step: its interpolated length is often far below the
                    // energy's minimizer along the step (the clamp at a tenth,
                    // where a penalty rises steeply past a limit). Geometric
                    // bisection of [accepted, rejected] keeps lower energies.
                    let mut best = trial_energy;
                    for _ in 0..CUT_STEP_REFINEMENTS {
                        let middle = (alpha * rejected).sqrt();
                        place(&mut self.candidate, x, step, middle, system);
                        let candidate_energy = objective.value_recording(&self.candidate, &mut self.spare);
                        if candidate_energy < best && energy - candidate_energy >= ARMIJO * middle * descent {
                            (best, alpha) = (candidate_energy, middle);
                            std::mem::swap(&mut self.trial, &mut self.candidate);
                            std::mem::swap(&mut self.tested, &mut self.spare);
                        } else {
                            rejected = middle;
                        }
                    }
                }
                x.copy_from_slice(&self.trial);
                std::mem::swap(&mut self.accepted, &mut self.tested);
                return Some(backtracks);
            }
            rejected = alpha;
            backtracks += 1;
            if backtracks > MAX_BACKTRACKS || alpha * largest <= 1e-14 * self.diagonal || descent <= 0.0 {
                // No decrease is representable: the energy is flat to round-off.
                return None;
            }
            // Minimizer of the quadratic through E(0), E'(0) = −descent and
            // E(α), safeguarded to [α/10, α/2] (Nocedal & Wright eq. 3.57).
            let curvature = trial_energy - energy + alpha * descent;
            let interpolated = if trial_energy.is_finite() && curvature > 0.0 {
                0.5 * descent * alpha * alpha / curvature
            } else {
                0.1 * alpha
            };
            alpha = interpolated.clamp(0.1 * alpha, 0.5 * alpha);
        }
    }
}
