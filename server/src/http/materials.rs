//! Submitting, listing, showing and cancelling materials.

use super::error::ApiError;
use super::json_body::JsonBody;
use super::AppState;
use axum::extract::{Path, Query, State};
use axum::http::{header, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::Json;
use serde::Deserialize;
use serde_json::{json, Value};
use std::collections::HashMap;
use worker::queue::{CancelOutcome, MaterialStatus};
use worker::time::now_millis;
use worker::Pipeline;

/// Default and largest page of `GET /v1/materials` and `GET /v1/simulations`.
pub const DEFAULT_LIST_LIMIT: u32 = 100;
pub const MAX_LIST_LIMIT: u32 = 1_000;

/// `POST /v1/materials` body: a material spec (as `dim validate` takes it) and the sampling
/// resolution (pipeline defaults when omitted).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SubmitRequest {
    pub spec: Value,
    #[serde(default)]
    pub sampling: Option<Value>,
}

/// The status URL of material `id`.
pub fn material_url(id: &str) -> String {
    format!("/v1/materials/{id}")
}

/// The spaces whose boundaries `pipeline` builds for a material of canonical `sampling`.
/// A stored sampling the pipeline cannot read is the server's fault (500).
pub fn sampled_spaces(pipeline: &dyn Pipeline, sampling: &Value) -> Result<Vec<&'static str>, ApiError> {
    pipeline.boundary_spaces(sampling).map_err(|error| {
        tracing::error!("stored sampling {sampling} unreadable: {error}");
        ApiError::new(StatusCode::INTERNAL_SERVER_ERROR, "internal", "internal error; see the server log")
    })
}

/// A material's status with the URLs of its results: `self`, `limits`, `limits_svg`, and
/// one link per boundary its sampling produces (`stretch`, `bend`), none for a space it
/// was not sampled in.
pub fn view(material: &MaterialStatus, pipeline: &dyn Pipeline) -> Result<Value, ApiError> {
    let base = material_url(&material.id);
    let mut links = json!({
        "self": base,
        "limits": format!("{base}/limits"),
        "limits_svg": format!("{base}/limits.svg"),
    });
    for space in sampled_spaces(pipeline, &material.sampling)? {
        links[space] = json!(format!("{base}/boundaries/{space}"));
    }
    let mut body = json!(material);
    body["links"] = links;
    Ok(body)
}

/// Validates spec and sampling with the pipeline through the validation gate (a blocking
/// thread, a bounded number at once: checks such as interpenetration of the rest state are
/// real geometry work) and returns both canonical. 503 `busy` when the gate stays full.
async fn validate(state: &AppState, request: SubmitRequest) -> Result<(Value, Value), ApiError> {
    let pipeline = state.pipeline.clone();
    let sampling = request.sampling.unwrap_or_else(|| json!({}));
    let spec = request.spec;
    let checked =
        state.validation.run(move || (pipeline.validate(&spec), pipeline.validate_sampling(&sampling))).await?;
    match checked {
        (Ok(spec), Ok(sampling)) => Ok((spec, sampling)),
        (spec, sampling) => {
            let mut problems: Vec<_> = spec
                .err()
                .unwrap_or_default()
                .into_iter()
                .map(|p| worker::FieldError::new(join("spec", &p.field), p.message))
                .collect();
            problems.extend(
                sampling
                    .err()
                    .unwrap_or_default()
                    .into_iter()
                    .map(|p| worker::FieldError::new(join("sampling", &p.field), p.message)),
            );
            Err(ApiError::invalid(problems))
        }
    }
}

/// `prefix.field`, or `prefix` alone for a problem with the whole document.
fn join(prefix: &str, field: &str) -> String {
    if field.is_empty() {
        prefix.to_owned()
    } else {
        format!("{prefix}.{field}")
    }
}

/// `POST /v1/materials`: 202 with the new (or resumed: failed or cancelled before) material,
/// or 200 with an identical earlier one; `Location` is its status URL either way.
pub async fn submit(
    State(state): State<AppState>,
    JsonBody(request): JsonBody<SubmitRequest>,
) -> Result<Response, ApiError> {
    let (spec, sampling) = validate(&state, request).await?;
    let submitted = state.queue.submit(&spec, &sampling, now_millis()).await?;
    let status = if submitted.created || submitted.resumed { StatusCode::ACCEPTED } else { StatusCode::OK };
    let location = material_url(&submitted.material.id);
    let body = view(&submitted.material, state.pipeline.as_ref())?;
    Ok((status, [(header::LOCATION, location)], Json(body)).into_response())
}

/// The `limit` of a listing (`?limit=N`, 1 to [`MAX_LIST_LIMIT`], default
/// [`DEFAULT_LIST_LIMIT`]); 400 for any other parameter or a bad number.
pub fn list_limit(params: &HashMap<String, String>) -> Result<u32, ApiError> {
    if let Some(unknown) = params.keys().find(|key| key.as_str() != "limit") {
        return Err(ApiError::new(
            StatusCode::BAD_REQUEST,
            "unknown_parameter",
            format!("unknown query parameter {unknown:?}"),
        )
        .with_field(unknown.clone()));
    }
    match params.get("limit") {
        None => Ok(DEFAULT_LIST_LIMIT),
        Some(text) => text.parse::<u32>().ok().filter(|n| (1..=MAX_LIST_LIMIT).contains(n)).ok_or_else(|| {
            ApiError::new(
                StatusCode::BAD_REQUEST,
                "invalid_parameter",
                format!("limit must be an integer from 1 to {MAX_LIST_LIMIT}"),
            )
            .with_field("limit")
        }),
    }
}

/// `GET /v1/materials?limit=N`: the newest materials first.
pub async fn list(
    State(state): State<AppState>,
    Query(params): Query<HashMap<String, String>>,
) -> Result<Json<Value>, ApiError> {
    let limit = list_limit(&params)?;
    let materials = state.queue.materials(limit).await?;
    let views = materials.iter().map(|m| view(m, state.pipeline.as_ref())).collect::<Result<Vec<_>, _>>()?;
    Ok(Json(json!({ "materials": views })))
}

/// `GET /v1/materials/{id}`.
pub async fn show(State(state): State<AppState>, Path(id): Path<String>) -> Result<Json<Value>, ApiError> {
    let material = state.queue.material(&id).await?.ok_or_else(|| ApiError::unknown_material(&id))?;
    Ok(Json(view(&material, state.pipeline.as_ref())?))
}

/// `GET /v1/materials/{id}/spec`: the canonical spec it was submitted with.
pub async fn spec(State(state): State<AppState>, Path(id): Path<String>) -> Result<Json<Value>, ApiError> {
    let (spec, _) = state.queue.inputs(&id).await?.ok_or_else(|| ApiError::unknown_material(&id))?;
    Ok(Json(spec))
}

/// `DELETE /v1/materials/{id}`: removes a done, failed or cancelled material with its results
/// and files (204); cancels a queued or running one (200 with it, cancelled).
pub async fn delete(State(state): State<AppState>, Path(id): Path<String>) -> Result<Response, ApiError> {
    if state.queue.delete_finished(&id).await? {
        return Ok(StatusCode::NO_CONTENT.into_response());
    }
    match state.queue.cancel(&id, now_millis()).await? {
        CancelOutcome::Cancelled(material) => Ok(Json(view(&material, state.pipeline.as_ref())?).into_response()),
        CancelOutcome::Finished(material) => Err(ApiError::new(
            StatusCode::CONFLICT,
            "finished",
            format!(
                "material {id} became {} while being cancelled; delete it again to remove it",
                material.status.as_str()
            ),
        )
        .with_field("id")),
        CancelOutcome::NotFound => Err(ApiError::unknown_material(&id)),
    }
}
