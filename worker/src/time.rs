//! Wall-clock time as the queue stores it.

use std::time::{SystemTime, UNIX_EPOCH};

/// Milliseconds since the Unix epoch; the queue's unit of time for leases, backoff and
/// timestamps. The queue functions take the current time as a parameter so that tests can
/// drive time explicitly.
pub fn now_millis() -> i64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map(|elapsed| i64::try_from(elapsed.as_millis()).unwrap_or(i64::MAX))
        .unwrap_or(0)
}
