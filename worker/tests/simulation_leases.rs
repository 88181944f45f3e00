//! Simulation jobs under leases, driven step by step with explicit time: submission needs a
//! done material, expired leases are reclaimed, stale holders refused, retries back off, and
//! a simulation whose workers keep dying fails with the reason kept.

mod common;

use common::{FakePipeline, TestDb};
use serde_json::json;
use worker::queue::{JobKind, JobOutput, MaterialState, SimulationState, SimulationSubmission};
use worker::{Artifact, Backend, Database, Pipeline, Queue, QueueConfig, QueueError};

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

async fn simulations_are_leased_reclaimed_and_failed_like_jobs(backend: Backend) {
    let db = TestDb::new(backend, "simulation-leases");
    let (queue, material) = queue_with_done_material(&db).await;
    assert_eq!(
        queue.submit_simulation(&json!({"s": 1}), "nope", 10).await.unwrap(),
        SimulationSubmission::UnknownMaterial
    );

    let SimulationSubmission::Stored { status, created: true } =
        queue.submit_simulation(&json!({"s": 1}), &material, 10).await.unwrap()
    else {
        panic!("not stored")
    };
    assert_eq!(status.status, SimulationState::Queued);
    let first = queue.claim_simulation("a", LEASE, 20).await.unwrap().unwrap();
    assert_eq!((first.id.as_str(), first.attempt), (status.id.as_str(), 1));
    assert!(queue.claim_simulation("b", LEASE, 1_019).await.unwrap().is_none(), "lease still valid");
    assert_eq!(queue.heartbeat_simulation(&first, LEASE, 500).await.unwrap(), 1_500);
    let second = queue.claim_simulation("b", LEASE, 1_500).await.unwrap().unwrap();
    assert_eq!(second.attempt, 2);
    let stale = queue.complete_simulation(&first, &json!({"late": true}), &[], 1_501).await;
    assert!(matches!(stale, Err(QueueError::SimulationLeaseLost { .. })), "{stale:?}");
    assert!(matches!(
        queue.heartbeat_simulation(&first, LEASE, 1_501).await,
        Err(QueueError::SimulationLeaseLost { .. })
    ));
    let shown = queue.simulation(&status.id).await.unwrap().unwrap();
    assert_eq!((shown.status, shown.report), (SimulationState::Running, None), "the stale completion changed nothing");

    // The second holder dies too: its last attempt's lease expires and the simulation fails.
    assert!(queue.claim_simulation("c", LEASE, 2_500).await.unwrap().is_none());
    let failed = queue.simulation(&status.id).await.unwrap().unwrap();
    assert_eq!(failed.status, SimulationState::Failed);
    assert!(failed.error.unwrap().contains("stopped responding (2 attempts)"));

    // A failed attempt is retried after the backoff; a completion stores report and files.
    let SimulationSubmission::Stored { status, .. } =
        queue.submit_simulation(&json!({"s": 2}), &material, 3_000).await.unwrap()
    else {
        panic!("not stored")
    };
    let attempt = queue.claim_simulation("a", LEASE, 3_000).await.unwrap().unwrap();
    queue.fail_simulation(&attempt, "diverged", 3_010).await.unwrap();
    assert!(queue.claim_simulation("a", LEASE, 3_109).await.unwrap().is_none(), "backing off");
    let retry = queue.claim_simulation("a", LEASE, 3_110).await.unwrap().unwrap();
    let file = Artifact { name: "final.obj".into(), content_type: "model/obj".into(), body: b"v 0 0 0\n".to_vec() };
    queue.complete_simulation(&retry, &json!({"iterations": 3}), std::slice::from_ref(&file), 3_200).await.unwrap();
    let done = queue.simulation(&status.id).await.unwrap().unwrap();
    assert_eq!(
        (done.status, done.report, done.files),
        (SimulationState::Done, Some(json!({"iterations": 3})), vec!["final.obj".to_owned()])
    );
    assert_eq!(queue.simulation_file(&status.id, "final.obj").await.unwrap(), Some(file));
}

async fn a_material_without_a_bending_boundary_cannot_be_simulated(backend: Backend) {
    let db = TestDb::new(backend, "simulation-no-bend");
    let (queue, material) = queue_with_done_material_storing(&db, |artifact| !artifact.name.starts_with("bend")).await;
    assert_eq!(
        queue.submit_simulation(&json!({"s": 1}), &material, 10).await.unwrap(),
        SimulationSubmission::MaterialLacksBoundary("bend.obj")
    );
    assert!(queue.claim_simulation("a", LEASE, 20).await.unwrap().is_none(), "nothing was stored");
}

async fn a_material_scoped_queue_claims_only_simulations_over_its_material(backend: Backend) {
    let db = TestDb::new(backend, "simulation-scope");
    let (queue, material) = queue_with_done_material(&db).await;
    let SimulationSubmission::Stored { status, .. } =
        queue.submit_simulation(&json!({"s": 1}), &material, 10).await.unwrap()
    else {
        panic!("not stored")
    };
    assert!(queue.only_material("another").claim_simulation("a", LEASE, 20).await.unwrap().is_none());
    let claimed = queue.only_material(&material).claim_simulation("a", LEASE, 20).await.unwrap().unwrap();
    assert_eq!(claimed.id, status.id);
}

on_both_backends! {
    #[tokio::test]
    simulations_are_leased_reclaimed_and_failed_like_jobs,
    #[tokio::test]
    a_material_without_a_bending_boundary_cannot_be_simulated,
    #[tokio::test]
    a_material_scoped_queue_claims_only_simulations_over_its_material,
}
