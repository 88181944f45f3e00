//! Job queue and worker pool of the characterization service.
//!
//! A submitted material becomes plan, probe and finish jobs in a SQLite or PostgreSQL
//! database (`db`, `dialect`, `queue`); worker pools (`pool`, woken by `work_signal` on
//! PostgreSQL) claim them under leases and run them through a [`Pipeline`], the queue's only
//! view of the physics, and ride out a database that is out of reach for a while (`outage`).
//! `trivial` is a physics-free pipeline for benchmarks, `solver_pipeline` the physics. Shell
//! simulations of characterized materials (`simulation`) are simulate jobs the same pools run
//! through the pipeline; `limit_closeness` says how close each triangle of a simulated sheet
//! came to the limits.

pub mod db;
pub mod dialect;
pub mod error;
pub mod limit_closeness;
pub mod outage;
pub mod pipeline;
pub mod pool;
pub mod queue;
pub mod simulation;
pub mod solver_pipeline;
pub mod time;
pub mod trivial;
pub mod work_signal;

pub use db::Database;
pub use dialect::Backend;
pub use error::QueueError;
pub use pipeline::{Artifact, FieldError, Pipeline, ProbeOutcome, SimulationOutput};
pub use pool::{PoolConfig, PoolReport, WorkerPool};
pub use queue::{Queue, QueueConfig};
