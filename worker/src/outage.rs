//! One process's record of whether its database is out of reach, so that an outage (the
//! server restarting, the network gone) is logged once when something first runs into it and
//! once when it ends, however many slots, heartbeats and listeners fail meanwhile; and the
//! backoff of the retries in between.

use std::fmt::Display;
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// Longest pause between retries while the database stays out of reach.
pub const MAX_RETRY_PAUSE: Duration = Duration::from_secs(5);

/// The pause after `failures` attempts in a row failed: `first`, doubled per further failure
/// up to [`MAX_RETRY_PAUSE`], so that a database coming back is not hammered by every slot of
/// every worker.
pub fn retry_pause(first: Duration, failures: u32) -> Duration {
    first.saturating_mul(1 << failures.saturating_sub(1).min(16)).min(MAX_RETRY_PAUSE)
}

/// Whether the database is out of reach, and since when. Shared by a pool's slots and its
/// listener.
#[derive(Debug, Default)]
pub(crate) struct Outage {
    since: Mutex<Option<Instant>>,
}

impl Outage {
    /// Records that `what` failed because the database is out of reach (`error`, a
    /// [`crate::QueueError::is_busy`] error or a lost listener connection); the first such
    /// failure since the database last answered logs the outage.
    pub(crate) fn failed(&self, what: &str, error: &dyn Display) {
        let mut since = self.since.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
        if since.is_none() {
            *since = Some(Instant::now());
            tracing::warn!(
                "lost the connection to the database while {what} ({error}); retrying with backoff until it is back"
            );
        } else {
            tracing::debug!("{what} failed while the database is out of reach: {error}");
        }
    }

    /// Records that the database answered; the first answer after an outage logs its end.
    pub(crate) fn reached(&self) {
        let mut since = self.since.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
        if let Some(start) = since.take() {
            tracing::info!("the database is reachable again after {:.1} s", start.elapsed().as_secs_f64());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn failing_attempts_back_off_up_to_the_cap() {
        let pauses: Vec<u128> =
            [1, 2, 3, 10, 100].map(|n| retry_pause(Duration::from_millis(100), n).as_millis()).to_vec();
        assert_eq!(pauses, [100, 200, 400, 5_000, 5_000]);
    }

    #[test]
    fn an_outage_starts_at_its_first_failure_and_ends_at_the_next_answer() {
        let outage = Outage::default();
        outage.reached();
        assert!(outage.since.lock().unwrap().is_none(), "an answer without an outage started one");
        outage.failed("claiming work", &"connection refused");
        let started = outage.since.lock().unwrap().expect("the failure started no outage");
        outage.failed("renewing a lease", &"connection refused");
        assert_eq!(*outage.since.lock().unwrap(), Some(started), "a second failure restarted the outage");
        outage.reached();
        assert!(outage.since.lock().unwrap().is_none(), "the answer did not end the outage");
    }
}
