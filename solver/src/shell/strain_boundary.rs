//! A strain-space boundary: a closed, outward-oriented triangle mesh around the
//! rest state (the origin), queried for the signed distance of a strain point.
//!
//! Signed distance through parry's BVH with pseudo-normals (`TriMeshFlags::ORIENTED`):
//! the closest point on the surface is found by a BVH descent and the sign from
//! the angle-weighted pseudo-normal of the closest feature (Bærentzen & Aanæs
//! 2005), which is robust for points far outside and deep inside.

use super::units::PER_METRE_PER_PER_MM;
use super::ShellError;
use crate::mesh_io::TriangleMesh;
use nalgebra::Vector3;
use parry3d_f64::math::Vector as ParryVector;
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::{TriMesh, TriMeshFlags};
use std::collections::HashMap;

/// A strain-space boundary ready for distance queries, in the shell's units
/// (Green strain for stretching, 1/m for bending).
#[derive(Clone)]
pub struct StrainBoundary {
    mesh: TriMesh,
    diagonal: f64,
}

/// Signed distance of a strain point to a boundary.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SignedDistance {
    /// Distance in the strain space's units, positive outside, negative inside.
    pub distance: f64,
    /// `∇d`: the unit vector from the closest boundary point to the query point
    /// (outward when outside); zero when the point is inside or on the surface.
    pub gradient: Vector3<f64>,
}

impl std::fmt::Debug for StrainBoundary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("StrainBoundary")
            .field("triangles", &self.mesh.indices().len())
            .field("diagonal", &self.diagonal)
            .finish()
    }
}

impl StrainBoundary {
    /// An in-plane (stretch) boundary from a mesh in Green strain `(Exx, Eyy, Exy)`.
    pub fn stretch_from_mesh(mesh: &TriangleMesh) -> Result<Self, ShellError> {
        Self::from_mesh(mesh, 1.0, "stretch")
    }

    /// A bending boundary from a mesh in curvature `(κxx, κyy, κxy)` given in
    /// 1/mm (the native-scale units), converted to 1/m.
    pub fn bending_from_mesh_per_mm(mesh: &TriangleMesh) -> Result<Self, ShellError> {
        Self::from_mesh(mesh, PER_METRE_PER_PER_MM, "bend")
    }

    /// A boundary from `mesh` with coordinates multiplied by `scale`. The mesh
    /// must be closed, outward-oriented and contain the origin; `name` labels errors.
    pub fn from_mesh(mesh: &TriangleMesh, scale: f64, name: &str) -> Result<Self, ShellError> {
        let invalid = |message: String| ShellError::Boundary(format!("{name} boundary: {message}"));
        if mesh.triangles.is_empty() {
            return Err(invalid("the mesh has no triangles".into()));
        }
        if mesh.triangles.iter().flatten().any(|&i| i >= mesh.vertices.len()) {
            return Err(invalid("a triangle refers to a missing vertex".into()));
        }
        let mut directed: HashMap<(usize, usize), usize> = HashMap::new();
        for t in &mesh.triangles {
            for i in 0..3 {
                *directed.entry((t[i], t[(i + 1) % 3])).or_insert(0) += 1;
            }
        }
        for (&(a, b), &count) in &directed {
            if count != 1 || directed.get(&(b, a)) != Some(&1) {
                return Err(invalid(format!(
                    "edge {a}–{b} is not shared by exactly two consistently oriented triangles (the mesh must be closed)"
                )));
            }
        }
        let points: Vec<Vector3<f64>> = mesh.vertices.iter().map(|v| v * scale).collect();
        let volume: f64 = mesh
            .triangles
            .iter()
            .map(|t| points[t[0]].dot(&points[t[1]].cross(&points[t[2]])) / 6.0)
            .sum();
        if volume <= 0.0 {
            return Err(invalid("the mesh is oriented inward or encloses no volume".into()));
        }
        let (mut lo, mut hi) = (Vector3::repeat(f64::INFINITY), Vector3::repeat(f64::NEG_INFINITY));
        for p in &points {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        let vertices = points.iter().map(|p| ParryVector::new(p.x, p.y, p.z)).collect();
        let indices = mesh.triangles.iter().map(|t| t.map(|i| i as u32)).collect();
        let trimesh = TriMesh::with_flags(vertices, indices, TriMeshFlags::ORIENTED)
            .map_err(|e| invalid(format!("cannot build the distance structure: {e:?}")))?;
        let boundary = Self { mesh: trimesh, diagonal: (hi - lo).norm() };
        if boundary.signed_distance(&Vector3::zeros()).distance >= 0.0 {
            return Err(invalid("the rest state (origin) is not inside the boundary".into()));
        }
        Ok(boundary)
    }

    /// The length of the boundary's bounding-box diagonal (strain-space units).
    pub fn diagonal(&self) -> f64 {
        self.diagonal
    }

    /// Signed distance of `point` to the boundary surface.
    pub fn signed_distance(&self, point: &Vector3<f64>) -> SignedDistance {
        let query = ParryVector::new(point.x, point.y, point.z);
        let projection = self.mesh.project_local_point(query, false);
        let offset = Vector3::new(query.x - projection.point.x, query.y - projection.point.y, query.z - projection.point.z);
        let length = offset.norm();
        if projection.is_inside || length == 0.0 {
            SignedDistance { distance: -length, gradient: Vector3::zeros() }
        } else {
            SignedDistance { distance: length, gradient: offset / length }
        }
    }
}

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
        [0, 2, 1], [1, 2, 3], // z = lo
        [4, 5, 6], [5, 7, 6], // z = hi
        [0, 1, 4], [1, 5, 4], // y = lo
        [2, 6, 3], [3, 6, 7], // y = hi
        [0, 4, 2], [2, 4, 6], // x = lo
        [1, 3, 5], [3, 7, 5], // x = hi
    ];
    TriangleMesh { vertices, triangles }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit_box() -> StrainBoundary {
        StrainBoundary::stretch_from_mesh(&box_mesh(Vector3::new(-1.0, -2.0, -0.5), Vector3::new(1.0, 2.0, 0.5))).unwrap()
    }

    #[test]
    fn box_distances_inside_outside_and_far_away() {
        let b = unit_box();
        assert!((b.diagonal() - 21.0_f64.sqrt()).abs() < 1e-12);
        let inside = b.signed_distance(&Vector3::new(0.5, 0.0, 0.0));
        assert!((inside.distance + 0.5).abs() < 1e-12);
        let face = b.signed_distance(&Vector3::new(1.25, 0.3, 0.1));
        assert!((face.distance - 0.25).abs() < 1e-12);
        assert!((face.gradient - Vector3::x()).norm() < 1e-12);
        let corner = b.signed_distance(&Vector3::new(4.0, 6.0, 0.5 + 12.0));
        assert!((corner.distance - 13.0).abs() < 1e-9);
        let far = b.signed_distance(&Vector3::new(-1e6, 0.0, 0.0));
        assert!((far.distance - (1e6 - 1.0)).abs() < 1e-3);
        let deep = b.signed_distance(&Vector3::new(0.0, 0.0, 0.0));
        assert!((deep.distance + 0.5).abs() < 1e-12);
    }

    #[test]
    fn distance_gradient_matches_finite_differences_at_an_edge() {
        let b = unit_box();
        let p = Vector3::new(1.3, 2.4, 0.1);
        let d = b.signed_distance(&p);
        for k in 0..3 {
            let mut e = Vector3::zeros();
            e[k] = 1e-6;
            let fd = (b.signed_distance(&(p + e)).distance - b.signed_distance(&(p - e)).distance) / 2e-6;
            assert!((fd - d.gradient[k]).abs() < 1e-6);
        }
    }

    #[test]
    fn bad_boundaries_are_named_errors() {
        let mut open = box_mesh(Vector3::repeat(-1.0), Vector3::repeat(1.0));
        open.triangles.pop();
        assert!(matches!(StrainBoundary::stretch_from_mesh(&open), Err(ShellError::Boundary(m)) if m.contains("closed")));
        let mut inward = box_mesh(Vector3::repeat(-1.0), Vector3::repeat(1.0));
        inward.triangles.iter_mut().for_each(|t| t.swap(1, 2));
        assert!(matches!(StrainBoundary::stretch_from_mesh(&inward), Err(ShellError::Boundary(m)) if m.contains("inward")));
        let shifted = box_mesh(Vector3::repeat(1.0), Vector3::repeat(2.0));
        assert!(matches!(StrainBoundary::bending_from_mesh_per_mm(&shifted), Err(ShellError::Boundary(m)) if m.contains("origin")));
    }

    #[test]
    fn bending_boundary_is_converted_to_per_metre() {
        let b = StrainBoundary::bending_from_mesh_per_mm(&box_mesh(Vector3::repeat(-0.1), Vector3::repeat(0.1))).unwrap();
        assert!((b.diagonal() - 200.0 * 3.0_f64.sqrt()).abs() < 1e-9);
        assert!((b.signed_distance(&Vector3::new(150.0, 0.0, 0.0)).distance - 50.0).abs() < 1e-9);
    }
}
