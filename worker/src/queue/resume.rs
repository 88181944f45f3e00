//! Resuming a failed or cancelled material when it is submitted again.
//!
//! A material's id is its content, so a resubmission names the same record. Instead of
//! returning the dead record forever, a resubmission of a failed or cancelled material
//! re-enqueues what did not finish and keeps every finished probe: finally failed jobs are
//! queued again with fresh attempts, and the newest plan job is run again. A re-plan is
//! idempotent (`completion::enqueue_stage`): probes whose payload did not change keep their
//! results, so only the probes that failed, that a cancellation removed, or that depended on
//! them run again.

use super::Queue;
use crate::error::QueueError;
use sqlx::{Any, Transaction};

impl Queue {
    /// Re-enqueues the unfinished work of material `id` if it is failed or cancelled, inside the
    /// submission's transaction; whether it did.
    pub(super) async fn resume(&self, tx: &mut Transaction<'_, Any>, id: &str, now: i64) -> Result<bool, QueueError> {
        let resumed = sqlx::query(
            "UPDATE materials SET status = 'queued', error = NULL, updated_at = $2 \
             WHERE id = $1 AND status IN ('failed', 'cancelled')",
        )
        .bind(id)
        .bind(now)
        .execute(&mut **tx)
        .await?
        .rows_affected()
            == 1;
        if !resumed {
            return Ok(false);
        }
        let lowest_failed_probe: Option<i64> = sqlx::query_scalar(
            "SELECT MIN(stage) FROM jobs WHERE material_id = $1 AND kind = 'probe' AND state = 'failed'",
        )
        .bind(id)
        .fetch_one(&mut **tx)
        .await?;
        // Later stages were planned without the failed probes' results: plan them again once
        // those probes finish (the stage transition re-creates the plan job).
        if let Some(stage) = lowest_failed_probe {
            sqlx::query("DELETE FROM jobs WHERE material_id = $1 AND kind IN ('plan', 'finish') AND stage > $2")
                .bind(id)
                .bind(stage)
                .execute(&mut **tx)
                .await?;
        }
        sqlx::query("DELETE FROM results WHERE material_id = $1 AND outcome = 'error'")
            .bind(id)
            .execute(&mut **tx)
            .await?;
        sqlx::query(
            "UPDATE jobs SET state = 'queued', attempts = 0, lost_leases = 0, available_at = $2, last_error = NULL \
             WHERE material_id = $1 AND state = 'failed'",
        )
        .bind(id)
        .bind(now)
        .execute(&mut **tx)
        .await?;
        // Re-plan the newest stage so that jobs a cancellation removed come back; with no plan
        // job left (cancelled before planning), start from stage 0.
        let replanned = sqlx::query(
            "UPDATE jobs SET state = 'queued', attempts = 0, lost_leases = 0, available_at = $2 WHERE id = \
             (SELECT id FROM jobs WHERE material_id = $1 AND kind = 'plan' ORDER BY stage DESC LIMIT 1)",
        )
        .bind(id)
        .bind(now)
        .execute(&mut **tx)
        .await?
        .rows_affected();
        if replanned == 0 {
            sqlx::query(
                "INSERT INTO jobs (material_id, kind, stage, seq, payload, state, max_attempts, max_lost_leases, available_at) \
                 VALUES ($1, 'plan', 0, 0, '{}', 'queued', $2, $4, $3)",
            )
            .bind(id)
            .bind(i64::from(self.config.max_attempts))
            .bind(now)
            .bind(i64::from(self.config.max_lost_leases))
            .execute(&mut **tx)
            .await?;
        }
        Ok(true)
    }
}
