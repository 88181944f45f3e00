//! Errors of the queue.

/// Why a queue operation failed.
#[derive(Debug, thiserror::Error)]
pub enum QueueError {
    #[error("database error: {0}")]
    Database(#[from] sqlx::Error),
    #[error("could not create the queue tables: {0}")]
    Migration(#[from] sqlx::migrate::MigrateError),
    #[error("invalid database URL {url:?}: {message}")]
    InvalidUrl { url: String, message: String },
    /// The job's lease was lost: it expired and another worker claimed the job, the job
    /// finished already, or its material was cancelled. The caller's work is discarded.
    #[error("job {job_id} is no longer leased by this worker")]
    LeaseLost { job_id: i64 },
    /// The simulation's lease was lost, as for [`QueueError::LeaseLost`].
    #[error("simulation {simulation_id} is no longer leased by this worker")]
    SimulationLeaseLost { simulation_id: String },
    /// The database holds a value this code never writes.
    #[error("corrupt queue data: {0}")]
    Corrupt(String),
}
