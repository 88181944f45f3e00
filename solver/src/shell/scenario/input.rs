//! Checking a scenario document before anything runs, and preparing it from meshes the
//! caller has read (files for `dim simulate`, stored boundaries for the service).
//!
//! Field names in problems are the scenario JSON's own paths (`sheet.disk.radius`,
//! `solve.dynamic.time_step`, …) so that a user can find what to fix.

use crate::mesh_io::TriangleMesh;
use crate::shell::limits::material_limits::MaterialLimits;
use crate::shell::limits::strain_boundary::StrainBoundary;
use crate::shell::mesh::sheet::SheetMesh;
use crate::shell::scenario::{ClampSpec, LimitDistance, PreparedScenario, Scenario, SheetSpec, SolveSpec};
use crate::shell::ShellError;

/// Largest sheet accepted (nodes): ~25× the 10,000-node benchmark, minutes of solving.
pub const MAX_SHEET_NODES: usize = 250_000;
/// Largest number of implicit Euler steps of one run.
pub const MAX_TIME_STEPS: usize = 10_000;
/// Largest Newton iteration cap of one solve.
pub const MAX_NEWTON_ITERATIONS: usize = 100_000;
/// Fewest spline cells along a boundary's longest side (coarser splines depart
/// from the mesh by more than a few per cent of its diagonal).
pub const MIN_SPLINE_CELLS: usize = 8;
/// Most spline cells along a boundary's longest side (about 10⁶ mesh distance
/// samples per boundary, a few seconds to build).
pub const MAX_SPLINE_CELLS: usize = 96;

/// One problem with a scenario: the field's JSON path and what is wrong with it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ScenarioProblem {
    /// The field's JSON path (`sheet.rings`).
    pub field: String,
    /// What is wrong with it.
    pub message: String,
}

/// Collects problems, one per offending field.
#[derive(Default)]
struct Problems(Vec<ScenarioProblem>);

impl Problems {
    fn push(&mut self, field: impl Into<String>, message: impl Into<String>) {
        self.0.push(ScenarioProblem { field: field.into(), message: message.into() });
    }

    fn positive(&mut self, field: &str, value: f64) {
        if !(value.is_finite() && value > 0.0) {
            self.push(field, format!("must be a positive finite number, got {value}"));
        }
    }

    fn non_negative(&mut self, field: &str, value: f64) {
        if !(value.is_finite() && value >= 0.0) {
            self.push(field, format!("must be a finite number ≥ 0, got {value}"));
        }
    }

    fn finite(&mut self, field: &str, values: &[f64]) {
        if let Some(bad) = values.iter().find(|v| !v.is_finite()) {
            self.push(field, format!("must be finite, got {bad}"));
        }
    }

    fn count(&mut self, field: &str, value: usize, max: usize) {
        if !(1..=max).contains(&value) {
            self.push(field, format!("must be from 1 to {max}, got {value}"));
        }
    }
}

/// Nodes of a generated sheet; `None` for an OBJ sheet (saturating: absurd sizes stay absurd,
/// never wrap).
pub fn generated_nodes(sheet: &SheetSpec) -> Option<usize> {
    match *sheet {
        // A disk of r rings: 1 + 6·(1 + 2 + … + r) nodes.
        SheetSpec::Disk { rings, .. } => {
            Some(rings.saturating_mul(rings.saturating_add(1)).saturating_mul(3).saturating_add(1))
        }
        SheetSpec::Rectangle { nx, ny, .. } => Some(nx.saturating_add(1).saturating_mul(ny.saturating_add(1))),
        SheetSpec::Obj { .. } => None,
    }
}

fn sheet_problems(sheet: &SheetSpec, problems: &mut Problems) {
    match *sheet {
        SheetSpec::Disk { radius, rings } => {
            problems.positive("sheet.disk.radius", radius);
            if rings == 0 {
                problems.push("sheet.disk.rings", "a disk needs at least one ring");
            }
        }
        SheetSpec::Rectangle { width, height, nx, ny } => {
            problems.positive("sheet.rectangle.width", width);
            problems.positive("sheet.rectangle.height", height);
            for (field, cells) in [("sheet.rectangle.nx", nx), ("sheet.rectangle.ny", ny)] {
                if cells == 0 {
                    problems.push(field, "needs at least one cell");
                }
            }
        }
        SheetSpec::Obj { scale, .. } => problems.positive("sheet.obj.scale", scale),
    }
    if let Some(nodes) = generated_nodes(sheet).filter(|&n| n > MAX_SHEET_NODES) {
        problems.push("sheet", format!("{nodes} nodes is more than the limit of {MAX_SHEET_NODES}"));
    }
}

/// Every problem with the numbers of `scenario` (empty when it can run). Meshes are checked
/// when they are read ([`prepare_scenario`]).
pub fn scenario_problems(scenario: &Scenario) -> Vec<ScenarioProblem> {
    let mut problems = Problems::default();
    sheet_problems(&scenario.sheet, &mut problems);
    problems.finite("frame_angle_deg", &[scenario.frame_angle_deg]);
    let r = &scenario.regularizer;
    problems.positive("regularizer.young", r.young);
    if !(r.poisson.is_finite() && r.poisson > -1.0 && r.poisson < 0.5) {
        problems.push("regularizer.poisson", format!("must lie in (−1, 0.5), got {}", r.poisson));
    }
    problems.non_negative("regularizer.density", r.density);
    problems.positive("regularizer.thickness", r.thickness);
    problems.non_negative("regularizer.penalty_stiffness", r.penalty_stiffness);
    if let Some(gravity) = &scenario.gravity {
        problems.finite("gravity", gravity);
    }
    for (k, load) in scenario.point_loads.iter().enumerate() {
        problems.finite(&format!("point_loads[{k}].position"), &load.position);
        problems.finite(&format!("point_loads[{k}].force"), &load.force);
    }
    for (k, clamp) in scenario.clamps.iter().enumerate() {
        if let ClampSpec::HalfPlane { normal, offset } = clamp {
            problems.finite(&format!("clamps[{k}].half_plane"), &[normal[0], normal[1], *offset]);
            if normal[0] == 0.0 && normal[1] == 0.0 {
                problems.push(format!("clamps[{k}].half_plane.normal"), "must not be zero");
            }
        }
    }
    if let LimitDistance::Spline { cells } = scenario.limit_distance {
        if !(MIN_SPLINE_CELLS..=MAX_SPLINE_CELLS).contains(&cells) {
            problems.push(
                "limit_distance.spline.cells",
                format!("must lie in {MIN_SPLINE_CELLS}..={MAX_SPLINE_CELLS}, got {cells}"),
            );
        }
    }
    match scenario.solve {
        SolveSpec::Static { max_iterations } => {
            problems.count("solve.static.max_iterations", max_iterations, MAX_NEWTON_ITERATIONS)
        }
        SolveSpec::Dynamic { time_step, steps, max_iterations } => {
            problems.positive("solve.dynamic.time_step", time_step);
            problems.count("solve.dynamic.steps", steps, MAX_TIME_STEPS);
            problems.count("solve.dynamic.max_iterations", max_iterations, MAX_NEWTON_ITERATIONS);
        }
    }
    problems.0
}

/// The scenario ready to run: its problems checked, the sheet built (from `sheet_mesh` when
/// the scenario names an OBJ sheet; its coordinates times `scale` are metres), and the
/// boundaries read from their meshes (stretch: Green strain; bend: curvature in 1/mm).
pub fn prepare_scenario(
    scenario: Scenario,
    sheet_mesh: Option<&TriangleMesh>,
    stretch: &TriangleMesh,
    bend: &TriangleMesh,
) -> Result<PreparedScenario, ShellError> {
    let limits = material_limits(stretch, bend)?;
    prepare_scenario_with_limits(scenario, sheet_mesh, limits)
}

/// [`prepare_scenario`] with the material's limits already built.
pub fn prepare_scenario_with_limits(
    scenario: Scenario,
    sheet_mesh: Option<&TriangleMesh>,
    limits: MaterialLimits,
) -> Result<PreparedScenario, ShellError> {
    if let Some(first) = scenario_problems(&scenario).first() {
        return Err(ShellError::Input(format!("{}: {}", first.field, first.message)));
    }
    let sheet = match &scenario.sheet {
        SheetSpec::Disk { radius, rings } => SheetMesh::disk(*radius, *rings),
        SheetSpec::Rectangle { width, height, nx, ny } => SheetMesh::rectangle(*width, *height, *nx, *ny),
        SheetSpec::Obj { scale, .. } => {
            let mesh = sheet_mesh.ok_or_else(|| ShellError::Input("sheet.obj: no sheet mesh was given".into()))?;
            if mesh.vertices.len() > MAX_SHEET_NODES {
                return Err(ShellError::Input(format!(
                    "sheet.obj: {} nodes is more than the limit of {MAX_SHEET_NODES}",
                    mesh.vertices.len()
                )));
            }
            let scaled = TriangleMesh {
                vertices: mesh.vertices.iter().map(|v| v * *scale).collect(),
                triangles: mesh.triangles.clone(),
            };
            SheetMesh::from_mesh(&scaled)
        }
    }?;
    Ok(PreparedScenario { scenario, sheet, limits })
}

/// A material's limits from its boundary meshes (stretch: Green strain; bend: curvature in
/// 1/mm, as `dim characterize` writes them).
pub fn material_limits(stretch: &TriangleMesh, bend: &TriangleMesh) -> Result<MaterialLimits, ShellError> {
    Ok(MaterialLimits {
        stretch: StrainBoundary::stretch_from_mesh(stretch)
            .map_err(|e| ShellError::Boundary(format!("stretch boundary: {e}")))?,
        bend: StrainBoundary::bending_from_mesh_per_mm(bend)
            .map_err(|e| ShellError::Boundary(format!("bend boundary: {e}")))?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scenario(json: &str) -> Scenario {
        serde_json::from_str(json).unwrap()
    }

    fn fields(scenario: &Scenario) -> Vec<String> {
        scenario_problems(scenario).into_iter().map(|p| p.field).collect()
    }

    #[test]
    fn a_valid_scenario_has_no_problems() {
        let s = scenario(
            r#"{"sheet": {"disk": {"radius": 0.014, "rings": 8}}, "material": {"stored": {"id": "abc"}},
                "gravity": [0, 0, -9.81], "point_loads": [{"position": [0, 0], "force": [0, 0, -0.5]}],
                "clamps": ["boundary"], "limit_distance": {"spline": {"cells": 32}},
                "solve": {"static": {"max_iterations": 400}}}"#,
        );
        assert!(scenario_problems(&s).is_empty(), "{:?}", scenario_problems(&s));
    }

    #[test]
    fn each_bad_number_is_named() {
        let s = scenario(
            r#"{"sheet": {"rectangle": {"width": -1, "height": 0.1, "nx": 0, "ny": 4}},
                "material": {"stored": {"id": "abc"}},
                "regularizer": {"poisson": 0.7, "thickness": 0},
                "clamps": [{"half_plane": {"normal": [0, 0], "offset": 0}}],
                "limit_distance": {"spline": {"cells": 500}},
                "solve": {"dynamic": {"time_step": -0.01, "steps": 0}}}"#,
        );
        assert_eq!(
            fields(&s),
            [
                "sheet.rectangle.width",
                "sheet.rectangle.nx",
                "regularizer.poisson",
                "regularizer.thickness",
                "clamps[0].half_plane.normal",
                "limit_distance.spline.cells",
                "solve.dynamic.time_step",
                "solve.dynamic.steps",
            ]
        );
    }

    #[test]
    fn huge_sheets_are_refused_before_any_allocation() {
        let s = scenario(
            r#"{"sheet": {"disk": {"radius": 1, "rings": 18446744073709551615}},
                "material": {"stored": {"id": "abc"}}, "solve": {"static": {}}}"#,
        );
        let problems = scenario_problems(&s);
        assert_eq!(problems.len(), 1, "{problems:?}");
        assert_eq!(problems[0].field, "sheet");
        assert!(problems[0].message.contains("limit"), "{}", problems[0].message);
    }

    #[test]
    fn preparing_reports_the_first_problem_and_needs_the_sheet_mesh() {
        let ellipsoid = crate::shell::limits::boundary_shapes::ellipsoid_mesh(
            nalgebra::Vector3::zeros(),
            nalgebra::Vector3::new(0.1, 0.1, 0.1),
            2,
        );
        let bad = scenario(
            r#"{"sheet": {"disk": {"radius": 0, "rings": 2}}, "material": {"stored": {"id": "a"}},
                "solve": {"static": {}}}"#,
        );
        let error = prepare_scenario(bad, None, &ellipsoid, &ellipsoid).unwrap_err();
        assert!(error.to_string().contains("sheet.disk.radius"), "{error}");
        let obj = scenario(
            r#"{"sheet": {"obj": {"path": "x.obj"}}, "material": {"stored": {"id": "a"}}, "solve": {"static": {}}}"#,
        );
        assert!(prepare_scenario(obj, None, &ellipsoid, &ellipsoid).unwrap_err().to_string().contains("sheet.obj"));
        let good = scenario(
            r#"{"sheet": {"disk": {"radius": 0.01, "rings": 2}}, "material": {"stored": {"id": "a"}},
                "solve": {"static": {}}}"#,
        );
        let prepared = prepare_scenario(good, None, &ellipsoid, &ellipsoid).unwrap();
        assert_eq!(prepared.sheet.nodes.len(), 19);
    }
}
