//! Serving HTTP/1.1 connections within bounds: at most `max_connections` open at once (further
//! clients wait in the listen backlog), a deadline on each request's head that also closes idle
//! kept-alive connections, and a deadline on graceful shutdown after which the connections still
//! open are dropped.

use axum::Router;
use hyper::server::conn::http1;
use hyper_util::rt::{TokioIo, TokioTimer};
use hyper_util::service::TowerToHyperService;
use std::future::Future;
use std::sync::Arc;
use std::time::Duration;
use tokio::net::TcpListener;
use tokio::sync::{watch, Semaphore};
use tokio::task::JoinSet;

/// Bounds on the connections of one server.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ConnectionLimits {
    /// Most connections served at once.
    pub max_connections: usize,
    /// How long a client may take to send a request's head, counted from when the connection
    /// opened or its previous response was sent (so it is also the keep-alive idle timeout).
    pub header_timeout: Duration,
    /// How long shutdown waits for open requests to finish before dropping their connections.
    pub shutdown_deadline: Duration,
}

impl Default for ConnectionLimits {
    /// 1,024 connections, 10 s for a request head, 10 s for shutdown.
    fn default() -> Self {
        Self {
            max_connections: 1_024,
            header_timeout: Duration::from_secs(10),
            shutdown_deadline: Duration::from_secs(10),
        }
    }
}

/// Most header lines hyper parses; the API's own, lower limit answers with JSON
/// (`request_limits::bound_request`), so this only guards the parser.
const PARSER_MAX_HEADERS: usize = 1_000;

/// Pause after a failed accept (e.g. out of file descriptors) before trying again.
const ACCEPT_RETRY: Duration = Duration::from_millis(50);

/// Serves `app` on `listener` until `stop` resolves, then stops accepting, lets open requests
/// finish within `limits.shutdown_deadline` and drops whatever is still open.
pub async fn serve(listener: TcpListener, app: Router, limits: ConnectionLimits, stop: impl Future<Output = ()>) {
    let slots = Arc::new(Semaphore::new(limits.max_connections.max(1)));
    let (drain, draining) = watch::channel(false);
    let mut connections = JoinSet::new();
    let mut http = http1::Builder::new();
    http.timer(TokioTimer::new()).header_read_timeout(limits.header_timeout).max_headers(PARSER_MAX_HEADERS);
    tokio::pin!(stop);
    loop {
        let slot = tokio::select! {
            slot = slots.clone().acquire_owned() => slot.expect("the connection semaphore is never closed"),
            () = &mut stop => break,
        };
        let stream = tokio::select! {
            accepted = listener.accept() => match accepted {
                Ok((stream, _peer)) => stream,
                Err(error) => {
                    tracing::warn!("accept failed: {error}");
                    tokio::time::sleep(ACCEPT_RETRY).await;
                    continue;
                }
            },
            () = &mut stop => break,
        };
        while connections.try_join_next().is_some() {}
        let connection = http.serve_connection(TokioIo::new(stream), TowerToHyperService::new(app.clone()));
        let mut draining = draining.clone();
        connections.spawn(async move {
            let _slot = slot;
            tokio::pin!(connection);
            let finished = tokio::select! {
                finished = connection.as_mut() => finished,
                _ = draining.changed() => {
                    connection.as_mut().graceful_shutdown();
                    connection.await
                }
            };
            if let Err(error) = finished {
                tracing::debug!("connection ended: {error}");
            }
        });
    }
    drop(listener);
    let _ = drain.send(true);
    let drained =
        tokio::time::timeout(limits.shutdown_deadline, async { while connections.join_next().await.is_some() {} })
            .await;
    if drained.is_err() {
        tracing::warn!(
            "{} connections still open {:.1} s after shutdown began; closing them",
            connections.len(),
            limits.shutdown_deadline.as_secs_f64()
        );
        connections.shutdown().await;
    }
}
