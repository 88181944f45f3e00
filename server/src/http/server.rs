//! Starting and stopping the HTTP server: binds, serves the [router](super::router) in the
//! background with, unless its pool has no threads, a worker pool in the same process.

use super::connections::{serve, ConnectionLimits};
use super::validation_gate::{ValidationGate, DEFAULT_VALIDATION_WAIT};
use super::{router, AppState};
use std::net::SocketAddr;
use std::sync::Arc;
use std::time::Duration;
use tokio::sync::oneshot;
use tokio::task::JoinHandle;
use worker::{Database, Pipeline, PoolConfig, PoolReport, Queue, QueueConfig, WorkerPool};

/// Everything a server needs.
#[derive(Debug, Clone)]
pub struct ServerConfig {
    pub addr: SocketAddr,
    pub db_url: String,
    /// How long start-up waits for a PostgreSQL server that cannot be reached yet.
    pub db_wait: Duration,
    pub queue: QueueConfig,
    /// The built-in pool (`threads` 0 for none).
    pub pool: PoolConfig,
    /// Bearer token for mutating routes (`DIM_API_TOKEN`).
    pub token: Option<String>,
    /// Submissions validated at once (each on a blocking thread).
    pub validation_slots: usize,
    /// How long a submission waits for a validation slot before 503 `busy`.
    pub validation_wait: Duration,
    /// Open connections, request-head deadline, shutdown deadline.
    pub connections: ConnectionLimits,
}

impl ServerConfig {
    /// A server on `addr` over `db_url` with a pool of `threads` (0 for none), default queue
    /// policy, no token, as many validation slots as pool threads (at least 2), each waited
    /// for up to [`DEFAULT_VALIDATION_WAIT`], and the default connection limits; the pool's
    /// shutdown grace is the HTTP shutdown deadline, and a database server that cannot be
    /// reached yet is waited for up to [`worker::db::DEFAULT_CONNECT_WAIT`].
    pub fn new(addr: SocketAddr, db_url: impl Into<String>, threads: usize) -> Self {
        Self {
            addr,
            db_url: db_url.into(),
            db_wait: worker::db::DEFAULT_CONNECT_WAIT,
            queue: QueueConfig::default(),
            pool: PoolConfig {
                shutdown_grace: ConnectionLimits::default().shutdown_deadline,
                ..PoolConfig::new(threads)
            },
            token: None,
            validation_slots: threads.max(2),
            validation_wait: DEFAULT_VALIDATION_WAIT,
            connections: ConnectionLimits::default(),
        }
    }
}

/// A server started by [`start`].
pub struct RunningServer {
    /// The bound address (useful with port 0).
    pub addr: SocketAddr,
    pub queue: Queue,
    stop: oneshot::Sender<()>,
    http: JoinHandle<()>,
    pool: Option<WorkerPool>,
}

/// Opens the database (waiting up to `config.db_wait` for its server), binds, and serves in
/// the background on the current runtime.
pub async fn start(config: ServerConfig, pipeline: Arc<dyn Pipeline>) -> Result<RunningServer, String> {
    let db = Database::open_waiting(&config.db_url, config.db_wait)
        .await
        .map_err(|e| format!("cannot open {}: {e}", worker::db::redacted(&config.db_url)))?;
    let queue = Queue::new(db, config.queue);
    let listener = tokio::net::TcpListener::bind(config.addr)
        .await
        .map_err(|e| format!("cannot listen on {}: {e}", config.addr))?;
    let addr = listener.local_addr().map_err(|e| format!("cannot read the bound address: {e}"))?;
    let state = AppState {
        queue: queue.clone(),
        pipeline: pipeline.clone(),
        token: config.token.clone(),
        validation: ValidationGate::new(config.validation_slots, config.validation_wait),
    };
    let (stop, stopped) = oneshot::channel::<()>();
    let http = tokio::spawn(serve(listener, router(state), config.connections, async {
        let _ = stopped.await;
    }));
    let pool = (config.pool.threads > 0).then(|| WorkerPool::start(queue.clone(), pipeline, config.pool.clone()));
    Ok(RunningServer { addr, queue, stop, http, pool })
}

impl RunningServer {
    /// Stops accepting connections and, at the same time, stops the pool claiming work; open
    /// requests and running jobs get their deadlines (the connection limits' and the pool's
    /// grace), after which connections are dropped and leases released.
    pub async fn stop(self) -> Result<PoolReport, String> {
        let _ = self.stop.send(());
        let pool = async {
            match self.pool {
                Some(pool) => pool.shutdown().await,
                None => PoolReport::default(),
            }
        };
        let (http, report) = tokio::join!(self.http, pool);
        http.map_err(|e| format!("the HTTP task failed: {e}"))?;
        self.queue.database().close().await;
        Ok(report)
    }
}
