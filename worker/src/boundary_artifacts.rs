//! The three files the API serves for one strain-space boundary mesh.

use crate::pipeline::Artifact;
use serde_json::json;
use solver::mesh_io::{write_obj, write_ply, TriangleMesh};

/// MIME type of Wavefront OBJ artifacts.
pub const OBJ_CONTENT_TYPE: &str = "model/obj";
/// MIME type of ASCII PLY artifacts.
pub const PLY_CONTENT_TYPE: &str = "application/ply";
/// MIME type of JSON artifacts.
pub const JSON_CONTENT_TYPE: &str = "application/json";

/// `{space}.obj`, `{space}.ply` and `{space}.json` for the boundary mesh of `space`
/// (`stretch` or `bend`). The JSON form is `{"vertices": [[x, y, z], …], "triangles":
/// [[i, j, k], …]}` with zero-based indices, in the strain space's own coordinates.
pub fn boundary_artifacts(space: &str, mesh: &TriangleMesh) -> Vec<Artifact> {
    let vertices: Vec<[f64; 3]> = mesh.vertices.iter().map(|v| [v.x, v.y, v.z]).collect();
    let json = json!({ "vertices": vertices, "triangles": mesh.triangles });
    vec![
        Artifact {
            name: format!("{space}.obj"),
            content_type: OBJ_CONTENT_TYPE.into(),
            body: write_obj(mesh, &[]).into_bytes(),
        },
        Artifact {
            name: format!("{space}.ply"),
            content_type: PLY_CONTENT_TYPE.into(),
            body: write_ply(mesh).into_bytes(),
        },
        Artifact {
            name: format!("{space}.json"),
            content_type: JSON_CONTENT_TYPE.into(),
            body: json.to_string().into_bytes(),
        },
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    #[test]
    fn three_formats_describe_the_same_mesh() {
        let mesh = TriangleMesh {
            vertices: vec![Vector3::new(0.0, 0.0, 0.0), Vector3::new(1.0, 0.0, 0.0), Vector3::new(0.0, 1.0, 0.0)],
            triangles: vec![[0, 1, 2]],
        };
        let files = boundary_artifacts("bend", &mesh);
        let names: Vec<&str> = files.iter().map(|a| a.name.as_str()).collect();
        assert_eq!(names, ["bend.obj", "bend.ply", "bend.json"]);
        let obj = solver::mesh_io::parse_obj(std::str::from_utf8(&files[0].body).unwrap()).unwrap();
        assert_eq!(obj, mesh);
        let ply = std::str::from_utf8(&files[1].body).unwrap();
        assert!(ply.contains("element vertex 3\n") && ply.contains("element face 1\n"));
        let json: serde_json::Value = serde_json::from_slice(&files[2].body).unwrap();
        assert_eq!(json["vertices"][1], json!([1.0, 0.0, 0.0]));
        assert_eq!(json["triangles"], json!([[0, 1, 2]]));
    }
}
