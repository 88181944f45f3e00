//! A start for Newton that is not flat: the sheet's linear sag under its load,
//! scaled to the minimum of the true objective along it.
//!
//! Why: a flat sheet has no out-of-plane membrane stiffness (zero stress, so
//! zero geometric stiffness), and only the weak bending regularizer and
//! Newton's shift resist a transverse load. From the flat start Newton's
//! first step is capped at a fraction of the sheet and backtracked, and
//! hundreds of damped iterations follow before the load is carried by the
//! membrane (docs/shell-convergence.md).
//!
//! The linearization at the flat rest state is a Kirchhoff plate (the bending
//! regularizer's Hessian out of plane, the membrane's in plane, decoupled):
//! `H w = −g` is its linear deflection under the load (Timoshenko &
//! Woinowsky-Krieger 1959, §§ 4, 66: `D ∇⁴w = p`). Its size is meaningless,
//! since the regularizer is weak (a 0.5 N load would sag a 0.1 m plate by
//! metres), but its shape is a sag with the right supports and load. Its size
//! is fixed by minimizing `φ(s) = Π(x + s w)` over `s ≥ 0`, an exact line
//! search on the objective Newton minimizes (Nocedal & Wright 2006, §3.1), so
//! along that shape the start carries the load as well as it can.

use crate::shell::energy::objective::ShellObjective;
use crate::shell::linalg::sparse_system::SparseSystem;
use crate::shell::ShellError;
use nalgebra::Vector3;

/// What the pre-sag did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PreSagReport {
    /// Scale s of the linear sag `w` (dimensionless; 0: the start was kept).
    pub scale: f64,
    /// Largest nodal move (m).
    pub largest_move: f64,
    /// Objective value before (J).
    pub energy_before: f64,
    /// Objective value after (J).
    pub energy_after: f64,
    /// Gradient evaluations of the line search.
    pub evaluations: usize,
    /// Cholesky factorizations (1 once the linear sag was solved, else 0).
    pub factorizations: usize,
}

/// The line search stops once `|φ'(s)| ≤ SLOPE_TOLERANCE · |φ'(0)|`.
const SLOPE_TOLERANCE: f64 = 1e-3;

/// Gradient evaluations before the line search stops tightening its bracket.
const MAX_EVALUATIONS: usize = 60;

/// First trial move of the bracket search, as a fraction of the rest diagonal.
const FIRST_MOVE: f64 = 0.01;

fn moved(x: &[Vector3<f64>], direction: &[Vector3<f64>], s: f64) -> Vec<Vector3<f64>> {
    x.iter().zip(direction).map(|(p, w)| p + w * s).collect()
}

/// The slope `φ'(s) = ∇Π(x + s w) · w` (J); `None` where Π is undefined
/// (a hinge degenerated or the energy overflowed).
fn slope(objective: &ShellObjective<'_>, x: &[Vector3<f64>], direction: &[Vector3<f64>], s: f64) -> Option<f64> {
    let (value, gradient) = objective.value_gradient(&moved(x, direction, s), None).ok()?;
    value.is_finite().then(|| gradient.iter().zip(direction).map(|(g, w)| g.dot(w)).sum())
}

/// Moves the free nodes of `x` (m) along the linear sag of `objective` at `x`
/// to the minimum of the objective along it. `system` must have been built for
/// the objective's sheet and clamps; its values are overwritten. Keeps `x`
/// (scale 0) when the Hessian at `x` is not positive definite (nothing holds
/// the sheet), when `x` is already an equilibrium, or when no move lowers the
/// objective.
pub fn pre_sag(
    objective: &ShellObjective<'_>,
    x: &mut [Vector3<f64>],
    system: &mut SparseSystem,
) -> Result<PreSagReport, ShellError> {
    system.clear();
    let (energy_before, gradient) = objective.value_gradient(x, Some(&mut *system))?;
    let kept = |evaluations, factorizations| PreSagReport {
        scale: 0.0,
        largest_move: 0.0,
        energy_before,
        energy_after: energy_before,
        evaluations,
        factorizations,
    };
    let mut rhs = vec![0.0; system.size()];
    for (node, g) in gradient.iter().enumerate() {
        if let Some(dof) = system.dof(node) {
            for k in 0..3 {
                rhs[dof + k] = -g[k];
            }
        }
    }
    let Some(step) = system.solve(&rhs, 0.0)? else { return Ok(kept(0, 1)) };
    let direction: Vec<Vector3<f64>> = (0..x.len())
        .map(|node| system.dof(node).map_or(Vector3::zeros(), |d| Vector3::new(step[d], step[d + 1], step[d + 2])))
        .collect();
    let largest = direction.iter().fold(0.0_f64, |m, w| m.max(w.abs().max()));
    // φ'(0) = gᵀw = −gᵀH⁻¹g < 0 unless g = 0 (H positive definite).
    let initial: f64 = gradient.iter().zip(&direction).map(|(g, w)| g.dot(w)).sum();
    if !(largest.is_finite() && largest > 0.0 && initial < 0.0) {
        return Ok(kept(0, 1));
    }
    // Bracket the minimizer: double the move from a hundredth of the sheet
    // until the slope turns non-negative or Π is undefined.
    let mut low = 0.0;
    let mut high = FIRST_MOVE * objective.model.sheet.diagonal() / largest;
    let mut evaluations = 0;
    while evaluations < MAX_EVALUATIONS {
        evaluations += 1;
        match slope(objective, x, &direction, high) {
            Some(d) if d < 0.0 => {
                low = high;
                high *= 2.0;
            }
            _ => break,
        }
    }
    // Bisection on the slope: φ'(low) < 0, φ'(high) ≥ 0 or undefined.
    while evaluations < MAX_EVALUATIONS {
        let mid = 0.5 * (low + high);
        evaluations += 1;
        match slope(objective, x, &direction, mid) {
            Some(d) if d.abs() <= SLOPE_TOLERANCE * initial.abs() => {
                low = mid;
                break;
            }
            Some(d) if d < 0.0 => low = mid,
            _ => high = mid,
        }
    }
    if low == 0.0 {
        return Ok(kept(evaluations, 1));
    }
    let start = moved(x, &direction, low);
    let energy_after = objective.value(&start);
    if energy_after >= energy_before || !energy_after.is_finite() {
        return Ok(kept(evaluations, 1));
    }
    x.copy_from_slice(&start);
    Ok(PreSagReport {
        scale: low,
        largest_move: low * largest,
        energy_before,
        energy_after,
        evaluations,
        factorizations: 1,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shell::energy::loads::{Loads, PointForce};
    use crate::shell::energy::model::{ShellMaterial, ShellModel};
    use crate::shell::fixtures::synthetic_limits;
    use crate::shell::mesh::sheet::SheetMesh;
    use crate::shell::solve::statics::CONTINUATION_DECADES;

    /// The paper's 217-node disk (r = 14 mm), rim clamped, `load` (N) down at
    /// its centre and `gravity` (m/s²) down, at the first continuation stage's penalty.
    fn loaded_disk(load: f64, gravity: f64) -> (ShellModel, Loads, SparseSystem) {
        let mut model =
            ShellModel::new(SheetMesh::disk(0.014, 8).unwrap(), ShellMaterial::default(), synthetic_limits().unwrap())
                .unwrap();
        model.set_penalty_scale(10f64.powi(-CONTINUATION_DECADES));
        let loads = Loads {
            gravity: Vector3::new(0.0, 0.0, -gravity),
            point_forces: vec![PointForce { node: 0, force: Vector3::new(0.0, 0.0, -load) }],
            clamped: model.topology.is_boundary_node.clone(),
        };
        let system = SparseSystem::new(&model.sheet.nodes, &loads.clamped, &model.coupled_node_sets()).unwrap();
        (model, loads, system)
    }

    #[test]
    fn the_sag_is_out_of_plane_and_stops_where_the_objective_is_stationary() {
        let (model, loads, mut system) = loaded_disk(0.5, 9.81);
        let objective = ShellObjective::new(&model, &loads, None);
        let rest = model.sheet.nodes.clone();
        let mut x = rest.clone();
        let report = pre_sag(&objective, &mut x, &mut system).unwrap();
        assert_eq!(report.factorizations, 1);
        assert!(report.scale > 0.0 && report.energy_after < report.energy_before, "{report:?}");
        assert_eq!(report.energy_after, objective.value(&x));
        // The flat state's linearization decouples: the load is transverse, so the sag is too.
        let mut largest = 0.0_f64;
        for ((p, q), clamped) in x.iter().zip(&rest).zip(&loads.clamped) {
            assert!((p.xy() - q.xy()).norm() <= 1e-15, "in-plane move {:?}", p - q);
            if *clamped {
                assert_eq!(p, q);
            }
            largest = largest.max((p - q).abs().max());
        }
        assert_eq!(largest, report.largest_move);
        // The centre goes down by millimetres (the equilibrium of this stage sags 3.8 mm).
        assert!(x[0].z < -1e-3 && x[0].z > -6e-3, "centre at {} m", x[0].z);
        // φ(t) = Π(rest + t (x − rest)) is stationary at t = 1 (central
        // differences) relative to its slope at t = 0, and a minimum there.
        let along = |t: f64| -> f64 {
            let y: Vec<_> = rest.iter().zip(&x).map(|(q, p)| q + (p - q) * t).collect();
            objective.value(&y)
        };
        let (_, gradient) = objective.value_gradient(&rest, None).unwrap();
        let initial: f64 = gradient.iter().zip(x.iter().zip(&rest)).map(|(g, (p, q))| g.dot(&(p - q))).sum();
        assert!(initial < 0.0);
        let h = 1e-4;
        let slope = (along(1.0 + h) - along(1.0 - h)) / (2.0 * h);
        assert!(slope.abs() <= 2.0 * SLOPE_TOLERANCE * initial.abs(), "slope {slope} J, initial {initial} J");
        assert!(along(0.9) > along(1.0) && along(1.1) > along(1.0));
    }

    #[test]
    fn an_unloaded_sheet_stays_at_rest() {
        let (model, loads, mut system) = loaded_disk(0.0, 0.0);
        let objective = ShellObjective::new(&model, &loads, None);
        let mut x = model.sheet.nodes.clone();
        let report = pre_sag(&objective, &mut x, &mut system).unwrap();
        assert_eq!(report.scale, 0.0);
        assert_eq!(report.energy_after, report.energy_before);
        assert_eq!(x, model.sheet.nodes);
    }
}
