//! The periodic in-plane test (paper §3.2, eqs. 2–3).
//!
//! The image of body j at lattice offset (m, n) keeps the body's orientation and sits at
//! `p_j + F·(m t̄1 + n t̄2)` with `F = λp·dp dpᵀ + λo·do doᵀ`, `dp = (cos θ, sin θ)`,
//! `do = (−sin θ, cos θ)`: zero shear in the principal frame. The stretches λp, λo are
//! the two extra dofs, so image points stay linear in the dofs.

use super::objective::{NoExtra, ScenarioObjective, Target};
use super::tiling::{cell_bodies, lattice_translation};
use super::SolveStats;
use crate::material::Material;
use crate::newton::{minimize, NewtonSettings};
use crate::system::{BodyCopy, ContactParams, ContactSystem};
use nalgebra::{DVector, Vector3};
use std::time::Instant;

/// One in-plane probe: targets on the principal and orthogonal stretches λ at angle θ.
#[derive(Clone, Copy, Debug, serde::Serialize, serde::Deserialize)]
pub struct CellProbe {
    /// Principal direction (radians, material frame).
    pub theta: f64,
    /// Target on the principal stretch λp.
    pub principal: Target,
    /// Target on the orthogonal stretch λo.
    pub orthogonal: Target,
    /// Hold the principal stretch where the first stage left it while the orthogonal
    /// target acts (the level probes of the sampling plan).
    pub hold_principal: bool,
    /// Keep the orthogonal stretch at 1 throughout (a constrained uniaxial test).
    #[serde(default)]
    pub orthogonal_fixed: bool,
}

/// The state a probe reached.
#[derive(Clone, Debug, serde::Serialize)]
pub struct CellResult {
    /// Principal direction θ (radians, material frame).
    pub theta: f64,
    /// Principal stretch λp reached.
    pub lambda_p: f64,
    /// Orthogonal stretch λo reached.
    pub lambda_o: f64,
    /// Green strain (Exx, Eyy, Exy) in the material frame.
    pub green_strain: Vector3<f64>,
    /// How the solve went.
    pub stats: SolveStats,
    #[serde(skip)]
    /// Final generalized coordinates of the contact system (not serialized).
    pub dofs: DVector<f64>,
}

/// The cell's contact system at angle θ: cell bodies as copies 0..n, then their images.
pub fn cell_system(material: &Material, theta: f64, params: ContactParams) -> ContactSystem {
    let bodies = cell_bodies(material);
    let count = bodies.len();
    let lambda_p = 12 * count;
    let lambda_o = lambda_p + 1;
    let dp = Vector3::new(theta.cos(), theta.sin(), 0.0);
    let dor = Vector3::new(-theta.sin(), theta.cos(), 0.0);
    let mut copies: Vec<BodyCopy> = (0..count).map(|body| BodyCopy { body, shift: Vec::new() }).collect();
    let mut copy_pairs: Vec<(usize, usize)> = super::tiling::all_pairs(count);
    for offset in material.neighbour_offsets().into_iter().filter(|o| *o != [0, 0]) {
        let t = lattice_translation(material, offset);
        let positive = offset > [0, 0];
        for body in 0..count {
            copies.push(BodyCopy { body, shift: vec![(lambda_p, dp.dot(&t) * dp), (lambda_o, dor.dot(&t) * dor)] });
            let image = copies.len() - 1;
            // Each physical pair once: (i, 0)–(j, o) equals (j, 0)–(i, −o).
            for i in 0..count {
                if i < body || (i == body && positive) {
                    copy_pairs.push((i, image));
                }
            }
        }
    }
    ContactSystem::new(bodies, copies, copy_pairs, 2, params)
}

/// Runs one in-plane probe from the rest state.
pub fn run_cell_probe(
    material: &Material,
    probe: &CellProbe,
    params: ContactParams,
    settings: &NewtonSettings,
) -> CellResult {
    let start = Instant::now();
    let system = cell_system(material, probe.theta, params);
    let (ip, io) = (system.first_extra_dof(), system.first_extra_dof() + 1);
    let cell_size = material.lattice[0].norm().max(material.lattice[1].norm());
    let mut q = system.rest_dofs();
    q[ip] = 1.0;
    q[io] = 1.0;
    let mut stages = Vec::new();
    let mut fixed = vec![false; system.dofs()];
    fixed[io] = probe.orthogonal_fixed;
    let mut targets = vec![(ip, probe.principal), (io, probe.orthogonal)];
    if probe.hold_principal {
        // Stage 1: reach the principal level with the orthogonal stretch free.
        let mut objective = ScenarioObjective {
            system: &system,
            targets: vec![(ip, probe.principal)],
            extra: &NoExtra,
            fixed: fixed.clone(),
            extra_scales: vec![cell_size; 2],
        };
        stages.push(minimize(&mut objective, &mut q, settings));
        fixed[ip] = true;
        targets = vec![(io, probe.orthogonal)];
    }
    let mut objective =
        ScenarioObjective { system: &system, targets, extra: &NoExtra, fixed, extra_scales: vec![cell_size; 2] };
    stages.push(minimize(&mut objective, &mut q, settings));
    CellResult {
        theta: probe.theta,
        lambda_p: q[ip],
        lambda_o: q[io],
        green_strain: crate::strain::green_strain(probe.theta, q[ip], q[io]),
        stats: SolveStats::finish(stages, &system, &q, start),
        dofs: q,
    }
}
