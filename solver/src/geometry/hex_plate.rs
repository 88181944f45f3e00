//! Hexagonal plates (the scales of scale mail) as closed prism meshes.

use super::error::{Problems, ShapeError};
use super::mesh_element::mesh_shape;
use super::ElementShape;
use crate::mesh_io::TriangleMesh;
use nalgebra::Vector3;
use std::f64::consts::PI;

/// A regular hexagonal prism centred at the origin of its frame: corners at
/// distance `circumradius` in the xy plane (the first on +x), faces at
/// z = ±`thickness`/2 (mm); 12 vertices, 20 outward triangles.
/// Volume (3√3/2)·R²·t, centre of mass at the origin.
pub fn hex_plate(circumradius: f64, thickness: f64) -> Result<ElementShape, ShapeError> {
    let mut problems = Problems::default();
    problems.positive("circumradius", circumradius);
    problems.positive("thickness", thickness);
    problems.finish()?;
    let mut mesh = TriangleMesh::default();
    for z in [-thickness / 2.0, thickness / 2.0] {
        for k in 0..6 {
            let a = PI / 3.0 * k as f64;
            mesh.vertices.push(Vector3::new(circumradius * a.cos(), circumradius * a.sin(), z));
        }
    }
    for k in 1..5 {
        mesh.triangles.push([0, k + 1, k]); // bottom, seen from below: clockwise from above
        mesh.triangles.push([6, 6 + k, 6 + k + 1]); // top, counter-clockwise from above
    }
    for k in 0..6 {
        let next = (k + 1) % 6;
        mesh.triangles.push([k, next, 6 + next]);
        mesh.triangles.push([k, 6 + next, 6 + k]);
    }
    mesh_shape(&mesh)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn prism_volume_is_analytic() {
        let s = hex_plate(2.0, 0.5).unwrap();
        let exact = 1.5 * 3f64.sqrt() * 4.0 * 0.5;
        assert!((s.volume - exact).abs() < 1e-12, "{} vs {exact}", s.volume);
        assert!(s.center_of_mass.norm() < 1e-12);
        assert_eq!((s.vertices.len(), s.faces.len(), s.edges.len()), (12, 20, 30));
        assert_eq!(hex_plate(0.0, 1.0).unwrap_err().problems[0].parameter, "circumradius");
    }
}
