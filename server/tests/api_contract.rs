//! The API keeps its documented promises at the edges: errors from request limits are the
//! documented JSON, bodies that are not UTF-8 are malformed JSON, type errors and validation
//! problems name a JSON path (capped in length), the bearer scheme is case-insensitive,
//! unknown routes are 404 before any token check, equal samplings are the same material, and
//! idle or half-sent connections are closed.

mod support;

use serde_json::{json, Value};
use std::sync::Arc;
use std::time::{Duration, Instant};
use support::fake::{FakePipeline, TestDb};
use support::{get, post_json, send, serve, test_config};
use tokio::io::{AsyncReadExt, AsyncWriteExt};

const TOKEN: &str = "s3cret";

fn square() -> Value {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../examples/square-4in1.json");
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn limits_and_body_errors_answer_the_documented_json() {
    let db = TestDb::sqlite("contract-limits");
    let server = serve(&db.url(), 0, Arc::new(FakePipeline::default()), Some(TOKEN)).await;
    let addr = server.addr;

    let long = format!("/v1/materials/{}", "a".repeat(9 * 1024));
    let reply = get(addr, &long).await;
    assert_eq!((reply.status, reply.error().0.as_str()), (414, "uri_too_long"));

    let names: Vec<String> = (0..150).map(|k| format!("X-Extra-{k}")).collect();
    let headers: Vec<(&str, &str)> = names.iter().map(|name| (name.as_str(), "1")).collect();
    let reply = send(addr, "GET", "/healthz", &headers, None).await;
    assert_eq!((reply.status, reply.error().0.as_str()), (431, "headers_too_large"));

    let auth = format!("Bearer {TOKEN}");
    let json_auth = [("Content-Type", "application/json"), ("Authorization", auth.as_str())];
    let reply = send(addr, "POST", "/v1/materials", &json_auth, Some(b"{\"spec\": {\"name\": \"\xff\"}}")).await;
    assert_eq!((reply.status, reply.error().0.as_str()), (400, "malformed_json"));

    // The scheme's name in any case (RFC 7235); the body then reaches validation.
    for scheme in ["bearer", "BEARER", "Bearer"] {
        let auth = format!("{scheme} {TOKEN}");
        let headers = [("Content-Type", "application/json"), ("Authorization", auth.as_str())];
        let reply = send(addr, "POST", "/v1/materials", &headers, Some(b"{}")).await;
        assert_eq!((reply.status, reply.error().1.as_deref()), (422, Some("spec")), "{scheme}");
    }
    // An unknown route is 404 whether or not a token is given.
    let reply = send(addr, "POST", "/v1/nothing", &[("Content-Type", "application/json")], Some(b"{}")).await;
    assert_eq!((reply.status, reply.error().0.as_str()), (404, "not_found"));
    server.stop().await.unwrap();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn problems_name_a_capped_json_path_and_equal_samplings_are_one_material() {
    let db = TestDb::sqlite("contract-paths");
    let server = serve(&db.url(), 0, server::pipeline_choice::default_pipeline(), None).await;
    let addr = server.addr;

    let reply =
        post_json(addr, "/v1/materials", &json!({ "spec": square(), "sampling": { "directions": "8" } }), None).await;
    let (code, field) = reply.error();
    assert_eq!((reply.status, code.as_str(), field.as_deref()), (422, "invalid_input", Some("sampling.directions")));
    assert!(reply.json()["error"]["message"].as_str().unwrap().contains("expected usize"), "{}", reply.text());

    // A bad position deep inside nested composites: the path is cut at 128 characters.
    let mut element = json!({"type": "torus", "major_radius": 2.5, "minor_radius": 0.5});
    for depth in 0..30 {
        let position = if depth == 0 { json!([f64::MAX, 0.0, 0.0]) } else { json!([0.0, 0.0, 0.0]) };
        element = json!({"type": "composite", "parts": [{"element": element, "position": position}]});
    }
    let mut spec = square();
    spec["elements"]["flat"] = element;
    let reply = post_json(addr, "/v1/materials", &json!({ "spec": spec }), None).await;
    let field = reply.error().1.unwrap();
    assert_eq!(reply.status, 422);
    assert!(field.starts_with("spec.elements.flat.parts[0].element.parts[0]"), "{field}");
    assert_eq!(field.chars().count(), server::http::error::MAX_FIELD_CHARS + 1, "{field}");
    assert!(field.ends_with('…'), "{field}");

    // Repeated or reordered spaces are the same work: one id, one stored sampling.
    let submit = |spaces: Value| {
        let body = json!({ "spec": square(), "sampling": { "directions": 4, "levels": 1, "spaces": spaces } });
        async move { post_json(addr, "/v1/materials", &body, None).await.json() }
    };
    let first = submit(json!(["bend", "stretch", "bend"])).await;
    let second = submit(json!(["stretch", "bend"])).await;
    assert_eq!(first["id"], second["id"]);
    assert_eq!(first["sampling"]["spaces"], json!(["stretch", "bend"]));
    let single = submit(json!(["stretch", "stretch"])).await;
    assert_eq!(single["sampling"]["spaces"], json!(["stretch"]));
    server.stop().await.unwrap();
}

/// Reads until the server closes the connection; how long that took.
async fn closed_after(stream: &mut tokio::net::TcpStream, limit: Duration) -> Duration {
    let start = Instant::now();
    let mut buffer = [0u8; 1024];
    loop {
        match tokio::time::timeout(limit, stream.read(&mut buffer)).await {
            Ok(Ok(0)) | Ok(Err(_)) => return start.elapsed(),
            Ok(Ok(_)) => {}
            Err(_) => panic!("the connection stayed open for {limit:?}"),
        }
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn silent_and_half_sent_requests_are_disconnected() {
    let db = TestDb::sqlite("contract-timeouts");
    let mut config = test_config(&db.url(), 0, None);
    config.connections.header_timeout = Duration::from_millis(300);
    let server = server::http::server::start(config, Arc::new(FakePipeline::default())).await.unwrap();
    let addr = server.addr;
    let mut silent = tokio::net::TcpStream::connect(addr).await.unwrap();
    let mut half = tokio::net::TcpStream::connect(addr).await.unwrap();
    half.write_all(b"GET /healthz HTTP/1.1\r\nHost: x\r\n").await.unwrap();
    let mut kept_alive = tokio::net::TcpStream::connect(addr).await.unwrap();
    kept_alive.write_all(b"GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n").await.unwrap();
    for stream in [&mut silent, &mut half, &mut kept_alive] {
        let took = closed_after(stream, Duration::from_secs(5)).await;
        assert!(took < Duration::from_secs(2), "closed after {took:?}");
    }
    server.stop().await.unwrap();
}
