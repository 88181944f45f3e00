//! A server stopped and started again on the same database resumes unfinished materials and
//! still serves finished ones.

mod support;

use serde_json::json;
use std::sync::Arc;
use std::time::Duration;
use support::fake::{FakePipeline, TestDb};
use support::{get, poll_until_terminal, post_json, serve};
use worker::Backend;

async fn restart_resumes_and_keeps_serving(backend: Backend) {
    let db = TestDb::new(backend, "restart-http");
    let pipeline = Arc::new(FakePipeline { sleep: Duration::from_millis(20), ..Default::default() });
    let server = serve(&db.url(), 2, pipeline.clone(), None).await;
    let small = json!({ "spec": { "size": 1.0, "name": "small" }, "sampling": { "jobs": 2, "stages": 1 } });
    let large = json!({ "spec": { "size": 1.0, "name": "large" }, "sampling": { "jobs": 40, "stages": 2 } });
    let small_url = post_json(server.addr, "/v1/materials", &small, None).await.headers["location"].clone();
    let (_, finished) = poll_until_terminal(server.addr, &small_url, Duration::from_secs(20)).await;
    assert_eq!(finished["status"], "done");
    let large_url = post_json(server.addr, "/v1/materials", &large, None).await.headers["location"].clone();
    loop {
        let body = get(server.addr, &large_url).await.json();
        if body["progress"]["done"].as_u64().unwrap() >= 5 {
            break;
        }
        tokio::time::sleep(Duration::from_millis(10)).await;
    }
    server.stop().await.unwrap();

    let server = serve(&db.url(), 2, pipeline, None).await;
    let before = get(server.addr, &large_url).await.json();
    assert_eq!(before["status"], "running");
    assert_eq!(get(server.addr, &format!("{small_url}/boundaries/bend?format=obj")).await.status, 200);
    let (_, resumed) = poll_until_terminal(server.addr, &large_url, Duration::from_secs(30)).await;
    assert_eq!(resumed["status"], "done", "{resumed}");
    assert_eq!(resumed["progress"]["done"], 80);
    assert_eq!(get(server.addr, &format!("{large_url}/limits")).await.json(), json!({"ok": 80, "total": 80}));
    server.stop().await.unwrap();
}

on_both_backends! {
    #[tokio::test(flavor = "multi_thread", worker_threads = 4)]
    restart_resumes_and_keeps_serving,
}
