//! The pages' scripts, style sheet and HTML templates, compiled into the binary: nothing is
//! fetched at run time.

use axum::extract::Path;
use axum::http::header;
use axum::response::{IntoResponse, Response};

/// A file under `/assets/`.
struct Asset {
    name: &'static str,
    content_type: &'static str,
    body: &'static str,
}

const ASSETS: [Asset; 7] = [
    Asset { name: "style.css", content_type: "text/css; charset=utf-8", body: include_str!("../../../web/style.css") },
    Asset { name: "common.js", content_type: JS, body: include_str!("../../../web/common.js") },
    Asset { name: "viewer.js", content_type: JS, body: include_str!("../../../web/viewer.js") },
    Asset { name: "index.js", content_type: JS, body: include_str!("../../../web/index.js") },
    Asset { name: "material.js", content_type: JS, body: include_str!("../../../web/material.js") },
    Asset { name: "simulation.js", content_type: JS, body: include_str!("../../../web/simulation.js") },
    Asset { name: "submit.js", content_type: JS, body: include_str!("../../../web/submit.js") },
];

const JS: &str = "text/javascript; charset=utf-8";

/// The HTML templates; `{{SOURCE}}` and `{{EXAMPLES}}` are filled in by [`super::html`].
pub const INDEX_HTML: &str = include_str!("../../../web/index.html");
pub const MATERIAL_HTML: &str = include_str!("../../../web/material.html");
pub const SIMULATION_HTML: &str = include_str!("../../../web/simulation.html");
pub const SUBMIT_HTML: &str = include_str!("../../../web/submit.html");

/// `GET /assets/{name}`.
pub async fn asset(Path(name): Path<String>) -> Response {
    match ASSETS.iter().find(|asset| asset.name == name) {
        Some(asset) => ([(header::CONTENT_TYPE, asset.content_type)], asset.body).into_response(),
        None => super::html::not_found(&format!("no asset {name:?}")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_script_and_style_sheet_a_template_loads_is_embedded() {
        for template in [INDEX_HTML, MATERIAL_HTML, SIMULATION_HTML, SUBMIT_HTML] {
            for reference in template.split("\"/assets/").skip(1) {
                let name = &reference[..reference.find('"').unwrap()];
                assert!(ASSETS.iter().any(|asset| asset.name == name), "{name} is loaded but not embedded");
            }
        }
    }
}
