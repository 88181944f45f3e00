//! `dim serve`: the HTTP API plus, unless `--workers 0`, a worker pool in the same process.

use crate::api::validation_gate::{ValidationGate, DEFAULT_VALIDATION_WAIT};
use crate::api::{router, AppState};
use crate::pipeline_choice::default_pipeline;
use std::net::SocketAddr;
use std::sync::Arc;
use std::time::Duration;
use tokio::sync::oneshot;
use tokio::task::JoinHandle;
use worker::{Database, Pipeline, PoolConfig, PoolReport, Queue, QueueConfig, WorkerPool};

/// Arguments of `dim serve`.
#[derive(Debug, clap::Args)]
pub struct ServeArgs {
    /// Address to listen on (loopback by default; give 0.0.0.0:8080 to expose it).
    #[arg(long, default_value = "127.0.0.1:8080")]
    pub addr: SocketAddr,
    /// Queue database: a file path or sqlite:// URL (created if missing).
    #[arg(long, default_value = "dim.db")]
    pub db: String,
    /// Solver threads of the built-in worker pool; 0 serves the API only. Default: all cores.
    #[arg(long)]
    pub workers: Option<usize>,
}

/// Everything a server needs.
#[derive(Debug, Clone)]
pub struct ServerConfig {
    pub addr: SocketAddr,
    pub db_url: String,
    pub queue: QueueConfig,
    /// The built-in pool (`threads` 0 for none).
    pub pool: PoolConfig,
    /// Bearer token for mutating routes (`DIM_API_TOKEN`).
    pub token: Option<String>,
    /// Submissions validated at once (each on a blocking thread).
    pub validation_slots: usize,
    /// How long a submission waits for a validation slot before 503 `busy`.
    pub validation_wait: Duration,
}

impl ServerConfig {
    /// A server on `addr` over `db_url` with a pool of `threads` (0 for none), default queue
    /// policy, no token, and as many validation slots as pool threads (at least 2), each
    /// waited for up to [`DEFAULT_VALIDATION_WAIT`].
    pub fn new(addr: SocketAddr, db_url: impl Into<String>, threads: usize) -> Self {
        Self {
            addr,
            db_url: db_url.into(),
            queue: QueueConfig::default(),
            pool: PoolConfig::new(threads),
            token: None,
            validation_slots: threads.max(2),
            validation_wait: DEFAULT_VALIDATION_WAIT,
        }
    }
}

/// A server started by [`start`].
pub struct RunningServer {
    /// The bound address (useful with port 0).
    pub addr: SocketAddr,
    pub queue: Queue,
    stop: oneshot::Sender<()>,
    http: JoinHandle<std::io::Result<()>>,
    pool: Option<WorkerPool>,
}

/// Opens the database, binds, and serves in the background on the current runtime.
pub async fn start(config: ServerConfig, pipeline: Arc<dyn Pipeline>) -> Result<RunningServer, String> {
    let db = Database::open(&config.db_url).await.map_err(|e| format!("cannot open {}: {e}", config.db_url))?;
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
    let http = tokio::spawn(async move {
        axum::serve(listener, router(state))
            .with_graceful_shutdown(async {
                let _ = stopped.await;
            })
            .await
    });
    let pool = (config.pool.threads > 0).then(|| WorkerPool::start(queue.clone(), pipeline, config.pool.clone()));
    Ok(RunningServer { addr, queue, stop, http, pool })
}

impl RunningServer {
    /// Stops accepting connections, finishes open requests, then stops the pool.
    pub async fn stop(self) -> Result<PoolReport, String> {
        let _ = self.stop.send(());
        self.http
            .await
            .map_err(|e| format!("the HTTP task failed: {e}"))?
            .map_err(|e| format!("HTTP server error: {e}"))?;
        let report = match self.pool {
            Some(pool) => pool.shutdown().await,
            None => PoolReport::default(),
        };
        self.queue.database().close().await;
        Ok(report)
    }
}

/// Runs `dim serve` until SIGTERM or ctrl-c.
pub fn run(args: ServeArgs) -> Result<(), String> {
    let token = std::env::var("DIM_API_TOKEN").ok().filter(|t| !t.is_empty());
    if !args.addr.ip().is_loopback() && token.is_none() {
        tracing::warn!("listening on {} without DIM_API_TOKEN: anyone who can reach it may submit", args.addr);
    }
    let threads = args.workers.unwrap_or_else(crate::runtime::cores);
    let config = ServerConfig { token, ..ServerConfig::new(args.addr, args.db, threads) };
    crate::runtime::block_on(async move {
        let server = start(config, default_pipeline()).await?;
        tracing::info!("serving on http://{} with {threads} worker threads", server.addr);
        crate::shutdown::signal().await;
        let report = server.stop().await?;
        tracing::info!("stopped: {report:?}");
        Ok(())
    })?
}
