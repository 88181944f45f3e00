//! Reading a material specification file for the command line.

use solver::material::{Material, MaterialSpec};
use std::path::Path;

/// Reads and validates a material spec; the error lists every problem found.
pub fn load_material(path: &Path) -> Result<Material, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let spec = MaterialSpec::from_json(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    spec.validate().map_err(|e| format!("{}: invalid material:\n{e}", path.display()))
}
