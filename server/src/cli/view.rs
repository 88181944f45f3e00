//! `dim view DIR`: the material page over a `dim characterize` output folder, read only, on a
//! loopback port until ctrl-c.

use crate::http::pages::folder::{self, Folder};
use std::net::SocketAddr;
use std::path::PathBuf;

/// Arguments of `dim view`.
#[derive(Debug, clap::Args)]
pub struct ViewArgs {
    /// The output folder of `dim characterize`.
    pub dir: PathBuf,
    /// Address to listen on.
    #[arg(long, default_value = "127.0.0.1:8090")]
    pub addr: SocketAddr,
}

/// Runs `dim view` until SIGTERM or ctrl-c.
pub fn run(args: ViewArgs) -> Result<(), String> {
    super::runtime::block_on(async move {
        let folder = Folder::open(args.dir.clone()).await?;
        let title = folder.title().await;
        let listener = tokio::net::TcpListener::bind(args.addr)
            .await
            .map_err(|e| format!("cannot listen on {}: {e}", args.addr))?;
        let addr = listener.local_addr().map_err(|e| format!("cannot read the bound address: {e}"))?;
        println!("{title} ({}): http://{addr}/", args.dir.display());
        axum::serve(listener, folder::router(folder))
            .with_graceful_shutdown(super::signal::wait())
            .await
            .map_err(|e| format!("HTTP server error: {e}"))
    })?
}
