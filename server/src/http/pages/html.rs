//! Filling the HTML templates: JSON placed inside a `<script type="application/json">`
//! element, and plain HTML error pages.

use axum::http::{header, StatusCode};
use axum::response::{Html, IntoResponse, Response};
use serde_json::Value;

/// `template` with `{{slot}}` replaced by `data` as JSON that cannot end its script element
/// (every `<` is written `\u003c`).
pub fn with_json(template: &str, slot: &str, data: &Value) -> String {
    let json = data.to_string().replace('<', "\\u003c");
    template.replace(&format!("{{{{{slot}}}}}"), &json)
}

/// An HTML page answered with `status`.
pub fn page(status: StatusCode, body: String) -> Response {
    (status, [(header::CACHE_CONTROL, "no-cache")], Html(body)).into_response()
}

/// A 404 page saying what was not found.
pub fn not_found(what: &str) -> Response {
    let what = what.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;");
    page(
        StatusCode::NOT_FOUND,
        format!(
            "<!doctype html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>dim: not found</title><link rel=\"icon\" href=\"data:,\">\
             <link rel=\"stylesheet\" href=\"/assets/style.css\"></head><body><main><h1>Not found</h1>\
             <p>{what}</p><p><a href=\"/\">All materials and simulations</a></p></main></body></html>"
        ),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn json_in_a_template_cannot_close_its_script_element() {
        let filled = with_json("<script>{{SOURCE}}</script>", "SOURCE", &json!({"id": "</script><b>"}));
        assert_eq!(filled, r#"<script>{"id":"\u003c/script>\u003cb>"}</script>"#);
        let parsed: Value = serde_json::from_str(&filled["<script>".len()..filled.len() - "</script>".len()]).unwrap();
        assert_eq!(parsed["id"], "</script><b>");
    }
}
