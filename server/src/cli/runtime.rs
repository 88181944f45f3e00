//! The Tokio runtime the long-running commands share.

use std::future::Future;
use std::time::Duration;

/// Runs `future` on a multi-threaded runtime, then drops the runtime without waiting more
/// than a second for blocking threads (a released probe may still be computing; its result
/// would be refused anyway).
pub fn block_on<F: Future>(future: F) -> Result<F::Output, String> {
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .map_err(|e| format!("cannot start the async runtime: {e}"))?;
    let output = runtime.block_on(future);
    runtime.shutdown_timeout(Duration::from_secs(1));
    Ok(output)
}

/// The machine's cores (1 when unknown): the default number of solver threads.
pub fn cores() -> usize {
    std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1)
}
