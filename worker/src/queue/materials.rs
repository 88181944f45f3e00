//! Submitting, reading and cancelling materials, and reading their artifacts.

use super::model::{
    CancelOutcome, MaterialState, MaterialStatus, ProbeError, Progress, StoredArtifact, Submitted, PROBE_ERRORS_SHOWN,
};
use super::{stage_from_db, Queue};
use crate::error::QueueError;
use serde_json::Value;
use sha2::{Digest, Sha256};
use sqlx::any::AnyRow;
use sqlx::Row;
use std::collections::HashMap;
use std::fmt::Write as _;

/// The id of a stored document: the first 32 hex digits of SHA-256 over the canonical JSON of
/// `documents`, newline-separated. `serde_json` keeps object keys sorted, so equal documents
/// serialize to equal text.
pub fn content_id(documents: &[&Value]) -> String {
    let mut hasher = Sha256::new();
    for (k, document) in documents.iter().enumerate() {
        if k > 0 {
            hasher.update(b"\n");
        }
        hasher.update(document.to_string().as_bytes());
    }
    let digest = hasher.finalize();
    digest.iter().take(16).fold(String::new(), |mut hex, byte| {
        let _ = write!(hex, "{byte:02x}");
        hex
    })
}

/// A material's id: the [`content_id`] of its canonical spec and sampling.
pub fn material_id(spec: &Value, sampling: &Value) -> String {
    content_id(&[spec, sampling])
}

fn parse_json(text: &str, what: &str) -> Result<Value, QueueError> {
    serde_json::from_str(text).map_err(|e| QueueError::Corrupt(format!("{what}: {e}")))
}

fn material_from_row(row: &AnyRow, progress: Progress) -> Result<MaterialStatus, QueueError> {
    Ok(MaterialStatus {
        id: row.try_get("id")?,
        name: row.try_get("name")?,
        status: MaterialState::parse(row.try_get("status")?)?,
        stage: stage_from_db(row.try_get("stage")?)?,
        progress,
        error: row.try_get("error")?,
        sampling: parse_json(row.try_get("sampling")?, "sampling")?,
        probe_errors: Vec::new(),
        created_at: row.try_get("created_at")?,
        updated_at: row.try_get("updated_at")?,
    })
}

fn add_count(progress: &mut Progress, state: &str, count: i64) -> Result<(), QueueError> {
    let count = u64::try_from(count).unwrap_or(0);
    match state {
        "queued" => progress.queued += count,
        "running" => progress.running += count,
        "done" => progress.done += count,
        "failed" => progress.failed += count,
        other => return Err(QueueError::Corrupt(format!("job state {other:?}"))),
    }
    progress.total += count;
    Ok(())
}

impl Queue {
    /// Stores a material (its spec and sampling already validated and canonical) and enqueues
    /// its first plan job. An identical earlier submission is returned instead, resumed first
    /// if it had failed or was cancelled (see [`super::resume`]).
    pub async fn submit(&self, spec: &Value, sampling: &Value, now: i64) -> Result<Submitted, QueueError> {
        let id = material_id(spec, sampling);
        let mut tx = self.db.begin_durable().await?;
        let inserted = sqlx::query(
            "INSERT INTO materials (id, spec, sampling, status, stage, created_at, updated_at) \
             VALUES ($1, $2, $3, 'queued', 0, $4, $4) ON CONFLICT (id) DO NOTHING",
        )
        .bind(&id)
        .bind(spec.to_string())
        .bind(sampling.to_string())
        .bind(now)
        .execute(&mut *tx)
        .await?
        .rows_affected()
            == 1;
        if inserted {
            sqlx::query(
                "INSERT INTO jobs (material_id, kind, stage, seq, payload, state, max_attempts, max_lost_leases, available_at) \
                 VALUES ($1, 'plan', 0, 0, '{}', 'queued', $2, $4, $3)",
            )
            .bind(&id)
            .bind(i64::from(self.config.max_attempts))
            .bind(now)
            .bind(i64::from(self.config.max_lost_leases))
            .execute(&mut *tx)
            .await?;
        }
        let resumed = !inserted && self.resume(&mut tx, &id, now).await?;
        if inserted || resumed {
            self.announce_work(&mut tx).await?;
        }
        tx.commit().await?;
        if inserted || resumed {
            tracing::info!(material = %id, resumed, "material queued");
        }
        let material = self
            .material(&id)
            .await?
            .ok_or_else(|| QueueError::Corrupt(format!("material {id} vanished after its submission")))?;
        Ok(Submitted { material, created: inserted, resumed })
    }

    /// The status of material `id`, with its first failed probes; `None` if unknown.
    pub async fn material(&self, id: &str) -> Result<Option<MaterialStatus>, QueueError> {
        let reader = self.db.reader();
        let Some(row) = sqlx::query(self.db.dialect().material_by_id).bind(id).fetch_optional(reader).await? else {
            return Ok(None);
        };
        let mut progress = Progress::default();
        let counts = sqlx::query(
            "SELECT state, COUNT(*) AS n FROM jobs WHERE material_id = $1 AND kind = 'probe' GROUP BY state",
        )
        .bind(id)
        .fetch_all(reader)
        .await?;
        for count in &counts {
            add_count(&mut progress, count.try_get("state")?, count.try_get("n")?)?;
        }
        let mut material = material_from_row(&row, progress)?;
        let failures = sqlx::query(
            "SELECT j.payload, r.body FROM results r JOIN jobs j ON j.id = r.job_id \
             WHERE r.material_id = $1 AND r.outcome = 'error' ORDER BY j.stage, j.seq LIMIT $2",
        )
        .bind(id)
        .bind(PROBE_ERRORS_SHOWN)
        .fetch_all(reader)
        .await?;
        for failure in &failures {
            material.probe_errors.push(ProbeError {
                job: parse_json(failure.try_get("payload")?, "job payload")?,
                error: failure.try_get("body")?,
            });
        }
        Ok(Some(material))
    }

    /// Only the status of material `id` (one indexed lookup); `None` if unknown.
    pub async fn status(&self, id: &str) -> Result<Option<MaterialState>, QueueError> {
        let status: Option<String> = sqlx::query_scalar("SELECT status FROM materials WHERE id = $1")
            .bind(id)
            .fetch_optional(self.db.reader())
            .await?;
        status.as_deref().map(MaterialState::parse).transpose()
    }

    /// The status and canonical sampling of material `id` (one indexed lookup, without the
    /// spec); `None` if unknown.
    pub async fn status_and_sampling(&self, id: &str) -> Result<Option<(MaterialState, Value)>, QueueError> {
        let row = sqlx::query("SELECT status, sampling FROM materials WHERE id = $1")
            .bind(id)
            .fetch_optional(self.db.reader())
            .await?;
        row.map(|row| {
            Ok((MaterialState::parse(row.try_get("status")?)?, parse_json(row.try_get("sampling")?, "sampling")?))
        })
        .transpose()
    }

    /// The newest `limit` materials, newest first, without their probe errors.
    pub async fn materials(&self, limit: u32) -> Result<Vec<MaterialStatus>, QueueError> {
        let reader = self.db.reader();
        let rows = sqlx::query(self.db.dialect().newest_materials).bind(i64::from(limit)).fetch_all(reader).await?;
        let counts = sqlx::query(
            "SELECT material_id, state, COUNT(*) AS n FROM jobs WHERE kind = 'probe' AND material_id IN \
             (SELECT id FROM materials ORDER BY created_at DESC, id LIMIT $1) GROUP BY material_id, state",
        )
        .bind(i64::from(limit))
        .fetch_all(reader)
        .await?;
        let mut progress: HashMap<String, Progress> = HashMap::new();
        for count in &counts {
            let entry = progress.entry(count.try_get("material_id")?).or_default();
            add_count(entry, count.try_get("state")?, count.try_get("n")?)?;
        }
        rows.iter()
            .map(|row| {
                let id: String = row.try_get("id")?;
                material_from_row(row, progress.get(&id).copied().unwrap_or_default())
            })
            .collect()
    }

    /// Cancels material `id`: its queued jobs are removed, its running ones abandoned (their
    /// completion will be refused). Cancelling twice is harmless.
    pub async fn cancel(&self, id: &str, now: i64) -> Result<CancelOutcome, QueueError> {
        let mut tx = self.db.begin_durable().await?;
        let cancelled = sqlx::query(
            "UPDATE materials SET status = 'cancelled', updated_at = $2 \
             WHERE id = $1 AND status IN ('queued', 'running')",
        )
        .bind(id)
        .bind(now)
        .execute(&mut *tx)
        .await?
        .rows_affected()
            == 1;
        if cancelled {
            sqlx::query("DELETE FROM jobs WHERE material_id = $1 AND state IN ('queued', 'running')")
                .bind(id)
                .execute(&mut *tx)
                .await?;
        }
        tx.commit().await?;
        if cancelled {
            tracing::info!(material = %id, "material cancelled");
        }
        Ok(match self.material(id).await? {
            None => CancelOutcome::NotFound,
            Some(material) if material.status == MaterialState::Cancelled => CancelOutcome::Cancelled(material),
            Some(material) => CancelOutcome::Finished(material),
        })
    }

    /// Removes material `id` if it is done, failed or cancelled, with everything stored for it
    /// (jobs, results, artifacts, simulations over it); whether it did. A material still
    /// queued or running is left alone (cancel it first).
    pub async fn delete_finished(&self, id: &str) -> Result<bool, QueueError> {
        let mut tx = self.db.begin_durable().await?;
        let deleted = sqlx::query("DELETE FROM materials WHERE id = $1 AND status IN ('done', 'failed', 'cancelled')")
            .bind(id)
            .execute(&mut *tx)
            .await?
            .rows_affected()
            == 1;
        tx.commit().await?;
        if deleted {
            tracing::info!(material = %id, "material deleted");
        }
        Ok(deleted)
    }

    /// The canonical spec and sampling of material `id`.
    pub async fn inputs(&self, id: &str) -> Result<Option<(Value, Value)>, QueueError> {
        let row = sqlx::query("SELECT spec, sampling FROM materials WHERE id = $1")
            .bind(id)
            .fetch_optional(self.db.reader())
            .await?;
        row.map(|row| {
            Ok((parse_json(row.try_get("spec")?, "spec")?, parse_json(row.try_get("sampling")?, "sampling")?))
        })
        .transpose()
    }

    /// The artifact `name` of material `id`, if stored.
    pub async fn artifact(&self, id: &str, name: &str) -> Result<Option<StoredArtifact>, QueueError> {
        let row = sqlx::query("SELECT content_type, body FROM artifacts WHERE material_id = $1 AND name = $2")
            .bind(id)
            .bind(name)
            .fetch_optional(self.db.reader())
            .await?;
        row.map(|row| Ok(StoredArtifact { content_type: row.try_get("content_type")?, body: row.try_get("body")? }))
            .transpose()
    }

    /// Names of the stored artifacts of material `id`, sorted.
    pub async fn artifact_names(&self, id: &str) -> Result<Vec<String>, QueueError> {
        let rows = sqlx::query("SELECT name FROM artifacts WHERE material_id = $1 ORDER BY name")
            .bind(id)
            .fetch_all(self.db.reader())
            .await?;
        rows.iter().map(|row| Ok(row.try_get("name")?)).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn id_ignores_key_order_and_depends_on_content() {
        let a = material_id(&json!({"a": 1, "b": 2}), &json!({"jobs": 1}));
        let b = material_id(&serde_json::from_str(r#"{"b":2,"a":1}"#).unwrap(), &json!({"jobs": 1}));
        let c = material_id(&json!({"a": 1, "b": 2}), &json!({"jobs": 2}));
        assert_eq!(a, b);
        assert_ne!(a, c);
        assert_eq!(a.len(), 32);
    }
}
