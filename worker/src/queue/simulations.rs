//! Shell simulations: one leased job each, without stages.
//!
//! A simulation row is its own job: it is claimed, renewed, released, completed and failed
//! with the same lease rules as probe jobs (current token required, expired leases reclaimed,
//! exponential backoff, `failed` after the last attempt with the error kept).

use super::leases::{first_claimed, new_lease_token, ClaimParams};
use super::materials::content_id;
use super::model::{ClaimedSimulation, MaterialState, SimulationState, SimulationStatus, SimulationSubmission};
use super::Queue;
use crate::error::QueueError;
use crate::pipeline::Artifact;
use crate::simulation::BOUNDARY_FILES;
use serde_json::Value;
use sqlx::any::AnyRow;
use sqlx::Row;
use std::collections::HashMap;

/// Fails the simulations whose workers died on their last attempt (over material `$2` only,
/// when `$2` is not NULL).
const FAIL_EXHAUSTED: &str = "UPDATE simulations SET state = 'failed', updated_at = $1, lease_owner = NULL, \
     lease_token = NULL, lease_expires_at = NULL, \
     last_error = 'the worker running this simulation stopped responding (' || attempts || ' attempts)' \
     WHERE state = 'running' AND lease_expires_at <= $1 AND attempts >= max_attempts \
       AND ($2 IS NULL OR material_id = $2)";

fn lost(simulation: &ClaimedSimulation) -> QueueError {
    QueueError::SimulationLeaseLost { simulation_id: simulation.id.clone() }
}

fn status_from_row(row: &AnyRow, files: Vec<String>) -> Result<SimulationStatus, QueueError> {
    let report: Option<String> = row.try_get("report")?;
    let scenario: String = row.try_get("scenario")?;
    Ok(SimulationStatus {
        id: row.try_get("id")?,
        material_id: row.try_get("material_id")?,
        status: SimulationState::parse(row.try_get("state")?)?,
        attempts: u32::try_from(row.try_get::<i64, _>("attempts")?).unwrap_or(u32::MAX),
        error: row.try_get("last_error")?,
        scenario: serde_json::from_str(&scenario).map_err(|e| QueueError::Corrupt(format!("scenario: {e}")))?,
        report: report
            .map(|text| serde_json::from_str(&text).map_err(|e| QueueError::Corrupt(format!("report: {e}"))))
            .transpose()?,
        files,
        created_at: row.try_get("created_at")?,
        updated_at: row.try_get("updated_at")?,
    })
}

impl Queue {
    /// Stores a simulation of the (already validated, canonical) `scenario` over the boundaries
    /// of material `material_id`, which must be done with both boundary meshes. An identical earlier submission is
    /// returned instead.
    pub async fn submit_simulation(
        &self,
        scenario: &Value,
        material_id: &str,
        now: i64,
    ) -> Result<SimulationSubmission, QueueError> {
        let id = content_id(&[scenario]);
        let mut tx = self.db.begin_write().await?;
        let material: Option<String> = sqlx::query_scalar("SELECT status FROM materials WHERE id = $1")
            .bind(material_id)
            .fetch_optional(&mut *tx)
            .await?;
        match material.as_deref().map(MaterialState::parse).transpose()? {
            None => {
                tx.rollback().await?;
                return Ok(SimulationSubmission::UnknownMaterial);
            }
            Some(state) if state != MaterialState::Done => {
                tx.rollback().await?;
                return Ok(SimulationSubmission::MaterialNotDone(state));
            }
            Some(_) => {}
        }
        for name in BOUNDARY_FILES {
            // A count, not EXISTS: SQLite answers EXISTS with an integer, Postgres with a boolean.
            let stored: i64 = sqlx::query_scalar("SELECT COUNT(*) FROM artifacts WHERE material_id = $1 AND name = $2")
                .bind(material_id)
                .bind(name)
                .fetch_one(&mut *tx)
                .await?;
            if stored == 0 {
                tx.rollback().await?;
                return Ok(SimulationSubmission::MaterialLacksBoundary(name));
            }
        }
        let created = sqlx::query(
            "INSERT INTO simulations (id, scenario, material_id, state, max_attempts, available_at, created_at, \
             updated_at) VALUES ($1, $2, $3, 'queued', $4, $5, $5, $5) ON CONFLICT (id) DO NOTHING",
        )
        .bind(&id)
        .bind(scenario.to_string())
        .bind(material_id)
        .bind(i64::from(self.config.max_attempts))
        .bind(now)
        .execute(&mut *tx)
        .await?
        .rows_affected()
            == 1;
        if created {
            self.announce_work(&mut tx).await?;
        }
        tx.commit().await?;
        let status = self
            .simulation(&id)
            .await?
            .ok_or_else(|| QueueError::Corrupt(format!("simulation {id} vanished after its submission")))?;
        Ok(SimulationSubmission::Stored { status, created })
    }

    /// The status of simulation `id` with the names of its stored files; `None` if unknown.
    pub async fn simulation(&self, id: &str) -> Result<Option<SimulationStatus>, QueueError> {
        let reader = self.db.reader();
        let Some(row) = sqlx::query(
            "SELECT id, material_id, scenario, state, attempts, last_error, report, created_at, updated_at \
             FROM simulations WHERE id = $1",
        )
        .bind(id)
        .fetch_optional(reader)
        .await?
        else {
            return Ok(None);
        };
        let files = sqlx::query_scalar("SELECT name FROM simulation_files WHERE simulation_id = $1 ORDER BY name")
            .bind(id)
            .fetch_all(reader)
            .await?;
        status_from_row(&row, files).map(Some)
    }

    /// The newest `limit` simulations, newest first, with the names of their stored files.
    pub async fn simulations(&self, limit: u32) -> Result<Vec<SimulationStatus>, QueueError> {
        let reader = self.db.reader();
        let rows = sqlx::query(
            "SELECT id, material_id, scenario, state, attempts, last_error, report, created_at, updated_at \
             FROM simulations ORDER BY created_at DESC, id LIMIT $1",
        )
        .bind(i64::from(limit))
        .fetch_all(reader)
        .await?;
        let names = sqlx::query(
            "SELECT simulation_id, name FROM simulation_files WHERE simulation_id IN \
             (SELECT id FROM simulations ORDER BY created_at DESC, id LIMIT $1) ORDER BY name",
        )
        .bind(i64::from(limit))
        .fetch_all(reader)
        .await?;
        let mut files: HashMap<String, Vec<String>> = HashMap::new();
        for row in &names {
            files.entry(row.try_get("simulation_id")?).or_default().push(row.try_get("name")?);
        }
        rows.iter()
            .map(|row| {
                let id: String = row.try_get("id")?;
                status_from_row(row, files.remove(&id).unwrap_or_default())
            })
            .collect()
    }

    /// The stored file `name` of simulation `id`.
    pub async fn simulation_file(&self, id: &str, name: &str) -> Result<Option<Artifact>, QueueError> {
        let row = sqlx::query("SELECT content_type, body FROM simulation_files WHERE simulation_id = $1 AND name = $2")
            .bind(id)
            .bind(name)
            .fetch_optional(self.db.reader())
            .await?;
        row.map(|row| {
            Ok(Artifact {
                name: name.to_owned(),
                content_type: row.try_get("content_type")?,
                body: row.try_get("body")?,
            })
        })
        .transpose()
    }

    /// Claims one simulation for `owner` with a lease of `lease_ms`: first one whose lease
    /// expired, else the oldest ready queued one; simulations whose workers died on their
    /// last attempt are failed on the way. A queue scoped by [`Queue::only_material`] sees only
    /// simulations over its material.
    pub async fn claim_simulation(
        &self,
        owner: &str,
        lease_ms: i64,
        now: i64,
    ) -> Result<Option<ClaimedSimulation>, QueueError> {
        let token = new_lease_token(owner, now);
        let expires_at = now.saturating_add(lease_ms);
        let material = self.material_scope.as_deref();
        let params = ClaimParams { owner, token: &token, expires_at, now, material };
        let mut tx = self.db.begin_write().await?;
        sqlx::query(FAIL_EXHAUSTED).bind(now).bind(material).execute(&mut *tx).await?;
        let dialect = self.db.dialect();
        let statements = [dialect.reclaim_expired_simulation, dialect.claim_queued_simulation];
        let row = first_claimed(&mut tx, statements, &params).await?;
        tx.commit().await?;
        let Some((_, row)) = row else { return Ok(None) };
        let scenario: String = row.try_get("scenario")?;
        let attempts: i64 = row.try_get("attempts")?;
        Ok(Some(ClaimedSimulation {
            id: row.try_get("id")?,
            material_id: row.try_get("material_id")?,
            scenario: serde_json::from_str(&scenario).map_err(|e| QueueError::Corrupt(format!("scenario: {e}")))?,
            attempt: u32::try_from(attempts).map_err(|_| QueueError::Corrupt(format!("attempts {attempts}")))?,
            lease_token: token,
            lease_expires_at: expires_at,
        }))
    }

    /// Renews the lease of `simulation` until `now + lease_ms`; returns the new expiry.
    pub async fn heartbeat_simulation(
        &self,
        simulation: &ClaimedSimulation,
        lease_ms: i64,
        now: i64,
    ) -> Result<i64, QueueError> {
        let expires_at = now.saturating_add(lease_ms);
        let renewed = sqlx::query(
            "UPDATE simulations SET lease_expires_at = $1 WHERE id = $2 AND lease_token = $3 AND state = 'running'",
        )
        .bind(expires_at)
        .bind(&simulation.id)
        .bind(&simulation.lease_token)
        .execute(self.db.writer())
        .await?
        .rows_affected();
        if renewed == 1 {
            Ok(expires_at)
        } else {
            Err(lost(simulation))
        }
    }

    /// Gives `simulation` back without counting the attempt (a worker shutting down).
    pub async fn release_simulation(&self, simulation: &ClaimedSimulation) -> Result<(), QueueError> {
        let mut tx = self.db.begin_write().await?;
        let released = sqlx::query(
            "UPDATE simulations SET state = 'queued', attempts = attempts - 1, lease_owner = NULL, \
             lease_token = NULL, lease_expires_at = NULL WHERE id = $1 AND lease_token = $2 AND state = 'running'",
        )
        .bind(&simulation.id)
        .bind(&simulation.lease_token)
        .execute(&mut *tx)
        .await?
        .rows_affected();
        if released != 1 {
            tx.rollback().await?;
            return Err(lost(simulation));
        }
        self.announce_work(&mut tx).await?;
        tx.commit().await?;
        Ok(())
    }

    /// Stores the report and files of `simulation` and marks it done, if the caller still
    /// holds its lease; all in one transaction.
    pub async fn complete_simulation(
        &self,
        simulation: &ClaimedSimulation,
        report: &Value,
        files: &[Artifact],
        now: i64,
    ) -> Result<(), QueueError> {
        let mut tx = self.db.begin_write().await?;
        let taken = sqlx::query(
            "UPDATE simulations SET state = 'done', report = $1, last_error = NULL, lease_owner = NULL, \
             lease_token = NULL, lease_expires_at = NULL, updated_at = $2 \
             WHERE id = $3 AND lease_token = $4 AND state = 'running'",
        )
        .bind(report.to_string())
        .bind(now)
        .bind(&simulation.id)
        .bind(&simulation.lease_token)
        .execute(&mut *tx)
        .await?
        .rows_affected();
        if taken != 1 {
            tx.rollback().await?;
            return Err(lost(simulation));
        }
        for file in files {
            sqlx::query(
                "INSERT INTO simulation_files (simulation_id, name, content_type, body) VALUES ($1, $2, $3, $4) \
                 ON CONFLICT (simulation_id, name) DO UPDATE SET content_type = excluded.content_type, \
                 body = excluded.body",
            )
            .bind(&simulation.id)
            .bind(&file.name)
            .bind(&file.content_type)
            .bind(&file.body)
            .execute(&mut *tx)
            .await?;
        }
        tx.commit().await?;
        Ok(())
    }

    /// Records a failed attempt of `simulation`: queued again after the backoff, or failed for
    /// good with `error` kept after its last attempt.
    pub async fn fail_simulation(
        &self,
        simulation: &ClaimedSimulation,
        error: &str,
        now: i64,
    ) -> Result<(), QueueError> {
        self.record_simulation_failure(simulation, error, false, now).await
    }

    /// Fails `simulation` for good on this attempt (an error another attempt would repeat).
    pub async fn fail_simulation_finally(
        &self,
        simulation: &ClaimedSimulation,
        error: &str,
        now: i64,
    ) -> Result<(), QueueError> {
        self.record_simulation_failure(simulation, error, true, now).await
    }

    async fn record_simulation_failure(
        &self,
        simulation: &ClaimedSimulation,
        error: &str,
        last: bool,
        now: i64,
    ) -> Result<(), QueueError> {
        let retry_at = now.saturating_add(self.config.backoff_ms(simulation.attempt));
        let mut tx = self.db.begin_write().await?;
        let state: Option<String> = sqlx::query_scalar(
            "UPDATE simulations SET state = CASE WHEN $6 OR attempts >= max_attempts THEN 'failed' ELSE 'queued' END, \
             available_at = $1, last_error = $2, lease_owner = NULL, lease_token = NULL, lease_expires_at = NULL, \
             updated_at = $3 WHERE id = $4 AND lease_token = $5 AND state = 'running' RETURNING state",
        )
        .bind(retry_at)
        .bind(error)
        .bind(now)
        .bind(&simulation.id)
        .bind(&simulation.lease_token)
        .bind(last)
        .fetch_optional(&mut *tx)
        .await?;
        match state.as_deref() {
            None => {
                tx.rollback().await?;
                return Err(lost(simulation));
            }
            // Queued again, claimable once the backoff delay has passed.
            Some("queued") => self.announce_work(&mut tx).await?,
            Some(_) => {}
        }
        tx.commit().await?;
        Ok(())
    }
}
