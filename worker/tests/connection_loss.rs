//! A pool whose connections to PostgreSQL are cut while a probe runs (through a TCP proxy that
//! drops every open connection and refuses service to new ones until restored, standing in
//! for a lost network or a server going away): the probe's result, computed meanwhile, is
//! stored once the connection is back instead of being dropped and recomputed after its lease
//! expires, and the material finishes with every probe stored once.

mod common;

use common::{FakePipeline, TestDb};
use serde_json::json;
use sqlx::Row;
use std::net::SocketAddr;
use std::sync::Arc;
use std::time::{Duration, Instant};
use tokio::net::{TcpListener, TcpStream};
use tokio::sync::watch;
use worker::queue::MaterialState;
use worker::time::now_millis;
use worker::{Database, Pipeline, PoolConfig, Queue, QueueConfig, WorkerPool};

/// A TCP proxy to `target` that [`Proxy::cut`] turns into a dead end: open connections are
/// closed, new ones accepted and closed at once (as a server that is going away does), until
/// [`Proxy::restore`].
struct Proxy {
    addr: SocketAddr,
    cut: watch::Sender<bool>,
}

impl Proxy {
    async fn start(target: SocketAddr) -> Self {
        let listener = TcpListener::bind("127.0.0.1:0").await.unwrap();
        let addr = listener.local_addr().unwrap();
        let (cut, is_cut) = watch::channel(false);
        tokio::spawn(async move {
            while let Ok((mut client, _)) = listener.accept().await {
                if *is_cut.borrow() {
                    continue; // dropped: closed at once
                }
                let mut is_cut = is_cut.clone();
                tokio::spawn(async move {
                    let Ok(mut server) = TcpStream::connect(target).await else { return };
                    tokio::select! {
                        _ = tokio::io::copy_bidirectional(&mut client, &mut server) => {}
                        _ = is_cut.wait_for(|cut| *cut) => {}
                    }
                });
            }
        });
        Self { addr, cut }
    }

    fn cut(&self) {
        self.cut.send_replace(true);
    }

    fn restore(&self) {
        self.cut.send_replace(false);
    }
}

/// `url` with its host and port replaced by `addr`.
fn through(url: &str, addr: SocketAddr) -> String {
    let (scheme, rest) = url.split_once("://").unwrap();
    let (user, rest) = rest.rsplit_once('@').map_or((None, rest), |(user, rest)| (Some(user), rest));
    let path = &rest[rest.find('/').unwrap_or(rest.len())..];
    match user {
        Some(user) => format!("{scheme}://{user}@{addr}{path}"),
        None => format!("{scheme}://{addr}{path}"),
    }
}

/// The server's address in `url` (`host:port`, port 5432 when not given).
async fn server_addr(url: &str) -> SocketAddr {
    let rest = url.split_once("://").unwrap().1;
    let host_port = rest.rsplit_once('@').map_or(rest, |(_, rest)| rest).split('/').next().unwrap();
    let host_port = if host_port.contains(':') { host_port.to_owned() } else { format!("{host_port}:5432") };
    tokio::net::lookup_host(host_port).await.unwrap().next().unwrap()
}

/// The probes of material `id` that are running.
async fn running_probes(queue: &Queue, id: &str) -> i64 {
    sqlx::query_scalar("SELECT COUNT(*) FROM jobs WHERE material_id = $1 AND kind = 'probe' AND state = 'running'")
        .bind(id)
        .fetch_one(queue.database().reader())
        .await
        .unwrap()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_result_computed_while_the_connection_is_lost_is_stored_when_it_is_back() {
    let Some(db) = TestDb::postgres_if_configured("connection-loss") else { return };
    let direct = Queue::new(Database::open(&db.url()).await.unwrap(), QueueConfig::default());
    let proxy = Proxy::start(server_addr(&db.url()).await).await;
    let proxied = Queue::new(Database::open(&through(&db.url(), proxy.addr)).await.unwrap(), QueueConfig::default());
    // Probes of 1 s; leases of 30 s, far longer than the cut, so nothing is reclaimed.
    let pipeline = Arc::new(FakePipeline { sleep: Duration::from_secs(1), ..Default::default() });
    let spec = pipeline.validate(&json!({ "size": 1.0, "name": "cut" })).unwrap();
    let sampling = pipeline.validate_sampling(&json!({ "jobs": 2, "stages": 1 })).unwrap();
    let id = direct.submit(&spec, &sampling, now_millis()).await.unwrap().material.id;
    let config = PoolConfig { poll_interval: Duration::from_millis(20), name: "cut".into(), ..PoolConfig::new(1) };
    let pool = WorkerPool::start(proxied, pipeline, config);

    let start = Instant::now();
    while running_probes(&direct, &id).await == 0 {
        assert!(start.elapsed() < Duration::from_secs(10), "no probe started within 10 s");
        tokio::time::sleep(Duration::from_millis(10)).await;
    }
    // Cut for longer than the rest of the probe: its result is ready while nothing gets through.
    proxy.cut();
    tokio::time::sleep(Duration::from_millis(1_500)).await;
    assert_eq!(running_probes(&direct, &id).await, 1, "the probe's outcome was stored through a cut connection");
    proxy.restore();

    let start = Instant::now();
    let state = loop {
        let state = direct.status(&id).await.unwrap().unwrap();
        if state.is_terminal() || start.elapsed() > Duration::from_secs(15) {
            break state;
        }
        tokio::time::sleep(Duration::from_millis(20)).await;
    };
    // A dropped result would wait out the 30 s lease before anyone ran the probe again.
    assert_eq!(state, MaterialState::Done, "not done 15 s after the connection came back");
    let report = pool.shutdown().await;
    // 2 plans (stages 0 and 1), 2 probes, 1 finish, none lost.
    assert_eq!((report.completed, report.lost), (5, 0), "{report:?}");
    let row = sqlx::query(
        "SELECT COUNT(*) AS probes, COUNT(r.job_id) AS results, MAX(j.attempts) AS attempts, \
         CAST(SUM(j.lost_leases) AS BIGINT) AS lost FROM jobs j LEFT JOIN results r ON r.job_id = j.id \
         WHERE j.material_id = $1 AND j.kind = 'probe'",
    )
    .bind(&id)
    .fetch_one(direct.database().reader())
    .await
    .unwrap();
    let counts: (i64, i64, i64, i64) = (row.get("probes"), row.get("results"), row.get("attempts"), row.get("lost"));
    assert_eq!(counts, (2, 2, 1, 0), "(probes, results, largest attempt count, lost leases)");
}
