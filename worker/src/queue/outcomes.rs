//! Reading finished probe results back for planning and finishing.

use super::Queue;
use crate::error::QueueError;
use crate::pipeline::ProbeOutcome;
use sqlx::Row;

impl Queue {
    /// The finished probes of material `id` in stages before `before_stage` (all stages when
    /// `None`), ordered by stage and sequence number.
    pub async fn outcomes(&self, id: &str, before_stage: Option<u32>) -> Result<Vec<ProbeOutcome>, QueueError> {
        let rows = sqlx::query(
            "SELECT j.payload, r.outcome, r.body FROM results r JOIN jobs j ON j.id = r.job_id \
             WHERE r.material_id = $1 AND j.stage < $2 ORDER BY j.stage, j.seq",
        )
        .bind(id)
        .bind(before_stage.map_or(i64::MAX, i64::from))
        .fetch_all(self.db.reader())
        .await?;
        rows.iter()
            .map(|row| {
                let corrupt = |e: serde_json::Error| QueueError::Corrupt(format!("probe result: {e}"));
                let job = serde_json::from_str(row.try_get("payload")?).map_err(corrupt)?;
                let body: String = row.try_get("body")?;
                let result = match row.try_get::<&str, _>("outcome")? {
                    "ok" => Ok(serde_json::from_str(&body).map_err(corrupt)?),
                    _ => Err(body),
                };
                Ok(ProbeOutcome { job, result })
            })
            .collect()
    }
}
