//! The PostgreSQL server restarted (`pg_ctlcluster 15 main restart`) in the middle of a
//! characterization that a real `dim serve` and two `dim worker` processes run, and of a
//! `dim characterize --db` of a second material beside it: the processes ride it out, both
//! materials finish `done` with every planned probe stored once and no attempt counted for the
//! outage, each worker logs the lost connection once and its return, the server answers again,
//! and `dim characterize` writes its boundary. Alone in its test binary: the restart drops every connection to the
//! server, which would break other PostgreSQL tests running beside it.

mod support;

use serde_json::json;
use std::time::{Duration, Instant};
use support::cluster::{pg_ctlcluster, StartedAtExit};
use support::fake::TestDb;
use support::processes::{
    free_addr, log_path, spawn_characterize, spawn_serve, spawn_worker, wait_for_exit, wait_until_up, Characterization,
    Process,
};
use support::{get, post_json};
use worker::{Database, Queue, QueueConfig};

/// Probes done before the restart: the characterization is well under way, not finished.
const DONE_BEFORE_RESTART: u64 = 4;
/// How long the material may take after the restart.
const FINISH_LIMIT: Duration = Duration::from_secs(45);

/// When the database server last started.
async fn server_started_at(queue: &Queue) -> String {
    sqlx::query_scalar("SELECT CAST(pg_postmaster_start_time() AS TEXT)")
        .fetch_one(queue.database().reader())
        .await
        .expect("the database answers")
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_database_restart_mid_characterization_loses_and_doubles_nothing() {
    let Some(db) = TestDb::postgres_if_configured("restart") else { return };
    let _started = StartedAtExit;
    let queue = Queue::new(Database::open(&db.url()).await.unwrap(), QueueConfig::default());
    // 36 stretch probes of about a quarter of a second each (test build): results are stored
    // several times a second, some of them while the server restarts.
    let characterization =
        Characterization::example("square-4in1", json!({ "directions": 6, "levels": 2, "spaces": ["stretch"] }));
    let addr = free_addr();
    let mut serve = spawn_serve(&db.url(), addr, &log_path("restart", "serve"), &[]);
    let mut workers: Vec<Process> = (0..2)
        .map(|k| {
            let log = log_path("restart", &format!("w{k}"));
            spawn_worker(&db.url(), &format!("restart{k}"), &log, &["--threads", "1"])
        })
        .collect();
    wait_until_up(addr, Duration::from_secs(30)).await;
    let submitted = post_json(addr, "/v1/materials", &characterization.submission(), None).await;
    assert_eq!(submitted.status, 202, "{}", submitted.text());
    let location = submitted.headers["location"].clone();
    let id = submitted.json()["id"].as_str().unwrap().to_owned();
    // A local characterization handing its probes to the same queue, under way when the
    // database restarts.
    let local_material = Characterization::example(
        "threefold-chainmail",
        json!({ "directions": 12, "levels": 3, "spaces": ["stretch"] }),
    );
    let out = std::env::temp_dir().join(format!("dim-restart-{}-characterize", std::process::id()));
    let characterize_log = log_path("restart", "characterize");
    let local = ["--directions", "12", "--levels", "3", "--spaces", "stretch", "--threads", "1"];
    let mut characterize = spawn_characterize(&db.url(), "threefold-chainmail", &out, &characterize_log, &local);

    let start = Instant::now();
    loop {
        let body = get(addr, &location).await.json();
        assert!(body["status"] == "queued" || body["status"] == "running", "{body}");
        if body["progress"]["done"].as_u64().unwrap() >= DONE_BEFORE_RESTART {
            break;
        }
        assert!(start.elapsed() < Duration::from_secs(30), "{DONE_BEFORE_RESTART} probes not done in 30 s: {body}");
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    let before = server_started_at(&queue).await;
    let restarting = Instant::now();
    pg_ctlcluster("restart");
    let restart_took = restarting.elapsed();
    assert_ne!(server_started_at(&queue).await, before, "the database server did not restart");

    // The server answers throughout: at worst 503 `busy` for a request caught by the restart.
    let start = Instant::now();
    let mut busy = 0;
    let finished = loop {
        let reply = get(addr, &location).await;
        if reply.status == 503 {
            assert_eq!(reply.error().0, "busy", "{}", reply.text());
            busy += 1;
        } else {
            assert_eq!(reply.status, 200, "{}", reply.text());
            let body = reply.json();
            if body["status"] != "running" {
                break body;
            }
        }
        assert!(start.elapsed() < FINISH_LIMIT, "not finished {FINISH_LIMIT:?} after the restart");
        tokio::time::sleep(Duration::from_millis(50)).await;
    };
    assert_eq!(finished["status"], "done", "{finished}");
    let mesh = get(addr, &format!("{location}/boundaries/stretch?format=obj")).await;
    assert_eq!(mesh.status, 200, "{}", mesh.text());

    let exited = wait_for_exit(characterize.child(), FINISH_LIMIT).await;
    assert!(exited.is_some_and(|(status, _)| status.success()), "dim characterize: {exited:?}\n{}", characterize.log());
    assert!(out.join("stretch.obj").is_file(), "dim characterize wrote no boundary:\n{}", characterize.log());
    characterize.remove_log();
    let _ = std::fs::remove_dir_all(&out);
    let local_id = local_material.submit(&queue).await;
    assert_eq!(local_material.assert_every_probe_stored_once(&queue, &local_id).await, 0, "a local lease was lost");

    assert!(serve.is_running(), "dim serve exited:\n{}", serve.log());
    serve.stop().await;
    for worker in &mut workers {
        worker.stop().await;
    }
    let lost_leases = characterization.assert_every_probe_stored_once(&queue, &id).await;
    // The restart took seconds, the leases are 30 s: every worker kept its leases, and stored
    // every result it computed instead of dropping it.
    assert_eq!(lost_leases, 0, "a lease was lost to the restart");
    for worker in &workers {
        let text = worker.log();
        let lost: Vec<&str> =
            text.lines().filter(|line| line.contains("lost the connection to the database")).collect();
        assert_eq!(lost.len(), 1, "not one line for the outage:\n{text}");
        assert!(lost[0].contains("WARN") && lost[0].contains("retrying with backoff"), "{}", lost[0]);
        let back = text.find("the database is reachable again after");
        assert!(back.is_some_and(|back| back > text.find(lost[0]).unwrap()), "no line when it was back:\n{text}");
        for bad in ["ERROR", "panicked", "could not store", "reclaimed a job"] {
            assert!(!text.contains(bad), "{bad:?} in a worker's log:\n{text}");
        }
        worker.remove_log();
    }
    serve.remove_log();
    eprintln!("restart took {restart_took:.1?}; {busy} status polls answered 503 busy");
}
