//! The API's one error type: `{"error": {"code", "message", "field"}}` with a status.

use axum::http::StatusCode;
use axum::response::{IntoResponse, Response};
use axum::Json;
use serde_json::json;
use worker::{FieldError, QueueError};

/// An error response. `code` is a stable machine-readable word, `message` is for people,
/// `field` names the offending part of the request (a dotted JSON path, a query parameter or a
/// path segment) when there is one. `details` lists every problem when there are several.
#[derive(Debug, Clone, PartialEq)]
pub struct ApiError {
    pub status: StatusCode,
    pub code: &'static str,
    pub message: String,
    pub field: Option<String>,
    pub details: Vec<FieldError>,
}

impl ApiError {
    /// An error without a field.
    pub fn new(status: StatusCode, code: &'static str, message: impl Into<String>) -> Self {
        Self { status, code, message: message.into(), field: None, details: Vec::new() }
    }

    /// Names the offending field (at most [`MAX_FIELD_CHARS`] of its path).
    pub fn with_field(mut self, field: impl Into<String>) -> Self {
        self.field = Some(capped(field.into()));
        self
    }

    /// 404 for a material id that is not stored.
    pub fn unknown_material(id: &str) -> Self {
        Self::new(StatusCode::NOT_FOUND, "not_found", format!("no material with id {id:?}")).with_field("id")
    }

    /// 422 listing every problem the pipeline found; `field` is the first one's.
    pub fn invalid(details: Vec<FieldError>) -> Self {
        let details: Vec<FieldError> =
            details.into_iter().map(|d| FieldError::new(capped(d.field), d.message)).collect();
        let first = details.first().cloned().unwrap_or_else(|| FieldError::new("", "is invalid"));
        Self {
            status: StatusCode::UNPROCESSABLE_ENTITY,
            code: "invalid_input",
            message: format!("{}: {}", first.field, first.message),
            field: Some(first.field),
            details,
        }
    }
}

/// Longest field path an error names; a longer one (deeply nested input) is cut there and
/// ends in `…`.
pub const MAX_FIELD_CHARS: usize = 128;

fn capped(field: String) -> String {
    match field.char_indices().nth(MAX_FIELD_CHARS) {
        Some((end, _)) => format!("{}…", &field[..end]),
        None => field,
    }
}

/// Database trouble is the server's fault: 503 when the database is busy or unreachable
/// ([`QueueError::is_busy`]; a warning: load, not a fault), 500 otherwise (an error); the
/// message stays generic and the cause goes to the log.
impl From<QueueError> for ApiError {
    fn from(error: QueueError) -> Self {
        if error.is_busy() {
            tracing::warn!("database busy: {error}");
            Self::new(StatusCode::SERVICE_UNAVAILABLE, "busy", "the database is busy; retry shortly")
        } else {
            tracing::error!("queue error: {error}");
            Self::new(StatusCode::INTERNAL_SERVER_ERROR, "internal", "internal error; see the server log")
        }
    }
}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        let mut body = json!({ "error": { "code": self.code, "message": self.message, "field": self.field } });
        if !self.details.is_empty() {
            let details: Vec<_> =
                self.details.iter().map(|d| json!({ "field": d.field, "message": d.message })).collect();
            body["error"]["details"] = json!(details);
        }
        (self.status, Json(body)).into_response()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sqlx::sqlite::{SqliteConnectOptions, SqliteConnection};
    use sqlx::{Connection, Executor};
    use std::time::Duration;

    #[tokio::test]
    async fn a_locked_database_is_busy_not_internal() {
        let path = std::env::temp_dir().join(format!("dim-busy-{}.db", std::process::id()));
        let options = SqliteConnectOptions::new().filename(&path).create_if_missing(true);
        let mut holder = SqliteConnection::connect_with(&options).await.unwrap();
        holder.execute("BEGIN IMMEDIATE").await.unwrap();
        let mut waiter = SqliteConnection::connect_with(&options.busy_timeout(Duration::ZERO)).await.unwrap();
        let locked = waiter.execute("BEGIN IMMEDIATE").await.unwrap_err();
        let response = ApiError::from(QueueError::Database(locked));
        assert_eq!(response.status, StatusCode::SERVICE_UNAVAILABLE);
        let other = ApiError::from(QueueError::Corrupt("bad row".into()));
        assert_eq!(other.status, StatusCode::INTERNAL_SERVER_ERROR);
        drop(holder);
        let _ = std::fs::remove_file(&path);
    }
}
