//! The paper's formulation of the bending test (§3.2, eq. 4): body centres reparameterized
//! onto the paraboloid over their own in-plane positions,
//! `z_b = z̄_b + ½κp u_b² + ½κo v_b²` ([`super::TargetSurface::Graph`]).
//!
//! A body's height is then not an unknown but a function of its in-plane position and the
//! curvatures, so no tie is needed and the patch lies on its target exactly. The dof vector
//! keeps its layout: the height dofs are held fixed in Newton's sense and rewritten from the
//! graph ([`CentreGraph::lift`]) wherever the energy is evaluated, and the gradient and
//! Hessian are carried to the remaining dofs by the chain rule
//! (`g_r = Jᵀg`, `H_r = JᵀHJ + Σ_b g_{z_b}∇²z_b`).
//!
//! Intersection-free steps. A straight step in the remaining dofs moves the heights along a
//! curve, which CCD of the straight step does not certify; [`OnGraph`] certifies instead the
//! straight path from the iterate to each lifted trial point, and gives an uncertified trial
//! infinite energy, so every accepted state is reached along a certified path.

use super::bend_objective::BendRule;
use super::patch_frame::PatchFrame;
use crate::contact::project_to_psd;
use crate::newton::Objective;
use crate::scenarios::jet::{add_local_hessian, Jet};
use crate::scenarios::patch_objective::PatchObjective;
use crate::system::ContactSystem;
use nalgebra::{DMatrix, DVector};

/// The heights of a patch's body centres as functions of the other dofs.
pub(super) struct CentreGraph<'a> {
    pub frame: &'a PatchFrame,
    pub project_hessians: bool,
}

impl CentreGraph<'_> {
    /// Body `body`'s centre height at `q` (mm) as a jet of its centre's (x, y, ·, κp, κo)
    /// (local variable 2, its own height dof, does not enter), and those dof indices.
    fn height(&self, q: &DVector<f64>, body: usize) -> (Jet<5>, [usize; 5]) {
        let (point, index) = self.frame.local(q, body);
        let height = (point.kappa_p * point.u * point.u + point.kappa_o * point.v * point.v) * 0.5
            + self.frame.rest_heights[body];
        (height, index)
    }

    /// The height dofs, which the graph determines.
    pub fn height_dofs(&self) -> impl Iterator<Item = usize> + '_ {
        (0..self.frame.bodies()).map(|body| PatchFrame::centre_dofs(body)[2])
    }

    /// `q` with every body's centre height on the graph.
    pub fn lift(&self, q: &DVector<f64>) -> DVector<f64> {
        let mut lifted = q.clone();
        for body in 0..self.frame.bodies() {
            let (height, index) = self.height(q, body);
            lifted[index[2]] = height.value;
        }
        lifted
    }

    /// `q` lifted onto the graph when the straight path from `rest` to it is certified
    /// intersection-free, else `rest` (on the graph at zero curvature).
    pub fn lift_if_reachable(&self, system: &ContactSystem, rest: &DVector<f64>, q: DVector<f64>) -> DVector<f64> {
        let lifted = self.lift(&q);
        if system.max_step(rest, &(&lifted - rest)) >= 1.0 {
            lifted
        } else {
            rest.clone()
        }
    }

    /// Carries the gradient `g` and Hessian `h` of an energy of the lifted state `lift(q)` to
    /// the derivatives of `q ↦ E(lift(q))`, in place; the height dofs' entries become zero.
    pub fn reduce(&self, q: &DVector<f64>, g: &mut DVector<f64>, h: &mut DMatrix<f64>) {
        let heights: Vec<_> = (0..self.frame.bodies()).map(|body| self.height(q, body)).collect();
        // H·J: each height column spreads into the columns its height depends on (J = I + E,
        // E's nonzeros in the height rows), then Jᵀ·(HJ) the same over rows. A height column
        // or row is never a target, so the in-place updates read unmodified heights.
        for (height, index) in &heights {
            let column = h.column(index[2]).clone_owned();
            for local in [0, 1, 3, 4] {
                h.column_mut(index[local]).axpy(height.gradient[local], &column, 1.0);
            }
        }
        for (height, index) in &heights {
            let row = h.row(index[2]).clone_owned();
            for local in [0, 1, 3, 4] {
                let weight = height.gradient[local];
                for (entry, spread) in h.row_mut(index[local]).iter_mut().zip(row.iter()) {
                    *entry += weight * spread;
                }
            }
        }
        for (height, index) in &heights {
            let force = g[index[2]];
            for local in [0, 1, 3, 4] {
                g[index[local]] += force * height.gradient[local];
            }
            let curvature = height.hessian * force;
            let curvature = if self.project_hessians { project_to_psd(&curvature) } else { curvature };
            add_local_hessian(h, index, &curvature);
        }
        for dof in self.height_dofs() {
            g[dof] = 0.0;
            h.row_mut(dof).fill(0.0);
            h.column_mut(dof).fill(0.0);
        }
    }
}

/// A bending stage's objective with the body heights on the graph (module docs).
pub(super) struct OnGraph<'a> {
    pub patch: PatchObjective<'a, BendRule<'a>>,
    pub graph: CentreGraph<'a>,
    /// The lifted iterate of the current Newton iteration, where trial paths start.
    iterate: DVector<f64>,
}

impl<'a> OnGraph<'a> {
    /// `patch` on `graph`, the first iteration starting at `start`.
    pub fn new(patch: PatchObjective<'a, BendRule<'a>>, graph: CentreGraph<'a>, start: &DVector<f64>) -> Self {
        let iterate = graph.lift(start);
        Self { patch, graph, iterate }
    }

    /// Whether the straight path from the iterate to `lifted` is certified intersection-free.
    fn certified(&self, lifted: &DVector<f64>) -> bool {
        self.patch.inner.system.max_step(&self.iterate, &(lifted - &self.iterate)) >= 1.0
    }
}

impl Objective for OnGraph<'_> {
    fn dofs(&self) -> usize {
        self.patch.dofs()
    }
    fn energy(&mut self, q: &DVector<f64>) -> f64 {
        let lifted = self.graph.lift(q);
        if !self.certified(&lifted) {
            return f64::INFINITY;
        }
        self.patch.energy(&lifted)
    }
    fn energy_gradient_hessian(&mut self, q: &DVector<f64>) -> (f64, DVector<f64>, DMatrix<f64>) {
        self.iterate = self.graph.lift(q);
        let (energy, mut g, mut h) = self.patch.energy_gradient_hessian(&self.iterate);
        self.graph.reduce(q, &mut g, &mut h);
        (energy, g, h)
    }
    /// The certified fraction of the straight path between the lifted ends: where the line
    /// search starts; each trial is certified on its own ([`Objective::energy`]).
    fn max_step(&mut self, q: &DVector<f64>, dq: &DVector<f64>) -> f64 {
        let from = self.graph.lift(q);
        let to = self.graph.lift(&(q + dq));
        self.patch.max_step(&from, &(to - &from))
    }
    fn dof_scales(&self) -> DVector<f64> {
        self.patch.dof_scales()
    }
    fn retract(&mut self, q: &DVector<f64>) -> Option<DVector<f64>> {
        self.patch.retract(&self.graph.lift(q)).map(|moved| self.graph.lift(&moved))
    }
    fn fixed(&self) -> Vec<bool> {
        let mut fixed = self.patch.fixed();
        for dof in self.graph.height_dofs() {
            fixed[dof] = true;
        }
        fixed
    }
    fn force_residual(&self, q: &DVector<f64>, gradient: &DVector<f64>) -> Option<f64> {
        self.patch.force_residual(&self.graph.lift(q), gradient)
    }
    fn abandoned(&self, q: &DVector<f64>) -> bool {
        self.patch.abandoned(&self.graph.lift(q))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bodies::affine::DOFS_PER_BODY;
    use crate::scenarios::finite_differences::assert_derivatives_match;
    use nalgebra::Vector2;

    /// A smooth, non-quadratic energy of every dof, with its exact derivatives.
    fn coupled(q: &DVector<f64>, derivatives: Option<(&mut DVector<f64>, &mut DMatrix<f64>)>) -> f64 {
        let n = q.len();
        let weight = |i: usize, j: usize| 0.1 + ((i * 7 + j * 3) % 5) as f64 * 0.05;
        let mut energy = 0.0;
        let (mut g, mut h) = (DVector::zeros(n), DMatrix::zeros(n, n));
        for i in 0..n {
            let j = (i + 5) % n;
            // w·sin(q_i)·q_j²
            let w = weight(i, j);
            energy += w * q[i].sin() * q[j] * q[j];
            g[i] += w * q[i].cos() * q[j] * q[j];
            g[j] += 2.0 * w * q[i].sin() * q[j];
            h[(i, i)] -= w * q[i].sin() * q[j] * q[j];
            h[(j, j)] += 2.0 * w * q[i].sin();
            h[(i, j)] += 2.0 * w * q[i].cos() * q[j];
            h[(j, i)] += 2.0 * w * q[i].cos() * q[j];
        }
        if let Some((gradient, hessian)) = derivatives {
            *gradient += g;
            *hessian += h;
        }
        energy
    }

    #[test]
    fn the_chain_rule_through_the_graph_matches_finite_differences() {
        let theta: f64 = 0.7;
        let bodies = 3;
        let frame = PatchFrame {
            dp: Vector2::new(theta.cos(), theta.sin()),
            dor: Vector2::new(-theta.sin(), theta.cos()),
            center: Vector2::new(0.3, -0.2),
            rest_heights: vec![0.1, -0.3, 0.0],
            kappa_dof: DOFS_PER_BODY * bodies,
        };
        let graph = CentreGraph { frame: &frame, project_hessians: false };
        let n = DOFS_PER_BODY * bodies + 2;
        let mut q = DVector::from_fn(n, |i, _| ((i * 37 % 11) as f64 - 5.0) * 0.13 + 0.01 * i as f64);
        q[n - 2] = 0.21;
        q[n - 1] = -0.13;
        let reduced = |q: &DVector<f64>, derivatives: Option<(&mut DVector<f64>, &mut DMatrix<f64>)>| {
            let lifted = graph.lift(q);
            let Some((g, h)) = derivatives else { return coupled(&lifted, None) };
            let (mut full_g, mut full_h) = (DVector::zeros(n), DMatrix::zeros(n, n));
            let energy = coupled(&lifted, Some((&mut full_g, &mut full_h)));
            graph.reduce(q, &mut full_g, &mut full_h);
            *g += full_g;
            *h += full_h;
            energy
        };
        let g = assert_derivatives_match(&reduced, &q, "E(lift(q))");
        assert!(g.norm() > 1e-2, "the test point must not be stationary");
        // The heights are not unknowns: no gradient, and a lifted state is its own lift.
        assert!(graph.height_dofs().all(|dof| g[dof] == 0.0));
        let lifted = graph.lift(&q);
        assert_eq!(graph.lift(&lifted), lifted);
    }
}
