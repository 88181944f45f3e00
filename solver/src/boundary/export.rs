//! Boundary meshes as OBJ, PLY and JSON text.

use super::{BoundaryError, BoundaryMesh};
use crate::mesh_io::{write_obj, write_ply, TriangleMesh};
use serde_json::{json, Value};

impl BoundaryMesh {
    fn triangle_mesh(&self) -> TriangleMesh {
        TriangleMesh { vertices: self.vertices.clone(), triangles: self.triangles.clone() }
    }

    fn description(&self) -> String {
        format!(
            "dim {} boundary: axes {} {} {} in {}",
            self.space.name(),
            self.axes[0],
            self.axes[1],
            self.axes[2],
            self.units
        )
    }

    /// Wavefront OBJ text, with a leading comment naming the space, axes and units.
    pub fn to_obj(&self) -> String {
        format!("# {}\n{}", self.description(), write_obj(&self.triangle_mesh(), &[]))
    }

    /// ASCII PLY text, with a header comment naming the space, axes and units.
    pub fn to_ply(&self) -> String {
        let body = write_ply(&self.triangle_mesh());
        // A PLY comment line belongs right after the format line.
        match body.split_once("format ascii 1.0\n") {
            Some((head, rest)) => format!("{head}format ascii 1.0\ncomment {}\n{rest}", self.description()),
            None => body,
        }
    }

    /// JSON object with `space` ("stretch" or "bend"), `axes`, `units`, `vertices`
    /// (`[x, y, z]` arrays), `triangles` (zero-based index triples), `points` (the
    /// sampled points), `merged_points` and `inside_points`.
    pub fn to_json(&self) -> Value {
        json!({
            "space": self.space,
            "axes": self.axes,
            "units": self.units,
            "vertices": self.vertices,
            "triangles": self.triangles,
            "points": self.points,
            "merged_points": self.merged_points,
            "inside_points": self.inside_points,
        })
    }

    /// Reads the JSON of [`BoundaryMesh::to_json`] and checks the mesh.
    pub fn from_json(value: &Value) -> Result<Self, BoundaryError> {
        let mesh: BoundaryMesh =
            serde_json::from_value(value.clone()).map_err(|e| BoundaryError::Json(e.to_string()))?;
        mesh.check()?;
        Ok(mesh)
    }
}
