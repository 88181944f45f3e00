//! Real `dim worker` processes killed with SIGKILL in the middle of a probe, every worker of a
//! round and the same probe in round after round; a last worker finishes the material, which
//! ends `done` with every probe's physics result (a lost lease is not a failed attempt) and
//! exactly one stored result per probe, and its log warns of each reclaimed lease.

mod support;

use serde_json::json;
use sqlx::Row;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};
use support::fake::TestDb;
use support::processes::Process;
use worker::queue::MaterialState;
use worker::time::now_millis;
use worker::{Backend, Database, Queue, QueueConfig};

/// Rounds of killing every worker: more than a job's attempts, fewer than its lost leases.
const ROUNDS: usize = 4;
const WORKERS_PER_ROUND: usize = 2;

/// A worker whose lease owners start with `name`, logging to `log`.
fn spawn_worker(db: &TestDb, name: &str, log: &Path) -> Process {
    support::processes::spawn_worker(&db.url(), name, log, &["--threads", "2", "--lease-secs", "1"])
}

/// The id of a running probe whose lease is held by a worker of round `owner` (`{owner}w{k}`), `only` that job
/// when given.
async fn running_probe(queue: &Queue, owner: &str, only: Option<i64>) -> Option<i64> {
    sqlx::query_scalar(
        "SELECT id FROM jobs WHERE kind = 'probe' AND state = 'running' AND lease_owner LIKE $1 || 'w%' \
         AND ($2 IS NULL OR id = $2) ORDER BY id LIMIT 1",
    )
    .bind(owner)
    .bind(only)
    .fetch_optional(queue.database().reader())
    .await
    .unwrap()
}

fn log_path(backend: Backend, name: &str) -> PathBuf {
    support::processes::log_path("crash", &format!("{backend:?}-{name}"))
}

async fn killing_every_worker_round_after_round_fails_no_probe(backend: Backend) {
    let db = TestDb::new(backend, "crash");
    let queue = Queue::new(Database::open(&db.url()).await.unwrap(), QueueConfig::default());
    assert!(ROUNDS as u32 > QueueConfig::default().max_attempts);
    assert!((ROUNDS as u32) < QueueConfig::default().max_lost_leases);
    let pipeline = server::pipeline_choice::default_pipeline();
    let path = format!("{}/../examples/threefold-chainmail.json", env!("CARGO_MANIFEST_DIR"));
    let raw: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let spec = pipeline.validate(&raw).unwrap();
    // Bending probes of the threefold chainmail take 1–3 s: long enough to die in one.
    let sampling = pipeline.validate_sampling(&json!({ "directions": 4, "levels": 1, "spaces": ["bend"] })).unwrap();
    let id = queue.submit(&spec, &sampling, now_millis()).await.unwrap().material.id;

    // Round 1 kills its workers inside any probe; later rounds wait for that same probe to be
    // reclaimed by one of their workers and kill them inside it again.
    let mut target = None;
    for round in 0..ROUNDS {
        let name = format!("round{round}");
        let mut workers: Vec<Process> = (0..WORKERS_PER_ROUND)
            .map(|k| spawn_worker(&db, &format!("{name}w{k}"), &log_path(backend, &format!("{name}w{k}"))))
            .collect();
        let start = Instant::now();
        let held = loop {
            if let Some(job) = running_probe(&queue, &name, target).await {
                break job;
            }
            assert!(start.elapsed() < Duration::from_secs(30), "round {round}: probe {target:?} was not reclaimed");
            tokio::time::sleep(Duration::from_millis(10)).await;
        };
        target = Some(held);
        for worker in &mut workers {
            worker.kill();
        }
    }

    let survivor_log = log_path(backend, "survivor");
    let mut survivor = spawn_worker(&db, "survivor", &survivor_log);
    let start = Instant::now();
    let material = loop {
        let material = queue.material(&id).await.unwrap().unwrap();
        if material.status.is_terminal() || start.elapsed() > Duration::from_secs(300) {
            break material;
        }
        tokio::time::sleep(Duration::from_millis(50)).await;
    };
    survivor.stop().await; // SIGTERM gives a clean exit
    assert_eq!((material.status, material.progress.failed), (MaterialState::Done, 0), "{material:?}");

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
    let results: i64 = sqlx::query_scalar("SELECT COUNT(*) FROM results WHERE material_id = $1 AND outcome = 'ok'")
        .bind(&id)
        .fetch_one(queue.database().reader())
        .await
        .unwrap();
    // 4 directions × (2 uniaxial + 2 periodic + 1 level × 2) bending probes, each with exactly
    // one result; the lost leases took no attempt.
    assert_eq!((row.get::<i64, _>("probes"), row.get::<i64, _>("missing"), results), (24, 0, 24));
    assert_eq!(row.get::<i64, _>("attempts"), 1);
    let lost: i64 = sqlx::query_scalar("SELECT lost_leases FROM jobs WHERE id = $1")
        .bind(target)
        .fetch_one(queue.database().reader())
        .await
        .unwrap();
    assert_eq!(lost, ROUNDS as i64, "the probe killed in every round lost one lease per round");

    // The last worker reclaimed the probe of the last round: a warning naming it, and no
    // colour codes in a log that is not a terminal.
    let log = std::fs::read_to_string(&survivor_log).unwrap();
    let job = format!("job={} ", target.unwrap());
    let warning = log
        .lines()
        .find(|line| line.contains("reclaimed a job whose lease expired") && line.contains(&job))
        .unwrap_or_else(|| panic!("no warning of the reclaimed lease of {job}in:\n{log}"));
    assert!(warning.contains("WARN") && warning.contains(&format!("lost_leases={ROUNDS}")), "{warning}");
    assert!(!log.contains('\u{1b}'), "ANSI escapes in a log file:\n{log}");
    for round in 0..ROUNDS {
        for k in 0..WORKERS_PER_ROUND {
            let _ = std::fs::remove_file(log_path(backend, &format!("round{round}w{k}")));
        }
    }
    let _ = std::fs::remove_file(survivor_log);
}

on_both_backends! {
    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    killing_every_worker_round_after_round_fails_no_probe,
}
