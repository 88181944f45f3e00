//! Round tubes as closed centreline polylines with a thickness radius
//! (codimensional representation, exact for a circular cross-section).

use super::distance::segment_segment_distance;
use super::mass::closed_polyline_volume_and_centroid;
use super::ElementShape;
use nalgebra::Vector3;

/// The shape of a round tube of `radius` (mm) around the closed polyline
/// `points` (element frame, mm): every vertex and edge carries `radius`, edge i
/// joins vertices i and i+1 (cyclically); volume π r²·length, length-weighted centroid.
pub fn thick_closed_polyline(points: Vec<Vector3<f64>>, radius: f64) -> ElementShape {
    let n = points.len();
    let (volume, center_of_mass) = closed_polyline_volume_and_centroid(&points, radius);
    ElementShape {
        vertex_radius: vec![radius; n],
        edges: (0..n).map(|i| [i, (i + 1) % n]).collect(),
        edge_radius: vec![radius; n],
        faces: Vec::new(),
        vertices: points,
        volume,
        center_of_mass,
    }
}

/// If a tube of `radius` around the closed polyline `points` runs into itself,
/// a description of where; else `None`.
///
/// Two checks: at every vertex the circumradius of it and its two neighbours
/// (the discrete radius of curvature) must be at least r, or the tube folds
/// over itself at that bend; and two segments whose separation along the curve
/// exceeds π·r must be at least 2r apart (strands that meet; on an arc of
/// curvature radius ρ ≥ r the chord over arc length πr, 2ρ sin(πr / 2ρ), is
/// at least 2r, so bends pass this check).
pub fn self_intersection(points: &[Vector3<f64>], radius: f64) -> Option<String> {
    let n = points.len();
    for i in 0..n {
        let (a, b, c) = (points[(i + n - 1) % n], points[i], points[(i + 1) % n]);
        // Circumradius |ab||bc||ca| / (2 |ab × bc|); infinite on a straight run.
        let twice_area = (b - a).cross(&(c - b)).norm();
        let circumradius = (b - a).norm() * (c - b).norm() * (a - c).norm() / (2.0 * twice_area);
        if circumradius < radius {
            return Some(format!(
                "the curve bends with radius {circumradius:.4} mm at vertex {i}, tighter than the tube radius {radius}"
            ));
        }
    }
    let lengths: Vec<f64> = (0..n).map(|i| (points[(i + 1) % n] - points[i]).norm()).collect();
    let total: f64 = lengths.iter().sum();
    let mut start_at = Vec::with_capacity(n);
    let mut s = 0.0;
    for l in &lengths {
        start_at.push(s);
        s += l;
    }
    let mut worst: Option<f64> = None;
    for i in 0..n {
        for j in i + 1..n {
            // Curve length strictly between the two segments, the shorter way round.
            let forward = start_at[j] - (start_at[i] + lengths[i]);
            let backward = total - (start_at[j] + lengths[j]) + start_at[i];
            if forward.min(backward) <= std::f64::consts::PI * radius {
                continue;
            }
            let d = segment_segment_distance(&points[i], &points[(i + 1) % n], &points[j], &points[(j + 1) % n]);
            if d < 2.0 * radius && worst.is_none_or(|w| d < w) {
                worst = Some(d);
            }
        }
    }
    worst.map(|d| format!("strands of the curve come {d:.4} mm apart, closer than the tube diameter {}", 2.0 * radius))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::curve::ClosedCurve;

    #[test]
    fn ring_volume_is_pi_r2_times_length() {
        let points = ClosedCurve::Circle { radius: 2.0 }.sample(8);
        let length = 8.0 * 2.0 * 2.0 * (std::f64::consts::PI / 8.0).sin();
        let shape = thick_closed_polyline(points, 0.25);
        assert!((shape.volume - std::f64::consts::PI * 0.0625 * length).abs() < 1e-12);
        assert!(shape.center_of_mass.norm() < 1e-12);
        assert_eq!(shape.edges[7], [7, 0]);
    }

    #[test]
    fn self_intersection_found_only_when_tube_is_too_thick() {
        let points = ClosedCurve::TorusKnot { p: 2, q: 3, radius: 3.0, winding_radius: 1.0 }.sample(300);
        assert_eq!(self_intersection(&points, 0.9), None);
        assert!(self_intersection(&points, 1.05).is_some());
        // A circle is fine up to (almost) its own radius, but not past it.
        let circle = ClosedCurve::Circle { radius: 1.0 }.sample(400);
        assert_eq!(self_intersection(&circle, 0.9), None);
        assert!(self_intersection(&circle, 1.1).is_some());
    }
}
