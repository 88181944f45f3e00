//! Shell simulations: each is run by one simulate job (the scenario its payload), claimed,
//! renewed, retried and failed like every other job; the simulation row keeps the record the
//! API shows (scenario, report, files) and points at its job, whose state, attempts and last
//! error are the simulation's.

use super::materials::content_id;
use super::model::{MaterialState, SimulationState, SimulationStatus, SimulationSubmission};
use super::Queue;
use crate::error::QueueError;
use crate::pipeline::Artifact;
use serde_json::Value;
use sqlx::any::AnyRow;
use sqlx::Row;
use std::collections::HashMap;

/// The columns of a simulation's status, its job's state, attempts and last error included.
macro_rules! select_simulations {
    ($rest:literal) => {
        concat!(
            "SELECT s.id, s.material_id, s.scenario, j.state, j.attempts, j.last_error, s.report, s.created_at, \
             s.updated_at FROM simulations s JOIN jobs j ON j.id = s.job_id ",
            $rest
        )
    };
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
    /// Stores a simulation of the (already validated, canonical) `scenario` over material
    /// `material_id`, which must be done and have every artifact the simulation reads
    /// (`inputs`, [`crate::Pipeline::simulation_inputs`]), and queues its simulate job. An
    /// identical earlier submission is returned instead.
    pub async fn submit_simulation(
        &self,
        scenario: &Value,
        material_id: &str,
        inputs: &[&'static str],
        now: i64,
    ) -> Result<SimulationSubmission, QueueError> {
        let id = content_id(&[scenario]);
        let mut tx = self.db.begin_durable().await?;
        // The material's lock: its simulations are numbered one at a time.
        if let Some(lock) = self.db.dialect().lock_material {
            sqlx::query(lock).bind(material_id).execute(&mut *tx).await?;
        }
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
        for &name in inputs {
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
        let known: i64 =
            sqlx::query_scalar("SELECT COUNT(*) FROM simulations WHERE id = $1").bind(&id).fetch_one(&mut *tx).await?;
        let created = known == 0;
        if created {
            let job_id: i64 = sqlx::query_scalar(
                "INSERT INTO jobs (material_id, kind, stage, seq, payload, state, max_attempts, max_lost_leases, \
                 available_at) SELECT $1, 'simulate', 0, COALESCE(MAX(seq) + 1, 0), $2, 'queued', $3, $4, $5 \
                 FROM jobs WHERE material_id = $1 AND kind = 'simulate' RETURNING id",
            )
            .bind(material_id)
            .bind(scenario.to_string())
            .bind(i64::from(self.config.max_attempts))
            .bind(i64::from(self.config.max_lost_leases))
            .bind(now)
            .fetch_one(&mut *tx)
            .await?;
            sqlx::query(
                "INSERT INTO simulations (id, scenario, material_id, job_id, created_at, updated_at) \
                 VALUES ($1, $2, $3, $4, $5, $5)",
            )
            .bind(&id)
            .bind(scenario.to_string())
            .bind(material_id)
            .bind(job_id)
            .bind(now)
            .execute(&mut *tx)
            .await?;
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
        let Some(row) = sqlx::query(select_simulations!("WHERE s.id = $1")).bind(id).fetch_optional(reader).await?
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
        let rows = sqlx::query(select_simulations!("ORDER BY s.created_at DESC, s.id LIMIT $1"))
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
}
