//! The web pages `dim serve` answers beside the JSON API: the index of materials and
//! simulations, a material's page, a simulation's page and the submission form. They are HTML
//! and scripts compiled into the binary; the scripts read the JSON API, so the pages show
//! exactly what the API does. `dim view` serves the material page over a folder instead.

pub mod assets;
pub mod examples;
pub mod folder;
pub mod html;

use crate::http::AppState;
use axum::extract::{Path, State};
use axum::http::StatusCode;
use axum::response::Response;
use axum::routing::get;
use axum::Router;
use serde_json::json;

/// The pages' routes (all `GET`, all HTML or their assets).
pub fn router() -> Router<AppState> {
    Router::new()
        .route("/", get(index))
        .route("/submit", get(submit))
        .route("/materials/{id}", get(material))
        .route("/simulations/{id}", get(simulation))
        .route("/assets/{name}", get(assets::asset))
}

async fn index() -> Response {
    html::page(StatusCode::OK, assets::INDEX_HTML.to_owned())
}

async fn submit() -> Response {
    html::page(StatusCode::OK, html::with_json(assets::SUBMIT_HTML, "EXAMPLES", &examples::examples()))
}

/// The material page reads the material's status and spec from the API.
pub fn material_page(status_url: &str, spec_url: Option<&str>, served: bool) -> String {
    let source = json!({ "status": status_url, "spec": spec_url, "served": served });
    html::with_json(assets::MATERIAL_HTML, "SOURCE", &source)
}

async fn material(State(state): State<AppState>, Path(id): Path<String>) -> Response {
    match state.queue.status(&id).await {
        Ok(Some(_)) => {
            let status = crate::http::materials::material_url(&id);
            html::page(StatusCode::OK, material_page(&status, Some(&format!("{status}/spec")), true))
        }
        Ok(None) => html::not_found(&format!("no material with id {id:?}")),
        Err(error) => unavailable(error),
    }
}

async fn simulation(State(state): State<AppState>, Path(id): Path<String>) -> Response {
    match state.queue.simulation(&id).await {
        Ok(Some(_)) => html::page(StatusCode::OK, assets::SIMULATION_HTML.to_owned()),
        Ok(None) => html::not_found(&format!("no simulation with id {id:?}")),
        Err(error) => unavailable(error),
    }
}

fn unavailable(error: worker::QueueError) -> Response {
    tracing::error!("queue error: {error}");
    html::page(
        StatusCode::SERVICE_UNAVAILABLE,
        "<!doctype html><p>the database is unavailable; retry shortly</p>".into(),
    )
}
