//! `JsonBody<T>`: a JSON request body whose every rejection is an [`ApiError`].

use super::error::ApiError;
use axum::body::Bytes;
use axum::extract::{FromRequest, Request};
use axum::http::{header, StatusCode};
use serde::de::DeserializeOwned;

/// The request body parsed as JSON into `T`.
///
/// * missing or non-JSON `Content-Type` → 415 `unsupported_media_type`
/// * body over the limit → 413 `body_too_large`
/// * not JSON (syntax, `NaN`, truncated, not UTF-8) → 400 `malformed_json`
/// * JSON of the wrong shape (types, missing or unknown fields) → 422 `wrong_type`, with
///   `field` the path of the offending value
#[derive(Debug, Clone)]
pub struct JsonBody<T>(pub T);

fn is_json(content_type: &str) -> bool {
    let essence = content_type.split(';').next().unwrap_or("").trim().to_ascii_lowercase();
    essence == "application/json" || (essence.starts_with("application/") && essence.ends_with("+json"))
}

impl<S, T> FromRequest<S> for JsonBody<T>
where
    S: Send + Sync,
    T: DeserializeOwned,
{
    type Rejection = ApiError;

    async fn from_request(request: Request, state: &S) -> Result<Self, Self::Rejection> {
        let content_type = request.headers().get(header::CONTENT_TYPE).and_then(|v| v.to_str().ok()).unwrap_or("");
        if !is_json(content_type) {
            return Err(ApiError::new(
                StatusCode::UNSUPPORTED_MEDIA_TYPE,
                "unsupported_media_type",
                "send the body as application/json",
            )
            .with_field("Content-Type"));
        }
        let bytes = Bytes::from_request(request, state).await.map_err(|rejection| {
            if rejection.status() == StatusCode::PAYLOAD_TOO_LARGE {
                ApiError::new(StatusCode::PAYLOAD_TOO_LARGE, "body_too_large", rejection.body_text())
            } else {
                ApiError::new(StatusCode::BAD_REQUEST, "unreadable_body", rejection.body_text())
            }
        })?;
        parse(&bytes).map(JsonBody)
    }
}

/// Parses `bytes`, telling syntax errors (400) from shape errors (422).
pub fn parse<T: DeserializeOwned>(bytes: &[u8]) -> Result<T, ApiError> {
    // Checked first: skipping over a string (as `IgnoredAny` does) does not validate it.
    if let Err(error) = std::str::from_utf8(bytes) {
        return Err(ApiError::new(
            StatusCode::BAD_REQUEST,
            "malformed_json",
            format!("the body is not UTF-8: {error}"),
        ));
    }
    if let Err(error) = serde_json::from_slice::<serde::de::IgnoredAny>(bytes) {
        return Err(ApiError::new(StatusCode::BAD_REQUEST, "malformed_json", format!("the body is not JSON: {error}")));
    }
    let mut deserializer = serde_json::Deserializer::from_slice(bytes);
    serde_path_to_error::deserialize(&mut deserializer).map_err(|error| {
        let message = error.inner().to_string();
        let path = error.path().to_string();
        let field = match (path.as_str(), missing_field(&message)) {
            (".", Some(missing)) => missing.to_owned(),
            (".", None) => String::new(),
            (_, Some(missing)) => format!("{path}.{missing}"),
            (_, None) => path,
        };
        ApiError::new(StatusCode::UNPROCESSABLE_ENTITY, "wrong_type", message).with_field(field)
    })
}

/// The field serde reports missing ("missing field `spec` at …"), which the path leaves out.
fn missing_field(message: &str) -> Option<&str> {
    let rest = message.strip_prefix("missing field `")?;
    rest.split('`').next()
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Deserialize;

    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Body {
        spec: Inner,
    }

    #[derive(Debug, Deserialize)]
    struct Inner {
        size: f64,
    }

    #[test]
    fn syntax_errors_are_400_and_shape_errors_422_with_the_path() {
        assert_eq!(parse::<Body>(b"{\"spec\": ").unwrap_err().status, StatusCode::BAD_REQUEST);
        assert_eq!(parse::<Body>(b"{\"spec\": {\"size\": NaN}}").unwrap_err().code, "malformed_json");
        let wrong = parse::<Body>(b"{\"spec\": {\"size\": \"big\"}}").unwrap_err();
        assert_eq!((wrong.status, wrong.field.as_deref()), (StatusCode::UNPROCESSABLE_ENTITY, Some("spec.size")));
        assert_eq!(parse::<Body>(b"{\"spec\": {\"size\": 1}, \"x\": 1}").unwrap_err().code, "wrong_type");
        assert_eq!(parse::<Body>(b"{\"spec\": {}}").unwrap_err().field.as_deref(), Some("spec.size"));
        assert_eq!(parse::<Body>(b"{}").unwrap_err().field.as_deref(), Some("spec"));
        assert_eq!(parse::<Body>(b"{\"spec\": {\"size\": 1}}").unwrap().spec.size, 1.0);
        assert!(is_json("application/json; charset=utf-8") && !is_json("text/plain"));
        let not_utf8 = parse::<Body>(b"{\"spec\": {\"size\": \"\xff\"}}").unwrap_err();
        assert_eq!((not_utf8.status, not_utf8.code), (StatusCode::BAD_REQUEST, "malformed_json"));
    }
}
