//! The material page over a `dim characterize` output folder, for `dim view`: the boundary
//! meshes, limits and plots are read from the folder's files, the status and spec of the
//! newest characterized material from its `queue.db`, opened read only.

use super::{assets, html, material_page};
use axum::extract::{Path, Query, State};
use axum::http::{header, StatusCode};
use axum::response::{IntoResponse, Json, Response};
use axum::routing::get;
use axum::Router;
use serde_json::{json, Value};
use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::Arc;
use worker::queue::MaterialState;
use worker::{Database, Queue, QueueConfig};

/// An output folder and the material its files belong to.
#[derive(Clone)]
pub struct Folder {
    dir: PathBuf,
    queue: Queue,
    id: String,
}

impl Folder {
    /// Opens `dir`: its `queue.db` must hold a characterized (done) material.
    pub async fn open(dir: PathBuf) -> Result<Folder, String> {
        let db_path = dir.join("queue.db");
        if !db_path.is_file() {
            return Err(format!("{} is not a `dim characterize` output folder: it has no queue.db", dir.display()));
        }
        let db = Database::open_read_only(&db_path).await.map_err(|e| format!("{}: {e}", db_path.display()))?;
        let queue = Queue::new(db, QueueConfig::default());
        let materials = queue.materials(crate::http::materials::MAX_LIST_LIMIT).await.map_err(|e| e.to_string())?;
        let done = materials.into_iter().find(|m| m.status == MaterialState::Done).ok_or_else(|| {
            format!("{} holds no characterized material yet; run dim characterize to the end", db_path.display())
        })?;
        Ok(Folder { dir, queue, id: done.id })
    }

    /// The material's name, or its id.
    pub async fn title(&self) -> String {
        match self.queue.material(&self.id).await {
            Ok(Some(material)) => material.name.unwrap_or_else(|| self.id.clone()),
            _ => self.id.clone(),
        }
    }
}

/// The routes of `dim view`: the page at `/`, its assets, and what the page reads.
pub fn router(folder: Folder) -> Router {
    Router::new()
        .route("/", get(page))
        .route("/assets/{name}", get(assets::asset))
        .route("/material.json", get(status))
        .route("/spec.json", get(spec))
        .route("/files/{name}", get(file))
        .with_state(Arc::new(folder))
}

async fn page() -> Response {
    html::page(StatusCode::OK, material_page("/material.json", Some("/spec.json"), false))
}

fn missing(what: &str) -> Response {
    (StatusCode::NOT_FOUND, Json(json!({"error": {"code": "not_found", "message": what, "field": null}})))
        .into_response()
}

/// The material's status as the API shows it, with links to the folder's files.
async fn status(State(folder): State<Arc<Folder>>) -> Response {
    let Ok(Some(material)) = folder.queue.material(&folder.id).await else {
        return missing("the material is no longer in queue.db");
    };
    let mut body = json!(material);
    let mut links = json!({ "limits": "/files/limits.json", "limits_svg": "/files/limits.svg" });
    for space in ["stretch", "bend"] {
        if folder.dir.join(format!("{space}.json")).is_file() {
            links[space] = json!(format!("/files/{space}"));
        }
    }
    body["links"] = links;
    Json(body).into_response()
}

async fn spec(State(folder): State<Arc<Folder>>) -> Response {
    match folder.queue.inputs(&folder.id).await {
        Ok(Some((spec, _))) => Json::<Value>(spec).into_response(),
        _ => missing("the material is no longer in queue.db"),
    }
}

/// `/files/{stretch|bend}?format=obj|ply|json`, `/files/limits.json`, `/files/limits.svg`.
async fn file(
    State(folder): State<Arc<Folder>>,
    Path(name): Path<String>,
    Query(params): Query<HashMap<String, String>>,
) -> Response {
    let format = params.get("format").map(String::as_str);
    let (file, content_type) = match (name.as_str(), format) {
        ("stretch" | "bend", Some("obj")) => (format!("{name}.obj"), "model/obj"),
        ("stretch" | "bend", Some("ply")) => (format!("{name}.ply"), "application/ply"),
        ("stretch" | "bend", Some("json") | None) => (format!("{name}.json"), "application/json"),
        ("limits.json", None) => (name.clone(), "application/json"),
        ("limits.svg", None) => (name.clone(), "image/svg+xml"),
        _ => return missing(&format!("no file {name:?} with format {format:?}")),
    };
    match tokio::fs::read(folder.dir.join(&file)).await {
        Ok(body) => ([(header::CONTENT_TYPE, content_type)], body).into_response(),
        Err(error) => missing(&format!("{file}: {error}")),
    }
}
