//! A finite patch of elements under gravity, point loads and clamps, to static
//! equilibrium (the native-scale side of the paper's Fig. 9 comparison).

use super::objective::{ExtraEnergy, ScenarioObjective};
use super::patch_objective::{PatchObjective, PatchRule};
use super::rigid_motion::{rigid_residual, rotate_steps};
use super::tiling::all_pairs;
use super::SolveStats;
use crate::bodies::affine::{self, DOFS_PER_BODY};
use crate::newton::{minimize, NewtonSettings, Objective};
use crate::system::{Body, BodyCopy, ContactParams, ContactSystem};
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
    /// Final generalized coordinates of the contact system (not serialized).
    pub dofs: DVector<f64>,
    /// Rigid-body equilibrium residual at the end ([`rigid_residual`]): the largest net force
    /// (torque) on a free body over the force (moment) it carries; `converged` means ≤ the
    /// Newton settings' `force_tolerance`. NaN when nothing is loaded.
    pub residual: f64,
    /// How the solve went.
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
    let copies = (0..bodies.len()).map(|body| BodyCopy { body, shift: Vec::new() }).collect();
    let pairs = all_pairs(bodies.len());
    ContactSystem::new(bodies, copies, pairs, 0, params)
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
    let inner = ScenarioObjective {
        system: &system,
        targets: Vec::new(),
        extra: &loads_potential,
        fixed,
        extra_scales: Vec::new(),
    };
    let mut q = system.rest_dofs();
    let mut objective = PatchObjective::new(inner, LoadedPatchRule { carried, free_bodies }, &q);
    let report = minimize(&mut objective, &mut q, settings);
    let residual = objective.residual_at(&q).unwrap_or(f64::NAN);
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

/// The patch energy with the force-residual stopping rule of [`carried_forces`].
/// Rotation steps about each free body's centre, and the largest net force (torque) on a
/// free body over the force it carries.
struct LoadedPatchRule {
    /// Per body, the force it carries (N); `None`: nothing is loaded.
    carried: Option<Vec<f64>>,
    /// Per body, whether it is free (not clamped).
    free_bodies: Vec<bool>,
}

impl PatchRule for LoadedPatchRule {
    fn retract(&self, system: &ContactSystem, iterate: &DVector<f64>, q: &DVector<f64>) -> DVector<f64> {
        rotate_steps(system, iterate, q, &self.free_bodies)
    }

    fn residual(&self, objective: &ScenarioObjective, q: &DVector<f64>, gradient: &DVector<f64>) -> Option<f64> {
        let carried = self.carried.as_ref()?;
        Some(rigid_residual(objective.system, q, gradient, carried, &self.free_bodies))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenarios::rigid_motion::tests::one_ring;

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
