//! Fifty clients submitting, polling and fetching boundary meshes at once while three separate
//! worker pools (each with its own database connections, as three worker processes would have)
//! run the jobs: no request fails and no "database is locked" reaches anyone. Slow validations
//! run off the async threads, a bounded number at once, and a submission that cannot get a
//! slot in time is told 503 busy.

mod support;

use serde_json::{json, Value};
use std::sync::Arc;
use std::time::{Duration, Instant};
use support::fake::{FakePipeline, TestDb};
use support::{get, parse_ply, post_json, serve, test_config};
use tokio::sync::Barrier;
use worker::{
    Artifact, Backend, Database, FieldError, Pipeline, PoolConfig, ProbeOutcome, Queue, QueueConfig, SimulationOutput,
    WorkerPool,
};

const CLIENTS: usize = 50;
const MATERIALS_PER_CLIENT: usize = 3;
/// Worker pools of two slots each.
const POOLS: usize = 3;

/// Requests of each kind a client made.
#[derive(Default)]
struct Requests {
    submissions: usize,
    polls: usize,
    meshes: usize,
}

async fn fifty_clients_and_three_worker_pools(backend: Backend) {
    let db = TestDb::new(backend, "concurrency");
    let pipeline = Arc::new(FakePipeline { sleep: Duration::from_millis(1), ..Default::default() });
    let server = serve(&db.url(), 0, pipeline.clone(), None).await;
    let mut pools = Vec::new();
    for k in 0..POOLS {
        let queue = Queue::new(Database::open(&db.url()).await.unwrap(), QueueConfig::default());
        let config =
            PoolConfig { poll_interval: Duration::from_millis(5), name: format!("pool{k}"), ..PoolConfig::new(2) };
        pools.push(WorkerPool::start(queue, pipeline.clone(), config));
    }
    let addr = server.addr;
    // Every client starts submitting at the same moment.
    let start_line = Arc::new(Barrier::new(CLIENTS));
    let clients: Vec<_> = (0..CLIENTS)
        .map(|client| {
            let start_line = start_line.clone();
            tokio::spawn(async move {
                let mut requests = Requests::default();
                let mut locations = Vec::new();
                start_line.wait().await;
                for m in 0..MATERIALS_PER_CLIENT {
                    let body = json!({ "spec": { "size": 1.0, "name": format!("c{client}m{m}") }, "sampling": { "jobs": 3, "stages": 1 } });
                    let reply = post_json(addr, "/v1/materials", &body, None).await;
                    assert_eq!(reply.status, 202, "{}", reply.text());
                    locations.push(reply.headers["location"].clone());
                    requests.submissions += 1;
                }
                let start = Instant::now();
                for location in &locations {
                    loop {
                        assert!(start.elapsed() < Duration::from_secs(60), "timed out");
                        let reply = get(addr, location).await;
                        requests.polls += 1;
                        assert_eq!(reply.status, 200, "{}", reply.text());
                        assert!(!reply.text().contains("locked"));
                        if reply.json()["status"] == "done" {
                            for (space, format) in [("stretch", "ply"), ("bend", "obj")] {
                                let mesh = get(addr, &format!("{location}/boundaries/{space}?format={format}")).await;
                                assert_eq!(mesh.status, 200, "{}", mesh.text());
                                let triangles = match format {
                                    "ply" => parse_ply(&mesh.text()).1.len(),
                                    _ => solver::mesh_io::parse_obj(&mesh.text()).unwrap().triangles.len(),
                                };
                                assert!(triangles > 0, "an empty {space} mesh");
                                requests.meshes += 1;
                            }
                            break;
                        }
                        let listing = get(addr, "/v1/materials?limit=10").await;
                        assert_eq!(listing.status, 200, "{}", listing.text());
                        requests.polls += 1;
                        tokio::time::sleep(Duration::from_millis(50)).await;
                    }
                }
                requests
            })
        })
        .collect();
    let mut requests = Requests::default();
    for client in clients {
        let made = client.await.expect("a client failed");
        requests.submissions += made.submissions;
        requests.polls += made.polls;
        requests.meshes += made.meshes;
    }
    let materials = CLIENTS * MATERIALS_PER_CLIENT;
    assert_eq!((requests.submissions, requests.meshes), (materials, 2 * materials));
    assert!(requests.polls >= materials, "{} polls", requests.polls);
    let mut completed = 0;
    for pool in pools {
        let report = pool.shutdown().await;
        assert_eq!(report.lost, 0);
        assert!(report.completed > 0, "a pool did no work");
        completed += report.completed;
    }
    // Each material: 2 plans, 3 probes, 1 finish.
    assert_eq!(completed, (materials * 6) as u64);
    server.stop().await.unwrap();
}

/// The fake pipeline whose spec validation takes `delay` of blocking work (standing in for
/// building contact geometry and checking the rest state for intersections).
struct SlowValidation {
    inner: FakePipeline,
    delay: Duration,
}

impl Pipeline for SlowValidation {
    fn validate(&self, spec: &Value) -> Result<Value, Vec<FieldError>> {
        std::thread::sleep(self.delay);
        self.inner.validate(spec)
    }
    fn validate_sampling(&self, sampling: &Value) -> Result<Value, Vec<FieldError>> {
        self.inner.validate_sampling(sampling)
    }
    fn plan(&self, spec: &Value, sampling: &Value, stage: u32, earlier: &[ProbeOutcome]) -> Result<Vec<Value>, String> {
        self.inner.plan(spec, sampling, stage, earlier)
    }
    fn run(&self, spec: &Value, job: &Value) -> Result<Value, String> {
        self.inner.run(spec, job)
    }
    fn finish(&self, spec: &Value, sampling: &Value, results: &[ProbeOutcome]) -> Result<Vec<Artifact>, String> {
        self.inner.finish(spec, sampling, results)
    }
    fn boundary_spaces(&self, sampling: &Value) -> Result<Vec<&'static str>, String> {
        self.inner.boundary_spaces(sampling)
    }
    fn simulation_inputs(&self) -> &'static [&'static str] {
        self.inner.simulation_inputs()
    }
    fn simulate(&self, scenario: &Value, inputs: &[Artifact]) -> Result<SimulationOutput, String> {
        self.inner.simulate(scenario, inputs)
    }
}

fn submission(name: &str) -> Value {
    json!({ "spec": { "size": 1.0, "name": name }, "sampling": { "jobs": 1, "stages": 1 } })
}

/// One async thread: were validation run on it, nothing else could be answered meanwhile.
async fn slow_validations_are_bounded_and_leave_other_requests_alone(backend: Backend) {
    let db = TestDb::new(backend, "validation-gate");
    let pipeline = Arc::new(SlowValidation { inner: FakePipeline::default(), delay: Duration::from_millis(1500) });
    let config = support::ServerConfig {
        validation_slots: 1,
        validation_wait: Duration::from_millis(150),
        ..test_config(&db.url(), 0, None)
    };
    let server = server::http::server::start(config, pipeline).await.unwrap();
    let addr = server.addr;
    let first = tokio::spawn(async move { post_json(addr, "/v1/materials", &submission("first"), None).await });
    tokio::time::sleep(Duration::from_millis(100)).await;

    let asked = Instant::now();
    assert_eq!(get(addr, "/healthz").await.status, 200);
    assert!(asked.elapsed() < Duration::from_millis(300), "healthz waited {:?} for a validation", asked.elapsed());

    // The only slot is taken for another ~1.3 s, longer than the 150 ms a submission waits.
    let refused = post_json(addr, "/v1/materials", &submission("second"), None).await;
    assert_eq!((refused.status, refused.error().0.as_str()), (503, "busy"), "{}", refused.text());
    assert_eq!(first.await.unwrap().status, 202);
    let retried = post_json(addr, "/v1/materials", &submission("second"), None).await;
    assert_eq!(retried.status, 202, "{}", retried.text());
    server.stop().await.unwrap();
}

on_both_backends! {
    #[tokio::test(flavor = "multi_thread", worker_threads = 4)]
    fifty_clients_and_three_worker_pools,
    #[tokio::test(flavor = "current_thread")]
    slow_validations_are_bounded_and_leave_other_requests_alone,
}
