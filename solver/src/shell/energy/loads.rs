//! External loads and supports: gravity, point forces and clamped nodes, and the
//! potential of the (conservative) loads, `E_ext = −Σ m_v g·x_v − Σ f·x_v`.

use nalgebra::Vector3;

/// A force (N) applied at one node.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointForce {
    /// Node index.
    pub node: usize,
    /// Force vector (N, world frame).
    pub force: Vector3<f64>,
}

/// Loads and supports of a simulation (SI, world frame).
#[derive(Clone, Debug, PartialEq)]
pub struct Loads {
    /// Gravitational acceleration (m/s²); zero for none.
    pub gravity: Vector3<f64>,
    /// Point forces.
    pub point_forces: Vec<PointForce>,
    /// `clamped[v]`: node v is held at its initial position.
    pub clamped: Vec<bool>,
}

impl Loads {
    /// The constant external force on every node (N): weight plus point forces.
    pub fn nodal_forces(&self, masses: &[f64]) -> Vec<Vector3<f64>> {
        let mut forces: Vec<Vector3<f64>> = masses.iter().map(|m| self.gravity * *m).collect();
        for p in &self.point_forces {
            forces[p.node] += p.force;
        }
        forces
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weight_and_point_forces_add_up() {
        let loads = Loads {
            gravity: Vector3::new(0.0, 0.0, -10.0),
            point_forces: vec![PointForce { node: 1, force: Vector3::new(1.0, 0.0, 0.0) }],
            clamped: vec![false, false],
        };
        let f = loads.nodal_forces(&[0.5, 0.25]);
        assert_eq!(f, vec![Vector3::new(0.0, 0.0, -5.0), Vector3::new(1.0, 0.0, -2.5)]);
    }
}
