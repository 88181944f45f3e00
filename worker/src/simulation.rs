//! Shell simulations as the service runs them: a scenario document whose material is a
//! stored, characterized material (`{"stored": {"id": …}}`), checked at submission and run
//! by a worker over that material's boundary meshes.

use crate::limit_closeness::limit_closeness;
use crate::pipeline::{Artifact, FieldError, SimulationOutput};
use serde_json::Value;
use solver::mesh_io::{parse_obj, write_obj, TriangleMesh};
use solver::shell::{
    generated_nodes, prepare_scenario, run_scenario, scenario_problems, MaterialSource, Scenario, SheetSpec, SolveSpec,
};

/// Largest `nodes × frames` a dynamic run may store (each frame is one OBJ file).
pub const MAX_STORED_NODE_FRAMES: usize = 1_000_000;

/// The names of the stored boundary artifacts a simulation reads.
pub const BOUNDARY_FILES: [&str; 2] = ["stretch.obj", "bend.obj"];

/// A checked simulation request.
#[derive(Debug, Clone, PartialEq)]
pub struct CheckedScenario {
    /// The canonical scenario (defaults filled in, keys sorted).
    pub scenario: Value,
    /// The stored material it reads its boundaries from.
    pub material_id: String,
}

/// Checks a submitted scenario: its shape, its numbers, a stored material, a generated sheet
/// (the service reads no file paths), and a bounded amount of stored output.
pub fn check_scenario(document: &Value) -> Result<CheckedScenario, Vec<FieldError>> {
    // The path names the offending field (`sheet.disk.radius`), not just "the scenario".
    let scenario: Scenario = serde_path_to_error::deserialize(document.clone()).map_err(|error| {
        let path = error.path().to_string();
        vec![FieldError::new(if path == "." { String::new() } else { path }, error.inner().to_string())]
    })?;
    let mut problems: Vec<FieldError> =
        scenario_problems(&scenario).into_iter().map(|p| FieldError::new(p.field, p.message)).collect();
    let material_id = match &scenario.material {
        MaterialSource::Stored { id } => Some(id.clone()),
        MaterialSource::Characterized { .. } | MaterialSource::Files { .. } => {
            problems.push(FieldError::new(
                "material",
                "the service reads the boundaries of a characterized material: {\"stored\": {\"id\": \"…\"}}",
            ));
            None
        }
    };
    if matches!(scenario.sheet, SheetSpec::Obj { .. }) {
        problems.push(FieldError::new("sheet.obj", "the service reads no files; use a disk or a rectangle"));
    }
    if let (SolveSpec::Dynamic { steps, .. }, true) = (scenario.solve, problems.is_empty()) {
        let stored = generated_nodes(&scenario.sheet).unwrap_or(0).saturating_mul(steps);
        if stored > MAX_STORED_NODE_FRAMES {
            problems.push(FieldError::new(
                "solve.dynamic.steps",
                format!("every frame is stored: nodes × steps = {stored} exceeds {MAX_STORED_NODE_FRAMES}"),
            ));
        }
    }
    match (material_id, problems.is_empty()) {
        (Some(material_id), true) => {
            let scenario = serde_json::to_value(&scenario).map_err(|e| vec![FieldError::new("", e.to_string())])?;
            Ok(CheckedScenario { scenario, material_id })
        }
        _ => Err(problems),
    }
}

/// The stored per-triangle closeness of the final state to the limits
/// ([`crate::limit_closeness::LimitCloseness`]).
pub const CLOSENESS_FILE: &str = "limit_closeness.json";

fn obj_file(name: String, triangles: &[[usize; 3]], positions: &[nalgebra::Vector3<f64>]) -> Artifact {
    let mesh = TriangleMesh { vertices: positions.to_vec(), triangles: triangles.to_vec() };
    Artifact { name, content_type: "model/obj".into(), body: write_obj(&mesh, &[]).into_bytes() }
}

fn read_boundary(name: &str, body: &[u8]) -> Result<TriangleMesh, String> {
    let text = std::str::from_utf8(body).map_err(|e| format!("stored {name} is not text: {e}"))?;
    parse_obj(text).map_err(|e| format!("stored {name}: {e}"))
}

/// Runs a checked scenario over the stored boundary meshes (OBJ bytes). CPU-heavy: call it
/// on a blocking thread. Its output: the run's figures (`solver::shell::RunReport`, plus
/// `frames`); `final.obj` and, for dynamics, `frame_NNNN.obj` per step (metres, world frame),
/// and [`CLOSENESS_FILE`] for the final state.
pub fn run_simulation(scenario: &Value, stretch_obj: &[u8], bend_obj: &[u8]) -> Result<SimulationOutput, String> {
    let scenario: Scenario = serde_json::from_value(scenario.clone()).map_err(|e| format!("scenario: {e}"))?;
    let stretch = read_boundary(BOUNDARY_FILES[0], stretch_obj)?;
    let bend = read_boundary(BOUNDARY_FILES[1], bend_obj)?;
    let prepared = prepare_scenario(scenario, None, &stretch, &bend).map_err(|e| e.to_string())?;
    let triangles = prepared.sheet.triangles.clone();
    let mut files = Vec::new();
    let outcome = run_scenario(&prepared, |step, positions| {
        files.push(obj_file(format!("frame_{step:04}.obj"), &triangles, positions));
    })
    .map_err(|e| e.to_string())?;
    let last = outcome.frames.last().ok_or("the run produced no state")?;
    files.push(obj_file("final.obj".into(), &triangles, last));
    let closeness = limit_closeness(&prepared, last)?;
    let body = serde_json::to_vec(&closeness).map_err(|e| e.to_string())?;
    files.push(Artifact { name: CLOSENESS_FILE.into(), content_type: "application/json".into(), body });
    let mut report = serde_json::to_value(outcome.report).map_err(|e| e.to_string())?;
    report["frames"] = Value::from(outcome.frames.len());
    Ok(SimulationOutput { report, files })
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn disk(rings: usize) -> Value {
        json!({"sheet": {"disk": {"radius": 0.01, "rings": rings}}, "material": {"stored": {"id": "m1"}},
               "gravity": [0, 0, -9.81], "clamps": ["boundary"], "solve": {"static": {}}})
    }

    #[test]
    fn a_stored_material_scenario_is_canonical_with_defaults() {
        let checked = check_scenario(&disk(3)).unwrap();
        assert_eq!(checked.material_id, "m1");
        assert_eq!(checked.scenario["regularizer"]["young"], json!(1250.0));
        assert_eq!(check_scenario(&checked.scenario).unwrap(), checked, "canonical form is a fixed point");
    }

    #[test]
    fn files_sheets_unknown_fields_and_huge_frame_counts_are_refused() {
        let mut files = disk(3);
        files["material"] = json!({"files": {"stretch": "/etc/passwd", "bend": "b.obj"}});
        assert_eq!(check_scenario(&files).unwrap_err()[0].field, "material");
        let mut obj = disk(3);
        obj["sheet"] = json!({"obj": {"path": "sheet.obj"}});
        assert_eq!(check_scenario(&obj).unwrap_err()[0].field, "sheet.obj");
        let mut unknown = disk(3);
        unknown["colour"] = json!("red");
        assert!(check_scenario(&unknown).unwrap_err()[0].message.contains("colour"));
        let mut wrong_type = disk(3);
        wrong_type["sheet"]["disk"]["radius"] = json!("wide");
        assert_eq!(check_scenario(&wrong_type).unwrap_err()[0].field, "sheet.disk.radius");
        let mut long = disk(100);
        long["solve"] = json!({"dynamic": {"time_step": 0.01, "steps": 10000}});
        assert_eq!(check_scenario(&long).unwrap_err()[0].field, "solve.dynamic.steps");
    }
}
