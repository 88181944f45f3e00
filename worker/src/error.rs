//! Errors of the queue.

use std::time::Duration;

/// Why a queue operation failed.
#[derive(Debug, thiserror::Error)]
pub enum QueueError {
    #[error("database error: {0}")]
    Database(#[from] sqlx::Error),
    #[error("could not create the queue tables: {0}")]
    Migration(#[from] sqlx::migrate::MigrateError),
    #[error("invalid database URL {url:?}: {message}")]
    InvalidUrl { url: String, message: String },
    /// Opening a PostgreSQL database gave up: its server could not be reached for `waited`.
    #[error("the database could not be reached within {waited:?} (last error: {error})")]
    Unreachable { waited: Duration, error: String },
    /// The job's lease was lost: it expired and another worker claimed the job, the job
    /// finished already, or its material was cancelled. The caller's work is discarded.
    #[error("job {job_id} is no longer leased by this worker")]
    LeaseLost { job_id: i64 },
    /// The database holds a value this code never writes.
    #[error("corrupt queue data: {0}")]
    Corrupt(String),
}

impl QueueError {
    /// Whether the database is busy or out of reach for now, so that the same request may
    /// succeed shortly: no connection within the pool's timeout, a broken connection, or a
    /// backend's lock, contention or shutdown error. Anything else is a fault.
    pub fn is_busy(&self) -> bool {
        match self {
            Self::Database(sqlx::Error::PoolTimedOut | sqlx::Error::Io(_)) => true,
            Self::Database(sqlx::Error::Database(database)) => {
                if let Some(postgres) = database.try_downcast_ref::<sqlx::postgres::PgDatabaseError>() {
                    postgres_state_is_busy(postgres.code())
                } else {
                    database.code().and_then(|code| code.parse::<i32>().ok()).is_some_and(sqlite_code_is_busy)
                }
            }
            _ => false,
        }
    }
}

/// SQLite still locked after its busy timeout: SQLITE_BUSY (5) or SQLITE_LOCKED (6), with
/// their extended codes in the low byte.
fn sqlite_code_is_busy(code: i32) -> bool {
    matches!(code & 0xff, 5 | 6)
}

/// PostgreSQL's SQLSTATEs of contention (serialization failure, deadlock, lock timeout), of a
/// server refusing connections or shutting down, and the connection-exception class `08`.
fn postgres_state_is_busy(state: &str) -> bool {
    matches!(state, "40001" | "40P01" | "55P03" | "53300" | "57P01" | "57P02" | "57P03") || state.starts_with("08")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn contention_and_shutdown_are_busy_and_constraint_errors_are_not() {
        for busy in ["40001", "40P01", "55P03", "53300", "57P01", "08006"] {
            assert!(postgres_state_is_busy(busy), "{busy}");
        }
        for fault in ["23505", "42P01", "22P02", "57014"] {
            assert!(!postgres_state_is_busy(fault), "{fault}");
        }
        assert!(sqlite_code_is_busy(5) && sqlite_code_is_busy(517) && sqlite_code_is_busy(262));
        assert!(!sqlite_code_is_busy(19) && !sqlite_code_is_busy(2067));
        assert!(!QueueError::Corrupt("bad row".into()).is_busy());
    }
}
