//! Serving a finished material's boundary meshes and limit plots.

use super::error::ApiError;
use super::materials::sampled_spaces;
use super::AppState;
use axum::extract::{Path, Query, State};
use axum::http::{header, HeaderMap, StatusCode};
use axum::response::{IntoResponse, Response};
use std::collections::HashMap;
use worker::queue::MaterialState;

/// A boundary mesh format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MeshFormat {
    Obj,
    Ply,
    Json,
}

impl MeshFormat {
    fn extension(self) -> &'static str {
        match self {
            Self::Obj => "obj",
            Self::Ply => "ply",
            Self::Json => "json",
        }
    }

    fn from_name(name: &str) -> Option<Self> {
        match name {
            "obj" => Some(Self::Obj),
            "ply" => Some(Self::Ply),
            "json" => Some(Self::Json),
            _ => None,
        }
    }

    fn from_media_type(media_type: &str) -> Option<Self> {
        match media_type {
            "model/obj" | "text/plain" => Some(Self::Obj),
            "application/ply" | "model/ply" | "text/x-ply" => Some(Self::Ply),
            "application/json" | "*/*" | "application/*" => Some(Self::Json),
            _ => None,
        }
    }
}

/// Picks the format: `?format=` wins; else the first supported type in `Accept` (q-values are
/// ignored, order counts); JSON when neither says. 400 for an unknown `format`, 406 when
/// `Accept` names only unsupported types.
pub fn choose_format(format: Option<&str>, accept: Option<&str>) -> Result<MeshFormat, ApiError> {
    if let Some(name) = format {
        return MeshFormat::from_name(name).ok_or_else(|| {
            ApiError::new(
                StatusCode::BAD_REQUEST,
                "invalid_parameter",
                format!("format must be obj, ply or json, not {name:?}"),
            )
            .with_field("format")
        });
    }
    let Some(accept) = accept.filter(|a| !a.trim().is_empty()) else {
        return Ok(MeshFormat::Json);
    };
    accept
        .split(',')
        .filter_map(|item| MeshFormat::from_media_type(item.split(';').next().unwrap_or("").trim()))
        .next()
        .ok_or_else(|| {
            ApiError::new(
                StatusCode::NOT_ACCEPTABLE,
                "not_acceptable",
                "boundaries come as model/obj, application/ply or application/json",
            )
            .with_field("Accept")
        })
}

/// Serves artifact `name` of material `id`: 404 unknown id, 409 not done yet.
async fn serve_artifact(state: &AppState, id: &str, name: &str) -> Result<Response, ApiError> {
    let status = state.queue.status(id).await?.ok_or_else(|| ApiError::unknown_material(id))?;
    serve_artifact_of(state, id, status, name).await
}

/// Serves artifact `name` of material `id`, whose status is `status`: 409 unless done.
async fn serve_artifact_of(
    state: &AppState,
    id: &str,
    status: MaterialState,
    name: &str,
) -> Result<Response, ApiError> {
    if status != MaterialState::Done {
        return Err(ApiError::new(
            StatusCode::CONFLICT,
            "not_ready",
            format!("material {id} is {}; results exist once it is done", status.as_str()),
        )
        .with_field("id"));
    }
    let artifact = state
        .queue
        .artifact(id, name)
        .await?
        .ok_or_else(|| ApiError::new(StatusCode::NOT_FOUND, "not_found", format!("material {id} has no {name}")))?;
    Ok(([(header::CONTENT_TYPE, artifact.content_type)], artifact.body).into_response())
}

/// `GET /v1/materials/{id}/boundaries/{space}?format=obj|ply|json` (or by `Accept`).
pub async fn boundary(
    State(state): State<AppState>,
    Path((id, space)): Path<(String, String)>,
    Query(params): Query<HashMap<String, String>>,
    headers: HeaderMap,
) -> Result<Response, ApiError> {
    if space != "stretch" && space != "bend" {
        return Err(ApiError::new(
            StatusCode::BAD_REQUEST,
            "invalid_parameter",
            format!("space must be stretch or bend, not {space:?}"),
        )
        .with_field("space"));
    }
    if let Some(unknown) = params.keys().find(|key| key.as_str() != "format") {
        return Err(ApiError::new(
            StatusCode::BAD_REQUEST,
            "unknown_parameter",
            format!("unknown query parameter {unknown:?}"),
        )
        .with_field(unknown.clone()));
    }
    let accept = headers.get(header::ACCEPT).and_then(|v| v.to_str().ok());
    let format = choose_format(params.get("format").map(String::as_str), accept)?;
    let (status, sampling) =
        state.queue.status_and_sampling(&id).await?.ok_or_else(|| ApiError::unknown_material(&id))?;
    let sampled = sampled_spaces(state.pipeline.as_ref(), &sampling)?;
    if !sampled.contains(&space.as_str()) {
        return Err(not_sampled(&id, &space, &sampled));
    }
    serve_artifact_of(&state, &id, status, &format!("{space}.{}", format.extension())).await
}

/// 404 `not_sampled`: material `id` will never have a `space` boundary, since its sampling
/// covers only the `sampled` spaces.
fn not_sampled(id: &str, space: &str, sampled: &[&str]) -> ApiError {
    ApiError::new(
        StatusCode::NOT_FOUND,
        "not_sampled",
        format!(
            "the {space} space was not sampled for material {id} (its sampling covers only {}), so it has no \
             {space} boundary; submit the material again with a sampling that includes {space}",
            sampled.join(" and ")
        ),
    )
    .with_field("space")
}

/// `GET /v1/materials/{id}/limits`: directional limits as JSON.
pub async fn limits(State(state): State<AppState>, Path(id): Path<String>) -> Result<Response, ApiError> {
    serve_artifact(&state, &id, "limits.json").await
}

/// `GET /v1/materials/{id}/limits.svg`: the polar plots.
pub async fn limits_svg(State(state): State<AppState>, Path(id): Path<String>) -> Result<Response, ApiError> {
    serve_artifact(&state, &id, "limits.svg").await
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn format_query_wins_then_accept_order_then_json() {
        assert_eq!(choose_format(Some("ply"), Some("model/obj")).unwrap(), MeshFormat::Ply);
        assert_eq!(choose_format(None, Some("text/html, model/obj;q=0.9, application/json")).unwrap(), MeshFormat::Obj);
        assert_eq!(choose_format(None, None).unwrap(), MeshFormat::Json);
        assert_eq!(choose_format(None, Some("*/*")).unwrap(), MeshFormat::Json);
        assert_eq!(choose_format(Some("stl"), None).unwrap_err().status, StatusCode::BAD_REQUEST);
        assert_eq!(choose_format(None, Some("image/png")).unwrap_err().status, StatusCode::NOT_ACCEPTABLE);
    }
}
