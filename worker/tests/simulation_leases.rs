//! Simulate jobs under leases, driven step by step with explicit time: submission needs a
//! done material with the pipeline's inputs, expired leases are reclaimed as lost leases, stale
//! holders refused, retries back off, a simulation fails alone with the reason kept (its
//! material stays done), and a slot that prefers simulations gets one first.

mod common;

use common::{FakePipeline, TestDb};
use serde_json::json;
use worker::queue::{JobKind, JobOutput, MaterialState, SimulationState, SimulationStatus, SimulationSubmission};
use worker::{Artifact, Backend, Database, Pipeline, Queue, QueueConfig, QueueError, SimulationOutput};

const LEASE: i64 = 1_000;

/// A queue with one material, done (no probes; the fake pipeline's boundaries stored).
async fn queue_with_done_material(db: &TestDb) -> (Queue, String) {
    queue_with_done_material_storing(db, |_| true).await
}

/// As [`queue_with_done_material`], storing only the finished files that `keep` accepts.
async fn queue_with_done_material_storing(db: &TestDb, keep: impl Fn(&Artifact) -> bool) -> (Queue, String) {
    let config =
        QueueConfig { max_attempts: 2, backoff_base_ms: 100, backoff_max_ms: 10_000, ..QueueConfig::default() };
    let queue = Queue::new(Database::open(&db.url()).await.unwrap(), config);
    let pipeline = FakePipeline::default();
    let spec = pipeline.validate(&json!({ "size": 2.0, "name": "a" })).unwrap();
    let sampling = pipeline.validate_sampling(&json!({ "jobs": 1, "stages": 0 })).unwrap();
    let id = queue.submit(&spec, &sampling, 0).await.unwrap().material.id;
    let plan = queue.claim("w", LEASE, 0).await.unwrap().unwrap();
    queue.complete(&plan, JobOutput::Plan(Vec::new()), 1).await.unwrap();
    let finish = queue.claim("w", LEASE, 2).await.unwrap().unwrap();
    assert_eq!(finish.kind, JobKind::Finish);
    let mut artifacts: Vec<Artifact> = pipeline.finish(&spec, &sampling, &[]).unwrap();
    artifacts.retain(keep);
    queue.complete(&finish, JobOutput::Finish(artifacts), 3).await.unwrap();
    assert_eq!(queue.status(&id).await.unwrap(), Some(MaterialState::Done));
    (queue, id)
}

const INPUTS: &[&str] = &["stretch.obj", "bend.obj"];

/// Submits `scenario` over `material`, which must be stored now; its status.
async fn submitted(queue: &Queue, scenario: serde_json::Value, material: &str, now: i64) -> SimulationStatus {
    match queue.submit_simulation(&scenario, material, INPUTS, now).await.unwrap() {
        SimulationSubmission::Stored { status, created: true } => status,
        other => panic!("not stored: {other:?}"),
    }
}

async fn simulations_are_leased_reclaimed_and_failed_like_jobs(backend: Backend) {
    let db = TestDb::new(backend, "simulation-leases");
    let (queue, material) = queue_with_done_material(&db).await;
    assert_eq!(
        queue.submit_simulation(&json!({"s": 1}), "nope", INPUTS, 10).await.unwrap(),
        SimulationSubmission::UnknownMaterial
    );

    let status = submitted(&queue, json!({"s": 1}), &material, 10).await;
    assert_eq!((status.status, status.attempts), (SimulationState::Queued, 0));
    let again = queue.submit_simulation(&json!({"s": 1}), &material, INPUTS, 11).await.unwrap();
    assert!(matches!(again, SimulationSubmission::Stored { created: false, .. }), "{again:?}");
    let first = queue.claim("a", LEASE, 20).await.unwrap().unwrap();
    assert_eq!((first.kind, first.attempt, &first.payload), (JobKind::Simulate, 1, &json!({"s": 1})));
    assert!(queue.claim("b", LEASE, 1_019).await.unwrap().is_none(), "lease still valid");
    assert_eq!(queue.heartbeat(&first, LEASE, 500).await.unwrap(), 1_500);
    // Its worker dies: the reclaim is a lost lease, not a new attempt.
    let second = queue.claim("b", LEASE, 1_500).await.unwrap().unwrap();
    assert_eq!((second.id, second.attempt, second.lost_leases), (first.id, 1, 1));
    let output = |report| SimulationOutput { report, files: Vec::new() };
    let stale = queue.complete(&first, JobOutput::Simulation(output(json!({"late": true}))), 1_501).await;
    assert!(matches!(stale, Err(QueueError::LeaseLost { .. })), "{stale:?}");
    assert!(matches!(queue.heartbeat(&first, LEASE, 1_501).await, Err(QueueError::LeaseLost { .. })));
    let shown = queue.simulation(&status.id).await.unwrap().unwrap();
    assert_eq!((shown.status, shown.report), (SimulationState::Running, None), "the stale completion changed nothing");

    // A failed attempt is retried after the backoff, its error shown meanwhile; a completion
    // stores report and files, and the material stays done throughout.
    queue.fail(&second, "diverged", 1_510).await.unwrap();
    let retrying = queue.simulation(&status.id).await.unwrap().unwrap();
    assert_eq!((retrying.status, retrying.error.as_deref()), (SimulationState::Queued, Some("diverged")));
    assert!(queue.claim("a", LEASE, 1_609).await.unwrap().is_none(), "backing off");
    let retry = queue.claim("a", LEASE, 1_610).await.unwrap().unwrap();
    assert_eq!(retry.attempt, 2);
    let file = Artifact { name: "final.obj".into(), content_type: "model/obj".into(), body: b"v 0 0 0\n".to_vec() };
    let finished = SimulationOutput { report: json!({"iterations": 3}), files: vec![file.clone()] };
    queue.complete(&retry, JobOutput::Simulation(finished), 1_700).await.unwrap();
    let done = queue.simulation(&status.id).await.unwrap().unwrap();
    assert_eq!(
        (done.status, done.attempts, done.report, done.files, done.updated_at),
        (SimulationState::Done, 2, Some(json!({"iterations": 3})), vec!["final.obj".to_owned()], 1_700)
    );
    assert_eq!(queue.simulation_file(&status.id, "final.obj").await.unwrap(), Some(file));

    // The pipeline's final answer fails the simulation alone, with its error kept.
    let doomed = submitted(&queue, json!({"s": 2}), &material, 2_000).await;
    let attempt = queue.claim("a", LEASE, 2_000).await.unwrap().unwrap();
    queue.fail_finally(&attempt, "the sheet diverged", 2_010).await.unwrap();
    let failed = queue.simulation(&doomed.id).await.unwrap().unwrap();
    assert_eq!((failed.status, failed.error.as_deref()), (SimulationState::Failed, Some("the sheet diverged")));
    assert_eq!(queue.status(&material).await.unwrap(), Some(MaterialState::Done));
    let listed: Vec<String> = queue.simulations(10).await.unwrap().into_iter().map(|s| s.id).collect();
    assert_eq!(listed, [doomed.id, status.id], "newest first");
}

async fn a_simulation_whose_workers_keep_dying_fails_alone(backend: Backend) {
    let db = TestDb::new(backend, "simulation-abandoned");
    let (queue, material) = queue_with_done_material(&db).await;
    let queue = Queue::new(queue.database().clone(), QueueConfig { max_lost_leases: 1, ..QueueConfig::default() });
    let status = submitted(&queue, json!({"s": 1}), &material, 10).await;
    queue.claim("a", LEASE, 20).await.unwrap().unwrap();
    queue.claim("b", LEASE, 1_020).await.unwrap().unwrap();
    assert!(queue.claim("c", LEASE, 2_020).await.unwrap().is_none(), "its lost leases are spent");
    assert_eq!(queue.fail_exhausted_leases(2_020).await.unwrap(), 1);
    let failed = queue.simulation(&status.id).await.unwrap().unwrap();
    assert_eq!(failed.status, SimulationState::Failed);
    assert!(failed.error.as_deref().is_some_and(|e| e.contains("stopped responding")), "{failed:?}");
    assert_eq!(queue.status(&material).await.unwrap(), Some(MaterialState::Done));
}

async fn a_material_without_a_bending_boundary_cannot_be_simulated(backend: Backend) {
    let db = TestDb::new(backend, "simulation-no-bend");
    let (queue, material) = queue_with_done_material_storing(&db, |artifact| !artifact.name.starts_with("bend")).await;
    assert_eq!(
        queue.submit_simulation(&json!({"s": 1}), &material, INPUTS, 10).await.unwrap(),
        SimulationSubmission::MaterialLacksBoundary("bend.obj")
    );
    assert!(queue.claim("a", LEASE, 20).await.unwrap().is_none(), "nothing was stored");
}

async fn a_material_scoped_queue_claims_only_simulations_over_its_material(backend: Backend) {
    let db = TestDb::new(backend, "simulation-scope");
    let (queue, material) = queue_with_done_material(&db).await;
    let status = submitted(&queue, json!({"s": 1}), &material, 10).await;
    assert!(queue.only_material("another").claim("a", LEASE, 20).await.unwrap().is_none());
    let claimed = queue.only_material(&material).claim("a", LEASE, 20).await.unwrap().unwrap();
    assert_eq!(claimed.kind, JobKind::Simulate);
    let shown = queue.simulation(&status.id).await.unwrap().unwrap();
    assert_eq!(shown.status, SimulationState::Running);
}

async fn a_slot_preferring_simulations_takes_one_before_older_probes(backend: Backend) {
    let db = TestDb::new(backend, "simulation-preference");
    let (queue, material) = queue_with_done_material(&db).await;
    let pipeline = FakePipeline::default();
    let spec = pipeline.validate(&json!({ "size": 3.0, "name": "b" })).unwrap();
    let sampling = pipeline.validate_sampling(&json!({ "jobs": 2, "stages": 1 })).unwrap();
    queue.submit(&spec, &sampling, 30).await.unwrap();
    submitted(&queue, json!({"s": 1}), &material, 40).await;
    let oldest = queue.claim("a", LEASE, 50).await.unwrap().unwrap();
    assert_eq!(oldest.kind, JobKind::Plan, "plain claims take the oldest job");
    let preferred = queue.claim_preferring_simulations("b", LEASE, 50).await.unwrap().unwrap();
    assert_eq!(preferred.kind, JobKind::Simulate);
}

on_both_backends! {
    #[tokio::test]
    simulations_are_leased_reclaimed_and_failed_like_jobs,
    #[tokio::test]
    a_simulation_whose_workers_keep_dying_fails_alone,
    #[tokio::test]
    a_slot_preferring_simulations_takes_one_before_older_probes,
    #[tokio::test]
    a_material_without_a_bending_boundary_cannot_be_simulated,
    #[tokio::test]
    a_material_scoped_queue_claims_only_simulations_over_its_material,
}
