//! Leases, retries, stage transitions and cancellation, driven step by step with explicit time.

mod common;

use common::{FakePipeline, TestDb};
use serde_json::{json, Value};
use worker::queue::{CancelOutcome, ClaimedJob, JobKind, JobOutput, MaterialState, Submitted};
use worker::{Backend, Database, Pipeline, Queue, QueueConfig, QueueError};

const LEASE: i64 = 1_000;

async fn queue(db: &TestDb, config: QueueConfig) -> Queue {
    Queue::new(Database::open(&db.url()).await.unwrap(), config)
}

fn config() -> QueueConfig {
    QueueConfig { max_attempts: 3, max_lost_leases: 4, backoff_base_ms: 100, backoff_max_ms: 10_000 }
}

async fn submit(queue: &Queue, jobs: u64, stages: u64) -> String {
    submit_full(queue, jobs, stages, 0).await.material.id
}

async fn submit_full(queue: &Queue, jobs: u64, stages: u64, now: i64) -> Submitted {
    let pipeline = FakePipeline::default();
    let spec = pipeline.validate(&json!({ "size": 2.0, "name": "a" })).unwrap();
    let sampling = pipeline.validate_sampling(&json!({ "jobs": jobs, "stages": stages })).unwrap();
    queue.submit(&spec, &sampling, now).await.unwrap()
}

/// Claims and completes a plan job as the fake pipeline would plan it.
async fn plan(queue: &Queue, job: &ClaimedJob, jobs: u64, stages: u64, now: i64) {
    assert_eq!(job.kind, JobKind::Plan);
    let probes: Vec<Value> = if u64::from(job.stage) < stages {
        (0..jobs).map(|i| json!({ "stage": job.stage, "i": i })).collect()
    } else {
        Vec::new()
    };
    queue.complete(job, JobOutput::Plan(probes), now).await.unwrap();
}

async fn expired_lease_is_reclaimed_and_the_stale_holder_is_refused(backend: Backend) {
    let db = TestDb::new(backend, "reclaim");
    let queue = queue(&db, config()).await;
    submit(&queue, 2, 1).await;
    let first = queue.claim("a", LEASE, 0).await.unwrap().unwrap();
    assert_eq!(first.attempt, 1);
    assert!(queue.claim("b", LEASE, 999).await.unwrap().is_none(), "lease still valid");
    let second = queue.claim("b", LEASE, 1_000).await.unwrap().unwrap();
    assert_eq!((second.id, second.attempt, second.lost_leases), (first.id, 1, 1));
    assert_ne!(second.lease_token, first.lease_token);
    let stale = queue.complete(&first, JobOutput::Plan(vec![json!({"i": 0})]), 1_001).await;
    assert!(matches!(stale, Err(QueueError::LeaseLost { .. })));
    assert!(matches!(queue.heartbeat(&first, LEASE, 1_001).await, Err(QueueError::LeaseLost { .. })));
    // The refused completion changed nothing: no probes were planned.
    assert!(queue.claim("c", LEASE, 1_002).await.unwrap().is_none());
    plan(&queue, &second, 2, 1, 1_003).await;
    assert_eq!(queue.claim("c", LEASE, 1_004).await.unwrap().unwrap().kind, JobKind::Probe);
}

async fn heartbeats_keep_the_lease(backend: Backend) {
    let db = TestDb::new(backend, "heartbeat");
    let queue = queue(&db, config()).await;
    submit(&queue, 1, 1).await;
    let job = queue.claim("a", LEASE, 0).await.unwrap().unwrap();
    assert_eq!(queue.heartbeat(&job, LEASE, 900).await.unwrap(), 1_900);
    assert!(queue.claim("b", LEASE, 1_500).await.unwrap().is_none());
    assert!(queue.claim("b", LEASE, 1_900).await.unwrap().is_some());
}

async fn transient_failures_back_off_then_fail_the_material(backend: Backend) {
    let db = TestDb::new(backend, "retry");
    let queue = queue(&db, config()).await;
    let id = submit(&queue, 1, 1).await;
    let planner = queue.claim("a", LEASE, 0).await.unwrap().unwrap();
    plan(&queue, &planner, 1, 1, 0).await;
    let mut now = 10;
    for attempt in 1..=3 {
        let probe = queue.claim("a", LEASE, now).await.unwrap().unwrap();
        assert_eq!((probe.kind, probe.attempt), (JobKind::Probe, attempt));
        queue.fail(&probe, &format!("database unreachable {attempt}"), now).await.unwrap();
        let delay = config().backoff_ms(attempt);
        if attempt < 3 {
            assert!(queue.claim("a", LEASE, now + delay - 1).await.unwrap().is_none(), "backoff honoured");
            assert_eq!(queue.material(&id).await.unwrap().unwrap().progress.queued, 1);
        }
        now += delay;
    }
    // A probe that never ran is no physics result: the material fails instead of finishing
    // without it, and no result is stored.
    let material = queue.material(&id).await.unwrap().unwrap();
    assert_eq!(material.status, MaterialState::Failed);
    assert!(material.error.as_deref().unwrap().ends_with("did not run: database unreachable 3"), "{material:?}");
    assert!(queue.outcomes(&id, None).await.unwrap().is_empty());
    assert!(queue.claim("a", LEASE, now).await.unwrap().is_none());
}

async fn a_probe_failed_by_its_physics_ends_its_stage_with_the_error_kept(backend: Backend) {
    let db = TestDb::new(backend, "physics-failure");
    let queue = queue(&db, config()).await;
    let id = submit(&queue, 1, 1).await;
    let planner = queue.claim("a", LEASE, 0).await.unwrap().unwrap();
    plan(&queue, &planner, 1, 1, 0).await;
    let probe = queue.claim("a", LEASE, 1).await.unwrap().unwrap();
    queue.fail_finally(&probe, "diverged", 2).await.unwrap();
    let material = queue.material(&id).await.unwrap().unwrap();
    assert_eq!((material.status, material.progress.failed), (MaterialState::Running, 1));
    assert_eq!(material.probe_errors[0].error, "diverged");
    let next = queue.claim("a", LEASE, 3).await.unwrap().unwrap();
    assert_eq!((next.kind, next.stage), (JobKind::Plan, 1));
    assert_eq!(queue.outcomes(&id, None).await.unwrap()[0].result, Err("diverged".to_string()));
}

async fn stages_run_in_order_and_finish_stores_artifacts(backend: Backend) {
    let db = TestDb::new(backend, "stages");
    let queue = queue(&db, config()).await;
    let id = submit(&queue, 2, 2).await;
    let pipeline = FakePipeline::default();
    let (spec, sampling) = queue.inputs(&id).await.unwrap().unwrap();
    let mut now = 0;
    let mut kinds = Vec::new();
    while let Some(job) = queue.claim("a", LEASE, now).await.unwrap() {
        kinds.push((job.kind, job.stage));
        let output = match job.kind {
            JobKind::Plan => {
                let earlier = queue.outcomes(&id, Some(job.stage)).await.unwrap();
                JobOutput::Plan(pipeline.plan(&spec, &sampling, job.stage, &earlier).unwrap())
            }
            JobKind::Probe => JobOutput::Probe(pipeline.run(&spec, &job.payload).unwrap()),
            JobKind::Finish => {
                let all = queue.outcomes(&id, None).await.unwrap();
                JobOutput::Finish(pipeline.finish(&spec, &sampling, &all).unwrap())
            }
            JobKind::Simulate => panic!("no simulation was submitted"),
        };
        if job.kind == JobKind::Probe && now == 1 {
            assert_eq!(queue.material(&id).await.unwrap().unwrap().status, MaterialState::Running);
        }
        queue.complete(&job, output, now).await.unwrap();
        now += 1;
    }
    use JobKind::*;
    assert_eq!(kinds, [(Plan, 0), (Probe, 0), (Probe, 0), (Plan, 1), (Probe, 1), (Probe, 1), (Plan, 2), (Finish, 2)]);
    let material = queue.material(&id).await.unwrap().unwrap();
    assert_eq!(material.status, MaterialState::Done);
    assert_eq!((material.progress.total, material.progress.done), (4, 4));
    let limits = queue.artifact(&id, "limits.json").await.unwrap().unwrap();
    assert_eq!(serde_json::from_slice::<Value>(&limits.body).unwrap(), json!({"ok": 4, "total": 4}));
    assert!(queue.artifact(&id, "nope.obj").await.unwrap().is_none());
}

async fn a_plan_that_keeps_failing_fails_the_material(backend: Backend) {
    let db = TestDb::new(backend, "planfail");
    let queue = queue(&db, QueueConfig { max_attempts: 1, ..config() }).await;
    let id = submit(&queue, 1, 1).await;
    let job = queue.claim("a", LEASE, 0).await.unwrap().unwrap();
    queue.fail(&job, "planning refused", 0).await.unwrap();
    let material = queue.material(&id).await.unwrap().unwrap();
    assert_eq!(material.status, MaterialState::Failed);
    assert_eq!(material.error.as_deref(), Some("planning refused"));
    assert!(queue.claim("a", LEASE, 1_000_000).await.unwrap().is_none());
}

async fn lost_leases_are_counted_apart_from_attempts_and_their_budget_fails_the_material(backend: Backend) {
    let db = TestDb::new(backend, "exhausted");
    // Fewer attempts than lost leases: reclaims must not use up attempts.
    let queue = queue(&db, QueueConfig { max_attempts: 1, max_lost_leases: 4, ..config() }).await;
    let id = submit(&queue, 1, 1).await;
    let first = queue.claim("a", LEASE, 0).await.unwrap().unwrap();
    assert_eq!((first.attempt, first.lost_leases), (1, 0));
    for lost in 1..=4 {
        let reclaimed = queue.claim("b", LEASE, i64::from(lost) * LEASE).await.unwrap().unwrap();
        assert_eq!((reclaimed.id, reclaimed.attempt, reclaimed.lost_leases), (first.id, 1, lost));
        assert_eq!(queue.fail_exhausted_leases(i64::from(lost) * LEASE).await.unwrap(), 0);
    }
    assert!(queue.claim("c", LEASE, 5 * LEASE).await.unwrap().is_none(), "no fifth reclaim");
    assert_eq!(queue.fail_exhausted_leases(5 * LEASE).await.unwrap(), 1);
    let material = queue.material(&id).await.unwrap().unwrap();
    assert_eq!(material.status, MaterialState::Failed);
    assert!(material.error.unwrap().contains("stopped responding (5 lost leases)"));
}

async fn cancel_removes_queued_jobs_and_refuses_running_ones(backend: Backend) {
    let db = TestDb::new(backend, "cancel");
    let queue = queue(&db, config()).await;
    let id = submit(&queue, 3, 1).await;
    let planner = queue.claim("a", LEASE, 0).await.unwrap().unwrap();
    plan(&queue, &planner, 3, 1, 0).await;
    let running = queue.claim("a", LEASE, 1).await.unwrap().unwrap();
    let CancelOutcome::Cancelled(material) = queue.cancel(&id, 2).await.unwrap() else { panic!("not cancelled") };
    assert_eq!(material.status, MaterialState::Cancelled);
    assert_eq!(material.progress.total, 0);
    let refused = queue.complete(&running, JobOutput::Probe(json!(1)), 3).await;
    assert!(matches!(refused, Err(QueueError::LeaseLost { .. })));
    assert!(queue.claim("b", LEASE, 10_000).await.unwrap().is_none());
    assert!(matches!(queue.cancel(&id, 4).await.unwrap(), CancelOutcome::Cancelled(_)));
    assert_eq!(queue.cancel("0123", 4).await.unwrap(), CancelOutcome::NotFound);
}

/// A cancellation racing a material's first claim (which marks the material running) ends
/// without a database error whichever wins, and leaves nothing to run.
async fn cancelling_while_a_worker_claims_never_deadlocks(backend: Backend) {
    let db = TestDb::new(backend, "cancel-race");
    let queue = queue(&db, config()).await;
    for jobs in 1..=40 {
        let id = submit(&queue, jobs, 1).await;
        let (claimed, cancelled) = tokio::join!(queue.claim("a", LEASE, 1), queue.cancel(&id, 1));
        let (claimed, cancelled) = (claimed.unwrap(), cancelled.unwrap());
        assert!(matches!(cancelled, CancelOutcome::Cancelled(_)), "round {jobs}: {cancelled:?}");
        let material = queue.material(&id).await.unwrap().unwrap();
        assert_eq!(
            (material.status, material.progress.queued, material.progress.running),
            (MaterialState::Cancelled, 0, 0)
        );
        if let Some(job) = claimed {
            let refused = queue.complete(&job, JobOutput::Plan(vec![json!({"i": 0})]), 2).await;
            assert!(matches!(refused, Err(QueueError::LeaseLost { .. })), "round {jobs}: {refused:?}");
        }
    }
}

async fn identical_submissions_return_the_same_material(backend: Backend) {
    let db = TestDb::new(backend, "dedupe");
    let queue = queue(&db, config()).await;
    let spec = json!({ "size": 1.0 });
    let first = queue.submit(&spec, &json!({"jobs": 1}), 0).await.unwrap();
    let again = queue.submit(&spec, &json!({"jobs": 1}), 5).await.unwrap();
    let other = queue.submit(&spec, &json!({"jobs": 2}), 6).await.unwrap();
    assert!(first.created && !again.created && other.created);
    assert_eq!(first.material.id, again.material.id);
    assert_ne!(first.material.id, other.material.id);
    assert_eq!(queue.materials(10).await.unwrap().len(), 2);
}

/// Claims the next job, which must be of `kind`.
async fn claim_kind(queue: &Queue, kind: JobKind, now: i64) -> ClaimedJob {
    let job = queue.claim("w", LEASE, now).await.unwrap().expect("a job is ready");
    assert_eq!(job.kind, kind, "claimed {job:?}");
    job
}

async fn resubmitting_a_failed_material_reruns_only_what_failed(backend: Backend) {
    let db = TestDb::new(backend, "resume-failed");
    let queue = queue(&db, QueueConfig { max_attempts: 1, ..config() }).await;
    let id = submit(&queue, 2, 1).await;
    plan(&queue, &claim_kind(&queue, JobKind::Plan, 0).await, 2, 1, 0).await;
    let good = claim_kind(&queue, JobKind::Probe, 1).await;
    queue.complete(&good, JobOutput::Probe(json!({"kept": true})), 2).await.unwrap();
    let bad = claim_kind(&queue, JobKind::Probe, 3).await;
    queue.fail_finally(&bad, "did not converge", 4).await.unwrap();
    plan(&queue, &claim_kind(&queue, JobKind::Plan, 5).await, 2, 1, 5).await;
    let finish = claim_kind(&queue, JobKind::Finish, 6).await;
    queue.fail(&finish, "too few probes", 7).await.unwrap();
    assert_eq!(queue.material(&id).await.unwrap().unwrap().status, MaterialState::Failed);

    let again = submit_full(&queue, 2, 1, 10).await;
    assert!(!again.created && again.resumed);
    assert_eq!(again.material.status, MaterialState::Queued);
    assert_eq!(again.material.error, None);
    assert_eq!((again.material.progress.done, again.material.progress.queued), (1, 1));
    // The stage is planned again; the unchanged finished probe is kept, the failed one reruns.
    plan(&queue, &claim_kind(&queue, JobKind::Plan, 11).await, 2, 1, 11).await;
    let rerun = claim_kind(&queue, JobKind::Probe, 12).await;
    assert_eq!(rerun.id, bad.id);
    queue.complete(&rerun, JobOutput::Probe(json!({"second": true})), 13).await.unwrap();
    plan(&queue, &claim_kind(&queue, JobKind::Plan, 14).await, 2, 1, 14).await;
    let finish = claim_kind(&queue, JobKind::Finish, 15).await;
    let outcomes = queue.outcomes(&id, None).await.unwrap();
    let results: Vec<_> = outcomes.iter().map(|outcome| outcome.result.clone()).collect();
    assert_eq!(results, [Ok(json!({"kept": true})), Ok(json!({"second": true}))]);
    queue.complete(&finish, JobOutput::Finish(Vec::new()), 16).await.unwrap();
    assert_eq!(queue.material(&id).await.unwrap().unwrap().status, MaterialState::Done);
    // A done material is not resumed.
    assert!(!submit_full(&queue, 2, 1, 17).await.resumed);
}

async fn resubmitting_a_cancelled_material_restores_the_removed_probes(backend: Backend) {
    let db = TestDb::new(backend, "resume-cancelled");
    let queue = queue(&db, config()).await;
    let id = submit(&queue, 3, 1).await;
    plan(&queue, &claim_kind(&queue, JobKind::Plan, 0).await, 3, 1, 0).await;
    let done = claim_kind(&queue, JobKind::Probe, 1).await;
    queue.complete(&done, JobOutput::Probe(json!(1)), 2).await.unwrap();
    assert!(matches!(queue.cancel(&id, 3).await.unwrap(), CancelOutcome::Cancelled(_)));

    assert!(submit_full(&queue, 3, 1, 4).await.resumed);
    plan(&queue, &claim_kind(&queue, JobKind::Plan, 5).await, 3, 1, 5).await;
    let material = queue.material(&id).await.unwrap().unwrap();
    assert_eq!((material.progress.total, material.progress.done, material.progress.queued), (3, 1, 2));
    for now in 6..8 {
        let probe = claim_kind(&queue, JobKind::Probe, now).await;
        assert_ne!(probe.id, done.id, "the finished probe is not run again");
        queue.complete(&probe, JobOutput::Probe(json!(now)), now).await.unwrap();
    }
    assert_eq!(claim_kind(&queue, JobKind::Plan, 8).await.stage, 1);
}

/// Submits a one-stage material named `name` with `jobs` probes.
async fn submit_named(queue: &Queue, name: &str, jobs: u64) -> String {
    let pipeline = FakePipeline::default();
    let spec = pipeline.validate(&json!({ "size": 2.0, "name": name })).unwrap();
    let sampling = pipeline.validate_sampling(&json!({ "jobs": jobs, "stages": 1 })).unwrap();
    queue.submit(&spec, &sampling, 0).await.unwrap().material.id
}

async fn a_material_scoped_queue_claims_and_reclaims_only_that_material(backend: Backend) {
    let db = TestDb::new(backend, "scoped-claim");
    let queue = queue(&db, config()).await;
    let other = submit_named(&queue, "other", 1).await;
    let mine = submit_named(&queue, "mine", 1).await;
    let scoped = queue.only_material(&mine);
    // The other material's plan job is older, but out of scope.
    let planner = scoped.claim("s", LEASE, 1).await.unwrap().unwrap();
    assert_eq!(planner.material_id, mine);
    assert!(scoped.claim("s", LEASE, 1).await.unwrap().is_none(), "claimed another material's job");
    // Both plan jobs' leases expire, the other one's first: the scoped queue reclaims its own.
    let foreign = queue.claim("u", LEASE, 0).await.unwrap().unwrap();
    assert_eq!(foreign.material_id, other);
    let reclaimed = scoped.claim("s", LEASE, 2 * LEASE).await.unwrap().unwrap();
    assert_eq!((reclaimed.material_id.as_str(), reclaimed.lost_leases), (mine.as_str(), 1));
    assert!(scoped.claim("s", LEASE, 2 * LEASE).await.unwrap().is_none(), "reclaimed another material's job");
    assert_eq!(queue.claim("u", LEASE, 2 * LEASE).await.unwrap().unwrap().material_id, other);
}

async fn a_material_scoped_queue_fails_only_its_own_exhausted_leases(backend: Backend) {
    let db = TestDb::new(backend, "scoped-exhausted");
    let queue = queue(&db, QueueConfig { max_lost_leases: 0, ..config() }).await;
    let other = submit_named(&queue, "other", 1).await;
    let mine = submit_named(&queue, "mine", 1).await;
    queue.claim("u", LEASE, 0).await.unwrap().unwrap();
    queue.claim("u", LEASE, 0).await.unwrap().unwrap();
    assert_eq!(queue.only_material(&mine).fail_exhausted_leases(LEASE).await.unwrap(), 1);
    assert_eq!(queue.status(&mine).await.unwrap(), Some(MaterialState::Failed));
    assert_eq!(queue.status(&other).await.unwrap(), Some(MaterialState::Running));
    assert_eq!(queue.fail_exhausted_leases(LEASE).await.unwrap(), 1);
    assert_eq!(queue.status(&other).await.unwrap(), Some(MaterialState::Failed));
}

on_both_backends! {
    #[tokio::test]
    expired_lease_is_reclaimed_and_the_stale_holder_is_refused,
    #[tokio::test]
    heartbeats_keep_the_lease,
    #[tokio::test]
    transient_failures_back_off_then_fail_the_material,
    #[tokio::test]
    a_probe_failed_by_its_physics_ends_its_stage_with_the_error_kept,
    #[tokio::test]
    stages_run_in_order_and_finish_stores_artifacts,
    #[tokio::test]
    a_plan_that_keeps_failing_fails_the_material,
    #[tokio::test]
    lost_leases_are_counted_apart_from_attempts_and_their_budget_fails_the_material,
    #[tokio::test]
    cancel_removes_queued_jobs_and_refuses_running_ones,
    #[tokio::test]
    cancelling_while_a_worker_claims_never_deadlocks,
    #[tokio::test]
    identical_submissions_return_the_same_material,
    #[tokio::test]
    resubmitting_a_failed_material_reruns_only_what_failed,
    #[tokio::test]
    resubmitting_a_cancelled_material_restores_the_removed_probes,
    #[tokio::test]
    a_material_scoped_queue_claims_and_reclaims_only_that_material,
    #[tokio::test]
    a_material_scoped_queue_fails_only_its_own_exhausted_leases,
}
