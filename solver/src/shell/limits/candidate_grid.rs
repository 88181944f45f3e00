//! Per-cell lists of the boundary triangles that can hold the closest point of
//! any point in the cell, so an exact closest-point query projects onto one or
//! two triangles instead of descending the BVH.
//!
//! Why the list is complete: let c be a cell's centre, r its half diagonal and
//! D(c) the distance from c to the surface. For p in the cell, D(p) ≤ D(c) + r,
//! and the triangle T* closest to p has dist(c, T*) ≤ D(p) + r ≤ D(c) + 2r
//! (triangle inequality, twice). So every triangle within `D(c) + 2r` of c is
//! kept. A scan skips a triangle whose lower bound on `dist(p, T)` exceeds the
//! best distance found: `dist(c, T) − |p − c|` (triangle inequality; the list is
//! sorted by `dist(c, T)`, so the scan stops at the first one) and the distance
//! to the triangle's plane `|n·p − n·a|`.
//!
//! Lists are built the first time a cell is queried (one BVH query and one BVH
//! range search), so only the cells the strain points visit cost anything.
//! Clones of a grid share its cells (they are a cache of a pure function of
//! the mesh), so cloning a boundary into a model copies a pointer.

use parry3d_f64::math::Vector as ParryVector;
use parry3d_f64::query::{PointQuery, PointQueryWithLocation};
use parry3d_f64::shape::TriMesh;
use std::sync::{Arc, OnceLock};

/// Cells per axis (48³ ≈ 110 k cells, 16 bytes each until built).
pub const CELLS_PER_AXIS: usize = 48;

/// Relative slack of the reach and of the lower bounds, far above round-off of
/// the distances (≈ 10⁻¹⁶ of the box) and far below any cell size.
const SLACK: f64 = 1e-9;

/// A triangle that can be closest somewhere in a cell.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Candidate {
    /// Index of the triangle in the boundary mesh.
    pub triangle: u32,
    /// Distance from the cell's centre to the triangle (strain-space units).
    pub centre_distance: f64,
    /// Unit normal of the triangle's plane (zero for a degenerate triangle).
    pub normal: ParryVector,
    /// `n·a` for a corner a: the plane is `n·x = offset`.
    pub offset: f64,
}

impl Candidate {
    /// A lower bound on the distance from `point` to the triangle: the
    /// distance to its plane (zero for a degenerate triangle).
    pub fn plane_distance(&self, point: ParryVector) -> f64 {
        (self.normal.dot(point) - self.offset).abs()
    }
}

/// One cell: its centre, the centre's signed distance, and its candidates.
#[derive(Clone, Debug)]
pub struct Cell {
    /// The cell's centre.
    pub centre: ParryVector,
    /// Signed distance of the centre to the surface (negative inside).
    pub centre_signed_distance: f64,
    /// Candidates by increasing `centre_distance`.
    pub candidates: Box<[Candidate]>,
}

/// A regular grid over a box around a boundary mesh (strain-space units).
#[derive(Clone, Debug)]
pub struct CandidateGrid {
    lo: ParryVector,
    cell: ParryVector,
    half_diagonal: f64,
    slack: f64,
    cells: Arc<[OnceLock<Box<Cell>>]>,
}

impl CandidateGrid {
    /// A grid of [`CELLS_PER_AXIS`]³ cells spanning `[lo, hi]` (nothing built yet).
    pub fn new(lo: ParryVector, hi: ParryVector) -> Self {
        let cell = (hi - lo) / CELLS_PER_AXIS as f64;
        Self {
            lo,
            cell,
            half_diagonal: 0.5 * cell.length(),
            slack: SLACK * (hi - lo).length(),
            cells: (0..CELLS_PER_AXIS.pow(3)).map(|_| OnceLock::new()).collect(),
        }
    }

    /// The box `[lo, hi]` the grid spans.
    pub fn bounds(&self) -> (ParryVector, ParryVector) {
        (self.lo, self.lo + self.cell * CELLS_PER_AXIS as f64)
    }

    /// The slack (strain-space units) to subtract from a lower bound before
    /// comparing it with a distance.
    pub fn slack(&self) -> f64 {
        self.slack
    }

    /// The cell holding `point`, built from `mesh` on first use; `None` outside
    /// the grid's box. `mesh` must be the oriented mesh the grid was made for.
    pub fn cell(&self, mesh: &TriMesh, point: ParryVector) -> Option<&Cell> {
        let mut index = [0; 3];
        for (axis, slot) in index.iter_mut().enumerate() {
            let t = (point[axis] - self.lo[axis]) / self.cell[axis];
            if !(t >= 0.0 && t < CELLS_PER_AXIS as f64) {
                return None;
            }
            *slot = (t as usize).min(CELLS_PER_AXIS - 1);
        }
        let [i, j, k] = index;
        Some(self.cells[(i * CELLS_PER_AXIS + j) * CELLS_PER_AXIS + k].get_or_init(|| {
            let centre = self.lo + self.cell * ParryVector::new(i as f64 + 0.5, j as f64 + 0.5, k as f64 + 0.5);
            Box::new(self.build(mesh, centre))
        }))
    }

    /// The cell at `centre`: every triangle within `D(c) + 2r` of it, nearest first.
    fn build(&self, mesh: &TriMesh, centre: ParryVector) -> Cell {
        let (nearest, _) = mesh.project_local_point_and_get_location(centre, false);
        let distance = (nearest.point - centre).length();
        let limit = distance + 2.0 * self.half_diagonal + self.slack;
        let mut candidates: Vec<Candidate> = mesh
            .bvh()
            .leaves(|node| node.aabb().distance_to_local_point(centre, true) <= limit)
            .filter_map(|triangle| {
                let shape = mesh.triangle(triangle);
                let centre_distance = (shape.project_local_point(centre, false).point - centre).length();
                let normal = shape.normal().unwrap_or(ParryVector::ZERO);
                (centre_distance <= limit).then_some(Candidate {
                    triangle,
                    centre_distance,
                    normal,
                    offset: normal.dot(shape.a),
                })
            })
            .collect();
        candidates.sort_by(|a, b| a.centre_distance.total_cmp(&b.centre_distance).then(a.triangle.cmp(&b.triangle)));
        Cell {
            centre,
            centre_signed_distance: if nearest.is_inside { -distance } else { distance },
            candidates: candidates.into_boxed_slice(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use parry3d_f64::shape::TriMeshFlags;

    /// The unit cube `[0, 1]³` as an outward mesh.
    fn cube() -> TriMesh {
        let vertices =
            (0..8).map(|i| ParryVector::new((i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64)).collect();
        let indices = vec![
            [0, 2, 1],
            [1, 2, 3],
            [4, 5, 6],
            [5, 7, 6],
            [0, 1, 4],
            [1, 5, 4],
            [2, 6, 3],
            [3, 6, 7],
            [0, 4, 2],
            [2, 4, 6],
            [1, 3, 5],
            [3, 7, 5],
        ];
        TriMesh::with_flags(vertices, indices, TriMeshFlags::ORIENTED).unwrap()
    }

    #[test]
    fn every_cell_list_holds_the_closest_triangle_and_its_bounds_hold() {
        let mesh = cube();
        let grid = CandidateGrid::new(ParryVector::splat(-0.5), ParryVector::splat(1.5));
        for n in 0..3000 {
            let s = n as f64;
            let p = ParryVector::new(
                (s * 0.618_034).fract() * 2.0 - 0.5,
                (s * 0.414_214).fract() * 2.0 - 0.5,
                (s * 0.732_051).fract() * 2.0 - 0.5,
            );
            let (exact, _) = mesh.project_local_point_and_get_location(p, false);
            let exact_distance = (exact.point - p).length();
            let cell = grid.cell(&mesh, p).unwrap();
            assert!(cell.candidates.windows(2).all(|w| w[0].centre_distance <= w[1].centre_distance));
            let (centre, _) = mesh.project_local_point_and_get_location(cell.centre, false);
            let centre_distance = (centre.point - cell.centre).length();
            assert_eq!(cell.centre_signed_distance, if centre.is_inside { -centre_distance } else { centre_distance });
            let mut best = f64::INFINITY;
            for c in &cell.candidates {
                let d = (mesh.triangle(c.triangle).project_local_point(p, false).point - p).length();
                best = best.min(d);
                // Both lower bounds hold.
                assert!(d >= c.centre_distance - (p - cell.centre).length() - 1e-15);
                assert!(d >= c.plane_distance(p) - 1e-15);
            }
            assert!((best - exact_distance).abs() < 1e-14, "at {p:?}: {best} vs {exact_distance}");
        }
    }

    #[test]
    fn clones_share_built_cells() {
        let mesh = cube();
        let grid = CandidateGrid::new(ParryVector::splat(-0.5), ParryVector::splat(1.5));
        let copy = grid.clone();
        let p = ParryVector::new(1.01, 0.3, 0.7);
        let built = grid.cell(&mesh, p).unwrap();
        assert!(std::ptr::eq(built, copy.cell(&mesh, p).unwrap()));
        assert!(!std::ptr::eq(built, copy.cell(&mesh, ParryVector::new(0.2, 0.3, 0.7)).unwrap()));
    }

    #[test]
    fn points_outside_the_box_have_no_cell() {
        let mesh = cube();
        let grid = CandidateGrid::new(ParryVector::ZERO, ParryVector::ONE);
        assert!(grid.cell(&mesh, ParryVector::new(1.0, 0.5, 0.5)).is_none());
        assert!(grid.cell(&mesh, ParryVector::new(-1e-9, 0.5, 0.5)).is_none());
        assert!(grid.cell(&mesh, ParryVector::new(0.5, 0.5, f64::NAN)).is_none());
        let corner = grid.cell(&mesh, ParryVector::ZERO).unwrap();
        // The corner cell's centre (h/2, h/2, h/2) is h/2 inside the three faces
        // through the origin; of each face's two triangles only the one holding
        // the origin comes within D(c) + 2r = (1/2 + √3) h, the other lies ≈ 0.7 away.
        let h = 1.0 / CELLS_PER_AXIS as f64;
        assert_eq!(corner.centre, ParryVector::splat(0.5 * h));
        assert!((corner.centre_signed_distance + 0.5 * h).abs() < 1e-15);
        assert_eq!(corner.candidates.len(), 3, "{:?}", corner.candidates);
        assert!(corner.candidates.iter().all(|c| (c.centre_distance - 0.5 * h).abs() < 1e-15));
        let mut triangles: Vec<u32> = corner.candidates.iter().map(|c| c.triangle).collect();
        triangles.sort_unstable();
        assert_eq!(triangles, [0, 4, 8]);
        // Outward normals of the faces x = 0, y = 0, z = 0 through the origin: offset 0.
        assert!(corner.candidates.iter().all(|c| c.offset == 0.0 && c.normal.min_element() == -1.0));
    }
}
