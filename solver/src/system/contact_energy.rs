//! The IPC barrier energy of a contact system, its CCD step bound and its gaps.

use super::assembly::add_pair_derivatives;
use super::candidates::Candidate;
use super::{Configuration, ContactSystem, VertexJacobian};
use crate::contact::ccd::{edge_edge_ccd, point_triangle_ccd};
use crate::contact::pair_potential::{pair_distance_squared, pair_potential, PairKind};
use nalgebra::{DMatrix, DVector, Vector3};

impl ContactSystem {
    fn pair_kind(&self, candidate: &Candidate) -> PairKind {
        match *candidate {
            Candidate::PointTriangle { .. } => PairKind::PointTriangle,
            Candidate::EdgeEdge { .. } => {
                // ε = 1e-3·‖ēa‖²‖ēb‖² on rest edges (Li et al. 2020, §4.3).
                let [a0, a1, b0, b1] =
                    candidate.vertices(self).map(|(c, v)| self.bodies[self.copies[c].body].rest_offsets[v]);
                PairKind::EdgeEdge { mollifier_eps: 1e-3 * (a1 - a0).norm_squared() * (b1 - b0).norm_squared() }
            }
        }
    }

    fn pair_positions(
        candidate: &Candidate,
        system: &ContactSystem,
        positions: &[Vec<Vector3<f64>>],
    ) -> [Vector3<f64>; 4] {
        candidate.vertices(system).map(|(c, v)| positions[c][v])
    }

    /// The barrier coefficient of a pair with minimum distance `d_min`: `κ·d̂²/ŝ²`, which
    /// makes the barrier `κ·d̂²·b/ŝ²` depend on the gap fraction `s/ŝ` alone, so a thick tube
    /// pair (ŝ ≈ 2·d_min·d̂) and a mesh pair (ŝ = d̂²) push back alike at the same gap.
    fn pair_stiffness(&self, d_min: f64) -> f64 {
        let d_hat = self.params.d_hat;
        let s_hat = (d_min + d_hat).powi(2) - d_min * d_min;
        self.params.barrier_stiffness * (d_hat / s_hat).powi(2)
    }

    /// Barrier energy `Σ κ_pair·m·b(d² − d_min², ŝ)` over active pairs; `+∞` if any pair is at
    /// or below its minimum distance. Adds PSD-projected derivatives when asked.
    pub fn contact(&self, q: &DVector<f64>, mut derivatives: Option<(&mut DVector<f64>, &mut DMatrix<f64>)>) -> f64 {
        let positions = self.all_copy_vertices(q);
        let p = &self.params;
        let mut energy = 0.0;
        for candidate in self.candidates(Configuration { q, positions: &positions }, None, p.d_hat) {
            let x = Self::pair_positions(&candidate, self, &positions);
            let kind = self.pair_kind(&candidate);
            let d_min = candidate.min_distance(self);
            let kappa = self.pair_stiffness(d_min);
            let Some(eval) = pair_potential(&kind, &x, d_min, p.d_hat, kappa, p.project_hessians) else {
                continue;
            };
            // pair_potential reports a pair at or inside its minimum distance as +∞.
            if !eval.energy.is_finite() {
                return f64::INFINITY;
            }
            energy += eval.energy;
            if let Some((gradient, hessian)) = derivatives.as_mut() {
                let jacobians: [VertexJacobian; 4] = candidate.vertices(self).map(|(c, v)| self.vertex_jacobian(c, v));
                add_pair_derivatives(&jacobians, &eval.gradient, &eval.hessian, gradient, hessian);
            }
        }
        energy
    }

    /// Largest step fraction `α ≤ 1` along `dq` that CCD certifies keeps every pair above its
    /// minimum distance, times the safety fraction.
    pub fn max_step(&self, q: &DVector<f64>, dq: &DVector<f64>) -> f64 {
        let start = self.all_copy_vertices(q);
        let q_end = q + dq;
        let end = self.all_copy_vertices(&q_end);
        let mut t = 1.0_f64;
        let (from, to) = (Configuration { q, positions: &start }, Configuration { q: &q_end, positions: &end });
        for candidate in self.candidates(from, Some(to), 0.0) {
            let x0 = Self::pair_positions(&candidate, self, &start);
            let x1 = Self::pair_positions(&candidate, self, &end);
            let d_min = candidate.min_distance(self);
            let toi = match candidate {
                Candidate::PointTriangle { .. } => point_triangle_ccd(&x0, &x1, d_min, t),
                Candidate::EdgeEdge { .. } => edge_edge_ccd(&x0, &x1, d_min, t),
            };
            t = t.min(toi);
        }
        if t >= 1.0 {
            1.0
        } else {
            self.params.ccd_fraction * t
        }
    }

    /// The smallest gap `d − d_min` over primitive pairs within `reach` (mm) of each other,
    /// or `reach` if no pair is that close.
    pub fn min_gap(&self, q: &DVector<f64>, reach: f64) -> f64 {
        let positions = self.all_copy_vertices(q);
        self.candidates(Configuration { q, positions: &positions }, None, reach)
            .iter()
            .map(|c| {
                let x = Self::pair_positions(c, self, &positions);
                pair_distance_squared(&self.pair_kind(c), &x).sqrt() - c.min_distance(self)
            })
            .fold(reach, f64::min)
    }
}

impl ContactSystem {
    /// Number of primitive pairs within the barrier's reach at `q`.
    pub fn active_pairs(&self, q: &DVector<f64>) -> usize {
        let positions = self.all_copy_vertices(q);
        let reach = |c: &Candidate| {
            let d_min = c.min_distance(self);
            let x = Self::pair_positions(c, self, &positions);
            pair_distance_squared(&self.pair_kind(c), &x) < (d_min + self.params.d_hat).powi(2)
        };
        self.candidates(Configuration { q, positions: &positions }, None, self.params.d_hat)
            .iter()
            .filter(|c| reach(c))
            .count()
    }
}
