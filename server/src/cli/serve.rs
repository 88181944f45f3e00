//! `dim serve`: the HTTP API plus, unless `--workers 0`, a worker pool in the same process.

use crate::http::server::{start, ServerConfig};
use crate::pipeline_choice::default_pipeline;
use std::net::SocketAddr;
use std::time::Duration;

/// Arguments of `dim serve`.
#[derive(Debug, clap::Args)]
pub struct ServeArgs {
    /// Address to listen on (loopback by default; give 0.0.0.0:8080 to expose it).
    #[arg(long, default_value = "127.0.0.1:8080")]
    pub addr: SocketAddr,
    /// Queue database: a SQLite file path or sqlite:// URL (created if missing), or a
    /// postgres://user:password@host:port/db URL shared with `dim worker` on other machines.
    #[arg(long, default_value = "dim.db")]
    pub db: String,
    /// Solver threads of the built-in worker pool; 0 serves the API only. Default: all cores.
    #[arg(long)]
    pub workers: Option<usize>,
    /// Seconds to wait at start-up for a PostgreSQL server that cannot be reached yet
    /// (starting beside this one, restarting) before giving up.
    #[arg(long, default_value_t = 60)]
    pub db_wait_secs: u64,
}

/// Runs `dim serve` until SIGTERM or ctrl-c.
pub fn run(args: ServeArgs) -> Result<(), String> {
    let token = std::env::var("DIM_API_TOKEN").ok();
    if token.as_deref().is_some_and(|t| t.trim().is_empty()) {
        return Err("DIM_API_TOKEN is set but empty: give it a secret, or unset it to serve without a token".into());
    }
    if !args.addr.ip().is_loopback() && token.is_none() {
        tracing::warn!("listening on {} without DIM_API_TOKEN: anyone who can reach it may submit", args.addr);
    }
    let threads = args.workers.unwrap_or_else(crate::cli::runtime::cores);
    let config = ServerConfig {
        token,
        db_wait: Duration::from_secs(args.db_wait_secs),
        ..ServerConfig::new(args.addr, args.db, threads)
    };
    crate::cli::runtime::block_on(async move {
        let server = start(config, default_pipeline()).await?;
        tracing::info!("serving on http://{} with {threads} worker threads", server.addr);
        crate::cli::signal::wait().await;
        let report = server.stop().await?;
        tracing::info!("stopped: {report:?}");
        Ok(())
    })?
}
