//! Element geometry: the rest shape of one quasi-rigid element, its
//! constructors (tori, swept tubes, hexagonal plates, composites, uploaded
//! meshes), and exact proximity queries between posed shapes.
//!
//! Frames and units: every shape lives in its own element frame, in mm; the
//! material specification places that frame with an instance's position and
//! rotation.

pub mod aabb;
pub mod composite;
pub mod curve;
pub mod distance;
pub mod error;
pub mod exact;
pub mod frames;
pub mod hex_plate;
pub mod intersect;
pub mod linking;
mod loops;
pub mod mass;
pub mod mesh_element;
pub mod polyline;
mod proximity_bvh;
mod surface;
pub mod torus;
pub mod tube;

pub use composite::{composite, Part};
pub use curve::ClosedCurve;
pub use error::{ParameterProblem, ShapeError};
pub use hex_plate::hex_plate;
pub use intersect::{clearance, shapes_intersect, PosedShape};
pub use linking::linking_number;
pub use mesh_element::mesh_shape;
pub use torus::{default_torus_segments, torus};
pub use tube::{tube, CrossSection};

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
