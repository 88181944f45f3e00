//! Completing and failing leased jobs, and the stage transitions they trigger.

use super::model::{ClaimedJob, JobKind, JobOutput};
use super::Queue;
use crate::error::QueueError;
use crate::pipeline::{Artifact, SimulationOutput};
use serde_json::Value;
use sqlx::{Any, Transaction};

type Tx = Transaction<'static, Any>;

/// Enqueues the plan job of the next stage once no probe of `stage` is unfinished. The unique
/// key makes a second insert a no-op, so the transition happens once.
const PLAN_NEXT_STAGE: &str =
    "INSERT INTO jobs (material_id, kind, stage, seq, payload, state, max_attempts, max_lost_leases, available_at) \
     SELECT $1, 'plan', $2, 0, '{}', 'queued', $3, $6, $4 \
     WHERE NOT EXISTS (SELECT 1 FROM jobs WHERE material_id = $1 AND kind = 'probe' AND stage = $5 \
                       AND state IN ('queued', 'running')) \
     ON CONFLICT (material_id, kind, stage, seq) DO NOTHING";

/// Marks job `$1` done if `$2` is its current lease token; returns whether other probes of
/// its stage are still queued or running (1) or not (0). That answer is final: the material's
/// row is locked (see `Queue::begin_ending`), so the stage's other completions have committed
/// or wait, and a completion that sees others unfinished skips [`PLAN_NEXT_STAGE`].
const COMPLETE_JOB: &str = "UPDATE jobs SET state = 'done', lease_owner = NULL, lease_token = NULL, \
     lease_expires_at = NULL, last_error = NULL WHERE id = $1 AND lease_token = $2 AND state = 'running' \
     RETURNING CAST(CASE WHEN EXISTS (SELECT 1 FROM jobs AS other WHERE other.material_id = jobs.material_id \
                            AND other.kind = 'probe' AND other.stage = jobs.stage AND other.id <> jobs.id \
                            AND other.state IN ('queued', 'running')) \
                    THEN 1 ELSE 0 END AS BIGINT)";

/// Why an attempt of a job failed, which decides what follows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Cause {
    /// Something another attempt may not repeat (database trouble): retried up to
    /// `max_attempts`, then the material fails.
    Transient,
    /// The pipeline's own answer, which another attempt would repeat: final at once.
    Pipeline,
    /// The job's workers kept dying (its lost leases are exhausted): the material fails.
    Abandoned,
}

fn mismatch(job: &ClaimedJob, output: &JobOutput) -> QueueError {
    QueueError::Corrupt(format!("job {} is a {} job but was completed with {output:?}", job.id, job.kind.as_str()))
}

impl Queue {
    /// Completes `job` with `output` if the caller still holds its lease, and makes the stage
    /// transition this completion triggers, all in one transaction. A stale lease gives
    /// [`QueueError::LeaseLost`] and changes nothing.
    pub async fn complete(&self, job: &ClaimedJob, output: JobOutput, now: i64) -> Result<(), QueueError> {
        let mut tx = self.begin_ending(job).await?;
        let taken: Option<i64> =
            sqlx::query_scalar(COMPLETE_JOB).bind(job.id).bind(&job.lease_token).fetch_optional(&mut *tx).await?;
        let Some(others_unfinished) = taken else {
            tx.rollback().await?;
            return Err(QueueError::LeaseLost { job_id: job.id });
        };
        let mut done = false;
        match (job.kind, output) {
            (JobKind::Probe, JobOutput::Probe(result)) => {
                store_result(&mut tx, job, "ok", &result.to_string(), now).await?;
                if others_unfinished == 0 {
                    self.plan_next_stage(&mut tx, job, now).await?;
                }
            }
            (JobKind::Plan, JobOutput::Plan(probes)) => self.enqueue_stage(&mut tx, job, &probes, now).await?,
            (JobKind::Finish, JobOutput::Finish(artifacts)) => {
                done = store_artifacts(&mut tx, job, &artifacts, now).await?;
            }
            (JobKind::Simulate, JobOutput::Simulation(output)) => store_simulation(&mut tx, job, &output, now).await?,
            (_, output) => {
                tx.rollback().await?;
                return Err(mismatch(job, &output));
            }
        }
        tx.commit().await?;
        if done {
            tracing::info!(material = %job.material_id, "material done");
        }
        Ok(())
    }

    /// Records a failed attempt of `job` (if the caller holds its lease) for a reason another
    /// attempt may not repeat (its inputs could not be loaded): the job is queued again after
    /// the backoff delay, or, after its last attempt, failed with `error` kept, and its
    /// material fails with it (a probe that never ran is no physics result).
    pub async fn fail(&self, job: &ClaimedJob, error: &str, now: i64) -> Result<(), QueueError> {
        self.record_failure(job, error, Cause::Transient, now).await
    }

    /// Fails `job` for good on this attempt with the pipeline's answer (an error that another
    /// attempt would repeat: a solve that does not converge). A failed probe stores its error as
    /// its result and counts as finished for the stage; a failed plan or finish job fails the
    /// material.
    pub async fn fail_finally(&self, job: &ClaimedJob, error: &str, now: i64) -> Result<(), QueueError> {
        self.record_failure(job, error, Cause::Pipeline, now).await
    }

    pub(super) async fn record_failure(
        &self,
        job: &ClaimedJob,
        error: &str,
        cause: Cause,
        now: i64,
    ) -> Result<(), QueueError> {
        let retry_at = now.saturating_add(self.config.backoff_ms(job.attempt));
        let mut tx = self.begin_ending(job).await?;
        let state: Option<String> = sqlx::query_scalar(
            "UPDATE jobs SET state = CASE WHEN $5 OR attempts >= max_attempts THEN 'failed' ELSE 'queued' END, \
             available_at = $1, last_error = $2, lease_owner = NULL, lease_token = NULL, lease_expires_at = NULL \
             WHERE id = $3 AND lease_token = $4 AND state = 'running' RETURNING state",
        )
        .bind(retry_at)
        .bind(error)
        .bind(job.id)
        .bind(&job.lease_token)
        .bind(cause != Cause::Transient)
        .fetch_optional(&mut *tx)
        .await?;
        if state.is_some() && job.kind == JobKind::Simulate {
            touch_simulation(&mut tx, job, now).await?;
        }
        let mut material_failed = None;
        match state.as_deref() {
            None => {
                tx.rollback().await?;
                return Err(QueueError::LeaseLost { job_id: job.id });
            }
            // A simulation fails alone: its material stays done.
            Some("failed") if job.kind == JobKind::Simulate => {}
            Some("failed") if job.kind == JobKind::Probe && cause == Cause::Pipeline => {
                store_result(&mut tx, job, "error", error, now).await?;
                self.plan_next_stage(&mut tx, job, now).await?;
            }
            Some("failed") if job.kind == JobKind::Probe => {
                let error = format!("probe job {} (stage {}) did not run: {error}", job.id, job.stage);
                material_failed = fail_material(&mut tx, &job.material_id, &error, now).await?.then_some(error);
            }
            Some("failed") => {
                material_failed = fail_material(&mut tx, &job.material_id, error, now).await?.then(|| error.to_owned());
            }
            // Queued again, claimable once the backoff delay has passed.
            Some(_) => self.announce_work(&mut tx).await?,
        }
        tx.commit().await?;
        if let Some(error) = material_failed {
            tracing::info!(material = %job.material_id, %error, "material failed");
        }
        Ok(())
    }

    /// Begins the transaction that ends `job`, holding its material's lock
    /// ([`crate::dialect::Dialect::lock_material`]) for the jobs of the material's stages; a
    /// simulate job writes nothing of its material.
    async fn begin_ending(&self, job: &ClaimedJob) -> Result<Tx, QueueError> {
        let mut tx = self.db.begin_write().await?;
        if let (Some(lock), false) = (self.db.dialect().lock_material, job.kind == JobKind::Simulate) {
            sqlx::query(lock).bind(&job.material_id).execute(&mut *tx).await?;
        }
        Ok(tx)
    }

    async fn plan_next_stage(&self, tx: &mut Tx, job: &ClaimedJob, now: i64) -> Result<(), QueueError> {
        let planned = sqlx::query(PLAN_NEXT_STAGE)
            .bind(&job.material_id)
            .bind(i64::from(job.stage) + 1)
            .bind(i64::from(self.config.max_attempts))
            .bind(now)
            .bind(i64::from(job.stage))
            .bind(i64::from(self.config.max_lost_leases))
            .execute(&mut **tx)
            .await?
            .rows_affected();
        if planned > 0 {
            self.announce_work(tx).await?;
        }
        Ok(())
    }

    /// Enqueues the probes a plan job produced, or the finish job when there are none.
    ///
    /// Planning a stage again (a resumed material) is idempotent: a probe whose payload is
    /// unchanged keeps its state and result, a changed one is queued afresh, probes beyond the
    /// new plan are dropped, and if every probe of the stage had already finished the next
    /// stage is planned at once.
    async fn enqueue_stage(&self, tx: &mut Tx, job: &ClaimedJob, probes: &[Value], now: i64) -> Result<(), QueueError> {
        let max_attempts = i64::from(self.config.max_attempts);
        let stage = i64::from(job.stage);
        // Jobs inserted or queued afresh (a re-plan may change nothing).
        let mut queued = 0;
        if probes.is_empty() {
            queued += sqlx::query(
                "INSERT INTO jobs (material_id, kind, stage, seq, payload, state, max_attempts, max_lost_leases, available_at) \
                 VALUES ($1, 'finish', $2, 0, '{}', 'queued', $3, $5, $4) \
                 ON CONFLICT (material_id, kind, stage, seq) DO NOTHING",
            )
            .bind(&job.material_id)
            .bind(stage)
            .bind(max_attempts)
            .bind(now)
            .bind(i64::from(self.config.max_lost_leases))
            .execute(&mut **tx)
            .await?
            .rows_affected();
        }
        for (seq, probe) in probes.iter().enumerate() {
            queued += sqlx::query(
                "INSERT INTO jobs (material_id, kind, stage, seq, payload, state, max_attempts, max_lost_leases, available_at) \
                 VALUES ($1, 'probe', $2, $3, $4, 'queued', $5, $7, $6) \
                 ON CONFLICT (material_id, kind, stage, seq) DO UPDATE SET payload = excluded.payload, \
                 state = 'queued', attempts = 0, lost_leases = 0, available_at = excluded.available_at, last_error = NULL, \
                 lease_owner = NULL, lease_token = NULL, lease_expires_at = NULL \
                 WHERE jobs.payload <> excluded.payload",
            )
            .bind(&job.material_id)
            .bind(stage)
            .bind(i64::try_from(seq).unwrap_or(i64::MAX))
            .bind(probe.to_string())
            .bind(max_attempts)
            .bind(now)
            .bind(i64::from(self.config.max_lost_leases))
            .execute(&mut **tx)
            .await?
            .rows_affected();
        }
        if queued > 0 {
            self.announce_work(tx).await?;
        }
        if !probes.is_empty() {
            // A queued probe has no result: drop those of probes requeued above.
            sqlx::query(
                "DELETE FROM results WHERE job_id IN (SELECT id FROM jobs WHERE material_id = $1 \
                 AND kind = 'probe' AND stage = $2 AND state = 'queued')",
            )
            .bind(&job.material_id)
            .bind(stage)
            .execute(&mut **tx)
            .await?;
            // Results go with their jobs (ON DELETE CASCADE).
            sqlx::query("DELETE FROM jobs WHERE material_id = $1 AND kind = 'probe' AND stage = $2 AND seq >= $3")
                .bind(&job.material_id)
                .bind(stage)
                .bind(i64::try_from(probes.len()).unwrap_or(i64::MAX))
                .execute(&mut **tx)
                .await?;
            self.plan_next_stage(tx, job, now).await?;
        }
        sqlx::query("UPDATE materials SET stage = $2, updated_at = $3 WHERE id = $1 AND status = 'running'")
            .bind(&job.material_id)
            .bind(stage)
            .bind(now)
            .execute(&mut **tx)
            .await?;
        Ok(())
    }
}

/// Stores a probe's result once: a repeated write for the same job is ignored.
async fn store_result(tx: &mut Tx, job: &ClaimedJob, outcome: &str, body: &str, now: i64) -> Result<(), QueueError> {
    sqlx::query(
        "INSERT INTO results (job_id, material_id, outcome, body, created_at) VALUES ($1, $2, $3, $4, $5) \
         ON CONFLICT (job_id) DO NOTHING",
    )
    .bind(job.id)
    .bind(&job.material_id)
    .bind(outcome)
    .bind(body)
    .bind(now)
    .execute(&mut **tx)
    .await?;
    Ok(())
}

/// Stores the artifacts and marks the material done (only from running, or from queued when
/// every claim's marking it running failed (see `leases`); a cancelled material stays
/// cancelled); whether its status changed.
async fn store_artifacts(tx: &mut Tx, job: &ClaimedJob, artifacts: &[Artifact], now: i64) -> Result<bool, QueueError> {
    for artifact in artifacts {
        sqlx::query(
            "INSERT INTO artifacts (material_id, name, content_type, body) VALUES ($1, $2, $3, $4) \
             ON CONFLICT (material_id, name) DO UPDATE SET content_type = excluded.content_type, body = excluded.body",
        )
        .bind(&job.material_id)
        .bind(&artifact.name)
        .bind(&artifact.content_type)
        .bind(&artifact.body)
        .execute(&mut **tx)
        .await?;
    }
    let done = sqlx::query(
        "UPDATE materials SET status = 'done', error = NULL, updated_at = $2 \
         WHERE id = $1 AND status IN ('queued', 'running')",
    )
    .bind(&job.material_id)
    .bind(now)
    .execute(&mut **tx)
    .await?
    .rows_affected()
        == 1;
    Ok(done)
}

/// Marks a material failed with `error` and drops its queued jobs; whether its status changed.
async fn fail_material(tx: &mut Tx, material_id: &str, error: &str, now: i64) -> Result<bool, QueueError> {
    let failed = sqlx::query(
        "UPDATE materials SET status = 'failed', error = $2, updated_at = $3 \
         WHERE id = $1 AND status IN ('queued', 'running')",
    )
    .bind(material_id)
    .bind(error)
    .bind(now)
    .execute(&mut **tx)
    .await?
    .rows_affected()
        == 1;
    sqlx::query("DELETE FROM jobs WHERE material_id = $1 AND state = 'queued'")
        .bind(material_id)
        .execute(&mut **tx)
        .await?;
    Ok(failed)
}

/// Stores the report and files of the simulation that `job` (a simulate job) ran.
async fn store_simulation(
    tx: &mut Tx,
    job: &ClaimedJob,
    output: &SimulationOutput,
    now: i64,
) -> Result<(), QueueError> {
    sqlx::query("UPDATE simulations SET report = $1, updated_at = $2 WHERE job_id = $3")
        .bind(output.report.to_string())
        .bind(now)
        .bind(job.id)
        .execute(&mut **tx)
        .await?;
    for file in &output.files {
        sqlx::query(
            "INSERT INTO simulation_files (simulation_id, name, content_type, body) \
             SELECT id, $2, $3, $4 FROM simulations WHERE job_id = $1 \
             ON CONFLICT (simulation_id, name) DO UPDATE SET content_type = excluded.content_type, body = excluded.body",
        )
        .bind(job.id)
        .bind(&file.name)
        .bind(&file.content_type)
        .bind(&file.body)
        .execute(&mut **tx)
        .await?;
    }
    Ok(())
}

/// Records that the simulation of `job` (a simulate job) ended an attempt at `now`.
async fn touch_simulation(tx: &mut Tx, job: &ClaimedJob, now: i64) -> Result<(), QueueError> {
    sqlx::query("UPDATE simulations SET updated_at = $1 WHERE job_id = $2")
        .bind(now)
        .bind(job.id)
        .execute(&mut **tx)
        .await?;
    Ok(())
}
