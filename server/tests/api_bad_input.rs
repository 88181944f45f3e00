//! Every client mistake gets its documented 4xx, the error shape, and changes nothing stored.

mod support;

use serde_json::json;
use sqlx::Row;
use std::sync::Arc;
use support::fake::{FakePipeline, TestDb};
use support::{get, post_json, send, serve};
use worker::Backend;

const TOKEN: &str = "s3cret";

async fn stored(server: &server::http::server::RunningServer) -> (i64, i64) {
    let row = sqlx::query("SELECT (SELECT COUNT(*) FROM materials) AS m, (SELECT COUNT(*) FROM jobs) AS j")
        .fetch_one(server.queue.database().reader())
        .await
        .unwrap();
    (row.get("m"), row.get("j"))
}

async fn bad_requests_are_refused_without_side_effects(backend: Backend) {
    let db = TestDb::new(backend, "badinput");
    let server = serve(&db.url(), 0, Arc::new(FakePipeline::default()), Some(TOKEN)).await;
    let addr = server.addr;
    let auth = format!("Bearer {TOKEN}");
    let json_auth = [("Content-Type", "application/json"), ("Authorization", auth.as_str())];
    let post = |body: &'static [u8]| send(addr, "POST", "/v1/materials", &json_auth, Some(body));
    let big = vec![b' '; server::http::BODY_LIMIT_BYTES + 1];

    let cases: Vec<(&str, support::Reply, u16, &str, Option<&str>)> = vec![
        ("malformed JSON", post(b"{\"spec\": {").await, 400, "malformed_json", None),
        ("NaN", post(b"{\"spec\": {\"size\": NaN}}").await, 400, "malformed_json", None),
        (
            "wrong type",
            post(b"{\"spec\": {\"size\": 1}, \"sampling\": 7}").await,
            422,
            "invalid_input",
            Some("sampling"),
        ),
        ("unknown top-level field", post(b"{\"spec\": {}, \"colour\": 1}").await, 422, "wrong_type", Some("colour")),
        ("missing spec", post(b"{}").await, 422, "wrong_type", Some("spec")),
        ("string size", post(b"{\"spec\": {\"size\": \"big\"}}").await, 422, "invalid_input", Some("spec.size")),
        ("negative size", post(b"{\"spec\": {\"size\": -2}}").await, 422, "invalid_input", Some("spec.size")),
        (
            "interpenetrating rest state",
            post(b"{\"spec\": {\"size\": 1, \"overlap\": true}}").await,
            422,
            "invalid_input",
            Some("spec.elements"),
        ),
        (
            "bad sampling",
            post(b"{\"spec\": {\"size\": 1}, \"sampling\": {\"jobs\": 0}}").await,
            422,
            "invalid_input",
            Some("sampling.jobs"),
        ),
        (
            "oversized body",
            send(addr, "POST", "/v1/materials", &json_auth, Some(&big)).await,
            413,
            "body_too_large",
            None,
        ),
        (
            "not JSON content type",
            send(addr, "POST", "/v1/materials", &[("Authorization", auth.as_str())], Some(b"{}")).await,
            415,
            "unsupported_media_type",
            Some("Content-Type"),
        ),
        (
            "no token",
            post_json(addr, "/v1/materials", &json!({"spec": {"size": 1}}), None).await,
            401,
            "unauthorized",
            Some("Authorization"),
        ),
        (
            "wrong token",
            post_json(addr, "/v1/materials", &json!({"spec": {"size": 1}}), Some("guess")).await,
            401,
            "unauthorized",
            Some("Authorization"),
        ),
        (
            "cancel without token",
            send(addr, "DELETE", "/v1/materials/abc", &[], None).await,
            401,
            "unauthorized",
            Some("Authorization"),
        ),
        ("unknown id", get(addr, "/v1/materials/abc").await, 404, "not_found", Some("id")),
        (
            "cancel unknown id",
            send(addr, "DELETE", "/v1/materials/abc", &[("Authorization", auth.as_str())], None).await,
            404,
            "not_found",
            Some("id"),
        ),
        (
            "unknown space",
            get(addr, "/v1/materials/abc/boundaries/twist").await,
            400,
            "invalid_parameter",
            Some("space"),
        ),
        (
            "unknown format",
            get(addr, "/v1/materials/abc/boundaries/bend?format=stl").await,
            400,
            "invalid_parameter",
            Some("format"),
        ),
        (
            "unacceptable Accept",
            send(addr, "GET", "/v1/materials/abc/boundaries/bend", &[("Accept", "image/png")], None).await,
            406,
            "not_acceptable",
            Some("Accept"),
        ),
        ("bad limit", get(addr, "/v1/materials?limit=0").await, 400, "invalid_parameter", Some("limit")),
        ("unknown parameter", get(addr, "/v1/materials?page=2").await, 400, "unknown_parameter", Some("page")),
        ("unknown route", get(addr, "/v2/things").await, 404, "not_found", None),
        (
            "wrong method",
            send(addr, "PUT", "/v1/materials", &json_auth, Some(b"{}")).await,
            405,
            "method_not_allowed",
            None,
        ),
    ];
    for (name, reply, status, code, field) in cases {
        assert_eq!(reply.status, status, "{name}: {}", reply.text());
        let (got_code, got_field) = reply.error();
        assert_eq!(got_code, code, "{name}");
        if let Some(field) = field {
            assert_eq!(got_field.as_deref(), Some(field), "{name}");
        }
        assert_eq!(stored(&server).await, (0, 0), "{name} changed nothing");
    }
    // Reads need no token; a valid submission with it is accepted.
    assert_eq!(get(addr, "/v1/materials").await.status, 200);
    let accepted = post_json(addr, "/v1/materials", &json!({"spec": {"size": 1}}), Some(TOKEN)).await;
    assert_eq!(accepted.status, 202);
    assert_eq!(stored(&server).await, (1, 1));
    server.stop().await.unwrap();
}

on_both_backends! {
    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    bad_requests_are_refused_without_side_effects,
}
