//! Composite elements: parts rigidly joined into one element.

use super::ElementShape;
use nalgebra::{Matrix3, Vector3};

/// One part of a composite: a shape placed in the composite's frame by
/// x ↦ `rotation`·x + `position` (rotation a proper orthogonal matrix, mm).
#[derive(Clone, Debug)]
pub struct Part {
    /// The part's shape in its own frame.
    pub shape: ElementShape,
    /// Rotation from the part's frame to the composite's.
    pub rotation: Matrix3<f64>,
    /// Position of the part's origin in the composite's frame (mm).
    pub position: Vector3<f64>,
}

/// Joins `parts` into one element: vertex, edge and face lists are
/// concatenated (indices shifted), each keeping its part's radii; the volume is
/// the sum and the centre of mass the volume-weighted mean of the parts'
/// (the parts are assumed not to overlap).
pub fn composite(parts: &[Part]) -> ElementShape {
    let mut out = ElementShape {
        vertices: Vec::new(),
        vertex_radius: Vec::new(),
        edges: Vec::new(),
        edge_radius: Vec::new(),
        faces: Vec::new(),
        volume: 0.0,
        center_of_mass: Vector3::zeros(),
    };
    let mut moment = Vector3::zeros();
    for part in parts {
        let offset = out.vertices.len();
        let s = &part.shape;
        out.vertices.extend(s.vertices.iter().map(|v| part.rotation * v + part.position));
        out.vertex_radius.extend_from_slice(&s.vertex_radius);
        out.edges.extend(s.edges.iter().map(|e| e.map(|i| i + offset)));
        out.edge_radius.extend_from_slice(&s.edge_radius);
        out.faces.extend(s.faces.iter().map(|f| f.map(|i| i + offset)));
        out.volume += s.volume;
        moment += s.volume * (part.rotation * s.center_of_mass + part.position);
    }
    if out.volume > 0.0 {
        out.center_of_mass = moment / out.volume;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{hex_plate::hex_plate, torus::torus};

    #[test]
    fn ring_with_plate_sums_volumes_and_keeps_radii() {
        let ring = torus(3.0, 0.5, 32).unwrap();
        let plate = hex_plate(2.0, 0.4).unwrap();
        let lift = Vector3::new(0.0, 0.0, 1.0);
        let shape = composite(&[
            Part { shape: ring.clone(), rotation: Matrix3::identity(), position: Vector3::zeros() },
            Part { shape: plate.clone(), rotation: Matrix3::identity(), position: lift },
        ]);
        assert!((shape.volume - ring.volume - plate.volume).abs() < 1e-12);
        let expected = lift * plate.volume / (ring.volume + plate.volume);
        assert!((shape.center_of_mass - expected).norm() < 1e-12);
        assert_eq!(shape.edge_radius[0], 0.5);
        assert_eq!(shape.edge_radius[32], 0.0);
        assert_eq!(shape.faces[0], plate.faces[0].map(|i| i + 32));
        assert_eq!(shape.vertices[32], plate.vertices[0] + lift);
    }
}
