//! Volume and centre of mass of element shapes (uniform density).

use nalgebra::Vector3;

/// Signed volume (mm³) and centroid (mm) of a closed triangle mesh by the
/// divergence theorem: each outward triangle (a, b, c) spans a tetrahedron with
/// the origin of volume a·(b×c)/6 and centroid (a+b+c)/4 (e.g. Zhang & Chen 2001,
/// "Efficient feature extraction for 2D/3D objects in mesh representation").
/// Exact for the mesh; positive for outward orientation. The centroid is the
/// origin when the volume is zero.
pub fn mesh_volume_and_centroid(vertices: &[Vector3<f64>], faces: &[[usize; 3]]) -> (f64, Vector3<f64>) {
    let mut volume = 0.0;
    let mut moment = Vector3::zeros();
    for f in faces {
        let (a, b, c) = (vertices[f[0]], vertices[f[1]], vertices[f[2]]);
        let v = a.dot(&b.cross(&c)) / 6.0;
        volume += v;
        moment += v * (a + b + c) / 4.0;
    }
    let centroid = if volume != 0.0 { moment / volume } else { Vector3::zeros() };
    (volume, centroid)
}

/// Volume (mm³) and centre of mass (mm) of a round tube of `radius` around a
/// closed polyline: π r² · length and the length-weighted centroid of the
/// segments (the codimensional representation; exact up to the miter overlaps
/// at the vertices, which vanish with the segment length).
pub fn closed_polyline_volume_and_centroid(points: &[Vector3<f64>], radius: f64) -> (f64, Vector3<f64>) {
    let mut length = 0.0;
    let mut moment = Vector3::zeros();
    for (i, &a) in points.iter().enumerate() {
        let b = points[(i + 1) % points.len()];
        let l = (b - a).norm();
        length += l;
        moment += l * (a + b) / 2.0;
    }
    let centroid = if length > 0.0 { moment / length } else { Vector3::zeros() };
    (std::f64::consts::PI * radius * radius * length, centroid)
}
