//! `dim serve` and `dim worker` started while the PostgreSQL server is down (`pg_ctlcluster 15
//! main stop`), as when they start beside it: each says once that it cannot reach the database
//! and keeps trying, and both come up once the server is started, the server answering and the
//! worker running a job. Alone in its test binary: stopping the server would break other
//! PostgreSQL tests running beside it.

mod support;

use serde_json::json;
use std::time::{Duration, Instant};
use support::cluster::{pg_ctlcluster, StartedAtExit};
use support::fake::TestDb;
use support::processes::{free_addr, log_path, spawn_serve, spawn_worker, wait_until_up, Process};
use support::{get, poll_until_terminal, post_json};

/// Waits up to `limit` until `process` has logged `text`, asserting that it keeps running.
async fn wait_for_log(process: &mut Process, text: &str, limit: Duration) {
    let start = Instant::now();
    while !process.log().contains(text) {
        assert!(process.is_running(), "it exited instead of waiting:\n{}", process.log());
        assert!(start.elapsed() < limit, "{text:?} not logged within {limit:?}:\n{}", process.log());
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn serve_and_worker_started_before_the_database_wait_for_it() {
    let Some(db) = TestDb::postgres_if_configured("startup") else { return };
    let _started = StartedAtExit;
    pg_ctlcluster("stop");
    let addr = free_addr();
    let mut serve = spawn_serve(&db.url(), addr, &log_path("startup", "serve"), &[]);
    let mut worker = spawn_worker(&db.url(), "startup", &log_path("startup", "worker"), &["--threads", "1"]);
    for process in [&mut serve, &mut worker] {
        wait_for_log(process, "cannot reach the database", Duration::from_secs(20)).await;
    }
    assert!(tokio::net::TcpStream::connect(addr).await.is_err(), "dim serve listened without its database");

    pg_ctlcluster("start");
    wait_until_up(addr, Duration::from_secs(30)).await;
    wait_for_log(&mut worker, "worker running", Duration::from_secs(30)).await;
    for process in [&serve, &worker] {
        let log = process.log();
        assert_eq!(log.matches("cannot reach the database").count(), 1, "not one warning while waiting:\n{log}");
        assert!(log.contains("reached the database at postgres://"), "no line when it was reached:\n{log}");
    }
    // Both work: a small real material submitted through the server, characterized by the
    // worker.
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../examples/threefold-chainmail.json");
    let spec: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let submission = json!({ "spec": spec, "sampling": { "directions": 3, "levels": 0, "spaces": ["stretch"] } });
    let reply = post_json(addr, "/v1/materials", &submission, None).await;
    assert_eq!(reply.status, 202, "{}", reply.text());
    let location = reply.headers["location"].clone();
    let (_, finished) = poll_until_terminal(addr, &location, Duration::from_secs(30)).await;
    assert_eq!(finished["status"], "done", "{finished}");
    assert_eq!(get(addr, &format!("{location}/boundaries/stretch")).await.status, 200);
    for process in [&mut serve, &mut worker] {
        process.stop().await;
        process.remove_log();
    }
}
