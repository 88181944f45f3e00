//! Point–edge (segment) squared distance with its closest-feature type, used by the
//! point–triangle and edge–edge type selections for degenerate and parallel cases.

use super::point_line::point_line_distance;
use super::point_point::point_point_distance;
use nalgebra::Vector3;

/// Which feature of the segment (e0, e1) is closest to the point.
#[allow(non_camel_case_types)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PointEdgeDistanceType {
    /// The endpoint e0 (also chosen for a zero-length segment).
    P_E0,
    /// The endpoint e1.
    P_E1,
    /// The interior of the segment (point–line distance).
    P_E,
}

/// Closest feature of segment (e0, e1) to p, from the projection parameter
/// t = (p − e0)·(e1 − e0)/‖e1 − e0‖²: t ≤ 0 → e0, t ≥ 1 → e1, else the interior.
pub fn point_edge_distance_type(p: &Vector3<f64>, e0: &Vector3<f64>, e1: &Vector3<f64>) -> PointEdgeDistanceType {
    let e = e1 - e0;
    let (along, length_squared) = ((p - e0).dot(&e), e.norm_squared());
    if length_squared <= 0.0 || along <= 0.0 {
        PointEdgeDistanceType::P_E0
    } else if along >= length_squared {
        PointEdgeDistanceType::P_E1
    } else {
        PointEdgeDistanceType::P_E
    }
}

/// Squared distance (mm²) from p to segment (e0, e1) for the given type.
pub fn point_edge_distance(p: &Vector3<f64>, e0: &Vector3<f64>, e1: &Vector3<f64>, ty: PointEdgeDistanceType) -> f64 {
    match ty {
        PointEdgeDistanceType::P_E0 => point_point_distance(p, e0),
        PointEdgeDistanceType::P_E1 => point_point_distance(p, e1),
        PointEdgeDistanceType::P_E => point_line_distance(p, e0, e1),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::test_support::Rng;

    #[test]
    fn distance_matches_sampling_of_the_segment() {
        let mut rng = Rng::new(6);
        for _ in 0..200 {
            let [p, e0, e1, _] = rng.points(-1.0, 1.0);
            let d = point_edge_distance(&p, &e0, &e1, point_edge_distance_type(&p, &e0, &e1));
            let samples = 2000;
            let sampled = (0..=samples)
                .map(|i| (p - e0.lerp(&e1, i as f64 / samples as f64)).norm())
                .fold(f64::INFINITY, f64::min);
            let spacing = (e1 - e0).norm() / samples as f64;
            assert!(d <= sampled * sampled + 1e-12, "typed distance exceeds a sample");
            assert!(sampled - d.sqrt() <= spacing, "typed distance {d} far below sampled {sampled}");
        }
    }

    #[test]
    fn zero_length_segment_is_a_point() {
        let e = Vector3::new(1.0, 2.0, 3.0);
        let p = Vector3::new(1.0, 2.0, 5.0);
        let ty = point_edge_distance_type(&p, &e, &e);
        assert_eq!(ty, PointEdgeDistanceType::P_E0);
        assert_eq!(point_edge_distance(&p, &e, &e, ty), 4.0);
    }
}
