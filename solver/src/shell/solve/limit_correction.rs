//! A Newton step corrected where the quadratic model of a limit penalty is far
//! off. A triangle just inside its limit has no penalty curvature in Newton's
//! model, so a step can carry it deep outside (where `k d̂³` then needs
//! many halvings of d̂ to come back: Newton at a double root); one far outside
//! is only half brought back. Both are the cubic's own nonlinearity, which the
//! Taylor model of `Ā k d̂³` at the current d̂ misses.
//!
//! For the few triangles whose penalty force at the full step's end differs
//! most from the model's (measured at the line search's first trial, so it
//! costs no extra energy when nothing is corrected), the cubic is taken
//! exactly along the linearized depth `d̂ + J p`. With `K = L Lᵀ` the factored
//! Newton matrix, the minimizer of that model is `p = p₀ − K⁻¹ Jᵀ q′(δ)`, where
//! δ ∈ ℝˢ minimizes the small convex function
//! `½(δ − δ₀)ᵀ W⁻¹ (δ − δ₀) + Σᵢ qᵢ(δᵢ)`, `W = J K⁻¹ Jᵀ = YᵀY` with
//! `Y = L⁻¹ Jᵀ`, `δ₀ = J p₀`, and `qᵢ` the cubic's remainder beyond its
//! Taylor model (the Schur complement of a low-rank change: s sparse forward
//! solves and one backward solve with the kept factor, no factorization).
//!
//! Only smoothed (spline) limits take part: the mesh distance is flat within
//! each facet's prism, so its linearization along a step misses the next
//! facet (facet hopping, `docs/shell-convergence.md`) and the exact cubic
//! along it is no better a model.

use crate::shell::energy::model::{Limit, LimitDepth, ShellModel};
use crate::shell::limits::queries::LimitQueries;
use crate::shell::linalg::sparse_system::SparseSystem;
use nalgebra::{DVector, Vector3};

/// Most triangle limits corrected in one step (the benchmark sheets took
/// fewer iterations with 16 than with 8, and no fewer with 32).
const MAX_CORRECTED: usize = 16;

/// Triangles per limit ranked by the misprediction of their depth change
/// before their nodal force errors are computed.
const CANDIDATES: usize = 64;

/// Newton iterations on the reduced problem (dense, s ≤ 16 unknowns).
const REDUCED_ITERATIONS: usize = 200;

/// The remainder `q(δ) = φ(d+δ) − φ(d) − φ′(d)δ − ½φ″(d)δ²` of
/// `φ(d) = w·max(d, 0)³` beyond its Taylor model at `d`, and its first two derivatives.
fn remainder(weight: f64, depth: f64, delta: f64) -> (f64, f64, f64) {
    let (d, e) = (depth.max(0.0), (depth + delta).max(0.0));
    (
        weight * (e.powi(3) - d.powi(3) - 3.0 * d * d * delta - 3.0 * d * delta * delta),
        3.0 * weight * (e * e - d * d - 2.0 * d * delta),
        6.0 * weight * (e - d),
    )
}

/// The full Newton step `step` (of the matrix `system` last factored),
/// corrected for the triangles whose penalty force at the step's end (whose
/// limit queries `at_trial` holds) the model misses by more than `threshold`
/// (N); `at_x` holds the queries of the current positions `x`. `None` if there
/// are none, or if the records do not fit.
pub fn corrected_step(
    model: &ShellModel,
    x: &[Vector3<f64>],
    system: &mut SparseSystem,
    step: &[f64],
    at_x: &LimitQueries,
    at_trial: &LimitQueries,
    threshold: f64,
) -> Option<Vec<f64>> {
    let limits = mispredicted_limits(model, x, at_x, at_trial, threshold)?;
    if limits.is_empty() {
        return None;
    }
    cubic_model_step(system, step, &limits)
}

/// Up to [`MAX_CORRECTED`] triangle limits, largest first, whose penalty force
/// at the trial point the Taylor model at `x` misses by more than `threshold`
/// (the remainder's derivative times the largest nodal entry of `∂d̂/∂x`).
fn mispredicted_limits(
    model: &ShellModel,
    x: &[Vector3<f64>],
    at_x: &LimitQueries,
    at_trial: &LimitQueries,
    threshold: f64,
) -> Option<Vec<LimitDepth>> {
    let triangles = model.sheet.triangles.len();
    if !at_x.holds(x, triangles) || at_trial.stretch.len() != triangles || at_trial.bend.len() != triangles {
        return None;
    }
    let mut selected: Vec<(f64, LimitDepth)> = Vec::new();
    for (limit, boundary, now, then) in [
        (Limit::Stretch, &model.limits.stretch, &at_x.stretch, &at_trial.stretch),
        (Limit::Bend, &model.limits.bend, &at_x.bend, &at_trial.bend),
    ] {
        if !boundary.is_smoothed() {
            continue;
        }
        let diagonal = boundary.diagonal();
        let trial_depth = |t: usize| then[t].distance / diagonal;
        let mut ranked: Vec<(f64, usize)> = (0..triangles)
            .map(|t| {
                let depth = now[t].distance / diagonal;
                (remainder(1.0, depth, trial_depth(t) - depth).1.abs(), t)
            })
            .filter(|&(error, _)| error > 0.0)
            .collect();
        let keep = CANDIDATES.min(ranked.len());
        if keep == 0 {
            continue;
        }
        ranked.select_nth_unstable_by(keep - 1, |a, b| b.0.total_cmp(&a.0));
        for &(_, t) in &ranked[..keep] {
            let depth = model.limit_depth(x, t, limit)?;
            let largest = depth.nodes.iter().fold(0.0_f64, |m, (_, g)| m.max(g.abs().max()));
            let force = remainder(depth.weight, depth.depth, trial_depth(t) - depth.depth).1.abs() * largest;
            if force > threshold {
                selected.push((force, depth));
            }
        }
    }
    selected.sort_by(|a, b| b.0.total_cmp(&a.0));
    selected.truncate(MAX_CORRECTED);
    Some(selected.into_iter().map(|(_, depth)| depth).collect())
}

/// The minimizer of Newton's model with the penalties of `limits` cubic along
/// their linearized depths, from the model's step `step = K⁻¹ r` (K the
/// matrix `system` last factored). `None` if no factor is current or W is not
/// positive definite (dependent depth gradients).
fn cubic_model_step(system: &mut SparseSystem, step: &[f64], limits: &[LimitDepth]) -> Option<Vec<f64>> {
    let s = limits.len();
    let columns: Vec<Vec<(usize, f64)>> = limits
        .iter()
        .map(|depth| {
            depth
                .nodes
                .iter()
                .filter_map(|(node, g)| system.dof(*node).map(|dof| (dof, *g)))
                .flat_map(|(dof, g)| (0..3).map(move |k| (dof + k, g[k])))
                .collect()
        })
        .collect();
    let y = system.forward_solve_sparse(&columns)?;
    let w_inverse = y.tr_mul(&y).cholesky()?.inverse();
    let delta0 = DVector::from_fn(s, |i, _| columns[i].iter().map(|&(dof, g)| g * step[dof]).sum::<f64>());
    let remainders = |delta: &DVector<f64>| -> Vec<(f64, f64, f64)> {
        limits.iter().zip(delta.iter()).map(|(l, &d)| remainder(l.weight, l.depth, d)).collect()
    };
    let objective = |delta: &DVector<f64>| {
        let offset = delta - &delta0;
        0.5 * offset.dot(&(&w_inverse * &offset)) + remainders(delta).iter().map(|r| r.0).sum::<f64>()
    };
    // Damped Newton on the reduced function: convex (its Hessian is at least
    // the penalties' own curvature at δ), C², and only s-dimensional.
    let mut delta = delta0.clone();
    let mut value = objective(&delta);
    for _ in 0..REDUCED_ITERATIONS {
        let mut gradient = &w_inverse * (&delta - &delta0);
        let mut hessian = w_inverse.clone();
        for (i, (_, first, second)) in remainders(&delta).into_iter().enumerate() {
            gradient[i] += first;
            hessian[(i, i)] += second;
        }
        let Some(factor) = hessian.cholesky() else { break };
        let direction = -factor.solve(&gradient);
        let slope = gradient.dot(&direction);
        if slope.is_nan() || slope >= 0.0 {
            break;
        }
        let accepted = (0..60).map(|halvings| 0.5_f64.powi(halvings)).find_map(|length| {
            let candidate = &delta + &direction * length;
            let candidate_value = objective(&candidate);
            (candidate_value <= value + 1e-4 * length * slope).then_some((candidate, candidate_value, length))
        });
        let Some((candidate, candidate_value, length)) = accepted else { break };
        let moved = direction.amax() * length;
        (delta, value) = (candidate, candidate_value);
        if moved <= 1e-12 * delta.amax() {
            break;
        }
    }
    let forces = DVector::from_iterator(s, remainders(&delta).into_iter().map(|r| r.1));
    let back = system.backward_solve((&y * forces).as_slice())?;
    Some(step.iter().zip(&back).map(|(p, b)| p - b).collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shell::energy::model::{ShellMaterial, ShellModel};
    use crate::shell::fixtures::synthetic_limits;
    use crate::shell::linalg::hessian_sink::HessianSink;
    use crate::shell::linalg::sparse_system::tests::add_dominant_blocks;
    use crate::shell::mesh::sheet::SheetMesh;

    #[test]
    fn the_remainder_is_the_cubic_beyond_its_taylor_model() {
        for (depth, delta) in [(2e-3_f64, 5e-4), (2e-3, -1.5e-3), (2e-3, -4e-3), (-1e-3, 3e-3), (-1e-3, 5e-4)] {
            let phi = |d: f64| 7.0 * d.max(0.0).powi(3);
            let d = depth.max(0.0);
            let taylor = phi(depth) + 21.0 * d * d * delta + 21.0 * d * delta * delta;
            let (q, first, second) = remainder(7.0, depth, delta);
            assert!((q - (phi(depth + delta) - taylor)).abs() < 1e-18, "{depth} {delta}");
            let h = 1e-7;
            let fd = (remainder(7.0, depth, delta + h).0 - remainder(7.0, depth, delta - h).0) / (2.0 * h);
            assert!((fd - first).abs() <= 1e-6 * first.abs().max(1e-9), "{fd} {first}");
            let fd2 = (remainder(7.0, depth, delta + h).1 - remainder(7.0, depth, delta - h).1) / (2.0 * h);
            assert!((fd2 - second).abs() <= 1e-6 * second.abs().max(1e-9), "{fd2} {second}");
        }
    }

    /// The corrected step is the exact minimizer of the model with the given
    /// penalties cubic along their linearized depths: its gradient
    /// `K p − r + Σ Jᵢᵀ q′ᵢ(Jᵢ p)` vanishes (checked on the dense matrix).
    #[test]
    fn the_corrected_step_minimizes_the_model_with_the_cubic_exact() {
        let model = ShellModel::new(
            SheetMesh::rectangle(0.1, 0.1, 11, 11).unwrap(),
            ShellMaterial::default(),
            synthetic_limits().unwrap(),
        )
        .unwrap();
        let (nodes, sets) = (model.sheet.nodes.len(), model.coupled_node_sets());
        let mut system = SparseSystem::new(&model.sheet.nodes, &vec![false; nodes], &sets).unwrap();
        let mut dense = add_dominant_blocks(&mut system, &sets);
        // Three depths over overlapping node sets: one entering from inside,
        // one outside, one leaving; weights large enough to bend the step.
        // Each over the nodes of one coupled set (a triangle's stencil), two of them overlapping.
        let limits: Vec<LimitDepth> = [(-0.01, 2000.0, 60, -1.0), (0.012, 3000.0, 61, 1.0), (0.02, 1500.0, 130, 1.0)]
            .iter()
            .map(|&(depth, weight, set, sign)| LimitDepth {
                depth,
                weight,
                nodes: sets[set]
                    .iter()
                    .map(|&v| (v, Vector3::new(1.0 + 0.1 * (v % 5) as f64, -0.5, 0.3 * (v % 3) as f64) * sign))
                    .collect(),
            })
            .collect();
        // The Newton matrix holds each penalty's Taylor curvature 6w d̂ J Jᵀ.
        for limit in &limits {
            for (a, ga) in &limit.nodes {
                for (b, gb) in limit.nodes.iter().filter(|(b, _)| b <= a) {
                    let block = ga * gb.transpose() * (6.0 * limit.weight * limit.depth.max(0.0));
                    system.add_block(*a, *b, &block);
                    dense.add_block(*a, *b, &block);
                }
            }
        }
        let rhs_by_node = DVector::from_fn(3 * nodes, |i, _| ((i * 37) % 11) as f64 - 5.0);
        let mut rhs = vec![0.0; system.size()];
        for v in 0..nodes {
            let dof = system.dof(v).unwrap();
            rhs[dof..dof + 3].copy_from_slice(&rhs_by_node.as_slice()[3 * v..3 * v + 3]);
        }
        let step = system.solve(&rhs, 0.0).unwrap().unwrap();
        let corrected = cubic_model_step(&mut system, &step, &limits).unwrap();
        let by_node = |p: &[f64]| DVector::from_fn(3 * nodes, |i, _| p[system.dof(i / 3).unwrap() + i % 3]);
        let (p, p0) = (by_node(&corrected), by_node(&step));
        let mut gradient = &dense * &p - &rhs_by_node;
        for limit in &limits {
            let linear: f64 = limit.nodes.iter().map(|(v, g)| g.dot(&p.fixed_rows::<3>(3 * v))).sum();
            let force = remainder(limit.weight, limit.depth, linear).1;
            for (v, g) in &limit.nodes {
                let mut rows = gradient.fixed_rows_mut::<3>(3 * v);
                rows += g * force;
            }
        }
        assert!(gradient.norm() < 1e-9 * rhs_by_node.norm(), "model gradient {:e}", gradient.norm());
        // And the cubic terms matter: the entering depth ends well short of the Taylor model's.
        let depth_change = |p: &DVector<f64>, l: &LimitDepth| -> f64 {
            l.nodes.iter().map(|(v, g)| g.dot(&p.fixed_rows::<3>(3 * v))).sum()
        };
        let changes: Vec<(f64, f64)> = limits.iter().map(|l| (depth_change(&p0, l), depth_change(&p, l))).collect();
        assert!(changes.iter().any(|(taylor, cubic)| (taylor - cubic).abs() > 0.1 * taylor.abs()), "{changes:?}");
    }
}
