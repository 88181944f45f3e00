//! Contact between elements that are not neighbours in the flat sheet: the sheet folding or
//! wrapping onto itself (paper §4.2: the 4-in-1 chainmail's bending "limits" occur when
//! remote elements come into contact upon folding).
//!
//! A bent patch of radius R at curvature κ wraps through the angle 2κR; past about 2π its rim
//! meets itself whatever the material. A limit set by such a contact measures the patch's
//! size, not the material, so bending results count these pairs and characterizations flag
//! the probes they stopped.

use crate::system::ContactSystem;
use nalgebra::DVector;

/// The body pairs of a finite patch (one copy per body) that are within the barrier's reach
/// at `q` although their bounding spheres are apart at rest: remote contacts.
pub fn remote_pairs(system: &ContactSystem, q: &DVector<f64>) -> Vec<(usize, usize)> {
    system
        .touching_pairs(q, system.params.d_hat)
        .into_iter()
        .filter(|&(a, b)| {
            let rest_distance = (system.bodies[a].rest_center - system.bodies[b].rest_center).norm();
            rest_distance > system.bodies[a].size() + system.bodies[b].size()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenarios::finite_patch::patch_system;
    use crate::system::{Body, ContactParams};
    use nalgebra::{Matrix3, Vector3};
    use std::sync::Arc;

    /// Rings (R = 2.5, r = 0.5 mm, bounding radius 3 mm) in horizontal planes: ring 1 overlaps
    /// ring 0 from 0.5 mm above (a neighbour: centres 4.3 mm apart), ring 2 lies 20 mm away.
    fn three_rings() -> ContactSystem {
        let shape = Arc::new(crate::geometry::torus(2.5, 0.5, 48).unwrap());
        let body = |c: Vector3<f64>| Body::placed(shape.clone(), &c, &Matrix3::identity());
        let centres = [Vector3::zeros(), Vector3::new(4.0, 0.0, 1.5), Vector3::new(20.0, 0.0, 0.0)];
        patch_system(centres.into_iter().map(body).collect(), ContactParams::default())
    }

    /// `q` with body `b`'s centre moved by `d` (mm).
    fn moved(q: &DVector<f64>, b: usize, d: Vector3<f64>) -> DVector<f64> {
        let mut q = q.clone();
        for k in 0..3 {
            q[12 * b + k] += d[k];
        }
        q
    }

    #[test]
    fn only_pairs_apart_at_rest_that_come_within_reach_are_remote() {
        let system = three_rings();
        let rest = system.rest_dofs();
        let reach = system.params.d_hat;
        assert!(system.touching_pairs(&rest, reach).is_empty());
        // The neighbour lowered to a 1 µm gap: touching, but not remote.
        let lower = system.min_gap(&rest, 1.0) - 1e-3;
        let close = moved(&rest, 1, Vector3::new(0.0, 0.0, -lower));
        assert_eq!(system.touching_pairs(&close, reach), vec![(0, 1)]);
        assert!(remote_pairs(&system, &close).is_empty());
        // The far ring slid to a 1 µm gap from ring 0 (ring 1 lifted out of the way): remote.
        let lifted = moved(&rest, 1, Vector3::new(0.0, 0.0, 50.0));
        let slide = system.min_gap(&lifted, 20.0) - 1e-3;
        let folded = moved(&lifted, 2, Vector3::new(-slide, 0.0, 0.0));
        assert_eq!(remote_pairs(&system, &folded), vec![(0, 2)]);
        // Twice the barrier's reach away, it is no contact at all.
        let apart = moved(&folded, 2, Vector3::new(2.0 * reach, 0.0, 0.0));
        assert!(system.touching_pairs(&apart, reach).is_empty());
    }
}
