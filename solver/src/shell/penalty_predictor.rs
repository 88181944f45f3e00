//! A continuation predictor for the penalty stiffness: the tangent of the
//! equilibrium path `g(q(k), k) = 0` with respect to k,
//! `dq/dk = −H⁻¹ ∂g/∂k` (Allgower & Georg 1990, "Numerical Continuation
//! Methods", §2.2, the Euler predictor), moves the previous stage's
//! equilibrium towards the next stage's.
//!
//! The energy is linear in k (paper eq. 5: `k d̂³` per triangle), so
//! `∂g/∂k = ∇P` with P the penalty energy per unit k, and `Δk ∂g/∂k` is exactly
//! the difference of the two stages' gradients at the same positions.
//!
//! The path is not straight in k: an active triangle balances a force f with
//! `3k d̂² ∝ f`, so its violation and the positions go as `q∞ + a k^(−1/2)`.
//! Along that law the move from k to `r k` is [`path_fraction`]`(r)` times the
//! Euler step `(r − 1) k dq/dk`: 0.1519 for a decade, where an exact line
//! search along the tangent on the 2,500-node sheet found 0.146–0.156
//! (docs/shell-convergence.md).

use super::loads::Loads;
use super::model::ShellModel;
use super::objective::Objective;
use super::sparse_system::SparseSystem;
use super::ShellError;
use nalgebra::Vector3;

/// What the predictor did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PredictorReport {
    /// Whether the predicted start replaced the plain one.
    pub accepted: bool,
    /// The next stage's objective at the plain start (J).
    pub energy_plain: f64,
    /// The next stage's objective at the predicted start (J; `+∞` if the
    /// tangent could not be solved or the objective is undefined there).
    pub energy_predicted: f64,
    /// Largest nodal move of the prediction (m; 0 if none was made).
    pub largest_move: f64,
    /// Cholesky factorizations (1: the tangent's).
    pub factorizations: usize,
}

/// The fraction of the Euler step `(r − 1) k dq/dk` that follows the path
/// `q(k) = q∞ + a k^(−1/2)` from k to `r k` exactly:
/// `(r^(−1/2) − 1) / ((r − 1) · (−1/2))` = `2 (1 − r^(−1/2)) / (r − 1)`; 1 in the
/// limit r → 1 (the tangent itself). `ratio` must exceed 1.
pub fn path_fraction(ratio: f64) -> f64 {
    2.0 * (1.0 - ratio.powf(-0.5)) / (ratio - 1.0)
}

/// `Δk ∂g/∂k` per node (N): the gradient of the objective at penalty scale
/// `to` minus that at `from`, both at `x` (m); exact, as the objective is
/// linear in k. Leaves `model` at scale `to`.
pub fn penalty_gradient_change(
    model: &mut ShellModel,
    loads: &Loads,
    x: &[Vector3<f64>],
    from: f64,
    to: f64,
) -> Result<Vec<Vector3<f64>>, ShellError> {
    model.set_penalty_scale(from);
    let (_, before) = Objective::new(model, loads, None).value_gradient(x, None)?;
    model.set_penalty_scale(to);
    let (_, after) = Objective::new(model, loads, None).value_gradient(x, None)?;
    Ok(after.iter().zip(&before).map(|(a, b)| a - b).collect())
}

/// From an equilibrium `x` (m) at penalty scale `from`, moves the free nodes
/// of `x` to `x + path_fraction(to / from) · (k_to − k_from) dq/dk` when that
/// lowers the objective at scale `to` below its value at `x`; otherwise `x`
/// is kept. The Hessian is assembled at `x` and scale `from` into `system`
/// (built for this model's sheet and clamps; its values are overwritten).
/// Leaves `model` at scale `to`. Errors if `to` does not exceed `from` > 0.
pub fn predict_stage_start(
    model: &mut ShellModel,
    loads: &Loads,
    x: &mut [Vector3<f64>],
    system: &mut SparseSystem,
    from: f64,
    to: f64,
) -> Result<PredictorReport, ShellError> {
    if !(from > 0.0 && to > from && to.is_finite()) {
        return Err(ShellError::Input(format!("penalty scales must grow from a positive one, got {from} -> {to}")));
    }
    let change = penalty_gradient_change(model, loads, x, from, to)?;
    let energy_plain = Objective::new(model, loads, None).value(x);
    model.set_penalty_scale(from);
    system.clear();
    let assembled = Objective::new(model, loads, None).value_gradient(x, Some(&mut *system));
    model.set_penalty_scale(to);
    assembled?;
    let mut rhs = vec![0.0; system.size()];
    for (node, c) in change.iter().enumerate() {
        if let Some(dof) = system.dof(node) {
            for k in 0..3 {
                rhs[dof + k] = -c[k];
            }
        }
    }
    let mut report = PredictorReport {
        accepted: false,
        energy_plain,
        energy_predicted: f64::INFINITY,
        largest_move: 0.0,
        factorizations: 1,
    };
    // (k_to − k_from) dq/dk = −H⁻¹ (Δk ∂g/∂k); `None`: H is not positive definite.
    let Some(tangent) = system.solve(&rhs, 0.0)? else { return Ok(report) };
    let fraction = path_fraction(to / from);
    let predicted: Vec<Vector3<f64>> = (0..x.len())
        .map(|node| match system.dof(node) {
            Some(d) => x[node] + Vector3::new(tangent[d], tangent[d + 1], tangent[d + 2]) * fraction,
            None => x[node],
        })
        .collect();
    report.energy_predicted = Objective::new(model, loads, None).value(&predicted);
    if report.energy_predicted < energy_plain {
        report.accepted = true;
        report.largest_move = predicted.iter().zip(x.iter()).fold(0.0_f64, |m, (p, q)| m.max((p - q).abs().max()));
        x.copy_from_slice(&predicted);
    }
    Ok(report)
}

#[cfg(test)]
mod tests {
    use super::super::bench::synthetic_limits;
    use super::super::boundary_shapes::box_mesh;
    use super::super::loads::PointForce;
    use super::super::model::{MaterialLimits, ShellMaterial};
    use super::super::newton::{minimize, NewtonSettings};
    use super::super::sheet::SheetMesh;
    use super::super::strain_boundary::StrainBoundary;
    use super::*;

    /// A 2 × 1 cm strip clamped along x = −1 cm and pulled along +x at its far
    /// corners past a ±0.05 Green-strain box, so the stretch penalty carries the load.
    fn pulled_strip() -> (ShellModel, Loads, SparseSystem) {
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
        let loads = Loads { gravity: Vector3::zeros(), point_forces, clamped };
        let system = SparseSystem::new(&model.sheet.nodes, &loads.clamped, &model.coupled_node_sets()).unwrap();
        (model, loads, system)
    }

    fn largest_difference(a: &[Vector3<f64>], b: &[Vector3<f64>]) -> f64 {
        a.iter().zip(b).fold(0.0, |m, (p, q)| m.max((p - q).abs().max()))
    }

    fn largest_free_residual(model: &ShellModel, loads: &Loads, x: &[Vector3<f64>]) -> f64 {
        let (_, gradient) = Objective::new(model, loads, None).value_gradient(x, None).unwrap();
        gradient.iter().zip(&loads.clamped).filter(|(_, c)| !**c).fold(0.0, |m, (g, _)| m.max(g.abs().max()))
    }

    #[test]
    fn the_fraction_follows_the_inverse_square_root_law() {
        for ratio in [1.5_f64, 10.0, 100.0] {
            // q(r k) − q(k) = a k^(−1/2) (r^(−1/2) − 1); the Euler step is (r − 1) k · (−a/2) k^(−3/2).
            let exact = ratio.powf(-0.5) - 1.0;
            let euler = (ratio - 1.0) * -0.5;
            assert!((path_fraction(ratio) * euler - exact).abs() < 1e-15, "ratio {ratio}");
        }
        assert!((path_fraction(10.0) - 0.151949).abs() < 1e-6);
        assert!((path_fraction(1.0 + 1e-6) - 1.0).abs() < 1e-6);
    }

    #[test]
    fn the_gradient_change_is_delta_k_times_the_k_derivative() {
        let (mut model, loads, _) = pulled_strip();
        // Stretched 8 % along x, past the 5 % limit, with a small out-of-plane wave.
        let x: Vec<_> =
            model.sheet.nodes.iter().map(|p| Vector3::new(1.08 * p.x, p.y, 1e-4 * (300.0 * p.x).sin())).collect();
        let change = penalty_gradient_change(&mut model, &loads, &x, 1.0, 3.0).unwrap();
        let gradient_at = |model: &mut ShellModel, scale: f64| {
            model.set_penalty_scale(scale);
            Objective::new(model, &loads, None).value_gradient(&x, None).unwrap().1
        };
        let h = 1e-3;
        let plus = gradient_at(&mut model, 2.0 + h);
        let minus = gradient_at(&mut model, 2.0 - h);
        let largest = change.iter().fold(0.0_f64, |m, c| m.max(c.abs().max()));
        assert!(largest > 1e-3, "the penalty is active: {largest} N");
        for ((c, p), m) in change.iter().zip(&plus).zip(&minus) {
            // Central difference of ∂g/∂s, times Δs = 2.
            let fd = (p - m) / (2.0 * h) * 2.0;
            assert!((c - fd).abs().max() <= 1e-8 * largest, "{c:?} against {fd:?}");
        }
    }

    #[test]
    fn the_tangent_predicts_the_next_equilibrium_to_second_order() {
        let (mut model, loads, mut system) = pulled_strip();
        let settings = NewtonSettings { force_tolerance: 1e-10, ..NewtonSettings::default() };
        let solve = |model: &ShellModel, x: &mut Vec<Vector3<f64>>, system: &mut SparseSystem| {
            let report = minimize(&Objective::new(model, &loads, None), x, system, &settings).unwrap();
            assert!(report.converged, "{report:?}");
        };
        model.set_penalty_scale(1.0);
        let mut start = model.sheet.nodes.clone();
        solve(&model, &mut start, &mut system);
        let mut next = start.clone();
        model.set_penalty_scale(1.02);
        solve(&model, &mut next, &mut system);
        let mut predicted = start.clone();
        let report = predict_stage_start(&mut model, &loads, &mut predicted, &mut system, 1.0, 1.02).unwrap();
        assert!(report.accepted, "{report:?}");
        assert!(report.energy_predicted < report.energy_plain);
        let moved = largest_difference(&start, &next);
        let error = largest_difference(&predicted, &next);
        assert!(moved > 1e-8, "the equilibrium moves with k: {moved} m");
        assert!(error < 0.02 * moved, "prediction off by {error} m of a {moved} m move");
        for v in (0..start.len()).filter(|&v| loads.clamped[v]) {
            assert_eq!(predicted[v], start[v]);
        }
    }

    #[test]
    fn on_the_loaded_disk_the_predicted_start_is_lower_and_closer_to_balance() {
        let mut model =
            ShellModel::new(SheetMesh::disk(0.014, 8).unwrap(), ShellMaterial::default(), synthetic_limits().unwrap())
                .unwrap();
        let loads = Loads {
            gravity: Vector3::new(0.0, 0.0, -9.81),
            point_forces: vec![PointForce { node: 0, force: Vector3::new(0.0, 0.0, -0.5) }],
            clamped: model.topology.is_boundary_node.clone(),
        };
        let mut system = SparseSystem::new(&model.sheet.nodes, &loads.clamped, &model.coupled_node_sets()).unwrap();
        let (from, to) = (1e-6, 1e-5);
        model.set_penalty_scale(from);
        let mut x = model.sheet.nodes.clone();
        let report =
            minimize(&Objective::new(&model, &loads, None), &mut x, &mut system, &NewtonSettings::default()).unwrap();
        assert!(report.converged, "{report:?}");
        let plain = x.clone();
        let prediction = predict_stage_start(&mut model, &loads, &mut x, &mut system, from, to).unwrap();
        assert!(prediction.accepted, "{prediction:?}");
        assert_eq!(prediction.energy_plain, Objective::new(&model, &loads, None).value(&plain));
        assert_eq!(prediction.energy_predicted, Objective::new(&model, &loads, None).value(&x));
        assert!(prediction.energy_predicted < prediction.energy_plain);
        assert_eq!(prediction.largest_move, largest_difference(&x, &plain));
        // At the new stiffness the plain start is out of balance by 9× the old
        // penalty forces; the predicted start much less.
        let before = largest_free_residual(&model, &loads, &plain);
        let after = largest_free_residual(&model, &loads, &x);
        assert!(after < 0.5 * before, "residual {after} N against {before} N");
    }

    #[test]
    fn scales_that_do_not_grow_are_refused() {
        let (mut model, loads, mut system) = pulled_strip();
        let mut x = model.sheet.nodes.clone();
        for (from, to) in [(1.0, 1.0), (0.0, 1.0), (2.0, 1.0), (1.0, f64::INFINITY)] {
            let result = predict_stage_start(&mut model, &loads, &mut x, &mut system, from, to);
            assert!(matches!(result, Err(ShellError::Input(_))), "{from} -> {to}: {result:?}");
        }
        assert_eq!(x, model.sheet.nodes);
    }
}
