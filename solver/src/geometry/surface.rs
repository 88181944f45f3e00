//! Closed triangle surfaces of element shapes, for output and visualisation.

use super::frames::closed_polyline_frames;
use super::ElementShape;
use crate::mesh_io::TriangleMesh;
use std::f64::consts::TAU;

impl ElementShape {
    /// The element's surface in its own frame (mm): its faces as they are, plus
    /// every round-tube loop (`thick_loops`) swept as a closed triangle tube with
    /// `segments_around` vertices per ring (at least 3), of the loop's vertex radius, along
    /// rotation-minimizing frames. Outward-oriented.
    pub fn surface(&self, segments_around: usize) -> TriangleMesh {
        let m = segments_around.max(3);
        // Face vertices only: centreline vertices are not on the surface.
        let mut mesh = TriangleMesh::default();
        let mut index = vec![usize::MAX; self.vertices.len()];
        for f in &self.faces {
            let t = f.map(|i| {
                if index[i] == usize::MAX {
                    index[i] = mesh.vertices.len();
                    mesh.vertices.push(self.vertices[i]);
                }
                index[i]
            });
            mesh.triangles.push(t);
        }
        for cycle in self.thick_loops() {
            let points: Vec<_> = cycle.iter().map(|&i| self.vertices[i]).collect();
            let frames = closed_polyline_frames(&points);
            let base = mesh.vertices.len();
            for (&i, f) in cycle.iter().zip(&frames) {
                let r = self.vertex_radius[i];
                for j in 0..m {
                    let a = TAU * j as f64 / m as f64;
                    mesh.vertices.push(self.vertices[i] + (f.normal * a.cos() + f.binormal * a.sin()) * r);
                }
            }
            let n = cycle.len();
            let v = |k: usize, j: usize| base + (k % n) * m + j % m;
            for k in 0..n {
                for j in 0..m {
                    mesh.triangles.push([v(k, j), v(k, j + 1), v(k + 1, j + 1)]);
                    mesh.triangles.push([v(k, j), v(k + 1, j + 1), v(k + 1, j)]);
                }
            }
        }
        mesh
    }
}

#[cfg(test)]
mod tests {
    use crate::geometry::mesh_element::mesh_shape;
    use crate::geometry::torus::torus;

    #[test]
    fn swept_torus_surface_is_a_valid_closed_mesh() {
        let shape = torus(3.0, 0.5, 48).unwrap();
        let surface = shape.surface(16);
        assert_eq!((surface.vertices.len(), surface.triangles.len()), (48 * 16, 2 * 48 * 16));
        let solid = mesh_shape(&surface).unwrap();
        // Inscribed polygons in both directions: slightly below π r² · length.
        assert!(solid.volume < shape.volume && solid.volume > 0.97 * shape.volume);
    }
}
