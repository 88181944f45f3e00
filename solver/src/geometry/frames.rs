//! Rotation-minimizing frames along a closed polyline, closed without a seam.

use nalgebra::{Rotation3, Unit, Vector3};

/// An orthonormal frame at one polyline vertex: `tangent`, and `normal`,
/// `binormal` spanning the cross-section plane (right-handed: normal × binormal = tangent).
#[derive(Clone, Copy, Debug)]
pub struct Frame {
    /// Unit tangent of the polyline.
    pub tangent: Vector3<f64>,
    /// Unit normal, in the cross-section plane.
    pub normal: Vector3<f64>,
    /// Unit binormal, in the cross-section plane.
    pub binormal: Vector3<f64>,
}

/// Frames at the vertices of the closed polyline `points`, transported by the
/// double-reflection method (Wang, Jüttler, Zheng & Liu 2008, "Computation of
/// rotation minimizing frames", Algorithm 1) with vertex tangents the mean of the
/// adjacent segment directions. The first normal is horizontal, t × ẑ (for a ring
/// in the xy plane: radially outward), or x̂ where the tangent is vertical. The
/// holonomy (angle between the transported and the first normal after one loop)
/// is spread evenly over the vertices so that the frames close without a twist.
pub fn closed_polyline_frames(points: &[Vector3<f64>]) -> Vec<Frame> {
    let n = points.len();
    let tangents: Vec<Vector3<f64>> = (0..n)
        .map(|i| {
            let before = (points[i] - points[(i + n - 1) % n]).normalize();
            let after = (points[(i + 1) % n] - points[i]).normalize();
            (before + after).try_normalize(1e-12).unwrap_or(after)
        })
        .collect();
    let start = tangents[0].cross(&Vector3::z()).try_normalize(1e-9).unwrap_or_else(|| {
        let x = Vector3::x();
        (x - tangents[0] * tangents[0].dot(&x)).normalize()
    });
    let mut normals = Vec::with_capacity(n + 1);
    normals.push(start);
    for i in 0..n {
        let j = (i + 1) % n;
        let v1 = points[j] - points[i];
        let c1 = v1.dot(&v1);
        let r = normals[i];
        let r_l = r - v1 * (2.0 / c1 * v1.dot(&r));
        let t_l = tangents[i] - v1 * (2.0 / c1 * v1.dot(&tangents[i]));
        let v2 = tangents[j] - t_l;
        let c2 = v2.dot(&v2);
        let next = if c2 > 1e-24 { r_l - v2 * (2.0 / c2 * v2.dot(&r_l)) } else { r_l };
        normals.push((next - tangents[j] * tangents[j].dot(&next)).normalize());
    }
    // Signed angle from the first normal to the transported one, about the first tangent.
    let back = normals[n];
    let holonomy = start.cross(&back).dot(&tangents[0]).atan2(start.dot(&back));
    (0..n)
        .map(|i| {
            let twist = Rotation3::from_axis_angle(&Unit::new_normalize(tangents[i]), -holonomy * i as f64 / n as f64);
            let normal = twist * normals[i];
            Frame { tangent: tangents[i], normal, binormal: tangents[i].cross(&normal) }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::curve::ClosedCurve;

    #[test]
    fn circle_frames_are_radial_and_orthonormal() {
        let points = ClosedCurve::Circle { radius: 2.0 }.sample(32);
        for (p, f) in points.iter().zip(closed_polyline_frames(&points)) {
            assert!((f.normal - p / 2.0).norm() < 1e-12, "normal points outward");
            assert!(f.normal.dot(&f.tangent).abs() < 1e-12 && (f.binormal.norm() - 1.0).abs() < 1e-12);
            assert!((f.normal.cross(&f.binormal) - f.tangent).norm() < 1e-12, "right-handed");
        }
    }

    #[test]
    fn knot_frames_close_smoothly() {
        let points = ClosedCurve::TorusKnot { p: 2, q: 3, radius: 3.0, winding_radius: 1.0 }.sample(200);
        let frames = closed_polyline_frames(&points);
        // Consecutive normals, including the last to the first, turn by a small angle.
        for i in 0..frames.len() {
            let (a, b) = (frames[i].normal, frames[(i + 1) % frames.len()].normal);
            assert!(a.angle(&b) < 0.2, "normal jumps by {} at {i}", a.angle(&b));
        }
    }
}
