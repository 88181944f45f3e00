//! The `dim` service: the HTTP API (`api`), and the `serve`, `worker` and `bench` commands.
//! `main.rs` only parses the command line and dispatches here.

pub mod api;
pub mod bench;
pub mod pipeline_choice;
pub mod runtime;
pub mod serve;
pub mod shutdown;
pub mod worker_command;
