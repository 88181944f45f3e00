//! The bending patch's Newton objective: the scenario energy with each body's step taken
//! as an exact rotation ([`screw_steps`]). Bending turns every off-centre body by up to
//! κ·R (about 0.6 rad at the limits); a straight step in the affine matrix turns it by
//! stretching, which the quartic orthogonality potential punishes (at a full Newton step
//! of a torus-knot patch, ~10³ times the whole energy), so without the exponential map
//! the line search cuts nearly every step to a quarter.

use crate::newton::Objective;
use crate::scenarios::objective::ScenarioObjective;
use crate::scenarios::rigid_motion::screw_steps;
use nalgebra::{DMatrix, DVector};

/// [`ScenarioObjective`] whose retraction rotates every body along its step.
pub(super) struct RotatingObjective<'a> {
    pub inner: ScenarioObjective<'a>,
    /// The iterate of the current Newton iteration (where the line search starts).
    pub iterate: DVector<f64>,
}

impl Objective for RotatingObjective<'_> {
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
        let free = vec![true; self.inner.system.bodies.len()];
        Some(screw_steps(self.inner.system, &self.iterate, q, &free))
    }
    fn fixed(&self) -> Vec<bool> {
        self.inner.fixed()
    }
}
