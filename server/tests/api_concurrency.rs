//! Many clients submitting and polling at once while two separate worker pools (each with its
//! own database connections, as two processes would have) run the jobs: no request fails and
//! no "database is locked" reaches anyone.

mod support;

use serde_json::json;
use std::sync::Arc;
use std::time::{Duration, Instant};
use support::fake::{FakePipeline, ScratchDb};
use support::{get, post_json, serve};
use worker::{Database, PoolConfig, Queue, QueueConfig, WorkerPool};

const CLIENTS: usize = 24;
const MATERIALS_PER_CLIENT: usize = 3;

#[tokio::test(flavor = "multi_thread", worker_threads = 4)]
async fn many_clients_and_two_worker_pools() {
    let db = ScratchDb::new("concurrency");
    let pipeline = Arc::new(FakePipeline { sleep: Duration::from_millis(1), ..Default::default() });
    let server = serve(&db.url(), 0, pipeline.clone(), None).await;
    let mut pools = Vec::new();
    for name in ["one", "two"] {
        let queue = Queue::new(Database::open(&db.url()).await.unwrap(), QueueConfig::default());
        let config = PoolConfig { poll_interval: Duration::from_millis(5), name: name.into(), ..PoolConfig::new(2) };
        pools.push(WorkerPool::start(queue, pipeline.clone(), config));
    }
    let addr = server.addr;
    let clients: Vec<_> = (0..CLIENTS)
        .map(|client| {
            tokio::spawn(async move {
                let mut requests = 0;
                let mut locations = Vec::new();
                for m in 0..MATERIALS_PER_CLIENT {
                    let body = json!({ "spec": { "size": 1.0, "name": format!("c{client}m{m}") }, "sampling": { "jobs": 5, "stages": 2 } });
                    let reply = post_json(addr, "/v1/materials", &body, None).await;
                    assert_eq!(reply.status, 202, "{}", reply.text());
                    locations.push(reply.headers["location"].clone());
                    requests += 1;
                }
                let start = Instant::now();
                for location in &locations {
                    loop {
                        assert!(start.elapsed() < Duration::from_secs(60), "timed out");
                        let reply = get(addr, location).await;
                        requests += 1;
                        assert_eq!(reply.status, 200, "{}", reply.text());
                        assert!(!reply.text().contains("locked"));
                        if reply.json()["status"] == "done" {
                            let mesh = get(addr, &format!("{location}/boundaries/stretch?format=ply")).await;
                            assert_eq!(mesh.status, 200);
                            requests += 1;
                            break;
                        }
                        let listing = get(addr, "/v1/materials?limit=10").await;
                        assert_eq!(listing.status, 200, "{}", listing.text());
                        requests += 1;
                        tokio::time::sleep(Duration::from_millis(20)).await;
                    }
                }
                requests
            })
        })
        .collect();
    let mut requests = 0;
    for client in clients {
        requests += client.await.expect("a client failed");
    }
    assert!(requests > CLIENTS * MATERIALS_PER_CLIENT * 2);
    let mut completed = 0;
    for pool in pools {
        let report = pool.shutdown().await;
        assert_eq!(report.lost, 0);
        completed += report.completed;
    }
    // Each material: 3 plans, 10 probes, 1 finish.
    assert_eq!(completed, (CLIENTS * MATERIALS_PER_CLIENT * 14) as u64);
    server.stop().await.unwrap();
}
