//! Bounds on a request before and while its handler runs: the target's length and the header
//! section's size, answered with the API's JSON errors (the HTTP parser below only enforces
//! far larger limits), and a deadline on the whole request, body included.

use super::error::ApiError;
use axum::extract::Request;
use axum::http::StatusCode;
use axum::middleware::Next;
use axum::response::Response;
use std::time::Duration;

/// Longest request target (path and query), in bytes: 414 `uri_too_long` beyond.
pub const MAX_URI_BYTES: usize = 8 * 1024;
/// Most header lines: 431 `headers_too_large` beyond.
pub const MAX_HEADERS: usize = 100;
/// Largest header section (names and values), in bytes: 431 `headers_too_large` beyond.
pub const MAX_HEADER_BYTES: usize = 32 * 1024;
/// Longest a request may take from its head to its response, reading its body included:
/// 408 `request_timeout` beyond.
pub const REQUEST_TIMEOUT: Duration = Duration::from_secs(60);

/// Refuses over-long targets and header sections, then runs the request under
/// [`REQUEST_TIMEOUT`].
pub async fn bound_request(request: Request, next: Next) -> Result<Response, ApiError> {
    let uri = request.uri().path_and_query().map_or(0, |target| target.as_str().len());
    if uri > MAX_URI_BYTES {
        return Err(ApiError::new(
            StatusCode::URI_TOO_LONG,
            "uri_too_long",
            format!("the request target is {uri} bytes long, more than {MAX_URI_BYTES}"),
        ));
    }
    let headers = request.headers();
    let header_bytes: usize = headers.iter().map(|(name, value)| name.as_str().len() + value.len()).sum();
    if headers.len() > MAX_HEADERS || header_bytes > MAX_HEADER_BYTES {
        return Err(ApiError::new(
            StatusCode::REQUEST_HEADER_FIELDS_TOO_LARGE,
            "headers_too_large",
            format!(
                "{} header lines of {header_bytes} bytes; at most {MAX_HEADERS} lines and {MAX_HEADER_BYTES} bytes",
                headers.len()
            ),
        ));
    }
    tokio::time::timeout(REQUEST_TIMEOUT, next.run(request)).await.map_err(|_| {
        ApiError::new(
            StatusCode::REQUEST_TIMEOUT,
            "request_timeout",
            format!("the request did not complete within {} s", REQUEST_TIMEOUT.as_secs()),
        )
    })
}
