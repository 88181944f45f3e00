//! The HTTP API: a thin edge over the queue. Handlers parse, call the queue or the pipeline's
//! validation, and map the result; every failure is an [`error::ApiError`]. [`server`] binds
//! it, serves it beside a worker pool and stops both. [`pages`] are the HTML pages served
//! beside the API (not part of it).

pub mod artifacts;
pub mod auth;
pub mod connections;
pub mod error;
pub mod health;
pub mod json_body;
pub mod materials;
pub mod pages;
pub mod request_limits;
pub mod routes;
pub mod server;
pub mod simulations;
pub mod validation_gate;

use axum::extract::DefaultBodyLimit;
use axum::http::StatusCode;
use axum::Router;
use error::ApiError;
use std::sync::Arc;
use tower_http::trace::{DefaultMakeSpan, DefaultOnResponse, TraceLayer};
use tower_http::LatencyUnit;
use tracing::Level;
use validation_gate::ValidationGate;
use worker::{Pipeline, Queue};

/// Largest request body accepted: 8 MiB (uploaded element meshes included). Larger bodies
/// get 413 `body_too_large`.
pub const BODY_LIMIT_BYTES: usize = 8 * 1024 * 1024;

/// What the handlers share.
#[derive(Clone)]
pub struct AppState {
    pub queue: Queue,
    /// Used only to validate submissions; workers run the jobs.
    pub pipeline: Arc<dyn Pipeline>,
    /// When set, mutating routes need `Authorization: Bearer <token>`.
    pub token: Option<String>,
    /// Bounds the submissions validated at once (CPU-heavy geometry checks).
    pub validation: ValidationGate,
}

async fn unknown_route() -> ApiError {
    ApiError::new(StatusCode::NOT_FOUND, "not_found", "no such route")
}

async fn wrong_method() -> ApiError {
    ApiError::new(StatusCode::METHOD_NOT_ALLOWED, "method_not_allowed", "this route does not take that method")
}

/// The API router over `state`, built from [`routes::route_table`]: the token is checked on
/// known routes only (an unknown one is 404 either way), every request is bounded
/// ([`request_limits`]) and logged once answered (method, path, status, latency).
pub fn router(state: AppState) -> Router {
    let router =
        routes::route_table().into_iter().fold(Router::new(), |router, route| router.route(route.path, route.handler));
    let access_log = TraceLayer::new_for_http()
        .make_span_with(DefaultMakeSpan::new().level(Level::INFO))
        .on_response(DefaultOnResponse::new().level(Level::INFO).latency_unit(LatencyUnit::Micros));
    router
        .route_layer(axum::middleware::from_fn_with_state(state.clone(), auth::require_token))
        .merge(pages::router())
        .fallback(unknown_route)
        .method_not_allowed_fallback(wrong_method)
        .layer(DefaultBodyLimit::max(BODY_LIMIT_BYTES))
        .layer(axum::middleware::from_fn(request_limits::bound_request))
        .layer(axum::middleware::from_fn(error::log_causes))
        .layer(access_log)
        .with_state(state)
}
