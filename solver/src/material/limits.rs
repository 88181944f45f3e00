//! Documented limits on material specifications: beyond them a spec is rejected
//! by validation, which keeps every probe job small enough to run in seconds.

/// Most element instances in one periodic cell.
pub const MAX_INSTANCES_PER_CELL: usize = 64;
/// Most triangles in one element (uploaded meshes, elliptical tubes, composites).
pub const MAX_TRIANGLES: usize = 100_000;
/// Most segments along a curve, or around a cross-section.
pub const MAX_SEGMENTS: usize = 4096;
/// Largest size, coordinate or lattice-vector length (mm), and largest distance of
/// any element point from its frame's origin (mm).
pub const MAX_EXTENT: f64 = 1000.0;
/// Smallest sine of the angle between the two lattice vectors: below it the cell
/// is degenerate (its area is near zero relative to the vectors' lengths).
pub const MIN_LATTICE_SINE: f64 = 1e-3;
/// Most lattice steps (in either index) at which an element's images may still
/// reach the cell: larger means elements far bigger than the cell.
pub const MAX_NEIGHBOUR_RANGE: i32 = 8;
