//! Submitting shell simulations of characterized materials, showing them, serving their meshes.

use super::error::ApiError;
use super::json_body::JsonBody;
use super::materials::list_limit;
use super::AppState;
use axum::extract::{Path, Query, State};
use axum::http::{header, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::Json;
use serde_json::{json, Value};
use std::collections::HashMap;
use worker::queue::{SimulationStatus, SimulationSubmission};
use worker::simulation::check_scenario;
use worker::time::now_millis;
use worker::FieldError;

/// The status URL of simulation `id`.
pub fn simulation_url(id: &str) -> String {
    format!("/v1/simulations/{id}")
}

/// A simulation's status with the URLs of its files.
fn view(simulation: &SimulationStatus) -> Value {
    let base = simulation_url(&simulation.id);
    let mut body = json!(simulation);
    let files: serde_json::Map<String, Value> =
        simulation.files.iter().map(|name| (name.clone(), json!(format!("{base}/files/{name}")))).collect();
    body["links"] =
        json!({ "self": base, "material": format!("/v1/materials/{}", simulation.material_id), "files": files });
    body
}

/// `POST /v1/simulations`: a scenario (as `dim simulate` takes it) whose material is
/// `{"stored": {"id": …}}`, a characterized material. 202 with the new simulation, 200 with an
/// identical earlier one; 422 for a bad scenario or an unknown material, 409 while the
/// material is not done.
pub async fn submit(State(state): State<AppState>, JsonBody(document): JsonBody<Value>) -> Result<Response, ApiError> {
    let checked = check_scenario(&document).map_err(|problems| {
        ApiError::invalid(
            problems
                .into_iter()
                .map(|p| FieldError::new(if p.field.is_empty() { "scenario".into() } else { p.field }, p.message))
                .collect(),
        )
    })?;
    let id_field = "material.stored.id";
    let inputs = state.pipeline.simulation_inputs();
    match state.queue.submit_simulation(&checked.scenario, &checked.material_id, inputs, now_millis()).await? {
        SimulationSubmission::Stored { status, created } => {
            let code = if created { StatusCode::ACCEPTED } else { StatusCode::OK };
            Ok((code, [(header::LOCATION, simulation_url(&status.id))], Json(view(&status))).into_response())
        }
        SimulationSubmission::UnknownMaterial => Err(ApiError::invalid(vec![FieldError::new(
            id_field,
            format!("no material with id {:?}", checked.material_id),
        )])),
        SimulationSubmission::MaterialNotDone(material_state) => Err(ApiError::new(
            StatusCode::CONFLICT,
            "not_ready",
            format!(
                "material {} is {}: only a characterized (done) material has boundaries to simulate with",
                checked.material_id,
                material_state.as_str()
            ),
        )
        .with_field(id_field)),
        SimulationSubmission::MaterialLacksBoundary(name) => Err(ApiError::new(
            StatusCode::CONFLICT,
            "not_ready",
            format!(
                "material {} has no {name}: a shell simulation needs both boundaries, so characterize \
                 it with spaces [\"stretch\", \"bend\"]",
                checked.material_id
            ),
        )
        .with_field(id_field)),
    }
}

fn unknown_simulation(id: &str) -> ApiError {
    ApiError::new(StatusCode::NOT_FOUND, "not_found", format!("no simulation with id {id:?}")).with_field("id")
}

/// `GET /v1/simulations?limit=N`: the newest simulations first.
pub async fn list(
    State(state): State<AppState>,
    Query(params): Query<HashMap<String, String>>,
) -> Result<Json<Value>, ApiError> {
    let simulations = state.queue.simulations(list_limit(&params)?).await?;
    Ok(Json(json!({ "simulations": simulations.iter().map(view).collect::<Vec<_>>() })))
}

/// `GET /v1/simulations/{id}`.
pub async fn show(State(state): State<AppState>, Path(id): Path<String>) -> Result<Json<Value>, ApiError> {
    let simulation = state.queue.simulation(&id).await?.ok_or_else(|| unknown_simulation(&id))?;
    Ok(Json(view(&simulation)))
}

/// `GET /v1/simulations/{id}/files/{name}`: `final.obj` or a dynamic run's `frame_NNNN.obj`;
/// 409 while the simulation is not done.
pub async fn file(
    State(state): State<AppState>,
    Path((id, name)): Path<(String, String)>,
) -> Result<Response, ApiError> {
    if let Some(file) = state.queue.simulation_file(&id, &name).await? {
        return Ok(([(header::CONTENT_TYPE, file.content_type)], file.body).into_response());
    }
    let simulation = state.queue.simulation(&id).await?.ok_or_else(|| unknown_simulation(&id))?;
    if simulation.status.is_terminal() {
        Err(ApiError::new(StatusCode::NOT_FOUND, "not_found", format!("simulation {id} has no file {name:?}"))
            .with_field("name"))
    } else {
        Err(ApiError::new(
            StatusCode::CONFLICT,
            "not_ready",
            format!("simulation {id} is {}; its files are stored when it is done", simulation.status.as_str()),
        )
        .with_field("id"))
    }
}
