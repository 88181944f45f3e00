//! The limit queries of one configuration, kept for reuse: the signed distance
//! of every triangle's strain point to the stretch boundary and of its
//! curvature point to the bending boundary. Newton's line search records them
//! while it evaluates a trial point's energy; when the trial is accepted, the
//! gradient and Hessian at that same point take them from here instead of
//! querying the boundaries again. The queries are pure functions of the
//! positions, so the reused answers are the ones a fresh query would give, bit
//! for bit.

use crate::shell::limits::strain_boundary::SignedDistance;
use nalgebra::Vector3;

/// Per-triangle signed distances at the node positions they were computed for.
#[derive(Clone, Debug, Default)]
pub struct LimitQueries {
    /// The node positions (m) of the recorded configuration.
    positions: Vec<Vector3<f64>>,
    /// [`crate::shell::limits::strain_boundary::StrainBoundary::signed_distance_bound`] of each
    /// triangle's Green strain to the stretch boundary.
    pub(in crate::shell) stretch: Vec<SignedDistance>,
    /// The same for each triangle's curvature point (1/m) and the bending boundary.
    pub(in crate::shell) bend: Vec<SignedDistance>,
}

impl LimitQueries {
    /// Empties the record and ties it to the positions `x` (m) about to be queried.
    pub(in crate::shell) fn start(&mut self, x: &[Vector3<f64>]) {
        self.positions.clear();
        self.positions.extend_from_slice(x);
        self.stretch.clear();
        self.bend.clear();
    }

    /// Whether this record holds all `triangles` queries of exactly the positions `x`.
    pub fn holds(&self, x: &[Vector3<f64>], triangles: usize) -> bool {
        self.stretch.len() == triangles && self.bend.len() == triangles && self.positions == x
    }
}
