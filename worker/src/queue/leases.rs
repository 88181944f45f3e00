//! Claiming jobs under a lease, renewing and releasing leases, and failing the materials of
//! jobs whose workers keep dying.
//!
//! A reclaimed lease is not a failed attempt: it counts in `lost_leases`, against the job's own
//! budget (`max_lost_leases`), and each reclaim is logged as a warning.

use super::completion::Cause;
use super::model::{ClaimedJob, JobKind};
use super::{stage_from_db, Queue};
use crate::error::QueueError;
use sqlx::any::AnyRow;
use sqlx::AnyPool;
use sqlx::Row;
use std::sync::atomic::{AtomicU64, Ordering};

/// Claims made by this process, to make lease tokens unique.
static CLAIMS: AtomicU64 = AtomicU64::new(0);

fn new_lease_token(owner: &str, now: i64) -> String {
    let claim = CLAIMS.fetch_add(1, Ordering::Relaxed);
    format!("{owner}/{now:x}/{claim:x}")
}

/// The parameters every claim statement binds: `$1` owner, `$2` lease token, `$3` lease
/// expiry, `$4` now, `$5` the material the claim is limited to (NULL for any).
struct ClaimParams<'a> {
    pub owner: &'a str,
    pub token: &'a str,
    pub expires_at: i64,
    pub now: i64,
    pub material: Option<&'a str>,
}

/// Runs claim `statements` (each binding [`ClaimParams`] and returning the claimed row) in
/// order, each a transaction of its own (one statement claims atomically, and a statement
/// that claims nothing writes nothing); the first row claimed, if any, with the index of the
/// statement that claimed it.
async fn first_claimed(
    writer: &AnyPool,
    statements: &[&'static str],
    params: &ClaimParams<'_>,
) -> Result<Option<(usize, AnyRow)>, QueueError> {
    for (index, &statement) in statements.iter().enumerate() {
        let row = sqlx::query(statement)
            .bind(params.owner)
            .bind(params.token)
            .bind(params.expires_at)
            .bind(params.now)
            .bind(params.material)
            .fetch_optional(writer)
            .await?;
        if let Some(row) = row {
            return Ok(Some((index, row)));
        }
    }
    Ok(None)
}

fn claimed_from_row(row: &AnyRow, lease_token: String, lease_expires_at: i64) -> Result<ClaimedJob, QueueError> {
    let payload: String = row.try_get("payload")?;
    let attempts: i64 = row.try_get("attempts")?;
    let lost_leases: i64 = row.try_get("lost_leases")?;
    Ok(ClaimedJob {
        id: row.try_get("id")?,
        material_id: row.try_get("material_id")?,
        kind: JobKind::parse(row.try_get("kind")?)?,
        stage: stage_from_db(row.try_get("stage")?)?,
        payload: serde_json::from_str(&payload).map_err(|e| QueueError::Corrupt(format!("job payload: {e}")))?,
        attempt: u32::try_from(attempts).map_err(|_| QueueError::Corrupt(format!("attempts {attempts}")))?,
        lost_leases: u32::try_from(lost_leases)
            .map_err(|_| QueueError::Corrupt(format!("lost leases {lost_leases}")))?,
        lease_token,
        lease_expires_at,
    })
}

impl Queue {
    /// Claims one job for `owner` (a name unique to the worker thread) with a lease of
    /// `lease_ms` milliseconds: first a job whose lease expired, else the oldest ready queued
    /// job (of the scoped material only, see [`Queue::only_material`]). One atomic
    /// `UPDATE … RETURNING` sets owner, token and expiry. `None` when there is nothing to do.
    pub async fn claim(&self, owner: &str, lease_ms: i64, now: i64) -> Result<Option<ClaimedJob>, QueueError> {
        let dialect = self.db.dialect();
        self.claim_first(&[dialect.reclaim_expired, dialect.claim_queued], owner, lease_ms, now).await
    }

    /// [`Queue::claim`], but a ready simulate job before any other queued job: a slot that
    /// prefers simulations stays free for them during a long characterization.
    pub async fn claim_preferring_simulations(
        &self,
        owner: &str,
        lease_ms: i64,
        now: i64,
    ) -> Result<Option<ClaimedJob>, QueueError> {
        let dialect = self.db.dialect();
        let statements = [dialect.reclaim_expired, dialect.claim_queued_simulation, dialect.claim_queued];
        self.claim_first(&statements, owner, lease_ms, now).await
    }

    /// Claims with the first of `statements` that finds a job; the first statement is the
    /// reclaim of an expired lease.
    async fn claim_first(
        &self,
        statements: &[&'static str],
        owner: &str,
        lease_ms: i64,
        now: i64,
    ) -> Result<Option<ClaimedJob>, QueueError> {
        let token = new_lease_token(owner, now);
        let expires_at = now.saturating_add(lease_ms);
        let params = ClaimParams { owner, token: &token, expires_at, now, material: self.material_scope.as_deref() };
        let Some((statement, row)) = first_claimed(self.db.writer(), statements, &params).await? else {
            return Ok(None);
        };
        let reclaimed = statement == 0;
        let job = claimed_from_row(&row, token, expires_at)?;
        // Marking the material running is its own statement, after the claim's commit, and only
        // at its first claims: every transaction that locks a material and its jobs locks the
        // material first (see `super` on lock order), and a claim that held its job's row while
        // waiting for the material would deadlock with a cancellation. (Reading its status in
        // the claim locks nothing.)
        let status: Option<String> = row.try_get("material_status")?;
        if status.as_deref() == Some("queued") {
            self.mark_running(&job.material_id, now).await;
        }
        if reclaimed {
            tracing::warn!(
                job = job.id,
                material = %job.material_id,
                kind = job.kind.as_str(),
                stage = job.stage,
                lost_leases = job.lost_leases,
                "reclaimed a job whose lease expired (its worker died or stalled)"
            );
        }
        Ok(Some(job))
    }

    /// Marks material `id` running if it is still queued. The job is claimed already, so a
    /// failure (the database gone after the claim's commit) is only logged: returning it would
    /// strand the job under a lease its worker never learnt of. The material's next claim marks
    /// it instead, and its finish job marks it done from queued too.
    async fn mark_running(&self, id: &str, now: i64) {
        let marked =
            sqlx::query("UPDATE materials SET status = 'running', updated_at = $2 WHERE id = $1 AND status = 'queued'")
                .bind(id)
                .bind(now)
                .execute(self.db.writer())
                .await;
        match marked.map(|done| done.rows_affected()) {
            Ok(1) => tracing::info!(material = %id, "material running"),
            Ok(_) => {}
            Err(error) => {
                tracing::warn!(material = %id, "could not mark the material running (its next claim will): {error}")
            }
        }
    }

    /// Renews the lease of `job` until `now + lease_ms`; returns the new expiry, or
    /// [`QueueError::LeaseLost`] when the lease is no longer this worker's.
    pub async fn heartbeat(&self, job: &ClaimedJob, lease_ms: i64, now: i64) -> Result<i64, QueueError> {
        let expires_at = now.saturating_add(lease_ms);
        let renewed = sqlx::query(
            "UPDATE jobs SET lease_expires_at = $1 WHERE id = $2 AND lease_token = $3 AND state = 'running'",
        )
        .bind(expires_at)
        .bind(job.id)
        .bind(&job.lease_token)
        .execute(self.db.writer())
        .await?
        .rows_affected();
        if renewed == 1 {
            Ok(expires_at)
        } else {
            Err(QueueError::LeaseLost { job_id: job.id })
        }
    }

    /// Gives `job` back without counting the attempt (a worker shutting down).
    pub async fn release(&self, job: &ClaimedJob) -> Result<(), QueueError> {
        let mut tx = self.db.begin_write().await?;
        let released = sqlx::query(
            "UPDATE jobs SET state = 'queued', attempts = attempts - 1, lease_owner = NULL, \
             lease_token = NULL, lease_expires_at = NULL WHERE id = $1 AND lease_token = $2 AND state = 'running'",
        )
        .bind(job.id)
        .bind(&job.lease_token)
        .execute(&mut *tx)
        .await?
        .rows_affected();
        if released != 1 {
            tx.rollback().await?;
            return Err(QueueError::LeaseLost { job_id: job.id });
        }
        self.announce_work(&mut tx).await?;
        tx.commit().await?;
        Ok(())
    }

    /// Fails every job (of the scoped material only, see [`Queue::only_material`]) whose lease
    /// expired once more after its last allowed lost lease, with the material of a plan, probe
    /// or finish job (a simulation fails alone): its workers kept dying, which says nothing
    /// about its physics, so no probe result is stored and the material (resumable by
    /// resubmitting it) is never `done` without it. Returns how many jobs it failed.
    pub async fn fail_exhausted_leases(&self, now: i64) -> Result<usize, QueueError> {
        let rows = sqlx::query(
            "SELECT id, material_id, kind, stage, payload, attempts, lost_leases, lease_token FROM jobs \
             WHERE state = 'running' AND lease_expires_at <= $1 AND lost_leases >= max_lost_leases \
               AND ($2 IS NULL OR material_id = $2)",
        )
        .bind(now)
        .bind(self.material_scope.as_deref())
        .fetch_all(self.db.writer())
        .await?;
        let mut failed = 0;
        for row in &rows {
            let job = claimed_from_row(row, row.try_get("lease_token")?, now)?;
            let error = format!(
                "the workers running this job stopped responding ({} lost leases)",
                job.lost_leases.saturating_add(1)
            );
            match self.record_failure(&job, &error, Cause::Abandoned, now).await {
                Ok(()) => failed += 1,
                Err(QueueError::LeaseLost { .. }) => {}
                Err(other) => return Err(other),
            }
        }
        Ok(failed)
    }
}
