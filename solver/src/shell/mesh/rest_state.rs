//! Per-triangle rest quantities expressed in the material frame.
//!
//! The material frame is the sheet's xy frame rotated by `frame_angle` (radians,
//! counter-clockwise about +z): material coordinates of a rest point `(X, Y)` are
//! `R(−φ)·(X, Y)`. Strains and curvatures computed from these quantities are
//! therefore tensor components in the material frame, as the boundaries expect.

use crate::shell::mesh::sheet::SheetMesh;
use nalgebra::{Matrix2, Matrix3, Vector2};

/// Rest data of one triangle (SI units).
#[derive(Clone, Debug)]
pub struct TriangleRest {
    /// Rest area Ā (m²).
    pub area: f64,
    /// `β_v` for the three corners: `F = Σ_v x_v β_vᵀ` is the 3×2 deformation
    /// gradient from material coordinates to world positions (1/m).
    pub shape_gradients: [Vector2<f64>; 3],
    /// Maps the three edge dihedral angles (edge i opposite corner i) to the
    /// curvature point `(κxx, κyy, κxy)`: Gingold et al. 2004,
    /// `S = Σ_i θ_i/(2Ā|ē_i|) t̄_i t̄_iᵀ` with `t̄_i` the rest in-plane edge
    /// perpendicular of length |ē_i| (paper §3.4). Entries in 1/m.
    pub curvature_weights: Matrix3<f64>,
}

/// Rest data of every triangle of `sheet` for the material-frame angle `frame_angle` (rad).
pub fn triangle_rest_states(sheet: &SheetMesh, frame_angle: f64) -> Vec<TriangleRest> {
    let (sin, cos) = frame_angle.sin_cos();
    let to_material = |i: usize| {
        let p = sheet.nodes[i];
        Vector2::new(cos * p.x + sin * p.y, -sin * p.x + cos * p.y)
    };
    sheet
        .triangles
        .iter()
        .map(|t| {
            let corners = [to_material(t[0]), to_material(t[1]), to_material(t[2])];
            let dm = Matrix2::from_columns(&[corners[1] - corners[0], corners[2] - corners[0]]);
            let area = 0.5 * dm.determinant();
            // The sheet is validated non-degenerate and counter-clockwise, so Dm is invertible.
            let inverse = dm.try_inverse().unwrap_or_else(Matrix2::zeros);
            let beta1 = Vector2::new(inverse[(0, 0)], inverse[(0, 1)]);
            let beta2 = Vector2::new(inverse[(1, 0)], inverse[(1, 1)]);
            let mut weights = Matrix3::zeros();
            for i in 0..3 {
                let edge = corners[(i + 2) % 3] - corners[(i + 1) % 3];
                let length = edge.norm();
                let normal = Vector2::new(edge.y, -edge.x) / length;
                let w = length / (2.0 * area);
                weights[(0, i)] = w * normal.x * normal.x;
                weights[(1, i)] = w * normal.y * normal.y;
                weights[(2, i)] = w * normal.x * normal.y;
            }
            TriangleRest { area, shape_gradients: [-beta1 - beta2, beta1, beta2], curvature_weights: weights }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shape_gradients_reproduce_the_identity_and_area() {
        let sheet = SheetMesh::rectangle(0.3, 0.2, 3, 2).unwrap();
        let angle = 0.4;
        let rest = triangle_rest_states(&sheet, angle);
        let total: f64 = rest.iter().map(|r| r.area).sum();
        assert!((total - 0.06).abs() < 1e-15);
        let (s, c) = angle.sin_cos();
        for (t, r) in sheet.triangles.iter().zip(&rest) {
            // In material coordinates X̃: Σ_v X̃_v β_vᵀ = I.
            let mut f = Matrix2::zeros();
            for (&node, beta) in t.iter().zip(&r.shape_gradients) {
                let p = sheet.nodes[node];
                let material = Vector2::new(c * p.x + s * p.y, -s * p.x + c * p.y);
                f += material * beta.transpose();
            }
            assert!((f - Matrix2::identity()).norm() < 1e-12);
        }
    }
}
