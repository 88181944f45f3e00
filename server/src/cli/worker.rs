//! `dim worker`: a worker process pulling jobs from a shared queue database until stopped.

use crate::pipeline_choice::default_pipeline;
use std::time::Duration;
use worker::db::redacted;
use worker::{Database, PoolConfig, Queue, QueueConfig, WorkerPool};

/// Arguments of `dim worker`.
#[derive(Debug, clap::Args)]
pub struct WorkerArgs {
    /// Queue database shared with the server: a SQLite file path or sqlite:// URL (this
    /// machine only), or a postgres://user:password@host:port/db URL.
    #[arg(long)]
    pub db: String,
    /// Solver threads. Default: all cores.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Lease length in seconds (renewed every third of it).
    #[arg(long, default_value_t = 30)]
    pub lease_secs: u64,
    /// Seconds to wait at start-up for a PostgreSQL server that cannot be reached yet
    /// (starting beside this one, restarting) before giving up.
    #[arg(long, default_value_t = 60)]
    pub db_wait_secs: u64,
}

/// Runs the pool until SIGTERM or ctrl-c, then stops claiming, lets running jobs finish
/// within the grace period (releasing the rest) and returns.
pub fn run(args: WorkerArgs) -> Result<(), String> {
    if args.lease_secs == 0 {
        return Err("--lease-secs must be at least 1".into());
    }
    let threads = args.threads.unwrap_or_else(crate::cli::runtime::cores);
    if threads == 0 {
        return Err("--threads must be at least 1".into());
    }
    crate::cli::runtime::block_on(async move {
        let db = Database::open_waiting(&args.db, Duration::from_secs(args.db_wait_secs))
            .await
            .map_err(|e| format!("cannot open {}: {e}", redacted(&args.db)))?;
        let queue = Queue::new(db, QueueConfig::default());
        let config = PoolConfig { lease: Duration::from_secs(args.lease_secs), ..PoolConfig::new(threads) };
        let pool = WorkerPool::start(queue.clone(), default_pipeline(), config);
        tracing::info!("worker running {threads} threads on {}", redacted(&args.db));
        crate::cli::signal::wait().await;
        let report = pool.shutdown().await;
        queue.database().close().await;
        tracing::info!("worker stopped: {report:?}");
        Ok(())
    })?
}
