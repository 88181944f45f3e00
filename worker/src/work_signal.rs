//! How a pool's idle slots learn that there may be work to claim.
//!
//! On PostgreSQL the queue announces claimable work with `NOTIFY` on
//! [`crate::dialect::WORK_CHANNEL`] ([`crate::dialect::Dialect::announce_work`]); one listener
//! per pool wakes all its idle slots on each announcement. While the listener has no connection
//! the slots poll as on SQLite, which announces nothing. Its connection is the first to notice
//! a database going away (it is always open), so a lost connection starts the pool's
//! [`Outage`] and a regained one ends it.

use crate::db::Database;
use crate::dialect::{Backend, WORK_CHANNEL};
use crate::outage::Outage;
use sqlx::postgres::{PgConnectOptions, PgListener, PgPoolOptions};
use std::str::FromStr;
use std::sync::Arc;
use std::time::Duration;
use tokio::sync::watch;
use tokio::task::JoinHandle;

/// The listener's `application_name`, which tells its connection apart in `pg_stat_activity`.
pub const LISTENER_NAME: &str = "dim-work-listener";

/// Pause before reconnecting the listener after a failed attempt; doubled per further failure
/// up to [`MAX_RECONNECT_PAUSE`].
const FIRST_RECONNECT_PAUSE: Duration = Duration::from_millis(250);
/// Longest pause between reconnection attempts.
const MAX_RECONNECT_PAUSE: Duration = Duration::from_secs(5);

/// What an idle slot waits on besides its poll timeout; each slot holds its own clone.
#[derive(Clone)]
pub(crate) struct WorkSignal {
    /// Whether the listener is listening. Every send wakes the slots: an announcement, a lost
    /// connection (they poll from then on) and a regained one (they claim what was announced
    /// meanwhile). `None` without a listener.
    listening: Option<watch::Receiver<bool>>,
}

impl WorkSignal {
    /// Starts the listener of a pool on `database` (Postgres only) until `stopped`, reporting
    /// its lost and regained connections to `outage`; returns the signal for its slots and the
    /// listener's task. `poll_interval` is only for the log lines that say how the slots wait
    /// while the listener is down.
    pub(crate) fn start(
        database: &Database,
        poll_interval: Duration,
        stopped: watch::Receiver<bool>,
        outage: Arc<Outage>,
    ) -> (Self, Option<JoinHandle<()>>) {
        if database.backend() != Backend::Postgres {
            return (Self { listening: None }, None);
        }
        // The URL was already parsed to open the database, so this fails only in theory.
        let options = match PgConnectOptions::from_str(database.url()) {
            Ok(options) => options.application_name(LISTENER_NAME),
            Err(error) => {
                tracing::warn!("cannot listen for new work ({error}); idle workers poll every {poll_interval:?}");
                return (Self { listening: None }, None);
            }
        };
        let (sender, listening) = watch::channel(false);
        let task = tokio::spawn(listen(options, poll_interval, sender, stopped, outage));
        (Self { listening: Some(listening) }, Some(task))
    }

    /// Whether work is being announced, so that an idle slot may poll slowly.
    pub(crate) fn is_listening(&self) -> bool {
        self.listening.as_ref().is_some_and(|listening| *listening.borrow())
    }

    /// Forgets the announcements so far. A slot calls it before claiming, so that work
    /// announced while the claim runs ends the idle wait after it.
    pub(crate) fn mark_seen(&mut self) {
        if let Some(listening) = &mut self.listening {
            listening.borrow_and_update();
        }
    }

    /// Resolves at the next announcement or change of the listener's connection since
    /// [`WorkSignal::mark_seen`]; never without a listener.
    pub(crate) async fn changed(&mut self) {
        if let Some(listening) = &mut self.listening {
            if listening.changed().await.is_ok() {
                return;
            }
            // The listener ended (the pool is stopping): poll from now on.
            self.listening = None;
        }
        std::future::pending().await
    }
}

/// Listens on [`WORK_CHANNEL`] and relays each announcement to `listening` until `stopped`,
/// reconnecting (with backoff) whenever the connection fails. A lost connection, or a first
/// connect that fails, is a failure of `outage` (which logs one warning per outage); the
/// reconnection attempts after it only log at debug level, so that one failing just after the
/// database answered a slot again does not start another outage.
async fn listen(
    options: PgConnectOptions,
    poll_interval: Duration,
    listening: watch::Sender<bool>,
    mut stopped: watch::Receiver<bool>,
    outage: Arc<Outage>,
) {
    let mut pause = FIRST_RECONNECT_PAUSE;
    // Set once a connect failed or a connection was lost: a failed connect after that is an
    // attempt to reconnect, of an outage already reported.
    let mut reconnecting = false;
    loop {
        let connected = tokio::select! {
            connected = connect(&options) => connected,
            _ = stopped.changed() => return,
        };
        match connected {
            Ok(mut listener) => {
                if reconnecting {
                    tracing::debug!("listening for new work again");
                }
                outage.reached();
                pause = FIRST_RECONNECT_PAUSE;
                listening.send_replace(true);
                let lost = tokio::select! {
                    lost = relay(&mut listener, &listening) => lost,
                    _ = stopped.changed() => return,
                };
                listening.send_replace(false);
                outage.failed("listening for new work", &lost);
                tracing::debug!("idle workers poll every {poll_interval:?} until the work listener is back");
                reconnecting = true;
                // Most losses are a single dropped connection: reconnect at once.
                continue;
            }
            Err(error) if !reconnecting => {
                outage.failed("listening for new work", &error);
                tracing::debug!("idle workers poll every {poll_interval:?} until the work listener connects");
                reconnecting = true;
            }
            Err(error) => tracing::debug!("reconnecting the work listener failed: {error}"),
        }
        tokio::select! {
            _ = tokio::time::sleep(pause) => {}
            _ = stopped.changed() => return,
        }
        pause = (pause * 2).min(MAX_RECONNECT_PAUSE);
    }
}

/// A listener on [`WORK_CHANNEL`] over a new connection.
async fn connect(options: &PgConnectOptions) -> Result<PgListener, sqlx::Error> {
    let pool = PgPoolOptions::new().max_connections(1).connect_with(options.clone()).await?;
    let mut listener = PgListener::connect_with(&pool).await?;
    // A lost connection is reported at once; `listen` reconnects, and logs that it does.
    listener.eager_reconnect(false);
    listener.listen(WORK_CHANNEL).await?;
    Ok(listener)
}

/// Wakes the slots on each announcement until the connection fails; says how it failed.
async fn relay(listener: &mut PgListener, listening: &watch::Sender<bool>) -> String {
    loop {
        match listener.try_recv().await {
            Ok(Some(_)) => {
                listening.send_replace(true);
            }
            Ok(None) => return "connection closed".into(),
            Err(error) => return error.to_string(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SHORT: Duration = Duration::from_millis(50);

    #[tokio::test]
    async fn work_announced_during_a_claim_ends_the_wait_after_it() {
        let (announce, listening) = watch::channel(true);
        let mut signal = WorkSignal { listening: Some(listening) };
        signal.mark_seen();
        announce.send_replace(true);
        assert!(tokio::time::timeout(SHORT, signal.changed()).await.is_ok(), "the announcement was missed");
        signal.mark_seen();
        assert!(tokio::time::timeout(SHORT, signal.changed()).await.is_err(), "woken without an announcement");
        assert!(signal.is_listening());
        // Once the listener is gone the slots poll, and are never woken by it.
        drop(announce);
        assert!(tokio::time::timeout(SHORT, signal.changed()).await.is_err());
        assert!(!signal.is_listening());
    }
}
