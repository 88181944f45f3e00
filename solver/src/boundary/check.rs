//! Validity of a boundary mesh: closed, manifold, outward, around the origin.

use super::{hull::orientation, BoundaryError, BoundaryMesh};
use nalgebra::Vector3;
use std::collections::HashMap;

/// A triangle is degenerate when twice its area is at most this fraction of its
/// longest edge squared.
const DEGENERATE_RATIO: f64 = 1e-12;

fn invalid(message: String) -> BoundaryError {
    BoundaryError::InvalidMesh(message)
}

/// Solid angle subtended at the origin by the triangle (a, b, c), signed by its
/// orientation (Van Oosterom & Strackee 1983, IEEE Trans. Biomed. Eng. 30(2)):
/// tan(Ω/2) = a·(b×c) / (|a||b||c| + (a·b)|c| + (a·c)|b| + (b·c)|a|).
fn solid_angle(a: &Vector3<f64>, b: &Vector3<f64>, c: &Vector3<f64>) -> f64 {
    let (la, lb, lc) = (a.norm(), b.norm(), c.norm());
    let numerator = a.dot(&b.cross(c));
    let denominator = la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la;
    2.0 * numerator.atan2(denominator)
}

impl BoundaryMesh {
    /// Verifies that this is a valid boundary: axis names and units match the space;
    /// at least four finite vertices, each used; every edge shared by exactly two
    /// triangles with opposite orientation (closed, manifold, consistently
    /// oriented); no degenerate triangle; every triangle faces away from the origin
    /// (the cone from the origin over it has positive volume, decided exactly); and
    /// the surface winds around the origin exactly once (total solid angle 4π), so
    /// the origin is strictly inside and the enclosed volume is positive.
    pub fn check(&self) -> Result<(), BoundaryError> {
        if self.axes != self.space.axes() || self.units != self.space.units() {
            return Err(invalid(format!(
                "axes {:?} in {} do not match the {:?} space ({:?} in {})",
                self.axes,
                self.units,
                self.space,
                self.space.axes(),
                self.space.units()
            )));
        }
        if let Some(index) = self.points.iter().position(|p| !p.iter().all(|c| c.is_finite())) {
            return Err(invalid(format!("sample point {index} has a non-finite coordinate")));
        }
        if self.vertices.len() < 4 || self.triangles.len() < 4 {
            return Err(invalid(format!(
                "{} vertices and {} triangles cannot enclose a volume",
                self.vertices.len(),
                self.triangles.len()
            )));
        }
        if let Some(index) = self.vertices.iter().position(|p| !p.iter().all(|c| c.is_finite())) {
            return Err(invalid(format!("vertex {index} has a non-finite coordinate")));
        }
        self.check_topology()?;
        self.check_geometry()
    }

    fn check_topology(&self) -> Result<(), BoundaryError> {
        let mut used = vec![false; self.vertices.len()];
        let mut directed: HashMap<(usize, usize), usize> = HashMap::new();
        for (index, t) in self.triangles.iter().enumerate() {
            if t.iter().any(|&v| v >= self.vertices.len()) {
                return Err(invalid(format!("triangle {index} refers to a vertex that does not exist")));
            }
            if t[0] == t[1] || t[1] == t[2] || t[2] == t[0] {
                return Err(invalid(format!("triangle {index} repeats a vertex")));
            }
            for k in 0..3 {
                used[t[k]] = true;
                let edge = (t[k], t[(k + 1) % 3]);
                if let Some(other) = directed.insert(edge, index) {
                    return Err(invalid(format!(
                        "edge {edge:?} runs the same way in triangles {other} and {index}: \
                         inconsistent orientation or more than two triangles on one edge"
                    )));
                }
            }
        }
        if let Some(((a, b), index)) = directed.iter().find(|(&(a, b), _)| !directed.contains_key(&(b, a))) {
            return Err(invalid(format!(
                "edge ({a}, {b}) of triangle {index} has no opposite triangle: the mesh is not closed"
            )));
        }
        if let Some(vertex) = used.iter().position(|&u| !u) {
            return Err(invalid(format!("vertex {vertex} belongs to no triangle")));
        }
        Ok(())
    }

    fn check_geometry(&self) -> Result<(), BoundaryError> {
        let origin = Vector3::zeros();
        let mut total_angle = 0.0;
        for (index, t) in self.triangles.iter().enumerate() {
            let [a, b, c] = t.map(|i| &self.vertices[i]);
            let longest = (b - a).norm_squared().max((c - b).norm_squared()).max((a - c).norm_squared());
            if (b - a).cross(&(c - a)).norm() <= DEGENERATE_RATIO * longest {
                return Err(invalid(format!("triangle {index} is degenerate (zero area)")));
            }
            if orientation(a, b, c, &origin) <= 0.0 {
                return Err(invalid(format!(
                    "triangle {index} does not face away from the origin: the origin is not strictly \
                     inside, or the triangle is inward-oriented"
                )));
            }
            total_angle += solid_angle(a, b, c);
        }
        let turns = total_angle / (4.0 * std::f64::consts::PI);
        if (turns - 1.0).abs() > 1e-6 {
            return Err(invalid(format!("the surface winds {turns:.6} times around the origin instead of once")));
        }
        Ok(())
    }

    /// Enclosed volume (units³ of the space), positive for an outward mesh: the sum
    /// of the signed volumes of the cones from the origin, a·(b×c)/6 (divergence
    /// theorem).
    pub fn volume(&self) -> f64 {
        self.triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| self.vertices[i]);
                a.dot(&b.cross(&c)) / 6.0
            })
            .sum()
    }

    /// Length of the diagonal of the vertices' axis-aligned bounding box (units of
    /// the space); the scale for the paper's relative accuracy metric (§4.2).
    pub fn bounding_box_diagonal(&self) -> f64 {
        let mut low = Vector3::repeat(f64::INFINITY);
        let mut high = Vector3::repeat(f64::NEG_INFINITY);
        for v in &self.vertices {
            low = low.inf(v);
            high = high.sup(v);
        }
        if self.vertices.is_empty() {
            0.0
        } else {
            (high - low).norm()
        }
    }
}
