//! A benchmark pipeline whose probe jobs echo their payload.
//!
//! It measures the queue, the worker pool and the API without any physics: `dim bench queue`
//! uses it.
//!
//! * Spec: any JSON object; its canonical form is itself.
//! * Sampling: `{"jobs": n, "stages": s, "work_ms": w}`, each optional (defaults 8, 2, 0):
//!   `s` stages of `n` probe jobs each; every job sleeps `w` milliseconds (a stand-in for a
//!   CPU-heavy probe of that length) and returns `{"echo": job}`.
//! * Finish: both boundaries are the octahedron `|x| + |y| + |z| = f`, where `f` is the
//!   fraction of probes that succeeded; `limits.json` holds the probe counts and `limits.svg`
//!   draws the circle of radius `f`.
//! * Simulation: reads the material's `stretch.json` and `bend.json`; the scenario may ask
//!   for `work_ms` of sleep and an `error` to fail with; the report echoes it.

use crate::pipeline::boundary_artifacts;
use crate::pipeline::{Artifact, FieldError, Pipeline, ProbeOutcome, SimulationOutput};
use solver::boundary::StrainSpace;

/// A boundary needs a positive size: the octahedron of a run where every probe failed.
const MIN_FRACTION: f64 = 1e-3;
use nalgebra::Vector3;
use serde_json::{json, Map, Value};
use std::time::Duration;

/// Largest number of jobs per stage the trivial pipeline accepts.
pub const MAX_JOBS: u64 = 1_000_000;
/// Largest number of stages the trivial pipeline accepts.
pub const MAX_STAGES: u64 = 64;
/// Longest simulated job body, in milliseconds.
pub const MAX_WORK_MS: u64 = 600_000;

/// The echo pipeline described in the module documentation.
#[derive(Debug, Clone, Copy, Default)]
pub struct TrivialPipeline;

fn bounded_integer(
    sampling: &Map<String, Value>,
    field: &str,
    default: u64,
    range: std::ops::RangeInclusive<u64>,
    errors: &mut Vec<FieldError>,
) -> u64 {
    match sampling.get(field) {
        None => default,
        Some(value) => match value.as_u64() {
            Some(n) if range.contains(&n) => n,
            _ => {
                errors.push(FieldError::new(
                    field,
                    format!("must be an integer from {} to {}", range.start(), range.end()),
                ));
                default
            }
        },
    }
}

/// The corners of the octahedron `|x| + |y| + |z| = radius`.
fn octahedron(radius: f64) -> Vec<Vector3<f64>> {
    (0..3).flat_map(|axis| [radius, -radius].map(|r| Vector3::ith(axis, r))).collect()
}

fn circle_svg(radius: f64) -> String {
    let r = 100.0 * radius;
    format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"-110 -110 220 220\">\
         <circle cx=\"0\" cy=\"0\" r=\"100\" fill=\"none\" stroke=\"#ccc\"/>\
         <circle cx=\"0\" cy=\"0\" r=\"{r}\" fill=\"none\" stroke=\"#1f77b4\"/></svg>"
    )
}

impl Pipeline for TrivialPipeline {
    fn validate(&self, spec: &Value) -> Result<Value, Vec<FieldError>> {
        if spec.is_object() {
            Ok(spec.clone())
        } else {
            Err(vec![FieldError::new("", "the spec must be a JSON object")])
        }
    }

    fn validate_sampling(&self, sampling: &Value) -> Result<Value, Vec<FieldError>> {
        let Some(fields) = sampling.as_object() else {
            return Err(vec![FieldError::new("", "the sampling must be a JSON object")]);
        };
        let mut errors = Vec::new();
        for name in fields.keys() {
            if !["jobs", "stages", "work_ms"].contains(&name.as_str()) {
                errors.push(FieldError::new(name.as_str(), "unknown field"));
            }
        }
        let jobs = bounded_integer(fields, "jobs", 8, 1..=MAX_JOBS, &mut errors);
        let stages = bounded_integer(fields, "stages", 2, 1..=MAX_STAGES, &mut errors);
        let work_ms = bounded_integer(fields, "work_ms", 0, 0..=MAX_WORK_MS, &mut errors);
        if errors.is_empty() {
            Ok(json!({ "jobs": jobs, "stages": stages, "work_ms": work_ms }))
        } else {
            Err(errors)
        }
    }

    fn plan(
        &self,
        _spec: &Value,
        sampling: &Value,
        stage: u32,
        _earlier: &[ProbeOutcome],
    ) -> Result<Vec<Value>, String> {
        let count = |field: &str| sampling[field].as_u64().ok_or_else(|| format!("sampling.{field} is not canonical"));
        let (jobs, stages, work_ms) = (count("jobs")?, count("stages")?, count("work_ms")?);
        if u64::from(stage) >= stages {
            return Ok(Vec::new());
        }
        Ok((0..jobs).map(|index| json!({ "stage": stage, "index": index, "work_ms": work_ms })).collect())
    }

    fn run(&self, _spec: &Value, job: &Value) -> Result<Value, String> {
        let work_ms = job["work_ms"].as_u64().unwrap_or(0);
        if work_ms > 0 {
            std::thread::sleep(Duration::from_millis(work_ms));
        }
        Ok(json!({ "echo": job }))
    }

    fn finish(&self, _spec: &Value, _sampling: &Value, results: &[ProbeOutcome]) -> Result<Vec<Artifact>, String> {
        if results.is_empty() {
            return Err("no probe results to build boundaries from".into());
        }
        let succeeded = results.iter().filter(|outcome| outcome.result.is_ok()).count();
        let fraction = succeeded as f64 / results.len() as f64;
        let corners = octahedron(fraction.max(MIN_FRACTION));
        let mut artifacts = boundary_artifacts(StrainSpace::Stretch, &corners)?;
        artifacts.extend(boundary_artifacts(StrainSpace::Bend, &corners)?);
        let limits = json!({
            "probes": results.len(),
            "succeeded": succeeded,
            "failed": results.len() - succeeded,
        });
        artifacts.push(Artifact {
            name: "limits.json".into(),
            content_type: "application/json".into(),
            body: limits.to_string().into_bytes(),
        });
        artifacts.push(Artifact {
            name: "limits.svg".into(),
            content_type: "image/svg+xml".into(),
            body: circle_svg(fraction).into_bytes(),
        });
        Ok(artifacts)
    }

    /// Both spaces, whatever the sampling (`finish` always builds both octahedra).
    fn boundary_spaces(&self, _sampling: &Value) -> Result<Vec<&'static str>, String> {
        Ok(vec!["stretch", "bend"])
    }

    fn simulation_inputs(&self) -> &'static [&'static str] {
        &["stretch.json", "bend.json"]
    }

    /// Sleeps the scenario's `work_ms` (default 0), fails with its `error` if it has one, and
    /// reports `{"echo": scenario, "input_bytes": [..]}` with one file, `echo.json`.
    fn simulate(&self, scenario: &Value, inputs: &[Artifact]) -> Result<SimulationOutput, String> {
        let work_ms = scenario.get("work_ms").and_then(Value::as_u64).unwrap_or(0).min(MAX_WORK_MS);
        std::thread::sleep(Duration::from_millis(work_ms));
        if let Some(error) = scenario.get("error").and_then(Value::as_str) {
            return Err(error.to_owned());
        }
        let sizes: Vec<usize> = inputs.iter().map(|input| input.body.len()).collect();
        let file = Artifact {
            name: "echo.json".into(),
            content_type: "application/json".into(),
            body: scenario.to_string().into_bytes(),
        };
        Ok(SimulationOutput { report: json!({ "echo": scenario, "input_bytes": sizes }), files: vec![file] })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sampling_defaults_and_errors() {
        let canonical = TrivialPipeline.validate_sampling(&json!({})).unwrap();
        assert_eq!(canonical, json!({ "jobs": 8, "stages": 2, "work_ms": 0 }));
        let errors =
            TrivialPipeline.validate_sampling(&json!({ "jobs": 0, "stages": "two", "colour": 1 })).unwrap_err();
        let fields: Vec<&str> = errors.iter().map(|e| e.field.as_str()).collect();
        assert_eq!(fields, ["colour", "jobs", "stages"]);
        assert!(TrivialPipeline.validate(&json!([1])).is_err());
    }

    #[test]
    fn plans_the_requested_stages_then_none() {
        let sampling = json!({ "jobs": 3, "stages": 2, "work_ms": 0 });
        assert_eq!(TrivialPipeline.plan(&json!({}), &sampling, 1, &[]).unwrap().len(), 3);
        assert!(TrivialPipeline.plan(&json!({}), &sampling, 2, &[]).unwrap().is_empty());
    }

    #[test]
    fn finish_scales_the_octahedron_by_the_success_fraction() {
        let ok = ProbeOutcome { job: json!(1), result: Ok(json!(1)) };
        let failed = ProbeOutcome { job: json!(2), result: Err("x".into()) };
        let artifacts = TrivialPipeline.finish(&json!({}), &json!({}), &[ok, failed]).unwrap();
        assert_eq!(artifacts.len(), 8);
        assert_eq!(artifacts[2].name, "stretch.json");
        let stretch: Value = serde_json::from_slice(&artifacts[2].body).unwrap();
        // from_json checks watertightness, outward orientation and the origin inside.
        let mesh = solver::boundary::BoundaryMesh::from_json(&stretch).unwrap();
        assert_eq!(mesh.triangles.len(), 8);
        let mut corners: Vec<[f64; 3]> = mesh.vertices.iter().map(|v| [v.x, v.y, v.z]).collect();
        let mut expected: Vec<[f64; 3]> = octahedron(0.5).iter().map(|v| [v.x, v.y, v.z]).collect();
        corners.sort_by(|a, b| a.partial_cmp(b).unwrap());
        expected.sort_by(|a, b| a.partial_cmp(b).unwrap());
        assert_eq!(corners, expected);
    }
}
