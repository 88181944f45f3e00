//! The paraboloid bending test (paper §3.2, eq. 4).
//!
//! A disk patch of the tiled material is drawn toward the surface
//! `z = A'·u² + B'·v²` in the principal frame at angle θ (`u = dp·x`, `v = do·x`,
//! `C' = 0`). The paraboloid parameters (A', B') are the two extra dofs; each body's
//! height is tied to the surface by a stiff quadratic penalty (the paper "encourages"
//! double curvature rather than enforcing it), so element points stay linear in the
//! dofs. The principal curvatures are `κp = 2A'`, `κo = 2B'`.

use super::objective::{ExtraEnergy, ScenarioObjective, Target};
use super::tiling::{all_pairs, disk_patch_bodies};
use super::SolveStats;
use crate::bodies::affine::DOFS_PER_BODY;
use crate::contact::project_to_psd;
use crate::material::Material;
use crate::newton::{minimize, NewtonSettings};
use crate::system::{ContactParams, ContactSystem, Copy};
use nalgebra::{DMatrix, DVector, SMatrix, SVector, Vector2, Vector3};
use std::time::Instant;

/// One bending probe: targets on the principal curvatures (1/mm) at angle θ.
#[derive(Clone, Copy, Debug, serde::Serialize, serde::Deserialize)]
pub struct BendProbe {
    pub theta: f64,
    /// Target on κp (1/mm).
    pub principal: Target,
    /// Target on κo (1/mm).
    pub orthogonal: Target,
    /// Hold κp where the first stage left it while the orthogonal target acts.
    pub hold_principal: bool,
    /// Patch radius (mm).
    pub patch_radius: f64,
    /// Stiffness of the height tie (N/mm per body).
    pub tie_stiffness: f64,
}

/// The state a bending probe reached.
#[derive(Clone, Debug, serde::Serialize)]
pub struct BendResult {
    pub theta: f64,
    pub kappa_p: f64,
    pub kappa_o: f64,
    /// Curvature tensor (κxx, κyy, κxy) in the material frame (1/mm).
    pub curvature: Vector3<f64>,
    pub bodies: usize,
    pub stats: SolveStats,
    #[serde(skip)]
    pub dofs: DVector<f64>,
}

/// Penalty `Σ_b ½k·r_b²`, `r_b = z_b − z̄_b − A'u_b² − B'v_b²`, over body centres.
struct HeightTie {
    dp: Vector2<f64>,
    dor: Vector2<f64>,
    center: Vector2<f64>,
    rest_heights: Vec<f64>,
    stiffness: f64,
    a_dof: usize,
    project_hessians: bool,
}

impl ExtraEnergy for HeightTie {
    fn extra(&self, q: &DVector<f64>, mut derivatives: Option<(&mut DVector<f64>, &mut DMatrix<f64>)>) -> f64 {
        let (a, b) = (q[self.a_dof], q[self.a_dof + 1]);
        let mut energy = 0.0;
        for (body, rest_height) in self.rest_heights.iter().enumerate() {
            let base = DOFS_PER_BODY * body;
            let planar = Vector2::new(q[base], q[base + 1]) - self.center;
            let (u, v) = (self.dp.dot(&planar), self.dor.dot(&planar));
            let r = q[base + 2] - rest_height - a * u * u - b * v * v;
            energy += 0.5 * self.stiffness * r * r;
            let Some((g, h)) = derivatives.as_mut() else { continue };
            // Local variables y = (x, y, z, A', B').
            let dxy = -2.0 * a * u * self.dp - 2.0 * b * v * self.dor;
            let grad_r = SVector::<f64, 5>::new(dxy.x, dxy.y, 1.0, -u * u, -v * v);
            let mut hess_r = SMatrix::<f64, 5, 5>::zeros();
            let planar_block = -2.0 * a * self.dp * self.dp.transpose() - 2.0 * b * self.dor * self.dor.transpose();
            hess_r.fixed_view_mut::<2, 2>(0, 0).copy_from(&planar_block);
            let (cross_a, cross_b) = (-2.0 * u * self.dp, -2.0 * v * self.dor);
            for i in 0..2 {
                hess_r[(i, 3)] = cross_a[i];
                hess_r[(3, i)] = cross_a[i];
                hess_r[(i, 4)] = cross_b[i];
                hess_r[(4, i)] = cross_b[i];
            }
            let local_h = self.stiffness * (grad_r * grad_r.transpose() + r * hess_r);
            let local_h = if self.project_hessians { project_to_psd(&local_h) } else { local_h };
            let index = [base, base + 1, base + 2, self.a_dof, self.a_dof + 1];
            for (i, gi) in index.iter().enumerate() {
                g[*gi] += self.stiffness * r * grad_r[i];
                for (j, gj) in index.iter().enumerate() {
                    h[(*gi, *gj)] += local_h[(i, j)];
                }
            }
        }
        energy
    }
}

/// Runs one bending probe from the flat rest state.
pub fn run_bend_probe(
    material: &Material,
    probe: &BendProbe,
    params: ContactParams,
    settings: &NewtonSettings,
) -> BendResult {
    let start = Instant::now();
    let bodies = disk_patch_bodies(material, probe.patch_radius);
    let count = bodies.len();
    let center = material.instances[0].position.xy();
    let rest_heights = bodies.iter().map(|b| b.rest_center.z).collect();
    let copies = (0..count).map(|body| Copy { body, shift: Vec::new() }).collect();
    let system = ContactSystem { bodies, copies, copy_pairs: all_pairs(count), extra_dofs: 2, params };
    let a_dof = system.first_extra_dof();
    let (theta_cos, theta_sin) = (probe.theta.cos(), probe.theta.sin());
    let tie = HeightTie {
        dp: Vector2::new(theta_cos, theta_sin),
        dor: Vector2::new(-theta_sin, theta_cos),
        center,
        rest_heights,
        stiffness: probe.tie_stiffness,
        a_dof,
        project_hessians: system.params.project_hessians,
    };
    // Targets are on κ = 2A'; the dof is A', so halve the value and scale the weight.
    let on_dof = |t: Target| match t {
        Target::Free => Target::Free,
        Target::Toward { value, weight } => Target::Toward { value: 0.5 * value, weight: 4.0 * weight },
    };
    // A unit change of A' moves the rim by R², the dof's length scale.
    let scales = vec![probe.patch_radius * probe.patch_radius; 2];
    let mut q = system.rest_dofs();
    let mut fixed = vec![false; system.dofs()];
    let mut stages = Vec::new();
    let mut targets = vec![(a_dof, on_dof(probe.principal)), (a_dof + 1, on_dof(probe.orthogonal))];
    if probe.hold_principal {
        let mut objective = ScenarioObjective {
            system: &system,
            targets: vec![(a_dof, on_dof(probe.principal))],
            extra: &tie,
            fixed: fixed.clone(),
            extra_scales: scales.clone(),
        };
        stages.push(minimize(&mut objective, &mut q, settings));
        fixed[a_dof] = true;
        targets = vec![(a_dof + 1, on_dof(probe.orthogonal))];
    }
    let mut objective = ScenarioObjective { system: &system, targets, extra: &tie, fixed, extra_scales: scales };
    stages.push(minimize(&mut objective, &mut q, settings));
    let (kappa_p, kappa_o) = (2.0 * q[a_dof], 2.0 * q[a_dof + 1]);
    BendResult {
        theta: probe.theta,
        kappa_p,
        kappa_o,
        curvature: crate::strain::curvature_tensor(probe.theta, kappa_p, kappa_o),
        bodies: count,
        stats: SolveStats::finish(stages, &system, &q, start),
        dofs: q,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn height_tie_derivatives_match_finite_differences() {
        let theta: f64 = 0.4;
        let tie = HeightTie {
            dp: Vector2::new(theta.cos(), theta.sin()),
            dor: Vector2::new(-theta.sin(), theta.cos()),
            center: Vector2::new(0.3, -0.2),
            rest_heights: vec![0.1, -0.3],
            stiffness: 7.0,
            a_dof: 24,
            project_hessians: false,
        };
        let q = DVector::from_fn(26, |i, _| ((i * 37 % 11) as f64 - 5.0) * 0.37 + 0.01 * i as f64);
        let mut g = DVector::zeros(26);
        let mut h = DMatrix::zeros(26, 26);
        tie.extra(&q, Some((&mut g, &mut h)));
        let step = 1e-6;
        for i in 0..26 {
            let mut qp = q.clone();
            let mut qm = q.clone();
            qp[i] += step;
            qm[i] -= step;
            let fd = (tie.extra(&qp, None) - tie.extra(&qm, None)) / (2.0 * step);
            assert!((fd - g[i]).abs() <= 1e-5 * (1.0 + g[i].abs()), "gradient {i}: {fd} vs {}", g[i]);
            let (mut gp, mut gm) = (DVector::zeros(26), DVector::zeros(26));
            let (mut hp, mut hm) = (DMatrix::zeros(26, 26), DMatrix::zeros(26, 26));
            tie.extra(&qp, Some((&mut gp, &mut hp)));
            tie.extra(&qm, Some((&mut gm, &mut hm)));
            let column = (gp - gm) / (2.0 * step);
            for j in 0..26 {
                assert!((column[j] - h[(j, i)]).abs() <= 1e-4 * (1.0 + h[(j, i)].abs()), "hessian {j},{i}");
            }
        }
    }
}
