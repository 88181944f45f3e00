//! The API's one error type: `{"error": {"code", "message", "field"}}` with a status, and the
//! layer that logs the server-side causes of 5xx responses with the request they answered.

use axum::extract::Request;
use axum::http::StatusCode;
use axum::middleware::Next;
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
    /// What went wrong on the server's side (a database error): logged by [`log_causes`],
    /// never sent.
    pub cause: Option<String>,
}

/// The cause of an error response, as a response extension for [`log_causes`].
#[derive(Clone, Debug)]
struct ErrorCause(String);

impl ApiError {
    /// An error without a field.
    pub fn new(status: StatusCode, code: &'static str, message: impl Into<String>) -> Self {
        Self { status, code, message: message.into(), field: None, details: Vec::new(), cause: None }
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
            cause: None,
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
/// ([`QueueError::is_busy`]), 500 otherwise; the message stays generic and the error is the
/// cause [`log_causes`] logs.
impl From<QueueError> for ApiError {
    fn from(error: QueueError) -> Self {
        let response = if error.is_busy() {
            Self::new(StatusCode::SERVICE_UNAVAILABLE, "busy", "the database is busy; retry shortly")
        } else {
            Self::new(StatusCode::INTERNAL_SERVER_ERROR, "internal", "internal error; see the server log")
        };
        Self { cause: Some(error.to_string()), ..response }
    }
}

/// Logs the cause of every error response that has one, with the request's method and path:
/// a warning for 503 (load, not a fault), an error otherwise.
pub async fn log_causes(request: Request, next: Next) -> Response {
    let (method, path) = (request.method().clone(), request.uri().path().to_owned());
    let response = next.run(request).await;
    if let Some(ErrorCause(cause)) = response.extensions().get::<ErrorCause>() {
        let status = response.status();
        if status == StatusCode::SERVICE_UNAVAILABLE {
            tracing::warn!(%method, path, %status, "database busy: {cause}");
        } else {
            tracing::error!(%method, path, %status, "{cause}");
        }
    }
    response
}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        let mut body = json!({ "error": { "code": self.code, "message": self.message, "field": self.field } });
        if !self.details.is_empty() {
            let details: Vec<_> =
                self.details.iter().map(|d| json!({ "field": d.field, "message": d.message })).collect();
            body["error"]["details"] = json!(details);
        }
        let mut response = (self.status, Json(body)).into_response();
        if let Some(cause) = self.cause {
            response.extensions_mut().insert(ErrorCause(cause));
        }
        response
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
        assert!(other.cause.as_deref().is_some_and(|cause| cause.contains("bad row")));
        drop(holder);
        let _ = std::fs::remove_file(&path);
    }

    #[tokio::test]
    async fn a_cause_reaches_the_log_layer_and_never_the_client() {
        let response = ApiError::from(QueueError::Corrupt("row 7 of jobs".into())).into_response();
        assert_eq!(response.status(), StatusCode::INTERNAL_SERVER_ERROR);
        let cause = response.extensions().get::<ErrorCause>().map(|c| c.0.clone());
        assert!(cause.is_some_and(|c| c.contains("row 7 of jobs")));
        let body = axum::body::to_bytes(response.into_body(), 1 << 16).await.unwrap();
        let text = String::from_utf8(body.to_vec()).unwrap();
        assert!(text.contains("internal") && !text.contains("row 7"), "{text}");
        let plain = ApiError::unknown_material("m1").into_response();
        assert!(plain.extensions().get::<ErrorCause>().is_none(), "a client error has no server-side cause");
    }
}
