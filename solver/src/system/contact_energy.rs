//! The IPC barrier energy of a contact system, its CCD step bound and its gaps.

use super::assembly::add_pair_derivatives;
use super::candidates::Candidate;
use super::{Configuration, ContactSystem, VertexJacobian};
use crate::contact::ccd::{edge_edge_ccd, point_triangle_ccd};
use crate::contact::pair_potential::{pair_distance_squared, pair_energy, pair_potential, PairKind};
use nalgebra::{DMatrix, DVector, Vector3};
use std::borrow::Cow;

/// Vertex travel the first broad-phase sweep of a step covers, as a fraction of the smallest
/// body's size (its largest vertex distance from its centre of mass); a longer step is swept
/// in pieces of doubling length. The swept boxes of a step that moves mesh tubes by millimetres overlap nearly
/// everything: 44 million candidate pairs in one sweep of an elliptical threefold dome
/// probe, 0.14 million with the travel held to 1 mm, a quarter of its ring. The CCD itself
/// still runs over the whole step: certifying only the first piece made steps short, and
/// CCD per piece (which keeps a tenth of the gap at the piece's start, not the step's) let
/// bodies closer; either way the square 4-in-1's compression probe at 45° then stopped in
/// a jam at −0.39 instead of −0.68.
pub const SWEEP_PER_BODY_SIZE: f64 = 0.25;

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
    /// or below its minimum distance. Adds derivatives when asked, each pair's Hessian
    /// PSD-projected as the parameters say.
    pub fn contact(&self, q: &DVector<f64>, derivatives: Option<(&mut DVector<f64>, &mut DMatrix<f64>)>) -> f64 {
        self.contact_projected(q, derivatives, self.params.project_hessians)
    }

    /// [`ContactSystem::contact`] with the pairs' Hessians projected or not by `project`.
    pub fn contact_projected(
        &self,
        q: &DVector<f64>,
        mut derivatives: Option<(&mut DVector<f64>, &mut DMatrix<f64>)>,
        project: bool,
    ) -> f64 {
        let positions = self.all_copy_vertices(q);
        let p = &self.params;
        let mut energy = 0.0;
        for candidate in self.candidates(Configuration { q, positions: &positions }, None, p.d_hat) {
            let x = Self::pair_positions(&candidate, self, &positions);
            let kind = self.pair_kind(&candidate);
            let d_min = candidate.min_distance(self);
            let kappa = self.pair_stiffness(d_min);
            let pair = match derivatives.as_mut() {
                None => pair_energy(&kind, &x, d_min, p.d_hat, kappa),
                Some((gradient, hessian)) => pair_potential(&kind, &x, d_min, p.d_hat, kappa, project).map(|eval| {
                    let jacobians: [VertexJacobian; 4] =
                        candidate.vertices(self).map(|(c, v)| self.vertex_jacobian(c, v));
                    add_pair_derivatives(&jacobians, &eval.gradient, &eval.hessian, gradient, hessian);
                    eval.energy
                }),
            };
            let Some(pair) = pair else { continue };
            // Both report a pair at or inside its minimum distance as +∞ (with zero derivatives).
            if !pair.is_finite() {
                return f64::INFINITY;
            }
            energy += pair;
        }
        energy
    }

    /// Largest step fraction `α ≤ 1` along `dq` that CCD certifies keeps every pair above its
    /// minimum distance, times the safety fraction. Candidates are gathered piece by piece
    /// along the step (the first piece as long as `SWEEP_PER_BODY_SIZE` of the smallest
    /// body's size allows, each next one twice as long), each pair's CCD runs over the whole
    /// step, and pieces after the earliest impact found are not gathered: their pairs cannot
    /// meet before it.
    pub fn max_step(&self, q: &DVector<f64>, dq: &DVector<f64>) -> f64 {
        let smallest_body =
            self.bodies.iter().map(|b| b.primitive_trees.largest_offset()).fold(f64::INFINITY, f64::min);
        // The first piece's share of the step; each later piece is twice as long as the one
        // before (impacts come early in most steps, and a free step then takes few sweeps).
        let first_piece = (SWEEP_PER_BODY_SIZE * smallest_body / self.largest_step_travel(q, dq)).min(1.0);
        let first_piece = if first_piece > 0.0 { first_piece } else { 1.0 };
        let (start, end) = (self.all_copy_vertices(q), self.all_copy_vertices(&(q + dq)));
        let mut seen = std::collections::HashSet::new();
        let mut t = 1.0_f64;
        let (mut reached, mut length) = (0.0, first_piece);
        // The pieces' ends: borrowed at the step's two ends, computed in between.
        let (mut from_q, mut from_positions): (Cow<DVector<f64>>, Cow<[_]>) =
            (Cow::Borrowed(q), Cow::Borrowed(&start[..]));
        while reached < 1.0 {
            let reach = if reached + length >= 1.0 - 1e-12 { 1.0 } else { reached + length };
            let q_end = q + reach * dq;
            let piece_end =
                if reach == 1.0 { Cow::Borrowed(&end[..]) } else { Cow::Owned(self.all_copy_vertices(&q_end)) };
            let from = Configuration { q: &from_q, positions: &from_positions };
            for candidate in self.candidates(from, Some(Configuration { q: &q_end, positions: &piece_end }), 0.0) {
                // A pair an earlier piece met has had its CCD; a step of one piece has no earlier piece.
                if first_piece < 1.0 && !seen.insert(candidate) {
                    continue;
                }
                let x0 = Self::pair_positions(&candidate, self, &start);
                let x1 = Self::pair_positions(&candidate, self, &end);
                let d_min = candidate.min_distance(self);
                let toi = match candidate {
                    Candidate::PointTriangle { .. } => point_triangle_ccd(&x0, &x1, d_min, t),
                    Candidate::EdgeEdge { .. } => edge_edge_ccd(&x0, &x1, d_min, t),
                };
                t = t.min(toi);
            }
            if t <= reach {
                break;
            }
            (reached, length) = (reach, 2.0 * length);
            (from_q, from_positions) = (Cow::Owned(q_end), piece_end);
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
    /// The primitive pairs whose surface gap is below `reach` (mm) at `q`.
    fn pairs_within(&self, q: &DVector<f64>, reach: f64) -> Vec<Candidate> {
        let positions = self.all_copy_vertices(q);
        self.candidates(Configuration { q, positions: &positions }, None, reach)
            .into_iter()
            .filter(|c| {
                let x = Self::pair_positions(c, self, &positions);
                pair_distance_squared(&self.pair_kind(c), &x) < (c.min_distance(self) + reach).powi(2)
            })
            .collect()
    }

    /// The copy pairs `(a, b)`, `a < b`, with some primitive pair closer than `reach` (mm,
    /// surface gap) at `q`, each once, in ascending order.
    pub fn touching_pairs(&self, q: &DVector<f64>, reach: f64) -> Vec<(usize, usize)> {
        let mut pairs: Vec<(usize, usize)> = self
            .pairs_within(q, reach)
            .iter()
            .map(|c| {
                let (a, b) = c.copies();
                (a.min(b), a.max(b))
            })
            .collect();
        pairs.sort_unstable();
        pairs.dedup();
        pairs
    }

    /// Number of primitive pairs within the barrier's reach at `q`.
    pub fn active_pairs(&self, q: &DVector<f64>) -> usize {
        self.pairs_within(q, self.params.d_hat).len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenarios::finite_patch::patch_system;
    use crate::system::{Body, ContactParams};
    use nalgebra::Matrix3;
    use std::sync::Arc;

    /// Two tori (R = 2.5, r = 0.5 mm) side by side, centres 10 mm apart along x.
    fn two_rings() -> ContactSystem {
        let shape = Arc::new(crate::geometry::torus(2.5, 0.5, 48).unwrap());
        let body = |x: f64| Body::placed(shape.clone(), &Vector3::new(x, 0.0, 0.0), &Matrix3::identity());
        patch_system(vec![body(0.0), body(10.0)], ContactParams::default())
    }

    /// A step that moves the second ring by `shift`.
    fn moving_second(system: &ContactSystem, shift: Vector3<f64>) -> DVector<f64> {
        let mut dq = DVector::zeros(system.dofs());
        dq.rows_mut(12, 3).copy_from_slice(shift.as_slice());
        dq
    }

    /// The step bound of one sweep over the whole step: every pair whose swept boxes meet.
    fn one_sweep_max_step(system: &ContactSystem, q: &DVector<f64>, dq: &DVector<f64>) -> f64 {
        let q_end = q + dq;
        let (start, end) = (system.all_copy_vertices(q), system.all_copy_vertices(&q_end));
        let (from, to) = (Configuration { q, positions: &start }, Configuration { q: &q_end, positions: &end });
        let mut t = 1.0_f64;
        for candidate in crate::system::candidates::gather_candidates(system, from, Some(to), 0.0) {
            let (x0, x1) = (
                ContactSystem::pair_positions(&candidate, system, &start),
                ContactSystem::pair_positions(&candidate, system, &end),
            );
            let d_min = candidate.min_distance(system);
            t = t.min(match candidate {
                Candidate::PointTriangle { .. } => point_triangle_ccd(&x0, &x1, d_min, t),
                Candidate::EdgeEdge { .. } => edge_edge_ccd(&x0, &x1, d_min, t),
            });
        }
        if t >= 1.0 {
            1.0
        } else {
            system.params.ccd_fraction * t
        }
    }

    #[test]
    fn long_steps_swept_in_pieces_are_bounded_as_by_one_sweep_and_never_pass_through() {
        let system = two_rings();
        let sweep = SWEEP_PER_BODY_SIZE * system.bodies[0].primitive_trees.largest_offset();
        assert!((sweep - 0.25 * 2.5).abs() < 1e-9, "a thick polyline's vertices lie on its centre circle, R = 2.5");
        let mut q = system.rest_dofs();
        // Free steps, short and long (sweeps of 0.625, 1.25, 2.5, … mm cover 40 mm): the whole step.
        for length in [0.5 * sweep, 40.0] {
            assert_eq!(system.max_step(&q, &moving_second(&system, Vector3::new(length, 0.0, 0.0))), 1.0);
        }
        // Towards and through the first ring (30 mm): the same bound as one sweep over the
        // whole step; advancing by it never intersects (exact test) and stops at contact (CCD
        // keeps a tenth of the gap, so the steps then shrink geometrically).
        let through = Vector3::new(-30.0, 0.0, 0.0);
        let mut travelled = 0.0;
        for _ in 0..200 {
            let dq = moving_second(&system, through * (1.0 - travelled / 30.0));
            let alpha = system.max_step(&q, &dq);
            assert_eq!(alpha, one_sweep_max_step(&system, &q, &dq), "after {travelled} mm");
            assert!(alpha > 0.0 && alpha < 1.0);
            if alpha * dq.norm() < 1e-6 {
                break;
            }
            q += alpha * &dq;
            travelled = 10.0 - q[12];
            assert!(system.intersecting_pairs(&q).is_empty(), "rings intersect after travelling {travelled} mm");
            let gap = system.min_gap(&q, 1.0);
            assert!(gap > 0.0, "gap {gap} after {travelled} mm, alpha {alpha}");
        }
        // The rings are 2(R + r) = 6 mm wide along x: the second stops short of 4 mm travel.
        assert!(travelled > 3.9 && travelled < 4.0, "travelled {travelled} mm");
    }
}
