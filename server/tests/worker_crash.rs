//! A real `dim worker` process killed with SIGKILL in the middle of a probe; a second worker
//! process finishes the material, and every probe has exactly one stored result.

mod support;

use serde_json::json;
use sqlx::Row;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};
use support::fake::ScratchDb;
use worker::queue::MaterialState;
use worker::time::now_millis;
use worker::{Database, Queue, QueueConfig};

fn spawn_worker(db: &ScratchDb) -> Child {
    Command::new(env!("CARGO_BIN_EXE_dim"))
        .args(["worker", "--db", &db.url(), "--threads", "2", "--lease-secs", "1"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("start dim worker")
}

async fn running_probes(queue: &Queue) -> i64 {
    sqlx::query_scalar("SELECT COUNT(*) FROM jobs WHERE kind = 'probe' AND state = 'running'")
        .fetch_one(queue.database().reader())
        .await
        .unwrap()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_killed_worker_loses_nothing() {
    let db = ScratchDb::new("crash");
    let queue = Queue::new(Database::open(&db.url()).await.unwrap(), QueueConfig::default());
    let pipeline = server::pipeline_choice::default_pipeline();
    let path = format!("{}/../examples/threefold-chainmail.json", env!("CARGO_MANIFEST_DIR"));
    let raw: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let spec = pipeline.validate(&raw).unwrap();
    // Bending probes of the threefold chainmail take 1–3 s: long enough to die in one.
    let sampling = pipeline.validate_sampling(&json!({ "directions": 4, "levels": 1, "spaces": ["bend"] })).unwrap();
    let id = queue.submit(&spec, &sampling, now_millis()).await.unwrap().material.id;

    let mut doomed = spawn_worker(&db);
    let start = Instant::now();
    while running_probes(&queue).await == 0 {
        assert!(start.elapsed() < Duration::from_secs(30), "the worker never started a probe");
        tokio::time::sleep(Duration::from_millis(10)).await;
    }
    doomed.kill().expect("SIGKILL"); // std sends SIGKILL on Unix
    doomed.wait().unwrap();

    let mut survivor = spawn_worker(&db);
    let start = Instant::now();
    let status = loop {
        let status = queue.material(&id).await.unwrap().unwrap().status;
        if status.is_terminal() || start.elapsed() > Duration::from_secs(300) {
            break status;
        }
        tokio::time::sleep(Duration::from_millis(50)).await;
    };
    let terminated = Command::new("kill").args(["-TERM", &survivor.id().to_string()]).status().unwrap();
    assert!(terminated.success());
    assert!(survivor.wait().unwrap().success(), "SIGTERM gives a clean exit");
    assert_eq!(status, MaterialState::Done);

    let row = sqlx::query(
        "SELECT COUNT(*) AS probes, \
                SUM(CASE WHEN r.job_id IS NULL THEN 1 ELSE 0 END) AS missing, \
                MAX(j.attempts) AS attempts \
         FROM jobs j LEFT JOIN results r ON r.job_id = j.id WHERE j.material_id = $1 AND j.kind = 'probe'",
    )
    .bind(&id)
    .fetch_one(queue.database().reader())
    .await
    .unwrap();
    let results: i64 = sqlx::query_scalar("SELECT COUNT(*) FROM results WHERE material_id = $1")
        .bind(&id)
        .fetch_one(queue.database().reader())
        .await
        .unwrap();
    // 4 directions × (2 uniaxial + 2 periodic + 1 level × 2) bending probes, each with exactly
    // one result.
    assert_eq!((row.get::<i64, _>("probes"), row.get::<i64, _>("missing"), results), (24, 0, 24));
    assert!(row.get::<i64, _>("attempts") >= 2, "the killed worker's probes were reclaimed");
}
