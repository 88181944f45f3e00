//! Submit, watch progress, fetch boundaries in three formats over a real loopback port.

mod support;

use serde_json::json;
use std::sync::Arc;
use std::time::Duration;
use support::fake::{FakePipeline, TestDb};
use support::{get, parse_ply, poll_until_terminal, post_json, send, serve};
use worker::Backend;

async fn submit_poll_and_fetch_every_format(backend: Backend) {
    let db = TestDb::new(backend, "e2e");
    let pipeline = Arc::new(FakePipeline { sleep: Duration::from_millis(15), ..Default::default() });
    let server = serve(&db.url(), 2, pipeline, None).await;
    let addr = server.addr;
    assert_eq!(get(addr, "/healthz").await.json(), json!({"status": "ok"}));

    let submission = json!({ "spec": { "size": 3.0, "name": "e2e" }, "sampling": { "jobs": 8, "stages": 2 } });
    let reply = post_json(addr, "/v1/materials", &submission, None).await;
    assert_eq!(reply.status, 202, "{}", reply.text());
    let location = reply.headers["location"].clone();
    let id = reply.json()["id"].as_str().unwrap().to_owned();
    assert_eq!(location, format!("/v1/materials/{id}"));

    // Results are not there yet.
    let early = get(addr, &format!("{location}/boundaries/stretch")).await;
    assert_eq!((early.status, early.error().0.as_str()), (409, "not_ready"));

    let (seen, last) = poll_until_terminal(addr, &location, Duration::from_secs(30)).await;
    assert_eq!(last["status"], "done", "{last}");
    assert!(seen.windows(2).all(|w| w[0] <= w[1]), "progress never goes back: {seen:?}");
    assert!(seen.iter().any(|&d| d > 0 && d < 16), "progress seen rising: {seen:?}");
    assert_eq!(last["progress"], json!({"total": 16, "queued": 0, "running": 0, "done": 16, "failed": 0}));

    for space in ["stretch", "bend"] {
        let base = format!("{location}/boundaries/{space}");
        let obj = get(addr, &format!("{base}?format=obj")).await;
        assert_eq!((obj.status, obj.headers["content-type"].as_str()), (200, "model/obj"));
        let obj = solver::mesh_io::parse_obj(&obj.text()).unwrap();
        let ply = get(addr, &format!("{base}?format=ply")).await;
        assert_eq!(ply.status, 200);
        let (ply_vertices, ply_triangles) = parse_ply(&ply.text());
        let json = get(addr, &format!("{base}?format=json")).await.json();
        assert_eq!(obj.triangles, ply_triangles);
        assert_eq!(json["triangles"].as_array().unwrap().len(), obj.triangles.len());
        for (i, v) in obj.vertices.iter().enumerate() {
            assert_eq!([v.x, v.y, v.z], ply_vertices[i]);
            assert_eq!(json["vertices"][i], json!([v.x, v.y, v.z]));
        }
        let by_accept = send(addr, "GET", &base, &[("Accept", "application/ply")], None).await;
        assert_eq!(by_accept.text(), get(addr, &format!("{base}?format=ply")).await.text());
        assert_eq!(get(addr, &base).await.headers["content-type"], "application/json");
    }
    assert_eq!(get(addr, &format!("{location}/limits")).await.json(), json!({"ok": 16, "total": 16}));
    let svg = get(addr, &format!("{location}/limits.svg")).await;
    assert_eq!((svg.status, svg.headers["content-type"].as_str()), (200, "image/svg+xml"));

    // Identical submission: the same material, 200.
    let again = post_json(addr, "/v1/materials", &submission, None).await;
    assert_eq!((again.status, again.json()["id"].as_str()), (200, Some(id.as_str())));
    let listed = get(addr, "/v1/materials").await.json();
    assert_eq!(listed["materials"].as_array().unwrap().len(), 1);

    // A done material is removed with its results and files; unknown ones are 404.
    let removed = send(addr, "DELETE", &location, &[], None).await;
    assert_eq!((removed.status, removed.body.len()), (204, 0));
    assert_eq!(get(addr, &location).await.error().0, "not_found");
    assert_eq!(get(addr, &format!("{location}/limits")).await.status, 404);
    let stored: i64 = sqlx::query_scalar(
        "SELECT (SELECT COUNT(*) FROM artifacts WHERE material_id = $1) +                 (SELECT COUNT(*) FROM results WHERE material_id = $1) +                 (SELECT COUNT(*) FROM jobs WHERE material_id = $1)",
    )
    .bind(&id)
    .fetch_one(server.queue.database().reader())
    .await
    .unwrap();
    assert_eq!(stored, 0, "the material's jobs, results and files are gone");
    assert_eq!(send(addr, "DELETE", &location, &[], None).await.status, 404);
    let unknown = get(addr, "/v1/materials/feedface/boundaries/bend").await;
    assert_eq!((unknown.status, unknown.error()), (404, ("not_found".into(), Some("id".into()))));
    server.stop().await.unwrap();
}

async fn cancelling_a_running_material(backend: Backend) {
    let db = TestDb::new(backend, "cancel-http");
    let pipeline = Arc::new(FakePipeline { sleep: Duration::from_millis(50), ..Default::default() });
    let server = serve(&db.url(), 1, pipeline, None).await;
    let submission = json!({ "spec": { "size": 1.0 }, "sampling": { "jobs": 50, "stages": 1 } });
    let location = post_json(server.addr, "/v1/materials", &submission, None).await.headers["location"].clone();
    let cancelled = send(server.addr, "DELETE", &location, &[], None).await;
    assert_eq!((cancelled.status, cancelled.json()["status"].as_str()), (200, Some("cancelled")));
    tokio::time::sleep(Duration::from_millis(200)).await;
    let body = get(server.addr, &location).await.json();
    assert_eq!((body["status"].as_str(), body["progress"]["queued"].as_u64()), (Some("cancelled"), Some(0)));
    assert_eq!(get(server.addr, &format!("{location}/limits")).await.status, 409);
    server.stop().await.unwrap();
}

async fn only_the_sampled_spaces_boundaries_are_linked_and_served(backend: Backend) {
    let db = TestDb::new(backend, "one-space");
    let server = serve(&db.url(), 1, Arc::new(FakePipeline::default()), None).await;
    let addr = server.addr;
    let submission = json!({ "spec": { "size": 1.0 }, "sampling": { "jobs": 2, "stages": 1, "spaces": ["stretch"] } });
    let reply = post_json(addr, "/v1/materials", &submission, None).await;
    assert_eq!(reply.status, 202, "{}", reply.text());
    let location = reply.headers["location"].clone();
    let links = reply.json()["links"].clone();
    assert_eq!(links["stretch"], json!(format!("{location}/boundaries/stretch")));
    assert!(links.get("bend").is_none(), "an unsampled space is advertised: {links}");
    assert_eq!(links["limits"], json!(format!("{location}/limits")));

    // Not sampled is said at once, before the material is done, and is not the generic 404.
    let early = get(addr, &format!("{location}/boundaries/bend?format=obj")).await;
    assert_eq!((early.status, early.error()), (404, ("not_sampled".into(), Some("space".into()))));
    assert!(early.json()["error"]["message"].as_str().unwrap().contains("bend space was not sampled"));

    let (_, last) = poll_until_terminal(addr, &location, Duration::from_secs(30)).await;
    assert_eq!(last["status"], "done", "{last}");
    assert!(last["links"].get("bend").is_none());
    assert_eq!(last["sampling"]["spaces"], json!(["stretch"]));
    let listed = get(addr, "/v1/materials").await.json();
    assert!(listed["materials"][0]["links"].get("bend").is_none());
    let stretch = get(addr, last["links"]["stretch"].as_str().unwrap()).await;
    assert_eq!(stretch.status, 200);
    let bend = get(addr, &format!("{location}/boundaries/bend")).await;
    assert_eq!((bend.status, bend.error().0.as_str()), (404, "not_sampled"));
    server.stop().await.unwrap();
}

on_both_backends! {
    #[tokio::test(flavor = "multi_thread", worker_threads = 4)]
    submit_poll_and_fetch_every_format,
    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    cancelling_a_running_material,
    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    only_the_sampled_spaces_boundaries_are_linked_and_served,
}
