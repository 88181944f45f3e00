//! The function Newton minimizes: internal energy + load potential, plus the
//! inertia term of implicit Euler written as an incremental potential (Martin et
//! al. 2011; paper §3.4): `E_IP(x) = Σ_v m_v/(2h²)|x_v − x̂_v|² + E(x) − f_ext·x`,
//! `x̂ = x_n + h v_n`. Without inertia its minimizers are static equilibria.

use crate::shell::energy::loads::Loads;
use crate::shell::energy::model::ShellModel;
use crate::shell::limits::queries::LimitQueries;
use crate::shell::linalg::hessian_sink::HessianSink;
use crate::shell::ShellError;
use nalgebra::{Matrix3, Vector3};

/// The inertia term of one implicit Euler step.
#[derive(Clone, Debug)]
pub struct Inertia {
    /// Time step h (s).
    pub time_step: f64,
    /// Predicted positions `x̂ = x_n + h v_n` (m).
    pub predicted: Vec<Vector3<f64>>,
}

/// Total potential of a static solve or of one implicit Euler step (J).
pub struct ShellObjective<'a> {
    /// The sheet model.
    pub model: &'a ShellModel,
    /// Constant external force per node (N).
    pub forces: Vec<Vector3<f64>>,
    /// The inertia term, for dynamics.
    pub inertia: Option<&'a Inertia>,
}

impl<'a> ShellObjective<'a> {
    /// The objective of `model` under `loads`, with optional inertia.
    pub fn new(model: &'a ShellModel, loads: &Loads, inertia: Option<&'a Inertia>) -> Self {
        Self { model, forces: loads.nodal_forces(&model.masses), inertia }
    }

    fn outer_value(&self, x: &[Vector3<f64>]) -> f64 {
        let mut value: f64 = -x.iter().zip(&self.forces).map(|(p, f)| f.dot(p)).sum::<f64>();
        if let Some(inertia) = self.inertia {
            let scale = 0.5 / (inertia.time_step * inertia.time_step);
            value += x
                .iter()
                .zip(&inertia.predicted)
                .zip(&self.model.masses)
                .map(|((p, q), m)| scale * m * (p - q).norm_squared())
                .sum::<f64>();
        }
        value
    }

    /// The objective's value (J); `+∞` where the model is undefined.
    pub fn value(&self, x: &[Vector3<f64>]) -> f64 {
        self.model.energy(x) + self.outer_value(x)
    }

    /// [`Self::value`], recording the model's limit queries at `x` in `record`.
    pub fn value_recording(&self, x: &[Vector3<f64>], record: &mut LimitQueries) -> f64 {
        self.model.energy_recording(x, record) + self.outer_value(x)
    }

    /// Value (J), gradient (N) and optionally the PSD Hessian into `hessian`.
    pub fn value_gradient<'s>(
        &self,
        x: &[Vector3<f64>],
        hessian: Option<&mut (dyn HessianSink + 's)>,
    ) -> Result<(f64, Vec<Vector3<f64>>), ShellError> {
        self.value_gradient_reusing(x, None, hessian)
    }

    /// [`Self::value_gradient`] reusing the limit queries in `known` if they
    /// are those of `x` ([`ShellModel::energy_gradient_reusing`]).
    pub fn value_gradient_reusing<'s>(
        &self,
        x: &[Vector3<f64>],
        known: Option<&LimitQueries>,
        mut hessian: Option<&mut (dyn HessianSink + 's)>,
    ) -> Result<(f64, Vec<Vector3<f64>>), ShellError> {
        let (energy, mut gradient) = self.model.energy_gradient_reusing(x, known, hessian.as_deref_mut())?;
        for (g, f) in gradient.iter_mut().zip(&self.forces) {
            *g -= f;
        }
        if let Some(inertia) = self.inertia {
            let scale = 1.0 / (inertia.time_step * inertia.time_step);
            for (v, g) in gradient.iter_mut().enumerate() {
                let m = self.model.masses[v] * scale;
                *g += (x[v] - inertia.predicted[v]) * m;
                if let Some(sink) = hessian.as_deref_mut() {
                    sink.add_block(v, v, &(Matrix3::identity() * m));
                }
            }
        }
        Ok((energy + self.outer_value(x), gradient))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shell::energy::loads::PointForce;
    use crate::shell::energy::model::ShellMaterial;
    use crate::shell::limits::boundary_shapes::box_mesh;
    use crate::shell::limits::material_limits::MaterialLimits;
    use crate::shell::limits::strain_boundary::StrainBoundary;
    use crate::shell::mesh::sheet::SheetMesh;
    use nalgebra::DMatrix;

    #[test]
    fn inertia_and_loads_match_finite_differences() {
        let limits = MaterialLimits {
            stretch: StrainBoundary::stretch_from_mesh(&box_mesh(Vector3::repeat(-1.0), Vector3::repeat(1.0))).unwrap(),
            bend: StrainBoundary::bending_from_mesh_per_mm(&box_mesh(Vector3::repeat(-1.0), Vector3::repeat(1.0)))
                .unwrap(),
        };
        let model =
            ShellModel::new(SheetMesh::rectangle(0.01, 0.01, 2, 1).unwrap(), ShellMaterial::default(), limits).unwrap();
        let n = model.node_count();
        let loads = Loads {
            gravity: Vector3::new(0.0, 0.0, -9.81),
            point_forces: vec![PointForce { node: 2, force: Vector3::new(0.0, 0.1, -0.5) }],
            clamped: vec![false; n],
        };
        let x: Vec<_> = model
            .sheet
            .nodes
            .iter()
            .enumerate()
            .map(|(i, p)| p * 1.01 + Vector3::new(0.0, 0.0, 1e-4 * i as f64))
            .collect();
        let inertia =
            Inertia { time_step: 0.01, predicted: x.iter().map(|p| p + Vector3::new(1e-4, 0.0, -2e-4)).collect() };
        let objective = ShellObjective::new(&model, &loads, Some(&inertia));
        let mut hessian = DMatrix::zeros(3 * n, 3 * n);
        let (value, gradient) = objective.value_gradient(&x, Some(&mut hessian)).unwrap();
        assert!((value - objective.value(&x)).abs() < 1e-15);
        let mut internal = DMatrix::zeros(3 * n, 3 * n);
        model.energy_gradient(&x, Some(&mut internal)).unwrap();
        let h = 1e-7;
        for k in 0..3 * n {
            let mut plus = x.clone();
            let mut minus = x.clone();
            plus[k / 3][k % 3] += h;
            minus[k / 3][k % 3] -= h;
            let fd = (objective.value(&plus) - objective.value(&minus)) / (2.0 * h);
            assert!((fd - gradient[k / 3][k % 3]).abs() < 1e-6 * gradient[k / 3][k % 3].abs().max(1e-3));
            // The outer terms' Hessian is the diagonal inertia m/h².
            let outer = (objective.value_gradient(&plus, None).unwrap().1[k / 3]
                - model.energy_gradient(&plus, None).unwrap().1[k / 3]
                - (objective.value_gradient(&minus, None).unwrap().1[k / 3]
                    - model.energy_gradient(&minus, None).unwrap().1[k / 3]))
                / (2.0 * h);
            let expected = hessian[(k, k)] - internal[(k, k)];
            assert!((outer[k % 3] - expected).abs() < 1e-6 * expected);
            assert!((expected - model.masses[k / 3] / 1e-4).abs() < 1e-9 * expected);
        }
    }
}
