//! The total energy of a scenario: contact + orthogonality + scenario-specific terms.

use crate::newton::Objective;
use crate::system::ContactSystem;
use nalgebra::{DMatrix, DVector};

/// A target on one scalar dof: `½·w·(q − q̂)²` pulls it toward `q̂`; a free dof has none.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Target {
    /// No target: the dof moves freely.
    Free,
    /// Pulled toward `value` with weight `weight`.
    Toward {
        /// The target value q̂, in the dof's units.
        value: f64,
        /// The weight w, in energy (N·mm) per squared dof unit.
        weight: f64,
    },
}

impl Target {
    fn add(&self, dof: usize, q: &DVector<f64>, derivatives: Option<(&mut DVector<f64>, &mut DMatrix<f64>)>) -> f64 {
        match *self {
            Target::Free => 0.0,
            Target::Toward { value, weight } => {
                let r = q[dof] - value;
                if let Some((g, h)) = derivatives {
                    g[dof] += weight * r;
                    h[(dof, dof)] += weight;
                }
                0.5 * weight * r * r
            }
        }
    }
}

/// Extra energy terms a scenario adds to the contact system.
pub trait ExtraEnergy {
    /// Energy, and its derivatives added into `g`/`h` when given (Hessian PSD-projected).
    fn extra(&self, q: &DVector<f64>, derivatives: Option<(&mut DVector<f64>, &mut DMatrix<f64>)>) -> f64;
    /// Called at each Newton iterate `q` before its derivatives, so that a term measured on
    /// one branch of a multivalued function (an angle past half a turn) follows the solve
    /// continuously; its value at `q` must not change.
    fn follow(&self, _q: &DVector<f64>) {}
}

/// A contact system plus targets on extra dofs plus scenario terms, as a Newton objective.
pub struct ScenarioObjective<'a> {
    /// The contact system whose dofs are minimized over.
    pub system: &'a ContactSystem,
    /// Targets on extra dofs, by dof index.
    pub targets: Vec<(usize, Target)>,
    /// Scenario-specific energy terms.
    pub extra: &'a dyn ExtraEnergy,
    /// Dofs held fixed (clamps), one flag per dof.
    pub fixed: Vec<bool>,
    /// Length scale of each extra dof, for stopping rules (see [`ContactSystem::dof_scales`]).
    pub extra_scales: Vec<f64>,
}

impl ScenarioObjective<'_> {
    /// The energy, with derivatives when asked; `project`: the contact and orthogonality
    /// Hessians PSD-projected (the scenario terms project as they were built to).
    fn total(
        &self,
        q: &DVector<f64>,
        mut derivatives: Option<(&mut DVector<f64>, &mut DMatrix<f64>)>,
        project: bool,
    ) -> f64 {
        let system = self.system;
        let contact = system.contact_projected(q, derivatives.as_mut().map(|(g, h)| (&mut **g, &mut **h)), project);
        if !contact.is_finite() {
            return f64::INFINITY;
        }
        let orthogonality =
            system.orthogonality_projected(q, derivatives.as_mut().map(|(g, h)| (&mut **g, &mut **h)), project);
        let mut energy = contact + orthogonality;
        for (dof, target) in &self.targets {
            energy += target.add(*dof, q, derivatives.as_mut().map(|(g, h)| (&mut **g, &mut **h)));
        }
        energy + self.extra.extra(q, derivatives)
    }
}

impl Objective for ScenarioObjective<'_> {
    fn dofs(&self) -> usize {
        self.system.dofs()
    }
    fn energy(&mut self, q: &DVector<f64>) -> f64 {
        self.total(q, None, self.system.params.project_hessians)
    }
    fn energy_gradient_hessian(&mut self, q: &DVector<f64>) -> (f64, DVector<f64>, DMatrix<f64>) {
        self.extra.follow(q);
        let n = self.dofs();
        let mut g = DVector::zeros(n);
        let mut h = DMatrix::zeros(n, n);
        let e = self.total(q, Some((&mut g, &mut h)), self.system.params.project_hessians);
        (e, g, h)
    }
    fn unprojected_hessian(&mut self, q: &DVector<f64>) -> Option<DMatrix<f64>> {
        let n = self.dofs();
        let (mut g, mut h) = (DVector::zeros(n), DMatrix::zeros(n, n));
        self.total(q, Some((&mut g, &mut h)), false);
        Some(h)
    }
    fn max_step(&mut self, q: &DVector<f64>, dq: &DVector<f64>) -> f64 {
        self.system.max_step(q, dq)
    }
    fn dof_scales(&self) -> DVector<f64> {
        self.system.dof_scales(&self.extra_scales)
    }
    fn fixed(&self) -> Vec<bool> {
        self.fixed.clone()
    }
    fn retract(&mut self, q: &DVector<f64>) -> Option<DVector<f64>> {
        let mut projected = self.system.rigid_projection(q);
        // Clamped bodies stay exactly where they are.
        for (i, fixed) in self.fixed.iter().enumerate() {
            if *fixed {
                projected[i] = q[i];
            }
        }
        Some(projected)
    }
}

/// No extra terms.
pub struct NoExtra;

impl ExtraEnergy for NoExtra {
    fn extra(&self, _: &DVector<f64>, _: Option<(&mut DVector<f64>, &mut DMatrix<f64>)>) -> f64 {
        0.0
    }
}
