//! A strain-space boundary: a closed, outward-oriented triangle mesh around the
//! rest state (the origin), queried for the signed distance of a strain point.
//!
//! Signed distance through parry's BVH with pseudo-normals (`TriMeshFlags::ORIENTED`):
//! the closest point on the surface is found by a BVH descent and the sign from
//! the angle-weighted pseudo-normal of the closest feature (Bærentzen & Aanæs
//! 2005), which is robust for points far outside and deep inside.

use super::distance_grid::DistanceGrid;
use super::units::PER_METRE_PER_PER_MM;
use super::ShellError;
use crate::mesh_io::TriangleMesh;
use nalgebra::{Matrix3, Vector3};
use parry3d_f64::math::Vector as ParryVector;
use parry3d_f64::query::PointQueryWithLocation;
use parry3d_f64::shape::{TriMesh, TriMeshFlags, TrianglePointLocation};
use std::collections::HashMap;

/// A strain-space boundary ready for distance queries, in the shell's units
/// (Green strain for stretching, 1/m for bending).
#[derive(Clone)]
pub struct StrainBoundary {
    mesh: TriMesh,
    diagonal: f64,
    inner_radius: f64,
    /// Certifies points inside without a search (built after the mesh checks).
    grid: Option<DistanceGrid>,
}

/// Signed distance of a strain point to a boundary.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SignedDistance {
    /// Distance in the strain space's units, positive outside, negative inside.
    pub distance: f64,
    /// `∇d`: the outward unit vector between the closest boundary point and the
    /// query point; zero on the surface and inside the inner ball of
    /// [`StrainBoundary::signed_distance_bound`].
    pub gradient: Vector3<f64>,
    /// `∇²d` outside (PSD): zero when the closest feature is a face,
    /// `(I − ttᵀ − nnᵀ)/d` for an edge of direction t, `(I − nnᵀ)/d` for a vertex
    /// (n = ∇d); not computed (zero) inside.
    pub hessian: Matrix3<f64>,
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
        let volume: f64 =
            mesh.triangles.iter().map(|t| points[t[0]].dot(&points[t[1]].cross(&points[t[2]])) / 6.0).sum();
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
        let mut boundary = Self { mesh: trimesh, diagonal: (hi - lo).norm(), inner_radius: 0.0, grid: None };
        let rest = boundary.signed_distance(&Vector3::zeros()).distance;
        if rest >= 0.0 {
            return Err(invalid("the rest state (origin) is not inside the boundary".into()));
        }
        boundary.inner_radius = -rest;
        boundary.grid = Some(DistanceGrid::new(lo, hi, |p| boundary.signed_distance(p).distance));
        Ok(boundary)
    }

    /// The length of the boundary's bounding-box diagonal (strain-space units).
    pub fn diagonal(&self) -> f64 {
        self.diagonal
    }

    /// Radius of the largest ball around the origin inside the boundary.
    pub fn inner_radius(&self) -> f64 {
        self.inner_radius
    }

    /// [`Self::signed_distance`] where it is positive; for points inside the
    /// inner ball it returns the upper bound `|p| − r_in` (< 0, zero gradient)
    /// without a search, and likewise for points certified inside by the
    /// distance grid ([`DistanceGrid::inside_bound`]). Enough for the penalty,
    /// which only needs `max(d, 0)`.
    pub fn signed_distance_bound(&self, point: &Vector3<f64>) -> SignedDistance {
        let radius = point.norm();
        if radius < self.inner_radius {
            SignedDistance {
                distance: radius - self.inner_radius,
                gradient: Vector3::zeros(),
                hessian: Matrix3::zeros(),
            }
        } else if let Some(bound) = self.grid.as_ref().and_then(|g| g.inside_bound(point)) {
            SignedDistance { distance: bound, gradient: Vector3::zeros(), hessian: Matrix3::zeros() }
        } else {
            self.signed_distance(point)
        }
    }

    /// Signed distance of `point` to the boundary surface.
    pub fn signed_distance(&self, point: &Vector3<f64>) -> SignedDistance {
        let query = ParryVector::new(point.x, point.y, point.z);
        let (projection, (triangle, location)) = self.mesh.project_local_point_and_get_location(query, false);
        let offset = point - to_nalgebra(projection.point);
        let length = offset.norm();
        if length == 0.0 {
            return SignedDistance { distance: 0.0, gradient: Vector3::zeros(), hessian: Matrix3::zeros() };
        }
        if projection.is_inside {
            return SignedDistance { distance: -length, gradient: -offset / length, hessian: Matrix3::zeros() };
        }
        let normal = offset / length;
        let across = Matrix3::identity() - normal * normal.transpose();
        let corners = self.mesh.triangle(triangle);
        let hessian = match location {
            TrianglePointLocation::OnVertex(_) => across / length,
            TrianglePointLocation::OnEdge(edge, _) => {
                // parry's edge order: 0 = AB, 1 = BC, 2 = AC.
                let (from, to) = match edge {
                    0 => (corners.a, corners.b),
                    1 => (corners.b, corners.c),
                    _ => (corners.a, corners.c),
                };
                let t = (to_nalgebra(to) - to_nalgebra(from)).normalize();
                (across - t * t.transpose()) / length
            }
            TrianglePointLocation::OnFace(..) | TrianglePointLocation::OnSolid => Matrix3::zeros(),
        };
        SignedDistance { distance: length, gradient: normal, hessian }
    }
}

fn to_nalgebra(v: ParryVector) -> Vector3<f64> {
    Vector3::new(v.x, v.y, v.z)
}

#[cfg(test)]
mod tests {
    use super::super::boundary_shapes::box_mesh;
    use super::*;

    fn unit_box() -> StrainBoundary {
        StrainBoundary::stretch_from_mesh(&box_mesh(Vector3::new(-1.0, -2.0, -0.5), Vector3::new(1.0, 2.0, 0.5)))
            .unwrap()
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
    fn bound_agrees_outside_and_bounds_inside() {
        let b = unit_box();
        assert!((b.inner_radius() - 0.5).abs() < 1e-12);
        let inner = Vector3::new(0.1, 0.2, 0.1);
        let bound = b.signed_distance_bound(&inner).distance;
        assert!(bound < 0.0 && bound >= b.signed_distance(&inner).distance);
        let outside = Vector3::new(1.5, 0.0, 0.0);
        assert_eq!(b.signed_distance_bound(&outside), b.signed_distance(&outside));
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
    fn distance_hessian_matches_finite_differences_at_face_edge_and_vertex() {
        let b = unit_box();
        for p in [Vector3::new(1.3, 0.4, 0.1), Vector3::new(1.3, 2.4, 0.1), Vector3::new(1.3, 2.4, 0.9)] {
            let d = b.signed_distance(&p);
            for k in 0..3 {
                let mut e = Vector3::zeros();
                e[k] = 1e-6;
                let column = (b.signed_distance(&(p + e)).gradient - b.signed_distance(&(p - e)).gradient) / 2e-6;
                for r in 0..3 {
                    assert!((column[r] - d.hessian[(r, k)]).abs() < 1e-6, "at {p:?}: ({r},{k})");
                }
            }
        }
    }

    #[test]
    fn bad_boundaries_are_named_errors() {
        let mut open = box_mesh(Vector3::repeat(-1.0), Vector3::repeat(1.0));
        open.triangles.pop();
        assert!(
            matches!(StrainBoundary::stretch_from_mesh(&open), Err(ShellError::Boundary(m)) if m.contains("closed"))
        );
        let mut inward = box_mesh(Vector3::repeat(-1.0), Vector3::repeat(1.0));
        inward.triangles.iter_mut().for_each(|t| t.swap(1, 2));
        assert!(
            matches!(StrainBoundary::stretch_from_mesh(&inward), Err(ShellError::Boundary(m)) if m.contains("inward"))
        );
        let shifted = box_mesh(Vector3::repeat(1.0), Vector3::repeat(2.0));
        assert!(
            matches!(StrainBoundary::bending_from_mesh_per_mm(&shifted), Err(ShellError::Boundary(m)) if m.contains("origin"))
        );
    }

    #[test]
    fn bending_boundary_is_converted_to_per_metre() {
        let b =
            StrainBoundary::bending_from_mesh_per_mm(&box_mesh(Vector3::repeat(-0.1), Vector3::repeat(0.1))).unwrap();
        assert!((b.diagonal() - 200.0 * 3.0_f64.sqrt()).abs() < 1e-9);
        assert!((b.signed_distance(&Vector3::new(150.0, 0.0, 0.0)).distance - 50.0).abs() < 1e-9);
    }
}
