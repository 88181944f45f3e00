//! A finite patch of elements under gravity, point loads and clamps, to static
//! equilibrium (the native-scale side of the paper's Fig. 9 comparison).

use super::objective::{ExtraEnergy, ScenarioObjective};
use super::tiling::all_pairs;
use super::SolveStats;
use crate::bodies::affine::{self, DOFS_PER_BODY};
use crate::newton::{minimize, NewtonSettings, Objective};
use crate::system::{Body, ContactParams, ContactSystem, Copy};
use nalgebra::{DMatrix, DVector, Vector3};
use std::time::Instant;

/// Loads and supports of a finite patch.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct PatchLoads {
    /// Gravitational acceleration (m/s², i.e. N/kg).
    pub gravity: Vector3<f64>,
    /// Density of the element material (kg/mm³); 1.0e-6 ≈ printed nylon (PA12).
    pub density: f64,
    /// `(body, force in N)` applied at the body's centre of mass.
    pub point_loads: Vec<(usize, Vector3<f64>)>,
    /// Bodies held fixed in their rest placement.
    pub clamped: Vec<usize>,
    /// Individual dofs held fixed (body·12 + k), e.g. to constrain a test to one axis.
    pub fixed_dofs: Vec<usize>,
}

impl Default for PatchLoads {
    fn default() -> Self {
        Self {
            gravity: Vector3::new(0.0, 0.0, -9.81),
            density: 1.0e-6,
            point_loads: Vec::new(),
            clamped: Vec::new(),
            fixed_dofs: Vec::new(),
        }
    }
}

/// The equilibrium of a finite patch.
#[derive(Clone, Debug, serde::Serialize)]
pub struct PatchResult {
    /// Body centres of mass at equilibrium (mm).
    pub centers: Vec<Vector3<f64>>,
    #[serde(skip)]
    pub dofs: DVector<f64>,
    /// Rigid-body equilibrium residual at the end ([`rigid_residual`]): the largest net force
    /// (torque) on a free body over the force (moment) it carries; `converged` means ≤ the
    /// Newton settings' `force_tolerance`. NaN when nothing is loaded.
    pub residual: f64,
    pub stats: SolveStats,
}

/// The potential of the loads, `Σ −m·g·p − f·p`: linear in the dofs.
struct LoadPotential {
    /// The constant gradient.
    gradient: DVector<f64>,
}

impl ExtraEnergy for LoadPotential {
    fn extra(&self, q: &DVector<f64>, derivatives: Option<(&mut DVector<f64>, &mut DMatrix<f64>)>) -> f64 {
        if let Some((g, _)) = derivatives {
            *g += &self.gradient;
        }
        self.gradient.dot(q)
    }
}

/// The contact system of a finite patch: every body once, every pair may touch.
pub fn patch_system(bodies: Vec<Body>, params: ContactParams) -> ContactSystem {
    let copies = (0..bodies.len()).map(|body| Copy { body, shift: Vec::new() }).collect();
    ContactSystem { copy_pairs: all_pairs(bodies.len()), bodies, copies, extra_dofs: 0, params }
}

/// Solves for the static equilibrium of `bodies` under `loads`, starting at rest.
pub fn solve_patch(
    bodies: Vec<Body>,
    loads: &PatchLoads,
    params: ContactParams,
    settings: &NewtonSettings,
) -> PatchResult {
    let start = Instant::now();
    let system = patch_system(bodies, params);
    let n = system.dofs();
    let mut gradient = DVector::zeros(n);
    for (b, body) in system.bodies.iter().enumerate() {
        let mass = loads.density * body.shape.volume;
        gradient.fixed_rows_mut::<3>(DOFS_PER_BODY * b).axpy(-mass, &loads.gravity, 1.0);
    }
    for (b, force) in &loads.point_loads {
        gradient.fixed_rows_mut::<3>(DOFS_PER_BODY * b).axpy(-1.0, force, 1.0);
    }
    let mut fixed = vec![false; n];
    for &b in &loads.clamped {
        fixed[DOFS_PER_BODY * b..DOFS_PER_BODY * (b + 1)].fill(true);
    }
    for &d in &loads.fixed_dofs {
        fixed[d] = true;
    }
    let carried = carried_forces(&system, loads);
    let free_bodies = (0..system.bodies.len()).map(|b| !loads.clamped.contains(&b)).collect();
    let loads_potential = LoadPotential { gradient };
    let mut objective = PatchObjective {
        inner: ScenarioObjective {
            system: &system,
            targets: Vec::new(),
            extra: &loads_potential,
            fixed,
            extra_scales: Vec::new(),
        },
        carried,
        free_bodies,
        iterate: DVector::zeros(n),
    };
    let mut q = system.rest_dofs();
    let report = minimize(&mut objective, &mut q, settings);
    let (_, mut final_gradient, _) = objective.energy_gradient_hessian(&q);
    for (g, _) in final_gradient.iter_mut().zip(objective.fixed()).filter(|(_, fixed)| *fixed) {
        *g = 0.0;
    }
    let residual = objective.force_residual(&q, &final_gradient).unwrap_or(f64::NAN);
    let centers = (0..system.bodies.len()).map(|b| affine::translation(system.body_dofs(&q, b))).collect();
    let stats = SolveStats::finish(vec![report], &system, &q, start);
    PatchResult { centers, dofs: q, residual, stats }
}

/// Per body, the force it carries (N): its weight plus the magnitude of the point loads on
/// it; a body that carries nothing is judged against the smallest force another body carries.
/// `None` when nothing is loaded at all (no force scale to judge a residual against).
fn carried_forces(system: &ContactSystem, loads: &PatchLoads) -> Option<Vec<f64>> {
    let own: Vec<f64> = (0..system.bodies.len())
        .map(|b| {
            let weight = loads.density * system.bodies[b].shape.volume * loads.gravity.norm();
            let applied: f64 = loads.point_loads.iter().filter(|(l, _)| *l == b).map(|(_, f)| f.norm()).sum();
            weight + applied
        })
        .collect();
    let smallest = own.iter().copied().filter(|&f| f > 0.0).fold(f64::INFINITY, f64::min);
    smallest.is_finite().then(|| own.iter().map(|&f| if f > 0.0 { f } else { smallest }).collect())
}

/// The rigid-body equilibrium residual of the free bodies at `q`: the largest, over bodies,
/// of the net force `‖∂E/∂p‖` over the force the body carries `F_b` ([`carried_forces`]) and
/// the net torque `‖τ‖` over `F_b·ℓ_b` (ℓ_b: the body's size, mm). The torque is the energy's
/// rate under a rigid rotation of the body, `τ_k = ⟨∂E/∂A, [e_k]×A⟩` (Lan et al. 2022: the
/// rotations of an affine body are `δA = [ω]×A`); the symmetric rest of `∂E/∂A` only strains
/// the body against its stiff orthogonality potential and is not a rigid-body imbalance.
pub fn rigid_residual(
    system: &ContactSystem,
    q: &DVector<f64>,
    gradient: &DVector<f64>,
    carried: &[f64],
    free: &[bool],
) -> f64 {
    let mut worst = 0.0_f64;
    for (b, body) in system.bodies.iter().enumerate().filter(|(b, _)| free[*b]) {
        let g = gradient.as_slice();
        let force = affine::translation(&g[DOFS_PER_BODY * b..]).norm();
        let a = affine::linear_part(system.body_dofs(q, b));
        let g_a = affine::linear_part(&g[DOFS_PER_BODY * b..]);
        let torque = Vector3::from_fn(|k, _| {
            let axis = Vector3::ith(k, 1.0);
            g_a.dot(&(axis.cross_matrix() * a))
        });
        let size = body.rest_offsets.iter().map(|x| x.norm()).fold(0.0, f64::max);
        worst = worst.max(force / carried[b]).max(torque.norm() / (carried[b] * size));
    }
    worst
}

/// The patch energy with the force-residual stopping rule of [`carried_forces`].
struct PatchObjective<'a> {
    inner: ScenarioObjective<'a>,
    /// Per body, the force it carries (N); `None`: nothing is loaded.
    carried: Option<Vec<f64>>,
    /// Per body, whether it is free (not clamped).
    free_bodies: Vec<bool>,
    /// The iterate of the current Newton iteration (where the line search starts).
    iterate: DVector<f64>,
}

impl Objective for PatchObjective<'_> {
    fn dofs(&self) -> usize {
        self.inner.dofs()
    }
    fn energy(&mut self, q: &DVector<f64>) -> f64 {
        self.inner.energy(q)
    }
    fn energy_gradient_hessian(&mut self, q: &DVector<f64>) -> (f64, DVector<f64>, DMatrix<f64>) {
        self.iterate = q.clone();
        self.inner.energy_gradient_hessian(q)
    }
    fn max_step(&mut self, q: &DVector<f64>, dq: &DVector<f64>) -> f64 {
        self.inner.max_step(q, dq)
    }
    fn dof_scales(&self) -> DVector<f64> {
        self.inner.dof_scales()
    }
    fn retract(&mut self, q: &DVector<f64>) -> Option<DVector<f64>> {
        Some(rotate_steps(self.inner.system, &self.iterate, q, &self.free_bodies))
    }
    fn force_residual(&self, q: &DVector<f64>, gradient: &DVector<f64>) -> Option<f64> {
        let carried = self.carried.as_ref()?;
        Some(rigid_residual(self.inner.system, q, gradient, carried, &self.free_bodies))
    }
    fn fixed(&self) -> Vec<bool> {
        self.inner.fixed()
    }
}

/// `trial` with each free body's step from `base` taken as a rotation: the step of the
/// linear part `δA = A_t − A_b` splits into an infinitesimal rotation `Ω·A_b` (Ω the skew
/// part of `δA·A_b⁻¹`) and a rest, and the rotation is applied exactly, `A = exp(Ω)·A_b +
/// (δA − Ω·A_b)`. A straight step rotates a body by stretching it, which the orthogonality
/// potential penalizes to fourth order in the angle (Lan et al. 2022, eq. 9); the exponential
/// map keeps a rotating body rigid while keeping the strain the step asks for.
fn rotate_steps(system: &ContactSystem, base: &DVector<f64>, trial: &DVector<f64>, free: &[bool]) -> DVector<f64> {
    let mut rotated = trial.clone();
    for b in (0..system.bodies.len()).filter(|&b| free[b]) {
        let a_base = affine::linear_part(system.body_dofs(base, b));
        let Some(inverse) = a_base.try_inverse() else { continue };
        let step = affine::linear_part(system.body_dofs(trial, b)) - a_base;
        let w = step * inverse;
        let omega = 0.5 * (w - w.transpose());
        let axis_angle = Vector3::new(omega[(2, 1)], omega[(0, 2)], omega[(1, 0)]);
        let exact = nalgebra::Rotation3::new(axis_angle).into_inner() * a_base + (step - omega * a_base);
        rotated.rows_mut(DOFS_PER_BODY * b + 3, 9).copy_from_slice(exact.as_slice());
    }
    rotated
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix3, Rotation3};
    use std::sync::Arc;

    fn one_ring() -> ContactSystem {
        let shape = crate::geometry::torus(2.5, 0.5, crate::geometry::default_torus_segments(2.5, 0.5)).unwrap();
        let body = Body::placed(Arc::new(shape), &Vector3::new(1.0, 2.0, 3.0), &Matrix3::identity());
        patch_system(vec![body], ContactParams::default())
    }

    fn with_linear_part(system: &ContactSystem, a: &Matrix3<f64>) -> DVector<f64> {
        let mut q = system.rest_dofs();
        q.rows_mut(3, 9).copy_from_slice(a.as_slice());
        q
    }

    #[test]
    fn a_straight_rotation_step_becomes_an_exact_rotation() {
        let system = one_ring();
        let base_rotation = Rotation3::from_euler_angles(0.3, -0.2, 0.9).into_inner();
        let base = with_linear_part(&system, &base_rotation);
        let omega = Vector3::new(0.4, -0.3, 0.2);
        // The straight step of an infinitesimal rotation: δA = [ω]×·A.
        let trial = with_linear_part(&system, &(base_rotation + omega.cross_matrix() * base_rotation));
        let rotated = rotate_steps(&system, &base, &trial, &[true]);
        let expected = Rotation3::new(omega).into_inner() * base_rotation;
        let a = affine::linear_part(system.body_dofs(&rotated, 0));
        assert!((a - expected).norm() < 1e-12, "{a} vs {expected}");
        assert!((a.transpose() * a - Matrix3::identity()).norm() < 1e-12);
        assert_eq!(rotated.rows(0, 3), trial.rows(0, 3), "translations are untouched");
    }

    #[test]
    fn a_stretch_step_and_a_clamped_body_are_left_as_they_are() {
        let system = one_ring();
        let base = system.rest_dofs();
        let stretch = Matrix3::new(1.01, 0.002, 0.0, 0.002, 0.99, 0.0, 0.0, 0.0, 1.0);
        let trial = with_linear_part(&system, &stretch);
        assert!((rotate_steps(&system, &base, &trial, &[true]) - &trial).norm() < 1e-15);
        let twisted = with_linear_part(&system, &(Matrix3::identity() + Vector3::z().cross_matrix() * 0.3));
        assert_eq!(rotate_steps(&system, &base, &twisted, &[false]), twisted);
    }

    #[test]
    fn the_residual_torque_is_the_energy_rate_under_a_rigid_rotation() {
        // A linear energy E = c·q: its gradient is c everywhere.
        let system = one_ring();
        let a0 = Rotation3::from_euler_angles(-0.5, 0.1, 0.7).into_inner();
        let q = with_linear_part(&system, &a0);
        let c = DVector::from_fn(12, |i, _| if i < 3 { 1e-9 } else { ((i * 7) % 5) as f64 - 2.0 });
        let energy_after_turn = |axis: Vector3<f64>, angle: f64| {
            c.dot(&with_linear_part(&system, &(Rotation3::new(axis * angle).into_inner() * a0)))
        };
        let h = 1e-6;
        let torque = Vector3::from_fn(|k, _| {
            let axis = Vector3::ith(k, 1.0);
            (energy_after_turn(axis, h) - energy_after_turn(axis, -h)) / (2.0 * h)
        });
        let size = system.bodies[0].rest_offsets.iter().map(|x| x.norm()).fold(0.0, f64::max);
        let carried = 0.25;
        let residual = rigid_residual(&system, &q, &c, &[carried], &[true]);
        assert!((residual - torque.norm() / (carried * size)).abs() < 1e-6 * residual, "{residual}");
        assert_eq!(rigid_residual(&system, &q, &c, &[carried], &[false]), 0.0, "clamped bodies do not count");
    }

    #[test]
    fn carried_forces_are_weight_plus_load_and_absent_without_any_load() {
        let system = one_ring();
        let loads = PatchLoads { point_loads: vec![(0, Vector3::new(0.0, 0.3, -0.4))], ..PatchLoads::default() };
        let weight = loads.density * system.bodies[0].shape.volume * 9.81;
        let carried = carried_forces(&system, &loads).unwrap();
        assert!((carried[0] - (weight + 0.5)).abs() < 1e-12);
        let unloaded = PatchLoads { gravity: Vector3::zeros(), ..PatchLoads::default() };
        assert_eq!(carried_forces(&system, &unloaded), None);
    }
}
