//! The contract between the queue and the physics.
//!
//! The queue only moves JSON payloads around; what a material spec, a sampling resolution, a
//! probe job or a probe result contain is the pipeline's business. This keeps the queue, the
//! worker pool and the HTTP API independent of the solver.

use serde_json::Value;

/// What the queue needs from the physics. Payloads are JSON so that the queue stays generic.
///
/// A pipeline is deterministic: an `Err` from `plan`, `run` or `finish` is final for that job
/// (the pool does not retry it; only work whose worker died or whose inputs could not be
/// loaded is tried again).
pub trait Pipeline: Send + Sync + 'static {
    /// Validates a submitted material spec; Ok(canonical spec JSON) or every problem found.
    fn validate(&self, spec: &Value) -> Result<Value, Vec<FieldError>>;
    /// Validates a sampling resolution (e.g. `{"directions": 16, "levels": 4}`); Ok(canonical).
    fn validate_sampling(&self, sampling: &Value) -> Result<Value, Vec<FieldError>>;
    /// The probe jobs of `stage` (0, 1, …) given all finished results of earlier stages;
    /// an empty list means there is no such stage and the material is ready to finish.
    fn plan(&self, spec: &Value, sampling: &Value, stage: u32, earlier: &[ProbeOutcome]) -> Result<Vec<Value>, String>;
    /// Runs one probe job (CPU-heavy, blocking: call it on a blocking thread).
    fn run(&self, spec: &Value, job: &Value) -> Result<Value, String>;
    /// Builds the finished artifacts from all results (boundary meshes, limits, plots).
    fn finish(&self, spec: &Value, sampling: &Value, results: &[ProbeOutcome]) -> Result<Vec<Artifact>, String>;
    /// The strain spaces (`"stretch"`, `"bend"`) whose boundary meshes (`{space}.obj|ply|json`)
    /// a successful `finish` builds for the canonical `sampling`: the only boundaries the API
    /// advertises and serves for such a material. `Err` for a sampling that is not canonical.
    fn boundary_spaces(&self, sampling: &Value) -> Result<Vec<&'static str>, String>;
    /// The stored artifacts of a done material (e.g. `stretch.obj`, `bend.obj`) that a
    /// simulation over it reads; a material lacking one takes no simulation.
    fn simulation_inputs(&self) -> &'static [&'static str];
    /// Runs one simulation (CPU-heavy, blocking): `scenario` as checked at its submission, over
    /// `inputs`, the material's artifacts named by [`Pipeline::simulation_inputs`], in order.
    fn simulate(&self, scenario: &Value, inputs: &[Artifact]) -> Result<SimulationOutput, String>;
}

/// What a finished simulation stores.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulationOutput {
    /// The run's figures (JSON).
    pub report: Value,
    /// Its files, served under their names.
    pub files: Vec<Artifact>,
}

/// One problem with a submitted document: `field` is a dotted path into it (e.g.
/// `elements.0.radius`), `message` says what is wrong in words a user understands.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FieldError {
    pub field: String,
    pub message: String,
}

impl FieldError {
    /// A problem with `field`, described by `message`.
    pub fn new(field: impl Into<String>, message: impl Into<String>) -> Self {
        Self { field: field.into(), message: message.into() }
    }
}

/// A finished probe: its job payload and either its result or, after the last retry, its error.
#[derive(Debug, Clone, PartialEq)]
pub struct ProbeOutcome {
    pub job: Value,
    pub result: Result<Value, String>,
}

/// One finished file of a material, served by the API under `name`.
///
/// Names used by the API: `stretch.obj`, `stretch.ply`, `stretch.json`, `bend.obj`, `bend.ply`,
/// `bend.json`, `limits.json`, `limits.svg`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Artifact {
    pub name: String,
    /// A MIME type, e.g. `model/obj`.
    pub content_type: String,
    pub body: Vec<u8>,
}

impl From<solver::characterization::OutputFile> for Artifact {
    fn from(file: solver::characterization::OutputFile) -> Self {
        Self { name: file.name, content_type: file.content_type.to_string(), body: file.body.into_bytes() }
    }
}

/// The boundary artifacts (`{space}.obj|ply|json`) of the boundary mesh through `points`.
pub fn boundary_artifacts(
    space: solver::boundary::StrainSpace,
    points: &[nalgebra::Vector3<f64>],
) -> Result<Vec<Artifact>, String> {
    let mesh = solver::boundary::build_boundary(space, points).map_err(|e| e.to_string())?;
    Ok(solver::characterization::boundary_files(&mesh).into_iter().map(Artifact::from).collect())
}
