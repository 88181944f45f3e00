//! A coarse grid of signed distances to a closed boundary, used to certify
//! that a strain point lies inside without a BVH search.
//!
//! The signed distance d to a closed surface is 1-Lipschitz, so for any grid
//! node g, `d(p) ≤ d(g) + |p − g|`; when that bound is negative, p is inside by
//! at least its magnitude. The penalty only needs `max(d, 0)`, so such points
//! need no exact query.

use nalgebra::Vector3;

/// Nodes per axis of the grid (13³ = 2197 exact queries when built).
pub const GRID_NODES: usize = 13;

/// Signed distances sampled on a regular grid over a box (strain-space units).
#[derive(Clone, Debug)]
pub struct DistanceGrid {
    lo: Vector3<f64>,
    spacing: Vector3<f64>,
    values: Vec<f64>,
}

impl DistanceGrid {
    /// Samples `signed_distance` at [`GRID_NODES`]³ nodes spanning the box `[lo, hi]`.
    pub fn new(lo: Vector3<f64>, hi: Vector3<f64>, signed_distance: impl Fn(&Vector3<f64>) -> f64) -> Self {
        let spacing = (hi - lo) / (GRID_NODES - 1) as f64;
        let mut values = Vec::with_capacity(GRID_NODES.pow(3));
        for i in 0..GRID_NODES {
            for j in 0..GRID_NODES {
                for k in 0..GRID_NODES {
                    values.push(signed_distance(
                        &(lo + spacing.component_mul(&Vector3::new(i as f64, j as f64, k as f64))),
                    ));
                }
            }
        }
        Self { lo, spacing, values }
    }

    /// `d(g) + |p − g|` at the grid node g nearest to `p`, if negative: an upper
    /// bound on the signed distance of a point certified inside. `None` otherwise.
    pub fn inside_bound(&self, p: &Vector3<f64>) -> Option<f64> {
        let mut index = [0; 3];
        for (axis, slot) in index.iter_mut().enumerate() {
            let t = (p[axis] - self.lo[axis]) / self.spacing[axis];
            if !(t > -0.5 && t < GRID_NODES as f64 - 0.5) {
                return None;
            }
            *slot = t.round() as usize;
        }
        let node =
            self.lo + self.spacing.component_mul(&Vector3::new(index[0] as f64, index[1] as f64, index[2] as f64));
        let bound = self.values[(index[0] * GRID_NODES + index[1]) * GRID_NODES + index[2]] + (p - node).norm();
        (bound < 0.0).then_some(bound)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bounds_a_sphere_from_above_and_certifies_its_core() {
        // Sphere of radius 1 about (0.2, 0, 0): d(p) = |p − c| − 1.
        let centre = Vector3::new(0.2, 0.0, 0.0);
        let d = |p: &Vector3<f64>| (p - centre).norm() - 1.0;
        let grid = DistanceGrid::new(Vector3::new(-0.8, -1.0, -1.0), Vector3::new(1.2, 1.0, 1.0), d);
        let mut certified = 0;
        for i in 0..2000 {
            // A deterministic scatter over a slightly larger box.
            let s = i as f64;
            let p = Vector3::new(
                (s * 0.618).fract() * 2.6 - 1.1,
                (s * 0.414).fract() * 2.6 - 1.3,
                (s * 0.732).fract() * 2.6 - 1.3,
            );
            if let Some(bound) = grid.inside_bound(&p) {
                certified += 1;
                assert!(bound < 0.0 && bound >= d(&p) - 1e-12, "at {p:?}: bound {bound}, distance {}", d(&p));
            }
        }
        assert!(certified > 200, "{certified}");
        assert!(grid.inside_bound(&centre).is_some_and(|b| b < -0.8));
        assert!(grid.inside_bound(&Vector3::new(1.25, 0.0, 0.0)).is_none());
        assert!(grid.inside_bound(&Vector3::new(5.0, 0.0, 0.0)).is_none());
    }
}
