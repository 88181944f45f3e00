//! The job queue over the database: materials, their plan/probe/finish jobs, leases, results
//! and artifacts; and shell simulations over done materials, each run by one simulate job
//! (`simulations`) under the same leases.
//!
//! A material moves through stages. Submission enqueues a *plan* job for stage 0. A worker that
//! completes a plan job enqueues that stage's *probe* jobs, or a *finish* job when the pipeline
//! plans none. The completion of the last probe of stage k enqueues the plan job of stage k + 1.
//! The finish job stores the artifacts and marks the material done. Every transition is made by
//! the one transaction that completes (or finally fails) the job that ends a stage, and the
//! unique key `(material_id, kind, stage, seq)` makes a repeated insert a no-op, so transitions
//! happen exactly once however many workers race. Jobs are executed at least once; their
//! effects are stored once (completion needs the current lease token; results are unique per job).
//!
//! The statements are the same on SQLite and Postgres but for the few in [`crate::dialect`]:
//! how a write transaction begins, how a claim keeps concurrent claimers apart and how new work
//! is announced.
//!
//! Every transaction that queues a job (or gives one back) announces it
//! ([`Queue::announce_work`]), so that idle workers on Postgres wake at once instead of polling.
//!
//! Lock order (Postgres locks rows as they are written): a transaction that writes both a
//! material and its jobs locks the material's row first (completion, failure, cancellation,
//! resumption); a claim locks one job row and nothing else, so no two transactions wait on
//! each other in a cycle.

mod completion;
mod leases;
mod materials;
mod model;
mod outcomes;
mod resume;
mod simulations;

pub use model::{
    CancelOutcome, ClaimedJob, JobKind, JobOutput, MaterialState, MaterialStatus, ProbeError, Progress,
    SimulationState, SimulationStatus, SimulationSubmission, StoredArtifact, Submitted, PROBE_ERRORS_SHOWN,
};

use crate::db::Database;
use crate::error::QueueError;
use sqlx::{Any, Transaction};

/// Retry policy of the queue.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct QueueConfig {
    /// Claims a job gets before it fails for good (reclaims after lost leases not counted).
    pub max_attempts: u32,
    /// Leases a job may lose (its worker died or stopped renewing) before its material fails.
    pub max_lost_leases: u32,
    /// Delay before the first retry, in milliseconds; doubled for every further retry.
    pub backoff_base_ms: i64,
    /// Upper bound of the retry delay, in milliseconds.
    pub backoff_max_ms: i64,
}

impl Default for QueueConfig {
    fn default() -> Self {
        Self { max_attempts: 3, max_lost_leases: 10, backoff_base_ms: 1_000, backoff_max_ms: 60_000 }
    }
}

impl QueueConfig {
    /// Delay before retrying after failed attempt number `attempt` (1-based):
    /// `min(base · 2^(attempt−1), max)` milliseconds.
    pub fn backoff_ms(&self, attempt: u32) -> i64 {
        let doublings = attempt.saturating_sub(1).min(40);
        self.backoff_base_ms.saturating_mul(1_i64 << doublings).min(self.backoff_max_ms)
    }
}

/// The queue: cheap to clone (the connections are shared).
#[derive(Debug, Clone)]
pub struct Queue {
    db: Database,
    config: QueueConfig,
    /// When set, the only material whose work this queue claims (see [`Queue::only_material`]).
    material_scope: Option<String>,
}

impl Queue {
    /// A queue over `db` with retry policy `config`, claiming every material's work.
    pub fn new(db: Database, config: QueueConfig) -> Self {
        Self { db, config, material_scope: None }
    }

    /// The same queue, but whose claims take only the work of material `id`: its plan, probe
    /// and finish jobs, simulations over it, and the failing of its jobs whose workers died.
    /// Other materials' jobs in the same database are left as they are (not claimed, not
    /// reclaimed, not failed). Reads, submissions and cancellations are not scoped. Used by
    /// `dim characterize`, whose local pool must run only the material it was given.
    pub fn only_material(&self, id: &str) -> Self {
        Self { material_scope: Some(id.to_owned()), ..self.clone() }
    }

    /// The underlying database.
    pub fn database(&self) -> &Database {
        &self.db
    }

    /// Tells idle workers, once `tx` commits, that work may have become claimable
    /// ([`crate::dialect::Dialect::announce_work`]). Called only when something was queued:
    /// on Postgres the commits that notify take turns on one database-wide lock.
    async fn announce_work(&self, tx: &mut Transaction<'_, Any>) -> Result<(), QueueError> {
        if let Some(announce) = self.db.dialect().announce_work {
            sqlx::query(announce).execute(&mut **tx).await?;
        }
        Ok(())
    }
}

fn stage_from_db(stage: i64) -> Result<u32, QueueError> {
    u32::try_from(stage).map_err(|_| QueueError::Corrupt(format!("stage {stage}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn backoff_doubles_up_to_the_cap() {
        let config =
            QueueConfig { max_attempts: 5, backoff_base_ms: 100, backoff_max_ms: 350, ..QueueConfig::default() };
        let delays: Vec<i64> = (1..=4).map(|attempt| config.backoff_ms(attempt)).collect();
        assert_eq!(delays, [100, 200, 350, 350]);
    }
}
