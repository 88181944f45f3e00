//! Simple closed, outward-oriented strain-space boundary shapes (boxes and
//! ellipsoids) for tests, benchmarks and synthetic example materials.

use crate::mesh_io::TriangleMesh;
use nalgebra::Vector3;
use std::collections::HashMap;

/// An axis-aligned box `[lo, hi]` as a closed outward triangle mesh (12 triangles).
pub fn box_mesh(lo: Vector3<f64>, hi: Vector3<f64>) -> TriangleMesh {
    let vertices = (0..8)
        .map(|i| {
            Vector3::new(
                if i & 1 == 0 { lo.x } else { hi.x },
                if i & 2 == 0 { lo.y } else { hi.y },
                if i & 4 == 0 { lo.z } else { hi.z },
            )
        })
        .collect();
    let triangles = vec![
        [0, 2, 1],
        [1, 2, 3], // z = lo
        [4, 5, 6],
        [5, 7, 6], // z = hi
        [0, 1, 4],
        [1, 5, 4], // y = lo
        [2, 6, 3],
        [3, 6, 7], // y = hi
        [0, 4, 2],
        [2, 4, 6], // x = lo
        [1, 3, 5],
        [3, 7, 5], // x = hi
    ];
    TriangleMesh { vertices, triangles }
}

/// An ellipsoid with the given centre and semi-axes, triangulated by
/// subdividing an octahedron `subdivisions` times (8·4ⁿ triangles).
pub fn ellipsoid_mesh(center: Vector3<f64>, semi_axes: Vector3<f64>, subdivisions: usize) -> TriangleMesh {
    let mut unit = vec![Vector3::x(), -Vector3::x(), Vector3::y(), -Vector3::y(), Vector3::z(), -Vector3::z()];
    let mut triangles = vec![[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4], [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]];
    for _ in 0..subdivisions {
        let mut midpoint: HashMap<(usize, usize), usize> = HashMap::new();
        let mut split = |a: usize, b: usize, unit: &mut Vec<Vector3<f64>>| {
            *midpoint.entry((a.min(b), a.max(b))).or_insert_with(|| {
                unit.push((unit[a] + unit[b]).normalize());
                unit.len() - 1
            })
        };
        let mut finer = Vec::with_capacity(4 * triangles.len());
        for [a, b, c] in triangles {
            let (ab, bc, ca) = (split(a, b, &mut unit), split(b, c, &mut unit), split(c, a, &mut unit));
            finer.extend([[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]]);
        }
        triangles = finer;
    }
    let vertices = unit.iter().map(|u| center + u.component_mul(&semi_axes)).collect();
    TriangleMesh { vertices, triangles }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shell::limits::strain_boundary::StrainBoundary;

    #[test]
    fn ellipsoid_is_a_valid_boundary_close_to_the_exact_surface() {
        let mesh = ellipsoid_mesh(Vector3::new(0.01, 0.0, 0.0), Vector3::new(0.1, 0.2, 0.05), 4);
        assert_eq!(mesh.triangles.len(), 8 * 256);
        let boundary = StrainBoundary::stretch_from_mesh(&mesh).unwrap();
        let d = boundary.signed_distance(&Vector3::new(0.31, 0.0, 0.0)).distance;
        assert!((d - 0.2).abs() < 1e-12, "distance {d}");
        let inside = boundary.signed_distance(&Vector3::new(0.0, 0.0, 0.0)).distance;
        assert!((inside + 0.05).abs() < 2e-3, "distance {inside}");
    }
}
