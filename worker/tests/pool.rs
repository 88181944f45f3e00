//! The worker pool against real time: concurrency across "processes" (separate connections to
//! one file), heartbeats, shutdown and restart, and on PostgreSQL idle slots woken by announced
//! work.

mod common;

use common::{FakePipeline, TestDb};
use serde_json::json;
use sqlx::Row;
use std::sync::Arc;
use std::time::{Duration, Instant};
use worker::queue::{MaterialState, SimulationState, SimulationStatus, SimulationSubmission};
use worker::time::now_millis;
use worker::work_signal::LISTENER_NAME;
use worker::{Backend, Database, Pipeline, PoolConfig, Queue, QueueConfig, WorkerPool};

async fn open(db: &TestDb) -> Queue {
    Queue::new(Database::open(&db.url()).await.unwrap(), QueueConfig { backoff_base_ms: 10, ..QueueConfig::default() })
}

fn pool_config(threads: usize, name: &str) -> PoolConfig {
    PoolConfig { poll_interval: Duration::from_millis(5), name: name.into(), ..PoolConfig::new(threads) }
}

async fn submit(queue: &Queue, name: &str, jobs: u64, stages: u64) -> String {
    let pipeline = FakePipeline::default();
    let spec = pipeline.validate(&json!({ "size": 1.0, "name": name })).unwrap();
    let sampling = pipeline.validate_sampling(&json!({ "jobs": jobs, "stages": stages })).unwrap();
    queue.submit(&spec, &sampling, now_millis()).await.unwrap().material.id
}

async fn wait_until_terminal(queue: &Queue, id: &str, limit: Duration) -> MaterialState {
    let start = Instant::now();
    loop {
        let status = queue.material(id).await.unwrap().unwrap().status;
        if status.is_terminal() || start.elapsed() > limit {
            return status;
        }
        tokio::time::sleep(Duration::from_millis(10)).await;
    }
}

/// (probe jobs, stored results, largest attempt count) of a material.
async fn counts(queue: &Queue, id: &str) -> (i64, i64, i64) {
    let row = sqlx::query(
        "SELECT (SELECT COUNT(*) FROM jobs WHERE material_id = $1 AND kind = 'probe') AS probes, \
                (SELECT COUNT(*) FROM results WHERE material_id = $1) AS results, \
                (SELECT MAX(attempts) FROM jobs WHERE material_id = $1) AS attempts",
    )
    .bind(id)
    .fetch_one(queue.database().reader())
    .await
    .unwrap();
    (row.get("probes"), row.get("results"), row.get("attempts"))
}

async fn two_pools_transition_every_stage_exactly_once(backend: Backend) {
    let db = TestDb::new(backend, "pools");
    let pipeline = Arc::new(FakePipeline { failing: vec![3], sleep: Duration::from_millis(1), ..Default::default() });
    let (first, second) = (open(&db).await, open(&db).await);
    let names = ["a", "b", "c", "d"];
    let mut ids = Vec::new();
    for name in names {
        ids.push(submit(&first, name, 12, 3).await);
    }
    let pools = [
        WorkerPool::start(first.clone(), pipeline.clone(), pool_config(3, "one")),
        WorkerPool::start(second.clone(), pipeline.clone(), pool_config(3, "two")),
    ];
    for id in &ids {
        assert_eq!(wait_until_terminal(&first, id, Duration::from_secs(60)).await, MaterialState::Done);
    }
    let mut completed = 0;
    for pool in pools {
        let report = pool.shutdown().await;
        assert_eq!((report.released, report.lost), (0, 0));
        completed += report.completed;
    }
    for (name, id) in names.iter().zip(&ids) {
        for stage in 0..=3 {
            assert_eq!(pipeline.calls(&format!("plan{stage}:\"{name}\"")), 1, "{name} stage {stage}");
        }
        assert_eq!(pipeline.calls(&format!("finish:\"{name}\"")), 1);
        assert_eq!(counts(&first, id).await.0, 36);
        assert_eq!(counts(&first, id).await.1, 36, "one result per probe");
        assert_eq!(counts(&first, id).await.2, 1, "a deterministic failure is not retried");
        let material = first.material(id).await.unwrap().unwrap();
        assert_eq!((material.progress.done, material.progress.failed), (33, 3));
    }
    // 4 materials × (4 plans + 33 good probes + 1 finish).
    assert_eq!(completed, 4 * 38);
}

async fn heartbeats_keep_a_long_job_leased(backend: Backend) {
    let db = TestDb::new(backend, "longjob");
    let queue = open(&db).await;
    let pipeline = Arc::new(FakePipeline { sleep: Duration::from_millis(700), ..Default::default() });
    let id = submit(&queue, "long", 1, 1).await;
    let short_lease = PoolConfig { lease: Duration::from_millis(300), ..pool_config(1, "one") };
    let pools = [
        WorkerPool::start(queue.clone(), pipeline.clone(), short_lease.clone()),
        WorkerPool::start(open(&db).await, pipeline.clone(), PoolConfig { name: "two".into(), ..short_lease }),
    ];
    assert_eq!(wait_until_terminal(&queue, &id, Duration::from_secs(20)).await, MaterialState::Done);
    assert_eq!(counts(&queue, &id).await.2, 1, "nobody reclaimed a job whose lease was renewed");
    for pool in pools {
        assert_eq!(pool.shutdown().await.lost, 0);
    }
}

async fn shutdown_releases_jobs_that_outlast_the_grace_period(backend: Backend) {
    let db = TestDb::new(backend, "release");
    let queue = open(&db).await;
    let pipeline = Arc::new(FakePipeline { sleep: Duration::from_secs(2), ..Default::default() });
    let id = submit(&queue, "slow", 2, 1).await;
    let config = PoolConfig { shutdown_grace: Duration::from_millis(50), ..pool_config(2, "one") };
    let pool = WorkerPool::start(queue.clone(), pipeline, config);
    let start = Instant::now();
    while queue.material(&id).await.unwrap().unwrap().progress.running < 2 {
        assert!(start.elapsed() < Duration::from_secs(10));
        tokio::time::sleep(Duration::from_millis(5)).await;
    }
    let report = pool.shutdown().await;
    assert_eq!(report.released, 2);
    let material = queue.material(&id).await.unwrap().unwrap();
    assert_eq!((material.progress.running, material.progress.queued), (0, 2));
    assert_eq!(counts(&queue, &id).await.2, 1, "a released claim is given back (only the plan's claim counts)");
}

async fn shutdown_waits_for_jobs_within_the_grace_period(backend: Backend) {
    let db = TestDb::new(backend, "graceful");
    let queue = open(&db).await;
    let pipeline = Arc::new(FakePipeline { sleep: Duration::from_millis(300), ..Default::default() });
    let id = submit(&queue, "short", 1, 1).await;
    let pool = WorkerPool::start(queue.clone(), pipeline, pool_config(1, "one"));
    while queue.material(&id).await.unwrap().unwrap().progress.running < 1 {
        tokio::time::sleep(Duration::from_millis(5)).await;
    }
    let report = pool.shutdown().await;
    assert_eq!((report.released, report.lost), (0, 0));
    assert_eq!(queue.material(&id).await.unwrap().unwrap().progress.done, 1);
}

async fn a_restarted_pool_resumes_on_the_same_database(backend: Backend) {
    let db = TestDb::new(backend, "restart");
    let pipeline = Arc::new(FakePipeline { sleep: Duration::from_millis(20), ..Default::default() });
    let id = {
        let queue = open(&db).await;
        let id = submit(&queue, "resume", 10, 2).await;
        let config = PoolConfig { shutdown_grace: Duration::ZERO, ..pool_config(1, "first") };
        let pool = WorkerPool::start(queue.clone(), pipeline.clone(), config);
        while queue.material(&id).await.unwrap().unwrap().progress.done < 3 {
            tokio::time::sleep(Duration::from_millis(5)).await;
        }
        pool.shutdown().await;
        queue.database().close().await;
        id
    };
    let queue = open(&db).await;
    let before = queue.material(&id).await.unwrap().unwrap();
    assert!(before.status == MaterialState::Running && before.progress.done >= 3);
    let pool = WorkerPool::start(queue.clone(), pipeline, pool_config(2, "second"));
    assert_eq!(wait_until_terminal(&queue, &id, Duration::from_secs(30)).await, MaterialState::Done);
    assert_eq!(counts(&queue, &id).await.1, 20);
    pool.shutdown().await;
}

async fn a_material_scoped_pool_leaves_other_materials_untouched(backend: Backend) {
    let db = TestDb::new(backend, "scoped-pool");
    let queue = open(&db).await;
    let pipeline = Arc::new(FakePipeline::default());
    let other = submit(&queue, "other", 4, 2).await;
    let mine = submit(&queue, "mine", 4, 2).await;
    let pool = WorkerPool::start(queue.only_material(&mine), pipeline.clone(), pool_config(2, "scoped"));
    assert_eq!(wait_until_terminal(&queue, &mine, Duration::from_secs(20)).await, MaterialState::Done);
    // Give the idle slots time to (wrongly) pick up the other material's plan job.
    tokio::time::sleep(Duration::from_millis(50)).await;
    pool.shutdown().await;
    assert_eq!(counts(&queue, &other).await, (0, 0, 0), "the other material's job was claimed");
    assert_eq!(queue.status(&other).await.unwrap(), Some(MaterialState::Queued));
    assert_eq!(pipeline.calls("plan0:\"other\""), 0);
}

/// Polls simulation `id` until it is done or failed.
async fn simulation_until_terminal(queue: &Queue, id: &str, limit: Duration) -> SimulationStatus {
    let start = Instant::now();
    loop {
        let status = queue.simulation(id).await.unwrap().unwrap();
        if status.status.is_terminal() || start.elapsed() > limit {
            return status;
        }
        tokio::time::sleep(Duration::from_millis(10)).await;
    }
}

async fn simulations_run_through_the_pipeline_and_fail_alone(backend: Backend) {
    let db = TestDb::new(backend, "pool-simulations");
    let queue = open(&db).await;
    let pipeline = Arc::new(FakePipeline::default());
    let pool = WorkerPool::start(queue.clone(), pipeline.clone(), pool_config(2, "simulating"));
    let material = submit(&queue, "simulated", 2, 1).await;
    assert_eq!(wait_until_terminal(&queue, &material, Duration::from_secs(20)).await, MaterialState::Done);
    let inputs = pipeline.simulation_inputs();
    let mut ids = Vec::new();
    for scenario in [json!({ "load": 1 }), json!({ "load": 2, "fail": true })] {
        match queue.submit_simulation(&scenario, &material, inputs, now_millis()).await.unwrap() {
            SimulationSubmission::Stored { status, created: true } => ids.push(status.id),
            other => panic!("not stored: {other:?}"),
        }
    }
    let done = simulation_until_terminal(&queue, &ids[0], Duration::from_secs(20)).await;
    assert_eq!(done.status, SimulationState::Done, "{done:?}");
    // The fake pipeline reports what it read: both stored boundary meshes.
    let report = done.report.unwrap();
    let sizes = report["input_bytes"].as_array().unwrap();
    assert!(sizes.len() == 2 && sizes.iter().all(|size| size.as_u64() > Some(0)), "{report}");
    assert_eq!(done.files, ["final.obj"]);
    let failed = simulation_until_terminal(&queue, &ids[1], Duration::from_secs(20)).await;
    assert_eq!(
        (failed.status, failed.attempts, failed.error.as_deref()),
        (SimulationState::Failed, 1, Some("the sheet diverged"))
    );
    pool.shutdown().await;
    assert_eq!(
        queue.status(&material).await.unwrap(),
        Some(MaterialState::Done),
        "a failed simulation failed its material"
    );
    assert_eq!(pipeline.calls("simulate"), 2);
}

on_both_backends! {
    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    simulations_run_through_the_pipeline_and_fail_alone,
    #[tokio::test(flavor = "multi_thread", worker_threads = 4)]
    two_pools_transition_every_stage_exactly_once,
    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    heartbeats_keep_a_long_job_leased,
    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    shutdown_releases_jobs_that_outlast_the_grace_period,
    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    shutdown_waits_for_jobs_within_the_grace_period,
    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    a_restarted_pool_resumes_on_the_same_database,
    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    a_material_scoped_pool_leaves_other_materials_untouched,
}

/// A pool whose idle slots, while its listener is connected, poll only once a minute: work
/// done sooner was woken by its announcement.
fn slow_poll_config(name: &str) -> PoolConfig {
    PoolConfig { listening_poll_interval: Duration::from_secs(60), ..pool_config(2, name) }
}

/// The process id of the backend a pool on `queue`'s database listens on, once it listens and
/// is not `old`; then waits a little more for the slots, woken by the connection, to go idle.
async fn listener_pid(queue: &Queue, old: Option<i32>) -> i32 {
    let start = Instant::now();
    loop {
        let pid: Option<i32> = sqlx::query_scalar(
            "SELECT pid FROM pg_stat_activity WHERE application_name = $1 AND datname = current_database() \
             AND query LIKE 'LISTEN%' AND pid <> $2",
        )
        .bind(LISTENER_NAME)
        .bind(old.unwrap_or(0))
        .fetch_optional(queue.database().reader())
        .await
        .unwrap();
        if let Some(pid) = pid {
            tokio::time::sleep(Duration::from_millis(200)).await;
            return pid;
        }
        assert!(start.elapsed() < Duration::from_secs(10), "the pool never listened for work");
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn idle_slots_on_postgres_wake_on_announced_work() {
    let Some(db) = TestDb::postgres_if_configured("announced") else { return };
    let queue = open(&db).await;
    let pool = WorkerPool::start(queue.clone(), Arc::new(FakePipeline::default()), slow_poll_config("announced"));
    listener_pid(&queue, None).await;
    let id = submit(&queue, "announced", 3, 2).await;
    assert_eq!(wait_until_terminal(&queue, &id, Duration::from_secs(10)).await, MaterialState::Done);
    // Stopping ends the idle slots' minute-long waits at once.
    let stopping = Instant::now();
    let report = pool.shutdown().await;
    assert!(stopping.elapsed() < Duration::from_secs(2), "shutdown took {:?}", stopping.elapsed());
    // 3 plans (stages 0, 1, 2), 6 probes, 1 finish.
    assert_eq!(report.completed, 10);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn work_is_done_after_the_postgres_listener_is_killed() {
    let Some(db) = TestDb::postgres_if_configured("killed") else { return };
    let queue = open(&db).await;
    let pool = WorkerPool::start(queue.clone(), Arc::new(FakePipeline::default()), slow_poll_config("killed"));
    let killed = listener_pid(&queue, None).await;
    let terminated: bool = sqlx::query_scalar("SELECT pg_terminate_backend($1)")
        .bind(killed)
        .fetch_one(queue.database().reader())
        .await
        .unwrap();
    assert!(terminated);
    let id = submit(&queue, "after-kill", 3, 2).await;
    assert_eq!(wait_until_terminal(&queue, &id, Duration::from_secs(10)).await, MaterialState::Done);
    // The listener reconnects, and announced work wakes the slots again.
    listener_pid(&queue, Some(killed)).await;
    let id = submit(&queue, "after-reconnect", 3, 2).await;
    assert_eq!(wait_until_terminal(&queue, &id, Duration::from_secs(10)).await, MaterialState::Done);
    pool.shutdown().await;
}
