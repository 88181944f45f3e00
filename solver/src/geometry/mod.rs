//! Element geometry: the rest shape of one quasi-rigid element.

use nalgebra::Vector3;

/// The rest shape of one element, in its own frame (millimetres): the frame the
/// material specification places with an instance's `position` and `rotation`.
///
/// A shape is a set of contact primitives, each with a thickness radius:
/// - round tubes are centreline polylines whose vertices and edges carry the tube
///   radius (codimensional IPC: exact for circular cross-sections);
/// - plates, elliptical tubes and uploaded meshes are closed, outward-oriented
///   triangle meshes whose vertices and edges carry radius 0.
///
/// Contact between two shapes is point–triangle (vertex of one, face of the other)
/// and edge–edge, with minimum distance `radius_a + radius_b`.
#[derive(Clone, Debug)]
pub struct ElementShape {
    /// Vertex positions in the element frame (mm).
    pub vertices: Vec<Vector3<f64>>,
    /// Thickness radius of each vertex (mm); 0 for triangle-mesh vertices.
    pub vertex_radius: Vec<f64>,
    /// Edges as vertex index pairs (polyline segments and triangle-mesh edges, each once).
    pub edges: Vec<[usize; 2]>,
    /// Thickness radius of each edge (mm); 0 for triangle-mesh edges.
    pub edge_radius: Vec<f64>,
    /// Outward-oriented triangles (counter-clockwise seen from outside).
    pub faces: Vec<[usize; 3]>,
    /// Solid volume (mm³).
    pub volume: f64,
    /// Centre of mass in the element frame (mm), for uniform density.
    pub center_of_mass: Vector3<f64>,
}
