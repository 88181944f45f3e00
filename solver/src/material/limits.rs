//! Documented limits on material specifications: beyond them a spec is rejected
//! by validation, which keeps every probe job small enough to run in seconds and
//! validation's own memory and time bounded.

/// Most element instances in one periodic cell.
pub const MAX_INSTANCES_PER_CELL: usize = 64;
/// Most element shapes in one spec (each is built, used or not).
pub const MAX_ELEMENTS: usize = 64;
/// Most triangles in one element (uploaded meshes, elliptical tubes, composites).
pub const MAX_TRIANGLES: usize = 100_000;
/// Most segments along a curve, or around a cross-section.
pub const MAX_SEGMENTS: usize = 4096;
/// Most vertices in one element (polyline samples and mesh vertices, over all its parts).
pub const MAX_VERTICES_PER_ELEMENT: usize = 100_000;
/// Most vertices in one cell: every instance counts its element's vertices.
pub const MAX_VERTICES_PER_CELL: usize = 200_000;
/// Most parts in one element (a composite's parts, nested composites' parts counted).
pub const MAX_PARTS_PER_ELEMENT: usize = 64;
/// Largest size, coordinate or lattice-vector length (mm), and largest distance of
/// any element point from its frame's origin (mm).
pub const MAX_EXTENT: f64 = 1000.0;
/// Smallest radius, thickness or size of an element (mm): below it the contact
/// distances and solver tolerances (1e-4 mm steps) lose their meaning.
pub const MIN_SIZE: f64 = 1e-3;
/// Longest material or element name (characters).
pub const MAX_NAME_CHARS: usize = 200;
/// Longest description (characters).
pub const MAX_DESCRIPTION_CHARS: usize = 10_000;
/// Smallest sine of the angle between the two lattice vectors: below it the cell
/// is degenerate (its area is near zero relative to the vectors' lengths).
pub const MIN_LATTICE_SINE: f64 = 1e-3;
/// Most lattice steps (in either index) at which an element's images may still
/// reach the cell: larger means elements far bigger than the cell.
pub const MAX_NEIGHBOUR_RANGE: i32 = 8;
