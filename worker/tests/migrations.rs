//! A queue database written by the previous schema, with materials, results and simulations in
//! every state, opened by this one: the simulations become simulate jobs that keep their state,
//! attempts, lease, error, report and files, and nothing else changes.

mod common;

use common::TestDb;
use serde_json::json;
use sqlx::any::AnyPoolOptions;
use sqlx::migrate::Migrator;
use worker::queue::{JobKind, MaterialState, SimulationState};
use worker::{Backend, Database, Queue, QueueConfig};

/// The first migration of the current schema, which moves simulations into `jobs`.
const SIMULATION_JOBS: i64 = 20261222000000;

/// The migrations before [`SIMULATION_JOBS`] of `backend`.
fn previous_schema(backend: Backend) -> Migrator {
    let mut migrator = match backend {
        Backend::Sqlite => sqlx::migrate!("../migrations/sqlite"),
        Backend::Postgres => sqlx::migrate!("../migrations/postgres"),
    };
    migrator.migrations = migrator.migrations.iter().filter(|m| m.version < SIMULATION_JOBS).cloned().collect();
    migrator
}

/// Statements that fill the previous schema: a done material with one probe result and its
/// boundaries, and three simulations over it (done with a file, queued, running under a lease).
const OLD_ROWS: [&str; 8] = [
    "INSERT INTO materials (id, spec, sampling, status, stage, created_at, updated_at) \
     VALUES ('m1', '{\"size\":1.0}', '{}', 'done', 1, 1, 9)",
    "INSERT INTO jobs (material_id, kind, stage, seq, payload, state, attempts, max_attempts, available_at) \
     VALUES ('m1', 'probe', 0, 0, '{\"i\":0}', 'done', 1, 3, 1)",
    "INSERT INTO results (job_id, material_id, outcome, body, created_at) \
     SELECT id, 'm1', 'ok', '{\"square\":0}', 2 FROM jobs WHERE kind = 'probe'",
    "INSERT INTO artifacts (material_id, name, content_type, body) VALUES ('m1', 'bend.obj', 'model/obj', 'v')",
    "INSERT INTO simulations (id, scenario, material_id, state, attempts, max_attempts, available_at, report, \
     created_at, updated_at) VALUES ('s-done', '{\"s\":1}', 'm1', 'done', 2, 3, 10, '{\"iterations\":3}', 10, 20)",
    "INSERT INTO simulation_files (simulation_id, name, content_type, body) \
     VALUES ('s-done', 'final.obj', 'model/obj', 'v 0 0 0')",
    "INSERT INTO simulations (id, scenario, material_id, state, attempts, max_attempts, available_at, last_error, \
     created_at, updated_at) VALUES ('s-queued', '{\"s\":2}', 'm1', 'queued', 1, 3, 40, 'diverged', 30, 35)",
    "INSERT INTO simulations (id, scenario, material_id, state, attempts, max_attempts, available_at, lease_owner, \
     lease_token, lease_expires_at, created_at, updated_at) \
     VALUES ('s-running', '{\"s\":3}', 'm1', 'running', 1, 3, 50, 'w', 't', 1000, 50, 50)",
];

/// A new database of the previous schema holding [`OLD_ROWS`].
async fn old_database(backend: Backend, name: &str) -> TestDb {
    let db = TestDb::new(backend, name);
    sqlx::any::install_default_drivers();
    let url = match backend {
        Backend::Sqlite => format!("{}?mode=rwc", db.url()),
        Backend::Postgres => db.url(),
    };
    let old = AnyPoolOptions::new().max_connections(1).connect(&url).await.unwrap();
    previous_schema(backend).run(&old).await.unwrap();
    for statement in OLD_ROWS {
        sqlx::query(statement).execute(&old).await.unwrap();
    }
    old.close().await;
    db
}

async fn simulations_of_the_previous_schema_become_simulate_jobs(backend: Backend) {
    let db = old_database(backend, "migrate-simulations").await;

    let queue = Queue::new(Database::open(&db.url()).await.unwrap(), QueueConfig::default());
    let outcomes = queue.outcomes("m1", None).await.unwrap();
    assert_eq!(outcomes.len(), 1, "the probe result was kept");
    assert_eq!(outcomes[0].result, Ok(json!({"square": 0})));
    let done = queue.simulation("s-done").await.unwrap().unwrap();
    assert_eq!(
        (done.status, done.attempts, done.report, done.files, done.updated_at),
        (SimulationState::Done, 2, Some(json!({"iterations": 3})), vec!["final.obj".to_owned()], 20)
    );
    let queued = queue.simulation("s-queued").await.unwrap().unwrap();
    assert_eq!(
        (queued.status, queued.attempts, queued.error.as_deref()),
        (SimulationState::Queued, 1, Some("diverged"))
    );
    let running = queue.simulation("s-running").await.unwrap().unwrap();
    assert_eq!(running.status, SimulationState::Running);
    let listed: Vec<String> = queue.simulations(10).await.unwrap().into_iter().map(|s| s.id).collect();
    assert_eq!(listed, ["s-running", "s-queued", "s-done"]);

    // The queued simulation waits out its backoff; the running one keeps its lease until it
    // expires, then is reclaimed as a lost lease.
    assert!(queue.claim("a", 1_000, 39).await.unwrap().is_none());
    let claimed = queue.claim("a", 1_000, 40).await.unwrap().unwrap();
    assert_eq!((claimed.kind, &claimed.payload, claimed.attempt), (JobKind::Simulate, &json!({"s": 2}), 2));
    assert!(queue.claim("b", 1_000, 999).await.unwrap().is_none(), "the old lease is still held");
    let reclaimed = queue.claim("b", 1_000, 1_000).await.unwrap().unwrap();
    assert_eq!((&reclaimed.payload, reclaimed.lost_leases), (&json!({"s": 3}), 1));

    // Foreign keys hold on the migrated tables: deleting the material takes everything with it.
    assert_eq!(queue.status("m1").await.unwrap(), Some(MaterialState::Done));
    assert!(queue.delete_finished("m1").await.unwrap());
    for table in
        ["SELECT COUNT(*) FROM jobs", "SELECT COUNT(*) FROM simulations", "SELECT COUNT(*) FROM simulation_files"]
    {
        let left: i64 = sqlx::query_scalar(table).fetch_one(queue.database().reader()).await.unwrap();
        assert_eq!(left, 0, "{table}");
    }
}

/// Four processes' worth of queues opening one database of the previous schema at once: one
/// migrates it, the others find it migrated, and every queue works.
async fn queues_opening_an_old_database_at_once_migrate_it_once(backend: Backend) {
    let db = old_database(backend, "migrate-at-once").await;

    let opened = open_at_once(db.url()).await;
    for database in opened {
        let queue = Queue::new(database.expect("a queue did not open"), QueueConfig::default());
        assert_eq!(queue.simulations(10).await.unwrap().len(), 3);
    }
}

/// Opens four [`Database`]s on `url` at once.
async fn open_at_once(url: String) -> Vec<Result<Database, worker::QueueError>> {
    let tasks: Vec<_> = (0..4)
        .map(|_| {
            let url = url.clone();
            tokio::spawn(async move { Database::open(&url).await })
        })
        .collect();
    let mut opened = Vec::new();
    for task in tasks {
        opened.push(task.await.unwrap());
    }
    opened
}

on_both_backends! {
    #[tokio::test(flavor = "multi_thread", worker_threads = 4)]
    queues_opening_an_old_database_at_once_migrate_it_once,
    #[tokio::test]
    simulations_of_the_previous_schema_become_simulate_jobs,
}
