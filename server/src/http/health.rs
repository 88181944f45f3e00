//! `GET /healthz`.

use super::error::ApiError;
use super::AppState;
use axum::extract::State;
use axum::Json;
use serde_json::{json, Value};

/// `{"status": "ok"}` when the database answers.
pub async fn healthz(State(state): State<AppState>) -> Result<Json<Value>, ApiError> {
    state.queue.materials(1).await?;
    Ok(Json(json!({ "status": "ok" })))
}
