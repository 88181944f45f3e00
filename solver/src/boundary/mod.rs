//! Watertight strain-space boundary meshes (paper §3.3).
//!
//! The feasible set of a material in one 3-D strain space is assumed star-shaped
//! around the rest state (the origin). Its sampled boundary points are triangulated
//! by normalizing each axis by its range, taking the convex hull of the points' unit
//! directions and placing every hull corner back at its point. The result is closed,
//! outward-oriented and contains the origin; [`BoundaryMesh::check`] verifies all of
//! it before a mesh is handed out.

mod check;
mod directions;
mod export;
mod hull;
#[cfg(test)]
mod tests;

pub use directions::DIRECTION_TOLERANCE;

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Which strain space a boundary lives in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum StrainSpace {
    /// In-plane Green strain `(Exx, Eyy, Exy)`, dimensionless, material frame.
    Stretch,
    /// Curvature `(κxx, κyy, κxy)` in 1/mm, material frame (see `crate::strain`).
    Bend,
}

impl StrainSpace {
    /// The space's name as in JSON: "stretch" or "bend".
    pub fn name(self) -> &'static str {
        match self {
            StrainSpace::Stretch => "stretch",
            StrainSpace::Bend => "bend",
        }
    }

    /// Axis names in coordinate order.
    pub fn axes(self) -> [String; 3] {
        match self {
            StrainSpace::Stretch => ["Exx", "Eyy", "Exy"],
            StrainSpace::Bend => ["kxx", "kyy", "kxy"],
        }
        .map(String::from)
    }

    /// Units of every coordinate: "1" (dimensionless) or "1/mm".
    pub fn units(self) -> &'static str {
        match self {
            StrainSpace::Stretch => "1",
            StrainSpace::Bend => "1/mm",
        }
    }
}

/// A closed, outward-oriented triangle mesh of a strain-space boundary.
///
/// Coordinates are in the space's units (see [`StrainSpace`]); triangles are
/// zero-based vertex indices, counter-clockwise seen from outside.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BoundaryMesh {
    /// The strain space the mesh lives in.
    pub space: StrainSpace,
    /// Axis names in coordinate order (see [`StrainSpace::axes`]).
    pub axes: [String; 3],
    /// Units of every coordinate: "1" (dimensionless) or "1/mm".
    pub units: String,
    /// Mesh vertices, one per distinct sampled direction.
    pub vertices: Vec<Vector3<f64>>,
    /// Triangles as zero-based vertex indices, counter-clockwise seen from outside.
    pub triangles: Vec<[usize; 3]>,
    /// All sampled points the mesh was built from, as given.
    pub points: Vec<Vector3<f64>>,
    /// Sampled points whose direction (within [`DIRECTION_TOLERANCE`]) repeated
    /// another point's; of each such group only the point farthest out is a vertex.
    #[serde(default)]
    pub merged_points: usize,
    /// Sampled points left out because they lie strictly inside the hull of the
    /// other directions (only rounding can cause it: distinct unit directions are
    /// all corners of their hull).
    #[serde(default)]
    pub inside_points: usize,
}

/// Why a point set gives no boundary mesh, or a mesh is not a valid boundary.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum BoundaryError {
    /// Fewer than 4 points with distinct directions from the origin.
    #[error("a boundary needs at least 4 points with distinct directions from the origin, got {found}")]
    TooFewPoints {
        /// Points with distinct directions that were given.
        found: usize,
    },
    /// A point has a NaN or infinite coordinate.
    #[error("point {index} has a non-finite coordinate")]
    NotFinite {
        /// Zero-based index of the point.
        index: usize,
    },
    /// A point is the origin.
    #[error("point {index} is the origin (the rest state); boundary points must lie away from it")]
    AtOrigin {
        /// Zero-based index of the point.
        index: usize,
    },
    /// Every point has the same coordinate on one axis.
    #[error("axis {axis} has zero range: every point has the same {axis}, so the points enclose no volume")]
    ZeroRange {
        /// Name of the axis.
        axis: String,
    },
    /// All point directions lie on one plane.
    #[error("the point directions all lie on one plane, so the points enclose no volume")]
    Flat,
    /// The origin is not strictly inside the points.
    #[error(
        "the origin (rest state) is not strictly inside the points: they all lie in a closed half-space \
         through it, so the set is not star-shaped around the rest state"
    )]
    OriginOutside,
    /// A mesh fails a validity check; the message says which.
    #[error("invalid boundary mesh: {0}")]
    InvalidMesh(String),
    /// A boundary's JSON could not be read; the message is the parser's.
    #[error("invalid boundary JSON: {0}")]
    Json(String),
}

fn validate_points(points: &[Vector3<f64>]) -> Result<(), BoundaryError> {
    for (index, point) in points.iter().enumerate() {
        if !point.iter().all(|c| c.is_finite()) {
            return Err(BoundaryError::NotFinite { index });
        }
        if point.iter().all(|&c| c == 0.0) {
            return Err(BoundaryError::AtOrigin { index });
        }
    }
    if points.len() < 4 {
        return Err(BoundaryError::TooFewPoints { found: points.len() });
    }
    Ok(())
}

/// The origin must lie at least this far inside every face plane of the hull of the
/// unit directions (normalized units), so rounding cannot flip a face's orientation
/// when its corners move back to their points.
const ORIGIN_MARGIN: f64 = 1e-9;

/// Directions whose hull encloses less than this volume (normalized units; the unit
/// ball has 4.19) lie on one plane up to rounding.
const FLAT_VOLUME: f64 = 1e-9;

fn check_origin_inside(unit: &[Vector3<f64>], hull: &[[usize; 3]]) -> Result<(), BoundaryError> {
    let mut volume = 0.0;
    let mut least_depth = f64::INFINITY;
    for t in hull {
        let [a, b, c] = t.map(|i| unit[i]);
        let normal = (b - a).cross(&(c - a));
        // Depth of the origin below the outward face plane, exact in sign.
        let depth = hull::orientation(&a, &b, &c, &Vector3::zeros()) / normal.norm();
        least_depth = least_depth.min(depth);
        volume += a.dot(&b.cross(&c)) / 6.0;
    }
    if volume < FLAT_VOLUME {
        Err(BoundaryError::Flat)
    } else if least_depth <= ORIGIN_MARGIN {
        Err(BoundaryError::OriginOutside)
    } else {
        Ok(())
    }
}

/// Triangulates sampled boundary points of one strain space (coordinates in the
/// space's units) into a checked [`BoundaryMesh`] (paper §3.3).
pub fn build_boundary(space: StrainSpace, points: &[Vector3<f64>]) -> Result<BoundaryMesh, BoundaryError> {
    validate_points(points)?;
    let axes = space.axes();
    let range = directions::axis_ranges(points, &axes)?;
    let directions = directions::distinct_directions(points, &range);
    if directions.unit.len() < 4 {
        return Err(BoundaryError::TooFewPoints { found: directions.unit.len() });
    }
    let hull = hull::convex_hull(&directions.unit).map_err(|_| BoundaryError::Flat)?;
    check_origin_inside(&directions.unit, &hull)?;
    // Renumber the hull corners compactly, in input order.
    let mut used: Vec<usize> = hull.iter().flatten().copied().collect();
    used.sort_unstable();
    used.dedup();
    let mut vertex_of = vec![usize::MAX; directions.unit.len()];
    for (vertex, &direction) in used.iter().enumerate() {
        vertex_of[direction] = vertex;
    }
    let mesh = BoundaryMesh {
        space,
        axes,
        units: space.units().to_string(),
        vertices: used.iter().map(|&d| points[directions.kept[d]]).collect(),
        triangles: hull.iter().map(|t| t.map(|d| vertex_of[d])).collect(),
        points: points.to_vec(),
        merged_points: directions.merged,
        inside_points: directions.unit.len() - used.len(),
    };
    mesh.check()?;
    Ok(mesh)
}
