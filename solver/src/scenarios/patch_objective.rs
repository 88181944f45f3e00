//! The Newton objective of a patch of free bodies: the scenario energy, with line-search
//! points taken as rigid motions of the bodies from the iterate (a straight step in the affine
//! dofs turns a body by stretching it) and an equilibrium residual as the stopping rule, both
//! given by a [`PatchRule`].

use super::objective::ScenarioObjective;
use crate::newton::Objective;
use crate::system::ContactSystem;
use nalgebra::{DMatrix, DVector};

/// How a patch's bodies follow a step, and when the patch is in equilibrium.
pub trait PatchRule {
    /// The line-search point for the straight step from `iterate` to `q`, its bodies moved rigidly.
    fn retract(&self, system: &ContactSystem, iterate: &DVector<f64>, q: &DVector<f64>) -> DVector<f64>;
    /// The equilibrium residual at `q` (dimensionless, 1 = an imbalance as large as the load)
    /// for the clamp-zeroed `gradient` of `objective`; `None` when nothing loads the patch.
    fn residual(&self, objective: &ScenarioObjective, q: &DVector<f64>, gradient: &DVector<f64>) -> Option<f64>;
    /// Whether the iterate `q` is beyond repair ([`crate::newton::Objective::abandoned`]).
    fn abandoned(&self, _q: &DVector<f64>) -> bool {
        false
    }
}

/// [`ScenarioObjective`] with the steps and stopping rule of `R`.
pub struct PatchObjective<'a, R> {
    /// The scenario's energy.
    pub inner: ScenarioObjective<'a>,
    /// The steps and stopping rule.
    pub rule: R,
    /// The iterate of the current Newton iteration (where the line search starts).
    iterate: DVector<f64>,
}

impl<'a, R: PatchRule> PatchObjective<'a, R> {
    /// Wraps `inner` with `rule`, the first Newton iteration starting at `start`.
    pub fn new(inner: ScenarioObjective<'a>, rule: R, start: &DVector<f64>) -> Self {
        Self { inner, rule, iterate: start.clone() }
    }
}

impl<R: PatchRule> Objective for PatchObjective<'_, R> {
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
        Some(self.rule.retract(self.inner.system, &self.iterate, q))
    }
    fn fixed(&self) -> Vec<bool> {
        self.inner.fixed()
    }
    fn unprojected_hessian(&mut self, q: &DVector<f64>) -> Option<DMatrix<f64>> {
        self.inner.unprojected_hessian(q)
    }
    fn force_residual(&self, q: &DVector<f64>, gradient: &DVector<f64>) -> Option<f64> {
        self.rule.residual(&self.inner, q, gradient)
    }
    fn abandoned(&self, q: &DVector<f64>) -> bool {
        self.rule.abandoned(q)
    }
}
