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
use crate::shell::linalg::sparse_system::SparseSystem;
use crate::shell::solve::line_search::LineSearch;
use crate::shell::ShellError;
use nalgebra::Vector3;

/// Newton controls.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SparseNewtonSettings {
    /// Iteration cap (factorizations); reaching it ends the solve with
    /// `SparseNewtonTermination::MaxIterations`.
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

/// Why a Newton solve stopped. The names are those of the dense solver's
/// [`crate::newton::Termination`] for the same exits.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SparseNewtonTermination {
    /// The largest free residual force met the tolerance.
    Converged,
    /// The line search stalled with the residual within [`NEAR_TOLERANCE`] times the
    /// tolerance: as good as the energy's precision allows, so counted as converged.
    ConvergedNearTolerance,
    /// The line search found no representable decrease along the Newton step (the energy
    /// is flat to round-off), the residual farther than [`NEAR_TOLERANCE`] times the
    /// tolerance.
    Stalled,
    /// The iteration cap ([`SparseNewtonSettings::max_iterations`]) was reached first.
    MaxIterations,
}

impl SparseNewtonTermination {
    /// Whether the solve counts as converged: [`Self::Converged`] or
    /// [`Self::ConvergedNearTolerance`]. Every caller decides through this.
    pub fn converged(self) -> bool {
        matches!(self, Self::Converged | Self::ConvergedNearTolerance)
    }

    /// How a solve whose line search stalled at `residual` ends: within [`NEAR_TOLERANCE`]
    /// times the tolerance it counts as converged.
    fn stalled(residual: f64, settings: &SparseNewtonSettings, reference: f64) -> Self {
        if residual <= NEAR_TOLERANCE * settings.force_tolerance * reference {
            Self::ConvergedNearTolerance
        } else {
            Self::Stalled
        }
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

/// A solve whose line search stalls counts as converged within this factor of the tolerance
/// ([`SparseNewtonTermination::ConvergedNearTolerance`]).
pub const NEAR_TOLERANCE: f64 = 100.0;

/// Smallest shift μ relative to the largest diagonal entry of H: about 500
/// machine epsilons, where round-off in the factorization decides the pivots.
const SHIFT_FLOOR: f64 = 1e-13;

/// A full step is corrected ([`crate::shell::solve::limit_correction`]) where a triangle's
/// penalty model misses the force at the step's end by more than this fraction of the
/// current residual.
const CORRECTION_FRACTION: f64 = 0.03;

/// The largest force component on a free node (N).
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
    let mut search = LineSearch::new(x, settings.max_step * diagonal, diagonal);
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
                    termination: SparseNewtonTermination::MaxIterations,
                    energy,
                });
            }
            iterations += 1;
            match system.solve(&rhs, mu)? {
                Some(step) => break step,
                None => mu = (4.0 * mu).max(floor),
            }
        };
        let threshold = (CORRECTION_FRACTION * residual).max(settings.force_tolerance * reference);
        let direction = search.direction(objective, x, system, step, &rhs, threshold)?;
        let Some(backtracks) = search.run(objective, x, system, &direction, energy) else {
            let termination = SparseNewtonTermination::stalled(residual, settings, reference);
            return Ok(SparseNewtonReport { iterations, termination, energy });
        };
        mu = if backtracks == 0 { mu / 3.0 } else { mu * 2.0 };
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
