//! The physics pipeline: material specs validated by the solver, the two-stage sampling
//! plan, native-scale probes, the characterization built from their results, and shell
//! simulations over a characterized material's boundaries (`crate::simulation`).

use crate::pipeline::{Artifact, FieldError, Pipeline, ProbeOutcome, SimulationOutput};
use crate::simulation::{run_simulation, BOUNDARY_FILES};
use serde_json::Value;
use solver::characterization::characterize;
use solver::material::{Material, MaterialSpec};
use solver::sampling::{
    level_probes, run_probe, uniaxial_probes, Probe, ProbeKind, ProbeSettings, ProbeValue, Sampling, Space,
};
use std::collections::HashMap;
use std::sync::{Arc, Mutex};

/// Runs probes with `settings`; validated materials are cached by their canonical spec,
/// since every probe job of a material needs the same one.
pub struct SolverPipeline {
    settings: ProbeSettings,
    materials: Mutex<HashMap<String, Arc<Material>>>,
}

/// Materials kept in the cache; a worker rarely serves more at once.
const CACHED_MATERIALS: usize = 16;

impl SolverPipeline {
    pub fn new(settings: ProbeSettings) -> Self {
        Self { settings, materials: Mutex::new(HashMap::new()) }
    }

    fn material(&self, spec: &Value) -> Result<Arc<Material>, String> {
        let key = spec.to_string();
        if let Some(material) = self.materials.lock().map_err(|e| e.to_string())?.get(&key) {
            return Ok(material.clone());
        }
        let parsed = MaterialSpec::from_json(&key).map_err(|e| e.to_string())?;
        let material = Arc::new(parsed.validate().map_err(|e| e.to_string())?);
        let mut cache = self.materials.lock().map_err(|e| e.to_string())?;
        if cache.len() >= CACHED_MATERIALS {
            cache.clear();
        }
        cache.insert(key, material.clone());
        Ok(material)
    }
}

fn sampling_of(sampling: &Value) -> Result<Sampling, String> {
    serde_json::from_value(sampling.clone()).map_err(|e| format!("sampling: {e}"))
}

fn probe_of(job: &Value) -> Result<Probe, String> {
    serde_json::from_value(job.clone()).map_err(|e| format!("probe job: {e}"))
}

/// The typed outcomes of finished probe jobs (unreadable ones count as failed).
fn outcomes(results: &[ProbeOutcome]) -> Vec<(Probe, Result<ProbeValue, String>)> {
    results
        .iter()
        .filter_map(|outcome| {
            let probe = probe_of(&outcome.job).ok()?;
            let value = match &outcome.result {
                Ok(v) => serde_json::from_value(v.clone()).map_err(|e| format!("probe result: {e}")),
                Err(e) => Err(e.clone()),
            };
            Some((probe, value))
        })
        .collect()
}

impl Pipeline for SolverPipeline {
    fn validate(&self, spec: &Value) -> Result<Value, Vec<FieldError>> {
        let parsed =
            MaterialSpec::from_json(&spec.to_string()).map_err(|e| vec![FieldError::new(e.field, e.message)])?;
        parsed
            .validate()
            .map_err(|errors| errors.0.into_iter().map(|e| FieldError::new(e.field, e.message)).collect::<Vec<_>>())?;
        serde_json::from_str(&parsed.to_json()).map_err(|e| vec![FieldError::new("", e.to_string())])
    }

    /// Checks a sampling and returns it canonical: defaults filled in, and `spaces` without
    /// repeats in the order stretch, bend (the same work gets the same id).
    fn validate_sampling(&self, sampling: &Value) -> Result<Value, Vec<FieldError>> {
        let mut parsed: Sampling = serde_path_to_error::deserialize(sampling).map_err(|e| {
            let path = e.path().to_string();
            vec![FieldError::new(if path == "." { String::new() } else { path }, e.into_inner().to_string())]
        })?;
        parsed.spaces = [Space::Stretch, Space::Bend].into_iter().filter(|s| parsed.spaces.contains(s)).collect();
        let problems = parsed.problems();
        if !problems.is_empty() {
            return Err(problems.into_iter().map(|(f, m)| FieldError::new(f, m)).collect());
        }
        serde_json::to_value(parsed).map_err(|e| vec![FieldError::new("", e.to_string())])
    }

    fn plan(
        &self,
        _spec: &Value,
        sampling: &Value,
        stage: u32,
        earlier: &[ProbeOutcome],
    ) -> Result<Vec<Value>, String> {
        let sampling = sampling_of(sampling)?;
        let probes = match stage {
            0 => uniaxial_probes(&sampling),
            1 => {
                let reached: Vec<(Probe, f64)> = outcomes(earlier)
                    .into_iter()
                    .filter(|(p, _)| matches!(p.kind, ProbeKind::Uniaxial { .. }))
                    .filter_map(|(p, r)| r.ok().map(|v| (p, v.principal)))
                    .collect();
                level_probes(&sampling, &reached)
            }
            _ => Vec::new(),
        };
        probes.iter().map(|p| serde_json::to_value(p).map_err(|e| e.to_string())).collect()
    }

    fn run(&self, spec: &Value, job: &Value) -> Result<Value, String> {
        let material = self.material(spec)?;
        let value = run_probe(&material, &probe_of(job)?, &self.settings)?;
        serde_json::to_value(value).map_err(|e| e.to_string())
    }

    fn finish(&self, _spec: &Value, sampling: &Value, results: &[ProbeOutcome]) -> Result<Vec<Artifact>, String> {
        let characterization = characterize(&sampling_of(sampling)?, &outcomes(results))?;
        Ok(characterization.files().into_iter().map(Artifact::from).collect())
    }

    /// Exactly the sampled spaces: `characterize` fails rather than leave a sampled space
    /// without its boundary, and builds none for a space that was not sampled.
    fn boundary_spaces(&self, sampling: &Value) -> Result<Vec<&'static str>, String> {
        let spaces = sampling_of(sampling)?.spaces;
        Ok(spaces
            .iter()
            .map(|space| match space {
                Space::Stretch => "stretch",
                Space::Bend => "bend",
            })
            .collect())
    }

    fn simulation_inputs(&self) -> &'static [&'static str] {
        &BOUNDARY_FILES
    }

    fn simulate(&self, scenario: &Value, inputs: &[Artifact]) -> Result<SimulationOutput, String> {
        let [stretch, bend] = inputs else {
            return Err(format!("a simulation reads {} stored files, got {}", BOUNDARY_FILES.len(), inputs.len()));
        };
        run_simulation(scenario, &stretch.body, &bend.body)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn boundary_spaces_are_the_sampled_spaces() {
        let pipeline = SolverPipeline::new(ProbeSettings::default());
        let spaces = |sampling: Value| pipeline.boundary_spaces(&pipeline.validate_sampling(&sampling).unwrap());
        assert_eq!(spaces(json!({})).unwrap(), ["stretch", "bend"]);
        assert_eq!(spaces(json!({ "spaces": ["bend"] })).unwrap(), ["bend"]);
        assert!(pipeline.boundary_spaces(&json!({ "spaces": ["twist"] })).is_err());
    }

    #[test]
    fn spaces_are_canonical_and_type_errors_name_their_path() {
        let pipeline = SolverPipeline::new(ProbeSettings::default());
        let canonical =
            |spaces: Value| pipeline.validate_sampling(&json!({ "spaces": spaces })).unwrap()["spaces"].clone();
        assert_eq!(canonical(json!(["stretch", "stretch"])), json!(["stretch"]));
        assert_eq!(canonical(json!(["bend", "stretch", "bend"])), json!(["stretch", "bend"]));
        let wrong = pipeline.validate_sampling(&json!({ "directions": "8" })).unwrap_err();
        assert_eq!(wrong[0].field, "directions");
        assert!(wrong[0].message.contains("expected usize"), "{}", wrong[0].message);
        let spec = json!({ "name": "x", "elements": {}, "cell": { "lattice": [[1, 0], [0, "1"]], "instances": [] } });
        assert_eq!(pipeline.validate(&spec).unwrap_err()[0].field, "cell.lattice[1][1]");
    }
}
