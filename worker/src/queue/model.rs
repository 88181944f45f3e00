//! Plain data the queue hands out.

use crate::error::QueueError;
use crate::pipeline::{Artifact, SimulationOutput};
use serde::Serialize;
use serde_json::Value;

/// Where a material is in its life.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum MaterialState {
    /// Submitted; no job claimed yet.
    Queued,
    /// At least one job was claimed.
    Running,
    /// Artifacts stored.
    Done,
    /// Planning or finishing failed after its retries; `error` says why.
    Failed,
    /// Cancelled by a user; its unfinished jobs were removed.
    Cancelled,
}

impl MaterialState {
    /// The name stored in the database and shown by the API.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Queued => "queued",
            Self::Running => "running",
            Self::Done => "done",
            Self::Failed => "failed",
            Self::Cancelled => "cancelled",
        }
    }

    /// Parses a stored name.
    pub fn parse(text: &str) -> Result<Self, QueueError> {
        Ok(match text {
            "queued" => Self::Queued,
            "running" => Self::Running,
            "done" => Self::Done,
            "failed" => Self::Failed,
            "cancelled" => Self::Cancelled,
            other => return Err(QueueError::Corrupt(format!("material status {other:?}"))),
        })
    }

    /// True for done, failed and cancelled: nothing more will happen.
    pub fn is_terminal(self) -> bool {
        matches!(self, Self::Done | Self::Failed | Self::Cancelled)
    }
}

/// What a job asks a worker to do.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JobKind {
    /// Ask the pipeline for the probe jobs of the job's stage.
    Plan,
    /// Run one probe.
    Probe,
    /// Build the material's artifacts from all probe results.
    Finish,
    /// Run a shell simulation (its scenario is the payload) over the done material's
    /// boundaries; outside the material's stages.
    Simulate,
}

impl JobKind {
    /// The name stored in the database.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Plan => "plan",
            Self::Probe => "probe",
            Self::Finish => "finish",
            Self::Simulate => "simulate",
        }
    }

    /// Parses a stored name.
    pub fn parse(text: &str) -> Result<Self, QueueError> {
        Ok(match text {
            "plan" => Self::Plan,
            "probe" => Self::Probe,
            "finish" => Self::Finish,
            "simulate" => Self::Simulate,
            other => return Err(QueueError::Corrupt(format!("job kind {other:?}"))),
        })
    }
}

/// Probe counts of one material (plan and finish jobs are not counted).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct Progress {
    /// Probes planned so far (later stages are planned when earlier ones finish).
    pub total: u64,
    pub queued: u64,
    pub running: u64,
    pub done: u64,
    /// Probes that failed after their last retry.
    pub failed: u64,
}

/// A failed probe and its error.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ProbeError {
    pub job: Value,
    pub error: String,
}

/// What the API shows about one material. Times are milliseconds since the Unix epoch.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MaterialStatus {
    pub id: String,
    /// The spec's `name`, when it has one.
    pub name: Option<String>,
    pub status: MaterialState,
    pub stage: u32,
    pub progress: Progress,
    /// Why planning or finishing failed.
    pub error: Option<String>,
    /// The canonical sampling it was submitted with (which spaces, how many directions, …).
    pub sampling: Value,
    /// The first failed probes (at most [`PROBE_ERRORS_SHOWN`]); empty in listings.
    pub probe_errors: Vec<ProbeError>,
    pub created_at: i64,
    pub updated_at: i64,
}

/// How many failed probes a material's status lists.
pub const PROBE_ERRORS_SHOWN: i64 = 20;

/// The answer to a submission.
#[derive(Debug, Clone, PartialEq)]
pub struct Submitted {
    pub material: MaterialStatus,
    /// False when an identical spec and sampling had been submitted before.
    pub created: bool,
    /// True when that earlier submission had failed or was cancelled and its unfinished work
    /// was queued again.
    pub resumed: bool,
}

/// The answer to a cancellation.
#[derive(Debug, Clone, PartialEq)]
pub enum CancelOutcome {
    /// Cancelled now, or cancelled before.
    Cancelled(MaterialStatus),
    /// Done or failed already: nothing to cancel (see [`crate::Queue::delete_finished`]).
    Finished(MaterialStatus),
    NotFound,
}

/// A job held by a worker under a lease.
#[derive(Debug, Clone, PartialEq)]
pub struct ClaimedJob {
    pub id: i64,
    pub material_id: String,
    pub kind: JobKind,
    pub stage: u32,
    pub payload: Value,
    /// 1 for the first claim, 2 for the first retry after a failed attempt, … (a reclaim after
    /// a lost lease keeps the attempt's number).
    pub attempt: u32,
    /// Leases of this job lost so far (reclaims after its worker died or stalled).
    pub lost_leases: u32,
    /// Proves the lease: only a call carrying the current token can complete the job.
    pub lease_token: String,
    /// When the lease expires unless renewed (ms since the Unix epoch).
    pub lease_expires_at: i64,
}

/// What a finished job produced; its variant must match the job's kind.
#[derive(Debug, Clone, PartialEq)]
pub enum JobOutput {
    /// A plan job's probe jobs; empty means the material is ready to finish.
    Plan(Vec<Value>),
    /// A probe's result.
    Probe(Value),
    /// A finish job's artifacts.
    Finish(Vec<Artifact>),
    /// A simulate job's report and files.
    Simulation(SimulationOutput),
}

/// A stored artifact.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct StoredArtifact {
    pub content_type: String,
    pub body: Vec<u8>,
}

/// Where a simulation is in its life.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum SimulationState {
    Queued,
    Running,
    /// Report and files stored.
    Done,
    /// Failed after its retries; `error` says why.
    Failed,
}

impl SimulationState {
    /// The name stored in the database and shown by the API.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Queued => "queued",
            Self::Running => "running",
            Self::Done => "done",
            Self::Failed => "failed",
        }
    }

    /// Parses a stored name.
    pub fn parse(text: &str) -> Result<Self, QueueError> {
        Ok(match text {
            "queued" => Self::Queued,
            "running" => Self::Running,
            "done" => Self::Done,
            "failed" => Self::Failed,
            other => return Err(QueueError::Corrupt(format!("simulation state {other:?}"))),
        })
    }

    /// True for done and failed: nothing more will happen.
    pub fn is_terminal(self) -> bool {
        matches!(self, Self::Done | Self::Failed)
    }
}

/// What the API shows about one simulation. Times are milliseconds since the Unix epoch.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SimulationStatus {
    pub id: String,
    /// The material whose boundaries the scenario uses.
    pub material_id: String,
    pub status: SimulationState,
    /// Attempts so far (a retry after a failure is one more; a reclaim after its worker died
    /// is not).
    pub attempts: u32,
    /// The last attempt's error (the reason, once failed).
    pub error: Option<String>,
    /// The canonical scenario.
    pub scenario: Value,
    /// The run's figures once done.
    pub report: Option<Value>,
    /// Names of the stored files (`final.obj`, `frame_NNNN.obj`).
    pub files: Vec<String>,
    pub created_at: i64,
    pub updated_at: i64,
}

/// The answer to a simulation's submission.
#[derive(Debug, Clone, PartialEq)]
pub enum SimulationSubmission {
    /// Stored now (`created`) or found identical from before.
    Stored { status: SimulationStatus, created: bool },
    /// No material has the given id.
    UnknownMaterial,
    /// The material is not characterized (yet, or ever): its state.
    MaterialNotDone(MaterialState),
    /// The material is done but has no boundary mesh of this name (a space it was not
    /// characterized in).
    MaterialLacksBoundary(&'static str),
}
