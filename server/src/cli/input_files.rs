//! Reading the files the commands take: material specifications and OBJ meshes.

use serde_json::Value;
use solver::material::{Material, MaterialSpec};
use solver::mesh_io::{parse_obj, TriangleMesh};
use std::path::Path;

fn read_material_text(path: &Path) -> Result<String, String> {
    std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))
}

/// Reads and validates a material spec; the error lists every problem found.
pub fn load_material(path: &Path) -> Result<Material, String> {
    let text = read_material_text(path)?;
    let spec = MaterialSpec::from_json(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    spec.validate().map_err(|e| format!("{}: invalid material:\n{e}", path.display()))
}

/// Reads a material spec as JSON, unvalidated, for a pipeline to validate and the queue to store.
pub fn read_material_json(path: &Path) -> Result<Value, String> {
    let text = read_material_text(path)?;
    serde_json::from_str(&text).map_err(|e| format!("{}: not JSON: {e}", path.display()))
}

/// Reads an OBJ file.
pub fn read_obj(path: &Path) -> Result<TriangleMesh, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    parse_obj(&text).map_err(|e| format!("{}: {e}", path.display()))
}
