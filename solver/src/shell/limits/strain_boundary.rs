//! A strain-space boundary: a closed, outward-oriented triangle mesh around the
//! rest state (the origin), queried for the signed distance of a strain point.
//!
//! Signed distance with parry's pseudo-normals (`TriMeshFlags::ORIENTED`): the
//! closest point on the surface is found among the few triangles a
//! [`CandidateGrid`] cell lists (a BVH descent outside the grid's box) and the
//! sign from the angle-weighted pseudo-normal of the closest feature (Bærentzen
//! & Aanæs 2005), which is robust for points far outside and deep inside. Both
//! paths give parry's own `TriMesh` answer.

use crate::mesh_io::TriangleMesh;
use crate::shell::limits::candidate_grid::{CandidateGrid, Cell};
use crate::shell::limits::distance_grid::DistanceGrid;
use crate::shell::limits::smooth_distance::{SmoothDistance, SplineDerivatives};
use crate::shell::limits::units::PER_METRE_PER_PER_MM;
use crate::shell::ShellError;
use nalgebra::{Matrix3, Vector3};
use parry3d_f64::math::Vector as ParryVector;
use parry3d_f64::query::{PointProjection, PointQueryWithLocation};
use parry3d_f64::shape::{TriMesh, TriMeshFlags, TrianglePointLocation};
use std::collections::HashMap;
use std::sync::Arc;

/// A strain-space boundary ready for distance queries, in the shell's units
/// (Green strain for stretching, 1/m for bending).
#[derive(Clone)]
pub struct StrainBoundary {
    mesh: TriMesh,
    diagonal: f64,
    inner_radius: f64,
    /// Certifies points inside without a search (built after the mesh checks).
    grid: Option<DistanceGrid>,
    /// Closest-triangle candidates per cell over the bounding box grown by
    /// [`CANDIDATE_MARGIN`] of its size on every side.
    candidates: CandidateGrid,
    /// The C² spline that stands in for the mesh distance over the candidate
    /// grid's box, and the amount it is shifted by (see [`StrainBoundary::smoothed`]).
    smooth: Option<(Arc<SmoothDistance>, f64)>,
}

/// How far the candidate grid reaches beyond the mesh's bounding box, as a
/// fraction of the box's size per side: strain points of the early
/// (soft-penalty) continuation stages lie up to about this far out.
pub const CANDIDATE_MARGIN: f64 = 0.25;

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
        let vertices = points.iter().map(|&p| to_parry(p)).collect();
        let indices = mesh.triangles.iter().map(|t| t.map(|i| i as u32)).collect();
        let trimesh = TriMesh::with_flags(vertices, indices, TriMeshFlags::ORIENTED)
            .map_err(|e| invalid(format!("cannot build the distance structure: {e:?}")))?;
        let margin = (hi - lo) * CANDIDATE_MARGIN;
        let candidates = CandidateGrid::new(to_parry(lo - margin), to_parry(hi + margin));
        let mut boundary =
            Self { mesh: trimesh, diagonal: (hi - lo).norm(), inner_radius: 0.0, grid: None, candidates, smooth: None };
        let rest = boundary.signed_distance_in(&Vector3::zeros(), ParryVector::ZERO, None).distance;
        if rest >= 0.0 {
            return Err(invalid("the rest state (origin) is not inside the boundary".into()));
        }
        boundary.inner_radius = -rest;
        // Through the BVH: cells for the coarse grid's nodes would never be used.
        boundary.grid =
            Some(DistanceGrid::new(lo, hi, |p| boundary.signed_distance_in(p, to_parry(*p), None).distance));
        Ok(boundary)
    }

    /// This boundary with its signed distance, over the candidate grid's box,
    /// replaced by the C² tricubic spline interpolating the mesh distance on a
    /// grid of `cells` cubic cells along the box's longest side
    /// (`SmoothDistance`), plus the largest departure δ of the spline from
    /// the mesh distance found near the surface (within 5 % of the diagonal).
    /// The shift makes the smooth boundary lie inside the mesh wherever the
    /// departure was measured, so a strain point held by it is held inside the
    /// characterized boundary; the limits are tightened by at most 2δ. The mesh
    /// distance still answers beyond the box. Returns δ (strain-space units).
    pub fn smoothed(mut self, cells: usize) -> (Self, f64) {
        let (lo, hi) = self.candidates.bounds();
        // Through the BVH: most samples lie in cells no query will ever visit.
        let exact = |p: &Vector3<f64>| self.signed_distance_in(p, to_parry(*p), None).distance;
        let spline = SmoothDistance::new(to_nalgebra(lo), to_nalgebra(hi), cells, exact);
        let departure = spline.departure(0.05 * self.diagonal, exact);
        self.smooth = Some((Arc::new(spline), departure));
        (self, departure)
    }

    /// Whether the penalty measures the C² spline of the mesh distance
    /// ([`Self::smoothed`]) rather than the piecewise-flat mesh distance.
    pub fn is_smoothed(&self) -> bool {
        self.smooth.is_some()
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
    /// distance grid (`DistanceGrid::inside_bound`) or by the signed distance
    /// at the centre of their candidate cell (`d(c) + |p − c| < 0`). Enough for
    /// the penalty, which only needs `max(d, 0)`.
    pub fn signed_distance_bound(&self, point: &Vector3<f64>) -> SignedDistance {
        if let Some((spline, shift)) = &self.smooth {
            // Inside, the value alone: the penalty needs no derivatives there.
            if let Some((value, derivatives)) = spline.evaluate_where(point, |v| v + shift > 0.0) {
                let SplineDerivatives { gradient, hessian } =
                    derivatives.unwrap_or(SplineDerivatives { gradient: Vector3::zeros(), hessian: Matrix3::zeros() });
                return SignedDistance { distance: value + shift, gradient, hessian };
            }
        }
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
            let query = to_parry(*point);
            let cell = self.candidates.cell(&self.mesh, query);
            // 1-Lipschitz again: d(p) ≤ d(c) + |p − c| for the cell's centre c.
            match cell.map(|c| c.centre_signed_distance + (query - c.centre).length()) {
                Some(bound) if bound < 0.0 => {
                    SignedDistance { distance: bound, gradient: Vector3::zeros(), hessian: Matrix3::zeros() }
                }
                _ => self.signed_distance_in(point, query, cell),
            }
        }
    }

    /// The closest surface point of `query`, whether `query` is inside, and the
    /// closest triangle and its feature: parry's `TriMesh` answer, from the
    /// candidates of `cell` (the grid cell holding `query`) if given, else by a
    /// BVH descent.
    fn project(&self, query: ParryVector, cell: Option<&Cell>) -> (PointProjection, u32, TrianglePointLocation) {
        let Some(cell) = cell else {
            let (projection, (triangle, location)) = self.mesh.project_local_point_and_get_location(query, false);
            return (projection, triangle, location);
        };
        // The scan of parry's `find_best` over the cell's list, skipping
        // triangles whose lower bound exceeds the best distance so far.
        let from_centre = (query - cell.centre).length();
        let slack = self.candidates.slack();
        let mut best: Option<(f64, PointProjection, u32, TrianglePointLocation)> = None;
        for candidate in &cell.candidates {
            if let Some((distance, ..)) = best {
                if candidate.centre_distance - from_centre - slack > distance {
                    break;
                }
                if candidate.plane_distance(query) - slack > distance {
                    continue;
                }
            }
            let (projection, location) =
                self.mesh.triangle(candidate.triangle).project_local_point_and_get_location(query, false);
            let cost = (projection.point - query).length();
            if best.as_ref().is_none_or(|b| cost < b.0) {
                best = Some((cost, projection, candidate.triangle, location));
            }
        }
        let Some((_, mut projection, triangle, location)) = best else {
            unreachable!("every cell lists the triangle closest to its centre")
        };
        // The sign as parry's oriented `TriMesh` sets it: behind the closest
        // feature's pseudo-normal is inside.
        if let Some(normals) = self.mesh.pseudo_normals_if_oriented() {
            let pseudo_normal = match location {
                TrianglePointLocation::OnFace(..) | TrianglePointLocation::OnSolid => {
                    self.mesh.triangle(triangle).scaled_normal()
                }
                TrianglePointLocation::OnEdge(i, _) => normals.edges_pseudo_normal[triangle as usize][i as usize],
                TrianglePointLocation::OnVertex(i) => {
                    normals.vertices_pseudo_normal[self.mesh.indices()[triangle as usize][i as usize] as usize]
                }
            };
            projection.is_inside = (query - projection.point).dot(pseudo_normal) <= 0.0;
        }
        (projection, triangle, location)
    }

    /// Signed distance of `point` to the boundary surface (the spline's value
    /// where the boundary is [`Self::smoothed`]).
    pub fn signed_distance(&self, point: &Vector3<f64>) -> SignedDistance {
        self.smooth_signed_distance(point).unwrap_or_else(|| self.mesh_signed_distance(point))
    }

    /// The shifted spline's value, gradient and, outside, Hessian (exact; unlike
    /// the mesh distance's it can have a negative eigenvalue where the boundary
    /// is concave or the spline rings near a sharp edge, which Newton's shift
    /// absorbs); `None` if the boundary is not smoothed or `point` is beyond the spline.
    fn smooth_signed_distance(&self, point: &Vector3<f64>) -> Option<SignedDistance> {
        let (spline, shift) = self.smooth.as_ref()?;
        let s = spline.evaluate(point)?;
        let distance = s.value + shift;
        let hessian = if distance > 0.0 { s.hessian } else { Matrix3::zeros() };
        Some(SignedDistance { distance, gradient: s.gradient, hessian })
    }

    /// Signed distance of `point` to the boundary mesh.
    pub fn mesh_signed_distance(&self, point: &Vector3<f64>) -> SignedDistance {
        let query = to_parry(*point);
        self.signed_distance_in(point, query, self.candidates.cell(&self.mesh, query))
    }

    /// Signed distance of `point` (`query` in parry's type), searched in `cell`
    /// if given (the candidate grid's cell holding it), else through the BVH.
    fn signed_distance_in(&self, point: &Vector3<f64>, query: ParryVector, cell: Option<&Cell>) -> SignedDistance {
        let (projection, triangle, location) = self.project(query, cell);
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

fn to_parry(v: Vector3<f64>) -> ParryVector {
    ParryVector::new(v.x, v.y, v.z)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shell::limits::boundary_shapes::{box_mesh, ellipsoid_mesh};

    fn unit_box() -> StrainBoundary {
        StrainBoundary::stretch_from_mesh(&box_mesh(Vector3::new(-1.0, -2.0, -0.5), Vector3::new(1.0, 2.0, 0.5)))
            .unwrap()
    }

    /// Points of the box `centre ± half` from a fixed linear congruential sequence.
    fn scattered(centre: Vector3<f64>, half: Vector3<f64>, count: usize) -> Vec<Vector3<f64>> {
        let mut seed = 12345u64;
        let mut unit = move || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            2.0 * ((seed >> 11) as f64 / (1u64 << 53) as f64) - 1.0
        };
        (0..count).map(|_| centre + Vector3::new(unit(), unit(), unit()).component_mul(&half)).collect()
    }

    #[test]
    fn smoothed_boundary_lies_inside_its_mesh_within_twice_its_departure() {
        let (centre, axes) = (Vector3::new(-0.07, -0.07, 0.0), Vector3::new(0.18, 0.18, 0.1));
        let mesh = StrainBoundary::stretch_from_mesh(&ellipsoid_mesh(centre, axes, 4)).unwrap();
        let (smooth, departure) = mesh.clone().smoothed(32);
        assert!(departure > 0.0 && departure < 2e-3 * mesh.diagonal(), "departure {departure}");
        let mut near = 0;
        for p in scattered(centre, axes * 1.2, 20_000) {
            let exact = mesh.mesh_signed_distance(&p).distance;
            if exact.abs() > 0.05 * mesh.diagonal() {
                continue;
            }
            near += 1;
            let shifted = smooth.signed_distance(&p).distance;
            // Inside the smooth boundary is inside the mesh (the shift covers the
            // departure found on the lattice), and the limits move in by at most 2δ.
            assert!(shifted >= exact - 1e-2 * departure, "at {p:?}: {shifted} vs mesh {exact}");
            assert!(shifted <= exact + 2.0 * departure, "at {p:?}: {shifted} vs mesh {exact}");
            // The bound is the distance itself (inside without derivatives).
            let bound = smooth.signed_distance_bound(&p);
            assert_eq!(bound.distance, shifted);
            if shifted > 0.0 {
                assert_eq!(bound, smooth.signed_distance(&p));
            }
        }
        assert!(near > 2_000, "{near} points near the surface");
        // Beyond the spline's box the mesh answers.
        let far = Vector3::new(2.0, 0.0, 0.0);
        assert_eq!(smooth.signed_distance(&far), mesh.mesh_signed_distance(&far));
    }

    #[test]
    fn smoothed_distance_derivatives_match_finite_differences_outside() {
        let smooth = bumpy().smoothed(32).0;
        let mut checked = 0;
        for p in scattered(Vector3::zeros(), Vector3::new(0.3, 0.25, 0.15), 400) {
            let d = smooth.signed_distance(&p);
            if d.distance <= 0.0 || d.distance > 0.05 {
                continue;
            }
            checked += 1;
            let h = 1e-6;
            let mut numeric = Matrix3::zeros();
            for k in 0..3 {
                let e = Vector3::ith(k, h);
                let (plus, minus) = (smooth.signed_distance(&(p + e)), smooth.signed_distance(&(p - e)));
                assert!(((plus.distance - minus.distance) / (2.0 * h) - d.gradient[k]).abs() < 1e-6, "{p:?}");
                numeric.set_column(k, &((plus.gradient - minus.gradient) / (2.0 * h)));
            }
            assert!((d.hessian - numeric).norm() < 1e-5 * numeric.norm().max(1.0), "{p:?}: {} vs {numeric}", d.hessian);
        }
        assert!(checked > 20, "{checked} points checked");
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

    /// parry's own signed distance through the BVH of the whole mesh.
    fn bvh_signed_distance(b: &StrainBoundary, p: &Vector3<f64>) -> f64 {
        let (projection, _) = b.mesh.project_local_point_and_get_location(to_parry(*p), false);
        let length = (p - to_nalgebra(projection.point)).norm();
        if projection.is_inside {
            -length
        } else {
            length
        }
    }

    /// A star-shaped, non-convex boundary: an ellipsoid with radial bumps.
    fn bumpy() -> StrainBoundary {
        let mut mesh = ellipsoid_mesh(Vector3::zeros(), Vector3::new(0.2, 0.15, 0.1), 3);
        for v in &mut mesh.vertices {
            let (theta, phi) = (v.y.atan2(v.x), (v.z / v.norm()).acos());
            *v *= 1.0 + 0.3 * (3.0 * theta).sin() * (2.0 * phi).cos();
        }
        StrainBoundary::stretch_from_mesh(&mesh).unwrap()
    }

    #[test]
    fn candidate_grid_gives_the_bvh_signed_distance() {
        let ellipsoid = StrainBoundary::stretch_from_mesh(&ellipsoid_mesh(
            Vector3::new(-0.07, -0.07, 0.0),
            Vector3::new(0.18, 0.18, 0.1),
            4,
        ))
        .unwrap();
        for b in [unit_box(), ellipsoid, bumpy()] {
            let (lo, hi) = b
                .mesh
                .vertices()
                .iter()
                .fold((Vector3::repeat(f64::INFINITY), Vector3::repeat(f64::NEG_INFINITY)), |(lo, hi), v| {
                    (lo.inf(&to_nalgebra(*v)), hi.sup(&to_nalgebra(*v)))
                });
            let size = hi - lo;
            // A deterministic scatter: [0, 1)³ from three irrational strides.
            let unit = |n: usize| {
                let s = n as f64;
                Vector3::new((s * 0.618_034).fract(), (s * 0.414_214).fract(), (s * 0.732_051).fract())
            };
            let mut points = Vec::new();
            // Over the box grown by 60 % per side: inside, outside, and beyond the grid.
            points.extend((0..4000).map(|n| lo - size * 0.6 + unit(n).component_mul(&(size * 2.2))));
            // Near every vertex and edge midpoint, at 10⁻⁷–10⁻² of the box on either side.
            for (n, t) in b.mesh.indices().iter().enumerate() {
                let corners = t.map(|i| to_nalgebra(b.mesh.vertices()[i as usize]));
                for (k, near) in [corners[0], (corners[0] + corners[1]) / 2.0, (corners[1] + corners[2]) / 2.0]
                    .into_iter()
                    .enumerate()
                {
                    let scale = 10f64.powi(-2 - ((n + k) % 6) as i32) * size.norm();
                    points.push(near + (unit(3 * n + k) - Vector3::repeat(0.5)) * scale);
                }
            }
            let mut outside = 0;
            for p in &points {
                let fast = b.signed_distance(p);
                let exact = bvh_signed_distance(&b, p);
                assert!((fast.distance - exact).abs() <= 1e-12 * size.norm(), "at {p:?}: {} vs {exact}", fast.distance);
                // The penalty's query: exact outside, a negative upper bound inside.
                let bound = b.signed_distance_bound(p);
                if fast.distance > 0.0 {
                    assert_eq!(bound, fast);
                } else {
                    assert!(bound.distance <= 0.0 && bound.distance >= fast.distance, "at {p:?}: {bound:?}");
                }
                outside += usize::from(exact > 0.0);
            }
            // Both signs are exercised (the grown box is ≈ 9 % mesh box by volume).
            assert!(outside > points.len() / 2 && outside < points.len() * 19 / 20, "{outside} of {}", points.len());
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
