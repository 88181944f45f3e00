//! Newton's method on a [`ShellObjective`] (static equilibrium, or one implicit
//! Euler step): each iteration solves `(H + μI) p = −g` with the PSD sparse
//! Hessian H by Cholesky and backtracks along p on the exact objective until
//! the Armijo condition holds (Nocedal & Wright 2006, "Numerical
//! Optimization", Alg. 3.1 with the safeguarded quadratic interpolation of
//! §3.5). A full step is tried first, so near the solution the iteration is
//! plain Newton, except that a full step whose end the limit penalties' model
//! badly mispredicts is first corrected with the cubic taken exactly for those
//! triangles ([`crate::shell::solve::limit_correction`]); a cut step is refined by geometric
//! bisection between the accepted and the last rejected length (two more
//! energies, fewer factorizations; `docs/shell-convergence.md`). The
//! small shift μ keeps the system positive definite along the nearly free
//! directions of a slack sheet; it shrinks after full steps
//! and grows after cut ones (a Levenberg–Marquardt-style damping, Nielsen
//! 1999), and steps are capped at a fraction of the sheet's size.
//!
//! Why a line search: a limit penalty `k d̂³` is flat inside its boundary, so a
//! Newton step can carry a strain point far across it; backtracking on the same
//! factorization costs energy evaluations only, where raising μ and
//! refactoring costs a factorization per try.
//!
//! Why a second Newton solver beside [`crate::newton`]: that one is dense, with
//! continuous collision detection and retraction for rigid-body contact; this one
//! works on a sheet of up to hundreds of thousands of unknowns and needs a sparse
//! Cholesky factorization whose symbolic analysis is reused at every iteration.

use crate::shell::energy::objective::ShellObjective;
use crate::shell::limits::queries::LimitQueries;
use crate::shell::linalg::sparse_system::SparseSystem;
use crate::shell::solve::limit_correction::corrected_step;
use crate::shell::ShellError;
use nalgebra::Vector3;

/// Newton controls.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SparseNewtonSettings {
    /// Iteration limit (factorizations).
    pub max_iterations: usize,
    /// Converged when the largest free nodal residual force is below this
    /// fraction of the reference force (the largest external nodal force).
    pub force_tolerance: f64,
    /// Largest nodal move of one step as a fraction of the rest diagonal.
    pub max_step: f64,
}

impl Default for SparseNewtonSettings {
    fn default() -> Self {
        Self { max_iterations: 300, force_tolerance: 1e-5, max_step: 0.1 }
    }
}

/// Why a Newton solve stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SparseNewtonTermination {
    /// The largest free residual force met the tolerance.
    Converged,
    /// No decrease was representable any more (the energy is flat to round-off)
    /// with the residual within [`NEAR_TOLERANCE`] times the tolerance: as good as
    /// the energy's precision allows, counted as converged.
    FlatNearTolerance,
    /// No decrease was representable any more, the residual farther from the tolerance.
    Flat,
    /// The iteration limit was reached.
    IterationLimit,
}

impl SparseNewtonTermination {
    /// Whether the solve counts as converged.
    pub fn converged(self) -> bool {
        matches!(self, Self::Converged | Self::FlatNearTolerance)
    }
}

/// What a Newton solve did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SparseNewtonReport {
    /// Newton iterations taken (each one factorization).
    pub iterations: usize,
    /// Why it stopped.
    pub termination: SparseNewtonTermination,
    /// Final objective value (J).
    pub energy: f64,
}

impl SparseNewtonReport {
    /// Whether the solve counts as converged ([`SparseNewtonTermination::converged`]).
    pub fn converged(&self) -> bool {
        self.termination.converged()
    }
}

/// A solve stopped on a flat energy counts as converged within this factor of the tolerance.
pub const NEAR_TOLERANCE: f64 = 100.0;

/// Armijo sufficient-decrease constant c₁ (Nocedal & Wright eq. 3.4).
const ARMIJO: f64 = 1e-4;

/// Smallest shift μ relative to the largest diagonal entry of H: about 500
/// machine epsilons, where round-off in the factorization decides the pivots.
const SHIFT_FLOOR: f64 = 1e-13;

/// Backtracking steps before the line search gives up (α then ≈ 10⁻¹⁸ or less).
const MAX_BACKTRACKS: usize = 60;

/// Geometric bisections of a cut step's bracket (a line-search energy each).
const CUT_STEP_REFINEMENTS: usize = 2;

/// A full step is corrected ([`corrected_step`]) where a triangle's penalty
/// model misses the force at the step's end by more than this fraction of the
/// current residual.
const CORRECTION_FRACTION: f64 = 0.03;

/// `target = x + alpha·step` on the free nodes, `x` on the clamped ones.
fn place(target: &mut [Vector3<f64>], x: &[Vector3<f64>], step: &[f64], alpha: f64, system: &SparseSystem) {
    for (node, t) in target.iter_mut().enumerate() {
        *t = match system.dof(node) {
            Some(dof) => x[node] + Vector3::new(step[dof], step[dof + 1], step[dof + 2]) * alpha,
            None => x[node],
        };
    }
}

fn largest_free(gradient: &[Vector3<f64>], system: &SparseSystem) -> f64 {
    gradient
        .iter()
        .enumerate()
        .filter(|(node, _)| system.dof(*node).is_some())
        .fold(0.0, |m, (_, g)| m.max(g.abs().max()))
}

/// Minimizes `objective` over the free nodes of `x` (clamped nodes, as known to
/// `system`, keep their positions). `system` carries the reused symbolic
/// factorization. The report's [`SparseNewtonTermination`] says why it stopped.
pub fn minimize_sparse(
    objective: &ShellObjective<'_>,
    x: &mut [Vector3<f64>],
    system: &mut SparseSystem,
    settings: &SparseNewtonSettings,
) -> Result<SparseNewtonReport, ShellError> {
    let diagonal = objective.model.sheet.diagonal();
    let external = objective.forces.iter().fold(0.0_f64, |m, f| m.max(f.abs().max()));
    let mut mu: f64 = 0.0;
    let mut reference = external;
    let mut search = LineSearch::new(x);
    let mut rhs = vec![0.0; system.size()];
    let mut iterations = 0;
    loop {
        system.clear();
        let (energy, gradient) = objective.value_gradient_reusing(x, Some(&search.accepted), Some(&mut *system))?;
        let residual = largest_free(&gradient, system);
        if reference <= 0.0 {
            reference = residual;
        }
        if residual <= settings.force_tolerance * reference || residual == 0.0 {
            return Ok(SparseNewtonReport { iterations, termination: SparseNewtonTermination::Converged, energy });
        }
        // The shift starts at, and never drops below, round-off of the largest
        // stiffness. Any larger floor swamps the soft transverse stiffness of
        // a taut sheet (its tension, ~10⁻⁸ of the penalty's) and turns Newton
        // into gradient descent there.
        let floor = SHIFT_FLOOR * system.max_diagonal();
        mu = mu.max(floor);
        for (node, g) in gradient.iter().enumerate() {
            if let Some(dof) = system.dof(node) {
                for k in 0..3 {
                    rhs[dof + k] = -g[k];
                }
            }
        }
        // Factor H + μI, raising μ until it is positive definite.
        let step = loop {
            if iterations >= settings.max_iterations {
                return Ok(SparseNewtonReport {
                    iterations,
                    termination: SparseNewtonTermination::IterationLimit,
                    energy,
                });
            }
            iterations += 1;
            match system.solve(&rhs, mu)? {
                Some(step) => break step,
                None => mu = (4.0 * mu).max(floor),
            }
        };
        // −gᵀp along a step: positive for the Newton step, since H + μI is
        // positive definite; a correction is kept only if it stays so.
        let descent_along = |p: &[f64]| p.iter().zip(&rhs).map(|(p, r)| p * r).sum::<f64>();
        let mut step = step;
        let mut largest = step.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        // The energy at the full step, if it is the line search's first trial.
        let mut full_step_energy = None;
        if settings.max_step * diagonal >= largest {
            place(&mut search.trial, x, &step, 1.0, system);
            let at_full_step = objective.value_recording(&search.trial, &mut search.tested);
            let threshold = (CORRECTION_FRACTION * residual).max(settings.force_tolerance * reference);
            let corrected =
                corrected_step(objective.model, x, system, &step, &search.accepted, &search.tested, threshold)
                    .filter(|p| descent_along(p) > 0.0);
            match corrected {
                Some(corrected) => {
                    step = corrected;
                    largest = step.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
                }
                None => full_step_energy = Some(at_full_step),
            }
        }
        let descent = descent_along(&step);
        if !largest.is_finite() || !descent.is_finite() {
            return Err(ShellError::Numerical("the Newton step is not finite".into()));
        }
        let direction = SearchDirection { step: &step, largest, descent, energy, full_step_energy };
        let Some(backtracks) = search.run(objective, x, system, &direction, settings.max_step * diagonal, diagonal)
        else {
            let termination = if residual <= NEAR_TOLERANCE * settings.force_tolerance * reference {
                SparseNewtonTermination::FlatNearTolerance
            } else {
                SparseNewtonTermination::Flat
            };
            return Ok(SparseNewtonReport { iterations, termination, energy });
        };
        mu = if backtracks == 0 { mu / 3.0 } else { mu * 2.0 };
    }
}

/// One Newton step to search along.
struct SearchDirection<'a> {
    /// The step over the free coordinates.
    step: &'a [f64],
    /// Its largest coordinate.
    largest: f64,
    /// −gᵀp, the energy's decrease rate along it.
    descent: f64,
    /// The energy at the current positions.
    energy: f64,
    /// The energy at the full step, when already evaluated.
    full_step_energy: Option<f64>,
}

/// The backtracking line search and its buffers, reused across iterations.
struct LineSearch {
    trial: Vec<Vector3<f64>>,
    candidate: Vec<Vector3<f64>>,
    /// The limit queries of the last accepted trial (the current x): they spare the
    /// next gradient its queries.
    accepted: LimitQueries,
    /// Those of the trial being tested.
    tested: LimitQueries,
    spare: LimitQueries,
}

impl LineSearch {
    fn new(x: &[Vector3<f64>]) -> Self {
        Self {
            trial: x.to_vec(),
            candidate: x.to_vec(),
            accepted: LimitQueries::default(),
            tested: LimitQueries::default(),
            spare: LimitQueries::default(),
        }
    }

    /// Moves `x` along `direction` to a point of sufficient decrease, starting from
    /// the step length that keeps the largest move within `max_move` (m); `diagonal` is
    /// the sheet's. Returns the backtracks taken, or `None` when no decrease is
    /// representable (`x` then unchanged).
    fn run(
        &mut self,
        objective: &ShellObjective<'_>,
        x: &mut [Vector3<f64>],
        system: &SparseSystem,
        direction: &SearchDirection<'_>,
        max_move: f64,
        diagonal: f64,
    ) -> Option<usize> {
        let SearchDirection { step, largest, descent, energy, mut full_step_energy } = *direction;
        let mut alpha = (max_move / largest).min(1.0);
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
            if backtracks > MAX_BACKTRACKS || alpha * largest <= 1e-14 * diagonal || descent <= 0.0 {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shell::energy::loads::{Loads, PointForce};
    use crate::shell::energy::model::{ShellMaterial, ShellModel};
    use crate::shell::limits::boundary_shapes::box_mesh;
    use crate::shell::limits::material_limits::MaterialLimits;
    use crate::shell::limits::strain_boundary::StrainBoundary;
    use crate::shell::mesh::sheet::SheetMesh;

    /// A 2 × 1 cm strip clamped along x = −1 cm and pulled along +x at its far
    /// corners hard enough to reach a ±0.05 Green-strain box.
    fn pulled_strip() -> (ShellModel, Loads) {
        let limits = MaterialLimits {
            stretch: StrainBoundary::stretch_from_mesh(&box_mesh(Vector3::repeat(-0.05), Vector3::repeat(0.05)))
                .unwrap(),
            bend: StrainBoundary::bending_from_mesh_per_mm(&box_mesh(Vector3::repeat(-0.1), Vector3::repeat(0.1)))
                .unwrap(),
        };
        let material = ShellMaterial { penalty_stiffness: 1e3, ..ShellMaterial::default() };
        let model = ShellModel::new(SheetMesh::rectangle(0.02, 0.01, 4, 2).unwrap(), material, limits).unwrap();
        let clamped: Vec<bool> = model.sheet.nodes.iter().map(|p| p.x < -0.0099).collect();
        let point_forces = (0..model.node_count())
            .filter(|&v| model.sheet.nodes[v].x > 0.0099)
            .map(|node| PointForce { node, force: Vector3::new(0.02, 0.0, 0.0) })
            .collect();
        (model, Loads { gravity: Vector3::zeros(), point_forces, clamped })
    }

    #[test]
    fn converged_solutions_meet_the_force_tolerance_at_the_limit() {
        let (model, loads) = pulled_strip();
        let objective = ShellObjective::new(&model, &loads, None);
        let mut system = SparseSystem::new(&model.sheet.nodes, &loads.clamped, &model.coupled_node_sets()).unwrap();
        let mut x = model.sheet.nodes.clone();
        let settings = SparseNewtonSettings::default();
        let report = minimize_sparse(&objective, &mut x, &mut system, &settings).unwrap();
        assert!(report.converged(), "{report:?}");
        assert!(report.iterations < settings.max_iterations);
        let (energy, gradient) = objective.value_gradient(&x, None).unwrap();
        assert_eq!(energy, report.energy);
        let residual = largest_free(&gradient, &system);
        assert!(residual <= settings.force_tolerance * 0.02, "residual {residual} N");
        // The strip is held by its stretch limit: strain points just outside the box.
        let states = model.triangle_states(&x);
        let worst = states.stretch_distance.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        assert!(worst > 0.0 && worst < 1e-2, "largest normalized violation {worst}");
        for v in (0..x.len()).filter(|&v| loads.clamped[v]) {
            assert_eq!(x[v], model.sheet.nodes[v]);
        }
    }

    #[test]
    fn running_out_of_iterations_is_reported_as_not_converged() {
        let (model, loads) = pulled_strip();
        let objective = ShellObjective::new(&model, &loads, None);
        let mut system = SparseSystem::new(&model.sheet.nodes, &loads.clamped, &model.coupled_node_sets()).unwrap();
        let mut x = model.sheet.nodes.clone();
        let settings = SparseNewtonSettings { max_iterations: 2, ..SparseNewtonSettings::default() };
        let report = minimize_sparse(&objective, &mut x, &mut system, &settings).unwrap();
        assert_eq!(report.iterations, 2);
        assert!(!report.converged());
        assert!(report.energy < objective.value(&model.sheet.nodes));
    }
}
