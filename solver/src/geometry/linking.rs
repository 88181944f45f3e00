//! Linking number of two closed polylines: the topological test that two
//! elements are interlocked.

use nalgebra::Vector3;

/// The Gauss linking number of two disjoint closed polylines (vertices in order,
/// the last joined to the first), as the exact sum over segment pairs of their
/// signed solid-angle contributions, divided by 4π and rounded (Klenin &
/// Langowski 2000, "Computation of writhe in modeling of supercoiled DNA",
/// Biopolymers 54, eq. 13–16). ±1 for two rings linked once, 0 for unlinked.
pub fn linking_number(a: &[Vector3<f64>], b: &[Vector3<f64>]) -> i32 {
    let mut total = 0.0;
    for i in 0..a.len() {
        let (p1, p2) = (a[i], a[(i + 1) % a.len()]);
        for j in 0..b.len() {
            let (p3, p4) = (b[j], b[(j + 1) % b.len()]);
            total += segment_pair_solid_angle(&p1, &p2, &p3, &p4);
        }
    }
    (total / (4.0 * std::f64::consts::PI)).round() as i32
}

/// Signed solid angle Ω subtended by segment pair (p1p2, p3p4): with
/// r_ij = p_j − p_i, the unit normals n1..n4 of the quadrilateral's faces and
/// Ω* = Σ asin(n_k·n_{k+1}), Ω = Ω*·sign((r34 × r12)·r13).
fn segment_pair_solid_angle(p1: &Vector3<f64>, p2: &Vector3<f64>, p3: &Vector3<f64>, p4: &Vector3<f64>) -> f64 {
    let (r13, r14, r23, r24) = (p3 - p1, p4 - p1, p3 - p2, p4 - p2);
    let normals = [r13.cross(&r14), r14.cross(&r24), r24.cross(&r23), r23.cross(&r13)];
    let Some(n) = normals.iter().map(|n| n.try_normalize(1e-300)).collect::<Option<Vec<_>>>() else {
        return 0.0; // a degenerate (coplanar) pair subtends no solid angle
    };
    let omega: f64 = (0..4).map(|k| n[k].dot(&n[(k + 1) % 4]).clamp(-1.0, 1.0).asin()).sum();
    let orientation = (p4 - p3).cross(&(p2 - p1)).dot(&r13);
    omega * orientation.signum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::curve::ClosedCurve;
    use nalgebra::Rotation3;

    fn circle(n: usize) -> Vec<Vector3<f64>> {
        ClosedCurve::Circle { radius: 1.0 }.sample(n)
    }

    fn moved(points: &[Vector3<f64>], rotation: Rotation3<f64>, shift: Vector3<f64>) -> Vec<Vector3<f64>> {
        points.iter().map(|p| rotation * p + shift).collect()
    }

    #[test]
    fn hopf_link_and_unlinked_rings() {
        let a = circle(40);
        let stand = Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2);
        let linked = moved(&a, stand, Vector3::new(1.0, 0.0, 0.0));
        assert_eq!(linking_number(&a, &linked).abs(), 1);
        // Reversing one curve flips the sign.
        let reversed: Vec<_> = linked.iter().rev().copied().collect();
        assert_eq!(linking_number(&a, &reversed), -linking_number(&a, &linked));
        // Apart, or standing next to each other without passing through: 0.
        assert_eq!(linking_number(&a, &moved(&a, stand, Vector3::new(3.0, 0.0, 0.0))), 0);
        assert_eq!(linking_number(&a, &moved(&a, Rotation3::identity(), Vector3::new(0.0, 0.0, 0.5))), 0);
    }

    #[test]
    fn torus_knot_around_the_core_links_q_times() {
        // A (p, q) torus knot winds q times around the core circle of its torus.
        let knot = ClosedCurve::TorusKnot { p: 2, q: 3, radius: 3.0, winding_radius: 1.0 }.sample(300);
        let core = ClosedCurve::Circle { radius: 3.0 }.sample(200);
        assert_eq!(linking_number(&knot, &core).abs(), 3);
        // And p times around the z axis, closed far away as a big rectangle.
        let axis = vec![
            Vector3::new(0.0, 0.0, -50.0),
            Vector3::new(0.0, 0.0, 50.0),
            Vector3::new(80.0, 0.0, 50.0),
            Vector3::new(80.0, 0.0, -50.0),
        ];
        assert_eq!(linking_number(&knot, &axis).abs(), 2);
    }
}
