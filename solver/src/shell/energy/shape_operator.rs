//! Per-triangle discrete shape operator (Gingold et al. 2004; paper §3.4):
//! `S = Σ_i θ_i/(2Ā|ē_i|) t̄_i t̄_iᵀ` over the triangle's three edges, a full 2×2
//! tensor in the material frame, reported as the curvature point
//! `(κxx, κyy, κxy)` in 1/m. Boundary edges contribute nothing. Positive κ: the
//! sheet curves toward its +normal side (the sign of [`crate::shell::energy::dihedral`]).

use crate::shell::mesh::rest_state::TriangleRest;
use nalgebra::Vector3;

/// Curvature point `(κxx, κyy, κxy)` (1/m) of a triangle from its edge angles.
pub fn curvature_point(rest: &TriangleRest, edge_angles: &Vector3<f64>) -> Vector3<f64> {
    rest.curvature_weights * edge_angles
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shell::energy::dihedral::dihedral_angle;
    use crate::shell::mesh::rest_state::triangle_rest_states;
    use crate::shell::mesh::sheet::SheetMesh;
    use crate::shell::mesh::topology::SheetTopology;

    /// The dihedral angle (rad) of every hinge of the sheet at world positions `x` (m).
    fn hinge_angles(x: &[Vector3<f64>], topology: &SheetTopology) -> Vec<f64> {
        topology.hinges.iter().map(|h| dihedral_angle(&h.nodes.map(|i| x[i]))).collect()
    }

    /// The three edge angles of triangle `t` (0 on boundary edges).
    fn triangle_edge_angles(t: usize, topology: &SheetTopology, angles: &[f64]) -> Vector3<f64> {
        Vector3::from_fn(|i, _| topology.triangle_hinges[t][i].map_or(0.0, |h| angles[h]))
    }

    fn curvatures(sheet: &SheetMesh, x: &[Vector3<f64>], angle: f64) -> Vec<Vector3<f64>> {
        let topology = SheetTopology::new(sheet.nodes.len(), &sheet.triangles).unwrap();
        let rest = triangle_rest_states(sheet, angle);
        let angles = hinge_angles(x, &topology);
        (0..sheet.triangles.len())
            .map(|t| curvature_point(&rest[t], &triangle_edge_angles(t, &topology, &angles)))
            .collect()
    }

    fn interior_triangles(sheet: &SheetMesh) -> Vec<usize> {
        let topology = SheetTopology::new(sheet.nodes.len(), &sheet.triangles).unwrap();
        (0..sheet.triangles.len()).filter(|&t| topology.triangle_hinges[t].iter().all(Option::is_some)).collect()
    }

    #[test]
    fn cylinder_has_one_over_radius_across_and_zero_along_its_axis() {
        // Wrap a flat rectangle (x across, y along the axis) onto a cylinder of radius ρ
        // whose axis is parallel to y, curving toward +z: arc length x ↦ angle x/ρ.
        let rho = 0.05;
        let sheet = SheetMesh::rectangle(0.04, 0.03, 40, 6).unwrap();
        let x: Vec<_> = sheet
            .nodes
            .iter()
            .map(|p| Vector3::new(rho * (p.x / rho).sin(), p.y, rho * (1.0 - (p.x / rho).cos())))
            .collect();
        for (frame, expected) in
            [(0.0, Vector3::new(1.0 / rho, 0.0, 0.0)), (std::f64::consts::FRAC_PI_2, Vector3::new(0.0, 1.0 / rho, 0.0))]
        {
            let k = curvatures(&sheet, &x, frame);
            for t in interior_triangles(&sheet) {
                assert!((k[t] - expected).norm() < 1e-3 / rho, "triangle {t}: {:?}", k[t]);
            }
        }
        // Bending the other way flips the sign.
        let down: Vec<_> = x.iter().map(|p| Vector3::new(p.x, p.y, -p.z)).collect();
        let k = curvatures(&sheet, &down, 0.0);
        let t = interior_triangles(&sheet)[0];
        assert!((k[t].x + 1.0 / rho).abs() < 1e-3 / rho);
    }

    #[test]
    fn sphere_has_one_over_radius_in_both_directions() {
        // Azimuthal-equidistant map of a small square onto a sphere of radius ρ (curving toward +z).
        let rho = 0.2;
        let sheet = SheetMesh::rectangle(0.03, 0.03, 20, 20).unwrap();
        let x: Vec<_> = sheet
            .nodes
            .iter()
            .map(|p| {
                let r = p.x.hypot(p.y);
                let (s, c) = (r / rho).sin_cos();
                let scale = if r > 0.0 { rho * s / r } else { 1.0 };
                Vector3::new(p.x * scale, p.y * scale, rho * (1.0 - c))
            })
            .collect();
        let k = curvatures(&sheet, &x, 0.7);
        let interior = interior_triangles(&sheet);
        let mean = interior.iter().map(|&t| k[t]).sum::<Vector3<f64>>() / interior.len() as f64;
        let exact = Vector3::new(1.0 / rho, 1.0 / rho, 0.0);
        assert!((mean - exact).norm() < 0.005 / rho, "mean {mean:?}");
        // Per triangle on this regular mesh (irregular meshes are noisier per triangle).
        for &t in &interior {
            assert!((k[t] - exact).norm() < 0.02 / rho, "triangle {t}: {:?}", k[t]);
        }
    }

    #[test]
    fn total_mean_curvature_equals_sum_of_angle_times_length() {
        let sheet = SheetMesh::disk(0.03, 4).unwrap();
        let x: Vec<_> = sheet
            .nodes
            .iter()
            .map(|p| Vector3::new(p.x, p.y, 30.0 * p.x * p.x - 20.0 * p.x * p.y + 80.0 * p.y.powi(3)))
            .collect();
        let topology = SheetTopology::new(sheet.nodes.len(), &sheet.triangles).unwrap();
        let rest = triangle_rest_states(&sheet, 0.25);
        let angles = hinge_angles(&x, &topology);
        let faces: f64 = (0..sheet.triangles.len())
            .map(|t| {
                let k = curvature_point(&rest[t], &triangle_edge_angles(t, &topology, &angles));
                rest[t].area * (k.x + k.y)
            })
            .sum();
        let edges: f64 = topology
            .hinges
            .iter()
            .zip(&angles)
            .map(|(h, theta)| theta * (sheet.nodes[h.nodes[1]] - sheet.nodes[h.nodes[0]]).norm())
            .sum();
        assert!(edges.abs() > 1e-4);
        assert!((faces - edges).abs() < 1e-12 * edges.abs().max(1.0));
    }
}
